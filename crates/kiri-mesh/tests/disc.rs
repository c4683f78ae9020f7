//! Disc meshes: size calibration, geometry, conformity to the cuts, determinism, validation.

mod common;

use std::f64::consts::{PI, TAU};

use common::{check_topology, MIN_ANGLE_AFTER_EAR_SPLIT_DEG};
use kiri_mesh::{disc_mesh, MeshError, WedgeCuts};

const R: f64 = 20.0;

fn cuts() -> WedgeCuts {
    WedgeCuts {
        count: 8,
        gap_rad: 0.3,
        inner_ratio: 0.4,
        phase_rad: 0.1,
    }
}

#[test]
fn mean_edge_length_matches_request() {
    for edge in [2.0, 1.0] {
        for c in [None, Some(cuts())] {
            let d = disc_mesh(R, edge, c.as_ref()).unwrap();
            let t = check_topology(&d.mesh);
            let mean = t.mean_edge_length(&d.mesh);
            assert!(
                (mean / edge - 1.0).abs() < 0.25,
                "edge {edge}, cuts {}: mean edge {mean}",
                c.is_some()
            );
            // Quality: Delaunay refinement with a 28° limit.
            assert!(
                d.mesh.min_angle_deg() > MIN_ANGLE_AFTER_EAR_SPLIT_DEG,
                "min angle {}",
                d.mesh.min_angle_deg()
            );
        }
    }
}

#[test]
fn rim_centre_and_area_uncut() {
    let d = disc_mesh(R, 1.0, None).unwrap();
    let t = check_topology(&d.mesh);
    assert_eq!(d.rim, t.boundary_loop);
    assert_eq!(d.mesh.vertices[d.center_vertex], [0.0, 0.0]);
    for &v in &d.rim {
        let p = d.mesh.vertices[v];
        assert!(
            (p[0].hypot(p[1]) - R).abs() < 1e-12 * R,
            "rim vertex off the circle"
        );
    }
    // Only rim vertices are at radius R (no vertex outside or on the circle elsewhere).
    let on_circle = d
        .mesh
        .vertices
        .iter()
        .filter(|p| p[0].hypot(p[1]) > R * (1.0 - 1e-12))
        .count();
    assert_eq!(on_circle, d.rim.len());
    assert!(d.top_coverage.iter().all(|&c| c == 1.0));
    // Inscribed polygon with ~edge-length chords: relative area error ≈ (L/R)²/6.
    let rel = (d.mesh.area() - PI * R * R).abs() / (PI * R * R);
    assert!(rel < 1e-3, "area error {rel}");
}

