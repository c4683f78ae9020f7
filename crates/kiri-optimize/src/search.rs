//! The whole design search: every cut count in the range screened from its start point (on a
//! coarse mesh), the
//! most promising ones optimized by SQP in parallel, the winner and runner-up verified by a
//! fresh conforming mesh at the fine edge length, solved from flat as the composite is
//! released.

use std::f64::consts::PI;
use std::time::Instant;

use kiri_adjoint::target_distance::{Alignment, TargetDistance};
use kiri_mesh::TargetSurface;
use kiri_shell::design::{Design, Layers, MaterialLaw};
use kiri_shell::forward::{simulate, Simulation};
use kiri_shell::solve::eigen::EigenSettings;
use kiri_shell::solve::newton::NewtonSolver;

use crate::evaluate::{EvalError, State};
use crate::space::{Space, Vars};
use crate::sqp::{SqpResult, SqpRun, SqpSettings, Trial};
use crate::start::{laminate_lambda, target_shape, TargetShape};

/// What the user asks for (defaults in brackets, as the CLI states them).
#[derive(Clone, Debug)]
pub struct Request {
    /// Cut counts to search, inclusive [4, 24].
    pub n_c: (usize, usize),
    /// Largest prestretch [1.4].
    pub lambda_max: f64,
    /// Fixed disc radius (mm), or `None` to let R vary within ±30% of the target's
    /// geodesic radius.
    pub radius_mm: Option<f64>,
    /// Layers [paper-vhb].
    pub layers: Layers,
    /// Narrowest gap (mm) [0.5].
    pub min_gap_mm: f64,
    /// Narrowest petal (mm) [1.0].
    pub min_petal_mm: f64,
    /// Design mesh edge (mm) [1.6].
    pub edge_mm: f64,
    /// Verification mesh edge (mm) [0.62].
    pub verify_edge_mm: f64,
    /// Mesh edge of the screening solves that rank the cut counts (mm) [3.2].
    pub screen_edge_mm: f64,
    /// Cut counts optimized after screening [6].
    pub polish: usize,
    /// SQP iterations every polished count takes before the ranking that keeps the
    /// finalists going [5].
    pub first_round: usize,
    /// Cut counts whose SQP continues to `sqp.max_iterations` after the first round [2].
    pub finalists: usize,
    /// Start points per polished count, the first `starts` of [`START_POINTS`] [1]: each
    /// takes the first round, the best of them goes on.
    pub starts: usize,
    /// SQP settings.
    pub sqp: SqpSettings,
}

impl Default for Request {
    fn default() -> Self {
        Request {
            n_c: (4, 24),
            lambda_max: 1.4,
            radius_mm: None,
            layers: Layers::Preset("paper-vhb".into()),
            min_gap_mm: 0.5,
            min_petal_mm: 1.0,
            edge_mm: 1.6,
            verify_edge_mm: 0.62,
            screen_edge_mm: 3.2,
            polish: 6,
            first_round: 5,
            finalists: 2,
            starts: 1,
            sqp: SqpSettings {
                max_iterations: 30,
                ..SqpSettings::default()
            },
        }
    }
}

/// Cut counts from text, as `--n-c` takes them: `A:B` (inclusive) or one count `N`.
pub fn parse_count_range(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--n-c '{s}' must be A:B (e.g. 4:24) or one count N");
    match s.split_once(':') {
        Some((a, b)) => Ok((
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
        )),
        None => {
            let n = s.trim().parse().map_err(|_| bad())?;
            Ok((n, n))
        }
    }
}

/// Layers from text, as `--layers` takes them: a preset name (`paper-vhb`), or a JSON file
/// `{"bottom": {...}, "top": {...}}` when the text names an existing file or ends in
/// `.json`.
pub fn parse_layers(s: &str) -> Result<Layers, String> {
    let path = std::path::Path::new(s);
    if !path.exists() && !s.ends_with(".json") {
        return Ok(Layers::Preset(s.to_string()));
    }
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("--layers {s}: cannot read: {e}"))?;
    serde_json::from_str(&text).map_err(|e| format!("--layers {s}: {e}"))
}

