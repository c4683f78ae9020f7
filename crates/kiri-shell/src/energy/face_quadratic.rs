//! The layer-integrated energy of one face as a quadratic polynomial in its six
//! strain measures `s = (a₀, a₁, a₂, B₀, B₁, B₂)`.
//!
//! `aᵢ = |Eᵢ|²` is the squared length of edge `i` (opposite local vertex `i`) and
//! `Bᵢ = b(Eᵢ, Eᵢ)` the second fundamental form evaluated on it. In the basis
//! `e₁ = E₂ = q₁ − q₀`, `e₂ = −E₁ = q₂ − q₀` a symmetric form with edge values `xᵢ`
//! has components `x₁₁ = x₂, x₂₂ = x₁, x₁₂ = (x₁ + x₂ − x₀)/2`. Because every layer law
//! is St Venant–Kirchhoff and the strain is affine in `(a, b)`, the face energy is
//! exactly quadratic in `s`. It is stored expanded about the flat reference state `s̄`
//! (`ds = s − s̄`): `E = c + kᵀ ds + ½ dsᵀ K ds`, so that small strains are not lost to
//! cancellation between large terms (the membrane energy of a strain ε is O(ε²) and would
//! drown in round-off of O(1e-16) relative to `K s̄²` in the plain expansion).

use super::layer_law::{mat2_inverse_positive, mat2_mul, LayerLaw, Mat2};

/// Coefficients of one face's energy `E(s) = c + kᵀds + ½ dsᵀK ds`, `ds = s − s̄`
/// (kPa·mm³ when `s` is in mm² and mm).
#[derive(Clone, Debug)]
pub struct FaceQuadratic {
    /// Hessian of the energy in `s` (row-major 6×6).
    pub k_mat: [[f64; 6]; 6],
    /// Gradient of the energy in `s` at `s̄`.
    pub k_vec: [f64; 6],
    /// Energy at `s̄`.
    pub c: f64,
    /// The flat reference state's strain measures `s̄ = (l̄₀², l̄₁², l̄₂², 0, 0, 0)`.
    pub s_ref: [f64; 6],
}

/// Edge-value basis: the 2×2 form whose edge values are the unit vector `m`.
const EDGE_BASIS: [Mat2; 3] = [
    [[0.0, -0.5], [-0.5, 0.0]],
    [[0.0, 0.5], [0.5, 1.0]],
    [[1.0, 0.5], [0.5, 0.0]],
];

fn scale(a: &Mat2, s: f64) -> Mat2 {
    [[a[0][0] * s, a[0][1] * s], [a[1][0] * s, a[1][1] * s]]
}

/// The reference metric `ā` (2×2, mm²) of a triangle from its squared edge lengths.
pub fn metric_from_edges(l2: [f64; 3]) -> Mat2 {
    let mut m = [[0.0; 2]; 2];
    for (e, b) in l2.iter().zip(EDGE_BASIS.iter()) {
        for i in 0..2 {
            for j in 0..2 {
                m[i][j] += e * b[i][j];
            }
        }
    }
    m
}

/// The mixed edge-value basis `ā⁻¹Eₘ` (1/mm²) and `det ā` (mm⁴) of a reference triangle with
/// squared edge lengths `ref_l2`; `None` if it is degenerate.
pub fn mixed_basis(ref_l2: [f64; 3]) -> Option<([Mat2; 3], f64)> {
    let (inv, det) = mat2_inverse_positive(&metric_from_edges(ref_l2))?;
    Some((EDGE_BASIS.map(|e| mat2_mul(&inv, &e)), det))
}

/// Area (mm²) of a triangle with metric `a`: `½ √det a`.
pub fn area_from_metric(a: &Mat2) -> f64 {
    0.5 * (a[0][0] * a[1][1] - a[0][1] * a[1][0]).max(0.0).sqrt()
}

impl FaceQuadratic {
    /// Builds the face energy for reference squared edge lengths `ref_l2` (mm²) and the
    /// layers present on the face, each with a weight (coverage fraction in `[0, 1]`).
    /// Returns `None` for a degenerate reference triangle.
    pub fn new(ref_l2: [f64; 3], layers: &[(LayerLaw, f64)]) -> Option<FaceQuadratic> {
        let (basis, det) = mixed_basis(ref_l2)?;
        let area = 0.5 * det.sqrt();
        let id: Mat2 = [[1.0, 0.0], [0.0, 1.0]];
        let zero: Mat2 = [[0.0; 2]; 2];
        let mut q = FaceQuadratic {
            k_mat: [[0.0; 6]; 6],
            k_vec: [0.0; 6],
            c: 0.0,
            s_ref: [ref_l2[0], ref_l2[1], ref_l2[2], 0.0, 0.0, 0.0],
        };
        for (law, weight) in layers {
            if *weight == 0.0 {
                continue;
            }
            let w = weight * area;
            let (z0, z1, z2) = law.moments();
            // About s̄: M0 = C0 + Σ ds_m D_m, M1 = C1 + Σ ds_m F_m (G(s̄) = 0, H(s̄) = 0).
            let c0 = scale(&id, law.q);
            let c1 = scale(&id, law.r);
            let mut d = [zero; 6];
            let mut f = [zero; 6];
            for m in 0..3 {
                d[m] = scale(&basis[m], 0.5 * law.p);
                f[m + 3] = scale(&basis[m], law.p);
            }
            let b = |x: &Mat2, y: &Mat2| law.beta(x, y);
            q.c += w * (z0 * b(&c0, &c0) - 2.0 * z1 * b(&c0, &c1) + z2 * b(&c1, &c1));
            for m in 0..6 {
                q.k_vec[m] += w
                    * 2.0
                    * (z0 * b(&c0, &d[m]) - z1 * (b(&c0, &f[m]) + b(&d[m], &c1))
                        + z2 * b(&c1, &f[m]));
                for n in 0..6 {
                    q.k_mat[m][n] += w
                        * 2.0
                        * (z0 * b(&d[m], &d[n]) - z1 * (b(&d[m], &f[n]) + b(&d[n], &f[m]))
                            + z2 * b(&f[m], &f[n]));
                }
            }
        }
        Some(q)
    }

