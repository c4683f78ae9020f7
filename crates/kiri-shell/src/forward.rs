//! The forward problem end to end: design → scene → continuation from the flat,
//! stress-free state to the design's load → equilibrium shape, stability and shape metrics.

use std::time::Instant;

use serde::Serialize;

use crate::analysis::{shape_metrics, ShapeMetrics};
use crate::design::{Design, PrestrainLaw};
use crate::scene::{Scene, SceneError};
use crate::solve::continuation::{
    continue_to, ContinuationError, ContinuationReport, ContinuationStep,
};
use crate::solve::linear::Inertia;
use crate::solve::newton::NewtonSolver;

/// The model that ran for a material law, stated in every summary.
pub fn model(law: crate::design::MaterialLaw) -> &'static str {
    match law {
        crate::design::MaterialLaw::Stvk => {
            "discrete Kirchhoff–Love shell: mid-edge (Morley-type) bending with edge director \
             angles, St Venant–Kirchhoff layers integrated exactly through the thickness"
        }
        crate::design::MaterialLaw::NeoHookean => {
            "discrete Kirchhoff–Love shell: mid-edge (Morley-type) bending with edge director \
             angles, compressible neo-Hookean layers (4-point Gauss quadrature through each)"
        }
    }
}

/// A converged forward simulation.
pub struct Simulation {
    /// Wall time of each phase outside the fine-mesh Newton solves (s).
    pub phases: PhaseTimings,
    /// The scene (mesh, layers, pins).
    pub scene: Scene,
    /// The shell at the design's parameter (whose equilibrium `x` is).
    pub shell: crate::energy::shell::Shell,
    /// Equilibrium DOFs (positions mm, director angles rad).
    pub x: Vec<f64>,
    /// Continuation history.
    pub continuation: ContinuationReport,
    /// Shape metrics of the equilibrium (discs only; `None` for a strip).
    pub metrics: Option<ShapeMetrics>,
    /// Inertia of the free-DOF Hessian at the equilibrium.
    pub inertia: Inertia,
    /// Wall time of the whole run (s).
    pub wall_s: f64,
    /// Number of free DOFs.
    pub free_dofs: usize,
    /// Coarse levels that supplied the initial guess (`None`: solved from flat on this mesh).
    pub sequencing: Option<SequencingReport>,
    /// Self-intersection check of the equilibrium ([`check_self_intersection`]).
    pub self_intersection: kiri_mesh::SelfIntersection,
    /// What the contact term did on this mesh (`None`: contact off).
    pub contact: Option<crate::solve::contact::ContactReport>,
    /// `Some(n)`: contact was off with `auto`, the first solve passed through itself at n
    /// triangle pairs, and this state was solved again from flat with the barrier on.
    pub contact_auto_after_pairs: Option<usize>,
}

/// Self-intersection check of the state `x` (vertex positions first, mm) of `scene`: the
/// triangle pairs that pass through each other and the clearance between parts far apart on
/// the sheet ([`kiri_mesh::self_intersections`] defines both). An intersecting state is not
/// a valid result (possible with contact off).
pub fn check_self_intersection(scene: &Scene, x: &[f64]) -> kiri_mesh::SelfIntersection {
    let positions: Vec<[f64; 3]> = (0..scene.mesh.vertices.len())
        .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
        .collect();
    kiri_mesh::self_intersections(&positions, &scene.mesh.faces, &scene.mesh.vertices)
}

/// Wall time of the phases of a forward solve outside its fine-mesh Newton solves (s): with
/// the continuation's Newton timings they account for the whole `wall_s`.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct PhaseTimings {
    /// Meshing, the shell at the target load, the solver's symbolic analysis.
    pub setup_s: f64,
    /// The coarse sequencing levels' own solves, failed ones included.
    pub coarse_levels_s: f64,
    /// Prolongation of a coarse state and director relaxation.
    pub prolongation_s: f64,
    /// Shape metrics and the self-intersection check.
    pub checks_s: f64,
    /// With contact `auto`: the contact-free run whose state passed through itself, before
    /// the solve with the barrier on.
    pub free_run_s: f64,
}

