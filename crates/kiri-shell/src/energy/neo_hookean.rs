//! The layer-integrated energy of one face for compressible neo-Hookean layers, as a
//! function of its six strain measures `s = (a₀, a₁, a₂, B₀, B₁, B₂)` (see
//! [`super::face_quadratic`] for their meaning).
//!
//! At height `z` in a layer the (mixed) right Cauchy–Green tensor relative to the layer's
//! rest state is `C(z) = I + 2 M(z)`, with `M(z)` the layer strain of [`LayerLaw`]; it is
//! affine in `s`: `C = c₀ I + Σₘ sₘ Dₘ`. The density (kPa) is the 2D compressible
//! neo-Hookean
//!
//! ```text
//! W = μ/2 (tr C − 2 − ln det C) + Λ/8 (ln det C)²,
//! ```
//!
//! with the same μ and plane-stress Lamé Λ as the St Venant–Kirchhoff law, so that both
//! agree to second order in the strain (`W ≈ μ tr M² + Λ/2 (tr M)²`). Unlike St
//! Venant–Kirchhoff, whose compressive stress peaks at a stretch of 1/√3 and vanishes at
//! 0 (an element can collapse at little cost), the `ln det C` terms resist compression more
//! and more steeply; below [`DET_FLOOR`] the logarithm is continued by its Taylor polynomial so
//! that the energy is finite everywhere. Integrated through each layer by 4-point
//! Gauss–Legendre quadrature (the integrand is not a polynomial in z).

use super::face_quadratic::mixed_basis;
use super::layer_law::{strain_parts, LayerLaw, Mat2};
use super::midedge_face::DegenerateFace;

/// Gauss–Legendre nodes and weights on [−1, 1], 4 points (exact to degree 7).
const GAUSS: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];

/// One face's neo-Hookean layers: reference geometry and the layers present.
#[derive(Clone, Debug)]
pub struct FaceNeoHookean {
    /// `ā⁻¹·Eₘ`: the mixed tensor of each edge-value basis form (1/mm²).
    basis: [Mat2; 3],
    /// Reference area (mm²).
    area: f64,
    /// Layers with their weights (coverage fraction).
    layers: Vec<(LayerLaw, f64)>,
}

/// Energy (kPa·mm³), gradient in `s` and, if asked, its 6×6 Hessian.
pub type StrainDerivatives = (f64, [f64; 6], Option<[[f64; 6]; 6]>);

/// Below this `det C` (an area ratio of 0.1 to the layer's rest state) `ln det C` is continued
/// by its second-order Taylor polynomial: the energy stays C² and finite for every state, so
/// interpolated or overshooting trial states are admissible, while the barrier still rises
/// steeply. Physical minimizers stay far above it; `least_layer_det_c` in the summary
/// reports how close a solution came.
pub const DET_FLOOR: f64 = 1e-2;

/// `(L, L', L'')` of the continued logarithm `L(det)` (see [`DET_FLOOR`]).
#[inline]
pub(crate) fn log_det(det: f64) -> (f64, f64, f64) {
    if det >= DET_FLOOR {
        (det.ln(), 1.0 / det, -1.0 / (det * det))
    } else {
        let (e, t) = (DET_FLOOR, det - DET_FLOOR);
        (
            e.ln() + t / e - 0.5 * t * t / (e * e),
            1.0 / e - t / (e * e),
            -1.0 / (e * e),
        )
    }
}

#[inline]
fn trace_of_product(a: &Mat2, b: &Mat2) -> f64 {
    a[0][0] * b[0][0] + a[0][1] * b[1][0] + a[1][0] * b[0][1] + a[1][1] * b[1][1]
}

impl FaceNeoHookean {
    /// Builds the face energy for reference squared edge lengths `ref_l2` (mm²) and the
    /// layers present on the face, each with a weight in `[0, 1]`. `None` for a degenerate
    /// reference triangle.
    pub fn new(ref_l2: [f64; 3], layers: &[(LayerLaw, f64)]) -> Option<FaceNeoHookean> {
        let (basis, det) = mixed_basis(ref_l2)?;
        Some(FaceNeoHookean {
            basis,
            area: 0.5 * det.sqrt(),
            layers: layers.iter().copied().filter(|(_, w)| *w != 0.0).collect(),
        })
    }

    /// Energy at `s` (kPa·mm³); finite for every `s` (the `Result` matches [`super::face_law::FaceLaw`]).
    pub fn energy(&self, s: &[f64; 6]) -> Result<f64, DegenerateFace> {
        Ok(self.evaluate(s, false)?.0)
    }

