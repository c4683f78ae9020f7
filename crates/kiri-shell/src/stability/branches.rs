//! Several equilibria at one load: find them, follow them in the load parameter, classify
//! them (rim mode k, stability, lowest eigenvalue) and locate where they change rank.
//!
//! Method (choices and reasons):
//! - the **primary branch** is the stable path a minimizer follows from the flat state
//!   (continuation with snap-through), sampled on a uniform grid of the parameter;
//! - the **symmetric branch** is followed past its loss of stability by unshifted Newton
//!   from a secant predictor (equilibria regardless of stability); its bifurcation is
//!   located by [`super::critical`]-style extrapolation of the lowest eigenvalue. With
//!   [`SymmetricModel::Sector`] the sector model follows it instead, over the whole range
//!   (its space holds no symmetry-breaking mode, so it cannot leave the branch), with
//!   Bloch-wave stability, and every branch runs on the cyclic mesh the sector tiles, so
//!   energies of different branches at one load differ by the physics, not the mesh;
//! - **other branches** at given parameter values come from multi-start: the primary
//!   state is perturbed along k-fold rim waves `δz = A (r/R)^k cos kθ` (k = 2, 3, 4, …,
//!   A = 5% of R) and minimized; each distinct result (by rim mode and energy) is followed
//!   up and down the grid by minimization until it changes mode or fails. Multi-start is
//!   cheap, needs no deflation operator, and finds exactly the stable states a physical
//!   composite can rest in, which is what a designer asks for;
//! - **past a fold**: where a followed branch ends at a fold (bisected), pseudo-arclength
//!   continuation ([`crate::solve::arclength`]) goes around it onto the branch's unstable
//!   part and follows it while it stays in range and keeps its rim wave (a subcritical
//!   branch's unstable part rejoins the symmetric branch at its bifurcation);
//! - **energy crossings**: where two branches' energies are equal, bracketed between common
//!   grid points and narrowed to [`END_TOL`] by solving both branches again inside the
//!   bracket ([`super::root_bracket`]: each step one solve per branch, from its nearest
//!   state, accepted only on the same rim mode and stability).

use serde::Serialize;

use crate::analysis::shape_metrics;
use crate::design::Design;
use crate::energy::shell::Shell;
use crate::reduced::sector::critical::{sector_critical, SectorBranch, SectorCriticalSettings};
use crate::scene::{Scene, SceneError};
use crate::solve::arclength::{follow_path, ArclengthSettings, PathControl, PathPoint};
use crate::solve::continuation::continue_to;
use crate::solve::eigen::EigenSettings;
use crate::solve::newton::NewtonSolver;
use crate::stability::critical::{find_critical_reporting, CriticalSettings};
use crate::stability::root_bracket::{narrow, Bracket};

/// Settings of a branch study.
#[derive(Clone, Debug)]
pub struct BranchSettings {
    /// First parameter value.
    pub from: f64,
    /// Last parameter value.
    pub to: f64,
    /// Number of grid intervals.
    pub intervals: usize,
    /// Parameter values at which to multi-start (empty: at `to`).
    pub starts_at: Vec<f64>,
    /// Rim wavenumbers of the perturbations.
    pub modes: Vec<usize>,
    /// Perturbation amplitude as a fraction of R.
    pub amplitude: f64,
    /// The model that follows the symmetric branch.
    pub symmetric: SymmetricModel,
}

/// Which model follows the n_c-fold symmetric branch of a branch study.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SymmetricModel {
    /// The whole disc, on the design's own mesh, with the critical modes held past the
    /// bifurcation.
    #[default]
    Full,
    /// One sector with Bloch-wave stability (kirigami discs with n_c ≥ 3), every branch on
    /// the cyclic mesh.
    Sector,
}

impl SymmetricModel {
    /// The model named `name` (`full` or `sector`) for `design`, checked up front: the
    /// sector model needs a kirigami disc with n_c ≥ 3 cuts.
    pub fn for_design(name: &str, design: &Design) -> Result<SymmetricModel, String> {
        match name {
            "full" => Ok(SymmetricModel::Full),
            "sector" => match design {
                Design::Bilayer(b) if b.pattern.n_c >= 3 => Ok(SymmetricModel::Sector),
                _ => Err("model sector needs a kirigami disc with n_c ≥ 3 cuts; use full".into()),
            },
            _ => Err(format!("unknown model {name:?} (full, sector)")),
        }
    }
}

impl Default for BranchSettings {
    fn default() -> Self {
        BranchSettings {
            from: 1.0,
            to: 1.3,
            intervals: 12,
            starts_at: Vec::new(),
            modes: vec![2, 3, 4, 5],
            amplitude: 0.05,
            symmetric: SymmetricModel::Full,
        }
    }
}

/// One equilibrium on a branch.
#[derive(Clone, Debug, Serialize)]
pub struct BranchPoint {
    /// Branch index.
    pub branch: usize,
    /// Parameter value (λ or κ0).
    pub param: f64,
    /// Energy (kPa·mm³).
    pub energy: f64,
    /// Height of the centre above the rim plane (mm).
    pub height_mm: f64,
    /// Dominant rim mode (0 = symmetric within 1% of R).
    pub mode_k: usize,
    /// No negative eigenvalue of the rigid-mode-free Hessian.
    pub stable: bool,
    /// Lowest eigenvalue of that Hessian.
    pub min_eigenvalue: f64,
    /// Triangle pairs of the state that pass through each other (0: a physical state;
    /// without contact a state with pairs is marked, not corrected; with the design's
    /// `solver.contact.enabled` every state is solved with the barrier and has none).
    pub self_intersections: usize,
}

/// A located bifurcation of the symmetric branch.
#[derive(Clone, Debug, Serialize)]
pub struct Bifurcation {
    /// Parameter value.
    pub param: f64,
    /// Rim mode of the critical eigenvector.
    pub mode_k: usize,
    /// Precision of the location (parameter units).
    pub precision: f64,
}

/// Where two branches have equal energy.
#[derive(Clone, Debug, Serialize)]
pub struct Crossing {
    /// Parameter value.
    pub param: f64,
    /// The two branches.
    pub branches: [usize; 2],
    /// Their rim modes there.
    pub modes: [usize; 2],
    /// Sign of E_a − E_b above the crossing (+1: branch b has lower energy above it).
    pub sign_above: i32,
    /// The parameter interval known to hold the crossing (E_a − E_b changes sign over it).
    pub bracket: [f64; 2],
    /// Its width: at most [`END_TOL`] relative once narrowed; the grid interval when the
    /// branches could not be solved again inside it (a branch changes mode or stability
    /// over it, or a solve failed).
    pub precision: f64,
}

