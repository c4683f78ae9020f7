//! The sparsity pattern of a sector Hessian over its free DOFs, in the layout the shell's
//! sparse LDLᵀ ([`crate::solve::linear::LdltSolver`]) and eigen-solver read: one node per
//! sector vertex or edge orbit, each node's free DOFs contiguous. A Bloch harmonic in real
//! form doubles every node's DOFs (real parts, then imaginary parts).

use super::orbit::{SectorMap, Slot};
use crate::energy::shell::{Shell, NO_DOF};
use crate::solve::sparse_pattern::{NodePattern, SparsePattern};

/// A sector Hessian's pattern with the map between its components and free DOFs.
#[derive(Clone, Debug)]
pub struct SectorPattern {
    /// The pattern over the free DOFs.
    pub pattern: SparsePattern,
    /// Per component (sector DOF, or sector DOF + `n_dofs` for an imaginary part): its free
    /// index, `NO_DOF` if pinned.
    pub free_of: Vec<usize>,
    /// Per free DOF: its component.
    pub component_of: Vec<usize>,
    /// Per free DOF: its (active) node.
    node_of: Vec<u32>,
    /// Parallel to the node pattern's row indices: DOFs of the column's off-diagonal row
    /// nodes before this one.
    node_row_offset: Vec<u32>,
}

impl SectorPattern {
    /// The pattern for `parts` (1: real, 2: real and imaginary) copies of the sector DOFs,
    /// with `pinned[c]` for every component `c` (length `parts · map.n_dofs()`).
    pub fn new(shell: &Shell, map: &SectorMap, parts: usize, pinned: &[bool]) -> SectorPattern {
        let nd = map.n_dofs();
        let nv = map.n_vertices;
        let n_nodes = nv + map.n_edges;
        let node_components = |node: usize| -> Vec<usize> {
            let base: Vec<usize> = if node < nv {
                (3 * node..3 * node + 3).collect()
            } else {
                vec![3 * nv + (node - nv)]
            };
            (0..parts)
                .flat_map(|p| base.iter().map(move |&c| c + p * nd))
                .collect()
        };
        let mut active = vec![NO_DOF; n_nodes];
        let mut free_of = vec![NO_DOF; parts * nd];
        let mut component_of = Vec::new();
        let mut dof_ptr = vec![0];
        let mut vertex = Vec::new();
        let mut active_nodes = Vec::new();
        for node in 0..n_nodes {
            let free: Vec<usize> = node_components(node)
                .into_iter()
                .filter(|&c| !pinned[c])
                .collect();
            if free.is_empty() {
                continue;
            }
            active[node] = active_nodes.len();
            active_nodes.push(node);
            for c in free {
                free_of[c] = component_of.len();
                component_of.push(c);
            }
            dof_ptr.push(component_of.len());
            vertex.push(node < nv);
        }
        let na = active_nodes.len();
        // Node couplings (lower) and positions (mean centroid of the faces holding a node).
        let mut lower: Vec<Vec<usize>> = (0..na).map(|c| vec![c]).collect();
        let mut position = vec![[0.0f64; 2]; na];
        let mut holders = vec![0u32; na];
        for (f, slots) in map.slots.iter().enumerate() {
            let nodes: Vec<usize> = slots
                .iter()
                .filter_map(|s| match *s {
                    Slot::None => None,
                    Slot::Vertex { v, .. } => Some(active[v]),
                    Slot::Edge { e, .. } => Some(active[nv + e]),
                })
                .filter(|&a| a != NO_DOF)
                .collect();
            let p = shell.faces[f].map(|v| shell.reference[v]);
            let centroid = [
                (p[0][0] + p[1][0] + p[2][0]) / 3.0,
                (p[0][1] + p[1][1] + p[2][1]) / 3.0,
            ];
            for &a in &nodes {
                position[a][0] += centroid[0];
                position[a][1] += centroid[1];
                holders[a] += 1;
                for &b in &nodes {
                    if b > a {
                        lower[a].push(b);
                    }
                }
            }
        }
        for (p, &h) in position.iter_mut().zip(&holders) {
            let h = f64::from(h.max(1));
            p[0] /= h;
            p[1] /= h;
        }
        let mut node_col_ptr = vec![0];
        let mut node_row_idx = Vec::new();
        let mut node_row_offset = Vec::new();
        for rows in lower.iter_mut() {
            rows.sort_unstable();
            rows.dedup();
            let mut before = 0u32;
            for &r in rows.iter() {
                node_row_offset.push(before);
                before += (dof_ptr[r + 1] - dof_ptr[r]) as u32;
            }
            node_row_idx.extend(rows.iter());
            node_col_ptr.push(node_row_idx.len());
        }
        // Offsets count only the off-diagonal row nodes: subtract the diagonal node's size.
        for c in 0..na {
            let own = (dof_ptr[c + 1] - dof_ptr[c]) as u32;
            for k in node_col_ptr[c] + 1..node_col_ptr[c + 1] {
                node_row_offset[k] -= own;
            }
        }
        let mut node_of = vec![0u32; component_of.len()];
        for c in 0..na {
            for d in dof_ptr[c]..dof_ptr[c + 1] {
                node_of[d] = c as u32;
            }
        }
        let n = component_of.len();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        let mut diag_pos = Vec::with_capacity(n);
        col_ptr.push(0);
        for (c, rows) in lower.iter().enumerate() {
            for d in dof_ptr[c]..dof_ptr[c + 1] {
                diag_pos.push(row_idx.len());
                row_idx.extend(d..dof_ptr[c + 1]);
                for &r in &rows[1..] {
                    row_idx.extend(dof_ptr[r]..dof_ptr[r + 1]);
                }
                col_ptr.push(row_idx.len());
            }
        }
        SectorPattern {
            pattern: SparsePattern {
                n,
                col_ptr,
                row_idx,
                diag_pos,
                scatter_offsets: vec![0],
                scatter: Vec::new(),
                nodes: NodePattern {
                    dof_ptr,
                    col_ptr: node_col_ptr,
                    row_idx: node_row_idx,
                    position,
                    vertex,
                },
            },
            free_of,
            component_of,
            node_of,
            node_row_offset,
        }
    }

    /// Position in the value array of free entry `(r, c)`, `r ≥ c`, by node arithmetic
    /// (one short search in the column's node list); `None` if not in the pattern.
    pub fn position(&self, r: usize, c: usize) -> Option<usize> {
        let p = &self.pattern;
        let nodes = &p.nodes;
        let (nr, nc) = (self.node_of[r] as usize, self.node_of[c] as usize);
        if nr == nc {
            return Some(p.col_ptr[c] + (r - c));
        }
        let (a, b) = (nodes.col_ptr[nc] + 1, nodes.col_ptr[nc + 1]);
        let k = a + nodes.row_idx[a..b].binary_search(&nr).ok()?;
        Some(
            p.col_ptr[c]
                + (nodes.dof_ptr[nc + 1] - c)
                + self.node_row_offset[k] as usize
                + (r - nodes.dof_ptr[nr]),
        )
    }
}
