//! Altitude of a triangle vertex over the opposite edge, with exact gradient and Hessian.
//!
//! # Definition
//!
//! Stencil `x = [c, a, b]`, each a point in mm. With `N = (a − c) × (b − c)`, `r = |N|`,
//! `n = N/r`, `e = b − a`, `ℓ = |e|`, `ê = e/ℓ`:
//!
//! ```text
//! h = |(a − c) × (b − c)| / |b − a| = r/ℓ        [mm]
//! ```
//!
//! the distance of `c` from the line through `a` and `b` (twice the area over the base).
//!
//! # Derivatives
//!
//! Ordering of the gradient (dimensionless, mm/mm) and Hessian (1/mm) is `[c(3), a(3),
//! b(3)]`: index `3k + i` is coordinate `i` of point `k`.
//!
//! `N` is bilinear with `∂N/∂c = [e]×`, `∂N/∂a = [c − b]×`, `∂N/∂b = [a − c]×` (`[v]×` the
//! cross-product matrix), so `∂r/∂x_k = [v_k]×ᵀ n = n × v_k`, and
//!
//! ```text
//! ∂h/∂c = (n × e)/ℓ,  ∂h/∂a = (n × (c − b))/ℓ + (h/ℓ) ê,  ∂h/∂b = (n × (a − c))/ℓ − (h/ℓ) ê.
//! ```
//!
//! (`∂h/∂c` is the unit vector in the face plane pointing from the edge to `c`.) The
//! Hessian is
//!
//! ```text
//! ∇²h = ∇²r/ℓ − (∇r ∇ℓᵀ + ∇ℓ ∇rᵀ)/ℓ² + r (2 ∇ℓ ∇ℓᵀ/ℓ³ − ∇²ℓ/ℓ²),
//! ∇²r = Jᵀ (I − n nᵀ)/r J + T,
//! ```
//!
//! with `J = [[e]×, [c−b]×, [a−c]×]` (3×9), `T` the constant Hessian of the triple product
//! `n·((a − c) × (b − c))` at fixed `n` (blocks `T_ab = T_bc = T_ca = −[n]×`, their
//! transposes below the diagonal, zero diagonal blocks), `∇ℓ = (0, −ê, ê)` and
//! `∇²ℓ = (I − ê êᵀ)/ℓ` on the `aa`, `bb` blocks, its negative on `ab`, `ba`. The upper
//! block triangle is assembled and mirrored, so the Hessian is exactly symmetric.
//!
//! # Degenerate input
//!
//! [`altitude`] and [`altitude_value`] return `None` for a zero-length edge `ab`, a triangle
//! whose area is zero to working precision (sine of the angle at `c` below
//! [`DEGENERACY_TOLERANCE`](super::DEGENERACY_TOLERANCE); the gradient of `h` is not defined
//! at `h = 0`), and for non-finite coordinates.
//!
//! # Cost
//!
//! The ignored test `bench_altitude_hessian` times one call (value, gradient, 9×9 Hessian).
//! The face energy does not call it: [`FaceAltitudes`](super::FaceAltitudes) gets a face's
//! three altitudes from one area Hessian.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::{edge_ok, skew, triangle_ok};

/// Altitude of `c` over the line `ab` with its exact derivatives; see the
/// [module docs](self) for the formula and conventions.
#[derive(Clone, Debug, PartialEq)]
pub struct Altitude {
    /// Altitude `h` (mm), positive.
    pub value: f64,
    /// `∂h/∂x` (mm/mm), ordering `[c, a, b]`.
    pub grad: SVector<f64, 9>,
    /// `∂²h/∂x²` (1/mm), ordering `[c, a, b]`, exactly symmetric.
    pub hess: SMatrix<f64, 9, 9>,
}