/// Where a followed branch stops inside the grid, located by bisection in the parameter.
#[derive(Clone, Debug, Serialize)]
pub struct BranchEnd {
    /// Branch index.
    pub branch: usize,
    /// Rim mode of the branch.
    pub mode_k: usize,
    /// Last parameter value at which the branch was reached (a minimum of its mode).
    pub last: f64,
    /// Nearest parameter value beyond `last` at which it was not (within [`END_TOL`] of
    /// `last`, relative).
    pub beyond: f64,
    /// Lowest eigenvalue at `last` (Hessian units).
    pub min_eigenvalue: f64,
    /// Lowest eigenvalue at the last grid point of the branch.
    pub grid_min_eigenvalue: f64,
    /// `fold`: the lowest eigenvalue falls towards zero there (below a quarter of its grid
    /// value), so the branch ends at a fold or bifurcation; `mode change`: it reaches a
    /// state of another rim mode with its stability intact; `solve failed`: Newton found no
    /// minimum from the last state.
    pub kind: String,
    /// What the minimizer reached at `beyond` (e.g. its rim mode).
    pub beyond_state: String,
}

/// Relative parameter tolerance of a located branch end or energy crossing (1e-4 in λ ≈ 1).
pub const END_TOL: f64 = 1e-4;

/// A path past a fold ends where its rim wave falls below this fraction of R: it has
/// rejoined the symmetric branch (at a pitchfork the wave's square falls linearly to zero
/// at the bifurcation, so a tenth of the rim-mode threshold is a hundredth of the way).
const FOLD_PATH_WAVE: f64 = 1e-3;

/// Most solves per branch spent narrowing one energy crossing.
const CROSSING_EVALUATIONS: usize = 12;

/// A classified point with its state.
type PointState = (BranchPoint, Vec<f64>);

/// A located branch end, the on-branch state before the last one `(load, state)`, and the
/// last one.
type LocatedEnd = (BranchEnd, (f64, Vec<f64>), Vec<f64>);

/// How a branch's state is solved again at another load.
enum Resolve {
    /// Minimized from its nearest state (the primary, switched and multi-start branches).
    Minimizer,
    /// Newton with the critical modes held (the symmetric branch of the full model).
    Constrained {
        x_ref: Vec<f64>,
        modes: Vec<Vec<f64>>,
    },
    /// The sector model (its symmetric branch).
    Sector,
    /// A path past a fold (unstable; not solved again: its points lie off the grid).
    Path,
}

/// A branch's re-solver and its states so far `(load, state)`.
struct Track {
    resolve: Resolve,
    states: Vec<(f64, Vec<f64>)>,
}

impl Track {
    fn minimizer(states: Vec<(f64, Vec<f64>)>) -> Track {
        Track {
            resolve: Resolve::Minimizer,
            states,
        }
    }

    /// The stored state nearest `t` (the lower one on a tie).
    fn nearest(&self, t: f64) -> Option<&Vec<f64>> {
        self.states
            .iter()
            .min_by(|a, b| {
                (a.0 - t)
                    .abs()
                    .total_cmp(&(b.0 - t).abs())
                    .then(a.0.total_cmp(&b.0))
            })
            .map(|(_, x)| x)
    }
}

/// Result of a branch study.
#[derive(Clone, Debug, Serialize)]
pub struct BranchReport {
    /// Parameter name.
    pub param: &'static str,
    /// Every sampled equilibrium.
    pub points: Vec<BranchPoint>,
    /// How each branch was found.
    pub origins: Vec<String>,
    /// Bifurcations of the symmetric branch.
    pub bifurcations: Vec<Bifurcation>,
    /// Energy crossings between branches of different modes.
    pub crossings: Vec<Crossing>,
    /// Where followed branches stop inside the grid.
    pub ends: Vec<BranchEnd>,
    /// Mesh faces.
    pub faces: usize,
    /// The full-disc solves ran with the contact barrier (the design's
    /// `solver.contact.enabled`): energies include the barrier's.
    pub contact: bool,
    /// Wall time (s).
    pub wall_s: f64,
}

impl BranchReport {
    /// The study's findings as `critical.json` holds them (every field but the points):
    /// bifurcations, energy crossings, branch ends, how each branch was found, the mesh,
    /// the symmetric branch's model and the wall time.
    pub fn critical_json(&self, symmetric: SymmetricModel) -> serde_json::Value {
        serde_json::json!({
            "param": self.param,
            "bifurcations": self.bifurcations,
            "energy_crossings": self.crossings,
            "branch_ends": self.ends,
            "contact": self.contact,
            "branches": self.origins,
            "faces": self.faces,
            "symmetric_model": symmetric,
            "wall_s": self.wall_s,
        })
    }
}

/// Errors of a branch study.
#[derive(Debug, thiserror::Error)]
pub enum BranchError {
    /// Scene set-up.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// The primary branch could not be followed from the flat state.
    #[error("primary branch: {0}")]
    Primary(String),
    /// Linear algebra set-up.
    #[error("linear solver set-up: {0}")]
    Linear(#[from] crate::solve::linear::LinearError),
    /// Bad settings.
    #[error("{0}")]
    Settings(String),
    /// The sector model could not be set up.
    #[error("sector model: {0}")]
    Sector(String),
}

/// Sub-steps per grid interval when following the symmetric branch past its bifurcation.
const SUBSTEPS: usize = 4;

struct Study<'a, 'p> {
    scene: &'a Scene,
    newton: NewtonSolver,
    flat: Vec<f64>,
    eig: EigenSettings,
    /// Told about every classified point.
    progress: &'p mut dyn FnMut(&str),
    /// Ends of followed branches located so far.
    ends: Vec<BranchEnd>,
    /// The load parameter's name, for the progress lines.
    name: &'static str,
    /// The study's load range.
    range: (f64, f64),
    /// Grid spacing of the study's load.
    grid_step: f64,
    /// Unstable parts found past the folds of followed branches: (origin, points with
    /// `branch` unset, and their states).
    past_folds: Vec<(String, Vec<PointState>)>,
}

impl<'a, 'p> Study<'a, 'p> {
    fn new(
        design: &Design,
        scene: &'a Scene,
        progress: &'p mut dyn FnMut(&str),
    ) -> Result<Study<'a, 'p>, BranchError> {
        let shell0 = scene.shell_at(design.param_rest())?;
        let mut newton = NewtonSolver::new(&shell0, &scene.pins, design.solver().newton.clone())?;
        let contact = &design.solver().contact;
        if contact.enabled {
            newton.set_contact(Some(crate::solve::contact::ContactState::new(
                &shell0,
                contact.clone(),
            )));
        }
        Ok(Study {
            scene,
            newton,
            flat: shell0.flat_state(),
            eig: EigenSettings {
                nev: 1,
                guard: 5,
                tol: 1e-8,
                max_iterations: 300,
            },
            progress,
            name: design.param_name(),
            ends: Vec::new(),
            range: (f64::NEG_INFINITY, f64::INFINITY),
            grid_step: f64::INFINITY,
            past_folds: Vec::new(),
        })
    }