/// Why a request cannot be run.
#[derive(Debug, Clone, thiserror::Error)]
pub enum RequestError {
    /// A value is out of range.
    #[error("{0}")]
    Invalid(String),
}

/// The start patterns of a cut count's SQP, as (removed fraction α, inner ratio r̄): first a
/// narrow-gap disc like the paper's, then wide gaps reaching far in, long gaps near the rim,
/// and mixtures. The gap width follows from α (`dθ = 2πα/(n_c(1 − r̄²))`); λ starts at the
/// laminate's value for the target sphere and R at the target's geodesic radius.
pub const START_POINTS: [(f64, f64); 6] = [
    (0.15, 0.4),
    (0.25, 0.25),
    (0.2, 0.55),
    (0.1, 0.3),
    (0.3, 0.4),
    (0.15, 0.25),
];

/// A start of a cut count that did not give the count's result (another start did better).
#[derive(Clone, Debug)]
pub struct OtherStart {
    /// Index into [`START_POINTS`].
    pub index: usize,
    /// The start point `[dθ, r̄, λ, R]`.
    pub start: Vars,
    /// Its SQP run (stopped after the first round unless it stopped on its own), or why it
    /// failed.
    pub sqp: Result<SqpResult, String>,
}

/// What happened for one cut count.
#[derive(Clone, Debug)]
pub struct CountOutcome {
    /// Cut count n_c.
    pub n_c: usize,
    /// The start point `[dθ, r̄, λ, R]` of its result (the screened one until optimized).
    pub start: Vars,
    /// Index into [`START_POINTS`] of `start`.
    pub start_index: usize,
    /// The other starts tried (with `--starts` > 1), in start order.
    pub other_starts: Vec<OtherStart>,
    /// Merit of the start state (the screening rank; NaN if it failed).
    pub start_objective: f64,
    /// The SQP run, when this count was optimized.
    pub sqp: Option<SqpResult>,
    /// Why this count has no result, if so.
    pub failure: Option<String>,
}

impl CountOutcome {
    /// Best state: the SQP's, else none.
    pub fn state(&self) -> Option<&State> {
        self.sqp.as_ref().map(|s| &s.state)
    }
}

/// The fine-mesh check of a design: a new conforming mesh, continuation from flat.
pub struct Verification {
    /// The design simulated (at the verification edge).
    pub design: Design,
    /// The forward simulation.
    pub simulation: Simulation,
    /// Its fit to the target.
    pub alignment: Alignment,
    /// Lowest non-rigid eigenvalue at the fine equilibrium (Hessian units).
    pub lowest_eigenvalue: f64,
    /// Intersecting triangle pairs of the fine shape.
    pub self_intersections: usize,
    /// Distance of each vertex of the aligned fine shape to the target (mm).
    pub vertex_distances_mm: Vec<f64>,
}

