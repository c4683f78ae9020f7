//! Preconditioned conjugate gradients for `A p = b` with a symmetric positive definite
//! preconditioner `M` (here: the Cholesky factorization of the Hessian at an earlier Newton
//! iterate). Used for inexact Newton steps: when the Hessian has drifted little since the
//! last factorization, a few PCG iterations (one triangular solve and one sparse
//! matrix-vector product each) replace a new factorization.

/// How a PCG run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PcgOutcome {
    /// `‖b − A p‖ ≤ tol·‖b‖` after this many iterations.
    Converged {
        /// Iterations taken (one preconditioner solve each, plus the initial one).
        iterations: usize,
    },
    /// A search direction `d` with `dᵀA d ≤ 0`: `A` is not positive definite.
    NegativeCurvature,
    /// The iteration limit was reached; the relative residual reached is given.
    NotConverged {
        /// `‖b − A p‖ / ‖b‖` at the end.
        relative_residual: f64,
    },
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// PCG gives up (`NotConverged`) once the residual has grown past `‖b‖` after this many
/// iterations: the preconditioner is then too far from `A` for a few iterations to meet a
/// Newton forcing term, and a new factorization is cheaper than more iterations.
pub const GIVE_UP_AFTER: usize = 2;

/// Solves `A p = b` from `p = 0` by PCG. `apply_a(v, out)` sets `out = A v`;
/// `apply_m_inv(v)` replaces `v` by `M⁻¹ v`, returning `false` if it cannot. Stops when
/// the residual norm is at most `tol·‖b‖`, after `max_iterations` products with `A`, or
/// early (see [`GIVE_UP_AFTER`]). `p` holds the last iterate in every case.
pub fn pcg(
    b: &[f64],
    p: &mut [f64],
    tol: f64,
    max_iterations: usize,
    mut apply_a: impl FnMut(&[f64], &mut [f64]),
    mut apply_m_inv: impl FnMut(&mut [f64]) -> bool,
) -> PcgOutcome {
    let n = b.len();
    p.iter_mut().for_each(|v| *v = 0.0);
    let b_norm = dot(b, b).sqrt();
    if b_norm == 0.0 {
        return PcgOutcome::Converged { iterations: 0 };
    }
    let mut r = b.to_vec();
    let mut z = r.clone();
    if !apply_m_inv(&mut z) {
        return PcgOutcome::NotConverged {
            relative_residual: 1.0,
        };
    }
    let mut d = z.clone();
    let mut ad = vec![0.0; n];
    let mut rz = dot(&r, &z);
    let mut relative = 1.0;
    for it in 1..=max_iterations {
        apply_a(&d, &mut ad);
        let curvature = dot(&d, &ad);
        if !(curvature > 0.0) {
            return PcgOutcome::NegativeCurvature;
        }
        let step = rz / curvature;
        for i in 0..n {
            p[i] += step * d[i];
            r[i] -= step * ad[i];
        }
        relative = dot(&r, &r).sqrt() / b_norm;
        if relative <= tol {
            return PcgOutcome::Converged { iterations: it };
        }
        if it == max_iterations || (it >= GIVE_UP_AFTER && relative > 1.0) {
            break;
        }
        z.copy_from_slice(&r);
        if !apply_m_inv(&mut z) {
            break;
        }
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            d[i] = z[i] + beta * d[i];
        }
    }
    PcgOutcome::NotConverged {
        relative_residual: relative,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tridiagonal SPD test matrix: `2 + s_i` on the diagonal, −1 off it.
    fn apply(s: &[f64], v: &[f64], out: &mut [f64]) {
        let n = v.len();
        for i in 0..n {
            let mut y = (2.0 + s[i]) * v[i];
            if i > 0 {
                y -= v[i - 1];
            }
            if i + 1 < n {
                y -= v[i + 1];
            }
            out[i] = y;
        }
    }

    /// `‖b − A p‖ / ‖b‖`, recomputed from `A`.
    fn relative_residual_of(apply_a: impl Fn(&[f64], &mut [f64]), p: &[f64], b: &[f64]) -> f64 {
        let mut ap = vec![0.0; p.len()];
        apply_a(p, &mut ap);
        let r = ap.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>();
        (r / dot(b, b)).sqrt()
    }

    /// `A = diag(1, 100, 1, 100, …)` preconditioned by the positive definite
    /// `(I + cK)(I + cK)ᵀ` (`K` the ones of the subdiagonal), which is far from `A⁻¹`. With
    /// `c = 1` the residual grows past `‖b‖` at once and stays there (1.40, 1.37, … 1.30 ×
    /// `‖b‖` over eight iterations, computed beforehand by an independent script): PCG
    /// stops after `GIVE_UP_AFTER` products and reports the residual it reached (recomputed
    /// here). With `c = 0.5` the residual exceeds `‖b‖` only at the first iteration (1.58,
    /// then 0.10): no early stop, and PCG converges.
    #[test]
    fn pcg_gives_up_when_the_residual_grows() {
        let n = 60;
        let a: Vec<f64> = (0..n)
            .map(|i| if i % 2 == 0 { 1.0 } else { 100.0 })
            .collect();
        let b: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { 1.0 } else { 0.0 }).collect();
        let apply_a = |v: &[f64], o: &mut [f64]| {
            for i in 0..n {
                o[i] = a[i] * v[i];
            }
        };
        let precondition = |c: f64, v: &mut [f64]| {
            let y: Vec<f64> = (0..n)
                .map(|i| v[i] + if i + 1 < n { c * v[i + 1] } else { 0.0 })
                .collect();
            for i in 0..n {
                v[i] = y[i] + if i > 0 { c * y[i - 1] } else { 0.0 };
            }
            true
        };
        let mut p = vec![0.0; n];
        let mut products = 0;
        let out = pcg(
            &b,
            &mut p,
            1e-10,
            40,
            |v, o| {
                products += 1;
                apply_a(v, o)
            },
            |v| precondition(1.0, v),
        );
        let PcgOutcome::NotConverged { relative_residual } = out else {
            panic!("{out:?}")
        };
        assert_eq!(
            products, GIVE_UP_AFTER,
            "stopped early ({relative_residual})"
        );
        let rel = relative_residual_of(apply_a, &p, &b);
        assert!(rel > 1.0, "the residual grew: {rel}");
        assert!(
            (rel - relative_residual).abs() <= 1e-9 * rel,
            "{rel} vs {relative_residual}"
        );
        let milder = pcg(&b, &mut p, 1e-10, 200, apply_a, |v| precondition(0.5, v));
        assert!(matches!(milder, PcgOutcome::Converged { .. }), "{milder:?}");
    }

    /// With the exact inverse as preconditioner PCG ends in one iteration; with the
    /// identity it is plain CG, which in exact arithmetic ends in at most n iterations, and
    /// the returned iterate satisfies `A p = b` to the tolerance (checked independently).
    #[test]
    fn pcg_solves_spd_systems() {
        let n = 40;
        let s: Vec<f64> = (0..n).map(|i| 0.1 + (i % 7) as f64 * 0.3).collect();
        let b: Vec<f64> = (0..n).map(|i| ((i * 37 % 11) as f64) - 5.0).collect();
        let mut p = vec![0.0; n];
        let out = pcg(&b, &mut p, 1e-12, 200, |v, o| apply(&s, v, o), |_| true);
        let PcgOutcome::Converged { iterations } = out else {
            panic!("{out:?}")
        };
        assert!(iterations <= n, "{iterations}");
        let rel = relative_residual_of(|v, o| apply(&s, v, o), &p, &b);
        assert!(rel <= 1.001e-12, "{rel}");
        // Exact preconditioner: the dense inverse of A, built column by column with CG.
        let mut inv = vec![vec![0.0; n]; n];
        for (j, col) in inv.iter_mut().enumerate() {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            let r = pcg(&e, col, 1e-14, 500, |v, o| apply(&s, v, o), |_| true);
            assert!(matches!(r, PcgOutcome::Converged { .. }));
        }
        let exact = |v: &mut [f64]| {
            let w: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| inv[j][i] * v[j]).sum())
                .collect();
            v.copy_from_slice(&w);
            true
        };
        let out = pcg(&b, &mut p, 1e-9, 10, |v, o| apply(&s, v, o), exact);
        assert_eq!(out, PcgOutcome::Converged { iterations: 1 });
    }

    /// An indefinite matrix is reported, not solved: with `A = diag(1, −1)` and `b = (0, 1)`
    /// the first direction has negative curvature.
    #[test]
    fn pcg_reports_negative_curvature() {
        let b = [0.0, 1.0];
        let mut p = [0.0; 2];
        let out = pcg(
            &b,
            &mut p,
            1e-10,
            5,
            |v, o| {
                o[0] = v[0];
                o[1] = -v[1];
            },
            |_| true,
        );
        assert_eq!(out, PcgOutcome::NegativeCurvature);
    }
}
