//! Closed-form laminate and material references used to validate the shell solver.

/// Curvature (1/mm) of a free bilayer plate with an equibiaxial mismatch strain —
/// Timoshenko's (1925) bimetal formula in plate form:
///
/// `κ = 6ε(1+m)² / (h·[3(1+m)² + (1+mn)(m² + 1/(mn))])`,
/// with `m = h1/h2`, `n = M1/M2`, biaxial moduli `M = E/(1−ν)`, `h = h1 + h2`.
///
/// * `h1`, `h2`: layer thicknesses (mm), both > 0;
/// * `e1`, `e2`: Young's moduli (kPa; only their ratio matters);
/// * `nu1`, `nu2`: Poisson ratios (dimensionless, < 1);
/// * `eps`: equibiaxial mismatch strain (dimensionless), `ε = ε₂* − ε₁*`, the natural
///   (stress-free) strain of layer 2 minus that of layer 1.
///
/// Sign: `κ` has the sign of `ε`, and the bilayer always bends toward the shorter layer
/// (the centre of curvature lies on its side): for `ε > 0` layer 1 is the shorter one
/// and `κ > 0` means concave on the layer-1 side. The magnitude is symmetric under
/// swapping the layers (`m → 1/m`, `n → 1/n`).
pub fn bilayer_curvature(h1: f64, e1: f64, nu1: f64, h2: f64, e2: f64, nu2: f64, eps: f64) -> f64 {
    let m = h1 / h2;
    let n = (e1 / (1.0 - nu1)) / (e2 / (1.0 - nu2));
    let h = h1 + h2;
    let opm2 = (1.0 + m) * (1.0 + m);
    6.0 * eps * opm2 / (h * (3.0 * opm2 + (1.0 + m * n) * (m * m + 1.0 / (m * n))))
}

/// Curvature magnitude (1/mm) of the free bilayer whose `bottom` layer is prestretched
/// equibiaxially by `lambda` and bonded to the unstretched `top`: [`bilayer_curvature`] with
/// the mismatch `1 − 1/λ` and the bottom layer thinned to `h/λ²` (incompressible stretch).
pub fn prestretched_bilayer_curvature(
    bottom: &crate::design::LayerSpec,
    top: &crate::design::LayerSpec,
    lambda: f64,
) -> f64 {
    bilayer_curvature(
        bottom.thickness_mm / (lambda * lambda),
        bottom.youngs_kpa,
        bottom.poisson,
        top.thickness_mm,
        top.youngs_kpa,
        top.poisson,
        1.0 - 1.0 / lambda,
    )
    .abs()
}

/// Small-strain Young's modulus (kPa) and Poisson ratio (dimensionless) of a compressible
/// Mooney–Rivlin solid `W = C1(Ī₁−3) + C2(Ī₂−3) + (J−1)²/D1`.
///
/// * `c1_kpa`, `c2_kpa`: Mooney–Rivlin constants (kPa);
/// * `d1_per_mpa`: compressibility D1 (1/MPa).
///
/// Shear modulus `G = 2(C1 + C2)` (kPa), bulk modulus `K = 2/D1` (MPa, converted to kPa),
/// `ν = (3K − 2G)/(6K + 2G)`, `E = 2G(1 + ν)`. Returns `(E_kPa, ν)`.
pub fn mooney_rivlin_small_strain(c1_kpa: f64, c2_kpa: f64, d1_per_mpa: f64) -> (f64, f64) {
    const KPA_PER_MPA: f64 = 1000.0;
    let g = 2.0 * (c1_kpa + c2_kpa);
    let k = 2.0 / d1_per_mpa * KPA_PER_MPA;
    let nu = (3.0 * k - 2.0 * g) / (6.0 * k + 2.0 * g);
    (2.0 * g * (1.0 + nu), nu)
}

/// Height (mm) of a spherical cap of uniform curvature `kappa0` (1/mm) over a disc of
/// radius `radius` (mm) in the shallow, membrane-free limit: `κ0 R²/2`.
pub fn uniform_disc_cap_height(kappa0: f64, radius: f64) -> f64 {
    0.5 * kappa0 * radius * radius
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn equal_layers_give_three_eps_over_two_h() {
        let (h1, h2, eps) = (0.4, 0.4, 0.03);
        let k = bilayer_curvature(h1, 200.0, 0.3, h2, 200.0, 0.3, eps);
        assert_relative_eq!(k, 1.5 * eps / (h1 + h2), max_relative = 1e-14);
        // n = 1 through different (E, ν) with equal biaxial modulus E/(1−ν).
        let k = bilayer_curvature(h1, 140.0, 0.3, h2, 100.0, 0.5, eps);
        assert_relative_eq!(k, 1.5 * eps / (h1 + h2), max_relative = 1e-14);
    }

    #[test]
    fn symmetric_under_layer_swap_and_odd_in_eps() {
        let (h1, e1, nu1, h2, e2, nu2, eps) = (0.3, 115.5, 0.49, 0.7, 445.8, 0.35, 0.05);
        let a = bilayer_curvature(h1, e1, nu1, h2, e2, nu2, eps);
        let b = bilayer_curvature(h2, e2, nu2, h1, e1, nu1, eps);
        assert_relative_eq!(a, b, max_relative = 1e-13);
        assert!(a > 0.0);
        assert_relative_eq!(
            bilayer_curvature(h1, e1, nu1, h2, e2, nu2, -eps),
            -a,
            max_relative = 1e-15
        );
    }

    #[test]
    fn thin_film_limit_is_stoney() {
        // h1 ≪ h2: κ → 6 M1 h1 ε / (M2 h2²).
        let (h1, h2, eps) = (1e-5, 1.0, 0.01);
        let (m1, m2) = (300.0 / (1.0 - 0.25), 100.0 / (1.0 - 0.4));
        let k = bilayer_curvature(h1, 300.0, 0.25, h2, 100.0, 0.4, eps);
        assert_relative_eq!(k, 6.0 * m1 * h1 * eps / (m2 * h2 * h2), max_relative = 1e-3);
    }

    #[test]
    fn mooney_rivlin_reference_materials() {
        let (e, nu) = mooney_rivlin_small_strain(4.84, 14.536, 0.96);
        assert_relative_eq!(e, 115.5, max_relative = 1e-3);
        assert_relative_eq!(nu, 0.491, max_relative = 1e-3);
        let (e, nu) = mooney_rivlin_small_strain(4.00, 78.7152, 4.1082);
        assert_relative_eq!(e, 445.8, max_relative = 1e-3);
        assert_relative_eq!(nu, 0.347, max_relative = 2e-3);
        // Incompressible limit: ν → 1/2, E → 3G.
        let (e, nu) = mooney_rivlin_small_strain(1.0, 2.0, 1e-12);
        assert_relative_eq!(nu, 0.5, max_relative = 1e-9);
        assert_relative_eq!(e, 18.0, max_relative = 1e-9);
    }

    #[test]
    fn cap_height() {
        assert_relative_eq!(
            uniform_disc_cap_height(0.02, 10.0),
            1.0,
            max_relative = 1e-15
        );
    }
}
