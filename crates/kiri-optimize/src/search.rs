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
use rayon::prelude::*;

use crate::evaluate::{EvalError, State};
use crate::space::{Space, Vars};
use crate::sqp::{optimize, SqpResult, SqpSettings, Trial};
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
    /// Cut counts optimized after screening [4].
    pub polish: usize,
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
            polish: 4,
            sqp: SqpSettings::default(),
        }
    }
}

/// Why a request cannot be run.
#[derive(Debug, Clone, thiserror::Error)]
pub enum RequestError {
    /// A value is out of range.
    #[error("{0}")]
    Invalid(String),
}

/// What happened for one cut count.
#[derive(Clone, Debug)]
pub struct CountOutcome {
    /// Cut count n_c.
    pub n_c: usize,
    /// Its start point `[dθ, r̄, λ, R]`.
    pub start: Vars,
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
    /// Index into `counts` of the winner (best feasible objective), if any.
    pub best: Option<usize>,
    /// Index of the runner-up, if any.
    pub runner_up: Option<usize>,
    /// Fine-mesh verification of the winner.
    pub verified: Option<Result<Verification, String>>,
    /// Fine-mesh verification of the runner-up.
    pub verified_runner_up: Option<Result<Verification, String>>,
    /// Wall time per phase (s): screening, optimization, verification.
    pub phases: [(&'static str, f64); 3],
}

/// Progress events of a search.
pub enum Event<'a> {
    /// A cut count's start point was evaluated.
    Screened(usize, Result<f64, &'a str>),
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
        self.layers
            .resolve()
            .map_err(RequestError::Invalid)
            .map(|_| ())
    }

    /// The design space of cut count `n_c` for a target of shape `shape`, and its start point.
    pub fn space(&self, n_c: usize, shape: &TargetShape) -> Result<(Space, Vars), String> {
        let (bottom, top, _) = self.layers.resolve()?;
        let r0 = self.radius_mm.unwrap_or(shape.geodesic_radius_mm);
        let (r_lo, r_hi) = match self.radius_mm {
            Some(r) => (r, r),
            None => (0.7 * r0, 1.3 * r0),
        };
        let sector = 2.0 * PI / n_c as f64;
        let lower = [1e-3, 0.1, 1.0 + 1e-3, r_lo];
        let upper = [0.8 * sector, 0.8, self.lambda_max, r_hi];
        let rb0 = 0.4;
        let alpha0 = 0.15;
        let gap_min = self.min_gap_mm / (rb0 * r0);
        let gap_max = sector - self.min_petal_mm / (rb0 * r0);
        if gap_min >= gap_max {
            return Err(format!(
                "no gap width fits {n_c} gaps on R = {r0:.2} mm at r̄ = {rb0} (gap ≥ {} mm and petal ≥ {} mm)",
                self.min_gap_mm, self.min_petal_mm
            ));
        }
        let dt0 = (2.0 * PI * alpha0 / (n_c as f64 * (1.0 - rb0 * rb0)))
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
    let mut outcomes: Vec<CountOutcome> = counts
        .par_iter()
        .map(|&n_c| {
            let (space, start) = match request.space(n_c, &shape) {
                Ok(v) => v,
                Err(e) => {
                    progress(Event::Screened(n_c, Err(&e)));
                    return CountOutcome {
                        n_c,
                        start: [f64::NAN; 4],
                        start_objective: f64::NAN,
                        sqp: None,
                        failure: Some(e),
                    };
                }
            };
            // The mesher needs gaps at least half an edge wide at the rim: many narrow gaps
            // are screened on a finer mesh than `screen_edge_mm`, never finer than the design's.
            let mut coarse = space.clone();
            coarse.edge_mm = request
                .screen_edge_mm
                .min(1.9 * start[3] * start[0])
                .max(request.edge_mm);
            let screened = screen(&coarse, &start, &distance, &request.sqp);
            match screened {
                Ok(v) => {
                    progress(Event::Screened(n_c, Ok(v)));
                    CountOutcome {
                        n_c,
                        start,
                        start_objective: v,
                        sqp: None,
                        failure: None,
                    }
                }
                Err(e) => {
                    let msg = e.to_string();
                    progress(Event::Screened(n_c, Err(&msg)));
                    CountOutcome {
                        n_c,
                        start,
                        start_objective: f64::NAN,
                        sqp: None,
                        failure: Some(msg),
                    }
                }
            }
        })
        .collect();
    let screen_s = t_screen.elapsed().as_secs_f64();
    // Optimize the most promising counts (lowest start merit; ties by n_c).
    let t_opt = Instant::now();
    let mut ranked: Vec<usize> = (0..outcomes.len())
        .filter(|&i| outcomes[i].start_objective.is_finite())
        .collect();
    ranked.sort_by(|&a, &b| {
        outcomes[a]
            .start_objective
            .total_cmp(&outcomes[b].start_objective)
            .then(outcomes[a].n_c.cmp(&outcomes[b].n_c))
    });
    ranked.truncate(request.polish);
    let results: Vec<(usize, Result<SqpResult, String>)> = ranked
        .par_iter()
        .map(|&i| {
            let n_c = outcomes[i].n_c;
            let (space, start) = request.space(n_c, &shape).expect("screened");
            let r = optimize(&space, &start, &distance, &request.sqp, &mut |t| {
                progress(Event::Trial(n_c, t))
            })
            .map_err(|e| e.to_string());
            match &r {
                Ok(s) => progress(Event::Finished(n_c, &s.stop)),
                Err(e) => progress(Event::Finished(n_c, e)),
            }
            (i, r)
        })
        .collect();
    for (i, r) in results {
        match r {
            Ok(s) => outcomes[i].sqp = Some(s),
            Err(e) => outcomes[i].failure = Some(e),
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
    let best = feasible.first().copied();
    let runner_up = feasible.get(1).copied();
    let t_verify = Instant::now();
    let verify_one = |i: usize| -> Result<Verification, String> {
        progress(Event::Verifying(outcomes[i].n_c));
        let state = outcomes[i].state().expect("feasible");
        let (space, _) = request.space(outcomes[i].n_c, &shape)?;
        verify(&space, &state.p, request.verify_edge_mm, &distance)
    };
    let (verified, verified_runner_up) =
        rayon::join(|| best.map(verify_one), || runner_up.map(verify_one));
    let verify_s = t_verify.elapsed().as_secs_f64();
    Ok(Outcome {
        shape,
        counts: outcomes,
        best,
        runner_up,
        verified,
        verified_runner_up,
        phases: [
            ("screening", screen_s),
            ("optimization", opt_s),
            ("verification", verify_s),
        ],
    })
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

/// Simulates design `p` on a fresh conforming mesh of edge `edge_mm`, from flat, and measures
/// it the same way as the design evaluations.
pub fn verify(
    space: &Space,
    p: &Vars,
    edge_mm: f64,
    distance: &TargetDistance,
) -> Result<Verification, String> {
    verify_design(space.design(p, edge_mm), distance)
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
