//! The meridian section of the bonded disc, `R ∈ [0, R₀]`, `Z ∈ [−h_b/λ², h_t]`, meshed by
//! 9-node quadratic (Q2, Lagrange) quadrilaterals: `radial` elements along the radius and
//! `per_layer` elements through each layer, so every element lies in one layer.
//!
//! Nodes are numbered through the thickness first (column by column along the radius), so
//! the stiffness matrix is banded with a half-bandwidth set by one column.

/// The layer an element belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layer {
    /// The prestretched bottom layer, `Z ∈ [−h_b/λ², 0]`.
    Bottom,
    /// The unstretched top layer, `Z ∈ [0, h_t]`.
    Top,
}

/// A structured Q2 mesh of the meridian section (reference, bonded configuration; mm).
#[derive(Clone, Debug)]
pub struct MeridianMesh {
    /// Node coordinates `(R, Z)` in the bonded reference (mm).
    pub nodes: Vec<[f64; 2]>,
    /// Per element its nine nodes in tensor order: `node(i, j)` at local `(ξ_i, η_j)`,
    /// `i, j ∈ {0, 1, 2}` ↔ `{−1, 0, 1}`, index `3j + i`.
    pub elements: Vec<[usize; 9]>,
    /// The layer of each element.
    pub layer: Vec<Layer>,
    /// Nodes per column (through the whole thickness).
    pub column: usize,
    /// Index of the node row on the interface `Z = 0` within a column.
    pub interface_row: usize,
    /// Number of node columns (along the radius).
    pub columns: usize,
}

impl MeridianMesh {
    /// The mesh of a disc of radius `radius` (mm) with a bottom layer of reference
    /// thickness `h_bottom` (mm) below the interface and a top layer `h_top` (mm) above,
    /// `radial` elements of equal width and `per_layer` elements of equal height through
    /// each layer.
    pub fn new(
        radius: f64,
        h_bottom: f64,
        h_top: f64,
        radial: usize,
        per_layer: usize,
    ) -> MeridianMesh {
        let (radial, per_layer) = (radial.max(1), per_layer.max(1));
        let rows = 2 * (2 * per_layer) + 1;
        let columns = 2 * radial + 1;
        let interface_row = 2 * per_layer;
        let z_of = |row: usize| {
            if row <= interface_row {
                -h_bottom * (1.0 - row as f64 / interface_row as f64)
            } else {
                h_top * (row - interface_row) as f64 / interface_row as f64
            }
        };
        let mut nodes = Vec::with_capacity(rows * columns);
        for c in 0..columns {
            let r = radius * c as f64 / (columns - 1) as f64;
            for row in 0..rows {
                nodes.push([r, z_of(row)]);
            }
        }
        let mut elements = Vec::new();
        let mut layer = Vec::new();
        for er in 0..radial {
            for ez in 0..2 * per_layer {
                let (c0, r0) = (2 * er, 2 * ez);
                elements.push(std::array::from_fn(|k| {
                    let (i, j) = (k % 3, k / 3);
                    (c0 + i) * rows + r0 + j
                }));
                layer.push(if ez < per_layer {
                    Layer::Bottom
                } else {
                    Layer::Top
                });
            }
        }
        MeridianMesh {
            nodes,
            elements,
            layer,
            column: rows,
            interface_row,
            columns,
        }
    }

    /// The node on the interface `Z = 0` at column `c` (0: the axis, `columns − 1`: the rim).
    pub fn interface_node(&self, c: usize) -> usize {
        c * self.column + self.interface_row
    }

    /// The nodes on the axis `R = 0`.
    pub fn axis_nodes(&self) -> std::ops::Range<usize> {
        0..self.column
    }

    /// The half-bandwidth (in DOFs, two per node) of the stiffness matrix.
    pub fn half_bandwidth(&self) -> usize {
        self.elements
            .iter()
            .map(|e| {
                let (lo, hi) = (e.iter().min().unwrap_or(&0), e.iter().max().unwrap_or(&0));
                2 * (hi - lo) + 1
            })
            .max()
            .unwrap_or(1)
    }
}

/// 1D quadratic Lagrange functions on `[−1, 1]` at nodes `−1, 0, 1` and their derivatives.
fn quadratic(x: f64) -> ([f64; 3], [f64; 3]) {
    (
        [0.5 * x * (x - 1.0), 1.0 - x * x, 0.5 * x * (x + 1.0)],
        [x - 0.5, -2.0 * x, x + 0.5],
    )
}

/// The nine Q2 shape functions at `(ξ, η)` with their derivatives in `ξ` and `η`, in the
/// element's node order (`3j + i`).
pub fn q2_shape(xi: f64, eta: f64) -> ([f64; 9], [f64; 9], [f64; 9]) {
    let ((nx, dx), (ny, dy)) = (quadratic(xi), quadratic(eta));
    (
        std::array::from_fn(|k| nx[k % 3] * ny[k / 3]),
        std::array::from_fn(|k| dx[k % 3] * ny[k / 3]),
        std::array::from_fn(|k| nx[k % 3] * dy[k / 3]),
    )
}

/// 3-point Gauss–Legendre rule on `[−1, 1]` (exact to degree 5).
pub const GAUSS3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// The shape functions interpolate their nodes, sum to one, and their derivatives
    /// reproduce a quadratic field exactly.
    #[test]
    fn shape_functions_interpolate_quadratics() {
        let p = [-1.0, 0.0, 1.0];
        for k in 0..9 {
            let (n, _, _) = q2_shape(p[k % 3], p[k / 3]);
            for (m, v) in n.iter().enumerate() {
                assert!((v - f64::from(u8::from(m == k))).abs() < 1e-15);
            }
        }
        let f = |x: f64, y: f64| 1.0 + 2.0 * x - y + 0.5 * x * y + x * x - 3.0 * y * y;
        let vals: [f64; 9] = std::array::from_fn(|k| f(p[k % 3], p[k / 3]));
        let (x, y) = (0.3, -0.7);
        let (n, dx, dy) = q2_shape(x, y);
        let dot = |w: &[f64; 9]| w.iter().zip(&vals).map(|(a, b)| a * b).sum::<f64>();
        assert!((dot(&n) - f(x, y)).abs() < 1e-13);
        assert!((dot(&dx) - (2.0 + 0.5 * y + 2.0 * x)).abs() < 1e-13);
        assert!((dot(&dy) - (-1.0 + 0.5 * x - 6.0 * y)).abs() < 1e-13);
    }

    /// Layers, interface and axis nodes are where they should be.
    #[test]
    fn mesh_layout() {
        let m = MeridianMesh::new(20.0, 1.0, 1.1, 4, 2);
        assert_eq!(m.elements.len(), 4 * 4);
        assert_eq!(m.nodes[m.interface_node(0)], [0.0, 0.0]);
        assert_eq!(m.nodes[m.interface_node(m.columns - 1)], [20.0, 0.0]);
        for (e, l) in m.elements.iter().zip(&m.layer) {
            let zc = m.nodes[e[4]][1];
            assert_eq!(*l == Layer::Bottom, zc < 0.0);
        }
        assert!(m.axis_nodes().all(|n| m.nodes[n][0] == 0.0));
    }
}
