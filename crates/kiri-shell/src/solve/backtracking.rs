//! Armijo backtracking for the small Newton solvers (the axisymmetric shell, the reference
//! solid): the first of the steps t = 1, 1/2, 1/4, … that decreases the energy enough.

/// The first trial `t = 1, 1/2, 1/4, …` (at most `tries`) whose `trial(t)` gives an energy
/// `E(t) ≤ e + 1e-4·t·slope` (sufficient decrease along a descent direction of directional
/// derivative `slope < 0`), or at the full step one that does not rise beyond rounding
/// (1e-12 |e|: near the solution the decrease is at rounding level). `trial` returns the
/// trial's energy with its state, `None` where the energy is not defined (an inverted
/// element); the accepted state is returned.
pub fn armijo_backtrack<T>(
    e: f64,
    slope: f64,
    tries: usize,
    mut trial: impl FnMut(f64) -> Option<(f64, T)>,
) -> Option<T> {
    let noise = 1e-12 * e.abs().max(1e-300);
    let mut t = 1.0;
    for _ in 0..tries {
        if let Some((et, state)) = trial(t) {
            if et <= e + 1e-4 * t * slope || (t == 1.0 && et <= e + noise) {
                return Some(state);
            }
        }
        t *= 0.5;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On E(t) = (t − 0.3)² from t = 0 (slope −0.6) the full step raises the energy
    /// (0.49 > 0.09) and t = 1/2 decreases it enough (0.04 ≤ 0.09 − 3e-5): accepted at 1/2;
    /// an energy undefined everywhere is never accepted.
    #[test]
    fn takes_the_first_step_with_sufficient_decrease() {
        let e = |t: f64| (t - 0.3) * (t - 0.3);
        assert_eq!(
            armijo_backtrack(e(0.0), -0.6, 30, |t| Some((e(t), t))),
            Some(0.5)
        );
        assert_eq!(armijo_backtrack(1.0, -1.0, 30, |_| None::<(f64, ())>), None);
    }
}
