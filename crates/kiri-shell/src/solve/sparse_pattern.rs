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
    /// `(local flat index r·L + c, value position)` for every local entry that lands in
    /// the lower triangle (`L` the stencil size: 21, or 12 in the one-ring chart).
    pub scatter: Vec<(u16, u32)>,
    /// The same pattern one level up: one node per vertex or edge with a free DOF.
    pub nodes: NodePattern,
}

/// The Hessian's pattern over nodes (vertices and edges that have free DOFs): the graph a
/// fill-reducing ordering works on, about a sixth of the DOF-level pattern.
#[derive(Clone, Debug)]
pub struct NodePattern {
    /// Free DOFs of node `k`: `dof_ptr[k]..dof_ptr[k + 1]` (contiguous; length `n + 1`).
    pub dof_ptr: Vec<usize>,
    /// CSC column pointers of the lower-triangular node pattern (length `n + 1`).
    pub col_ptr: Vec<usize>,
    /// Row nodes per column, sorted, the diagonal first.
    pub row_idx: Vec<usize>,
    /// Position of each node in the reference plane (mm): the mean of the centroids of
    /// the faces whose stencils hold it (what the nested-dissection ordering splits by).
    pub position: Vec<[f64; 2]>,
    /// Whether each node is a vertex (else an edge).
    pub vertex: Vec<bool>,
}

impl NodePattern {
    /// Number of nodes.
    pub fn n(&self) -> usize {
        self.dof_ptr.len() - 1
    }
}

/// Stencil slot (0–5 vertices, 6–8 edges) of each of the 21 local DOFs of the shell's own
/// chart.
const SLOT: [usize; 21] = [
    0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 5, 5, 5, 6, 7, 8,
];

/// Stencil slot (0–2 vertices, 3–5 edges) of each of the 12 local DOFs of the one-ring
/// chart ([`crate::energy::lifted`]).
const SLOT_ONE_RING: [usize; 12] = [0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 4, 5];

impl SparsePattern {
    /// Builds the pattern of the Hessian of `shell` (21-DOF stencils) with `free[g]` the
    /// reduced index of global DOF `g` (`NO_DOF` if pinned).
    pub fn new(shell: &Shell, free: &[usize], n_free: usize) -> SparsePattern {
        Self::with_contacts(shell, free, n_free, &[])
    }

    /// [`Self::new`] with the couplings of the contact pairs on the vertex quads `extra`
    /// (each pair couples its four vertices' positions) added to the pattern.
    pub fn with_contacts(
        shell: &Shell,
        free: &[usize],
        n_free: usize,
        extra: &[[usize; 4]],
    ) -> SparsePattern {
        Self::from_stencils::<21, 9>(shell, &shell.stencils, &SLOT, free, n_free, extra)
    }

    /// The pattern of the one-ring chart's Newton matrix (12-DOF stencils `stencils`).
    pub fn one_ring(
        shell: &Shell,
        stencils: &[[usize; 12]],
        free: &[usize],
        n_free: usize,
    ) -> SparsePattern {
        Self::one_ring_with_contacts(shell, stencils, free, n_free, &[])
    }

    /// [`Self::one_ring`] with the contact pairs' vertex quads `extra` coupled.
    pub fn one_ring_with_contacts(
        shell: &Shell,
        stencils: &[[usize; 12]],
        free: &[usize],
        n_free: usize,
        extra: &[[usize; 4]],
    ) -> SparsePattern {
        Self::from_stencils::<12, 6>(shell, stencils, &SLOT_ONE_RING, free, n_free, extra)
    }

