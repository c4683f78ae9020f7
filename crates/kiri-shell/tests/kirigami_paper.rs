//! The paper's kirigami disc (paper-vhb, R = 20 mm, n_c = 10, r̄ = 0.4, dθ = 0.1) followed by
//! continuation from the flat state to λ = 1.05, 1.15, 1.25 (coarse mesh, edge 1.5 mm).

use kiri_shell::design::Design;
use kiri_shell::forward::simulate;

fn paper_disc(lambda: f64) -> Design {
    let d: Design = serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb",
            "pattern":{{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4}},"lambda":{lambda},
            "mesh":{{"edge_mm":1.5}}}}"#
    ))
    .unwrap();
    d.validate().unwrap();
    d
}

#[test]
fn paper_alpha_is_0_134() {
    let Design::Bilayer(b) = paper_disc(1.05) else {
        unreachable!()
    };
    let a = b.pattern.alpha().unwrap();
    assert!((a - 0.134).abs() < 5e-4, "α = {a}");
}

#[test]
fn paper_kirigami_disc_converges_by_continuation() {
    let mut heights = Vec::new();
    for lambda in [1.05, 1.15, 1.25] {
        let sim = simulate(&paper_disc(lambda), &mut |_| {})
            .unwrap_or_else(|e| panic!("λ = {lambda}: {e}"));
        let last = &sim.continuation.last;
        // Converged to the tolerance, on the minimizer the inertia certifies.
        assert!(last.residual <= 1e-8 * last.residual_reference || last.residual < 1e-6);
        assert_eq!(
            sim.inertia.negative, 0,
            "λ = {lambda}: a minimizer has no negative eigenvalue"
        );
        let m = sim.metrics.as_ref().unwrap();
        eprintln!(
            "λ = {lambda}: H/R = {:.4}, mode k = {}",
            m.height_mm / 20.0,
            m.mode_k
        );
        heights.push((lambda, m.height_mm / 20.0, m.mode_k));
    }
    // At λ = 1.05 the composite is an n_c-fold symmetric cup (no k ≥ 2 rim mode above 1% R)
    // whose height lies between the flat disc and a hemisphere.
    let (_, h105, k105) = heights[0];
    assert_eq!(k105, 0);
    assert!(h105 > 0.05 && h105 < 1.0);
    // The cup deepens from 1.05 to 1.15.
    assert!(heights[1].1 > h105);
}
