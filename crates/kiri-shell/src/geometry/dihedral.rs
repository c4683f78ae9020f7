//! Signed bending (dihedral) angle at an interior edge, with exact gradient and Hessian.
//!
//! # Definition
//!
//! Stencil `x = [a, b, c, d]`, each a point in mm. The edge runs from `a` to `b`,
//! `e = b − a`, `ℓ = |e|`, `ê = e/ℓ`. Face `f = (c, a, b)` (counter-clockwise) has normal
//! `N_f = (a − c) × (b − c)`; face `g = (d, b, a)` has normal `N_g = (b − d) × (a − d)`.
//!
//! ```text
//! δ = atan2( (N_g × N_f)·ê , N_f·N_g )  ∈ (−π, π]          [rad]
//! ```
//!
//! `δ = 0` when flat; `δ > 0` for a valley (with the edge along +x, `f` at +y and `g` at −y
//! of it, raising both `c` and `d` gives `δ > 0`). The value is evaluated through the
//! identity `(N_g × N_f)·ê = ℓ N_g·(c − d)` (six times the volume of the tetrahedron, times
//! `ℓ`), which is exact algebra and keeps the near-flat value accurate.
//!
//! # Derivatives
//!
//! Vector ordering of the gradient (rad/mm) and Hessian (rad/mm²) is `[a(3), b(3), c(3),
//! d(3)]`: index `3k + i` is coordinate `i` of point `k`.
//!
//! With `P_f = ℓ N_f/|N_f|² = n_f/h_c` and `P_g = ℓ N_g/|N_g|² = n_g/h_d` (unit normals over
//! the altitudes of `c`, `d` above the edge) and the edge-foot parameters
//! `α_f = (c − a)·e/ℓ²`, `α_g = (d − a)·e/ℓ²`, the gradient is exactly
//!
//! ```text
//! ∂δ/∂c = P_f,   ∂δ/∂d = P_g,
//! ∂δ/∂a = −(1 − α_f) P_f − (1 − α_g) P_g,
//! ∂δ/∂b = −α_f P_f − α_g P_g.
//! ```
//!
//! The Hessian is the exact derivative of these expressions (product rule):
//! `dP = (N/|N|²) dℓ + ℓ M dN` with `M = (I − 2 n nᵀ)/|N|²`, `dℓ = ê·(db − da)`, the normals
//! bilinear (`dN_f = [c−b]× da + [a−c]× db + [e]× dc`,
//! `dN_g = [b−d]× da + [d−a]× db − [e]× dd`, `[v]×` the cross-product matrix), and
//! `∇α_f = ( ((2α_f − 1) e − (c − a)),  ((c − a) − 2α_f e),  e,  0 )/ℓ²` over `(a, b, c, d)`
//! (likewise `α_g` with `d`). The `cc` and `dd` blocks reduce to the symmetric closed forms
//! `∓ℓ (N K ᵀ + K Nᵀ)/|N|⁴`, `K = N × e`. The upper block triangle is computed and
//! mirrored, so the returned Hessian is exactly symmetric.
//!
//! None of these expressions involves `δ` itself, so the derivatives are smooth through the
//! flat state and through `|δ| → π`; they only require non-degenerate faces.
//!
//! # Degenerate input
//!
//! [`dihedral`] and [`dihedral_angle`] return `None` for a zero-length edge, for a face
//! whose area is zero to working precision (sine of the angle at `c` resp. `d` below
//! [`DEGENERACY_TOLERANCE`](super::DEGENERACY_TOLERANCE)), and for non-finite coordinates.
//!
//! # Cost
//!
//! The ignored test `bench_dihedral_hessian` times one [`dihedral`] call (value, gradient
//! and full 12×12 Hessian) and [`dihedral_angle`] alone:
//! `cargo test --release -p kiri-shell bench_ -- --ignored --nocapture --test-threads=1`.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::{edge_ok, skew, triangle_ok};