    /// The pattern of per-face stencils of `L` DOFs on `S` nodes (`slot[l]`: the node of
    /// local DOF `l`; a vertex's three DOFs, an edge's one).
    ///
    /// Works on nodes, whose DOFs are contiguous in both numberings: the node pattern is
    /// built by two passes over the stencils (count, then fill) and one sort per node
    /// column, which deduplicates and tells every stencil node pair its position; the DOF
    /// pattern and each face's scatter positions then follow by arithmetic (no searches, no
    /// per-column allocations). The vertex quads `extra` (contact pairs) join the node
    /// pattern only: their entries are found by [`Self::position`].
    fn from_stencils<const L: usize, const S: usize>(
        shell: &Shell,
        stencils: &[[usize; L]],
        slot: &[usize; L],
        free: &[usize],
        n_free: usize,
        extra: &[[usize; 4]],
    ) -> SparsePattern {
        let nv = shell.n_vertices();
        let n_global_nodes = nv + shell.n_edges;
        let node_of = |g: usize| if g < 3 * nv { g / 3 } else { g - 2 * nv };
        // Active nodes (with a free DOF) in DOF order, and their free-DOF ranges.
        let mut active = vec![NO_DOF; n_global_nodes];
        let mut dof_ptr = Vec::new();
        let mut vertex = Vec::new();
        for (g, &r) in free.iter().enumerate() {
            if r != NO_DOF && active[node_of(g)] == NO_DOF {
                active[node_of(g)] = dof_ptr.len();
                dof_ptr.push(r);
                vertex.push(g < 3 * nv);
            }
        }
        let n_nodes = dof_ptr.len();
        dof_ptr.push(n_free);
        // Per face: the node of each stencil slot (`NO_DOF` where absent or fully pinned).
        let mut face_nodes: Vec<[usize; S]> = stencils
            .iter()
            .map(|st| {
                let mut nodes = [NO_DOF; S];
                for (l, &g) in st.iter().enumerate() {
                    if g != NO_DOF && free[g] != NO_DOF {
                        nodes[slot[l]] = active[node_of(g)];
                    }
                }
                nodes
            })
            .collect();
        debug_assert!(S >= 4, "a contact quad needs four node slots");
        face_nodes.extend(extra.iter().map(|quad| {
            let mut nodes = [NO_DOF; S];
            for (k, &v) in quad.iter().enumerate() {
                nodes[k] = active[v];
            }
            nodes
        }));
        // Node positions: mean centroid of the faces whose stencils hold the node.
        let mut position = vec![[0.0f64; 2]; n_nodes];
        let mut holders = vec![0u32; n_nodes];
        for (face, nodes) in shell.faces.iter().zip(&face_nodes) {
            let p = face.map(|v| shell.reference[v]);
            let centroid = [
                (p[0][0] + p[1][0] + p[2][0]) / 3.0,
                (p[0][1] + p[1][1] + p[2][1]) / 3.0,
            ];
            for &k in nodes.iter().filter(|&&k| k != NO_DOF) {
                position[k][0] += centroid[0];
                position[k][1] += centroid[1];
                holders[k] += 1;
            }
        }
        for (p, &h) in position.iter_mut().zip(&holders) {
            let h = f64::from(h.max(1));
            p[0] /= h;
            p[1] /= h;
        }
        // Pass 1: node pairs per node column (with repeats) plus one diagonal each.
        let mut start = vec![1usize; n_nodes + 1];
        start[n_nodes] = 0;
        for nodes in &face_nodes {
            for &c in nodes.iter().filter(|&&c| c != NO_DOF) {
                start[c] += nodes.iter().filter(|&&r| r != NO_DOF && r > c).count();
            }
        }
        let mut total = 0;
        for v in start.iter_mut() {
            let k = *v;
            *v = total;
            total += k;
        }
        // Pass 2: keys `row << 32 | pair` (pair = face·S² + S·row slot + column slot;
        // u32::MAX for the diagonal placeholders).
        const NONE: u64 = u32::MAX as u64;
        let mut keys = vec![0u64; total];
        let mut fill = start.clone();
        for c in 0..n_nodes {
            keys[fill[c]] = ((c as u64) << 32) | NONE;
            fill[c] += 1;
        }
        for (f, nodes) in face_nodes.iter().enumerate() {
            for (i, &r) in nodes.iter().enumerate() {
                for (j, &c) in nodes.iter().enumerate() {
                    if r != NO_DOF && c != NO_DOF && r > c {
                        keys[fill[c]] = ((r as u64) << 32) | (S * S * f + S * i + j) as u64;
                        fill[c] += 1;
                    }
                }
            }
        }
        // Per node column: sort, deduplicate; each off-diagonal pair learns how many DOF
        // rows of its column precede its row node (`pair_offset`).
        let mut node_col_ptr = Vec::with_capacity(n_nodes + 1);
        let mut node_row_idx = Vec::new();
        let mut pair_offset = vec![0u32; S * S * face_nodes.len()];
        node_col_ptr.push(0);
        for c in 0..n_nodes {
            let seg = &mut keys[start[c]..start[c + 1]];
            seg.sort_unstable();
            let mut below = 0usize;
            for &k in seg.iter() {
                let row = (k >> 32) as usize;
                if node_row_idx.len() == node_col_ptr[c] || *node_row_idx.last().unwrap() != row {
                    if row != c {
                        below += dof_ptr[row + 1] - dof_ptr[row];
                    }
                    node_row_idx.push(row);
                }
                let pair = k & NONE;
                if pair != NONE {
                    pair_offset[pair as usize] = (below - (dof_ptr[row + 1] - dof_ptr[row])) as u32;
                }
            }
            debug_assert_eq!(node_row_idx[node_col_ptr[c]], c);
            node_col_ptr.push(node_row_idx.len());
        }
        // DOF pattern: column `d` of node `c` holds the DOFs `d..` of `c`, then every DOF of
        // the node's off-diagonal row nodes in order.
        let mut col_ptr = Vec::with_capacity(n_free + 1);
        let mut row_idx = Vec::new();
        let mut diag_pos = Vec::with_capacity(n_free);
        col_ptr.push(0);
        for c in 0..n_nodes {
            for d in dof_ptr[c]..dof_ptr[c + 1] {
                diag_pos.push(row_idx.len());
                row_idx.extend(d..dof_ptr[c + 1]);
                for &r in &node_row_idx[node_col_ptr[c] + 1..node_col_ptr[c + 1]] {
                    row_idx.extend(dof_ptr[r]..dof_ptr[r + 1]);
                }
                col_ptr.push(row_idx.len());
            }
        }
        // Scatter positions, in local (row, column) order.
        let mut scatter = Vec::new();
        let mut scatter_offsets = Vec::with_capacity(stencils.len() + 1);
        scatter_offsets.push(0);
        for (f, st) in stencils.iter().enumerate() {
            let red = st.map(|g| if g == NO_DOF { NO_DOF } else { free[g] });
            let nodes = &face_nodes[f];
            for (lr, &r) in red.iter().enumerate() {
                if r == NO_DOF {
                    continue;
                }
                let nr = nodes[slot[lr]];
                for (lc, &c) in red.iter().enumerate() {
                    if c == NO_DOF || r < c {
                        continue;
                    }
                    let nc = nodes[slot[lc]];
                    let pos = if nr == nc {
                        col_ptr[c] + (r - c)
                    } else {
                        let own = dof_ptr[nc + 1] - c;
                        let off = pair_offset[S * S * f + S * slot[lr] + slot[lc]] as usize;
                        col_ptr[c] + own + off + (r - dof_ptr[nr])
                    };
                    scatter.push(((lr * L + lc) as u16, pos as u32));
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
            nodes: NodePattern {
                dof_ptr,
                col_ptr: node_col_ptr,
                row_idx: node_row_idx,
                position,
                vertex,
            },
        }
    }

    /// Position in the value array of entry `(row, col)` of the lower triangle
    /// (`row ≥ col`, free-DOF indices); `None` if the pattern does not hold it.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (a, b) = (self.col_ptr[col], self.col_ptr[col + 1]);
        self.row_idx[a..b].binary_search(&row).ok().map(|k| a + k)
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
pub(crate) mod tests {
    use super::*;

    /// The scene of `targets/designs/{name}.json` meshed at `edge_mm`, and its shell at
    /// load `load`: the test scene of the ordering tests and micro-benchmarks.
    pub(crate) fn design_scene(
        name: &str,
        edge_mm: f64,
        load: f64,
    ) -> (crate::scene::Scene, Shell) {
        let path = format!(
            "{}/../../targets/designs/{name}.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let mut design: crate::design::Design =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        design.mesh_mut().edge_mm = edge_mm;
        let scene = crate::scene::Scene::new(&design).unwrap();
        let shell = scene.shell_at(load).unwrap();
        (scene, shell)
    }

    /// The one-ring Newton pattern of `shell` with `scene`'s rigid pins (what the
    /// factorizations and orderings under test work on).
    pub(crate) fn one_ring_pattern(scene: &crate::scene::Scene, shell: &Shell) -> SparsePattern {
        let newton =
            crate::solve::newton::NewtonSolver::new(shell, &scene.pins, Default::default())
                .unwrap();
        newton.newton_pattern().clone()
    }

    /// A small cut bilayer disc (R = 6 mm, four gaps, edge 1.5 mm) with its rigid pins, and
    /// its shell at λ = 1.1: the test scene of the pattern and ordering tests. Its layers are
    /// St Venant–Kirchhoff, set explicitly (the default is neo-Hookean): the director
    /// relaxation test needs an energy quadratic in the angles.
    pub(crate) fn small_cut_scene() -> (crate::scene::Scene, Shell) {
        let design: crate::design::Design = serde_json::from_str(
            r#"{"kind":"bilayer","material_law":"stvk","radius_mm":6,"layers":"paper-vhb","lambda":1.1,
                "pattern":{"n_c":4,"gap_rad":0.4,"inner_ratio":0.4},"mesh":{"edge_mm":1.5}}"#,
        )
        .unwrap();
        let scene = crate::scene::Scene::new(&design).unwrap();
        let shell = scene.shell_at(1.1).unwrap();
        (scene, shell)
    }

    /// Every stencil entry lands at its own (row, column) in a lower-triangular CSC pattern
    /// with sorted, unique rows and the diagonal first; pinned DOFs are left out. Both
    /// layouts: the shell's 21-DOF stencils and the one-ring chart's 12-DOF ones.
    #[test]
    fn scatter_positions_are_the_stencil_pairs() {
        let (scene, shell) = small_cut_scene();
        let chart = crate::energy::lifted::OneRingChart::new(&shell);
        let free = free_map(&scene, &shell);
        let n_free = free.iter().filter(|&&f| f != NO_DOF).count();
        check_pattern(
            &shell,
            &shell.stencils,
            &free,
            &SparsePattern::new(&shell, &free, n_free),
        );
        let one_ring = SparsePattern::one_ring(&shell, &chart.stencils, &free, n_free);
        check_pattern(&shell, &chart.stencils, &free, &one_ring);
        assert!(one_ring.nnz() < SparsePattern::new(&shell, &free, n_free).nnz());
    }

    /// A contact quad's vertices become coupled (every pair of their free position DOFs
    /// has a position) exactly when the quad is added, the face stencils' entries keep
    /// theirs, and the pattern stays a valid lower-triangular CSC (both layouts).
    #[test]
    fn contact_quads_add_exactly_their_couplings() {
        let (scene, shell) = small_cut_scene();
        let chart = crate::energy::lifted::OneRingChart::new(&shell);
        let free = free_map(&scene, &shell);
        let n_free = free.iter().filter(|&&f| f != NO_DOF).count();
        // Four rim vertices a quarter turn apart (≥ 8 mm on the 6 mm disc, beyond any
        // stencil's two-ring): no face couples any two of them.
        let rim = &scene.rim;
        let quad: [usize; 4] = std::array::from_fn(|k| rim[k * rim.len() / 4]);
        let coupled = |p: &SparsePattern| {
            let mut all = true;
            let mut any = false;
            for (i, &a) in quad.iter().enumerate() {
                for &b in &quad[i + 1..] {
                    for (k, l) in (0..3).flat_map(|k| (0..3).map(move |l| (k, l))) {
                        let (r, c) = (free[3 * a + k], free[3 * b + l]);
                        if r == NO_DOF || c == NO_DOF {
                            continue;
                        }
                        let found = p.position(r.max(c), r.min(c)).is_some();
                        all &= found;
                        any |= found;
                    }
                }
            }
            (all, any)
        };
        let plain = SparsePattern::new(&shell, &free, n_free);
        let with = SparsePattern::with_contacts(&shell, &free, n_free, &[quad]);
        assert_eq!(coupled(&plain), (false, false));
        assert_eq!(coupled(&with), (true, true));
        check_pattern(&shell, &shell.stencils, &free, &plain);
        for (c, &d) in with.diag_pos.iter().enumerate() {
            assert_eq!(with.row_idx[d], c);
        }
        // The face stencils' scatter positions still name their own (row, column).
        for (f, st) in shell.stencils.iter().enumerate() {
            for &(l, pos) in &with.scatter[with.scatter_offsets[f]..with.scatter_offsets[f + 1]] {
                let (r, c) = (free[st[l as usize / 21]], free[st[l as usize % 21]]);
                assert_eq!(with.position(r, c), Some(pos as usize));
            }
        }
        let one_ring =
            SparsePattern::one_ring_with_contacts(&shell, &chart.stencils, &free, n_free, &[quad]);
        assert_eq!(coupled(&one_ring), (true, true));
        assert_eq!(
            with.nnz() - plain.nnz(),
            one_ring.nnz() - SparsePattern::one_ring(&shell, &chart.stencils, &free, n_free).nnz(),
            "the quad adds the same entries to both layouts"
        );
    }

    fn free_map(scene: &crate::scene::Scene, shell: &Shell) -> Vec<usize> {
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
        free
    }

    fn check_pattern<const L: usize>(
        shell: &Shell,
        stencils: &[[usize; L]],
        free: &[usize],
        p: &SparsePattern,
    ) {
        let n = shell.n_dofs();
        let col_of = |pos: usize| p.col_ptr.partition_point(|&s| s <= pos) - 1;
        for c in 0..p.n {
            let rows = &p.row_idx[p.col_ptr[c]..p.col_ptr[c + 1]];
            assert_eq!(rows[0], c, "diagonal first");
            assert_eq!(p.diag_pos[c], p.col_ptr[c]);
            assert!(rows.windows(2).all(|w| w[0] < w[1]), "sorted, unique");
        }
        // No entry beyond the stencil pairs (a node pair brings in exactly its DOF pairs).
        let mut pairs = std::collections::BTreeSet::new();
        for st in stencils {
            for &gr in st.iter().filter(|&&g| g != NO_DOF && free[g] != NO_DOF) {
                for &gc in st.iter().filter(|&&g| g != NO_DOF && free[g] != NO_DOF) {
                    if free[gr] >= free[gc] {
                        pairs.insert((free[gr], free[gc]));
                    }
                }
            }
        }
        assert_eq!(
            pairs.len(),
            p.nnz(),
            "pattern holds exactly the stencil pairs"
        );
        // Every node's free DOFs belong to one vertex or one edge.
        let nv = shell.n_vertices();
        let dofs: Vec<usize> = (0..n).filter(|&g| free[g] != NO_DOF).collect();
        let nodes = &p.nodes;
        for k in 0..nodes.n() {
            let owner = |d: usize| {
                if dofs[d] < 3 * nv {
                    dofs[d] / 3
                } else {
                    dofs[d] - 2 * nv
                }
            };
            let range = nodes.dof_ptr[k]..nodes.dof_ptr[k + 1];
            assert!(!range.is_empty() && range.len() <= 3);
            assert!(range.clone().all(|d| owner(d) == owner(nodes.dof_ptr[k])));
        }
        assert_eq!(nodes.dof_ptr[nodes.n()], p.n);
        for (f, st) in stencils.iter().enumerate() {
            let entries = &p.scatter[p.scatter_offsets[f]..p.scatter_offsets[f + 1]];
            let mut expected = Vec::new();
            for (lr, &gr) in st.iter().enumerate() {
                for (lc, &gc) in st.iter().enumerate() {
                    if gr == NO_DOF || gc == NO_DOF || free[gr] == NO_DOF || free[gc] == NO_DOF {
                        continue;
                    }
                    if free[gr] >= free[gc] {
                        expected.push((lr * L + lc, free[gr], free[gc]));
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
