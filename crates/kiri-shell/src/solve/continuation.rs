//! Continuation in the load parameter (λ or κ0): march from the stress-free value to the
//! target, each step a Newton solve from a predicted state (the path's tangent, or the
//! secant of the last two equilibria); steps shrink on failure or on a stalling solve and
//! grow when Newton converges quickly. One step when one step is enough.

use serde::{Deserialize, Serialize};

use super::branch_switch::{leave_unstable, Crossing};
use super::newton::{NewtonError, NewtonReport, NewtonSolver, NewtonTimings};
use crate::energy::shell::Shell;

/// Continuation settings (defaults in brackets).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContinuationSettings {
    /// Largest parameter step; `None` = try the whole way at once [None].
    pub max_step: Option<f64>,
    /// Smallest step before giving up [1e-4].
    pub min_step: f64,
    /// Newton iterations at or below which the next step grows [6].
    pub fast_iterations: usize,
    /// Growth factor of the step after a fast solve [1.6].
    pub growth: f64,
    /// Newton iteration cap per continuation step [40].
    pub step_iterations: usize,
    /// A step's solve that goes this many iterations without reducing its best residual
    /// tenfold or its energy by 1e-4 of itself is abandoned and the step shortened, as one
    /// that ran out of iterations; 0 never (see [`NewtonSolver::stall_window`]) [8].
    /// Measured on cut discs past their loss of symmetry: such a solve creeps for its whole
    /// budget. The first try of the whole way at once gets twice the window.
    pub stall_iterations: usize,
    /// Consecutive failed steps after which a snap-through is attempted [4].
    pub jump_after_failures: usize,
    /// Newton iteration cap of a snap-through minimization [400].
    pub jump_iterations: usize,
    /// Check each secant prediction's inertia from a stable state: a step past more than one
    /// loss of stability is halved, one past a single loss starts Newton from the prediction
    /// moved along the critical eigenvector ([`super::branch_switch`]) [true].
    pub branch_switch: bool,
    /// Predictor of each step's start after the first [tangent].
    #[serde(skip_serializing_if = "Predictor::is_tangent")]
    pub predictor: Predictor,
}

/// How a continuation step predicts its start from the last equilibrium.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Predictor {
    /// Extrapolation along the secant through the last two equilibria.
    Secant,
    /// The path's tangent at the last equilibrium, `dx/dλ = −H⁻¹ ∂g/∂λ`, from the
    /// factorization its converged solve holds and a central difference of the gradient in
    /// the load: first order in the step without the secant's lag behind a curving path.
    #[default]
    Tangent,
}

impl Predictor {
    /// Whether this is the tangent predictor (the default, left out of written settings).
    pub fn is_tangent(&self) -> bool {
        *self == Predictor::Tangent
    }
}

impl Default for ContinuationSettings {
    fn default() -> Self {
        ContinuationSettings {
            max_step: None,
            min_step: 1e-4,
            fast_iterations: 6,
            growth: 1.6,
            step_iterations: 40,
            stall_iterations: 8,
            jump_after_failures: 4,
            jump_iterations: 400,
            branch_switch: true,
            predictor: Predictor::Tangent,
        }
    }
}

/// One accepted continuation step.
#[derive(Clone, Debug, Serialize)]
pub struct ContinuationStep {
    /// Parameter value reached.
    pub param: f64,
    /// Newton iterations of this step.
    pub iterations: usize,
    /// Energy at the step's equilibrium (kPa·mm³).
    pub energy: f64,
    /// Negative eigenvalues of the free-DOF Hessian there.
    pub negative_eigenvalues: usize,
    /// Faces of the mesh solved (a coarser sequencing level reports its own).
    pub faces: usize,
}

/// Result of a continuation run.
#[derive(Clone, Debug, Serialize)]
pub struct ContinuationReport {
    /// Accepted steps, in order.
    pub steps: Vec<ContinuationStep>,
    /// Steps that failed and were retried smaller.
    pub rejected_steps: usize,
    /// Snap-throughs: steps solved by a long minimization past a fold.
    pub jumps: usize,
    /// Steps started along a critical eigenvector (a loss of stability crossed).
    pub switches: usize,
    /// Steps halved before any solve because their prediction was past more than one loss
    /// of stability.
    pub halved_at_crossings: usize,
    /// Newton iterations over all steps (accepted and rejected).
    pub total_iterations: usize,
    /// Report of the final Newton solve.
    pub last: NewtonReport,
    /// Newton's wall time over every solve of the run, rejected and snap-through ones
    /// included (s).
    pub timings: NewtonTimings,
    /// Of which in solves that failed (rejected steps and retries; s).
    pub rejected_s: f64,
    /// Outside the solves: each step's shell at its load, residual reference, predictor
    /// and the prediction's inertia check and branch switch (s).
    pub steps_s: f64,
}

