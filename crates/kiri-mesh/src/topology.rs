//! Edge/face adjacency of a triangle mesh.

use crate::error::MeshError;
use crate::trimesh::{validate_indices, TriMesh};

/// Edge/face adjacency of a [`TriMesh`], built once per mesh (purely combinatorial, no units).
///
/// Local edge `j` of face `f` is the edge opposite local vertex `j`, i.e. the one joining
/// `faces[f][(j + 1) % 3]` and `faces[f][(j + 2) % 3]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Edges as vertex pairs with `edges[e][0] < edges[e][1]`, sorted lexicographically.
    pub edges: Vec<[usize; 2]>,
    /// Faces adjacent to each edge: `[0]` is always `Some` (the lower face index), `[1]` is `None` on the boundary.
    pub edge_faces: Vec<[Option<usize>; 2]>,
    /// `face_edges[f][j]` = edge opposite local vertex `j` of face `f`.
    pub face_edges: Vec<[usize; 3]>,
    /// `+1.0` if `f == edge_faces[e][0]` for `e = face_edges[f][j]`, else `-1.0`.
    pub face_edge_sign: Vec<[f64; 3]>,
    /// Face across local edge `j` of face `f` (`None` on the boundary).
    pub face_neighbors: Vec<[Option<usize>; 3]>,
    /// Vertex of the neighbour across local edge `j` that is not on that edge (`None` on the boundary).
    pub face_opposite: Vec<[Option<usize>; 3]>,
    /// The outer boundary vertices in the faces' orientation (counter-clockwise for a
    /// counter-clockwise mesh), starting at the smallest index, without repeating the first vertex.
    pub boundary_loop: Vec<usize>,
}

impl Topology {
    /// Builds the adjacency of `mesh`.
    ///
    /// Errors on out-of-range indices, faces repeating a vertex, edges shared by more than two
    /// faces, neighbouring faces with inconsistent orientation, and a boundary that is not exactly
    /// one simple loop (none, several, or a vertex where the boundary touches itself).
    pub fn new(mesh: &TriMesh) -> Result<Topology, MeshError> {
        let nf = mesh.faces.len();
        validate_indices(&mesh.faces, mesh.vertices.len())?;
        if nf == 0 {
            return Err(MeshError::InvalidMesh("mesh has no faces".into()));
        }

        // Half-edges keyed by (min, max, face, local edge); all keys distinct, so the sort is total.
        let mut half: Vec<(usize, usize, usize, usize)> = Vec::with_capacity(3 * nf);
        for (f, face) in mesh.faces.iter().enumerate() {
            for j in 0..3 {
                let a = face[(j + 1) % 3];
                let b = face[(j + 2) % 3];
                half.push((a.min(b), a.max(b), f, j));
            }
        }
        half.sort_unstable();

        let mut edges = Vec::with_capacity(3 * nf / 2 + 2);
        let mut edge_faces = Vec::with_capacity(3 * nf / 2 + 2);
        let mut face_edges = vec![[usize::MAX; 3]; nf];
        let mut face_edge_sign = vec![[0.0; 3]; nf];
        let mut face_neighbors = vec![[None; 3]; nf];
        let mut face_opposite = vec![[None; 3]; nf];
        // (from, to, face) of boundary half-edges in face orientation.
        let mut boundary_half = Vec::new();

        let mut i = 0;
        while i < half.len() {
            let (a, b, f0, j0) = half[i];
            let mut k = i + 1;
            while k < half.len() && half[k].0 == a && half[k].1 == b {
                k += 1;
            }
            let count = k - i;
            if count > 2 {
                return Err(MeshError::NonManifoldEdge { a, b, count });
            }
            let e = edges.len();
            edges.push([a, b]);
            face_edges[f0][j0] = e;
            face_edge_sign[f0][j0] = 1.0;
            if count == 2 {
                let (_, _, f1, j1) = half[i + 1];
                let from0 = mesh.faces[f0][(j0 + 1) % 3];
                let from1 = mesh.faces[f1][(j1 + 1) % 3];
                if from0 == from1 {
                    return Err(MeshError::InconsistentOrientation { a, b, f0, f1 });
                }
                edge_faces.push([Some(f0), Some(f1)]);
                face_edges[f1][j1] = e;
                face_edge_sign[f1][j1] = -1.0;
                face_neighbors[f0][j0] = Some(f1);
                face_neighbors[f1][j1] = Some(f0);
                face_opposite[f0][j0] = Some(mesh.faces[f1][j1]);
                face_opposite[f1][j1] = Some(mesh.faces[f0][j0]);
            } else {
                edge_faces.push([Some(f0), None]);
                let from = mesh.faces[f0][(j0 + 1) % 3];
                let to = mesh.faces[f0][(j0 + 2) % 3];
                boundary_half.push((from, to));
            }
            i = k;
        }

        let boundary_loop = boundary_loop(&boundary_half, mesh.vertices.len())?;
        Ok(Topology {
            edges,
            edge_faces,
            face_edges,
            face_edge_sign,
            face_neighbors,
            face_opposite,
            boundary_loop,
        })
    }

    /// Number of edges.
    pub fn num_edges(&self) -> usize {
        self.edges.len()
    }

    /// True if edge `e` has only one adjacent face. Panics if `e` is out of range.
    pub fn is_boundary_edge(&self, e: usize) -> bool {
        self.edge_faces[e][1].is_none()
    }