/// Altitude `h = |(a − c) × (b − c)|/|b − a|` (mm) of `c` over the line through `a`, `b`.
///
/// Value only. Returns `None` for degenerate input (see module docs) even though the value
/// itself would be defined, for consistency with [`altitude`].
#[inline]
pub fn altitude_value(c: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> Option<f64> {
    let (pa, pb) = (a - c, b - c);
    let n = pa.cross(&pb);
    let n2 = n.norm_squared();
    let l2 = (b - a).norm_squared();
    if !(edge_ok(l2) && triangle_ok(&pa, &pb, n2)) {
        return None;
    }
    Some((n2 / l2).sqrt())
}

/// Altitude `h` of `c` over the line through `a` and `b`, with its exact gradient and
/// Hessian with respect to `[c, a, b]` (mm).
///
/// `None` for a zero-length edge, a zero-area triangle or non-finite coordinates (see
/// module docs). Allocation-free.
pub fn altitude(c: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> Option<Altitude> {
    let (pa, pb) = (a - c, b - c);
    let nn = pa.cross(&pb);
    let r2 = nn.norm_squared();
    let e = b - a;
    let l2 = e.norm_squared();
    if !(edge_ok(l2) && triangle_ok(&pa, &pb, r2)) {
        return None;
    }
    let r = r2.sqrt();
    let l = l2.sqrt();
    let inv_l = 1.0 / l;
    let n = nn * (1.0 / r);
    let eh = e * inv_l;
    let h = r * inv_l;

    // Edge vectors whose skew matrices are ∂N/∂x_k, k = c, a, b.
    let v = [e, -pb, pa];
    // ∇r blocks and ∇ℓ blocks.
    let dr = [n.cross(&v[0]), n.cross(&v[1]), n.cross(&v[2])];
    let dl = [Vector3::zeros(), -eh, eh];

    let mut grad = SVector::<f64, 9>::zeros();
    for k in 0..3 {
        let g = dr[k] * inv_l - dl[k] * (h * inv_l);
        grad.fixed_rows_mut::<3>(3 * k).copy_from(&g);
    }

    // J_kᵀ P J_m with P = (I − n nᵀ)/r and J_k = [v_k]×:
    // = −([v_k]× [v_m]× − (v_k × n)(n × v_m)ᵀ)/r = (−[v_k]× [v_m]× − dr_k dr_mᵀ)/r.
    let sk = [skew(&v[0]), skew(&v[1]), skew(&v[2])];
    let sn = skew(&n);
    let proj_l = (Matrix3::identity() - eh * eh.transpose()) * inv_l; // ∇²ℓ block
    let inv_r = 1.0 / r;
    let mut hess = SMatrix::<f64, 9, 9>::zeros();
    for k in 0..3 {
        for m in k..3 {
            let mut hr = -(sk[k] * sk[m] + dr[k] * dr[m].transpose()) * inv_r;
            // Triple-product term T (upper blocks): T_ca = −[n]×, T_cb = +[n]×, T_ab = −[n]×.
            match (k, m) {
                (0, 1) | (1, 2) => hr -= sn,
                (0, 2) => hr += sn,
                _ => {}
            }
            let mut hb = hr * inv_l
                - (dr[k] * dl[m].transpose() + dl[k] * dr[m].transpose()) * (inv_l * inv_l)
                + dl[k] * dl[m].transpose() * (2.0 * h * inv_l * inv_l);
            // −r ∇²ℓ/ℓ² = −(h/ℓ) ∇²ℓ: +proj on aa, bb; −proj on ab.
            match (k, m) {
                (1, 1) | (2, 2) => hb -= proj_l * (h * inv_l),
                (1, 2) => hb += proj_l * (h * inv_l),
                _ => {}
            }
            if k == m {
                hb = (hb + hb.transpose()) * 0.5;
            }
            hess.fixed_view_mut::<3, 3>(3 * k, 3 * m).copy_from(&hb);
            if k != m {
                hess.fixed_view_mut::<3, 3>(3 * m, 3 * k).tr_copy_from(&hb);
            }
        }
    }

    Some(Altitude {
        value: h,
        grad,
        hess,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_util::{cross, dot, pack, point, random_triangle, rel_err, sub, Rng};
    use num_dual::{hessian, DualNum};

    /// The definition, literally, generic over dual numbers; ordering [c, a, b].
    fn altitude_ref<D: DualNum<Primitive = f64>>(x: &[D]) -> D {
        let (c, a, b) = (point(x, 0), point(x, 1), point(x, 2));
        let n = cross(&sub(&a, &c), &sub(&b, &c));
        let e = sub(&b, &a);
        dot(&n, &n).sqrt() / dot(&e, &e).sqrt()
    }

    fn eval(x: &SVector<f64, 9>) -> Altitude {
        let p = |k: usize| x.fixed_rows::<3>(3 * k).into_owned();
        altitude(&p(0), &p(1), &p(2)).unwrap()
    }

    fn config(rng: &mut Rng) -> ([Vector3<f64>; 3], f64) {
        random_triangle(rng)
    }

    #[test]
    fn matches_num_dual_value_gradient_hessian() {
        let mut rng = Rng::new(0xa17);
        let (mut ev, mut eg, mut eh) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..200 {
            let (p, h) = config(&mut rng);
            let x = pack::<9>(&p);
            let r = eval(&x);
            let (v0, g0, h0) = hessian(|x| altitude_ref(x.as_slice()), &x);
            ev = ev
                .max((r.value - v0).abs() / v0)
                .max((r.value - h).abs() / h);
            let e_g = rel_err(r.grad.as_slice(), g0.as_slice(), 0.0);
            let e_h = rel_err(r.hess.as_slice(), h0.as_slice(), 0.0);
            assert!(e_g <= 1e-9 && e_h <= 1e-9, "grad {e_g:e} hess {e_h:e}");
            eg = eg.max(e_g);
            eh = eh.max(e_h);
            assert_eq!(r.hess, r.hess.transpose());
        }
        // Thin triangles (h/ℓ down to 1e-3) lose a few digits of relative value accuracy
        // to the cancellation in (a − c) × (b − c) at coordinates ~10 mm.
        assert!(ev <= 1e-10, "value rel err {ev:e}");
        println!(
            "altitude vs num-dual: value rel ≤ {ev:.2e}, grad rel ≤ {eg:.2e}, hess rel ≤ {eh:.2e}"
        );
    }

    #[test]
    fn finite_differences_and_invariance() {
        let mut rng = Rng::new(3);
        let (mut eg, mut eh, mut etr) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..20 {
            let (p, _) = config(&mut rng);
            let x = pack::<9>(&p);
            let r = eval(&x);
            let step = 1e-6 * r.value.max(1e-2);
            let mut g_fd = SVector::<f64, 9>::zeros();
            let mut h_fd = SMatrix::<f64, 9, 9>::zeros();
            for i in 0..9 {
                let (mut xp, mut xm) = (x, x);
                xp[i] += step;
                xm[i] -= step;
                let (rp, rm) = (eval(&xp), eval(&xm));
                g_fd[i] = (rp.value - rm.value) / (2.0 * step);
                h_fd.set_column(i, &((rp.grad - rm.grad) / (2.0 * step)));
            }
            eg = eg.max(rel_err(g_fd.as_slice(), r.grad.as_slice(), 0.0));
            eh = eh.max(rel_err(h_fd.as_slice(), r.hess.as_slice(), 0.0));
            // Translation invariance: Σ grad blocks = 0, Hessian rows sum to zero.
            let sum: Vector3<f64> = (0..3)
                .map(|k| r.grad.fixed_rows::<3>(3 * k).into_owned())
                .sum();
            etr = etr.max(sum.amax());
            for i in 0..9 {
                for j in 0..3 {
                    let s: f64 = (0..3).map(|k| r.hess[(i, 3 * k + j)]).sum();
                    etr = etr.max(s.abs() / r.hess.amax());
                }
            }
            // ∂h/∂c is the in-plane unit vector from the edge towards c.
            let gc: Vector3<f64> = r.grad.fixed_rows::<3>(0).into_owned();
            assert!((gc.norm() - 1.0).abs() < 1e-12);
        }
        assert!(eg < 1e-6 && eh < 1e-5, "FD grad {eg:e} hess {eh:e}");
        assert!(etr < 1e-13, "translation {etr:e}");
        println!("altitude central FD: grad rel ≤ {eg:.2e}, hess rel ≤ {eh:.2e}; Σ ≤ {etr:.2e}");
    }

    #[test]
    fn simple_values_and_degenerate_input() {
        let c = Vector3::new(0.3, 2.0, 0.0);
        let a = Vector3::new(0.0, 0.0, 0.0);
        let b = Vector3::new(1.5, 0.0, 0.0);
        let r = altitude(&c, &a, &b).unwrap();
        assert!((r.value - 2.0).abs() < 1e-15);
        assert!((altitude_value(&c, &a, &b).unwrap() - 2.0).abs() < 1e-15);
        let gc: Vector3<f64> = r.grad.fixed_rows::<3>(0).into_owned();
        assert!((gc - Vector3::y()).amax() < 1e-15);
        // Degenerate: zero-length edge, collinear c, coincident points, non-finite.
        assert!(altitude(&c, &a, &a).is_none());
        assert!(altitude_value(&c, &a, &a).is_none());
        for t in [0.5, -1.0, 4.0] {
            let on = Vector3::new(t, 0.0, 0.0);
            assert!(altitude(&on, &a, &b).is_none());
            assert!(altitude_value(&on, &a, &b).is_none());
        }
        assert!(altitude(&a, &a, &b).is_none());
        assert!(altitude(&Vector3::new(0.5, 1e-18, 0.0), &a, &b).is_none());
        for bad in [f64::NAN, f64::INFINITY] {
            for k in 0..3 {
                for i in 0..3 {
                    let mut p = [c, a, b];
                    p[k][i] = bad;
                    assert!(altitude(&p[0], &p[1], &p[2]).is_none());
                    assert!(altitude_value(&p[0], &p[1], &p[2]).is_none());
                }
            }
        }
    }

    /// `cargo test --release -p kiri-shell bench_altitude -- --ignored --nocapture`.
    #[test]
    #[ignore = "micro-benchmark; run in release with --ignored --nocapture"]
    fn bench_altitude_hessian() {
        use std::hint::black_box;
        use std::time::Instant;
        let mut rng = Rng::new(98);
        let tris: Vec<[Vector3<f64>; 3]> = (0..1024).map(|_| config(&mut rng).0).collect();
        let n_rep = 2000;
        let mut acc = 0.0;
        let t = Instant::now();
        for _ in 0..n_rep {
            for s in &tris {
                let s = black_box(s);
                let r = altitude(&s[0], &s[1], &s[2]).unwrap();
                acc += black_box(&r).hess[(2, 7)];
            }
        }
        let dt = t.elapsed().as_secs_f64() / (n_rep * tris.len()) as f64;
        black_box(acc);
        println!("altitude (value+grad+Hessian): {:.1} ns/call", dt * 1e9);
    }
}