    /// Minimizer continuation of `x` (an equilibrium at `t0`) to `t1`.
    fn continue_primary(
        &mut self,
        design: &Design,
        t0: f64,
        t1: f64,
        x: &mut Vec<f64>,
    ) -> Result<
        crate::solve::continuation::ContinuationReport,
        crate::solve::continuation::ContinuationError,
    > {
        let scene = self.scene;
        let shell_at = |p: f64| {
            scene
                .shell_at(p)
                .expect("reference faces checked at set-up")
        };
        let flat_ref = self.flat.clone();
        let g_ref = move |s: &Shell, nw: &mut NewtonSolver| {
            nw.residual(s, &flat_ref).ok().filter(|g| *g > 0.0)
        };
        continue_to(
            &mut self.newton,
            &design.solver().continuation,
            design.param_name(),
            t0,
            t1,
            x,
            &shell_at,
            &g_ref,
            &mut |step| {
                (self.progress)(&format!(
                    "primary branch: {} = {:.4} ({} faces)",
                    self.name, step.param, step.faces
                ))
            },
        )
    }

    fn g_ref(&mut self, shell: &Shell) -> Option<f64> {
        self.newton
            .residual(shell, &self.flat)
            .ok()
            .filter(|g| *g > 0.0)
    }

    /// Classifies the equilibrium `x` at `param`.
    fn point(
        &mut self,
        branch: usize,
        param: f64,
        shell: &Shell,
        x: &[f64],
        energy: f64,
        negative: usize,
    ) -> BranchPoint {
        let deformed: Vec<[f64; 3]> = (0..self.scene.mesh.vertices.len())
            .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
            .collect();
        let m = shape_metrics(
            &deformed,
            &self.scene.mesh.vertices,
            self.scene.center_vertex,
            &self.scene.rim,
            self.scene.size_mm,
        );
        let mu = self
            .newton
            .lowest_eigenpairs(shell, x, &self.eig)
            .map(|p| p.values[0])
            .unwrap_or(f64::NAN);
        let self_intersections = kiri_mesh::self_intersections(
            &deformed,
            &self.scene.mesh.faces,
            &self.scene.mesh.vertices,
        )
        .intersecting_pairs;
        let point = BranchPoint {
            branch,
            param,
            energy,
            height_mm: m.as_ref().map(|m| m.height_mm).unwrap_or(f64::NAN),
            mode_k: m.map(|m| m.mode_k).unwrap_or(0),
            stable: negative == 0,
            min_eigenvalue: mu,
            self_intersections,
        };
        (self.progress)(&format!(
            "{} = {param:.4}: {}mode k = {}, {}{}",
            self.name,
            if branch == usize::MAX {
                String::new()
            } else {
                format!("branch {branch}, ")
            },
            point.mode_k,
            if point.stable { "stable" } else { "unstable" },
            if self_intersections > 0 {
                format!(", {self_intersections} intersecting triangle pairs")
            } else {
                String::new()
            }
        ));
        point
    }

    /// Follows the state `x` (an equilibrium of rim mode `mode` at grid point `i0`) along
    /// the grid in direction `dir` (±1) by minimization, classifying each point as branch
    /// `branch`, until the mode changes or a solve fails; where it stops inside the grid the
    /// end is located by bisection ([`Self::locate_end`]) and kept in `self.ends`.
    #[allow(clippy::too_many_arguments)]
    fn follow(
        &mut self,
        grid: &[f64],
        i0: usize,
        x: &[f64],
        mode: usize,
        mu0: f64,
        dir: i64,
        branch: usize,
    ) -> Result<Vec<PointState>, BranchError> {
        let mut out = Vec::new();
        let mut good = (grid[i0], x.to_vec(), mu0);
        let mut i = i0 as i64 + dir;
        while i >= 0 && (i as usize) < grid.len() {
            let lam = grid[i as usize];
            let mut y = good.1.clone();
            let reached = match self.minimize(lam, &mut y) {
                Some((e, neg)) => {
                    let shell = self.scene.shell_at(lam)?;
                    let p = self.point(branch, lam, &shell, &y, e, neg);
                    (p.mode_k == mode).then_some(p)
                }
                None => None,
            };
            let Some(p) = reached else {
                let (end, before, last) = self.locate_end(good, lam, mode, branch)?;
                if end.kind == "fold" {
                    self.around_fold(&end, before, &last)?;
                }
                (self.progress)(&format!(
                    "branch {}: mode k = {mode} ends between {} = {:.5} and {:.5} ({})",
                    if branch == usize::MAX {
                        "(new)".to_string()
                    } else {
                        branch.to_string()
                    },
                    self.name,
                    end.last,
                    end.beyond,
                    end.kind
                ));
                self.ends.push(end);
                break;
            };
            good = (lam, y.clone(), p.min_eigenvalue);
            out.push((p, y));
            i += dir;
        }
        Ok(out)
    }

    /// Bisects between `good` (parameter, equilibrium and lowest eigenvalue of the last grid
    /// point where the branch was reached) and `bad` (the next grid value, where it was not)
    /// to [`END_TOL`] (relative): a midpoint is on the branch when the minimizer started from the last
    /// state on it converges to a state of the same rim mode (as on the grid). Returns the
    /// end, the on-branch state before the last one and the last one (the secant into the
    /// end).
    fn locate_end(
        &mut self,
        good: (f64, Vec<f64>, f64),
        bad: f64,
        mode: usize,
        branch: usize,
    ) -> Result<LocatedEnd, BranchError> {
        let (mut lo, mut x_lo, grid_mu) = good;
        // The on-branch state before `x_lo` (the secant into the end).
        let mut before = (lo, x_lo.clone());
        let mut hi = bad;
        let mut beyond_state = String::new();
        let tol = END_TOL * lo.abs().max(hi.abs());
        while (hi - lo).abs() > tol {
            let mid = 0.5 * (lo + hi);
            let mut y = x_lo.clone();
            match self.minimize(mid, &mut y) {
                Some((_, neg)) => {
                    let k = self.mode_of(&y);
                    if k == mode {
                        before = (lo, std::mem::replace(&mut x_lo, y));
                        lo = mid;
                        continue;
                    }
                    beyond_state =
                        format!("mode k = {k}{}", if neg > 0 { ", unstable" } else { "" });
                }
                None => beyond_state = "no converged state".to_string(),
            }
            hi = mid;
        }
        if beyond_state.is_empty() {
            let mut y = x_lo.clone();
            beyond_state = match self.minimize(hi, &mut y) {
                Some((_, neg)) => format!(
                    "mode k = {}{}",
                    self.mode_of(&y),
                    if neg > 0 { ", unstable" } else { "" }
                ),
                None => "no converged state".to_string(),
            };
        }
        let shell = self.scene.shell_at(lo)?;
        let mu = self
            .newton
            .lowest_eigenpairs(&shell, &x_lo, &self.eig)
            .map(|p| p.values[0])
            .unwrap_or(f64::NAN);
        let kind = if mu < 0.25 * grid_mu {
            "fold"
        } else if beyond_state.starts_with("mode") {
            "mode change"
        } else {
            "solve failed"
        };
        let end = BranchEnd {
            branch,
            mode_k: mode,
            last: lo,
            beyond: hi,
            min_eigenvalue: mu,
            grid_min_eigenvalue: grid_mu,
            kind: kind.to_string(),
            beyond_state,
        };
        // The secant into the end: `before`, then the last state on the branch.
        Ok((end, before, x_lo))
    }

