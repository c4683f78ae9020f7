//! The closed-form laminate estimate of an uncut disc (classical laminate plate theory on
//! the model's own layers): the equibiaxial interface strain ε₀ and curvature κ that
//! minimize the small-strain energy of the layers with their rest strains, and the
//! spherical cap of that curvature.
//!
//! In each layer ([`LayerLaw`]) the small-strain mixed strain is isotropic,
//! `m(z) = p (ε₀ − zκ) + q − z r`, with energy `(2μ + 2Λ) m²` per volume (`2μ + 2Λ` is the
//! biaxial modulus `E/(1 − ν)`); minimizing `Σ ∫ (2μ + 2Λ) m² dz` over `(ε₀, κ)` is a 2 × 2
//! linear system. For a bilayer this is Timoshenko's bimetal formula in plate form
//! ([`crate::analysis::bilayer_curvature`]) to first order in λ − 1; for a uniform
//! layer it gives κ = κ0.
//!
//! Error regime: exact for the linearized plate with the Gaussian curvature's membrane
//! coupling neglected, so it is the small-load limit of the shell. The coupling flattens
//! the cap's centre by a relative amount that grows as `η²`, `η = |κ| R²/h` (h the laminate
//! thickness); past the axisymmetric state's loss of stability (η ≈ 4–6, k = 2) the estimate
//! does not describe the disc at all. [`CLT_ERROR_COEFFICIENT`] gives the measured size.

use crate::design::{Design, Domain};
use crate::energy::layer_law::LayerLaw;

/// Relative height error of the estimate against the axisymmetric shell, divided by `η²`
/// (`η = |κ|R²/h`), at small η: 0.0542 for a uniform disc (ν = 0.45,
/// `reduced::clt::tests::membrane_error_grows_as_eta_squared`), 0.055 ± 0.001 for the
/// paper-vhb bilayer at 0.6 ≤ η ≤ 1.2; rounded up.
pub const CLT_ERROR_COEFFICIENT: f64 = 0.06;

/// For a bilayer, the relative height error from linearizing the prestrain and the
/// thinning, per unit `λ − 1`: the CLT-vs-axisymmetric difference at λ = 1.0005 (η = 0.06,
/// membrane part 2e-4) is −4.2e-4, 0.85 (λ − 1); rounded up.
pub const CLT_LINEARIZATION_COEFFICIENT: f64 = 1.0;

/// The laminate estimate of an uncut disc at its load.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CltEstimate {
    /// Natural curvature κ (1/mm), positive when the cap's concave side faces `+z` (the
    /// top layer's side).
    pub curvature_per_mm: f64,
    /// Equibiaxial strain of the reference surface (the bonded interface), dimensionless.
    pub interface_strain: f64,
    /// Cap height `(1 − cos(|κ| s))/|κ|` over the meridian length `s = R √(1 + 2ε₀)` (mm).
    pub height_mm: f64,
    /// `η = |κ| R²/h`: the membrane-coupling parameter (dimensionless).
    pub eta: f64,
    /// Laminate thickness h in the bonded state (mm).
    pub thickness_mm: f64,
    /// Estimated relative error of the height against the axisymmetric shell,
    /// [`CLT_ERROR_COEFFICIENT`]·η² (+ [`CLT_LINEARIZATION_COEFFICIENT`]·(λ − 1) for a
    /// bilayer); meaningless past the loss of axisymmetry (η ≈ 4–6).
    pub estimated_relative_error: f64,
}

/// `(ε₀, κ)` minimizing the small-strain energy of `layers` (see the module docs).
pub fn laminate_strain_curvature(layers: &[LayerLaw]) -> (f64, f64) {
    // U = Σ M_k ∫ (p(ε − zκ) + q − zr)² dz, M_k = 2μ + 2Λ; ∂U/∂ε = ∂U/∂κ = 0.
    let (mut a, mut b, mut d, mut f, mut g) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for l in layers {
        let m = 2.0 * l.mu + 2.0 * l.lame;
        let (z0, z1, z2) = l.moments();
        let p = l.p;
        a += m * p * p * z0;
        b += m * p * p * z1;
        d += m * p * p * z2;
        // Load terms: ∫ p (q − zr) dz and ∫ p z (q − zr) dz.
        f += m * p * (l.q * z0 - l.r * z1);
        g += m * p * (l.q * z1 - l.r * z2);
    }
    // [a, −b; −b, d] [ε; κ] = [−f; g].
    let det = a * d - b * b;
    let eps = (-f * d + b * g) / det;
    let kappa = (a * g - b * f) / det;
    (eps, kappa)
}