    /// Energy at `s`.
    #[inline]
    pub fn energy(&self, s: &[f64; 6]) -> f64 {
        let ds = self.deviation(s);
        let mut e = 0.0;
        for m in 0..6 {
            let mut ks = 0.0;
            for n in 0..6 {
                ks += self.k_mat[m][n] * ds[n];
            }
            e += ds[m] * (self.k_vec[m] + 0.5 * ks);
        }
        self.c + e
    }

    /// Gradient `∂E/∂s = k + K ds`.
    #[inline]
    pub fn gradient(&self, s: &[f64; 6]) -> [f64; 6] {
        let ds = self.deviation(s);
        let mut g = self.k_vec;
        for m in 0..6 {
            for n in 0..6 {
                g[m] += self.k_mat[m][n] * ds[n];
            }
        }
        g
    }

    #[inline]
    fn deviation(&self, s: &[f64; 6]) -> [f64; 6] {
        let mut ds = *s;
        for m in 0..3 {
            ds[m] -= self.s_ref[m];
        }
        ds
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Direct evaluation of the layer energy from the fundamental forms, for comparison.
    fn direct(ref_l2: [f64; 3], law: &LayerLaw, s: &[f64; 6]) -> f64 {
        let abar = metric_from_edges(ref_l2);
        let a = metric_from_edges([s[0], s[1], s[2]]);
        let bf = metric_from_edges([s[3], s[4], s[5]]);
        let det = abar[0][0] * abar[1][1] - abar[0][1] * abar[1][0];
        let inv = [
            [abar[1][1] / det, -abar[0][1] / det],
            [-abar[1][0] / det, abar[0][0] / det],
        ];
        let area = 0.5 * det.sqrt();
        // Gauss–Legendre in z, 3 points: exact for the quadratic integrand.
        let pts = [-(0.6f64).sqrt(), 0.0, (0.6f64).sqrt()];
        let wts = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
        let mut e = 0.0;
        for (t, wt) in pts.iter().zip(wts) {
            let z = 0.5 * (law.z0 + law.z1) + 0.5 * (law.z1 - law.z0) * t;
            let mut m = [[0.0; 2]; 2];
            let ga = mat2_mul(&inv, &a);
            let hb = mat2_mul(&inv, &bf);
            for i in 0..2 {
                for j in 0..2 {
                    let id = if i == j { 1.0 } else { 0.0 };
                    let g = 0.5 * (ga[i][j] - id);
                    m[i][j] = law.p * g + law.q * id - z * (law.p * hb[i][j] + law.r * id);
                }
            }
            e += wt * 0.5 * (law.z1 - law.z0) * law.beta(&m, &m);
        }
        e * area
    }

    #[test]
    fn quadratic_matches_direct_layer_integral() {
        let ref_l2 = [2.0, 1.3, 1.1];
        let law = LayerLaw::new(115.0, 0.49, -0.7, 0.1, 1.44, 0.22, -0.03);
        let q = FaceQuadratic::new(ref_l2, &[(law, 1.0)]).unwrap();
        for s in [
            [2.1, 1.25, 1.05, 0.01, -0.02, 0.03],
            [1.0, 1.0, 1.0, 0.0, 0.0, 0.0],
            [2.5, 1.6, 0.9, -0.2, 0.1, 0.05],
        ] {
            let e1 = q.energy(&s);
            let e2 = direct(ref_l2, &law, &s);
            assert!((e1 - e2).abs() <= 1e-12 * e2.abs().max(1.0), "{e1} vs {e2}");
        }
    }

    #[test]
    fn unstressed_reference_has_zero_energy_and_gradient() {
        let ref_l2 = [2.0, 1.3, 1.1];
        let law = LayerLaw::new(300.0, 0.45, -1.0, 1.0, 1.0, 0.0, 0.0);
        let q = FaceQuadratic::new(ref_l2, &[(law, 1.0)]).unwrap();
        let s = [2.0, 1.3, 1.1, 0.0, 0.0, 0.0];
        assert!(q.energy(&s).abs() < 1e-12);
        assert!(q.gradient(&s).iter().all(|g| g.abs() < 1e-12));
    }
}
