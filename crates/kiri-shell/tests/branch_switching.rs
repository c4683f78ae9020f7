//! Branch switching: past the bifurcation of the axisymmetric cap of a thin uniform disc
//! (R/h = 50, ν = 0.5, κ̄R²/h ≈ 4.60), stepping along the critical eigenvector and
//! minimizing finds the k = 2 branch, stable and lower in energy than the (unstable)
//! symmetric branch at the same κ0; followed down, it rejoins the symmetric branch between
//! the bifurcation and where it was found (its end bisected to 1e-4).

use kiri_shell::design::Design;
use kiri_shell::stability::branches::{trace_branches, BranchSettings};

#[test]
fn switching_at_the_bifurcation_finds_the_k2_branch() {
    let d: Design = serde_json::from_str(
        r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
            "layer":{"thickness_mm":0.4,"youngs_kpa":300,"poisson":0.5},
            "kappa0_per_mm":0.005,"mesh":{"edge_mm":1.5}}"#,
    )
    .unwrap();
    let scale = 0.4 / 400.0; // h/R²: κ0 = scale · (κ̄R²/h)
    let settings = BranchSettings {
        from: 0.0,
        to: 6.0 * scale,
        intervals: 12,
        starts_at: vec![],
        modes: vec![],
        amplitude: 0.05,
        ..Default::default()
    };
    let r = trace_branches(&d, &settings).expect("branch study runs");
    // Caps and saddles this shallow (κ0R²/2 ≤ 1.2 mm, H/R ≤ 0.06) cannot pass through
    // themselves: every point is clean
    // (a check that the per-point intersection test skips the mesh's own adjacencies).
    assert!(r.points.iter().all(|p| p.self_intersections == 0));
    assert_eq!(r.bifurcations.len(), 1, "{:?}", r.bifurcations);
    let b = &r.bifurcations[0];
    assert_eq!(b.mode_k, 2);
    assert!(
        (b.param / scale - 4.60).abs() < 0.03 * 4.60,
        "bifurcation at κ̄R²/h = {}",
        b.param / scale
    );
    let switched = r
        .origins
        .iter()
        .position(|o| o.starts_with("branch switching"))
        .expect("a branch was found by switching");
    let sw: Vec<_> = r.points.iter().filter(|p| p.branch == switched).collect();
    assert!(!sw.is_empty());
    assert!(sw
        .iter()
        .all(|p| p.mode_k == 2 && p.stable && p.param > b.param));
    // Lower energy than the symmetric branch where both exist.
    let sym = r
        .origins
        .iter()
        .position(|o| o.starts_with("symmetric branch"));
    if let Some(sym) = sym {
        let mut compared = 0;
        for p in &sw {
            if let Some(q) = r
                .points
                .iter()
                .find(|q| q.branch == sym && (q.param - p.param).abs() < 1e-12)
            {
                assert!(
                    !q.stable,
                    "the symmetric branch is unstable past the bifurcation"
                );
                assert!(
                    p.energy < q.energy,
                    "k = 2 below the symmetric branch at κ0 = {}",
                    p.param
                );
                compared += 1;
            }
        }
        assert!(compared > 0);
    }
    // Followed down, the switched k = 2 branch rejoins the symmetric one at the pitchfork:
    // it stops being two-fold between the bifurcation and the grid point where it was
    // found, and that end is bisected to 1e-4 (relative).
    let first = sw.iter().map(|p| p.param).fold(f64::INFINITY, f64::min);
    let down = r
        .ends
        .iter()
        .find(|e| e.branch == switched && e.beyond < e.last)
        .expect("the k = 2 branch ends below where it was found");
    assert_eq!(down.mode_k, 2);
    assert!(
        down.last > b.param && down.last <= first,
        "end {down:?}, bifurcation {}, first point {first}",
        b.param
    );
    assert!(down.last - down.beyond <= 1e-4 * first, "{down:?}");
    assert_eq!(down.beyond_state, "mode k = 0", "{down:?}");
}
