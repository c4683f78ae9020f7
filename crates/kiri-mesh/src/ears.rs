//! Removal of boundary "ears": triangles with two or three edges on the boundary.
//!
//! On such a face a mid-edge shell has free director angles on two of the face's three
//! edges, so the face's curvature is unconstrained and its free corner vertex has no
//! bending stiffness (a zero-energy mode of the flat state). Splitting every ear at its
//! centroid leaves each new face with at most one boundary edge.

use std::collections::HashMap;

use crate::trimesh::TriMesh;

/// Splits every face with ≥ 2 boundary edges into three at its centroid (deterministic:
/// faces are visited in index order, new vertices appended in that order).
pub fn split_boundary_ears(mesh: TriMesh) -> TriMesh {
    let mut count: HashMap<(usize, usize), u32> = HashMap::new();
    for f in &mesh.faces {
        for j in 0..3 {
            let (a, b) = (f[j], f[(j + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    let is_boundary = |a: usize, b: usize| count.get(&(a.min(b), a.max(b))) == Some(&1);
    let TriMesh {
        mut vertices,
        faces,
    } = mesh;
    let mut out = Vec::with_capacity(faces.len() + 8);
    for f in faces {
        let n_boundary = (0..3)
            .filter(|&j| is_boundary(f[j], f[(j + 1) % 3]))
            .count();
        if n_boundary < 2 {
            out.push(f);
            continue;
        }
        let p = [vertices[f[0]], vertices[f[1]], vertices[f[2]]];
        let c = vertices.len();
        vertices.push([
            (p[0][0] + p[1][0] + p[2][0]) / 3.0,
            (p[0][1] + p[1][1] + p[2][1]) / 3.0,
        ]);
        for j in 0..3 {
            out.push([f[j], f[(j + 1) % 3], c]);
        }
    }
    TriMesh {
        vertices,
        faces: out,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lone_triangle_is_split_into_three() {
        let m = TriMesh {
            vertices: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            faces: vec![[0, 1, 2]],
        };
        let s = split_boundary_ears(m);
        assert_eq!(s.faces.len(), 3);
        assert_eq!(s.vertices.len(), 4);
        for f in 0..3 {
            assert!(s.signed_area(f) > 0.0);
        }
    }
}