/// The result of a design search.
pub struct Outcome {
    /// The target's fitted shape.
    pub shape: TargetShape,
    /// Per cut count, in order.
    pub counts: Vec<CountOutcome>,
    /// Index into `counts` of the winner: of the two best feasible objectives on the design
    /// mesh, the one whose fine verification is valid and closer to the target.
    pub best: Option<usize>,
    /// Index of the runner-up, if any.
    pub runner_up: Option<usize>,
    /// Fine-mesh verification of the winner.
    pub verified: Option<Result<Verification, String>>,
    /// Fine-mesh verification of the runner-up.
    pub verified_runner_up: Option<Result<Verification, String>>,
    /// The physics around the winner on the design mesh (other stable states at its λ, the
    /// symmetric state's loss of stability).
    pub diagnosis: Option<crate::diagnose::Diagnosis>,
    /// Wall time per phase (s): screening, optimization, verification.
    pub phases: [(&'static str, f64); 3],
}

/// Progress events of a search.
pub enum Event<'a> {
    /// A cut count's start point was evaluated (its merit or why not; wall s).
    Screened(usize, Result<f64, &'a str>, f64),
    /// An SQP trial of a cut count.
    Trial(usize, &'a Trial),
    /// A cut count's SQP finished.
    Finished(usize, &'a str),
    /// Verification of a cut count started.
    Verifying(usize),
}

impl Request {
    /// Checks the request's values.
    pub fn validate(&self) -> Result<(), RequestError> {
        let bad = |m: String| Err(RequestError::Invalid(m));
        if self.n_c.0 < 2 || self.n_c.0 > self.n_c.1 || self.n_c.1 > 200 {
            return bad(format!(
                "--n-c {}:{} must be a range A:B with 2 ≤ A ≤ B ≤ 200",
                self.n_c.0, self.n_c.1
            ));
        }
        if !(self.lambda_max.is_finite() && self.lambda_max > 1.0 && self.lambda_max <= 2.0) {
            return bad(format!(
                "--lambda-max {} must lie in (1, 2]",
                self.lambda_max
            ));
        }
        if let Some(r) = self.radius_mm {
            if !(r.is_finite() && r > 0.0) {
                return bad(format!("--radius-mm {r} must be > 0"));
            }
        }
        for (name, v) in [
            ("--min-gap-mm", self.min_gap_mm),
            ("--min-petal-mm", self.min_petal_mm),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(format!("{name} {v} must be ≥ 0"));
            }
        }
        for (name, v) in [
            ("--edge-mm", self.edge_mm),
            ("--verify-edge-mm", self.verify_edge_mm),
            ("--screen-edge-mm", self.screen_edge_mm),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{name} {v} must be > 0"));
            }
        }
        if self.polish == 0 {
            return bad("--polish must be ≥ 1".into());
        }
        if self.finalists == 0 {
            return bad("--finalists must be ≥ 1".into());
        }
        if self.starts == 0 || self.starts > START_POINTS.len() {
            return bad(format!(
                "--starts {} must lie in 1..={}",
                self.starts,
                START_POINTS.len()
            ));
        }
        self.layers
            .resolve()
            .map_err(RequestError::Invalid)
            .map(|_| ())
    }

    /// The design space of cut count `n_c` for a target of shape `shape`, and its first start
    /// point.
    pub fn space(&self, n_c: usize, shape: &TargetShape) -> Result<(Space, Vars), String> {
        self.space_from(n_c, shape, 0)
    }

    /// The design space of cut count `n_c` and its start point number `start` (an index into
    /// [`START_POINTS`]).
    pub fn space_from(
        &self,
        n_c: usize,
        shape: &TargetShape,
        start: usize,
    ) -> Result<(Space, Vars), String> {
        let (bottom, top, _) = self.layers.resolve()?;
        let r0 = self.radius_mm.unwrap_or(shape.geodesic_radius_mm);
        let (r_lo, r_hi) = match self.radius_mm {
            Some(r) => (r, r),
            None => (0.7 * r0, 1.3 * r0),
        };
        let sector = 2.0 * PI / n_c as f64;
        let lower = [1e-3, 0.1, 1.0 + 1e-3, r_lo];
        let upper = [0.8 * sector, 0.8, self.lambda_max, r_hi];
        let (alpha0, rb0) = START_POINTS[start.min(START_POINTS.len() - 1)];
        let gap_min = self.min_gap_mm / (rb0 * r0);
        let gap_max = sector - self.min_petal_mm / (rb0 * r0);
        if gap_min >= gap_max {
            return Err(format!(
                "no gap width fits {n_c} gaps on R = {r0:.2} mm at r̄ = {rb0} (gap ≥ {} mm and petal ≥ {} mm)",
                self.min_gap_mm, self.min_petal_mm
            ));
        }
        // Gaps at least 1/1.9 of the screening edge wide at the rim, so that many-gap
        // patterns are screened on the coarse mesh too (narrower ones need finer meshes).
        let dt0 = (2.0 * PI * alpha0 / (n_c as f64 * (1.0 - rb0 * rb0)))
            .max(self.screen_edge_mm / (1.9 * r0))
            .clamp(1.05 * gap_min, 0.95 * gap_max)
            .clamp(lower[0], upper[0]);
        let lam0 = laminate_lambda(&bottom, &top, shape.sphere_radius_mm, self.lambda_max)
            .clamp(lower[2], upper[2]);
        let space = Space {
            n_c,
            lower,
            upper,
            min_gap_mm: self.min_gap_mm,
            min_petal_mm: self.min_petal_mm,
            layers: self.layers.clone(),
            material_law: MaterialLaw::NeoHookean,
            edge_mm: self.edge_mm,
        };
        Ok((space, [dt0, rb0, lam0, r0]))
    }
}

/// Runs the search for `target`. `progress` receives events from worker threads.
pub fn run(
    request: &Request,
    target: &TargetSurface,
    progress: &(dyn Fn(Event) + Sync),
) -> Result<Outcome, RequestError> {
    request.validate()?;
    let distance = TargetDistance::new(target.clone())
        .map_err(|e| RequestError::Invalid(format!("target: {e}")))?;
    let shape = target_shape(target);
    let counts: Vec<usize> = (request.n_c.0..=request.n_c.1).collect();
    // Screening: each count's start point, solved from flat.
    let t_screen = Instant::now();
    // Screening cost grows with the count (narrower gaps need finer meshes): longest first.
    let mut outcomes: Vec<CountOutcome> = crate::schedule::map_longest_first(
        counts,
        |&n_c| n_c as f64,
        |n_c| {
            let (space, start) = match request.space(n_c, &shape) {
                Ok(v) => v,
                Err(e) => {
                    progress(Event::Screened(n_c, Err(&e), 0.0));
                    return CountOutcome {
                        n_c,
                        start: [f64::NAN; 4],
                        start_index: 0,
                        other_starts: Vec::new(),
                        start_objective: f64::NAN,
                        sqp: None,
                        failure: Some(e),
                    };
                }
            };
            // The mesher needs gaps at least half an edge wide at the rim: many narrow gaps
            // are screened on a finer mesh than `screen_edge_mm`, never finer than the design's.
            let mut coarse = space.clone();
            coarse.edge_mm = screening_edge(request, &start);
            let t = Instant::now();
            let screened = screen(&coarse, &start, &distance, &request.sqp);
            let secs = t.elapsed().as_secs_f64();
            match screened {
                Ok(v) => {
                    progress(Event::Screened(n_c, Ok(v), secs));
                    CountOutcome {
                        n_c,
                        start,
                        start_index: 0,
                        other_starts: Vec::new(),
                        start_objective: v,
                        sqp: None,
                        failure: None,
                    }
                }
                Err(e) => {
                    let msg = e.to_string();
                    progress(Event::Screened(n_c, Err(&msg), secs));
                    CountOutcome {
                        n_c,
                        start,
                        start_index: 0,
                        other_starts: Vec::new(),
                        start_objective: f64::NAN,
                        sqp: None,
                        failure: Some(msg),
                    }
                }
            }
        },
    );
    let screen_s = t_screen.elapsed().as_secs_f64();
    // Optimize the most promising counts: the start merit predicts the optimized one only
    // roughly, so the best of each band of a log-spaced partition of the range is taken.
    let t_opt = Instant::now();
    let merits: Vec<(usize, f64)> = outcomes
        .iter()
        .map(|c| (c.n_c, c.start_objective))
        .collect();
    let ranked = polish_picks(&merits, request.polish);
    // Successive halving: every polished count takes `first_round` iterations from each of
    // its starts; the best start per count goes on, and the best `finalists` counts
    // (feasible first, by objective) continue to the iteration cap.
    let cap = request.sqp.max_iterations;
    let first = request.first_round.min(cap);
    let pairs: Vec<(usize, usize)> = ranked
        .iter()
        .flat_map(|&i| (0..request.starts).map(move |k| (i, k)))
        .collect();
    let first_round = crate::schedule::map_longest_first(
        pairs,
        |&(i, _)| outcomes[i].n_c as f64,
        |(i, k)| {
            let n_c = outcomes[i].n_c;
            let (space, p0) = match request.space_from(n_c, &shape, k) {
                Ok(v) => v,
                Err(e) => {
                    let why = format!("start {k} is not cuttable: {e}");
                    return (i, k, [f64::NAN; 4], Err(why));
                }
            };
            let mut tell = |t: &Trial| progress(Event::Trial(n_c, t));
            let run = SqpRun::start(&space, &p0, &distance, &request.sqp, &mut tell)
                .map(|mut run| {
                    run.advance(first, &mut tell);
                    run
                })
                .map_err(|e| e.to_string());
            (i, k, p0, run)
        },
    );
    let rank = |r: &Result<SqpRun, String>| r.as_ref().map_or(f64::INFINITY, |r| r.rank_value());
    // Per count: the best start keeps going (ties to the earlier start), the others stop.
    let mut runs: Vec<(usize, Result<SqpRun, String>)> = Vec::new();
    type Tried<'a> = (usize, Vars, Result<SqpRun<'a>, String>);
    let mut by_count: Vec<Vec<Tried>> = ranked.iter().map(|_| Vec::new()).collect();
    for (i, k, p0, run) in first_round {
        let slot = ranked.iter().position(|&r| r == i).expect("a ranked count");
        by_count[slot].push((k, p0, run));
    }
    for (slot, mut tries) in by_count.into_iter().enumerate() {
        let i = ranked[slot];
        tries.sort_by_key(|t| t.0);
        // Feasible by objective, then infeasible runs, then failed starts; ties to the
        // earlier start.
        let best = (0..tries.len())
            .min_by(|&a, &b| {
                rank(&tries[a].2)
                    .total_cmp(&rank(&tries[b].2))
                    .then(tries[a].2.is_err().cmp(&tries[b].2.is_err()))
            })
            .expect("at least one start");
        let (k_best, p_best, run_best) = tries.remove(best);
        for (k, p0, run) in tries {
            let sqp = run.map(|r| {
                let stopped = r.stopped();
                let mut s = r.finish();
                if !stopped {
                    s.stop = format!(
                        "stopped after the first round ({first} iterations): ranked below start {k_best}"
                    );
                }
                s
            });
            outcomes[i].other_starts.push(OtherStart {
                index: k,
                start: p0,
                sqp,
            });
        }
        if run_best.is_ok() {
            outcomes[i].start = p_best;
            outcomes[i].start_index = k_best;
        }
        runs.push((i, run_best));
    }
    let mut order: Vec<usize> = (0..runs.len()).filter(|&k| runs[k].1.is_ok()).collect();
    order.sort_by(|&a, &b| {
        rank(&runs[a].1)
            .total_cmp(&rank(&runs[b].1))
            .then(outcomes[runs[a].0].n_c.cmp(&outcomes[runs[b].0].n_c))
    });
    let finalists: Vec<usize> = order.into_iter().take(request.finalists).collect();
    let mut keep: Vec<(usize, Result<SqpRun, String>)> = Vec::new();
    let mut rest: Vec<(usize, Result<SqpRun, String>)> = Vec::new();
    for (k, r) in runs.drain(..).enumerate() {
        if finalists.contains(&k) {
            keep.push(r);
        } else {
            rest.push(r);
        }
    }
    let continued = crate::schedule::map_longest_first(
        keep,
        |(i, _)| outcomes[*i].n_c as f64,
        |(i, run)| {
            let n_c = outcomes[i].n_c;
            let run = run.map(|mut r| {
                r.advance(cap, &mut |t: &Trial| progress(Event::Trial(n_c, t)));
                r
            });
            (i, run)
        },
    );
    let halted = format!(
        "stopped after the first round ({first} iterations): ranked below the {} finalist(s)",
        request.finalists
    );
    let rest = rest.into_iter().map(|(i, r)| (i, r, false));
    for (i, r, finalist) in continued.into_iter().map(|(i, r)| (i, r, true)).chain(rest) {
        let n_c = outcomes[i].n_c;
        match r {
            Ok(run) => {
                let halted_here = !finalist && !run.stopped();
                let mut s = run.finish();
                if halted_here {
                    s.stop = halted.clone();
                }
                progress(Event::Finished(n_c, &s.stop));
                outcomes[i].sqp = Some(s);
            }
            Err(e) => {
                progress(Event::Finished(n_c, &e));
                outcomes[i].failure = Some(e);
            }
        }
    }
    let opt_s = t_opt.elapsed().as_secs_f64();
    // Winner and runner-up: feasible states ranked by objective.
    let mut feasible: Vec<usize> = (0..outcomes.len())
        .filter(|&i| outcomes[i].state().is_some_and(|s| s.feasible()))
        .collect();
    feasible.sort_by(|&a, &b| {
        let v = |i: usize| outcomes[i].state().map_or(f64::INFINITY, |s| s.fit.value());
        v(a).total_cmp(&v(b))
            .then(outcomes[a].n_c.cmp(&outcomes[b].n_c))
    });
    let mut best = feasible.first().copied();
    let mut runner_up = feasible.get(1).copied();
    let t_verify = Instant::now();
    let verify_one = |i: usize| -> Result<Verification, String> {
        progress(Event::Verifying(outcomes[i].n_c));
        let state = outcomes[i].state().expect("feasible");
        let (space, _) = request.space(outcomes[i].n_c, &shape)?;
        verify(&space, state, request.verify_edge_mm, &distance)
    };
    let (mut verified, mut verified_runner_up) =
        rayon::join(|| best.map(verify_one), || runner_up.map(verify_one));
    // The fine figures are the ones to trust: the runner-up wins when its fine state is
    // valid and closer (the fine mesh, solved from flat, may find another state than the
    // design mesh did).
    let fine_rms = |v: &Option<Result<Verification, String>>| match v {
        Some(Ok(v)) if v.valid() => v.alignment.rms_mm,
        _ => f64::INFINITY,
    };
    if runner_up.is_some() && fine_rms(&verified_runner_up) < fine_rms(&verified) {
        std::mem::swap(&mut best, &mut runner_up);
        std::mem::swap(&mut verified, &mut verified_runner_up);
    }
    let diagnosis = best.and_then(|i| {
        let state = outcomes[i].state()?;
        let (mut space, _) = request.space(outcomes[i].n_c, &shape).ok()?;
        // On the screening mesh: the physics, not the figures, is what is asked of it.
        space.edge_mm = screening_edge(request, &state.p);
        Some(crate::diagnose::diagnose(
            &space,
            &state.p,
            shape.sphere_radius_mm,
            request.lambda_max,
        ))
    });
    let verify_s = t_verify.elapsed().as_secs_f64();
    Ok(Outcome {
        shape,
        counts: outcomes,
        best,
        runner_up,
        verified,
        verified_runner_up,
        diagnosis,
        phases: [
            ("screening", screen_s),
            ("optimization", opt_s),
            ("verification", verify_s),
        ],
    })
}

/// Edge of the screening mesh at `p`: `screen_edge_mm`, but at most 1.9 rim gap widths (the
/// mesher needs gaps at least half an edge wide) and never finer than the design mesh.
fn screening_edge(request: &Request, p: &Vars) -> f64 {
    request
        .screen_edge_mm
        .min(1.9 * p[3] * p[0])
        .max(request.edge_mm)
}

/// Which screened counts to optimize: `(n_c, start merit)` per count (NaN = failed), `polish`
/// picks. The range is cut into `polish` bands of log-spaced n_c; each band gives its best
/// start merit; slots of empty bands go to the best of the rest. Indices into `merits`, in
/// order of merit (ties by n_c).
pub fn polish_picks(merits: &[(usize, f64)], polish: usize) -> Vec<usize> {
    let valid: Vec<usize> = (0..merits.len())
        .filter(|&i| merits[i].1.is_finite())
        .collect();
    let by_merit = |a: &usize, b: &usize| {
        merits[*a]
            .1
            .total_cmp(&merits[*b].1)
            .then(merits[*a].0.cmp(&merits[*b].0))
    };
    let (Some(lo), Some(hi)) = (
        valid.iter().map(|&i| merits[i].0).min(),
        valid.iter().map(|&i| merits[i].0).max(),
    ) else {
        return Vec::new();
    };
    let bands = polish.max(1);
    let ratio = (hi as f64 / lo as f64).powf(1.0 / bands as f64);
    let band_of = |n: usize| {
        let b = ((n as f64 / lo as f64).ln() / ratio.ln().max(1e-12)).floor();
        (b.max(0.0) as usize).min(bands - 1)
    };
    let mut picks: Vec<usize> = Vec::new();
    for band in 0..bands {
        let best = valid
            .iter()
            .copied()
            .filter(|&i| band_of(merits[i].0) == band)
            .min_by(by_merit);
        if let Some(i) = best {
            picks.push(i);
        }
    }
    let mut rest: Vec<usize> = valid.into_iter().filter(|i| !picks.contains(i)).collect();
    rest.sort_by(by_merit);
    picks.extend(rest.into_iter().take(polish.saturating_sub(picks.len())));
    picks.truncate(polish);
    picks.sort_by(by_merit);
    picks
}

/// Merit of a start point: its objective, or infinity if its state is not feasible.
fn screen(
    space: &Space,
    p: &Vars,
    distance: &TargetDistance,
    sqp: &SqpSettings,
) -> Result<f64, EvalError> {
    let mut eval = crate::evaluate::Evaluator::new(space.clone(), p, distance, sqp.eval.clone())?;
    let s = eval.evaluate(p, None)?;
    Ok(s.fit.value())
}

impl Verification {
    /// Stable (no negative or zero eigenvalue) and free of self-intersection.
    pub fn valid(&self) -> bool {
        let i = &self.simulation.inertia;
        i.negative == 0 && i.zero == 0 && self.self_intersections == 0
    }
}

/// Simulates the design of `state` on a fresh conforming mesh of edge `edge_mm`, from flat,
/// and measures it the same way as the design evaluations; with self-contact on from the
/// start when the state was solved with it (so the fine solve follows the same physics).
pub fn verify(
    space: &Space,
    state: &State,
    edge_mm: f64,
    distance: &TargetDistance,
) -> Result<Verification, String> {
    let mut design = space.design(&state.p, edge_mm);
    if state.contact.is_some() {
        design.solver_mut().contact.enabled = true;
    }
    verify_design(design, distance)
}

/// Simulates `design` from flat (as `kiri-design simulate` does) and measures it against the
/// target: alignment, per-vertex distances, lowest eigenvalue, self-intersections.
pub fn verify_design(design: Design, distance: &TargetDistance) -> Result<Verification, String> {
    let sim = simulate(&design, &mut |_| {}).map_err(|e| e.to_string())?;
    let nv = sim.scene.mesh.vertices.len();
    let alignment = distance.align_from(&sim.x, &sim.scene.mesh.faces, nv, None);
    let vertex_distances_mm = distance.vertex_distances(&sim.x, nv, &alignment);
    let mut newton = NewtonSolver::new(&sim.shell, &sim.scene.pins, Default::default())
        .map_err(|e| e.to_string())?;
    let pairs = newton
        .lowest_eigenpairs(
            &sim.shell,
            &sim.x,
            &EigenSettings {
                nev: 1,
                guard: 4,
                tol: 1e-8,
                max_iterations: 200,
            },
        )
        .map_err(|e| e.to_string())?;
    let positions = sim.positions();
    let self_intersections =
        kiri_mesh::self_intersections(&positions, &sim.scene.mesh.faces, &sim.scene.mesh.vertices)
            .intersecting_pairs;
    Ok(Verification {
        design,
        alignment,
        lowest_eigenvalue: pairs.values.first().copied().unwrap_or(f64::NAN),
        self_intersections,
        vertex_distances_mm,
        simulation: sim,
    })
}

#[cfg(test)]
mod tests {
    use super::polish_picks;

    #[test]
    fn polish_takes_the_best_of_each_log_band_then_fills_by_merit() {
        // n_c 4..=24 with merits falling with n_c: plain ranking would take only 19..24.
        let merits: Vec<(usize, f64)> = (4..=24).map(|n| (n, 1.0 / n as f64)).collect();
        let picks: Vec<usize> = polish_picks(&merits, 6)
            .iter()
            .map(|&i| merits[i].0)
            .collect();
        // Bands of ratio 6^(1/6): {4,5}, {6,7}, {8,9}, {10..13}, {14..17}, {18..24}.
        let mut sorted = picks.clone();
        sorted.sort();
        assert_eq!(sorted, vec![5, 7, 9, 13, 17, 24]);
        assert_eq!(picks[0], 24, "ordered by merit");
        // Failed screens are never picked; a single count range gives that count.
        let m = vec![(8, f64::NAN), (9, 0.5)];
        assert_eq!(polish_picks(&m, 3), vec![1]);
        // More slots than bands with counts: the rest filled by merit.
        let m = vec![(4, 3.0), (5, 2.0), (6, 1.0)];
        let p = polish_picks(&m, 3);
        assert_eq!(p.len(), 3);
        assert_eq!(p[0], 2);
    }
}