    /// Length of edge `e` in `mesh` (mm). Panics if `e` is out of range.
    pub fn edge_length(&self, mesh: &TriMesh, e: usize) -> f64 {
        let [a, b] = self.edges[e];
        let (p, q) = (mesh.vertices[a], mesh.vertices[b]);
        (q[0] - p[0]).hypot(q[1] - p[1])
    }

    /// Mean length of all edges of `mesh` (mm); `mesh` must be the mesh this topology was built from.
    pub fn mean_edge_length(&self, mesh: &TriMesh) -> f64 {
        if self.edges.is_empty() {
            return 0.0;
        }
        let sum: f64 = (0..self.edges.len())
            .map(|e| self.edge_length(mesh, e))
            .sum();
        sum / self.edges.len() as f64
    }
}

/// Chains boundary half-edges into exactly one loop.
fn boundary_loop(half: &[(usize, usize)], nv: usize) -> Result<Vec<usize>, MeshError> {
    if half.is_empty() {
        return Err(MeshError::Boundary("mesh has no boundary edges".into()));
    }
    let mut next = vec![usize::MAX; nv];
    for &(from, to) in half {
        if next[from] != usize::MAX {
            return Err(MeshError::Boundary(format!(
                "vertex {from} has two outgoing boundary edges (the boundary touches itself there)"
            )));
        }
        next[from] = to;
    }
    let start = half.iter().map(|h| h.0).min().unwrap_or(0);
    let mut out = Vec::with_capacity(half.len());
    let mut v = start;
    loop {
        out.push(v);
        v = next[v];
        if v == usize::MAX {
            return Err(MeshError::Boundary(
                "boundary chain ends without closing".into(),
            ));
        }
        if v == start {
            break;
        }
        if out.len() > half.len() {
            return Err(MeshError::Boundary("boundary chain does not close".into()));
        }
    }
    if out.len() != half.len() {
        return Err(MeshError::Boundary(format!(
            "found more than one boundary loop: the loop through vertex {start} has {} of {} boundary edges",
            out.len(),
            half.len()
        )));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 3x3 grid of vertices, 8 ccw triangles.
    fn grid() -> TriMesh {
        let mut vertices = Vec::new();
        for y in 0..3 {
            for x in 0..3 {
                vertices.push([x as f64, y as f64]);
            }
        }
        let mut faces = Vec::new();
        for y in 0..2 {
            for x in 0..2 {
                let v = y * 3 + x;
                faces.push([v, v + 1, v + 4]);
                faces.push([v, v + 4, v + 3]);
            }
        }
        TriMesh { vertices, faces }
    }

    #[test]
    fn grid_topology() {
        let m = grid();
        let t = Topology::new(&m).unwrap();
        assert_eq!(t.edges.len(), 16);
        assert_eq!(9 - 16 + 8, 1);
        assert_eq!(t.boundary_loop, vec![0, 1, 2, 5, 8, 7, 6, 3]);
        for (f, face) in m.faces.iter().enumerate() {
            for j in 0..3 {
                let e = t.face_edges[f][j];
                let mut pair = [face[(j + 1) % 3], face[(j + 2) % 3]];
                pair.sort_unstable();
                assert_eq!(t.edges[e], pair);
                if let Some(g) = t.face_neighbors[f][j] {
                    let o = t.face_opposite[f][j].unwrap();
                    assert!(m.faces[g].contains(&o) && !pair.contains(&o));
                }
            }
        }
        assert!((t.mean_edge_length(&m) - (12.0 + 4.0 * 2f64.sqrt()) / 16.0).abs() < 1e-12);
    }

    #[test]
    fn rejects_flipped_face() {
        let mut m = grid();
        m.faces[0] = [0, 4, 1];
        assert!(matches!(
            Topology::new(&m),
            Err(MeshError::InconsistentOrientation { .. })
        ));
    }

    #[test]
    fn rejects_non_manifold_edge() {
        let mut m = grid();
        m.vertices.push([0.5, -1.0]);
        m.faces.push([1, 0, 9]);
        m.vertices.push([0.5, -2.0]);
        m.faces.push([0, 1, 10]);
        assert!(matches!(
            Topology::new(&m),
            Err(MeshError::NonManifoldEdge { count: 3, .. })
        ));
    }

    #[test]
    fn rejects_two_loops_and_pinched_boundary() {
        let mut m = grid();
        let off = m.vertices.len();
        let extra: Vec<_> = m.vertices.iter().map(|p| [p[0] + 10.0, p[1]]).collect();
        m.vertices.extend(extra);
        let faces: Vec<_> = m.faces.iter().map(|f| f.map(|v| v + off)).collect();
        m.faces.extend(faces);
        assert!(matches!(Topology::new(&m), Err(MeshError::Boundary(_))));

        // Two triangles touching at one vertex.
        let m = TriMesh {
            vertices: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]],
            faces: vec![[0, 1, 2], [0, 3, 4]],
        };
        assert!(matches!(Topology::new(&m), Err(MeshError::Boundary(_))));
    }

    #[test]
    fn rejects_bad_indices_and_empty() {
        let mut m = grid();
        m.faces[3] = [0, 1, 99];
        assert!(matches!(Topology::new(&m), Err(MeshError::InvalidMesh(_))));
        assert!(Topology::new(&TriMesh::default()).is_err());
    }
}
