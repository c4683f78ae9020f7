//! Angle of a face normal about one of the face's edges, measured from a fixed reference
//! direction, with its exact gradient and Hessian over the face's three vertices.
//!
//! For the triangle `(a, b, c)` (counter-clockwise, normal `n ∝ N = (b − a) × (c − a)`) and
//! the edge axis `t = (b − a)/|b − a|`, the angle `α` is that of `n` in the frame
//! `(u, t × u)` of the plane ⊥ `t`, where `u` is the fixed reference vector `u₀` projected
//! onto that plane. Since `n ⊥ t`, the projection and both normalizations drop out:
//!
//! `α = atan2(Y, X)`, `X = |E| u₀·(E × F)`, `Y = u₀·(N × E) = (u₀·F)|E|² − (u₀·E)(E·F)`,
//! with `E = b − a`, `F = c − a`.
//!
//! `α` depends on the face alone. The bending angle of an interior edge is the sum of the
//! two faces' angles about their own traversal of it, `δ = α_f + α_g (mod 2π)` (each face
//! traverses the shared edge the other way; tested), which is what lets the mid-edge shell's
//! Newton system be written on a one-ring stencil (see `energy::lifted`).
//!
//! Derivatives: with `Z = X + iY`, `∇α = Im(∇Z/Z) = (X∇Y − Y∇X)/ρ`, `ρ = X² + Y²`, and
//! `∇²α = Im(∇²Z/Z − (∇Z/Z)(∇Z/Z)ᵀ) = (X∇²Y − Y∇²X)/ρ − (r ∇αᵀ + ∇α rᵀ)` with
//! `r = (X∇X + Y∇Y)/ρ`. `X` and `Y` are differentiated in `(E, F)` and mapped to `(a, b, c)`
//! by `∂_a = −∂_E − ∂_F`, `∂_b = ∂_E`, `∂_c = ∂_F`.
//!
//! Singular where `t ∥ u₀` (`ρ = 0`): the reference must be chosen away from the edge's
//! direction (the shell takes the in-plane perpendicular of the edge's reference direction,
//! so only an in-plane rotation of the edge by a right angle would reach it).

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::{edge_ok, skew, triangle_ok};

/// The angle `α` (rad) of a face normal about an edge, with `∂α/∂x` (rad/mm) and `∂²α/∂x²`
/// (rad/mm², exactly symmetric), ordering `[a, b, c]`.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalAngle {
    /// `α` in `(−π, π]` (rad).
    pub value: f64,
    /// Gradient over `[a, b, c]` (rad/mm).
    pub grad: SVector<f64, 9>,
    /// Hessian over `[a, b, c]` (rad/mm²).
    pub hess: SMatrix<f64, 9, 9>,
}

impl NormalAngle {
    /// All zeros: a buffer for [`normal_angle_derivatives`] to write into.
    #[inline]
    pub fn zero() -> NormalAngle {
        NormalAngle {
            value: 0.0,
            grad: SVector::zeros(),
            hess: SMatrix::zeros(),
        }
    }
}

/// `α`, `∇α` and `∇²α` of the normal of `(a, b, c)` about `a → b` from reference `u0`;
/// see the [module docs](self). `None` for a degenerate triangle, a zero edge, or `t ∥ u₀`.
pub fn normal_angle(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
    u0: &Vector3<f64>,
) -> Option<NormalAngle> {
    let mut out = NormalAngle::zero();
    let (y, x) = normal_angle_derivatives(a, b, c, u0, &mut out)?;
    out.value = y.atan2(x);
    Some(out)
}