/// Signed bending angle at an edge with its exact derivatives; see the
/// [module docs](self) for the formula and conventions.
#[derive(Clone, Debug, PartialEq)]
pub struct Dihedral {
    /// Signed angle `δ` (rad), in `(−π, π]`; positive for a valley.
    pub value: f64,
    /// `∂δ/∂x` (rad/mm), ordering `[a, b, c, d]`.
    pub grad: SVector<f64, 12>,
    /// `∂²δ/∂x²` (rad/mm²), ordering `[a, b, c, d]`, exactly symmetric.
    pub hess: SMatrix<f64, 12, 12>,
}

/// Signed bending angle `δ` (rad) at edge `a → b` between faces `(c, a, b)` and `(d, b, a)`.
///
/// Value only (cheap: no derivatives). `None` for degenerate input (see module docs).
#[inline]
pub fn dihedral_angle(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
    d: &Vector3<f64>,
) -> Option<f64> {
    let e = b - a;
    let l2 = e.norm_squared();
    let (pa, pb) = (a - c, b - c);
    let (qb, qa) = (b - d, a - d);
    let nf = pa.cross(&pb);
    let ng = qb.cross(&qa);
    let ok = edge_ok(l2)
        && triangle_ok(&pa, &pb, nf.norm_squared())
        && triangle_ok(&qb, &qa, ng.norm_squared());
    if !ok {
        return None;
    }
    let y = l2.sqrt() * ng.dot(&(c - d));
    Some(y.atan2(nf.dot(&ng)))
}

/// Signed bending angle `δ` at edge `a → b` between faces `(c, a, b)` and `(d, b, a)`, with
/// its exact gradient and Hessian with respect to `[a, b, c, d]` (mm → rad).
///
/// `None` for a zero-length edge, a zero-area face or non-finite coordinates (see module
/// docs). Allocation-free.
pub fn dihedral(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
    d: &Vector3<f64>,
) -> Option<Dihedral> {
    dihedral_with(a, b, c, d, true)
}

