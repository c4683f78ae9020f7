//! Strip meshes.

mod common;

use common::{check_topology, MIN_ANGLE_AFTER_EAR_SPLIT_DEG};
use kiri_mesh::{strip_mesh, MeshError};

#[test]
fn strip_geometry_and_size() {
    for (l, w, h) in [(40.0, 5.0, 1.0), (100.0, 10.0, 2.0), (10.0, 10.0, 0.5)] {
        let m = strip_mesh(l, w, h).unwrap();
        let t = check_topology(&m);
        assert!((m.area() - l * w).abs() < 1e-9 * l * w);
        let mean = t.mean_edge_length(&m);
        assert!((mean / h - 1.0).abs() < 0.25, "mean edge {mean} for {h}");
        assert!(m.min_angle_deg() > MIN_ANGLE_AFTER_EAR_SPLIT_DEG);
        for &v in &t.boundary_loop {
            let p = m.vertices[v];
            let on = p[0] == 0.0 || p[0] == l || p[1] == 0.5 * w || p[1] == -0.5 * w;
            assert!(on, "boundary vertex {p:?} off the rectangle");
        }
        for p in &m.vertices {
            assert!(p[0] >= 0.0 && p[0] <= l && p[1].abs() <= 0.5 * w);
        }
        for corner in [[0.0, -0.5 * w], [l, -0.5 * w], [l, 0.5 * w], [0.0, 0.5 * w]] {
            assert!(m.vertices.contains(&corner));
        }
    }
    assert_eq!(strip_mesh(40.0, 5.0, 0.7), strip_mesh(40.0, 5.0, 0.7));
}

#[test]
fn strip_validation() {
    assert!(matches!(
        strip_mesh(0.0, 5.0, 1.0),
        Err(MeshError::InvalidParameter {
            name: "length_mm",
            ..
        })
    ));
    assert!(matches!(
        strip_mesh(10.0, f64::NAN, 1.0),
        Err(MeshError::InvalidParameter {
            name: "width_mm",
            ..
        })
    ));
    assert!(matches!(
        strip_mesh(10.0, 5.0, 6.0),
        Err(MeshError::InvalidParameter {
            name: "edge_mm",
            ..
        })
    ));
    assert!(matches!(
        strip_mesh(10.0, 5.0, -1.0),
        Err(MeshError::InvalidParameter {
            name: "edge_mm",
            ..
        })
    ));
    assert!(matches!(
        strip_mesh(1000.0, 1000.0, 0.5),
        Err(MeshError::TooManyFaces { .. })
    ));
}
