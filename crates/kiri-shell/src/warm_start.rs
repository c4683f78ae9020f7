//! Warm starts for callers that re-solve nearby problems (an optimizer, a parameter study):
//! solve a scene at a new load parameter, or with moved reference vertices (the same
//! [`Scene`] with `mesh.vertices` changed, topology and pins kept), starting from a known
//! equilibrium instead of the flat state.
//!
//! [`resolve_from`] starts from a converged [`Simulation`] (of this scene, or of one with the
//! same topology before its vertices moved): its displacements are carried over to the new
//! reference positions, so a moved reference starts unstrained where the old state was.
//! [`resolve_from_state`] starts from a bare state vector instead.
//!
//! Contract of both: Newton minimizes from the start state `x0` (at most
//! [`WarmStartSettings::max_iterations`] iterations). The result counts as the same branch
//! when all of these hold:
//! - the same inertia: as many negative eigenvalues of the free Hessian as `from` had (and
//!   no zero one);
//! - the same rim mode k (discs);
//! - continuous energy: the energy released by the re-solve, `E(x0) − E(x)` at the new
//!   parameter, is at most `energy_release · |E(x)|` (a jump to another branch releases a
//!   finite part of the energy; a small change of the problem, a second-order amount).
//!
//! Otherwise (or when the warm solve fails) the scene is solved by continuation from the flat
//! state, as [`crate::forward::simulate`] does (without mesh sequencing), and the outcome
//! says why. Either way the result is a converged [`Simulation`] of the new problem. The
//! solve is without self-contact; `self_intersection` of the result reports whether the
//! state passes through itself.

use std::time::Instant;

use crate::analysis::shape_metrics;
use crate::forward::{check_self_intersection, ForwardError, Simulation};
use crate::scene::Scene;
use crate::solve::continuation::{continue_to, ContinuationReport, ContinuationStep};
use crate::solve::newton::NewtonSolver;

/// Settings of a warm start (defaults in brackets).
#[derive(Clone, Debug)]
pub struct WarmStartSettings {
    /// Newton iteration cap of the warm solve [30].
    pub max_iterations: usize,
    /// Largest energy released by the warm solve, as a fraction of the new energy, for the
    /// result to count as the same branch [0.05].
    pub energy_release: f64,
}

impl Default for WarmStartSettings {
    fn default() -> Self {
        WarmStartSettings {
            max_iterations: 30,
            energy_release: 0.05,
        }
    }
}

/// What identifies the branch of an equilibrium.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct BranchSignature {
    /// Negative eigenvalues of the free Hessian.
    pub negative_eigenvalues: usize,
    /// Dominant rim mode (discs; `None` for a strip).
    pub mode_k: Option<usize>,
    /// Energy (kPa·mm³).
    pub energy: f64,
}

impl BranchSignature {
    /// The signature of a converged simulation.
    pub fn of(sim: &Simulation) -> BranchSignature {
        BranchSignature {
            negative_eigenvalues: sim.inertia.negative,
            mode_k: sim.metrics.as_ref().map(|m| m.mode_k),
            energy: sim.continuation.last.energy,
        }
    }
}

/// Why a warm start was not kept.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum BranchChange {
    /// The warm Newton solve failed (its error).
    NotConverged(String),
    /// The inertia changed (negative eigenvalues before, after; or a zero eigenvalue).
    Inertia {
        /// Negative eigenvalues of the start's branch.
        before: usize,
        /// Negative (plus zero) eigenvalues of the warm result.
        after: usize,
    },
    /// The rim mode changed.
    Mode {
        /// Mode of the start's branch.
        before: Option<usize>,
        /// Mode of the warm result.
        after: Option<usize>,
    },
    /// The warm solve released more energy than `energy_release` allows (kPa·mm³).
    EnergyJump {
        /// `E(x0) − E(x)` at the new parameter.
        released: f64,
        /// The allowance `energy_release · |E(x)|`.
        limit: f64,
    },
}

/// How a warm start went.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum WarmStartOutcome {
    /// Converged from the given state and stayed on its branch.
    SameBranch,
    /// Left the branch or failed; the scene was solved by continuation from flat instead.
    FellBack(BranchChange),
}

/// A warm-started solve.
pub struct WarmSolution {
    /// The converged simulation of the new problem (its scene's design carries the new
    /// parameter).
    pub simulation: Simulation,
    /// Whether the warm start was kept.
    pub outcome: WarmStartOutcome,
    /// Newton iterations of the warm solve (kept or not; the fall-back's are in
    /// `simulation.continuation`).
    pub warm_iterations: usize,
}

/// Solves `scene` (its reference vertices possibly moved) at the load parameter `param` from
/// the converged simulation `from` of a scene with the same topology: `from`'s displacements
/// applied to `scene`'s reference positions, the branch `from`'s. See the module docs.
pub fn resolve_from(
    scene: &Scene,
    param: f64,
    from: &Simulation,
    settings: &WarmStartSettings,
) -> Result<WarmSolution, ForwardError> {
    let (old, new) = (&from.scene.mesh.vertices, &scene.mesh.vertices);
    if old.len() != new.len()
        || from.scene.topology.edges.len() != scene.topology.edges.len()
        || from.scene.mesh.faces != scene.mesh.faces
    {
        return Err(ForwardError::Scene(crate::scene::SceneError::Design(
            "warm start: the scene's mesh topology differs from the start's".into(),
        )));
    }
    let mut x0 = from.x.clone();
    for (v, (p_old, p_new)) in old.iter().zip(new).enumerate() {
        x0[3 * v] += p_new[0] - p_old[0];
        x0[3 * v + 1] += p_new[1] - p_old[1];
    }
    resolve_from_state(scene, param, &x0, &BranchSignature::of(from), settings)
}