    /// Goes around the fold `end` by pseudo-arclength continuation (from the secant of
    /// `before` and the branch's last state), keeping the path's points while they stay in
    /// the load range, up to the first whose rim wave has fallen below [`FOLD_PATH_WAVE`] of
    /// R: the unstable part of a subcritical branch ends where it rejoins the symmetric
    /// branch it came from, its rim wave gone.
    fn around_fold(
        &mut self,
        end: &BranchEnd,
        before: (f64, Vec<f64>),
        last: &[f64],
    ) -> Result<(), BranchError> {
        if before.0 == end.last || self.newton.contact_state().is_some() {
            return Ok(());
        }
        let scene = self.scene;
        let shell_at = |t: f64| {
            scene
                .shell_at(t)
                .expect("reference faces checked at set-up")
        };
        let Some(g_ref) = self.g_ref(&shell_at(end.last)) else {
            return Ok(());
        };
        let settings = ArclengthSettings {
            rel_tol: self.newton.settings.rel_tol,
            ..Default::default()
        };
        let (lo, hi) = self.range;
        let mode = end.mode_k;
        // Path points inside the range, the one where the wave is gone included.
        let mut kept = 0;
        let path = {
            let mut stop = |p: &PathPoint| {
                let inside = p.param >= lo && p.param <= hi;
                let wave = wave_amplitude(scene, &p.x, mode);
                let same = wave >= FOLD_PATH_WAVE * scene.size_mm;
                if inside {
                    // The point where the wave is gone is kept too: the path's end, where
                    // it has rejoined the symmetric branch.
                    kept += 1;
                }
                if inside && same {
                    PathControl::Continue
                } else {
                    PathControl::Stop
                }
            };
            follow_path(
                &mut self.newton,
                &shell_at,
                (before.0, &before.1),
                (end.last, last),
                g_ref,
                &settings,
                &mut stop,
            )
        };
        let Ok(path) = path else {
            return Ok(());
        };
        let mut points = Vec::new();
        let mut turned = false;
        // Kept at load spacings of a tenth of the grid's at least (the path's own steps
        // start at the bisected end's scale), and its last point.
        let spacing = 0.1 * self.grid_step;
        let n_kept = kept;
        let mut last_kept = f64::NAN;
        for (i, p) in path.into_iter().take(n_kept).enumerate() {
            if (p.param - last_kept).abs() < spacing && i + 1 < n_kept {
                continue;
            }
            last_kept = p.param;
            let shell = scene.shell_at(p.param)?;
            let bp = self.point(usize::MAX, p.param, &shell, &p.x, p.energy, p.negative);
            turned |= p.negative > 0;
            points.push((bp, p.x));
        }
        if turned {
            let origin = format!(
                "pseudo-arclength around the fold at {} = {:.5} of the mode {mode} branch: its \
                 unstable part",
                self.name, end.last
            );
            self.past_folds.push((origin, points));
        }
        Ok(())
    }

    /// Rim mode of the state `x`.
    fn mode_of(&self, x: &[f64]) -> usize {
        mode_of_scene(self.scene, x)
    }

    /// Minimizes from `x` at `param` (with contact on, only from a start that does not pass
    /// through itself: a perturbed or extrapolated state can).
    fn minimize(&mut self, param: f64, x: &mut [f64]) -> Option<(f64, usize)> {
        let shell = self.scene.shell_at(param).ok()?;
        if !self.newton.admits_start(&shell, x) {
            return None;
        }
        let g = self.g_ref(&shell);
        let r = self.newton.solve(&shell, x, g).ok()?;
        Some((r.energy, r.inertia.negative))
    }
}

/// The shape metrics of the state `x` of `scene` (`None` when they cannot be measured).
fn metrics_of(scene: &Scene, x: &[f64]) -> Option<crate::analysis::ShapeMetrics> {
    let deformed: Vec<[f64; 3]> = (0..scene.mesh.vertices.len())
        .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
        .collect();
    shape_metrics(
        &deformed,
        &scene.mesh.vertices,
        scene.center_vertex,
        &scene.rim,
        scene.size_mm,
    )
    .ok()
}

/// Rim mode of the state `x` of `scene` (`usize::MAX` when it cannot be measured).
fn mode_of_scene(scene: &Scene, x: &[f64]) -> usize {
    metrics_of(scene, x).map_or(usize::MAX, |m| m.mode_k)
}

/// Amplitude (mm) of the rim wave of wavenumber `k` in the state `x` of `scene` (0 when
/// it cannot be measured).
fn wave_amplitude(scene: &Scene, x: &[f64], k: usize) -> f64 {
    metrics_of(scene, x)
        .filter(|m| k < m.rim_fourier.cos.len())
        .map_or(0.0, |m| m.rim_fourier.cos[k].hypot(m.rim_fourier.sin[k]))
}

/// `x` with the rim wave `δz = A R (r/R)^k cos kθ` added (A = `amplitude`).
pub fn perturb(scene: &Scene, x: &[f64], k: usize, amplitude: f64) -> Vec<f64> {
    let mut y = x.to_vec();
    let c = scene.mesh.vertices[scene.center_vertex];
    let r_max = scene.size_mm;
    for (v, p) in scene.mesh.vertices.iter().enumerate() {
        let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
        let r = (dx * dx + dy * dy).sqrt() / r_max;
        let th = dy.atan2(dx);
        y[3 * v + 2] += amplitude * r_max * r.powi(k as i32) * (k as f64 * th).cos();
    }
    y
}

/// Highest rim wavenumber a multi-start perturbation may have: the rim's Fourier analysis
/// measures modes up to this k.
pub const MAX_MODE: usize = 8;

impl BranchSettings {
    /// The settings of a study of `design` from `from` to `to` as `kiri-design branches`
    /// takes them (the perturbation amplitude at its default), checked: every value finite,
    /// valid loads for the design ([`Design::validate_loads`]) and a consistent grid
    /// ([`BranchSettings::validate`]). Errors name the options.
    pub fn for_design(
        design: &Design,
        from: f64,
        to: f64,
        intervals: usize,
        starts_at: &[f64],
        modes: &[usize],
    ) -> Result<BranchSettings, String> {
        for v in [from, to].iter().chain(starts_at) {
            if !v.is_finite() {
                return Err("parameter values must be finite".into());
            }
        }
        design.validate_loads("--from", &[from])?;
        design.validate_loads("--to", &[to])?;
        design.validate_loads("--at", starts_at)?;
        let settings = BranchSettings {
            from,
            to,
            intervals,
            starts_at: starts_at.to_vec(),
            modes: modes.to_vec(),
            ..Default::default()
        };
        settings
            .validate(design.param_rest())
            .map_err(|e| format!("invalid --from/--to/--intervals/--at/--modes: {e}"))?;
        Ok(settings)
    }

    /// The load grid: `intervals + 1` equally spaced values from `from` to `to`.
    pub fn grid(&self) -> Vec<f64> {
        let n = self.intervals;
        (0..=n)
            .map(|i| self.from + (self.to - self.from) * i as f64 / n as f64)
            .collect()
    }

