//! The sparsity pattern of the reduced (free-DOF) Hessian, built once per mesh, and the
//! map from every face's local Hessian entries to positions in the CSC value array.

use crate::energy::shell::{Shell, NO_DOF};

/// Lower-triangular CSC pattern of the free-DOF Hessian plus per-face scatter lists.
#[derive(Clone, Debug)]
pub struct SparsePattern {
    /// Number of free DOFs.
    pub n: usize,
    /// CSC column pointers (length `n + 1`).
    pub col_ptr: Vec<usize>,
    /// CSC row indices, sorted within each column, `row ≥ col`.
    pub row_idx: Vec<usize>,
    /// Position of each diagonal entry in the value array.
    pub diag_pos: Vec<usize>,
    /// Offsets into `scatter` per face (length `n_faces + 1`).
    pub scatter_offsets: Vec<usize>,
    /// `(local flat index r·21 + c, value position)` for every local entry that lands in
    /// the lower triangle.
    pub scatter: Vec<(u16, u32)>,
}

impl SparsePattern {
    /// Builds the pattern for `shell` with `free[g]` the reduced index of global DOF `g`
    /// (`NO_DOF` if pinned).
    ///
    /// Two passes over the stencils into one flat array (count, then fill), then one sort
    /// per column of `(row, entry)` keys, which both deduplicates the rows and tells every
    /// stencil entry its value position (no searches, no per-column allocations).
    pub fn new(shell: &Shell, free: &[usize], n_free: usize) -> SparsePattern {
        let reduced = |g: usize| if g == NO_DOF { NO_DOF } else { free[g] };
        let red_of = |st: &[usize; 21]| st.map(reduced);
        // Pass 1: entries per column, with repeats, plus one diagonal per column.
        let mut start = vec![1usize; n_free + 1];
        start[n_free] = 0;
        for st in &shell.stencils {
            let red = red_of(st);
            for &c in red.iter().filter(|&&c| c != NO_DOF) {
                start[c] += red.iter().filter(|&&r| r != NO_DOF && r >= c).count();
            }
        }
        let mut total = 0;
        for v in start.iter_mut() {
            let k = *v;
            *v = total;
            total += k;
        }
        // Pass 2: keys `row << 32 | entry` (entry = index of the stencil entry in scatter
        // order; u32::MAX for the diagonal placeholders).
        const NONE: u64 = u32::MAX as u64;
        let mut keys = vec![0u64; total];
        let mut fill = start.clone();
        for c in 0..n_free {
            keys[fill[c]] = ((c as u64) << 32) | NONE;
            fill[c] += 1;
        }
        let mut scatter = Vec::new();
        let mut scatter_offsets = Vec::with_capacity(shell.stencils.len() + 1);
        scatter_offsets.push(0);
        for st in &shell.stencils {
            let red = red_of(st);
            for (lr, &r) in red.iter().enumerate() {
                if r == NO_DOF {
                    continue;
                }
                for (lc, &c) in red.iter().enumerate() {
                    if c == NO_DOF || r < c {
                        continue;
                    }
                    let entry = scatter.len() as u64;
                    keys[fill[c]] = ((r as u64) << 32) | entry;
                    fill[c] += 1;
                    scatter.push(((lr * 21 + lc) as u16, 0u32));
                }
            }
            scatter_offsets.push(scatter.len());
        }
        // Per column: sort, deduplicate rows, hand each entry its value position.
        let mut col_ptr = Vec::with_capacity(n_free + 1);
        let mut row_idx = Vec::new();
        let mut diag_pos = Vec::with_capacity(n_free);
        col_ptr.push(0);
        for c in 0..n_free {
            let seg = &mut keys[start[c]..start[c + 1]];
            seg.sort_unstable();
            for &k in seg.iter() {
                let row = (k >> 32) as usize;
                if row_idx.len() == col_ptr[c] || *row_idx.last().unwrap() != row {
                    if row == c {
                        diag_pos.push(row_idx.len());
                    }
                    row_idx.push(row);
                }
                let entry = k & NONE;
                if entry != NONE {
                    scatter[entry as usize].1 = (row_idx.len() - 1) as u32;
                }
            }
            debug_assert_eq!(row_idx[col_ptr[c]], c);
            col_ptr.push(row_idx.len());
        }
        SparsePattern {
            n: n_free,
            col_ptr,
            row_idx,
            diag_pos,
            scatter_offsets,
            scatter,
        }
    }

    /// Number of stored (lower-triangle) entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Adds face `f`'s local Hessian into `values`.
    #[inline]
    pub fn scatter_face(&self, f: usize, local: &[f64], values: &mut [f64]) {
        for &(l, p) in &self.scatter[self.scatter_offsets[f]..self.scatter_offsets[f + 1]] {
            values[p as usize] += local[l as usize];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every stencil entry lands at its own (row, column) in a lower-triangular CSC pattern
    /// with sorted, unique rows and the diagonal first; pinned DOFs are left out.
    #[test]
    fn scatter_positions_are_the_stencil_pairs() {
        let design: crate::design::Design = serde_json::from_str(
            r#"{"kind":"bilayer","radius_mm":6,"layers":"paper-vhb","lambda":1.1,
                "pattern":{"n_c":4,"gap_rad":0.4,"inner_ratio":0.4},"mesh":{"edge_mm":1.5}}"#,
        )
        .unwrap();
        let scene = crate::scene::Scene::new(&design).unwrap();
        let shell = scene.shell_at(1.1).unwrap();
        let n = shell.n_dofs();
        let mut free = vec![0; n];
        let mut next = 0;
        for (g, f) in free.iter_mut().enumerate() {
            if scene.pins.contains(&g) {
                *f = NO_DOF;
            } else {
                *f = next;
                next += 1;
            }
        }
        let p = SparsePattern::new(&shell, &free, next);
        let col_of = |pos: usize| p.col_ptr.partition_point(|&s| s <= pos) - 1;
        for c in 0..p.n {
            let rows = &p.row_idx[p.col_ptr[c]..p.col_ptr[c + 1]];
            assert_eq!(rows[0], c, "diagonal first");
            assert_eq!(p.diag_pos[c], p.col_ptr[c]);
            assert!(rows.windows(2).all(|w| w[0] < w[1]), "sorted, unique");
        }
        for (f, st) in shell.stencils.iter().enumerate() {
            let entries = &p.scatter[p.scatter_offsets[f]..p.scatter_offsets[f + 1]];
            let mut expected = Vec::new();
            for (lr, &gr) in st.iter().enumerate() {
                for (lc, &gc) in st.iter().enumerate() {
                    if gr == NO_DOF || gc == NO_DOF || free[gr] == NO_DOF || free[gc] == NO_DOF {
                        continue;
                    }
                    if free[gr] >= free[gc] {
                        expected.push((lr * 21 + lc, free[gr], free[gc]));
                    }
                }
            }
            assert_eq!(entries.len(), expected.len());
            for (&(l, pos), &(le, r, c)) in entries.iter().zip(&expected) {
                assert_eq!(l as usize, le);
                assert_eq!(p.row_idx[pos as usize], r);
                assert_eq!(col_of(pos as usize), c);
            }
        }
    }
}
