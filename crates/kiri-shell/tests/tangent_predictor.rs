//! The continuation's predictor and its stall rule change the path Newton takes, not where
//! it ends. The default tangent predictor starts each step from `x − Δλ H⁻¹ ∂g/∂λ`, the
//! secant from the extrapolation of the last two equilibria; the stall rule
//! (`stall_iterations`) abandons a creeping solve and shortens its step. On the 20-gap disc
//! across its loss of symmetry (1548 faces) and on the thin uniform disc past its pitchfork,
//! all three settings reach the same stable state: the same rim mode, energies equal to the
//! solver's tolerance (the residual is 1e-8 of the flat state's, so the energy differs by
//! far less than 1e-8 relative).

use kiri_shell::design::Design;
use kiri_shell::solve::continuation::{ContinuationSettings, Predictor};

fn run(json: &str, settings: ContinuationSettings) -> kiri_shell::forward::Summary {
    let mut d: Design = serde_json::from_str(json).unwrap();
    d.solver_mut().continuation = settings;
    kiri_shell::forward::simulate(&d, &mut |_| {})
        .unwrap()
        .summary()
}

#[test]
fn predictors_and_the_stall_rule_reach_the_same_states() {
    let designs = [
        r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.18,
            "pattern":{"n_c":20,"gap_rad":0.113,"inner_ratio":0.3},"mesh":{"edge_mm":1.5}}"#,
        r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
            "layer":{"thickness_mm":0.4,"youngs_kpa":300,"poisson":0.5},
            "kappa0_per_mm":0.006,"mesh":{"edge_mm":1.5}}"#,
    ];
    let variants = [
        (
            "secant",
            ContinuationSettings {
                predictor: Predictor::Secant,
                ..Default::default()
            },
        ),
        (
            "no stall rule",
            ContinuationSettings {
                stall_iterations: 0,
                ..Default::default()
            },
        ),
    ];
    for json in designs {
        let default = run(json, ContinuationSettings::default());
        assert!(default.stable);
        for (name, settings) in &variants {
            let other = run(json, settings.clone());
            assert!(other.stable, "{name}: not stable");
            assert_eq!(default.mode_k, other.mode_k, "{name}: rim mode");
            assert!(
                (default.energy - other.energy).abs() <= 1e-8 * default.energy.abs(),
                "default {} and {name} {} kPa·mm³",
                default.energy,
                other.energy
            );
        }
    }
}