    /// Checks the settings before any work, for a design whose stress-free load is `rest`:
    /// finite `from < to` with `from ≥ rest`, at least one interval, multi-start values on
    /// the grid, rim wavenumbers in 2..=[`MAX_MODE`], a perturbation amplitude in (0, 1).
    pub fn validate(&self, rest: f64) -> Result<(), BranchError> {
        let bad = |m: String| Err(BranchError::Settings(m));
        if !(self.from.is_finite() && self.to.is_finite() && self.to > self.from) {
            return bad(format!(
                "need finite from < to (got from {}, to {})",
                self.from, self.to
            ));
        }
        if self.from < rest {
            return bad(format!(
                "from must be ≥ the stress-free value {rest} (got {})",
                self.from
            ));
        }
        if self.intervals == 0 {
            return bad("need at least one interval".into());
        }
        let grid = self.grid();
        for &v in &self.starts_at {
            if grid_index(&grid, v).is_none() {
                return bad(format!(
                    "start value {v} is not a grid point (the grid is {})",
                    grid.iter()
                        .map(|g| format!("{g}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
        }
        if self.modes.is_empty() && !self.starts_at.is_empty() {
            return bad("multi-start values need at least one rim wavenumber".into());
        }
        for &k in &self.modes {
            if !(2..=MAX_MODE).contains(&k) {
                return bad(format!(
                    "rim wavenumber {k} out of range 2..={MAX_MODE} (k = 0 is the symmetric \
                     state, k = 1 a rigid tilt)"
                ));
            }
        }
        if !(self.amplitude.is_finite() && self.amplitude > 0.0 && self.amplitude < 1.0) {
            return bad(format!(
                "perturbation amplitude must lie in (0, 1) of R (got {})",
                self.amplitude
            ));
        }
        Ok(())
    }
}

/// Index of the grid point equal to `value` (to 1e-9 relative).
fn grid_index(grid: &[f64], value: f64) -> Option<usize> {
    grid.iter()
        .position(|&g| (g - value).abs() <= 1e-9 * value.abs().max(1.0))
}

/// Runs a branch study of `design` in its load parameter.
pub fn trace_branches(
    design: &Design,
    settings: &BranchSettings,
) -> Result<BranchReport, BranchError> {
    trace_branches_reporting(design, settings, &mut |_| {})
}

/// [`trace_branches`], calling `progress` with a one-line description after every point
/// classified and every sample of the critical-point search.
pub fn trace_branches_reporting(
    design: &Design,
    settings: &BranchSettings,
    progress: &mut dyn FnMut(&str),
) -> Result<BranchReport, BranchError> {
    let start = std::time::Instant::now();
    let rest = design.param_rest();
    settings.validate(rest)?;
    let mut sector = match settings.symmetric {
        SymmetricModel::Full => None,
        SymmetricModel::Sector => Some(sector_branch(design)?),
    };
    let scene = match &sector {
        Some(b) => b.scene.clone(),
        None => Scene::new(design)?,
    };
    let mut st = Study::new(design, &scene, progress)?;
    st.range = (settings.from, settings.to);
    st.grid_step = (settings.to - settings.from) / settings.intervals.max(1) as f64;
    let contact = design.solver().contact.enabled;
    let flat = st.flat.clone();
    let grid = settings.grid();
    let mut points = Vec::new();
    let mut origins = Vec::new();
    // One per branch, in the order of `origins`.
    let mut tracks: Vec<Track> = Vec::new();
    // 1. Primary branch: minimizer continuation across the grid.
    let mut primary_states: Vec<Option<Vec<f64>>> = vec![None; grid.len()];
    {
        let mut x = flat.clone();
        let mut t = rest;
        let mut primary_end = None;
        for (i, &lam) in grid.iter().enumerate() {
            if lam > t {
                if let Err(e) = st.continue_primary(design, t, lam, &mut x) {
                    if i == 0 {
                        return Err(BranchError::Primary(e.to_string()));
                    }
                    primary_end = Some(e.to_string());
                    break;
                }
                t = lam;
            }
            let shell = scene.shell_at(lam)?;
            let (energy, negative) = if contact {
                // The converged state again (no step): its energy with the barrier's, as
                // every other branch's points have it.
                st.minimize(lam, &mut x).unwrap_or((f64::NAN, 0))
            } else {
                match st.newton.inertia_at(&shell, &x) {
                    Ok(inertia) => (shell.energy(&x).unwrap_or(f64::NAN), inertia.negative),
                    Err(_) => (f64::NAN, 0),
                }
            };
            points.push(st.point(0, lam, &shell, &x, energy, negative));
            primary_states[i] = Some(x.clone());
        }
        tracks.push(Track::minimizer(
            grid.iter()
                .zip(&primary_states)
                .filter_map(|(&t, x)| x.clone().map(|x| (t, x)))
                .collect(),
        ));
        origins.push(match primary_end {
            None => "primary: minimizer continuation from the flat state".to_string(),
            Some(e) => format!("primary: minimizer continuation from the flat state, ended: {e}"),
        });
    }
    // 2. Symmetric branch past its bifurcation.
    let mut bifurcations = Vec::new();
    if let Some(sb) = sector.as_mut() {
        let found = symmetric_by_sector(design, settings, &grid, sb, &mut st)?;
        bifurcations.extend(found.bifurcation);
        for (origin, branch_points, ends, track) in found.branches {
            let branch = origins.len();
            // Ends the sector study located before the branch had its index.
            st.ends
                .extend(ends.into_iter().map(|e| BranchEnd { branch, ..e }));
            origins.push(origin);
            tracks.push(track);
            points.extend(
                branch_points
                    .into_iter()
                    .map(|p| BranchPoint { branch, ..p }),
            );
        }
    }
    // (With the sector model, step 2 is done above.)
    let crit = if sector.is_some() {
        None
    } else {
        find_critical_reporting(
            design,
            &CriticalSettings {
                max_param: settings.to,
                ..Default::default()
            },
            &mut *st.progress,
        )
        .ok()
    };
    if let Some(c) = crit {
        if c.critical > settings.from && c.critical < settings.to {
            bifurcations.push(Bifurcation {
                param: c.critical,
                mode_k: c.mode_k,
                precision: c.last_change,
            });
            // Branch switching: step off the symmetric state along the critical eigenvector
            // (both signs) just past the bifurcation and minimize.
            if let Some(i_s) = grid.iter().position(|&g| g > c.critical) {
                let lam = grid[i_s];
                let (_, x_c) = &c.last_state;
                let vmax = c
                    .free_dofs
                    .iter()
                    .zip(&c.critical_mode)
                    .filter(|(g, _)| *g % 3 == 2 && **g < 3 * scene.mesh.vertices.len())
                    .map(|(_, v)| v.abs())
                    .fold(0.0, f64::max)
                    .max(1e-300);
                for sign in [1.0, -1.0] {
                    let mut x = x_c.clone();
                    let eps = sign * settings.amplitude * scene.size_mm / vmax;
                    for (&g, v) in c.free_dofs.iter().zip(&c.critical_mode) {
                        x[g] += eps * v;
                    }
                    let Some((energy, negative)) = st.minimize(lam, &mut x) else {
                        continue;
                    };
                    let shell = scene.shell_at(lam)?;
                    let p0 = st.point(usize::MAX, lam, &shell, &x, energy, negative);
                    if p0.mode_k == 0 || negative > 0 {
                        continue;
                    }
                    let branch = origins.len();
                    origins.push(format!(
                        "branch switching at the bifurcation {:.6} along the critical eigenvector ({}), mode {}",
                        c.critical,
                        if sign > 0.0 { "+" } else { "−" },
                        p0.mode_k
                    ));
                    let mode = p0.mode_k;
                    let mu0 = p0.min_eigenvalue;
                    points.push(BranchPoint { branch, ..p0 });
                    let mut track = Track::minimizer(vec![(lam, x.clone())]);
                    // Up the grid, and down below the bifurcation (a subcritical branch
                    // persists there; a supercritical one falls back at once).
                    for dir in [1, -1] {
                        for (p, y) in st.follow(&grid, i_s, &x, mode, mu0, dir, branch)? {
                            track.states.push((p.param, y));
                            points.push(p);
                        }
                    }
                    tracks.push(track);
                    break;
                }
            }
            // Follow the symmetric branch beyond it with unshifted Newton, starting from the
            // primary state at the last grid point before the bifurcation.
            if let Some(i0) = grid.iter().rposition(|&g| g < c.critical) {
                if let Some(mut x) = primary_states[i0].clone() {
                    let x_ref = x.clone();
                    let mut modes = vec![c.critical_mode.clone()];
                    modes.extend(c.critical_partner.clone());
                    let branch = origins.len();
                    let mut prev: Option<(f64, Vec<f64>)> = None;
                    let mut t_prev = grid[i0];
                    let mut states = Vec::new();
                    'grid: for &lam in &grid[i0 + 1..] {
                        // Constrained continuation in SUBSTEPS sub-steps per grid interval.
                        let mut rep = None;
                        let t_start = t_prev;
                        for sub in 1..=SUBSTEPS {
                            let t_sub = t_start + (lam - t_start) * sub as f64 / SUBSTEPS as f64;
                            let shell = scene.shell_at(t_sub)?;
                            let mut trial = x.clone();
                            if let Some((tp, xp)) = &prev {
                                let r = (t_sub - t_prev) / (t_prev - tp);
                                for ((xi, &xc), &xo) in
                                    trial.iter_mut().zip(x.iter()).zip(xp.iter())
                                {
                                    *xi = xc + r * (xc - xo);
                                }
                            }
                            let g = st.g_ref(&shell);
                            let r = match st
                                .newton
                                .solve_constrained(&shell, &mut trial, &x_ref, &modes, g)
                            {
                                Ok(r) => r,
                                Err(e) => {
                                    if std::env::var_os("KIRI_DEBUG").is_some() {
                                        eprintln!("symmetric branch stops at {t_sub:.5}: {e}");
                                    }
                                    break 'grid;
                                }
                            };
                            rep = Some(r);
                            prev = Some((t_prev, std::mem::replace(&mut x, trial)));
                            t_prev = t_sub;
                        }
                        let Some(rep) = rep else { break };
                        let shell = scene.shell_at(lam)?;
                        let p = st.point(branch, lam, &shell, &x, rep.energy, rep.inertia.negative);
                        if p.mode_k != 0 {
                            break;
                        }
                        points.push(p);
                        states.push((lam, x.clone()));
                    }
                    if !states.is_empty() {
                        origins.push(
                            "symmetric branch past its bifurcation (Newton with the critical modes held)".to_string(),
                        );
                        tracks.push(Track {
                            resolve: Resolve::Constrained { x_ref, modes },
                            states,
                        });
                    }
                }
            }
        }
    }
    // 3. Multi-start at the requested parameter values; follow each new branch.
    let starts = if settings.starts_at.is_empty() {
        vec![settings.to]
    } else {
        settings.starts_at.clone()
    };
    for &lam0 in &starts {
        let Some(i0) = grid_index(&grid, lam0) else {
            return Err(BranchError::Settings(format!(
                "start value {lam0} is not a grid point"
            )));
        };
        let Some(base) = primary_states[i0].clone() else {
            continue;
        };
        for &k in &settings.modes {
            let mut x = perturb(&scene, &base, k, settings.amplitude);
            let Some((energy, negative)) = st.minimize(lam0, &mut x) else {
                continue;
            };
            let shell = scene.shell_at(lam0)?;
            let p0 = st.point(usize::MAX, lam0, &shell, &x, energy, negative);
            // New if no known point at this λ has the same mode and energy.
            let known = points.iter().any(|q| {
                (q.param - lam0).abs() < 1e-12
                    && q.mode_k == p0.mode_k
                    && (q.energy - energy).abs() <= 1e-6 * energy.abs()
            });
            if known || negative > 0 {
                continue;
            }
            let branch = origins.len();
            origins.push(format!(
                "multi-start at {lam0}: k = {k} rim wave, minimized (mode {})",
                p0.mode_k
            ));
            let mode = p0.mode_k;
            let mu0 = p0.min_eigenvalue;
            points.push(BranchPoint { branch, ..p0 });
            let mut track = Track::minimizer(vec![(lam0, x.clone())]);
            // Follow down and up the grid while the mode persists.
            for dir in [-1i64, 1] {
                for (p, y) in st.follow(&grid, i0, &x, mode, mu0, dir, branch)? {
                    track.states.push((p.param, y));
                    points.push(p);
                }
            }
            tracks.push(track);
        }
    }
    // 4. The unstable parts past folds, as branches of their own.
    for (origin, part) in std::mem::take(&mut st.past_folds) {
        let branch = origins.len();
        origins.push(origin);
        let mut track = Track {
            resolve: Resolve::Path,
            states: Vec::new(),
        };
        for (p, y) in part {
            track.states.push((p.param, y));
            points.push(BranchPoint { branch, ..p });
        }
        tracks.push(track);
    }
    points.sort_by(|a, b| a.branch.cmp(&b.branch).then(a.param.total_cmp(&b.param)));
    let mut crossings = energy_crossings(&points, origins.len());
    for c in crossings.iter_mut() {
        narrow_crossing(c, &points, &mut tracks, &mut st, sector.as_mut());
    }
    Ok(BranchReport {
        param: design.param_name(),
        points,
        origins,
        bifurcations,
        crossings,
        ends: std::mem::take(&mut st.ends),
        faces: scene.mesh.faces.len(),
        contact,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The sector model's follower of `design`'s n_c-fold symmetric branch (n_c ≥ 3).
fn sector_branch(design: &Design) -> Result<SectorBranch, BranchError> {
    let n =
        match design {
            Design::Bilayer(b) if b.pattern.n_c >= 3 => b.pattern.n_c,
            _ => return Err(BranchError::Settings(
                "the sector model follows the symmetric branch of a kirigami disc with n_c ≥ 3 \
                 cuts; use the full model"
                    .into(),
            )),
        };
    SectorBranch::new(design, n, 0.02).map_err(|e| BranchError::Sector(e.to_string()))
}

/// What the sector model finds: the symmetric branch's loss of stability in range and the
/// branches (origin, points with `branch` unset) to add to the study.
struct SectorFindings {
    bifurcation: Option<Bifurcation>,
    /// Per branch: origin, points, the ends its following located, its track.
    branches: Vec<(String, Vec<BranchPoint>, Vec<BranchEnd>, Track)>,
}

/// Step 2 with the sector model: locate the symmetric branch's first loss of stability
/// (Bloch-wave inertia, bisected to 1e-6), follow the branch over the whole grid (its
/// states replicated onto the disc, classified there), and switch branches at the first
/// grid point past the bifurcation by a rim wave of the unstable harmonic (both signs)
/// minimized on the disc, followed up and down the grid while its mode persists.
fn symmetric_by_sector(
    design: &Design,
    settings: &BranchSettings,
    grid: &[f64],
    sb: &mut SectorBranch,
    st: &mut Study,
) -> Result<SectorFindings, BranchError> {
    let n = sb.solver.map().sectors;
    let crit = sector_critical(
        design,
        n,
        &SectorCriticalSettings {
            step: 0.01,
            tol: 1e-6,
            max_param: settings.to,
        },
    )
    .ok()
    .filter(|c| c.critical > settings.from && c.critical < settings.to);
    let bifurcation = crit.as_ref().map(|c| Bifurcation {
        param: c.critical,
        mode_k: c.harmonic,
        precision: c.bracket,
    });
    let mut branches = Vec::new();
    let mut symmetric = Vec::new();
    let mut states = Vec::new();
    let mut ended = None;
    let rest = design.param_rest();
    for &lam in grid {
        if lam <= rest {
            // The stress-free flat state (the sector continuation starts past it).
            let x = st.flat.clone();
            let shell = st.scene.shell_at(lam)?;
            let negative = st.newton.inertia_at(&shell, &x).map_or(0, |i| i.negative);
            let energy = shell.energy(&x).unwrap_or(f64::NAN);
            symmetric.push(st.point(usize::MAX, lam, &shell, &x, energy, negative));
            continue;
        }
        let sample = match sb.sample_inertia(lam) {
            Ok(s) => s,
            Err(e) => {
                if std::env::var_os("KIRI_DEBUG").is_some() {
                    eprintln!("sector symmetric branch ends at {lam}: {e}");
                }
                ended = Some(format!("ended at {lam}: {e}"));
                break;
            }
        };
        let Some(y) = sb.states.iter().find(|(t, _)| *t == lam).map(|(_, y)| y) else {
            break;
        };
        let x = sb.solver.map().replicate(y);
        let shell = st.scene.shell_at(lam)?;
        let energy = shell.energy(&x).unwrap_or(sample.energy);
        let negative = sample.negative.iter().sum();
        symmetric.push(st.point(usize::MAX, lam, &shell, &x, energy, negative));
        states.push((lam, x));
    }
    if !symmetric.is_empty() {
        branches.push((
            format!(
                "symmetric branch: the sector model ({n} sectors, Bloch-wave stability){}",
                ended.map(|e| format!(", {e}")).unwrap_or_default()
            ),
            symmetric,
            Vec::new(),
            Track {
                resolve: Resolve::Sector,
                states: Vec::new(),
            },
        ));
    }
    // Branch switching past the bifurcation: the unstable harmonic's rim wave.
    // The first grid point past a bifurcation to a rim wave, and the symmetric state there.
    let start = crit.filter(|c| c.harmonic >= 2).and_then(|c| {
        let i_s = grid.iter().position(|&g| g > c.critical)?;
        let (_, x_s) = states.iter().find(|(t, _)| *t == grid[i_s])?;
        Some((c, i_s, x_s))
    });
    if let Some((c, i_s, x_s)) = start {
        for sign in [1.0, -1.0] {
            let mut x = perturb(st.scene, x_s, c.harmonic, sign * settings.amplitude);
            let lam = grid[i_s];
            let Some((energy, negative)) = st.minimize(lam, &mut x) else {
                continue;
            };
            let shell = st.scene.shell_at(lam)?;
            let p0 = st.point(usize::MAX, lam, &shell, &x, energy, negative);
            if p0.mode_k == 0 || negative > 0 {
                continue;
            }
            let origin = format!(
            "branch switching at the bifurcation {:.6} (sector model, harmonic {}) by a k = {} \
             rim wave ({}), mode {}",
            c.critical,
            c.harmonic,
            c.harmonic,
            if sign > 0.0 { "+" } else { "−" },
            p0.mode_k
        );
            let mode = p0.mode_k;
            let mu0 = p0.min_eigenvalue;
            let mut followed = vec![p0];
            let mut track = Track::minimizer(vec![(lam, x.clone())]);
            let ends_before = st.ends.len();
            for dir in [1, -1] {
                for (p, y) in st.follow(grid, i_s, &x, mode, mu0, dir, usize::MAX)? {
                    track.states.push((p.param, y));
                    followed.push(p);
                }
            }
            let ends = st.ends.split_off(ends_before);
            branches.push((origin, followed, ends, track));
            break;
        }
    }
    Ok(SectorFindings {
        bifurcation,
        branches,
    })
}

/// Narrows the crossing `c` (bracketed between two grid points) to [`END_TOL`] by solving
/// both branches again inside the bracket, when each keeps its rim mode over it (and, for
/// a branch a minimizer follows, its stability); leaves it at the grid bracket otherwise.
fn narrow_crossing(
    c: &mut Crossing,
    points: &[BranchPoint],
    tracks: &mut [Track],
    st: &mut Study,
    mut sector: Option<&mut SectorBranch>,
) {
    let [t0, t1] = c.bracket;
    let at = |b: usize, t: f64| {
        points
            .iter()
            .find(|p| p.branch == b && (p.param - t).abs() < 1e-12)
    };
    let mut ends = Vec::new();
    for b in c.branches {
        let (Some(p0), Some(p1)) = (at(b, t0), at(b, t1)) else {
            return;
        };
        if b >= tracks.len() || p0.mode_k != p1.mode_k {
            return;
        }
        // A minimizer cannot be held on a branch that changes stability (the held-mode
        // Newton and the sector model can).
        if p0.stable != p1.stable && matches!(tracks[b].resolve, Resolve::Minimizer) {
            return;
        }
        ends.push((p0.energy, p1.energy, p0.mode_k, p0.stable));
    }
    let bracket = Bracket {
        lo: t0,
        f_lo: ends[0].0 - ends[1].0,
        hi: t1,
        f_hi: ends[0].1 - ends[1].1,
    };
    let tol = END_TOL * t0.abs().max(t1.abs());
    let branches = c.branches;
    let name = st.name;
    let mut energy_difference = |t: f64| -> Option<f64> {
        let mut e = [0.0; 2];
        for (j, &b) in branches.iter().enumerate() {
            let (_, _, mode, stable) = ends[j];
            e[j] = resolve_at(&mut tracks[b], st, sector.as_deref_mut(), t, mode, stable)?;
        }
        (st.progress)(&format!(
            "energy crossing of branches {} and {}: {name} = {t:.6}, ΔE = {:.3e}",
            branches[0],
            branches[1],
            e[0] - e[1]
        ));
        Some(e[0] - e[1])
    };
    let (out, _, _) = narrow(bracket, tol, CROSSING_EVALUATIONS, &mut energy_difference);
    c.param = out.secant_root();
    c.bracket = [out.lo, out.hi];
    c.precision = out.width();
}

/// The energy of `track`'s branch solved again at `t` (from its nearest state; the sector
/// model for the symmetric branch), `None` unless it converges to rim mode `mode` with the
/// stability `stable` (the symmetric branch is held symmetric: its mode only). The new
/// state joins the track.
fn resolve_at(
    track: &mut Track,
    st: &mut Study,
    sector: Option<&mut SectorBranch>,
    t: f64,
    mode: usize,
    stable: bool,
) -> Option<f64> {
    let (energy, x) = match &track.resolve {
        Resolve::Minimizer => {
            let mut y = track.nearest(t)?.clone();
            let (e, negative) = st.minimize(t, &mut y)?;
            if (negative == 0) != stable {
                return None;
            }
            (e, y)
        }
        Resolve::Constrained { x_ref, modes } => {
            let mut y = track.nearest(t)?.clone();
            let shell = st.scene.shell_at(t).ok()?;
            let g = st.g_ref(&shell);
            let r = st
                .newton
                .solve_constrained(&shell, &mut y, x_ref, modes, g)
                .ok()?;
            (r.energy, y)
        }
        Resolve::Path => return None,
        Resolve::Sector => {
            let sb = sector?;
            sb.solve_at(t).ok()?;
            let y = sb.states.iter().find(|(s, _)| *s == t).map(|(_, y)| y)?;
            let x = sb.solver.map().replicate(y);
            (st.scene.shell_at(t).ok()?.energy(&x).ok()?, x)
        }
    };
    if st.mode_of(&x) != mode {
        return None;
    }
    track.states.push((t, x));
    Some(energy)
}

/// Parameter values where two branches of different modes have equal energy.
pub fn energy_crossings(points: &[BranchPoint], n_branches: usize) -> Vec<Crossing> {
    let mut out = Vec::new();
    let of = |b: usize| -> Vec<&BranchPoint> { points.iter().filter(|p| p.branch == b).collect() };
    for a in 0..n_branches {
        for b in a + 1..n_branches {
            let (pa, pb) = (of(a), of(b));
            // Common parameter values, in order.
            let common: Vec<(&BranchPoint, &BranchPoint)> = pa
                .iter()
                .filter_map(|p| {
                    pb.iter()
                        .find(|q| (q.param - p.param).abs() < 1e-12)
                        .map(|q| (*p, *q))
                })
                .filter(|(p, q)| p.mode_k != q.mode_k)
                .collect();
            for w in common.windows(2) {
                let (d0, d1) = (w[0].0.energy - w[0].1.energy, w[1].0.energy - w[1].1.energy);
                if d0 == 0.0 || d0.signum() != d1.signum() {
                    let (t0, t1) = (w[0].0.param, w[1].0.param);
                    let t = if d1 == d0 {
                        t0
                    } else {
                        t0 + (t1 - t0) * d0 / (d0 - d1)
                    };
                    out.push(Crossing {
                        param: t,
                        branches: [a, b],
                        modes: [w[1].0.mode_k, w[1].1.mode_k],
                        sign_above: if d1 > 0.0 { 1 } else { -1 },
                        bracket: [t0, t1],
                        precision: t1 - t0,
                    });
                }
            }
        }
    }
    out
}

/// The distinct stable equilibria found at one parameter value: the state continuation
/// from the flat disc reaches, and the minima reached from it after k-fold rim-wave
/// perturbations (k in `modes`, amplitude `amplitude`·R). Sorted by energy; `branch`
/// numbers them.
pub fn equilibria_at(
    design: &Design,
    param: f64,
    modes: &[usize],
    amplitude: f64,
) -> Result<Vec<BranchPoint>, BranchError> {
    equilibria_with_release(design, param, modes, amplitude).map(|(found, _)| found)
}

/// [`equilibria_at`], and the index of the state continuation from flat reaches (the one a
/// released composite takes) in the sorted list.
pub fn equilibria_with_release(
    design: &Design,
    param: f64,
    modes: &[usize],
    amplitude: f64,
) -> Result<(Vec<BranchPoint>, usize), BranchError> {
    let rest = design.param_rest();
    let scene = Scene::new(design)?;
    let mut quiet = |_: &str| {};
    let mut st = Study::new(design, &scene, &mut quiet)?;
    let flat = st.flat.clone();
    let mut x = flat.clone();
    let rep = st
        .continue_primary(design, rest, param, &mut x)
        .map_err(|e| BranchError::Primary(e.to_string()))?;
    let shell = scene.shell_at(param)?;
    let mut found = vec![st.point(
        0,
        param,
        &shell,
        &x,
        rep.last.energy,
        rep.last.inertia.negative,
    )];
    for &k in modes {
        let mut y = perturb(&scene, &x, k, amplitude);
        let Some((e, neg)) = st.minimize(param, &mut y) else {
            continue;
        };
        if neg > 0 {
            continue;
        }
        let p = st.point(0, param, &shell, &y, e, neg);
        if !found
            .iter()
            .any(|q| q.mode_k == p.mode_k && (q.energy - e).abs() <= 1e-6 * e.abs())
        {
            found.push(p);
        }
    }
    // The released state is tagged before sorting (branch 1, the rest 0), then renumbered.
    found[0].branch = 1;
    found.sort_by(|a, b| a.energy.total_cmp(&b.energy));
    let released = found.iter().position(|p| p.branch == 1).unwrap_or(0);
    for (i, p) in found.iter_mut().enumerate() {
        p.branch = i;
    }
    Ok((found, released))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(branch: usize, param: f64, energy: f64, mode_k: usize) -> BranchPoint {
        BranchPoint {
            branch,
            param,
            energy,
            height_mm: 0.0,
            mode_k,
            stable: true,
            min_eigenvalue: 1.0,
            self_intersections: 0,
        }
    }

    #[test]
    fn crossing_is_interpolated_between_grid_points() {
        // E0 = t, E1 = 2 − t: equal at t = 1.
        let pts = vec![
            pt(0, 0.5, 0.5, 0),
            pt(0, 1.5, 1.5, 0),
            pt(1, 0.5, 1.5, 2),
            pt(1, 1.5, 0.5, 2),
        ];
        let c = energy_crossings(&pts, 2);
        assert_eq!(c.len(), 1);
        assert!((c[0].param - 1.0).abs() < 1e-12);
        assert_eq!(c[0].sign_above, 1);
        assert_eq!((c[0].bracket, c[0].precision), ([0.5, 1.5], 1.0));
    }
}
