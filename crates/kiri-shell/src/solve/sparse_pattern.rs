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
    pub fn new(shell: &Shell, free: &[usize], n_free: usize) -> SparsePattern {
        let reduced = |g: usize| if g == NO_DOF { NO_DOF } else { free[g] };
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n_free];
        for (i, c) in cols.iter_mut().enumerate() {
            c.push(i);
        }
        for st in &shell.stencils {
            let red: Vec<usize> = st.iter().map(|&g| reduced(g)).collect();
            for &r in &red {
                if r == NO_DOF {
                    continue;
                }
                for &c in &red {
                    if c != NO_DOF && r >= c {
                        cols[c].push(r);
                    }
                }
            }
        }
        let mut col_ptr = Vec::with_capacity(n_free + 1);
        let mut row_idx = Vec::new();
        let mut diag_pos = Vec::with_capacity(n_free);
        col_ptr.push(0);
        for (c, rows) in cols.iter_mut().enumerate() {
            rows.sort_unstable();
            rows.dedup();
            diag_pos.push(row_idx.len());
            debug_assert_eq!(rows[0], c);
            row_idx.extend_from_slice(rows);
            col_ptr.push(row_idx.len());
        }
        drop(cols);
        let mut scatter_offsets = Vec::with_capacity(shell.stencils.len() + 1);
        let mut scatter = Vec::new();
        scatter_offsets.push(0);
        for st in &shell.stencils {
            let red: Vec<usize> = st.iter().map(|&g| reduced(g)).collect();
            for (lr, &r) in red.iter().enumerate() {
                if r == NO_DOF {
                    continue;
                }
                for (lc, &c) in red.iter().enumerate() {
                    if c == NO_DOF || r < c {
                        continue;
                    }
                    let col = &row_idx[col_ptr[c]..col_ptr[c + 1]];
                    let k = col
                        .binary_search(&r)
                        .expect("pattern holds every stencil pair");
                    scatter.push(((lr * 21 + lc) as u16, (col_ptr[c] + k) as u32));
                }
            }
            scatter_offsets.push(scatter.len());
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