impl CltEstimate {
    /// The estimate for `design` (an uncut bilayer disc or a uniform disc) at its load;
    /// `None` for a cut design or a strip (no axisymmetric laminate state to estimate).
    pub fn of(design: &Design) -> Option<CltEstimate> {
        let radius = match design {
            Design::Bilayer(b) if b.pattern.n_c == 0 => b.radius_mm,
            Design::Uniform(u) => match u.domain {
                Domain::Disc { radius_mm } => radius_mm,
                Domain::Strip { .. } => return None,
            },
            _ => return None,
        };
        design.validate().ok()?;
        let layers: Vec<LayerLaw> = crate::scene::layer_laws(design, design.param())
            .into_iter()
            .map(|(l, _)| l)
            .collect();
        let (eps, kappa) = laminate_strain_curvature(&layers);
        let h: f64 = layers.iter().map(|l| l.z1 - l.z0).sum();
        let s = radius * (1.0 + 2.0 * eps).max(0.0).sqrt();
        let k = kappa.abs();
        let height = if k * s < 1e-8 {
            0.5 * k * s * s
        } else {
            (1.0 - (k * s).min(std::f64::consts::PI).cos()) / k
        };
        let eta = k * radius * radius / h;
        Some(CltEstimate {
            curvature_per_mm: kappa,
            interface_strain: eps,
            height_mm: height,
            eta,
            thickness_mm: h,
            estimated_relative_error: CLT_ERROR_COEFFICIENT * eta * eta
                + match design {
                    Design::Bilayer(b) => CLT_LINEARIZATION_COEFFICIENT * (b.lambda - 1.0).abs(),
                    Design::Uniform(_) => 0.0,
                },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::prestretched_bilayer_curvature;

    fn paper_uncut(lambda: f64) -> Design {
        serde_json::from_str(&format!(
            r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":{lambda}}}"#
        ))
        .unwrap()
    }

    /// The plate solve is Timoshenko's bimetal formula (mismatch 1 − 1/λ, bottom layer
    /// thinned by λ²) to first order in λ − 1: the relative difference falls linearly.
    #[test]
    fn small_prestretch_is_timoshenko() {
        let (b, t) = crate::design::material::paper_vhb();
        let rel = |lam: f64| {
            let k = CltEstimate::of(&paper_uncut(lam)).unwrap().curvature_per_mm;
            let tim = prestretched_bilayer_curvature(&b, &t, lam);
            (k.abs() - tim.abs()).abs() / tim.abs()
        };
        let (r1, r2) = (rel(1.01), rel(1.001));
        assert!(r1 < 0.05 && r2 < 5e-3, "{r1} {r2}");
        assert!((r1 / r2 - 10.0).abs() < 1.5, "first order: {r1} / {r2}");
    }

    /// A uniform layer with natural curvature κ0 has κ = κ0 and no interface strain.
    #[test]
    fn uniform_layer_keeps_its_natural_curvature() {
        let d: Design = serde_json::from_str(
            r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
                "layer":{"thickness_mm":2.1,"youngs_kpa":300,"poisson":0.45},
                "kappa0_per_mm":0.001}"#,
        )
        .unwrap();
        let c = CltEstimate::of(&d).unwrap();
        assert!((c.curvature_per_mm - 0.001).abs() < 1e-15, "{c:?}");
        assert!(c.interface_strain.abs() < 1e-15);
    }

    /// The membrane (Gaussian-curvature) correction the estimate neglects is quadratic in
    /// `η`: for a uniform disc, (H_CLT − H_axisym)/H_axisym over η² is the same constant at
    /// η = 0.019 and 0.095 (within 2%), and below [`CLT_ERROR_COEFFICIENT`].
    #[test]
    fn membrane_error_grows_as_eta_squared() {
        let ratio = |k0: f64| {
            let d: Design = serde_json::from_str(&format!(
                r#"{{"kind":"uniform","domain":{{"disc":{{"radius_mm":20}}}},
                    "layer":{{"thickness_mm":2.1,"youngs_kpa":300,"poisson":0.45}},
                    "kappa0_per_mm":{k0}}}"#
            ))
            .unwrap();
            let c = CltEstimate::of(&d).unwrap();
            let m = crate::reduced::axisym::Axisym::new(&d, 32, 1.0).unwrap();
            let h = m.solve().unwrap().height_mm();
            (c.height_mm / h - 1.0) / (c.eta * c.eta)
        };
        let (a, b) = (ratio(0.0001), ratio(0.0005));
        println!("(H_CLT/H - 1)/eta^2 = {a:.5} (eta 0.019), {b:.5} (eta 0.095)");
        assert!((a / b - 1.0).abs() < 0.02, "{a} vs {b}");
        assert!(a > 0.0 && a < CLT_ERROR_COEFFICIENT, "{a}");
    }
}
