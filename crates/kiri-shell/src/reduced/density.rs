//! The laminate's energy per unit reference area as a function of the surface's first and
//! second fundamental forms at a point, in an orthonormal frame of the flat reference: the
//! same continuum energy the full shell's faces discretize
//! ([`crate::energy::neo_hookean`], [`crate::energy::face_quadratic`]).
//!
//! The strains are `s = (A₁₁, A₁₂, A₂₂, B₁₁, B₁₂, B₂₂)` with `A = ā⁻¹a` (dimensionless) and
//! `B = ā⁻¹b` (1/mm), `ā = I` in the orthonormal frame. In each layer ([`LayerLaw`]) at
//! height `z` the right Cauchy–Green tensor is `C(z) = c₀(z) I + p (A − 2z B)`,
//! `c₀ = 1 − p + 2q − 2zr`, and the density is integrated through the layer by 4-point
//! Gauss–Legendre quadrature (exact for St Venant–Kirchhoff, whose density is quadratic in
//! `z`; the full shell's rule for neo-Hookean layers).

use crate::energy::face_law::MaterialLaw;
use crate::energy::layer_law::LayerLaw;
use crate::energy::neo_hookean::log_det;

/// Gauss–Legendre nodes and weights on [−1, 1], 4 points (the full shell's rule).
const GAUSS: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];

/// Energy per reference area (kPa·mm), its gradient in `s` and its Hessian in `s`.
pub type Density = (f64, [f64; 6], [[f64; 6]; 6]);

/// The laminate's density: its layers (each with a coverage weight) and their law.
#[derive(Clone, Debug)]
pub struct Laminate {
    /// The layers with their weights in `[0, 1]` (1: present).
    pub layers: Vec<(LayerLaw, f64)>,
    /// Their hyperelastic law.
    pub law: MaterialLaw,
}

/// `W(C)` (kPa) of the law at the symmetric `C = (C₁₁, C₁₂, C₂₂)` with gradient and Hessian
/// in those three components (`C₁₂` counts for both off-diagonal entries).
fn layer_density(law: MaterialLaw, l: &LayerLaw, c: [f64; 3]) -> (f64, [f64; 3], [[f64; 3]; 3]) {
    let (mu, lame) = (l.mu, l.lame);
    match law {
        MaterialLaw::NeoHookean => {
            let det = c[0] * c[2] - c[1] * c[1];
            let (l0, l1, l2) = log_det(det);
            // f(det) = −μ/2 L + Λ/8 L².
            let f1 = (-0.5 * mu + 0.25 * lame * l0) * l1;
            let f2 = 0.25 * lame * l1 * l1 + (-0.5 * mu + 0.25 * lame * l0) * l2;
            let dd = [c[2], -2.0 * c[1], c[0]];
            let e = 0.5 * mu * (c[0] + c[2] - 2.0 - l0) + 0.125 * lame * l0 * l0;
            let g = [0.5 * mu + f1 * dd[0], f1 * dd[1], 0.5 * mu + f1 * dd[2]];
            let mut h = [[0.0; 3]; 3];
            for a in 0..3 {
                for b in 0..3 {
                    h[a][b] = f2 * dd[a] * dd[b];
                }
            }
            h[0][2] += f1;
            h[2][0] += f1;
            h[1][1] += -2.0 * f1;
            (e, g, h)
        }
        MaterialLaw::Stvk => {
            // M = (C − I)/2, W = μ (M₁₁² + 2M₁₂² + M₂₂²) + Λ/2 (M₁₁ + M₂₂)².
            let m = [0.5 * (c[0] - 1.0), 0.5 * c[1], 0.5 * (c[2] - 1.0)];
            let tr = m[0] + m[2];
            let e = mu * (m[0] * m[0] + 2.0 * m[1] * m[1] + m[2] * m[2]) + 0.5 * lame * tr * tr;
            let g = [
                0.5 * (2.0 * mu * m[0] + lame * tr),
                0.5 * 4.0 * mu * m[1],
                0.5 * (2.0 * mu * m[2] + lame * tr),
            ];
            let h = [
                [0.25 * (2.0 * mu + lame), 0.0, 0.25 * lame],
                [0.0, mu, 0.0],
                [0.25 * lame, 0.0, 0.25 * (2.0 * mu + lame)],
            ];
            (e, g, h)
        }
    }
}

