//! The solid's hyperelastic law: compressible Mooney–Rivlin in the deviatoric (Abaqus)
//! form, with neo-Hookean as its `C2 = 0` case, evaluated on the axisymmetric deformation
//! gradient.

use crate::reduced::hyperdual::{HyperDual, Real};

/// Number of deformation-gradient components an axisymmetric state has:
/// `(F_rR, F_rZ, F_zR, F_zZ, F_θΘ)`.
pub const F_COMPONENTS: usize = 5;

/// A compressible Mooney–Rivlin solid,
/// `W = C1 (Ī₁ − 3) + C2 (Ī₂ − 3) + (J − 1)²/D1` per unit natural volume (kPa), with
/// `Ī₁ = J^(−2/3) I₁`, `Ī₂ = J^(−4/3) I₂` the deviatoric invariants of `C = FᵀF`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MooneyRivlin {
    /// `C1` (kPa).
    pub c1_kpa: f64,
    /// `C2` (kPa); 0 for neo-Hookean.
    pub c2_kpa: f64,
    /// `D1` (1/MPa, the Abaqus unit; the bulk modulus is `K = 2/D1`).
    pub d1_per_mpa: f64,
}

impl MooneyRivlin {
    /// The neo-Hookean solid with the same small-strain moduli: `C1 + C2` on the first
    /// invariant, `C2 = 0`, the same `D1` (shear modulus `G = 2(C1 + C2)`, bulk `K = 2/D1`).
    pub fn neo_hookean_equivalent(&self) -> MooneyRivlin {
        MooneyRivlin {
            c1_kpa: self.c1_kpa + self.c2_kpa,
            c2_kpa: 0.0,
            d1_per_mpa: self.d1_per_mpa,
        }
    }

    /// Small-strain shear modulus `G = 2(C1 + C2)` (kPa).
    pub fn shear_kpa(&self) -> f64 {
        2.0 * (self.c1_kpa + self.c2_kpa)
    }

    /// Small-strain bulk modulus `K = 2/D1` (kPa).
    pub fn bulk_kpa(&self) -> f64 {
        2000.0 / self.d1_per_mpa
    }

    /// `1/D1` (kPa), the volumetric term's coefficient.
    fn volumetric_kpa(&self) -> f64 {
        1000.0 / self.d1_per_mpa
    }

    /// Checks the constants are finite, `C1 + C2 > 0`, `C1, C2 ≥ 0` and `D1 > 0`.
    pub fn validate(&self) -> Result<(), String> {
        let ok = [self.c1_kpa, self.c2_kpa, self.d1_per_mpa]
            .iter()
            .all(|v| v.is_finite())
            && self.c1_kpa >= 0.0
            && self.c2_kpa >= 0.0
            && self.c1_kpa + self.c2_kpa > 0.0
            && self.d1_per_mpa > 0.0;
        if ok {
            Ok(())
        } else {
            Err(format!("invalid Mooney–Rivlin constants {self:?}"))
        }
    }

    /// `W` (kPa) at the axisymmetric deformation gradient `f = (F_rR, F_rZ, F_zR, F_zZ,
    /// F_θΘ)` (generic: `f` may be dual numbers); `None` where `J ≤ 0` (inverted).
    pub fn density<D: Real>(&self, f: &[D; F_COMPONENTS]) -> Option<D> {
        let [a, b, c, d, h] = f.clone();
        // The meridian block [[a, b], [c, d]] and the hoop stretch h.
        let det2 = a.clone() * d.clone() - b.clone() * c.clone();
        let j = det2.clone() * h.clone();
        if !(j.value() > 0.0) {
            return None;
        }
        let h2 = h.clone() * h;
        // C's meridian block: [[a² + c², ab + cd], [ab + cd, b² + d²]].
        let tr2 = a.clone() * a + b.clone() * b + c.clone() * c + d.clone() * d;
        let i1 = tr2.clone() + h2.clone();
        // I₂ = tr cof C = det(C₂ₓ₂) + h² tr(C₂ₓ₂), det(C₂ₓ₂) = det2².
        let i2 = det2.clone() * det2 + h2 * tr2;
        let jm23 = j.clone().powf(-2.0 / 3.0);
        let mut w = (jm23.clone() * i1 - 3.0) * self.c1_kpa;
        if self.c2_kpa != 0.0 {
            w += (jm23.clone() * jm23 * i2 - 3.0) * self.c2_kpa;
        }
        let jm1 = j - 1.0;
        w += jm1.clone() * jm1 * self.volumetric_kpa();
        Some(w)
    }