/// As [`dihedral`], with the Hessian left zero unless `with_hessian` (for gradient-only
/// evaluations; value and gradient are the same bits either way).
pub fn dihedral_with(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
    d: &Vector3<f64>,
    with_hessian: bool,
) -> Option<Dihedral> {
    let e = b - a;
    let l2 = e.norm_squared();
    // Face f = (c, a, b): N_f = (a − c) × (b − c).
    let (pa, pb) = (a - c, b - c);
    let nf = pa.cross(&pb);
    let nf2 = nf.norm_squared();
    // Face g = (d, b, a): N_g = (b − d) × (a − d).
    let (qb, qa) = (b - d, a - d);
    let ng = qb.cross(&qa);
    let ng2 = ng.norm_squared();
    if !(edge_ok(l2) && triangle_ok(&pa, &pb, nf2) && triangle_ok(&qb, &qa, ng2)) {
        return None;
    }

    let l = l2.sqrt();
    let inv_l2 = 1.0 / l2;
    let eh = e * (1.0 / l);

    // Value: (N_g × N_f)·ê = ℓ N_g·(c − d).
    let value = (l * ng.dot(&(c - d))).atan2(nf.dot(&ng));

    // Gradient.
    let inv_f = 1.0 / nf2;
    let inv_g = 1.0 / ng2;
    let wf = nf * inv_f; // N_f/|N_f|²  (1/mm²)
    let wg = ng * inv_g;
    let p_f = wf * l; // ∂δ/∂c = n_f/h_c
    let p_g = wg * l; // ∂δ/∂d = n_g/h_d
    let alpha_f = -pa.dot(&e) * inv_l2; // (c − a)·e/ℓ²
    let alpha_g = -qa.dot(&e) * inv_l2; // (d − a)·e/ℓ²
    let (bf, bg) = (1.0 - alpha_f, 1.0 - alpha_g);
    let g_a = -(p_f * bf + p_g * bg);
    let g_b = -(p_f * alpha_f + p_g * alpha_g);

    let mut grad = SVector::<f64, 12>::zeros();
    grad.fixed_rows_mut::<3>(0).copy_from(&g_a);
    grad.fixed_rows_mut::<3>(3).copy_from(&g_b);
    grad.fixed_rows_mut::<3>(6).copy_from(&p_f);
    grad.fixed_rows_mut::<3>(9).copy_from(&p_g);
    if !with_hessian {
        return Some(Dihedral {
            value,
            grad,
            hess: SMatrix::zeros(),
        });
    }

    // Jacobians of P_f, P_g: D_j = ∂P/∂x_j = (N/|N|²) ∂ℓ/∂x_j + ℓ M [v_j]×,
    // M [v]× = ([v]× − 2 N (N × v)ᵀ/|N|²)/|N|².
    let ms = |n: &Vector3<f64>, inv: f64, v: &Vector3<f64>| -> Matrix3<f64> {
        (skew(v) - n * (n.cross(v) * (2.0 * inv)).transpose()) * (inv * l)
    };
    let wf_e = wf * eh.transpose();
    let wg_e = wg * eh.transpose();
    let df_a = ms(&nf, inv_f, &(-pb)) - wf_e; // [c − b]×
    let df_b = ms(&nf, inv_f, &pa) + wf_e; // [a − c]×
    let dg_a = ms(&ng, inv_g, &qb) - wg_e; // [b − d]×
    let dg_b = ms(&ng, inv_g, &(-qa)) + wg_e; // [d − a]×
    let kf = nf.cross(&e);
    let kg = ng.cross(&e);
    let sf = nf * kf.transpose();
    let sg = ng * kg.transpose();
    let df_c = (sf + sf.transpose()) * (-l * inv_f * inv_f);
    let dg_d = (sg + sg.transpose()) * (l * inv_g * inv_g);

    // Gradients of the foot parameters α (1/mm).
    let ga_f = (e * (2.0 * alpha_f - 1.0) + pa) * inv_l2;
    let gb_f = -(pa + e * (2.0 * alpha_f)) * inv_l2;
    let ga_g = (e * (2.0 * alpha_g - 1.0) + qa) * inv_l2;
    let gb_g = -(qa + e * (2.0 * alpha_g)) * inv_l2;
    let ge = e * inv_l2; // ∂α_f/∂c = ∂α_g/∂d

    // Upper block triangle, H_ij = ∂g_i/∂x_j.
    let h_aa = p_f * ga_f.transpose() + p_g * ga_g.transpose() - df_a * bf - dg_a * bg;
    let h_ab = p_f * gb_f.transpose() + p_g * gb_g.transpose() - df_b * bf - dg_b * bg;
    let h_ac = p_f * ge.transpose() - df_c * bf;
    let h_ad = p_g * ge.transpose() - dg_d * bg;
    let h_bb = -(p_f * gb_f.transpose() + p_g * gb_g.transpose() + df_b * alpha_f + dg_b * alpha_g);
    let h_bc = -(p_f * ge.transpose() + df_c * alpha_f);
    let h_bd = -(p_g * ge.transpose() + dg_d * alpha_g);

    let mut hess = SMatrix::<f64, 12, 12>::zeros();
    {
        let mut put = |i: usize, j: usize, m: &Matrix3<f64>| {
            hess.fixed_view_mut::<3, 3>(3 * i, 3 * j).copy_from(m);
            if i != j {
                hess.fixed_view_mut::<3, 3>(3 * j, 3 * i).tr_copy_from(m);
            }
        };
        put(0, 0, &((h_aa + h_aa.transpose()) * 0.5));
        put(0, 1, &h_ab);
        put(0, 2, &h_ac);
        put(0, 3, &h_ad);
        put(1, 1, &((h_bb + h_bb.transpose()) * 0.5));
        put(1, 2, &h_bc);
        put(1, 3, &h_bd);
        put(2, 2, &df_c);
        put(3, 3, &dg_d);
        // (c, d) block is identically zero.
    }

    Some(Dihedral { value, grad, hess })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_util::{atan2, cross, dot, pack, point, rel_err, sub, Rng};
    use nalgebra::{Isometry3, Translation3};
    use num_dual::{hessian, DualNum};
    use std::f64::consts::{FRAC_PI_2, PI};

    /// The definition, literally: δ = atan2((N_g × N_f)·ê, N_f·N_g), generic over dual numbers.
    fn dihedral_ref<D: DualNum<Primitive = f64>>(x: &[D]) -> D {
        let (a, b, c, d) = (point(x, 0), point(x, 1), point(x, 2), point(x, 3));
        let nf = cross(&sub(&a, &c), &sub(&b, &c));
        let ng = cross(&sub(&b, &d), &sub(&a, &d));
        let e = sub(&b, &a);
        let y = dot(&cross(&ng, &nf), &e) / dot(&e, &e).sqrt();
        atan2(y, dot(&nf, &ng))
    }

    fn eval(x: &SVector<f64, 12>) -> Option<Dihedral> {
        let p = |k: usize| x.fixed_rows::<3>(3 * k).into_owned();
        dihedral(&p(0), &p(1), &p(2), &p(3))
    }

    fn angle(x: &SVector<f64, 12>) -> f64 {
        let p = |k: usize| x.fixed_rows::<3>(3 * k).into_owned();
        dihedral_angle(&p(0), &p(1), &p(2), &p(3)).unwrap()
    }

    /// A stencil with dihedral angle exactly `delta` in exact arithmetic: edge along +x in a
    /// local frame, `f` tilted by `+δ/2` from +y, `g` by `+δ/2` from −y (a valley for δ > 0),
    /// random edge length, altitudes and foot positions (including obtuse feet), then a
    /// random rigid motion unless `local`.
    fn config(rng: &mut Rng, delta: f64, local: bool) -> [Vector3<f64>; 4] {
        let l = rng.uniform(0.5, 2.0);
        let (sf, sg) = (rng.uniform(-0.5, 1.5) * l, rng.uniform(-0.5, 1.5) * l);
        let (hf, hg) = (rng.uniform(0.2, 2.0) * l, rng.uniform(0.2, 2.0) * l);
        let (st, ct) = (0.5 * delta).sin_cos();
        let p = [
            Vector3::zeros(),
            Vector3::new(l, 0.0, 0.0),
            Vector3::new(sf, hf * ct, hf * st),
            Vector3::new(sg, -hg * ct, hg * st),
        ];
        if local {
            return p;
        }
        let iso = Isometry3::from_parts(
            Translation3::from(rng.vector(-10.0, 10.0)),
            rng.rotation().into(),
        );
        p.map(|v| iso.transform_point(&v.into()).coords)
    }

    /// The angles tested: exactly flat, near flat, ±2.5, near ±π, near ±π/2, random.
    fn cases(rng: &mut Rng) -> Vec<(f64, bool)> {
        let mut v = vec![(0.0, true), (0.0, false), (1e-8, true), (-1e-8, true)];
        for &d in &[
            0.0,
            1e-8,
            -1e-8,
            1e-12,
            2.5,
            -2.5,
            FRAC_PI_2,
            -FRAC_PI_2,
            3.0,
            -3.0,
            PI - 1e-3,
            -(PI - 1e-3),
            PI - 1e-6,
        ] {
            for _ in 0..4 {
                v.push((d, false));
            }
        }
        for _ in 0..60 {
            v.push((rng.uniform(-3.1, 3.1), false));
        }
        v
    }

    #[test]
    fn matches_num_dual_value_gradient_hessian() {
        let mut rng = Rng::new(0x5eed_d1ed);
        let (mut ev, mut eg, mut eh, mut et) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let cs = cases(&mut rng);
        assert!(cs.len() >= 50);
        for (delta, local) in cs {
            let p = config(&mut rng, delta, local);
            let x = pack::<12>(&p);
            let r = eval(&x).expect("non-degenerate");
            let (v0, g0, h0) = hessian(|x| dihedral_ref(x.as_slice()), &x);
            ev = ev.max((r.value - v0).abs());
            // Against the construction angle (the branch cut ±π excepted).
            et = et.max((r.value - delta).abs());
            let e_g = rel_err(r.grad.as_slice(), g0.as_slice(), 0.0);
            let e_h = rel_err(r.hess.as_slice(), h0.as_slice(), 0.0);
            assert!(e_g <= 1e-9, "grad rel err {e_g:e} at δ = {delta}");
            assert!(e_h <= 1e-9, "hess rel err {e_h:e} at δ = {delta}");
            eg = eg.max(e_g);
            eh = eh.max(e_h);
        }
        assert!(ev <= 1e-13, "value err {ev:e}");
        assert!(et <= 1e-12, "value vs construction err {et:e}");
        println!("dihedral vs num-dual: |Δvalue| ≤ {ev:.2e}, |δ − δ_construct| ≤ {et:.2e}, grad rel ≤ {eg:.2e}, hess rel ≤ {eh:.2e}");
    }

    #[test]
    fn exactly_flat_and_sign() {
        let mut rng = Rng::new(7);
        for _ in 0..20 {
            let p = config(&mut rng, 0.0, true);
            let r = dihedral(&p[0], &p[1], &p[2], &p[3]).unwrap();
            assert_eq!(r.value, 0.0);
            assert!(
                r.value.is_finite() && r.grad.iter().chain(r.hess.iter()).all(|v| v.is_finite())
            );
        }
        // Valley: edge along +x, f at +y, g at −y, c and d raised.
        let a = Vector3::new(0.0, 0.0, 0.0);
        let b = Vector3::new(1.0, 0.0, 0.0);
        let c = Vector3::new(0.5, 1.0, 0.3);
        let d = Vector3::new(0.5, -1.0, 0.3);
        let v = dihedral(&a, &b, &c, &d).unwrap().value;
        assert!(v > 0.0);
        assert!((v - 2.0 * 0.3f64.atan()).abs() < 1e-15);
        assert!((dihedral_angle(&a, &b, &c, &d).unwrap() - v).abs() == 0.0);
        // Mountain.
        let c = Vector3::new(0.5, 1.0, -0.3);
        let d = Vector3::new(0.5, -1.0, -0.3);
        assert!(dihedral(&a, &b, &c, &d).unwrap().value < 0.0);
    }

    #[test]
    fn finite_differences() {
        let mut rng = Rng::new(11);
        let (mut eg, mut eh) = (0.0f64, 0.0f64);
        for &delta in &[0.0, 1e-8, 0.7, -1.9, 2.5, -2.5] {
            let x = pack::<12>(&config(&mut rng, delta, false));
            let r = eval(&x).unwrap();
            let step = 1e-5;
            let mut g_fd = SVector::<f64, 12>::zeros();
            let mut h_fd = SMatrix::<f64, 12, 12>::zeros();
            for i in 0..12 {
                let (mut xp, mut xm) = (x, x);
                xp[i] += step;
                xm[i] -= step;
                g_fd[i] = (angle(&xp) - angle(&xm)) / (2.0 * step);
                let dg = (eval(&xp).unwrap().grad - eval(&xm).unwrap().grad) / (2.0 * step);
                h_fd.set_column(i, &dg);
            }
            eg = eg.max(rel_err(g_fd.as_slice(), r.grad.as_slice(), 0.0));
            eh = eh.max(rel_err(h_fd.as_slice(), r.hess.as_slice(), 0.0));
        }
        assert!(eg < 1e-8, "FD grad rel err {eg:e}");
        assert!(eh < 1e-7, "FD hess rel err {eh:e}");
        println!("dihedral central FD: grad rel ≤ {eg:.2e}, hess rel ≤ {eh:.2e}");
    }

    #[test]
    fn symmetry_and_invariance() {
        let mut rng = Rng::new(23);
        let (mut e_rot, mut e_tr, mut e_cov, mut e_tq, mut e_htr) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for _ in 0..100 {
            let delta = rng.uniform(-3.0, 3.0);
            let p = config(&mut rng, delta, false);
            let r = dihedral(&p[0], &p[1], &p[2], &p[3]).unwrap();
            assert_eq!(r.hess, r.hess.transpose(), "Hessian not exactly symmetric");

            // Rigid motion: value invariant, gradient blocks rotate with the frame.
            let rot = rng.rotation();
            let t = rng.vector(-5.0, 5.0);
            let q = p.map(|v| rot * v + t);
            let s = dihedral(&q[0], &q[1], &q[2], &q[3]).unwrap();
            e_rot = e_rot.max((s.value - r.value).abs());
            let gscale = r.grad.amax();
            for k in 0..4 {
                let gk: Vector3<f64> = r.grad.fixed_rows::<3>(3 * k).into_owned();
                let sk: Vector3<f64> = s.grad.fixed_rows::<3>(3 * k).into_owned();
                e_cov = e_cov.max((rot * gk - sk).amax() / gscale);
            }

            // Translations: Σ_k grad_k = 0, and each Hessian row sums to zero over the
            // four blocks; rotations: Σ_k x_k × grad_k = 0.
            let mut sum = Vector3::zeros();
            let mut torque = Vector3::zeros();
            for k in 0..4 {
                let gk: Vector3<f64> = r.grad.fixed_rows::<3>(3 * k).into_owned();
                sum += gk;
                torque += (p[k] - p[0]).cross(&gk);
            }
            e_tr = e_tr.max(sum.amax() / gscale);
            e_tq = e_tq.max(torque.amax() / gscale);
            let hscale = r.hess.amax();
            for i in 0..12 {
                for j in 0..3 {
                    let s: f64 = (0..4).map(|k| r.hess[(i, 3 * k + j)]).sum();
                    e_htr = e_htr.max(s.abs() / hscale);
                }
            }
        }
        assert!(e_rot < 1e-12, "rigid-motion value change {e_rot:e}");
        assert!(e_cov < 1e-10, "gradient covariance {e_cov:e}");
        assert!(e_tr < 1e-13, "Σ grad {e_tr:e}");
        assert!(e_tq < 1e-12, "Σ x × grad {e_tq:e}");
        assert!(e_htr < 1e-13, "Hessian row sums {e_htr:e}");
        println!(
            "dihedral invariance: |Δδ| rigid ≤ {e_rot:.2e}, grad covariance ≤ {e_cov:.2e}, \
             Σgrad ≤ {e_tr:.2e}, Σx×grad ≤ {e_tq:.2e}, Hessian row sums ≤ {e_htr:.2e}"
        );
    }

    #[test]
    fn smooth_through_flat() {
        // Same stencil (same seed) at δ = 0 and δ = ±1e-8: the derivatives differ by O(δ),
        // and the small angles come out with their sign and full relative accuracy.
        for local in [true, false] {
            for seed in 0..10 {
                let at = |d: f64| {
                    let p = config(&mut Rng::new(seed), d, local);
                    dihedral(&p[0], &p[1], &p[2], &p[3]).unwrap()
                };
                let flat = at(0.0);
                assert!(flat.value.abs() < 1e-14);
                for d in [1e-8, -1e-8] {
                    let r = at(d);
                    let tol = if local { 1e-12 * d.abs() } else { 1e-13 };
                    assert!((r.value - d).abs() <= tol, "δ = {} vs {d}", r.value);
                    assert!(rel_err(r.grad.as_slice(), flat.grad.as_slice(), 0.0) < 1e-7);
                    assert!(rel_err(r.hess.as_slice(), flat.hess.as_slice(), 0.0) < 1e-7);
                }
            }
        }
    }

    /// Without the Hessian, value and gradient are the full evaluation's bits and the
    /// Hessian is zero (random stencils, both configurations).
    #[test]
    fn gradient_only_matches_the_full_evaluation() {
        for local in [true, false] {
            for seed in 0..10 {
                let p = config(&mut Rng::new(seed), 0.3, local);
                let full = dihedral(&p[0], &p[1], &p[2], &p[3]).unwrap();
                let part = dihedral_with(&p[0], &p[1], &p[2], &p[3], false).unwrap();
                assert_eq!(part.value.to_bits(), full.value.to_bits());
                assert!(part
                    .grad
                    .iter()
                    .zip(full.grad.iter())
                    .all(|(x, y)| x.to_bits() == y.to_bits()));
                assert!(part.hess.iter().all(|&h| h == 0.0));
                assert!(full.hess.iter().any(|&h| h != 0.0));
            }
        }
    }

    #[test]
    fn degenerate_input_is_none() {
        let a = Vector3::new(0.0, 0.0, 0.0);
        let b = Vector3::new(1.0, 0.0, 0.0);
        let c = Vector3::new(0.3, 1.0, 0.0);
        let d = Vector3::new(0.6, -1.0, 0.2);
        assert!(dihedral(&a, &b, &c, &d).is_some());
        // Zero-length edge.
        assert!(dihedral(&a, &a, &c, &d).is_none());
        assert!(dihedral_angle(&a, &a, &c, &d).is_none());
        // c, resp. d, on the edge line (zero-area face), also beyond the end points.
        for t in [0.4, -2.0, 3.0] {
            let on = Vector3::new(t, 0.0, 0.0);
            assert!(dihedral(&a, &b, &on, &d).is_none());
            assert!(dihedral(&a, &b, &c, &on).is_none());
            assert!(dihedral_angle(&a, &b, &on, &d).is_none());
            assert!(dihedral_angle(&a, &b, &c, &on).is_none());
        }
        // Coincident vertices.
        assert!(dihedral(&a, &b, &a, &d).is_none());
        assert!(dihedral(&a, &b, &c, &b).is_none());
        // Collinear up to rounding.
        let near = Vector3::new(0.5, 1e-18, 0.0);
        assert!(dihedral(&a, &b, &near, &d).is_none());
        // Non-finite coordinates.
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for k in 0..4 {
                for i in 0..3 {
                    let mut p = [a, b, c, d];
                    p[k][i] = bad;
                    assert!(dihedral(&p[0], &p[1], &p[2], &p[3]).is_none());
                    assert!(dihedral_angle(&p[0], &p[1], &p[2], &p[3]).is_none());
                }
            }
        }
        // Thin but valid faces still work and stay finite.
        let thin = Vector3::new(0.5, 1e-6, 0.0);
        let r = dihedral(&a, &b, &thin, &d).unwrap();
        assert!(r.grad.iter().chain(r.hess.iter()).all(|v| v.is_finite()));
    }

    /// Time per full `dihedral` call (value + gradient + Hessian), in release:
    /// `cargo test --release -p kiri-shell bench_dihedral -- --ignored --nocapture`.
    #[test]
    #[ignore = "micro-benchmark; run in release with --ignored --nocapture"]
    fn bench_dihedral_hessian() {
        use std::hint::black_box;
        use std::time::Instant;
        let mut rng = Rng::new(99);
        let stencils: Vec<[Vector3<f64>; 4]> = (0..1024)
            .map(|_| {
                let delta = rng.uniform(-3.0, 3.0);
                config(&mut rng, delta, false)
            })
            .collect();
        let mut acc = 0.0;
        let n_rep = 2000;
        for s in &stencils {
            acc += dihedral(&s[0], &s[1], &s[2], &s[3]).unwrap().hess[(0, 0)];
        }
        let t = Instant::now();
        for _ in 0..n_rep {
            for s in &stencils {
                let s = black_box(s);
                let r = dihedral(&s[0], &s[1], &s[2], &s[3]).unwrap();
                acc += black_box(&r).hess[(5, 7)];
            }
        }
        let dt = t.elapsed().as_secs_f64() / (n_rep * stencils.len()) as f64;
        let t2 = Instant::now();
        for _ in 0..n_rep {
            for s in &stencils {
                let s = black_box(s);
                acc += dihedral_angle(&s[0], &s[1], &s[2], &s[3]).unwrap();
            }
        }
        let dt2 = t2.elapsed().as_secs_f64() / (n_rep * stencils.len()) as f64;
        black_box(acc);
        println!(
            "dihedral (value+grad+Hessian): {:.1} ns/call; dihedral_angle: {:.1} ns/call; \
             12k edges: {:.3} ms",
            dt * 1e9,
            dt2 * 1e9,
            dt * 12e3 * 1e3
        );
    }
}
