//! Trust-region SQP over the continuous variables `[dθ, r̄, λ, R]` of one cut count.
//!
//! Each iteration: a Gauss–Newton model of the two-way distance `D = ½|r|²` from the
//! residual Jacobian (direct sensitivities), the manufacturability constraints (exact
//! gradients) and the stability margin `μ ≥ μ_min` linearized with `dμ/dp`, inside a box
//! trust region in variables scaled by their bounds' span; one QP ([`crate::qp`]). The
//! trial point is solved from the current equilibrium; the ratio of actual to predicted
//! decrease of the merit `D + ρ·(constraint violation)` accepts it or not, and a trial that
//! lands on an unstable or self-intersecting state than the current one is rejected and the
//! region shrinks.

use std::time::Instant;

use kiri_adjoint::target_distance::TargetDistance;

use crate::evaluate::{EvalError, EvalSettings, Evaluator, State};
use crate::qp::{Row, StepQp};
use crate::space::{Space, Vars, N_VARS};

/// Settings of the SQP (defaults in brackets).
#[derive(Clone, Debug)]
pub struct SqpSettings {
    /// Iteration cap (accepted + rejected steps) [14].
    pub max_iterations: usize,
    /// Initial trust radius in scaled variables (fraction of each bound span) [0.08].
    pub initial_radius: f64,
    /// Largest trust radius [0.3].
    pub max_radius: f64,
    /// Stop when the trust radius falls below this [2e-3].
    pub min_radius: f64,
    /// Stop when the predicted merit decrease is below this fraction of D [1e-3].
    pub rel_decrease: f64,
    /// Evaluation settings.
    pub eval: EvalSettings,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettings {
            max_iterations: 14,
            initial_radius: 0.08,
            max_radius: 0.3,
            min_radius: 2e-3,
            rel_decrease: 1e-3,
            eval: EvalSettings::default(),
        }
    }
}

/// One SQP trial, for the history.
#[derive(Clone, Debug)]
pub struct Trial {
    /// Iteration number (0 = the start).
    pub iteration: usize,
    /// Variables `[dθ, r̄, λ, R]` of the trial.
    pub p: Vars,
    /// Objective D of the trial (NaN if its evaluation failed).
    pub objective: f64,
    /// Two-way RMS distance (mm).
    pub rms_mm: f64,
    /// Largest distance either way (mm).
    pub max_mm: f64,
    /// Lowest non-rigid eigenvalue (Hessian units, kPa·mm).
    pub min_eigenvalue: f64,
    /// Actual over predicted merit decrease (NaN at the start and for failed trials).
    pub ratio: f64,
    /// Trust radius the step was taken in.
    pub trust_radius: f64,
    /// Lowest eigenvalue over μ_min (≥ 1 satisfies the margin).
    pub margin_ratio: f64,
    /// Largest manufacturability violation (mm; 0 when met).
    pub violation_mm: f64,
    /// The step was accepted.
    pub accepted: bool,
    /// Why not, or what happened.
    pub note: String,
    /// Wall time since the start of this search (s).
    pub wall_s: f64,
}

/// The outcome of one SQP run.
#[derive(Clone, Debug)]
pub struct SqpResult {
    /// The best state (the last accepted one).
    pub state: State,
    /// Every trial in order.
    pub trials: Vec<Trial>,
    /// Why it stopped.
    pub stop: String,
    /// Forward solves from flat and warm-started solves.
    pub solves: (usize, usize),
    /// Faces of the design mesh the final state lives on.
    pub faces: usize,
    /// Bounds, manufacturing limits and the stability margin within 1% (5% for the margin)
    /// of binding at the final state ([`crate::summary::binding`]).
    pub binding: Vec<String>,
}

