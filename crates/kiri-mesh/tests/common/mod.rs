//! Shared checks for the integration tests (included with `mod common;`).
#![allow(dead_code)]

use kiri_mesh::{Topology, TriMesh};

/// Checks the topology invariants every generated disc/strip mesh must satisfy and returns it.
pub fn check_topology(mesh: &TriMesh) -> Topology {
    mesh.validate().expect("valid mesh");
    let t = Topology::new(mesh).expect("topology");
    let nv = mesh.vertices.len() as i64;
    let ne = t.edges.len() as i64;
    let nf = mesh.faces.len() as i64;
    assert_eq!(nv - ne + nf, 1, "Euler characteristic of a disc");

    for (e, pair) in t.edges.iter().enumerate() {
        assert!(pair[0] < pair[1]);
        if e > 0 {
            assert!(t.edges[e - 1] < *pair, "edges sorted");
        }
        let f0 = t.edge_faces[e][0].expect("first face");
        if let Some(f1) = t.edge_faces[e][1] {
            // Opposite orientations: the faces traverse the edge in opposite directions.
            let dir = |f: usize| {
                let face = mesh.faces[f];
                (0..3)
                    .find(|&k| face[k] == pair[0] && face[(k + 1) % 3] == pair[1])
                    .is_some()
            };
            assert_ne!(dir(f0), dir(f1), "edge {e} orientation");
        }
    }
    for (f, face) in mesh.faces.iter().enumerate() {
        for j in 0..3 {
            let e = t.face_edges[f][j];
            let mut pair = [face[(j + 1) % 3], face[(j + 2) % 3]];
            pair.sort_unstable();
            assert_eq!(t.edges[e], pair);
            let sign = if t.edge_faces[e][0] == Some(f) {
                1.0
            } else {
                -1.0
            };
            assert_eq!(t.face_edge_sign[f][j], sign);
            match t.face_neighbors[f][j] {
                Some(g) => {
                    assert!(t.edge_faces[e].contains(&Some(g)) && g != f);
                    let o = t.face_opposite[f][j].expect("opposite vertex");
                    assert!(mesh.faces[g].contains(&o) && !pair.contains(&o));
                    // The neighbour's local index of the same edge points back.
                    let jg = (0..3).find(|&k| t.face_edges[g][k] == e).unwrap();
                    assert_eq!(t.face_neighbors[g][jg], Some(f));
                    assert_eq!(t.face_opposite[g][jg], Some(face[j]));
                }
                None => {
                    assert!(t.is_boundary_edge(e));
                    assert!(t.face_opposite[f][j].is_none());
                }
            }
        }
    }

    // Boundary loop: ccw, no repeats, same vertex set as the boundary edges, consecutive
    // vertices joined by boundary edges.
    let b = &t.boundary_loop;
    let mut area = 0.0;
    for k in 0..b.len() {
        let (p, q) = (mesh.vertices[b[k]], mesh.vertices[b[(k + 1) % b.len()]]);
        area += 0.5 * (p[0] * q[1] - q[0] * p[1]);
        let mut pair = [b[k], b[(k + 1) % b.len()]];
        pair.sort_unstable();
        let e = t.edges.binary_search(&pair).expect("loop edge exists");
        assert!(t.is_boundary_edge(e));
    }
    assert!(area > 0.0, "boundary loop counter-clockwise");
    assert!(
        (area - mesh.area()).abs() < 1e-9 * area,
        "loop encloses the mesh"
    );
    let mut loop_set = b.clone();
    loop_set.sort_unstable();
    let n = loop_set.len();
    loop_set.dedup();
    assert_eq!(loop_set.len(), n, "no repeated loop vertex");
    let mut edge_set: Vec<usize> = (0..t.edges.len())
        .filter(|&e| t.is_boundary_edge(e))
        .flat_map(|e| t.edges[e])
        .collect();
    edge_set.sort_unstable();
    edge_set.dedup();
    assert_eq!(loop_set, edge_set);
    t
}

/// Refinement guarantees 28° minimum angles, but splitting a boundary ear (a face with two
/// boundary edges) at its centroid makes three thinner faces: for the right-angled corner
/// ears of a strip the smallest resulting angle is ≈ 18°. Bound asserted on whole meshes.
#[allow(dead_code)]
pub const MIN_ANGLE_AFTER_EAR_SPLIT_DEG: f64 = 15.0;