/// Solves `scene` (its reference vertices possibly moved) at the load parameter `param` from
/// the state `x0` (full DOF vector: positions mm, director angles rad) of an equilibrium
/// whose branch is `from`; see the module docs for the contract.
pub fn resolve_from_state(
    scene: &Scene,
    param: f64,
    x0: &[f64],
    from: &BranchSignature,
    settings: &WarmStartSettings,
) -> Result<WarmSolution, ForwardError> {
    let start = Instant::now();
    let mut scene = scene.clone();
    scene.design.set_param(param);
    let shell = scene.shell_at(param)?;
    let solver = scene.design.solver().clone();
    let mut newton = NewtonSolver::new(&shell, &scene.pins, solver.newton.clone())?;
    let flat = shell.flat_state();
    let g_ref = |s: &crate::energy::shell::Shell, nw: &mut NewtonSolver| {
        nw.residual(s, &flat).ok().filter(|g| *g > 0.0)
    };
    let reference = g_ref(&shell, &mut newton);
    let mut x = x0.to_vec();
    let e_start = shell.energy(&x).unwrap_or(f64::INFINITY);
    newton.settings.max_iterations = settings.max_iterations;
    let warm = newton.solve(&shell, &mut x, reference);
    newton.settings.max_iterations = solver.newton.max_iterations;
    let mut warm_iterations = 0;
    let verdict = match warm {
        Err(e) => {
            if let crate::solve::newton::NewtonError::NotConverged { iterations, .. } = &e {
                warm_iterations = *iterations;
            }
            Err(BranchChange::NotConverged(e.to_string()))
        }
        Ok(report) => {
            warm_iterations = report.iterations;
            let metrics = metrics_of(&scene, &x)?;
            let after = report.inertia.negative + report.inertia.zero;
            let mode = metrics.as_ref().map(|m| m.mode_k);
            let released = e_start - report.energy;
            let limit = settings.energy_release * report.energy.abs();
            if after != from.negative_eigenvalues {
                Err(BranchChange::Inertia {
                    before: from.negative_eigenvalues,
                    after,
                })
            } else if mode != from.mode_k {
                Err(BranchChange::Mode {
                    before: from.mode_k,
                    after: mode,
                })
            } else if !(released <= limit) {
                Err(BranchChange::EnergyJump { released, limit })
            } else {
                let step = ContinuationStep {
                    param,
                    iterations: report.iterations,
                    energy: report.energy,
                    negative_eigenvalues: report.inertia.negative,
                    faces: shell.faces.len(),
                };
                let single = ContinuationReport {
                    steps: vec![step],
                    rejected_steps: 0,
                    jumps: 0,
                    switches: 0,
                    halved_at_crossings: 0,
                    total_iterations: report.iterations,
                    timings: report.timings,
                    rejected_s: 0.0,
                    steps_s: 0.0,
                    last: report,
                };
                Ok((single, metrics))
            }
        }
    };
    let (continuation, metrics, outcome) = match verdict {
        Ok((c, m)) => (c, m, WarmStartOutcome::SameBranch),
        Err(change) => {
            x.copy_from_slice(&flat);
            let shell_at = |t: f64| {
                scene
                    .shell_at(t)
                    .expect("reference faces were checked at set-up")
            };
            let c = continue_to(
                &mut newton,
                &solver.continuation,
                scene.design.param_name(),
                scene.design.param_rest(),
                param,
                &mut x,
                &shell_at,
                &g_ref,
                &mut |_| {},
            )?;
            let m = metrics_of(&scene, &x)?;
            (c, m, WarmStartOutcome::FellBack(change))
        }
    };
    let wall_s = start.elapsed().as_secs_f64();
    let inertia = continuation.last.inertia;
    let self_intersection = check_self_intersection(&scene, &x);
    Ok(WarmSolution {
        simulation: Simulation {
            phases: crate::forward::PhaseTimings::default(),
            free_dofs: newton.n_free(),
            shell,
            scene,
            x,
            continuation,
            metrics,
            inertia,
            wall_s,
            sequencing: None,
            self_intersection,
            contact: None,
            contact_auto_after_pairs: None,
        },
        outcome,
        warm_iterations,
    })
}

/// Shape metrics of the state `x` of `scene` (discs; `None` for a strip).
fn metrics_of(
    scene: &Scene,
    x: &[f64],
) -> Result<Option<crate::analysis::ShapeMetrics>, ForwardError> {
    if !scene.is_disc {
        return Ok(None);
    }
    let deformed: Vec<[f64; 3]> = (0..scene.mesh.vertices.len())
        .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
        .collect();
    Ok(Some(shape_metrics(
        &deformed,
        &scene.mesh.vertices,
        scene.center_vertex,
        &scene.rim,
        scene.size_mm,
    )?))
}