/// Merit of a state: `D + ρ·(manufacturing violation in mm + margin shortfall relative to
/// μ_min)`.
fn merit(space: &Space, s: &State, rho: f64) -> f64 {
    let margin = s.eigenvalues.first().copied().unwrap_or(f64::NEG_INFINITY);
    let shortfall = ((s.mu_min - margin) / s.mu_min.abs()).max(0.0);
    s.fit.value() + rho * (space.violation(&s.p) + shortfall)
}

/// An SQP run that can be advanced in rounds (successive halving keeps only the promising
/// cut counts going): its evaluator, current state, trust radius and history.
pub struct SqpRun<'t> {
    space: Space,
    scale: Vars,
    target: &'t TargetDistance,
    settings: SqpSettings,
    eval: Evaluator<'t>,
    current: State,
    trials: Vec<Trial>,
    radius: f64,
    curvature: f64,
    iteration: usize,
    stop: Option<String>,
    t0: Instant,
}

/// Runs the SQP from `p0` with n_c and bounds of `space`, to its own stop or the iteration
/// cap of `settings`.
pub fn optimize(
    space: &Space,
    p0: &Vars,
    target: &TargetDistance,
    settings: &SqpSettings,
    progress: &mut dyn FnMut(&Trial),
) -> Result<SqpResult, EvalError> {
    let mut run = SqpRun::start(space, p0, target, settings, progress)?;
    run.advance(settings.max_iterations, progress);
    Ok(run.finish())
}