    /// `W` (kPa) with its gradient and Hessian in the five components of `f`; `None` where
    /// `J ≤ 0`.
    pub fn density_derivatives(&self, f: &[f64; F_COMPONENTS]) -> Option<HyperDual<F_COMPONENTS>> {
        let v: [HyperDual<F_COMPONENTS>; F_COMPONENTS] =
            std::array::from_fn(|i| HyperDual::variable(f[i], i));
        self.density(&v)
    }
}

/// The paper's VHB bilayer as Mooney–Rivlin solids: bottom VHB 4910 (C1 = 4.84 kPa,
/// C2 = 14.536 kPa, D1 = 0.96 MPa⁻¹), top VHB 4950 (C1 = 4.00 kPa, C2 = 78.7152 kPa,
/// D1 = 4.1082 MPa⁻¹); the same constants [`crate::design::paper_vhb`] turns into the
/// shell's small-strain moduli. Returns `(bottom, top)`; thicknesses as in that preset.
pub fn paper_vhb_mooney_rivlin() -> (MooneyRivlin, MooneyRivlin) {
    (
        MooneyRivlin {
            c1_kpa: 4.84,
            c2_kpa: 14.536,
            d1_per_mpa: 0.96,
        },
        MooneyRivlin {
            c1_kpa: 4.00,
            c2_kpa: 78.7152,
            d1_per_mpa: 4.1082,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::paper_vhb;

    /// Young's modulus and Poisson ratio of `m` from its own tangent at `F = I`: the
    /// uniaxial-stress response to a small stretch, found by relaxing the lateral stretch
    /// (Newton on the hoop and radial components, which are equal by symmetry).
    fn tangent_moduli(m: &MooneyRivlin) -> (f64, f64) {
        // Hessian at F = I in (F_rR, F_zZ, F_θΘ): a diagonal stretch state.
        let d = m
            .density_derivatives(&[1.0, 0.0, 0.0, 1.0, 1.0])
            .expect("identity");
        // Diagonal-stretch stiffness: [[λ+2μ, λ, λ], …] with indices 0, 3, 4.
        let (k_aa, k_ab) = (d.h[0][0], d.h[0][3]);
        let (mu, lame) = (0.5 * (k_aa - k_ab), k_ab);
        let nu = lame / (2.0 * (lame + mu));
        (2.0 * mu * (1.0 + nu), nu)
    }

    /// The solid's tangent at the stress-free state gives the shell preset's `(E, ν)`
    /// (both layers, the Mooney–Rivlin solid and its neo-Hookean equivalent), and the
    /// stress-free state has zero energy and zero stress.
    #[test]
    fn small_strain_moduli_are_the_shell_presets() {
        let (sb, st) = paper_vhb();
        let (mb, mt) = paper_vhb_mooney_rivlin();
        for (shell, solid) in [(sb, mb), (st, mt)] {
            for law in [solid, solid.neo_hookean_equivalent()] {
                let d = law.density_derivatives(&[1.0, 0.0, 0.0, 1.0, 1.0]).unwrap();
                assert!(d.v.abs() < 1e-12, "W(I) = {}", d.v);
                assert!(d.g.iter().all(|g| g.abs() < 1e-10), "stress at I {:?}", d.g);
                let (e, nu) = tangent_moduli(&law);
                assert!(
                    (e - shell.youngs_kpa).abs() < 1e-9 * e,
                    "{e} vs {}",
                    shell.youngs_kpa
                );
                assert!(
                    (nu - shell.poisson).abs() < 1e-12,
                    "{nu} vs {}",
                    shell.poisson
                );
            }
        }
    }

    /// At finite strain the two laws differ (C2 ≠ 0 is not neo-Hookean) and both are
    /// objective: a rotation of the meridian block leaves `W` unchanged.
    #[test]
    fn finite_strain_differs_and_is_objective() {
        let (mb, _) = paper_vhb_mooney_rivlin();
        let f = [1.2, 0.1, -0.05, 0.8, 1.1];
        let w = mb.density(&f).unwrap();
        let wn = mb.neo_hookean_equivalent().density(&f).unwrap();
        assert!((w - wn).abs() > 1e-3 * w.abs(), "{w} vs {wn}");
        let (s, c) = 0.3_f64.sin_cos();
        let rf = [
            c * f[0] - s * f[2],
            c * f[1] - s * f[3],
            s * f[0] + c * f[2],
            s * f[1] + c * f[3],
            f[4],
        ];
        let wr = mb.density(&rf).unwrap();
        assert!((w - wr).abs() < 1e-12 * w.abs(), "{w} vs {wr}");
        assert!(mb.density(&[1.0, 0.0, 0.0, -1.0, 1.0]).is_none());
    }
}
