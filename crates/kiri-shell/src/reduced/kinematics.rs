//! Strains of a surface at one point, from the derivatives of its position in polar
//! reference coordinates `(R, Θ)` of the flat disc: the first and second fundamental forms in
//! the orthonormal reference frame `(e_R, e_Θ/R)`, generic over [`Real`] (`f64` or
//! [`super::hyperdual::HyperDual`]) so that their derivatives in the unknowns come out exact.

use super::hyperdual::Real;

/// A 3-vector of (dual) numbers in any orthonormal frame (the strains are frame-invariant).
pub type V3<D> = [D; 3];

/// The position's derivatives at a point: `x_R, x_Θ, x_RR, x_RΘ, x_ΘΘ` (mm, mm/rad, …).
#[derive(Clone, Debug)]
pub struct PointJet<D> {
    /// ∂x/∂R (dimensionless).
    pub x_r: V3<D>,
    /// ∂x/∂Θ (mm/rad).
    pub x_t: V3<D>,
    /// ∂²x/∂R² (1/mm).
    pub x_rr: V3<D>,
    /// ∂²x/∂R∂Θ (1/rad).
    pub x_rt: V3<D>,
    /// ∂²x/∂Θ² (mm/rad²).
    pub x_tt: V3<D>,
}

fn dot<D: Real>(a: &V3<D>, b: &V3<D>) -> D {
    a[0].clone() * b[0].clone() + a[1].clone() * b[1].clone() + a[2].clone() * b[2].clone()
}

fn cross<D: Real>(a: &V3<D>, b: &V3<D>) -> V3<D> {
    [
        a[1].clone() * b[2].clone() - a[2].clone() * b[1].clone(),
        a[2].clone() * b[0].clone() - a[0].clone() * b[2].clone(),
        a[0].clone() * b[1].clone() - a[1].clone() * b[0].clone(),
    ]
}

/// The strains `s = (A₁₁, A₁₂, A₂₂, B₁₁, B₁₂, B₂₂)` at reference radius `r_ref` (mm, > 0):
/// `A = a` and `B = b` in the orthonormal reference frame, with `a_ij = x_i·x_j` and
/// `b_ij = x_ij·n`, `n = x_R × x_Θ / |x_R × x_Θ|` (the flat disc's `+z`, the side of
/// positive `z` in the layers). The same measures as the full shell's
/// ([`super::density`]); the bending sign convention is that of `a(z) = a − 2z b`.
pub fn strains<D: Real>(r_ref: f64, jet: &PointJet<D>) -> [D; 6] {
    let nr = cross(&jet.x_r, &jet.x_t);
    let len = dot(&nr, &nr).sqrt();
    let n = [
        nr[0].clone() / len.clone(),
        nr[1].clone() / len.clone(),
        nr[2].clone() / len,
    ];
    let (ir, ir2) = (1.0 / r_ref, 1.0 / (r_ref * r_ref));
    [
        dot(&jet.x_r, &jet.x_r),
        dot(&jet.x_r, &jet.x_t) * ir,
        dot(&jet.x_t, &jet.x_t) * ir2,
        dot(&jet.x_rr, &n),
        dot(&jet.x_rt, &n) * ir,
        dot(&jet.x_tt, &n) * ir2,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sphere of radius ρ, mapped isometrically along meridians (r = ρ sin(R/ρ)): the
    /// meridian is unstretched, the hoop stretch is r/R, and both curvatures are 1/ρ
    /// (B₁₁ = 1/ρ, B₂₂ = (r/R)²/ρ), with the sign making the cup concave toward +n.
    #[test]
    fn sphere_has_curvature_one_over_rho() {
        let (rho, rr) = (7.0_f64, 3.0_f64);
        let t = rr / rho;
        // Meridian (r, z) = ρ (sin t, 1 − cos t) in the (e_r, e_Θ, e_z) frame at Θ = 0.
        let (r, dr, ddr) = (rho * t.sin(), t.cos(), -t.sin() / rho);
        let (dz, ddz) = (t.sin(), t.cos() / rho);
        let jet = PointJet {
            x_r: [dr, 0.0, dz],
            x_t: [0.0, r, 0.0],
            x_rr: [ddr, 0.0, ddz],
            x_rt: [0.0, dr, 0.0],
            x_tt: [-r, 0.0, 0.0],
        };
        let s = strains(rr, &jet);
        let hoop = r / rr;
        let expect = [1.0, 0.0, hoop * hoop, 1.0 / rho, 0.0, hoop * hoop / rho];
        for (a, b) in s.iter().zip(expect) {
            assert!((a - b).abs() < 1e-14, "{s:?} vs {expect:?}");
        }
    }
}