impl<'t> SqpRun<'t> {
    /// Evaluates the start point `p0` (iteration 0).
    pub fn start(
        space: &Space,
        p0: &Vars,
        target: &'t TargetDistance,
        settings: &SqpSettings,
        progress: &mut dyn FnMut(&Trial),
    ) -> Result<SqpRun<'t>, EvalError> {
        let t0 = Instant::now();
        let scale: Vars = std::array::from_fn(|i| space.upper[i] - space.lower[i]);
        let mut eval = Evaluator::new(space.clone(), p0, target, settings.eval.clone())?;
        let current = eval.evaluate(p0, None)?;
        let mut run = SqpRun {
            space: space.clone(),
            scale,
            target,
            settings: settings.clone(),
            eval,
            current,
            trials: Vec::new(),
            radius: settings.initial_radius,
            // Scale of the Gauss–Newton curvature JᵀJ in the model: the residuals' own
            // curvature can cancel much of it (an interior step then achieves about twice its
            // predicted decrease), so it is halved after such a step and restored as the
            // model over-predicts again.
            curvature: 1.0,
            iteration: 0,
            stop: None,
            t0,
        };
        let note = run
            .current
            .infeasibility()
            .unwrap_or_else(|| "start (feasible)".into());
        let (p, r) = (*p0, run.radius);
        let row = run.row(&p, Some(&run.current), r, true, f64::NAN, note);
        run.record(progress, row);
        Ok(run)
    }

    /// The current (last accepted) state.
    pub fn state(&self) -> &State {
        &self.current
    }

    /// Merit of the current state for ranking runs against each other: its objective when
    /// feasible, infinity otherwise.
    pub fn rank_value(&self) -> f64 {
        if self.current.feasible() {
            self.current.fit.value()
        } else {
            f64::INFINITY
        }
    }

    /// Whether the run has stopped on its own (converged, region collapsed, failure).
    pub fn stopped(&self) -> bool {
        self.stop.is_some()
    }

    /// Iterations taken so far (accepted and rejected trials).
    pub fn iterations(&self) -> usize {
        self.iteration
    }

    /// Ends the run: the result with the stop reason (the iteration cap if none).
    pub fn finish(self) -> SqpResult {
        let margin_ratio = self
            .current
            .eigenvalues
            .first()
            .copied()
            .unwrap_or(f64::NAN)
            / self.current.mu_min;
        SqpResult {
            binding: crate::summary::binding(&self.space, &self.current.p, margin_ratio),
            stop: self
                .stop
                .unwrap_or_else(|| format!("iteration cap {}", self.iteration)),
            solves: (self.eval.solves_from_flat, self.eval.warm_solves),
            faces: self.eval.faces().len(),
            state: self.current,
            trials: self.trials,
        }
    }

    /// The history row of a trial at `p` whose state is `s` (`None`: its evaluation failed).
    fn row(
        &self,
        p: &Vars,
        s: Option<&State>,
        radius: f64,
        accepted: bool,
        ratio: f64,
        note: String,
    ) -> Trial {
        Trial {
            iteration: self.iteration,
            p: *p,
            objective: s.map_or(f64::NAN, |s| s.fit.value()),
            rms_mm: s.map_or(f64::NAN, |s| s.fit.alignment.rms_mm),
            max_mm: s.map_or(f64::NAN, |s| s.fit.alignment.max_mm),
            min_eigenvalue: s.map_or(f64::NAN, |s| {
                s.eigenvalues.first().copied().unwrap_or(f64::NAN)
            }),
            ratio,
            trust_radius: radius,
            margin_ratio: s.map_or(f64::NAN, |s| {
                s.eigenvalues.first().copied().unwrap_or(f64::NAN) / s.mu_min
            }),
            violation_mm: self.space.violation(p),
            accepted,
            note,
            wall_s: self.t0.elapsed().as_secs_f64(),
        }
    }

    /// Reports a history row and keeps it.
    fn record(&mut self, progress: &mut dyn FnMut(&Trial), t: Trial) {
        progress(&t);
        self.trials.push(t);
    }

    /// Takes iterations until `max_iterations` in all have been taken or the run stops.
    pub fn advance(&mut self, max_iterations: usize, progress: &mut dyn FnMut(&Trial)) {
        while self.stop.is_none() && self.iteration < max_iterations {
            self.iteration += 1;
            if let Some(why) = self.step(progress) {
                self.stop = Some(why);
            }
        }
    }

    /// One iteration; `Some(reason)` when the run stops.
    fn step(&mut self, progress: &mut dyn FnMut(&Trial)) -> Option<String> {
        let settings = &self.settings;
        let (space, scale, target) = (&self.space, self.scale, self.target);
        let radius = self.radius;
        if radius < settings.min_radius {
            return Some(format!(
                "trust radius {radius:.1e} below {:.1e}",
                settings.min_radius
            ));
        }
        let current = &self.current;
        let d = match self.eval.derivatives(current) {
            Ok(d) => d,
            Err(e) => return Some(format!("derivatives failed: {e}")),
        };
        let r = &current.fit.residuals;
        let jac: Vec<Vec<f64>> = (0..N_VARS)
            .map(|i| {
                d.residual_jacobian[i]
                    .iter()
                    .map(|v| v * scale[i])
                    .collect()
            })
            .collect();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let gradient: Vec<f64> = jac.iter().map(|c| dot(c, r)).collect();
        let curvature = self.curvature;
        let hessian: Vec<Vec<f64>> = (0..N_VARS)
            .map(|i| {
                (0..N_VARS)
                    .map(|j| curvature * dot(&jac[i], &jac[j]))
                    .collect()
            })
            .collect();
        let value = current.fit.value();
        let rho = 100.0 * value.max(1e-10);
        let mut rows: Vec<Row> = space
            .manufacturing(&current.p)
            .into_iter()
            .map(|c| Row {
                value: c.value,
                grad: (0..N_VARS).map(|i| c.grad[i] * scale[i]).collect(),
            })
            .collect();
        let mu_scale = current.mu_min.abs();
        for (k, mu) in current.eigenvalues.iter().enumerate() {
            rows.push(Row {
                value: (mu - current.mu_min) / mu_scale,
                grad: (0..N_VARS)
                    .map(|i| d.eigenvalue_gradients[k][i] * scale[i] / mu_scale)
                    .collect(),
            });
        }
        let lower: Vec<f64> = (0..N_VARS)
            .map(|i| (-radius).max((space.lower[i] - current.p[i]) / scale[i]))
            .collect();
        let upper: Vec<f64> = (0..N_VARS)
            .map(|i| radius.min((space.upper[i] - current.p[i]) / scale[i]))
            .collect();
        let qp = StepQp {
            hessian,
            gradient,
            rows: rows.clone(),
            lower,
            upper,
            penalty: rho,
        };
        let sol = match qp.solve() {
            Ok(s) => s,
            Err(e) => return Some(format!("step QP failed: {e}")),
        };
        let violation0: f64 = rows.iter().map(|r| (-r.value).max(0.0)).sum();
        let predicted =
            sol.predicted_decrease + rho * (violation0 - sol.slacks.iter().sum::<f64>());
        if predicted <= settings.rel_decrease * value {
            return Some(format!(
                "converged: predicted decrease {predicted:.2e} ≤ {:.0e}·D",
                settings.rel_decrease
            ));
        }
        let p_trial: Vars = std::array::from_fn(|i| current.p[i] + sol.step[i] * scale[i]);
        let p_trial = space.clamp(&p_trial);
        // A trial the morph distorts too far is solved on a mesh made at the trial point;
        // that mesh replaces the current one if the step is accepted.
        let mut remeshed = None;
        let trial = match self.eval.evaluate(&p_trial, Some(current)) {
            Err(EvalError::Distorted(angle)) => {
                match Evaluator::new(space.clone(), &p_trial, target, settings.eval.clone()) {
                    Ok(mut fresh) => {
                        let s = fresh.evaluate(&p_trial, None);
                        remeshed = Some(fresh);
                        s
                    }
                    Err(e) => Err(EvalError::Solve(format!(
                        "remeshing after a {angle:.1}° element failed: {e}"
                    ))),
                }
            }
            other => other,
        };
        let trial = match trial {
            Ok(s) => s,
            Err(e) => {
                let row = self.row(
                    &p_trial,
                    None,
                    radius,
                    false,
                    f64::NAN,
                    format!("rejected: {e}"),
                );
                self.record(progress, row);
                self.radius *= 0.25;
                return None;
            }
        };
        let actual = merit(space, current, rho) - merit(space, &trial, rho);
        let ratio = actual / predicted;
        let worse_physics = (trial.inertia.negative > current.inertia.negative)
            || (trial.self_intersections > current.self_intersections);
        let step_norm = sol.step.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let max_radius = settings.max_radius;
        if worse_physics || !(ratio >= 0.1) {
            let why = if worse_physics {
                trial
                    .infeasibility()
                    .unwrap_or_else(|| "less stable".into())
            } else {
                format!("ratio {ratio:.2}")
            };
            let row = self.row(
                &p_trial,
                Some(&trial),
                radius,
                false,
                ratio,
                format!("rejected: {why}"),
            );
            self.record(progress, row);
            self.radius = 0.5 * step_norm.min(radius);
            if !worse_physics {
                self.curvature = (2.0 * self.curvature).min(1.0);
            }
            return None;
        }
        let note = format!(
            "accepted: ratio {ratio:.2}{}",
            match (remeshed.is_some(), trial.from_flat) {
                (true, _) => ", remeshed",
                (false, true) => ", solved from flat",
                _ => "",
            }
        );
        let row = self.row(&p_trial, Some(&trial), radius, true, ratio, note);
        self.record(progress, row);
        if ratio > 0.75 && step_norm >= 0.9 * radius {
            self.radius = (2.0 * radius).min(max_radius);
        } else if ratio < 0.25 {
            self.radius *= 0.5;
        }
        if ratio > 1.5 {
            self.curvature = (0.5 * self.curvature).max(1e-3);
        } else if ratio < 0.5 {
            self.curvature = (2.0 * self.curvature).min(1.0);
        }
        if let Some(fresh) = remeshed {
            self.eval = fresh;
        }
        self.current = trial;
        None
    }
}
