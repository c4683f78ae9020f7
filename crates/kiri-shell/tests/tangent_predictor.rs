//! The continuation's tangent predictor (`solver.continuation.predictor: tangent`) starts
//! each step from `x − Δλ H⁻¹ ∂g/∂λ` instead of the secant: it changes the path Newton
//! takes, not where it ends. On the 20-gap disc across its loss of symmetry (1548 faces)
//! and on the thin uniform disc past its pitchfork, both predictors reach the same stable
//! state: the same rim mode, energies equal to the solver's tolerance (the residual is
//! 1e-8 of the flat state's, so the energy differs by far less than 1e-8 relative).

use kiri_shell::design::Design;
use kiri_shell::solve::continuation::Predictor;

fn run(json: &str, predictor: Predictor) -> kiri_shell::forward::Summary {
    let mut d: Design = serde_json::from_str(json).unwrap();
    d.solver_mut().continuation.predictor = predictor;
    kiri_shell::forward::simulate(&d, &mut |_| {})
        .unwrap()
        .summary()
}

#[test]
fn the_tangent_predictor_reaches_the_same_states() {
    let designs = [
        r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.18,
            "pattern":{"n_c":20,"gap_rad":0.113,"inner_ratio":0.3},"mesh":{"edge_mm":1.5}}"#,
        r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
            "layer":{"thickness_mm":0.4,"youngs_kpa":300,"poisson":0.5},
            "kappa0_per_mm":0.006,"mesh":{"edge_mm":1.5}}"#,
    ];
    for json in designs {
        let secant = run(json, Predictor::Secant);
        let tangent = run(json, Predictor::Tangent);
        assert!(secant.stable && tangent.stable);
        assert_eq!(secant.mode_k, tangent.mode_k);
        assert!(
            (secant.energy - tangent.energy).abs() <= 1e-8 * secant.energy.abs(),
            "secant {} and tangent {} kPa·mm³",
            secant.energy,
            tangent.energy
        );
    }
}