impl Laminate {
    /// Energy per reference area (kPa·mm) at strains `s`, with gradient and Hessian in `s`.
    pub fn density(&self, s: &[f64; 6]) -> Density {
        let mut e = 0.0;
        let mut g = [0.0; 6];
        let mut h = [[0.0; 6]; 6];
        for (l, weight) in &self.layers {
            let half = 0.5 * (l.z1 - l.z0);
            let mid = 0.5 * (l.z1 + l.z0);
            for (xi, wq) in GAUSS {
                let z = mid + half * xi;
                let w = weight * half * wq;
                let c0 = 1.0 - l.p + 2.0 * l.q - 2.0 * z * l.r;
                let c = [
                    c0 + l.p * (s[0] - 2.0 * z * s[3]),
                    l.p * (s[1] - 2.0 * z * s[4]),
                    c0 + l.p * (s[2] - 2.0 * z * s[5]),
                ];
                let (we, wg, wh) = layer_density(self.law, l, c);
                // ∂C_a/∂s_a = p, ∂C_a/∂s_{a+3} = −2zp.
                let dc = [l.p, -2.0 * z * l.p];
                e += w * we;
                for a in 0..3 {
                    for (i, d) in dc.iter().enumerate() {
                        g[a + 3 * i] += w * wg[a] * d;
                    }
                    for b in 0..3 {
                        for (i, di) in dc.iter().enumerate() {
                            for (j, dj) in dc.iter().enumerate() {
                                h[a + 3 * i][b + 3 * j] += w * wh[a][b] * di * dj;
                            }
                        }
                    }
                }
            }
        }
        (e, g, h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::face_law::FaceLaw;

    fn laminate(law: MaterialLaw) -> Laminate {
        let lam: f64 = 1.2;
        Laminate {
            layers: vec![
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
                (LayerLaw::new(445.8, 0.347, 0.0, 1.1, 1.0, 0.0, 0.0), 1.0),
            ],
            law,
        }
    }

    /// Gradient and Hessian against central differences of the density and its gradient,
    /// for both laws, at a strained, curved, sheared state.
    #[test]
    fn derivatives_match_central_differences() {
        for law in [MaterialLaw::NeoHookean, MaterialLaw::Stvk] {
            let lam = laminate(law);
            let s = [0.83, 0.05, 0.76, 0.031, -0.012, 0.022];
            let (_, g, h) = lam.density(&s);
            let step = 1e-6;
            for m in 0..6 {
                let (mut sp, mut sm) = (s, s);
                sp[m] += step;
                sm[m] -= step;
                let (ep, gp, _) = lam.density(&sp);
                let (em, gm, _) = lam.density(&sm);
                let fd = (ep - em) / (2.0 * step);
                assert!(
                    (fd - g[m]).abs() <= 1e-6 * g[m].abs().max(1.0),
                    "{law:?} g[{m}]"
                );
                for n in 0..6 {
                    let fd = (gp[n] - gm[n]) / (2.0 * step);
                    let scale = h[m][m].abs().max(h[n][n].abs());
                    assert!((fd - h[m][n]).abs() <= 1e-6 * scale, "{law:?} H[{m}][{n}]");
                }
            }
        }
    }

    /// The density is the full shell's face energy per area: a reference triangle with
    /// edges along and across the frame's axes, at a state given by its strain measures,
    /// has the face law's energy over its area (both laws, to rounding).
    #[test]
    fn equals_the_full_shell_face_law_per_area() {
        // Right triangle (0,0), (1,0), (0,1): edge j opposite vertex j.
        let ref_l2 = [2.0, 1.0, 1.0];
        // A state: A = [[a11, a12], [a12, a22]], B likewise; the face's edge measures are
        // squared edge lengths e·A·e and bending measures e·B·e of its edges.
        let (a, b) = ([0.83, 0.05, 0.76], [0.031, -0.012, 0.022]);
        let edges = [[-1.0, 1.0], [0.0, -1.0], [1.0, 0.0]];
        let quad = |m: [f64; 3], e: [f64; 2]| {
            m[0] * e[0] * e[0] + 2.0 * m[1] * e[0] * e[1] + m[2] * e[1] * e[1]
        };
        let mut sf = [0.0; 6];
        for j in 0..3 {
            sf[j] = quad(a, edges[j]);
            sf[3 + j] = quad(b, edges[j]);
        }
        for law in [MaterialLaw::NeoHookean, MaterialLaw::Stvk] {
            let lam = laminate(law);
            let face = FaceLaw::new(law, ref_l2, &lam.layers).unwrap();
            let e_face = face.energy(&sf).unwrap() / 0.5;
            let s = [a[0], a[1], a[2], b[0], b[1], b[2]];
            let e = lam.density(&s).0;
            assert!(
                (e - e_face).abs() <= 1e-12 * e.abs(),
                "{law:?}: {e} vs {e_face}"
            );
        }
    }
}
