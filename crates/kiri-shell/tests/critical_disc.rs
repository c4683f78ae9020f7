//! Free thin disc with isotropic natural curvature κ̄ (R/h = 50): the axisymmetric cap loses
//! stability to the k = 2 mode at κ̄R²/h ≈ 4.60 (ν = 0.5) and ≈ 5.62 (ν = 0.3)
//! (shallow Föppl–von Kármán plates; docs/verification.md). Asserted to 3%. The layer is
//! St Venant–Kirchhoff, set explicitly (the default is neo-Hookean): the closed form is
//! small-strain plate theory, which that law integrates exactly through the thickness.

use kiri_shell::design::Design;
use kiri_shell::stability::critical::{find_critical, CriticalSettings};

fn disc(nu: f64) -> Design {
    serde_json::from_str(&format!(
        r#"{{"kind":"uniform","material_law":"stvk","domain":{{"disc":{{"radius_mm":20}}}},
            "layer":{{"thickness_mm":0.4,"youngs_kpa":300,"poisson":{nu}}},
            "kappa0_per_mm":0.001,"mesh":{{"edge_mm":1.0}}}}"#
    ))
    .unwrap()
}

#[test]
fn thin_disc_loses_axisymmetry_at_closed_form_curvature() {
    for (nu, expected) in [(0.5, 4.60), (0.3, 5.62)] {
        let c =
            find_critical(&disc(nu), &CriticalSettings::default()).expect("critical point found");
        let k = c.critical_dimensionless.unwrap();
        eprintln!(
            "ν = {nu}: κ̄R²/h = {k:.4} (expected {expected}), mode k = {}, {} samples, {:.1} s",
            c.mode_k,
            c.samples.len(),
            c.wall_s
        );
        assert_eq!(c.mode_k, 2, "critical mode");
        assert!(
            (k - expected).abs() <= 0.03 * expected,
            "κ̄R²/h = {k} vs {expected}"
        );
    }
}
