//! A sign change of a function that is costly to evaluate, narrowed to a tolerance: the
//! Illinois variant of regula falsi. Each step evaluates the function once, at the secant
//! root of the bracket, and keeps the sub-bracket with the sign change; when the same end
//! is kept twice, its stored value is halved, so both ends move and the convergence is
//! superlinear (order ≈ 1.44) for a smooth root, never slower than bisection by much.
//! Used to locate where two branches' energies cross, each evaluation being two Newton
//! solves.

/// A bracket `[lo, hi]` of a sign change of `f` with the values at its ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bracket {
    /// Lower end.
    pub lo: f64,
    /// `f(lo)`.
    pub f_lo: f64,
    /// Upper end.
    pub hi: f64,
    /// `f(hi)`.
    pub f_hi: f64,
}

impl Bracket {
    /// The bracket closed at a zero `t` of the function.
    pub fn at(t: f64) -> Bracket {
        Bracket {
            lo: t,
            f_lo: 0.0,
            hi: t,
            f_hi: 0.0,
        }
    }

    /// The linear interpolant's root, inside the bracket.
    pub fn secant_root(&self) -> f64 {
        if self.f_lo == self.f_hi {
            return 0.5 * (self.lo + self.hi);
        }
        let t = self.lo + (self.hi - self.lo) * self.f_lo / (self.f_lo - self.f_hi);
        t.clamp(self.lo, self.hi)
    }

    /// Width `hi − lo`.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
}

/// Narrows `bracket` (its ends' values of opposite signs, or one zero) of `f` until its
/// width is at most `tol`, in at most `max_evaluations` evaluations of `f`. An evaluation
/// that fails (`None`) ends the search. Returns the last bracket (narrowed as far as the
/// evaluations went), the number of evaluations, and whether it reached `tol`. A zero of
/// `f` at a point closes the bracket there.
pub fn narrow(
    mut bracket: Bracket,
    tol: f64,
    max_evaluations: usize,
    f: &mut dyn FnMut(f64) -> Option<f64>,
) -> (Bracket, usize, bool) {
    let mut evaluations = 0;
    // Which end was kept at the last step: -1 lo, +1 hi, 0 none yet.
    let mut kept = 0i32;
    while bracket.width() > tol && evaluations < max_evaluations {
        if bracket.f_lo == 0.0 || bracket.f_hi == 0.0 {
            let t = if bracket.f_lo == 0.0 {
                bracket.lo
            } else {
                bracket.hi
            };
            bracket = Bracket::at(t);
            break;
        }
        // The secant root, kept at least a tenth of the tolerance inside the bracket so the
        // step always shrinks it.
        let margin = (0.1 * tol).min(0.25 * bracket.width());
        let t = bracket
            .secant_root()
            .clamp(bracket.lo + margin, bracket.hi - margin);
        let Some(v) = f(t) else {
            return (bracket, evaluations + 1, false);
        };
        evaluations += 1;
        if v == 0.0 {
            bracket = Bracket::at(t);
            break;
        }
        if v.signum() == bracket.f_lo.signum() {
            bracket.lo = t;
            bracket.f_lo = v;
            if kept == 1 {
                bracket.f_hi *= 0.5;
            }
            kept = 1;
        } else {
            bracket.hi = t;
            bracket.f_hi = v;
            if kept == -1 {
                bracket.f_lo *= 0.5;
            }
            kept = -1;
        }
    }
    let reached = bracket.width() <= tol;
    (bracket, evaluations, reached)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bracket_of(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> Bracket {
        Bracket {
            lo,
            f_lo: f(lo),
            hi,
            f_hi: f(hi),
        }
    }

    /// A smooth root (a cubic energy difference, like two branches' ΔE over a grid
    /// interval) is narrowed from a 0.025-wide bracket to 1e-4 in a few evaluations, the
    /// root inside the final bracket; a steep and a nearly flat side converge too.
    #[test]
    fn narrows_smooth_roots_superlinearly() {
        let cases: [(&dyn Fn(f64) -> f64, f64); 3] = [
            (
                &|t: f64| 40.0 * (t - 1.2103) + 300.0 * (t - 1.2103).powi(2),
                1.2103,
            ),
            (&|t: f64| (t - 1.2103).powi(3) + 1e-3 * (t - 1.2103), 1.2103),
            (&|t: f64| (8.0 * (t - 1.2103)).exp() - 1.0, 1.2103),
        ];
        for (f, root) in cases {
            let b = bracket_of(f, 1.2, 1.225);
            let mut g = |t: f64| Some(f(t));
            let (out, n, reached) = narrow(b, 1e-4, 30, &mut g);
            assert!(reached, "{out:?} after {n}");
            assert!(out.lo <= root + 1e-15 && root <= out.hi + 1e-15, "{out:?}");
            assert!(n <= 8, "{n} evaluations");
        }
    }

    /// A failing evaluation stops the search with the bracket so far; a zero closes it.
    #[test]
    fn stops_on_failure_and_closes_on_a_zero() {
        let f = |t: f64| t - 0.3;
        let b = bracket_of(&f, 0.0, 1.0);
        let (out, n, reached) = narrow(b, 1e-6, 30, &mut |_| None);
        assert_eq!((out, n, reached), (b, 1, false));
        let b = bracket_of(&f, 0.0, 0.6);
        let (out, _, reached) = narrow(b, 1e-6, 30, &mut |t| Some(f(t)));
        assert!(reached && (out.lo - 0.3).abs() < 1e-6 && (out.hi - 0.3).abs() < 1e-6);
    }
}