/// Where a forward solve's wall time went (s), in parts that add up to `wall_s` up to what
/// no timer covers: the fine-mesh Newton solves by phase (rejected ones included), the
/// continuation's work between them, and the phases outside them.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct RunTimings {
    /// Energy, gradient and Hessian assembly in every fine-mesh Newton solve.
    pub assembly_s: f64,
    /// Numeric LDLᵀ factorizations (inertia included, shifted retries too).
    pub factorization_s: f64,
    /// Triangular solves and PCG iterations.
    pub solve_s: f64,
    /// Energy evaluations in the line search.
    pub line_search_s: f64,
    /// The rest of the Newton solves: residual norms, bookkeeping, contact pairs.
    pub newton_other_s: f64,
    /// Continuation between solves: each step's shell, residual reference, predictor.
    pub continuation_s: f64,
    /// Meshing, the shell at the target load, symbolic analysis.
    pub setup_s: f64,
    /// The coarse sequencing levels' own solves.
    pub coarse_levels_s: f64,
    /// Prolongation from a coarse level and director relaxation.
    pub prolongation_s: f64,
    /// Shape metrics and the self-intersection check.
    pub checks_s: f64,
    /// The contact-free run before a contact re-solve (contact `auto`).
    pub free_run_s: f64,
    /// Sum of the parts above: `wall_s` less what no timer covers.
    pub accounted_s: f64,
    /// Of the Newton parts, the time in solves that failed (rejected continuation steps,
    /// retries, a fine solve from a prolonged state that did not converge).
    pub rejected_s: f64,
}

impl RunTimings {
    /// The timings of `sim`.
    pub fn of(sim: &Simulation) -> RunTimings {
        let n = &sim.continuation.timings;
        let p = &sim.phases;
        let mut t = RunTimings {
            assembly_s: n.assembly_s,
            factorization_s: n.factorization_s,
            solve_s: n.solve_s,
            line_search_s: n.line_search_s,
            newton_other_s: n.other_s,
            continuation_s: sim.continuation.steps_s,
            setup_s: p.setup_s,
            coarse_levels_s: p.coarse_levels_s,
            prolongation_s: p.prolongation_s,
            checks_s: p.checks_s,
            free_run_s: p.free_run_s,
            accounted_s: 0.0,
            rejected_s: sim.continuation.rejected_s,
        };
        t.accounted_s = n.total_s()
            + t.continuation_s
            + t.setup_s
            + t.coarse_levels_s
            + t.prolongation_s
            + t.checks_s
            + t.free_run_s;
        t
    }
}

/// How mesh sequencing went.
#[derive(Clone, Debug, Serialize)]
pub struct SequencingReport {
    /// Number of coarser meshes solved first.
    pub levels: usize,
    /// Newton iterations spent on them.
    pub coarse_newton_iterations: usize,
    /// Faces of the next-coarser mesh.
    pub coarse_faces: usize,
}

/// Solves the design on the mesh of edge `coarse_edge` (mm) to the coarse tolerance; `None`
/// if that fails, which `failed` then records, or if it already failed in this run
/// (`failed` is shared down the recursion, so no level solves a failed mesh again).
fn coarse_solve(
    design: &Design,
    coarse_edge: f64,
    progress: &mut dyn FnMut(&ContinuationStep),
    failed: &mut Vec<f64>,
) -> Option<Simulation> {
    if failed.iter().any(|&e| (e - coarse_edge).abs() <= 1e-9 * e) {
        return None;
    }
    let mut coarse = design.clone();
    coarse.mesh_mut().edge_mm = coarse_edge;
    let tol = &mut coarse.solver_mut().newton.rel_tol;
    *tol = tol.max(design.solver().sequencing.coarse_rel_tol);
    let sim = simulate_avoiding(&coarse, progress, failed).ok();
    if sim.is_none() {
        failed.push(coarse_edge);
    }
    sim
}