    /// Energy, gradient in `s` and (if `want_hess`) the Hessian in `s`; never fails.
    pub fn evaluate(
        &self,
        s: &[f64; 6],
        want_hess: bool,
    ) -> Result<StrainDerivatives, DegenerateFace> {
        let mut e = 0.0;
        let mut g = [0.0; 6];
        let mut h = [[0.0; 6]; 6];
        let (a_part, b_part) = strain_parts(&self.basis, s);
        for (law, weight) in &self.layers {
            let half = 0.5 * (law.z1 - law.z0);
            let mid = 0.5 * (law.z1 + law.z0);
            for (xi, wq) in GAUSS {
                let z = mid + half * xi;
                let w = weight * self.area * half * wq;
                // C = c₀ I + p Σ sₘ Eₘ − 2 z p Σ s₃₊ₘ Eₘ (from C = I + 2(M0 − z M1)).
                let c = law.stretch(&a_part, &b_part, z);
                // det C and its derivatives (det is quadratic in s): ∂det/∂sₘ = tr(adj C·Dₘ),
                // ∂²det/∂sₘ∂sₙ = the polarization of det on (Dₘ, Dₙ).
                let det = c[0][0] * c[1][1] - c[0][1] * c[1][0];
                let adj = [[c[1][1], -c[0][1]], [-c[1][0], c[0][0]]];
                let mut dm = [[[0.0; 2]; 2]; 6];
                let mut tr_d = [0.0; 6];
                let mut det_d = [0.0; 6];
                for m in 0..6 {
                    let scale = if m < 3 { law.p } else { -2.0 * z * law.p };
                    dm[m] = self.basis[m % 3].map(|row| row.map(|v| v * scale));
                    tr_d[m] = dm[m][0][0] + dm[m][1][1];
                    det_d[m] = trace_of_product(&adj, &dm[m]);
                }
                let (l0, l1, l2) = log_det(det);
                let (mu, lame) = (law.mu, law.lame);
                e += w * (0.5 * mu * (c[0][0] + c[1][1] - 2.0 - l0) + 0.125 * lame * l0 * l0);
                for m in 0..6 {
                    let l_m = l1 * det_d[m];
                    g[m] += w * (0.5 * mu * (tr_d[m] - l_m) + 0.25 * lame * l0 * l_m);
                }
                if want_hess {
                    for m in 0..6 {
                        for n in m..6 {
                            let (x, y) = (&dm[m], &dm[n]);
                            let det_mn = x[0][0] * y[1][1] + y[0][0] * x[1][1]
                                - x[0][1] * y[1][0]
                                - y[0][1] * x[1][0];
                            let l_mn = l2 * det_d[m] * det_d[n] + l1 * det_mn;
                            let v = w
                                * (-0.5 * mu * l_mn
                                    + 0.25 * lame * (l1 * l1 * det_d[m] * det_d[n] + l0 * l_mn));
                            h[m][n] += v;
                            if n != m {
                                h[n][m] += v;
                            }
                        }
                    }
                }
            }
        }
        Ok((e, g, want_hess.then_some(h)))
    }
}

#[cfg(test)]
mod tests {
    use super::super::face_quadratic::FaceQuadratic;
    use super::*;

    fn laws() -> Vec<(LayerLaw, f64)> {
        // A prestretched bottom (exact law, λ = 1.2) and an unstretched top, as in the scene.
        let lam: f64 = 1.2;
        vec![
            (
                LayerLaw::new(
                    115.5,
                    0.49,
                    -1.0 / (lam * lam),
                    0.0,
                    lam * lam,
                    0.5 * (lam * lam - 1.0),
                    0.0,
                ),
                1.0,
            ),
            (LayerLaw::new(445.8, 0.347, 0.0, 1.1, 1.0, 0.0, 0.0), 0.7),
        ]
    }

    const REF_L2: [f64; 3] = [2.0, 1.3, 1.1];

    /// A state near `s̄` displaced by `eps` along a fixed direction.
    /// Both face laws for one unstretched layer on `REF_L2` (rest state = reference, no
    /// prestress).
    fn unstretched_pair() -> (FaceNeoHookean, FaceQuadratic) {
        let layers = vec![(LayerLaw::new(300.0, 0.45, -0.5, 0.5, 1.0, 0.0, 0.0), 1.0)];
        (
            FaceNeoHookean::new(REF_L2, &layers).unwrap(),
            FaceQuadratic::new(REF_L2, &layers).unwrap(),
        )
    }

    fn state(eps: f64) -> [f64; 6] {
        let dir = [0.3, -0.2, 0.25, 0.4, -0.1, 0.2];
        let mut s = [REF_L2[0], REF_L2[1], REF_L2[2], 0.0, 0.0, 0.0];
        for m in 0..6 {
            s[m] += eps * dir[m];
        }
        s
    }