#[test]
fn conforms_to_cuts() {
    let c = cuts();
    for edge in [2.0, 1.0, 0.6] {
        let d = disc_mesh(R, edge, Some(&c)).unwrap();
        let m = &d.mesh;
        let t = check_topology(m);
        assert_eq!(d.rim, t.boundary_loop);
        assert_eq!(m.vertices[d.center_vertex], [0.0, 0.0]);
        assert_eq!(d.top_coverage.len(), m.faces.len());
        for &v in &d.rim {
            let p = m.vertices[v];
            assert!((p[0].hypot(p[1]) - R).abs() < 1e-12 * R);
        }
        // The rim has vertices at every gap-side angle.
        for i in 0..c.count {
            for s in [-0.5, 0.5] {
                let a = c.gap_center(i) + s * c.gap_rad;
                let want = [R * a.cos(), R * a.sin()];
                let found = d.rim.iter().any(|&v| {
                    let p = m.vertices[v];
                    (p[0] - want[0]).hypot(p[1] - want[1]) < 1e-9
                });
                assert!(found, "no rim vertex at gap side angle {a}");
            }
        }

        // Top-layer area = πR²(1 − α) up to the polygon error.
        let exact = PI * R * R * (1.0 - c.cut_fraction());
        let rel = (d.top_area() - exact).abs() / exact;
        assert!(rel < 5e-3, "edge {edge}: covered area error {rel}");

        // Every edge between a covered and an uncovered face lies on a gap side (radial ray at
        // θ_i ± gap/2) or on the inner arc (both ends at radius r̄R).
        let mut interface = 0;
        for e in 0..t.edges.len() {
            let [Some(f0), Some(f1)] = t.edge_faces[e] else {
                continue;
            };
            if d.top_coverage[f0] == d.top_coverage[f1] {
                continue;
            }
            interface += 1;
            let [p, q] = t.edges[e].map(|v| m.vertices[v]);
            let on_arc = [p, q]
                .iter()
                .all(|x| (x[0].hypot(x[1]) - c.inner_ratio * R).abs() < 1e-9);
            let on_side = (0..c.count).any(|i| {
                [-0.5, 0.5].iter().any(|s| {
                    let a = c.gap_center(i) + s * c.gap_rad;
                    let (u, w) = (a.cos(), a.sin());
                    [p, q]
                        .iter()
                        .all(|x| (x[0] * w - x[1] * u).abs() < 1e-9 && x[0] * u + x[1] * w > 0.0)
                })
            });
            assert!(
                on_arc || on_side,
                "edge {e} between coverage classes is not on a cut"
            );
        }
        assert!(interface > 0);

        // Uncovered faces are inside a gap: all corners within its angular span and radius.
        for f in 0..m.faces.len() {
            if d.top_coverage[f] != 0.0 {
                continue;
            }
            let inside_some = (0..c.count).any(|i| {
                m.face_points(f).iter().all(|p| {
                    let dt = (p[1].atan2(p[0]) - c.gap_center(i) + PI).rem_euclid(TAU) - PI;
                    let r = p[0].hypot(p[1]);
                    dt.abs() <= 0.5 * c.gap_rad + 1e-9
                        && r >= c.inner_ratio * R * (1.0 - 0.05)
                        && r <= R * (1.0 + 1e-12)
                })
            });
            assert!(inside_some, "uncovered face {f} is not inside a gap");
        }
    }
}

#[test]
fn gaps_across_the_angle_wrap_and_single_gap() {
    for c in [
        WedgeCuts {
            count: 5,
            gap_rad: 0.5,
            inner_ratio: 0.25,
            phase_rad: -PI,
        },
        WedgeCuts {
            count: 1,
            gap_rad: 4.0,
            inner_ratio: 0.5,
            phase_rad: 1e3,
        },
    ] {
        let d = disc_mesh(R, 1.0, Some(&c)).unwrap();
        check_topology(&d.mesh);
        let exact = PI * R * R * (1.0 - c.cut_fraction());
        let rel = (d.top_area() - exact).abs() / exact;
        assert!(rel < 1e-2, "covered area error {rel}");
        assert!(d.mesh.min_angle_deg() > MIN_ANGLE_AFTER_EAR_SPLIT_DEG);
    }
}

#[test]
fn zero_gap_count_is_an_uncut_disc() {
    let c = WedgeCuts { count: 0, ..cuts() };
    assert_eq!(
        disc_mesh(R, 2.0, Some(&c)).unwrap(),
        disc_mesh(R, 2.0, None).unwrap()
    );
}

#[test]
fn deterministic() {
    let a = disc_mesh(R, 0.8, Some(&cuts())).unwrap();
    let b = disc_mesh(R, 0.8, Some(&cuts())).unwrap();
    assert_eq!(a, b);
    let a = disc_mesh(R, 0.8, None).unwrap();
    let b = disc_mesh(R, 0.8, None).unwrap();
    assert_eq!(a, b);
}

#[test]
fn narrow_features_stay_well_shaped() {
    // Thin petals near a small inner radius: the cut lines are graded, so no sliver appears.
    for c in [
        WedgeCuts {
            count: 6,
            gap_rad: 0.8,
            inner_ratio: 0.05,
            phase_rad: 0.0,
        },
        WedgeCuts {
            count: 40,
            gap_rad: 0.13,
            inner_ratio: 0.3,
            phase_rad: 0.0,
        },
    ] {
        let d = disc_mesh(R, 1.0, Some(&c)).unwrap();
        check_topology(&d.mesh);
        assert!(
            d.mesh.min_angle_deg() > MIN_ANGLE_AFTER_EAR_SPLIT_DEG,
            "min angle {}",
            d.mesh.min_angle_deg()
        );
    }
}