/// Failure of a continuation run, with where it happened.
#[derive(Debug, thiserror::Error)]
#[error("continuation failed at {param_name} = {param:.6} (last converged {last_ok:.6}, step {step:.2e}): {cause}")]
pub struct ContinuationError {
    /// Name of the parameter.
    pub param_name: String,
    /// Parameter value that could not be reached.
    pub param: f64,
    /// Last converged value.
    pub last_ok: f64,
    /// Step size at the failure.
    pub step: f64,
    /// The Newton failure.
    pub cause: NewtonError,
}

/// Follows the equilibrium from `(t0, x)` (an equilibrium at `t0`) to `t1`, updating `x`.
/// `shell_at(t)` builds the shell's rest state at parameter `t`; `g_ref(shell)` gives the
/// residual scale the Newton tolerance is relative to; `progress` is called per accepted step.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn continue_to(
    newton: &mut NewtonSolver,
    settings: &ContinuationSettings,
    param_name: &str,
    t0: f64,
    t1: f64,
    x: &mut Vec<f64>,
    shell_at: &dyn Fn(f64) -> Shell,
    g_ref: &dyn Fn(&Shell, &mut NewtonSolver) -> Option<f64>,
    progress: &mut dyn FnMut(&ContinuationStep),
) -> Result<ContinuationReport, ContinuationError> {
    let span = t1 - t0;
    let mut step = settings
        .max_step
        .map(|m| m.min(span.abs()))
        .unwrap_or(span.abs())
        * span.signum();
    let min_step = settings.min_step.max(1e-14 * t1.abs().max(1.0));
    let mut t = t0;
    let mut prev: Option<(f64, Vec<f64>)> = None;
    let mut steps = Vec::new();
    let mut rejected = 0;
    let mut jumps = 0;
    let mut switches = 0;
    let mut halved_at_crossings = 0;
    // Negative eigenvalues of the last equilibrium (the start is taken as stable).
    let mut last_negative = 0;
    let mut consecutive_failures = 0;
    let mut total_iterations = 0;
    let spent0 = newton.spent();
    let mut rejected_s = 0.0;
    let mut steps_s = 0.0;
    let saved_cap = newton.settings.max_iterations;
    let result = loop {
        let t_next = if (t1 - t - step) * span.signum() <= 0.0 {
            t1
        } else {
            t + step
        };
        let step_start = std::time::Instant::now();
        let shell = shell_at(t_next);
        // The predicted start: the path's tangent, or the secant of the last two equilibria.
        let mut trial = x.clone();
        if settings.predictor == Predictor::Tangent && prev.is_some() {
            tangent_prediction(newton, shell_at, x, t, t_next, &mut trial);
            if !newton.admits_start(&shell, &trial) {
                trial.copy_from_slice(x);
            }
        } else if let Some((tp, xp)) = &prev {
            let r = (t_next - t) / (t - tp);
            for ((xi, &xc), &xo) in trial.iter_mut().zip(x.iter()).zip(xp.iter()) {
                *xi = xc + r * (xc - xo);
            }
            // With contact on, a predictor that passes through the sheet is not a start.
            if !newton.admits_start(&shell, &trial) {
                trial.copy_from_slice(x);
            }
        }
        // Started along a critical eigenvector: the secant does not span the switch.
        let mut switched = false;
        if settings.branch_switch && prev.is_some() && last_negative == 0 {
            let crossing = leave_unstable(newton, &shell, &mut trial);
            if newton.debug() {
                eprintln!("continuation {t:.6} -> {t_next:.6}: prediction {crossing:?}");
            }
            match crossing {
                Ok(Crossing::Several(_)) if (t_next - t).abs() > 2.0 * min_step => {
                    halved_at_crossings += 1;
                    step = 0.5 * (t_next - t);
                    steps_s += step_start.elapsed().as_secs_f64();
                    continue;
                }
                Ok(Crossing::Switched { .. }) => {
                    switches += 1;
                    switched = true;
                }
                // A failed check leaves the prediction as it was.
                _ => {}
            }
        }
        let whole_way = steps.is_empty() && prev.is_none() && t_next == t1;
        // The whole way in one solve saves every step when it converges: it gets twice the
        // window (measured: a hemisphere design's 2 mm mesh converges in 46 iterations
        // after 8 that lowered the energy by 9e-5 of itself).
        newton.stall_window = settings.stall_iterations * if whole_way { 2 } else { 1 };
        newton.settings.max_iterations = if whole_way {
            saved_cap
        } else {
            settings.step_iterations.min(saved_cap)
        };
        let reference = g_ref(&shell, newton);
        steps_s += step_start.elapsed().as_secs_f64();
        let solve_start = newton.spent().total_s();
        let mut outcome = newton.solve(&shell, &mut trial, reference);
        // The predictor can overshoot into a state Newton cannot leave (a failed line search,
        // a degenerate face): retry from the last equilibrium. A solve that ran out of
        // iterations or stalled was making progress from there; the same step from the last
        // equilibrium fails the same way (measured), so the step is shortened instead.
        let retry = matches!(&outcome, Err(e) if !matches!(e, NewtonError::NotConverged { .. } | NewtonError::Stalled { .. }));
        if retry && prev.is_some() {
            rejected += 1;
            total_iterations += failed_iterations(outcome.as_ref().err());
            rejected_s += newton.spent().total_s() - solve_start;
            trial.copy_from_slice(x);
            let retry_start = newton.spent().total_s();
            outcome = newton.solve(&shell, &mut trial, reference);
            if outcome.is_err() {
                rejected_s += newton.spent().total_s() - retry_start;
            }
        } else if outcome.is_err() {
            rejected_s += newton.spent().total_s() - solve_start;
        }
        let mut jumped = false;
        let capped = matches!(
            &outcome,
            Err(NewtonError::NotConverged { .. } | NewtonError::Stalled { .. })
        );
        let tried = t_next - t;
        let next = shortened(tried, capped, min_step);
        if let Err(cause) = &outcome {
            rejected += 1;
            consecutive_failures += 1;
            total_iterations += failed_iterations(Some(cause));
            // The snap-through is tried before giving up, however few failures came first.
            if consecutive_failures >= settings.jump_after_failures || next.abs() < min_step {
                // Past a fold (snap-through): minimize from the last equilibrium at the next
                // parameter with a long iteration budget, letting the shell travel to the
                // nearest stable state there.
                consecutive_failures = 0;
                trial.copy_from_slice(x);
                newton.settings.max_iterations = settings.jump_iterations;
                newton.stall_window = 0;
                let reference = g_ref(&shell, newton);
                let jump_start = newton.spent().total_s();
                match newton.solve(&shell, &mut trial, reference) {
                    Ok(report) => {
                        outcome = Ok(report);
                        jumped = true;
                    }
                    Err(_) => rejected_s += newton.spent().total_s() - jump_start,
                }
            }
        }
        match outcome {
            Ok(report) => {
                consecutive_failures = 0;
                total_iterations += report.iterations;
                let s = ContinuationStep {
                    param: t_next,
                    iterations: report.iterations,
                    energy: report.energy,
                    negative_eigenvalues: report.inertia.negative,
                    faces: shell.faces.len(),
                };
                last_negative = report.inertia.negative;
                progress(&s);
                steps.push(s);
                let old = std::mem::replace(x, trial);
                // A snap-through or a branch switch breaks the branch: no secant across it.
                prev = if jumped || switched {
                    None
                } else {
                    Some((t, old))
                };
                let fast = report.iterations <= settings.fast_iterations;
                t = t_next;
                if jumped {
                    jumps += 1;
                }
                if t == t1 {
                    break Ok(ContinuationReport {
                        steps,
                        rejected_steps: rejected,
                        jumps,
                        switches,
                        halved_at_crossings,
                        total_iterations,
                        last: report,
                        timings: newton.spent().since(&spent0),
                        rejected_s,
                        steps_s,
                    });
                }
                if jumped {
                    step = settings
                        .max_step
                        .unwrap_or(f64::INFINITY)
                        .min(0.25 * (t1 - t).abs())
                        * span.signum();
                } else if fast {
                    step *= settings.growth;
                    if let Some(m) = settings.max_step {
                        step = step.signum() * step.abs().min(m);
                    }
                }
            }
            Err(cause) => {
                if next.abs() < min_step {
                    break Err(ContinuationError {
                        param_name: param_name.to_string(),
                        param: t_next,
                        last_ok: t,
                        step: t_next - t,
                        cause,
                    });
                }
                step = next;
            }
        }
    };
    newton.settings.max_iterations = saved_cap;
    newton.stall_window = 0;
    result
}