    /// Small strains: the neo-Hookean energy tends to the St Venant–Kirchhoff one (same μ, Λ),
    /// relative difference O(strain): the ratio of the differences at two strain levels is
    /// about their ratio.
    #[test]
    fn small_strain_limit_is_st_venant_kirchhoff() {
        let (nh, sv) = unstretched_pair();
        let rel = |eps: f64| {
            let s = state(eps);
            let (a, b) = (nh.energy(&s).unwrap(), sv.energy(&s));
            (a - b).abs() / b
        };
        let (r1, r2) = (rel(1e-3), rel(1e-4));
        assert!(r1 < 1e-2, "relative difference {r1} at strain ~1e-3");
        assert!(
            (r1 / r2 - 10.0).abs() < 2.0,
            "first-order convergence: {r1} / {r2}"
        );
    }

    /// Asserts gradient and Hessian in `s` against central differences (step `step`) of
    /// energy and gradient, to `tol` relative.
    fn check_derivatives(nh: &FaceNeoHookean, s: [f64; 6], step: f64, tol: f64) {
        let (_, g, h) = nh.evaluate(&s, true).unwrap();
        let h = h.unwrap();
        for m in 0..6 {
            let (mut sp, mut sm) = (s, s);
            sp[m] += step;
            sm[m] -= step;
            let fd = (nh.energy(&sp).unwrap() - nh.energy(&sm).unwrap()) / (2.0 * step);
            assert!(
                (fd - g[m]).abs() <= tol * g[m].abs().max(1.0),
                "g[{m}] {} vs {fd}",
                g[m]
            );
            let (gp, gm) = (
                nh.evaluate(&sp, false).unwrap().1,
                nh.evaluate(&sm, false).unwrap().1,
            );
            for n in 0..6 {
                let fd = (gp[n] - gm[n]) / (2.0 * step);
                let scale = h[m][m].abs().max(h[n][n].abs()).max(1.0);
                assert!(
                    (fd - h[m][n]).abs() <= tol * scale,
                    "H[{m}][{n}] {} vs {fd}",
                    h[m][n]
                );
            }
        }
    }

    /// Gradient and Hessian in `s` against central differences of energy and gradient.
    #[test]
    fn strain_derivatives_match_central_differences() {
        let nh = FaceNeoHookean::new(REF_L2, &laws()).unwrap();
        check_derivatives(&nh, state(0.05), 1e-6, 1e-6);
    }

    /// Squashing a face costs more and more energy, far more than St Venant–Kirchhoff (whose
    /// compressive force falls once the stretch is below 1/√3), and stays finite and smooth
    /// through the continuation below `DET_FLOOR` (stretch 1/√10).
    #[test]
    fn squashing_costs_more_and_more() {
        let (nh, sv) = unstretched_pair();
        let squash = |t: f64| {
            [
                REF_L2[0] * t * t,
                REF_L2[1] * t * t,
                REF_L2[2] * t * t,
                0.0,
                0.0,
                0.0,
            ]
        };
        let mut last = 0.0;
        for t in [0.8, 0.5, 0.35, 0.3, 0.2, 0.1, 0.0] {
            let e = nh.energy(&squash(t)).unwrap();
            assert!(
                e.is_finite() && e > last,
                "energy grows as the face shrinks (t = {t})"
            );
            if t <= 0.35 {
                assert!(e > 1.5 * sv.energy(&squash(t)), "t = {t}: {e}");
            }
            last = e;
        }
    }

    /// The continued logarithm is C² at the floor: value, slope and curvature match.
    #[test]
    fn log_continuation_is_c2_at_the_floor() {
        let (a, b) = (
            log_det(DET_FLOOR * (1.0 + 1e-12)),
            log_det(DET_FLOOR * (1.0 - 1e-12)),
        );
        assert!((a.0 - b.0).abs() < 1e-10 && (a.1 - b.1).abs() < 1e-8 * a.1);
        assert!((a.2 - b.2).abs() < 1e-8 * a.2.abs());
    }

    /// Derivatives also hold where part of the layer is below the floor (a strongly curved,
    /// compressed state).
    #[test]
    fn strain_derivatives_match_below_the_floor() {
        let nh = FaceNeoHookean::new(REF_L2, &laws()).unwrap();
        let mut s = state(0.0);
        for m in 0..3 {
            s[m] *= 0.3;
        }
        s[3] = 0.5;
        s[4] = 0.4;
        s[5] = 0.45;
        // Some Gauss point really is below the floor, some above.
        let dets: Vec<f64> = nh
            .layers
            .iter()
            .flat_map(|(law, _)| {
                GAUSS.map(|(xi, _)| {
                    let z = 0.5 * (law.z1 + law.z0) + 0.5 * (law.z1 - law.z0) * xi;
                    let (a_part, b_part) = strain_parts(&nh.basis, &s);
                    let c = law.stretch(&a_part, &b_part, z);
                    c[0][0] * c[1][1] - c[0][1] * c[1][0]
                })
            })
            .collect();
        assert!(
            dets.iter().any(|&d| d < DET_FLOOR) && dets.iter().any(|&d| d > DET_FLOOR),
            "{dets:?}"
        );
        check_derivatives(&nh, s, 1e-7, 1e-5);
    }
}