fn err(r: f64, edge: f64, c: Option<WedgeCuts>) -> MeshError {
    disc_mesh(r, edge, c.as_ref()).expect_err("should be rejected")
}

#[test]
fn validation_errors() {
    use MeshError::*;
    assert!(matches!(
        err(0.0, 1.0, None),
        InvalidParameter {
            name: "radius_mm",
            ..
        }
    ));
    assert!(matches!(
        err(-1.0, 1.0, None),
        InvalidParameter {
            name: "radius_mm",
            ..
        }
    ));
    assert!(matches!(
        err(f64::NAN, 1.0, None),
        InvalidParameter {
            name: "radius_mm",
            ..
        }
    ));
    assert!(matches!(
        err(f64::INFINITY, 1.0, None),
        InvalidParameter { .. }
    ));
    assert!(matches!(
        err(R, 0.0, None),
        InvalidParameter {
            name: "edge_mm",
            ..
        }
    ));
    assert!(matches!(
        err(R, -2.0, None),
        InvalidParameter {
            name: "edge_mm",
            ..
        }
    ));
    assert!(matches!(
        err(R, f64::NAN, None),
        InvalidParameter {
            name: "edge_mm",
            ..
        }
    ));
    assert!(matches!(
        err(R, 21.0, None),
        InvalidParameter {
            name: "edge_mm",
            ..
        }
    ));
    assert!(matches!(err(R, 0.02, None), TooManyFaces { .. }));

    let c = cuts();
    let with = |f: &dyn Fn(&mut WedgeCuts)| {
        let mut c = c;
        f(&mut c);
        Some(c)
    };
    assert!(matches!(
        err(R, 1.0, with(&|c| c.gap_rad = 0.0)),
        InvalidCuts(_)
    ));
    assert!(matches!(
        err(R, 1.0, with(&|c| c.gap_rad = -0.1)),
        InvalidCuts(_)
    ));
    assert!(matches!(
        err(R, 1.0, with(&|c| c.gap_rad = f64::NAN)),
        InvalidCuts(_)
    ));
    assert!(matches!(
        err(R, 1.0, with(&|c| c.gap_rad = TAU / 8.0)),
        InvalidCuts(_)
    ));
    assert!(matches!(
        err(R, 1.0, with(&|c| c.gap_rad = 1.0)),
        InvalidCuts(_)
    ));
    assert!(matches!(
        err(R, 1.0, with(&|c| c.inner_ratio = 0.0)),
        InvalidCuts(_)
    ));
    assert!(matches!(
        err(R, 1.0, with(&|c| c.inner_ratio = 1.0)),
        InvalidCuts(_)
    ));
    assert!(matches!(
        err(R, 1.0, with(&|c| c.inner_ratio = 1.5)),
        InvalidCuts(_)
    ));
    assert!(matches!(
        err(R, 1.0, with(&|c| c.phase_rad = f64::INFINITY)),
        InvalidCuts(_)
    ));
    // Gap 0.4 mm wide at the rim with edge 1 mm.
    let e = err(R, 1.0, with(&|c| c.gap_rad = 0.02));
    assert!(matches!(e, FeatureTooSmall { .. }));
    assert!(e.to_string().contains("gap"), "{e}");
    // Petal 0.4 mm wide at the rim.
    let e = err(R, 1.0, with(&|c| c.gap_rad = TAU / 8.0 - 0.02));
    assert!(matches!(e, FeatureTooSmall { .. }));
    assert!(e.to_string().contains("petal"), "{e}");
    // Gaps 0.2 mm deep.
    let e = err(R, 1.0, with(&|c| c.inner_ratio = 0.99));
    assert!(matches!(e, FeatureTooSmall { .. }));
    assert!(e.to_string().contains("deep"), "{e}");
}

#[test]
fn moderate_size_mesh() {
    // ≈ 15k faces; timing is reported by `cargo run --release --example mesh_stats`.
    let d = disc_mesh(R, 0.45, Some(&cuts())).unwrap();
    assert!(d.mesh.faces.len() > 12_000 && d.mesh.faces.len() < 19_000);
    check_topology(&d.mesh);
}