/// The step after a failed step `tried`: a step that ran out of iterations (`capped`) was
/// too long by more than a factor 2 (measured at the kirigami discs' loss of symmetry:
/// halving fails again), so a quarter; otherwise half. Not below `min_step` while the step
/// tried was well above it; below `min_step` means the continuation ends there.
fn shortened(tried: f64, capped: bool, min_step: f64) -> f64 {
    let next = if capped { 0.25 } else { 0.5 } * tried;
    if capped && next.abs() < min_step && tried.abs() > 1.5 * min_step {
        min_step * tried.signum()
    } else {
        next
    }
}

/// Newton iterations spent by a failed solve.
fn failed_iterations(error: Option<&NewtonError>) -> usize {
    match error {
        Some(NewtonError::NotConverged { iterations, .. })
        | Some(NewtonError::Stalled { iterations, .. }) => *iterations,
        Some(NewtonError::LineSearch { iteration, .. })
        | Some(NewtonError::NonFinite { iteration }) => *iteration,
        _ => 0,
    }
}

/// `trial = x + (t_next − t) dx/dλ` at the equilibrium `x` at `t` (through the factorization
/// the converged solve holds, [`super::arclength::held_tangent`]); `trial` is left as it is
/// when that fails.
fn tangent_prediction(
    newton: &mut NewtonSolver,
    shell_at: &dyn Fn(f64) -> Shell,
    x: &[f64],
    t: f64,
    t_next: f64,
    trial: &mut [f64],
) {
    if let Some(dx) = super::arclength::held_tangent(newton, shell_at, x, t) {
        for ((p, &xi), &v) in trial.iter_mut().zip(x).zip(&dx) {
            *p = xi + (t_next - t) * v;
        }
    }
}