/// [`normal_angle`]'s gradient and Hessian written into `out` (its `value` is left as it
/// was), for callers that take the angle itself from elsewhere; returns `(Y, X)`, whose
/// `atan2` is `α`.
pub fn normal_angle_derivatives(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
    u0: &Vector3<f64>,
    out: &mut NormalAngle,
) -> Option<(f64, f64)> {
    let e = b - a;
    let f = c - a;
    let n = e.cross(&f);
    let l2 = e.norm_squared();
    if !(edge_ok(l2) && triangle_ok(&e, &f, n.norm_squared())) {
        return None;
    }
    let l = l2.sqrt();
    let (ue, uf, ef) = (u0.dot(&e), u0.dot(&f), e.dot(&f));
    let s = u0.dot(&n);
    let x = l * s;
    let y = uf * l2 - ue * ef;
    let rho = x * x + y * y;
    // ρ = |E|²|N|²|u₀ × t|²: relative to its scale, zero means t ∥ u₀.
    if !(rho > 1e-20 * l2 * n.norm_squared() * u0.norm_squared()) {
        return None;
    }
    // First derivatives in (E, F).
    let fxu = f.cross(u0);
    let uxe = u0.cross(&e);
    let dy_e = e * (2.0 * uf) - f * ue - u0 * ef;
    let dy_f = u0 * l2 - e * ue;
    let dx_e = e * (s / l) + fxu * l;
    let dx_f = uxe * l;
    // Second derivatives (EE, EF = ∂_F ∂_E; FF vanish for both).
    let id = Matrix3::identity();
    let dy_ee = id * (2.0 * uf) - f * u0.transpose() - u0 * f.transpose();
    let dy_ef = e * (2.0 * u0.transpose()) - id * ue - u0 * e.transpose();
    let t = e / l;
    let dx_ee = (id - t * t.transpose()) * (s / l) + t * fxu.transpose() + fxu * t.transpose();
    let dx_ef = t * uxe.transpose() - skew(u0) * l;
    let inv = 1.0 / rho;
    let g_e = (dy_e * x - dx_e * y) * inv;
    let g_f = (dy_f * x - dx_f * y) * inv;
    let r_e = (dx_e * x + dy_e * y) * inv;
    let r_f = (dx_f * x + dy_f * y) * inv;
    let h_ee = (dy_ee * x - dx_ee * y) * inv - (r_e * g_e.transpose() + g_e * r_e.transpose());
    let h_ef = (dy_ef * x - dx_ef * y) * inv - (r_e * g_f.transpose() + g_e * r_f.transpose());
    let h_ff = -(r_f * g_f.transpose() + g_f * r_f.transpose());
    let h_fe = h_ef.transpose();
    let grad = &mut out.grad;
    grad.fixed_rows_mut::<3>(0).copy_from(&(-(g_e + g_f)));
    grad.fixed_rows_mut::<3>(3).copy_from(&g_e);
    grad.fixed_rows_mut::<3>(6).copy_from(&g_f);
    let hess = &mut out.hess;
    let h_aa = h_ee + h_ef + h_fe + h_ff;
    let h_ab = -(h_ee + h_fe);
    let h_ac = -(h_ef + h_ff);
    let blocks = [
        (0, 0, h_aa),
        (0, 3, h_ab),
        (0, 6, h_ac),
        (3, 3, h_ee),
        (3, 6, h_ef),
        (6, 6, h_ff),
    ];
    for (r, c, m) in blocks {
        hess.fixed_view_mut::<3, 3>(r, c).copy_from(&m);
        if r != c {
            hess.fixed_view_mut::<3, 3>(c, r).copy_from(&m.transpose());
        }
    }
    // Exact symmetry: the off-diagonal blocks are written as a block and its transpose; the
    // diagonal blocks are symmetric only to rounding.
    for b in [0, 3, 6] {
        for i in 1..3 {
            for j in 0..i {
                let v = 0.5 * (hess[(b + i, b + j)] + hess[(b + j, b + i)]);
                hess[(b + i, b + j)] = v;
                hess[(b + j, b + i)] = v;
            }
        }
    }
    Some((y, x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::dihedral_angle;
    use crate::geometry::test_util::{atan2, cross, dot, pack, point, rel_err, sub, Rng};
    use num_dual::{hessian, DualNum};

    /// The definition, literally: the normal's components along the projected reference and
    /// along `t × u`, generic over dual numbers.
    fn angle_ref<D: DualNum<Primitive = f64>>(x: &[D], u0: &Vector3<f64>) -> D {
        let (a, b, c) = (point(x, 0), point(x, 1), point(x, 2));
        let e = sub(&b, &a);
        let n = cross(&e, &sub(&c, &a));
        let l = dot(&e, &e).sqrt();
        let t = [
            e[0].clone() / l.clone(),
            e[1].clone() / l.clone(),
            e[2].clone() / l,
        ];
        let u = [D::from(u0.x), D::from(u0.y), D::from(u0.z)];
        let ut = dot(&u, &t);
        let up = [
            u[0].clone() - ut.clone() * t[0].clone(),
            u[1].clone() - ut.clone() * t[1].clone(),
            u[2].clone() - ut * t[2].clone(),
        ];
        let v = cross(&t, &up);
        atan2(dot(&n, &v), dot(&n, &up))
    }

    fn random_face(rng: &mut Rng) -> ([Vector3<f64>; 3], Vector3<f64>) {
        loop {
            let p = [
                rng.vector(-1.0, 1.0),
                rng.vector(-1.0, 1.0),
                rng.vector(-1.0, 1.0),
            ];
            let u0 = rng.vector(-1.0, 1.0);
            let t = (p[1] - p[0]).normalize();
            let area = (p[1] - p[0]).cross(&(p[2] - p[0])).norm();
            if area > 0.05 && u0.norm() > 0.2 && t.cross(&u0.normalize()).norm() > 0.05 {
                return (p, u0);
            }
        }
    }

    #[test]
    fn matches_num_dual_and_finite_differences() {
        let mut rng = Rng::new(0xa17e);
        let (mut eg, mut eh, mut efd) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..300 {
            let (p, u0) = random_face(&mut rng);
            let r = normal_angle(&p[0], &p[1], &p[2], &u0).unwrap();
            let x = pack::<9>(&p);
            let (v0, g0, h0) = hessian(|x| angle_ref(x.as_slice(), &u0), &x);
            assert!((r.value - v0).abs() < 1e-12, "value {} vs {v0}", r.value);
            eg = eg.max(rel_err(r.grad.as_slice(), g0.as_slice(), 0.0));
            eh = eh.max(rel_err(r.hess.as_slice(), h0.as_slice(), 0.0));
            // Central differences of the gradient.
            let step = 1e-6;
            let at = |x: &SVector<f64, 9>| {
                let q = |k: usize| x.fixed_rows::<3>(3 * k).into_owned();
                normal_angle(&q(0), &q(1), &q(2), &u0).unwrap()
            };
            let mut h_fd = SMatrix::<f64, 9, 9>::zeros();
            for i in 0..9 {
                let (mut xp, mut xm) = (x, x);
                xp[i] += step;
                xm[i] -= step;
                h_fd.set_column(i, &((at(&xp).grad - at(&xm).grad) / (2.0 * step)));
            }
            efd = efd.max(rel_err(h_fd.as_slice(), r.hess.as_slice(), 0.0));
            assert!(r.hess == r.hess.transpose());
        }
        assert!(
            eg < 1e-10 && eh < 1e-9,
            "grad {eg:e}, hess {eh:e} vs num-dual"
        );
        assert!(efd < 1e-6, "hess {efd:e} vs central differences");
        println!("normal angle vs num-dual: grad ≤ {eg:.1e}, hess ≤ {eh:.1e}; FD hess ≤ {efd:.1e}");
    }

    /// `δ = α_f + α_g (mod 2π)`: the bending angle of [`dihedral_angle`] from the two faces'
    /// normal angles about their own traversals of the shared edge, any reference vector.
    #[test]
    fn two_normal_angles_give_the_bending_angle() {
        let mut rng = Rng::new(77);
        let mut worst = 0.0f64;
        for _ in 0..500 {
            let (p, u0) = random_face(&mut rng);
            let (c, a, b) = (p[0], p[1], p[2]);
            let d = rng.vector(-1.0, 1.0);
            let Some(delta) = dihedral_angle(&a, &b, &c, &d) else {
                continue;
            };
            let (Some(af), Some(ag)) =
                (normal_angle(&a, &b, &c, &u0), normal_angle(&b, &a, &d, &u0))
            else {
                continue;
            };
            let two_pi = 2.0 * std::f64::consts::PI;
            let diff = (af.value + ag.value - delta).rem_euclid(two_pi);
            worst = worst.max(diff.min(two_pi - diff));
        }
        assert!(worst < 1e-12, "δ − (α_f + α_g) = {worst:e} (mod 2π)");
    }

    #[test]
    fn degenerate_input_is_rejected() {
        let (a, b) = (Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0));
        let z = Vector3::new(0.0, 0.0, 1.0);
        assert!(normal_angle(&a, &a, &b, &z).is_none());
        assert!(normal_angle(&a, &b, &Vector3::new(2.0, 0.0, 0.0), &z).is_none());
        let c = Vector3::new(0.3, 1.0, 0.0);
        assert!(normal_angle(&a, &b, &c, &Vector3::new(1.0, 0.0, 0.0)).is_none());
        assert!(normal_angle(&a, &b, &Vector3::new(f64::NAN, 1.0, 0.0), &z).is_none());
        assert!(normal_angle(&a, &b, &c, &z).is_some());
    }
}