/// Edge lengths (mm) of the next-coarser level of a mesh of `faces` faces when sequencing is
/// on and the mesh is big enough for it to pay, in the order to try them (empty if it gets
/// none): the `wide_ratio` step when the coarser mesh keeps `min_coarse_faces` and resolves
/// the gaps, then the `ratio` step when that resolves them.
fn coarse_edges_mm(design: &Design, faces: usize) -> Vec<f64> {
    let seq = &design.solver().sequencing;
    if !seq.enabled || faces < seq.min_faces || !(seq.ratio > 1.0) {
        return Vec::new();
    }
    let resolves_gaps = |edge: f64| {
        design
            .narrowest_gap_mm()
            .is_none_or(|gap| edge <= seq.max_edge_per_gap * gap)
    };
    let edge = design.mesh().edge_mm;
    let wide = seq.wide_ratio;
    let keeps_faces = faces as f64 / (wide * wide) >= seq.min_coarse_faces as f64;
    let mut edges = Vec::with_capacity(2);
    if wide > seq.ratio && keeps_faces && resolves_gaps(edge * wide) {
        edges.push(edge * wide);
    }
    if resolves_gaps(edge * seq.ratio) {
        edges.push(edge * seq.ratio);
    }
    edges
}

/// Errors of a forward run.
#[derive(Debug, thiserror::Error)]
pub enum ForwardError {
    /// The scene could not be built.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// The solver failed to converge; says where.
    #[error("{0}")]
    Solve(#[from] ContinuationError),
    /// Linear algebra set-up failed.
    #[error("linear solver set-up: {0}")]
    Linear(#[from] crate::solve::linear::LinearError),
    /// Post-processing failed.
    #[error("shape analysis: {0}")]
    Analysis(#[from] crate::analysis::AnalysisError),
}

/// Runs the design to equilibrium. `progress` is called after each accepted continuation step.
///
/// With contact off and `solver.contact.auto` (the default), a state that passes through
/// itself is solved again from flat with the barrier on (contact costs 10–30× a free solve,
/// so it runs only where the sheet touches itself); the design echoed is the one given.
pub fn simulate(
    design: &Design,
    progress: &mut dyn FnMut(&ContinuationStep),
) -> Result<Simulation, ForwardError> {
    let free = simulate_avoiding(design, progress, &mut Vec::new())?;
    let contact = &design.solver().contact;
    let pairs = free.self_intersection.intersecting_pairs;
    if contact.enabled || !contact.auto || pairs == 0 {
        return Ok(free);
    }
    let mut with_contact = design.clone();
    with_contact.solver_mut().contact.enabled = true;
    let mut sim = simulate_avoiding(&with_contact, progress, &mut Vec::new())?;
    sim.contact_auto_after_pairs = Some(pairs);
    sim.scene.design = design.clone();
    sim.wall_s += free.wall_s;
    sim.phases.free_run_s = free.wall_s;
    Ok(sim)
}

/// [`simulate`], with the coarse edge lengths whose solves already failed in this run.
fn simulate_avoiding(
    design: &Design,
    progress: &mut dyn FnMut(&ContinuationStep),
    failed: &mut Vec<f64>,
) -> Result<Simulation, ForwardError> {
    let start = Instant::now();
    let debug = std::env::var_os("KIRI_DEBUG").is_some();
    let stamp = |what: &str| {
        if debug {
            eprintln!("[{:.3} s] {what}", start.elapsed().as_secs_f64());
        }
    };
    let scene = Scene::new(design)?;
    stamp("scene");
    let solver = design.solver().clone();
    let rest = design.param_rest();
    let target = design.param();
    // The shell at the target: the fine solve's, and the pattern's (topology only).
    let target_shell = scene.shell_at(target)?;
    let mut newton = NewtonSolver::new(&target_shell, &scene.pins, solver.newton.clone())?;
    if solver.contact.enabled {
        newton.set_contact(Some(crate::solve::contact::ContactState::new(
            &target_shell,
            solver.contact.clone(),
        )));
    }
    stamp("Newton set-up");
    let mut phases = PhaseTimings::default();
    let flat = target_shell.flat_state();
    let mut x = flat.clone();
    let shell_at = |t: f64| {
        scene
            .shell_at(t)
            .expect("reference faces were checked at set-up")
    };
    let flat_ref = flat.clone();
    let g_ref = move |shell: &crate::energy::shell::Shell, nw: &mut NewtonSolver| {
        nw.residual(shell, &flat_ref).ok().filter(|g| *g > 0.0)
    };
    // Mesh sequencing: start the fine solve from a coarse equilibrium, the levels in order
    // (the wide step, then the 2× one); the first whose solve converges and from whose
    // solution the fine solve converges is used.
    let mut sequencing = None;
    let mut continuation = None;
    let mut fine_rejected_s = 0.0;
    let spent0 = newton.spent();
    phases.setup_s = start.elapsed().as_secs_f64();
    for coarse_edge in coarse_edges_mm(design, scene.mesh.faces.len()) {
        let level_start = Instant::now();
        let coarse = coarse_solve(design, coarse_edge, progress, failed);
        phases.coarse_levels_s += level_start.elapsed().as_secs_f64();
        let Some(coarse) = coarse else {
            continue;
        };
        stamp("coarse level");
        let prolongation_start = Instant::now();
        let shell = &target_shell;
        let mut trial = crate::sequencing::prolong(
            &coarse.scene.mesh.vertices,
            &coarse.scene.mesh.faces,
            &coarse.x,
            &scene.mesh.vertices,
            scene.topology.edges.len(),
        );
        stamp("prolongation");
        if solver.sequencing.relax_directors {
            if design.material_law() != crate::design::MaterialLaw::Stvk {
                // Angles first under St Venant–Kirchhoff layers, where the energy is quadratic
                // in θ (one step is exact) and moderate for any interpolated state; measured on
                // the paper disc at λ = 1.25: neo-Hookean relaxation from there starts at
                // 1.4e4 instead of 1.7e7 kPa·mm³, and the fine solve takes 16 iterations, not 46.
                let stvk = scene.shell_with_law(target, crate::design::MaterialLaw::Stvk)?;
                let pre = crate::sequencing::relax_directors(&stvk, &mut trial);
                stamp(&format!(
                    "director relaxation (St Venant–Kirchhoff): {pre:?}"
                ));
            }
            let relaxed = crate::sequencing::relax_directors(shell, &mut trial);
            stamp(&format!("director relaxation: {relaxed:?}"));
        }
        if !newton.admits_start(shell, &trial) {
            phases.prolongation_s += prolongation_start.elapsed().as_secs_f64();
            stamp("prolonged state passes through itself: not a start with contact on");
            continue;
        }
        let reference = g_ref(shell, &mut newton);
        phases.prolongation_s += prolongation_start.elapsed().as_secs_f64();
        let solve_start = newton.spent().total_s();
        let outcome = newton.solve(shell, &mut trial, reference);
        if outcome.is_err() {
            fine_rejected_s += newton.spent().total_s() - solve_start;
        }
        if let Ok(report) = outcome {
            let step = ContinuationStep {
                param: target,
                iterations: report.iterations,
                energy: report.energy,
                negative_eigenvalues: report.inertia.negative,
                faces: shell.faces.len(),
            };
            progress(&step);
            x = trial;
            sequencing = Some(SequencingReport {
                levels: coarse.sequencing.as_ref().map_or(1, |s| s.levels + 1),
                coarse_newton_iterations: coarse.continuation.total_iterations
                    + coarse
                        .sequencing
                        .as_ref()
                        .map_or(0, |s| s.coarse_newton_iterations),
                coarse_faces: coarse.scene.mesh.faces.len(),
            });
            continuation = Some(ContinuationReport {
                steps: vec![step],
                rejected_steps: 0,
                jumps: 0,
                switches: 0,
                halved_at_crossings: 0,
                total_iterations: report.iterations,
                timings: newton.spent().since(&spent0),
                rejected_s: fine_rejected_s,
                steps_s: 0.0,
                last: report,
            });
            break;
        }
    }
    let mut continuation = match continuation {
        Some(c) => c,
        None => continue_to(
            &mut newton,
            &solver.continuation,
            design.param_name(),
            rest,
            target,
            &mut x,
            &shell_at,
            &g_ref,
            progress,
        )?,
    };
    stamp("solved");
    // Fine solves from prolonged states that failed before the continuation ran.
    continuation.timings = newton.spent().since(&spent0);
    continuation.rejected_s += fine_rejected_s;
    let checks_start = Instant::now();
    let inertia = continuation.last.inertia;
    let deformed: Vec<[f64; 3]> = (0..scene.mesh.vertices.len())
        .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
        .collect();
    let metrics = if scene.is_disc {
        Some(shape_metrics(
            &deformed,
            &scene.mesh.vertices,
            scene.center_vertex,
            &scene.rim,
            scene.size_mm,
        )?)
    } else {
        None
    };
    let self_intersection = check_self_intersection(&scene, &x);
    stamp("self-intersection check");
    phases.checks_s = checks_start.elapsed().as_secs_f64();
    Ok(Simulation {
        phases,
        self_intersection,
        contact: newton.contact_report().cloned(),
        contact_auto_after_pairs: None,
        shell: target_shell,
        sequencing,
        free_dofs: newton.n_free(),
        scene,
        x,
        continuation,
        metrics,
        inertia,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

impl Simulation {
    /// Deformed vertex positions in the solver's pin frame (mm).
    pub fn positions(&self) -> Vec<[f64; 3]> {
        (0..self.scene.mesh.vertices.len())
            .map(|v| [self.x[3 * v], self.x[3 * v + 1], self.x[3 * v + 2]])
            .collect()
    }

    /// The equilibrium in the canonical frame (centre of mass at the origin, rim plane
    /// horizontal, apex up, the reference +x direction along +x) with its rigid-motion-free
    /// displacement: what every written shape uses ([`crate::analysis::canonical_shape`]).
    pub fn canonical_shape(&self) -> Result<crate::analysis::CanonicalShape, ForwardError> {
        Ok(crate::analysis::canonical_shape(
            &self.positions(),
            &self.scene.mesh.vertices,
            &self.scene.mesh.faces,
            &self.scene.rim,
            self.scene.center_vertex,
        )?)
    }

    /// Per-vertex displacement from the flat reference in the solver's pin frame (mm),
    /// rigid motion included; see [`Simulation::canonical_shape`] for the written one.
    pub fn displacements(&self) -> Vec<[f64; 3]> {
        self.scene
            .mesh
            .vertices
            .iter()
            .enumerate()
            .map(|(v, p)| {
                [
                    self.x[3 * v] - p[0],
                    self.x[3 * v + 1] - p[1],
                    self.x[3 * v + 2],
                ]
            })
            .collect()
    }

    /// The machine-readable summary.
    pub fn summary(&self) -> Summary {
        let d = &self.scene.design;
        let (alpha, law) = match d {
            Design::Bilayer(b) => (b.pattern.alpha().unwrap_or(0.0), Some(b.prestrain_law)),
            Design::Uniform(_) => (0.0, None),
        };
        let last = &self.continuation.last;
        let max_bending_angle_rad = self.shell.max_bending_angle(&self.x);
        let least_layer_det_c = crate::analysis::compression::least_stretch_det(
            &self.scene,
            &self.shell,
            &self.x,
            self.scene.design.param(),
        );
        let diagnosis = crate::analysis::validity::diagnose(
            least_layer_det_c,
            max_bending_angle_rad,
            self.self_intersection.intersecting_pairs,
        );
        Summary {
            valid: diagnosis.is_none(),
            diagnosis,
            converged: true,
            model: model(self.scene.design.material_law()).to_string(),
            scene: match d {
                Design::Bilayer(_) => "bilayer",
                Design::Uniform(_) => "uniform",
            },
            param_name: d.param_name(),
            param: d.param(),
            prestrain_law: law,
            alpha,
            size_mm: self.scene.size_mm,
            edge_mm: d.mesh().edge_mm,
            energy: last.energy,
            height_mm: self.metrics.as_ref().map(|m| m.height_mm),
            height_over_size: self
                .metrics
                .as_ref()
                .map(|m| m.height_mm / self.scene.size_mm),
            newton_iterations: self.continuation.total_iterations,
            sequencing: self.sequencing.clone(),
            continuation_steps: self.continuation.steps.len(),
            rejected_steps: self.continuation.rejected_steps,
            snap_throughs: self.continuation.jumps,
            halved_at_crossings: self.continuation.halved_at_crossings,
            branch_switches: self.continuation.switches,
            residual: last.residual,
            residual_reference: last.residual_reference,
            dofs: self.scene.mesh.vertices.len() * 3 + self.scene.topology.edges.len(),
            free_dofs: self.free_dofs,
            vertices: self.scene.mesh.vertices.len(),
            faces: self.scene.mesh.faces.len(),
            wall_s: self.wall_s,
            timings: RunTimings::of(self),
            stable: self.inertia.negative == 0 && self.inertia.zero == 0,
            max_bending_angle_rad,
            least_layer_det_c,
            negative_eigenvalues: self.inertia.negative,
            rim_fourier: self.metrics.as_ref().map(|m| RimFourierSummary {
                cos: m.rim_fourier.cos.clone(),
                sin: m.rim_fourier.sin.clone(),
                amplitude: m.rim_fourier.amplitude.clone(),
            }),
            mode_k: self.metrics.as_ref().map(|m| m.mode_k),
            self_intersections: self.self_intersection.intersecting_pairs,
            min_clearance_mm: self.self_intersection.min_clearance_mm,
            contact: ContactSummary {
                enabled: self.contact.is_some(),
                auto_after_pairs: self.contact_auto_after_pairs,
                report: self.contact.clone(),
            },
            units: "lengths mm, energy kPa·mm³ (µJ), moduli kPa, angles rad, time s",
            design: self.scene.design.clone(),
        }
    }
}

/// `summary.json`'s contact section.
#[derive(Clone, Debug, Serialize)]
pub struct ContactSummary {
    /// Contact was on (design `solver.contact.enabled`, `simulate --contact`, or switched
    /// on by `auto`).
    pub enabled: bool,
    /// Switched on by `solver.contact.auto`: the intersecting triangle pairs of the solve
    /// without contact (`null` when contact was not switched on that way).
    pub auto_after_pairs: Option<usize>,
    /// What it did on the final mesh: active pairs and least clearance at the solution,
    /// d̂, κ, re-analyses, CCD cuts, time (`null` when off).
    #[serde(flatten)]
    pub report: Option<crate::solve::contact::ContactReport>,
}

/// Rim Fourier coefficients (mm) for k = 0..=8.
#[derive(Clone, Debug, Serialize)]
pub struct RimFourierSummary {
    /// Cosine coefficients (mm).
    pub cos: Vec<f64>,
    /// Sine coefficients (mm).
    pub sin: Vec<f64>,
    /// Amplitudes `hypot(cos, sin)` (mm).
    pub amplitude: Vec<f64>,
}

/// `summary.json` of `kiri-design simulate`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The solve converged to the tolerance.
    pub converged: bool,
    /// The equilibrium is a physical state: no inverted layer, no folded edge, no
    /// self-intersection ([`crate::analysis::validity`]). An invalid state is never a result.
    pub valid: bool,
    /// Why the state is not valid (`null` when it is).
    pub diagnosis: Option<String>,
    /// The model that ran.
    pub model: String,
    /// `"bilayer"` or `"uniform"`.
    pub scene: &'static str,
    /// `"lambda"` or `"kappa0"`.
    pub param_name: &'static str,
    /// Its value (λ, or κ0 in 1/mm).
    pub param: f64,
    /// Prestrain law (bilayer only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prestrain_law: Option<PrestrainLaw>,
    /// Removed area fraction α of the cut layer.
    pub alpha: f64,
    /// Disc radius or strip length (mm).
    pub size_mm: f64,
    /// Target mesh edge length (mm).
    pub edge_mm: f64,
    /// Elastic energy (kPa·mm³).
    pub energy: f64,
    /// Distance of the disc centre to the best-fit plane of the rim (mm; discs only).
    pub height_mm: Option<f64>,
    /// height_mm / R.
    pub height_over_size: Option<f64>,
    /// Newton iterations on this mesh (continuation steps included).
    pub newton_iterations: usize,
    /// Coarse-mesh levels solved first for the initial guess (`null`: none).
    pub sequencing: Option<SequencingReport>,
    /// Accepted continuation steps.
    pub continuation_steps: usize,
    /// Rejected (halved) continuation steps.
    pub rejected_steps: usize,
    /// Continuation steps that crossed a fold by a long minimization (snap-through).
    pub snap_throughs: usize,
    /// Continuation steps halved before any solve because their prediction had passed
    /// more than one loss of stability (several negative Hessian eigenvalues).
    pub halved_at_crossings: usize,
    /// Continuation steps started from the prediction moved along its critical
    /// eigenvector (one negative eigenvalue: a loss of stability just crossed).
    pub branch_switches: usize,
    /// Final free-DOF gradient norm.
    pub residual: f64,
    /// Reference gradient norm (flat state at the target load).
    pub residual_reference: f64,
    /// DOFs (3 per vertex + 1 per edge).
    pub dofs: usize,
    /// DOFs after removing the 6 rigid pins.
    pub free_dofs: usize,
    /// Mesh vertices.
    pub vertices: usize,
    /// Mesh faces.
    pub faces: usize,
    /// Wall time, meshing to metrics (s).
    pub wall_s: f64,
    /// Where `wall_s` went (s).
    pub timings: RunTimings,
    /// No negative (or zero) eigenvalue of the rigid-mode-free Hessian (LDLᵀ inertia).
    pub stable: bool,
    /// Largest |bending angle| between adjacent faces (rad): sharp creases show up here.
    pub max_bending_angle_rad: f64,
    /// Least `det C` of any layer relative to its rest state (squared area ratio) over faces
    /// and heights: below 1/3 St Venant–Kirchhoff layers are past their compressive peak,
    /// below 0.01 neo-Hookean ones are in the continued range (see
    /// [`crate::analysis::compression`]).
    pub least_layer_det_c: f64,
    /// Count of negative eigenvalues of the rigid-mode-free Hessian.
    pub negative_eigenvalues: usize,
    /// Rim offsets' Fourier coefficients (mm; discs only).
    pub rim_fourier: Option<RimFourierSummary>,
    /// Dominant rim mode k ≥ 2 when its amplitude exceeds 1% of R, else 0 (discs only).
    pub mode_k: Option<usize>,
    /// Triangle pairs (sharing no vertex) that pass through each other: a state with any is
    /// not physical (possible only with contact off). Definition in [`kiri_mesh::self_intersections`].
    pub self_intersections: usize,
    /// Least distance (mm) from a vertex to a triangle more than
    /// [`kiri_mesh::FAR_ON_SHEET_EDGES`] mean edge lengths from it on the flat sheet; 0 when
    /// the sheet intersects itself, `null` when no such pair exists.
    pub min_clearance_mm: Option<f64>,
    /// Self-contact: whether it was on, and what it did.
    pub contact: ContactSummary,
    /// Units of every field.
    pub units: &'static str,
    /// The design that ran, with every default and override applied (a design file
    /// `simulate --design` accepts as is).
    pub design: Design,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cut design is sequenced only while the coarser mesh's edge is at most
    /// `max_edge_per_gap` narrowest gap widths (here r̄·R·dθ = 0.4 · 6 · 0.4 = 0.96 mm and a
    /// 1 mm coarse edge), and the rule applies at every level of the recursion.
    #[test]
    fn coarse_levels_stop_where_the_gaps_are_unresolved() {
        let mut design: Design = serde_json::from_str(
            r#"{"kind":"bilayer","radius_mm":6,"layers":"paper-vhb","lambda":1.1,
                "pattern":{"n_c":4,"gap_rad":0.4,"inner_ratio":0.4},"mesh":{"edge_mm":0.5},
                "solver":{"sequencing":{"min_faces":0}}}"#,
        )
        .unwrap();
        assert!((design.narrowest_gap_mm().unwrap() - 0.96).abs() < 1e-12);
        let scene = Scene::new(&design).unwrap();
        design.solver_mut().sequencing.max_edge_per_gap = 1.0;
        assert!(coarse_edges_mm(&design, scene.mesh.faces.len()).is_empty());
        design.solver_mut().sequencing.max_edge_per_gap = 2.0;
        assert_eq!(coarse_edges_mm(&design, scene.mesh.faces.len()), vec![1.0]);
        let coarse =
            coarse_solve(&design, 1.0, &mut |_| {}, &mut Vec::new()).expect("1 mm ≤ 1.92 mm");
        assert!((coarse.scene.design.mesh().edge_mm - 1.0).abs() < 1e-12);
        // One level only: the next (2 mm) exceeds two gap widths.
        assert!(coarse.sequencing.is_none());
    }

    /// The wide (4×) step is tried first only where the coarser mesh keeps
    /// `min_coarse_faces` (faces / 16 ≥ 400) and resolves the gaps, then the 2× step where
    /// that resolves them; none below `min_faces`. Face counts are the benchmark meshes'
    /// (uniform disc at 0.62 / 0.87 / 1.75 mm, paper kirigami disc at 0.62 mm, gap
    /// 0.4·20·0.1 = 0.8 mm).
    #[test]
    fn coarse_edges_take_the_wide_step_where_it_keeps_enough_faces() {
        let uniform: Design = serde_json::from_str(
            r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
                "layer":{"thickness_mm":2.1,"youngs_kpa":300,"poisson":0.45},
                "kappa0_per_mm":0.025,"mesh":{"edge_mm":0.62}}"#,
        )
        .unwrap();
        let close = |a: Vec<f64>, b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
        };
        assert!(close(coarse_edges_mm(&uniform, 8035), &[2.48, 1.24]));
        assert!(close(coarse_edges_mm(&uniform, 6399), &[1.24]));
        assert!(close(coarse_edges_mm(&uniform, 4066), &[1.24]));
        assert!(coarse_edges_mm(&uniform, 1004).is_empty());
        let kirigami: Design = serde_json::from_str(
            r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.15,
                "pattern":{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4},"mesh":{"edge_mm":0.62}}"#,
        )
        .unwrap();
        // 2.48 mm > 2 · 0.8 mm: the 2× step (1.24 mm) only.
        assert!(close(coarse_edges_mm(&kirigami, 7858), &[1.24]));
    }
}
