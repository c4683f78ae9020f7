//! Newton's method for the shell equilibrium `∇E(x) = 0` on the free DOFs.
//!
//! Each iteration: assemble the gradient and the Hessian (sparse, pattern fixed; the Newton
//! system in the one-ring chart of [`crate::energy::lifted`], whose matrix has the Hessian's
//! inertia and a sixth of its factor), factorize with LDLᵀ reusing the symbolic analysis,
//! read the inertia; if it is not positive definite, shift the matrix (`+ μ diag(|M|)`, μ
//! grown until the Cholesky factorization succeeds) so the step is a descent direction;
//! backtracking (Armijo) line search on the energy, extended past an accepted full step
//! while the energy keeps falling (see [`NewtonSettings::max_extrapolation`]). Near the solution the
//! factorization is reused: the Newton system is solved by PCG (see [`super::pcg`]) with the
//! held factorization as preconditioner, which costs a few triangular solves instead of a new
//! factorization. Converged when `|g| ≤ rel_tol · g_ref` on the free DOFs; the inertia
//! reported is always from a factorization at the solution.

use std::time::Instant;

use super::contact::{ContactReport, ContactState};
use super::linear::{Inertia, LdltSolver, LinearError};
use super::pcg::{pcg, PcgOutcome};
use super::sparse_pattern::SparsePattern;
use crate::energy::lifted::{OneRingChart, OneRingState};
use crate::energy::shell::{Shell, ShellError, NO_DOF};

/// The tolerance never asks for less than this many machine epsilons times the summed
/// magnitude of the per-face gradient contributions (the round-off level of the gradient).
pub const ROUNDOFF_FACTOR: f64 = 1000.0;

/// Nor less than this many machine epsilons times the largest coordinate (mm) times the norm
/// of the Newton matrix's diagonal: the residual that rounding the positions alone leaves.
/// It matters only where the load vanishes (λ = 1, κ0 = 0), whose reference residual is
/// itself round-off.
pub const ABSOLUTE_FLOOR_FACTOR: f64 = 100.0;

/// Relative residual to which PCG solves an inexact Newton step (or the tenth of what the
/// tolerance needs, when that is looser): loose enough that PCG rarely gives up and falls
/// back to a factorization, tight enough to keep Newton's iteration count.
pub const PCG_FORCING: f64 = 1e-2;
/// A full Newton step must have reduced the residual by this factor for its factorization
/// to precondition the next step: full steps just short of the quadratic regime contract by
/// about a tenth, and their factorization is then already a good preconditioner.
pub const PCG_ENTRY: f64 = 0.2;
/// A PCG step must reduce the residual by at least this factor for the next step to reuse
/// the same preconditioner.
pub const PCG_CONTRACTION: f64 = 0.25;

/// The line search extends accepted full steps only once the residual is below this
/// fraction of the reference residual: in the tail, where Newton creeps along a quartic
/// valley. Early on, far from the solution, longer steps lead away from the nearby
/// equilibrium (measured: a prolonged coarse state of the buckled uniform disc no longer
/// converged, and a wide-gap kirigami disc lost its continuation path).
pub const EXTRAPOLATION_ENTRY: f64 = 1e-3;

/// A stalling solve (see [`NewtonSolver::stall_window`]) has lowered its energy by less
/// than this fraction over the window: it creeps along a flat valley (measured on cut
/// discs past their loss of symmetry: 1e-6 per iteration), where a long descent from a
/// poor start (the paper's disc from flat: 1e-3 per iteration) is still on its way.
pub const STALL_ENERGY: f64 = 1e-4;

/// Settings of the Newton solver (defaults in brackets).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NewtonSettings {
    /// Relative tolerance on the free-DOF gradient norm [1e-8].
    pub rel_tol: f64,
    /// Maximum Newton iterations per solve [60].
    pub max_iterations: usize,
    /// Maximum backtracking halvings per line search [40].
    pub max_backtracks: usize,
    /// Armijo sufficient-decrease constant [1e-4].
    pub armijo: f64,
    /// Remove the rigid-motion part of every step (see
    /// [`super::rigid::remove_rigid_component`]) [true]. Applies only when the pinned DOFs
    /// are the six rigid pins.
    pub rigid_free_steps: bool,
    /// Most PCG iterations of an inexact Newton step preconditioned by the last
    /// factorization (see [`NewtonSolver::solve`]); 0 refactorizes at every iteration [8].
    pub max_pcg_iterations: usize,
    /// Largest step-length multiple tried beyond a full step that the line search accepted
    /// (2, 3, 6, … while the energy keeps falling); 1 disables it [4]. Along the soft modes of
    /// a buckled or cut disc the energy is quartic, where Newton's step covers a third of the
    /// distance to the minimum (linear convergence at 2/3 per iteration); the longer step
    /// lets the energy decide.
    pub max_extrapolation: f64,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        NewtonSettings {
            rel_tol: 1e-8,
            max_iterations: 60,
            max_backtracks: 40,
            armijo: 1e-4,
            rigid_free_steps: true,
            max_pcg_iterations: 8,
            max_extrapolation: 4.0,
        }
    }
}

/// Wall-clock split of a solve (s).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct NewtonTimings {
    /// Energy, gradient and Hessian assembly.
    pub assembly_s: f64,
    /// Numeric factorizations (including shifted retries).
    pub factorization_s: f64,
    /// Triangular solves, including the PCG iterations (a solve and a product each).
    pub solve_s: f64,
    /// Energy evaluations in the line search.
    pub line_search_s: f64,
    /// The rest of the solves' wall time: residual norms, step bookkeeping, contact pairs.
    pub other_s: f64,
}

impl NewtonTimings {
    /// Adds another solve's timings.
    pub fn add(&mut self, o: &NewtonTimings) {
        self.assembly_s += o.assembly_s;
        self.factorization_s += o.factorization_s;
        self.solve_s += o.solve_s;
        self.line_search_s += o.line_search_s;
        self.other_s += o.other_s;
    }

    /// These timings less `earlier` (a snapshot of the same running total).
    pub fn since(&self, earlier: &NewtonTimings) -> NewtonTimings {
        NewtonTimings {
            assembly_s: self.assembly_s - earlier.assembly_s,
            factorization_s: self.factorization_s - earlier.factorization_s,
            solve_s: self.solve_s - earlier.solve_s,
            line_search_s: self.line_search_s - earlier.line_search_s,
            other_s: self.other_s - earlier.other_s,
        }
    }

    /// The sum of every part (s).
    pub fn total_s(&self) -> f64 {
        self.assembly_s + self.factorization_s + self.solve_s + self.line_search_s + self.other_s
    }

    /// Sets `other_s` so that the parts add up to `wall_s`.
    fn close(&mut self, wall_s: f64) {
        self.other_s = 0.0;
        self.other_s = (wall_s - self.total_s()).max(0.0);
    }
}

/// Result of a converged solve.
#[derive(Clone, Debug, serde::Serialize)]
pub struct NewtonReport {
    /// Newton iterations taken.
    pub iterations: usize,
    /// Factorizations performed (shifted retries included; the final, certifying one too).
    pub factorizations: usize,
    /// Iterations whose step came from PCG on a held factorization (no new factorization).
    pub pcg_steps: usize,
    /// Final free-DOF gradient norm.
    pub residual: f64,
    /// Reference gradient norm the tolerance is relative to.
    pub residual_reference: f64,
    /// Energy at the solution (kPa·mm³).
    pub energy: f64,
    /// Inertia of the unshifted free-DOF Hessian at the solution.
    pub inertia: Inertia,
    /// Timings.
    pub timings: NewtonTimings,
}

/// Why a solve failed; every variant says where.
#[derive(Clone, Debug, thiserror::Error)]
pub enum NewtonError {
    /// Iteration limit reached.
    #[error("Newton did not converge in {iterations} iterations: residual {residual:.3e} > target {target:.3e}")]
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// Residual reached.
        residual: f64,
        /// Residual required.
        target: f64,
    },
    /// The residual stagnated (see [`NewtonSolver::stall_window`]).
    #[error("Newton stalled at iteration {iterations}: in {window} iterations neither had its best residual {residual:.3e} fallen tenfold nor its energy by 1e-4 of itself (target residual {target:.3e})")]
    Stalled {
        /// Iterations taken.
        iterations: usize,
        /// Best residual reached.
        residual: f64,
        /// Residual required.
        target: f64,
        /// The stall window.
        window: usize,
    },
    /// The line search could not decrease the energy.
    #[error("line search failed at Newton iteration {iteration} (residual {residual:.3e})")]
    LineSearch {
        /// Iteration of the failure.
        iteration: usize,
        /// Residual at that point.
        residual: f64,
    },
    /// The state degenerated.
    #[error("shell energy: {0}")]
    Shell(#[from] ShellError),
    /// Linear algebra failure.
    #[error("linear solver: {0}")]
    Linear(#[from] LinearError),
    /// A non-finite residual.
    #[error("non-finite gradient at Newton iteration {iteration}")]
    NonFinite {
        /// Iteration of the failure.
        iteration: usize,
    },
    /// With contact on, a state has a pair at or below zero clearance (it passes through
    /// the sheet or into its thickness): only the initial guess can, CCD keeps the steps
    /// out.
    #[error("contact: a pair of the state at Newton iteration {iteration} is at clearance {clearance:.3e} mm ≤ 0 (the initial guess passes through the sheet or into its thickness)")]
    Penetration {
        /// Iteration of the failure.
        iteration: usize,
        /// The least clearance (mm).
        clearance: f64,
    },
}

/// A sparse symmetric matrix on the free DOFs with its reusable factorization.
struct LinearSystem {
    /// Lower-triangular pattern.
    pattern: SparsePattern,
    ldlt: LdltSolver,
    values: Vec<f64>,
}

impl LinearSystem {
    fn new(pattern: SparsePattern) -> Result<LinearSystem, LinearError> {
        let ldlt = LdltSolver::new(&pattern)?;
        let values = vec![0.0; pattern.nnz()];
        Ok(LinearSystem {
            pattern,
            ldlt,
            values,
        })
    }
}

/// The one-ring chart of the Newton system (see [`crate::energy::lifted`]): the chart, its
/// derivatives at the last assembly, and full-length buffers for the maps between charts.
struct OneRing {
    chart: OneRingChart,
    state: OneRingState,
    abs: Vec<f64>,
    full: Vec<f64>,
    mapped: Vec<f64>,
}

/// Newton solver bound to one mesh: the free-DOF map, sparsity pattern and symbolic
/// factorization are built once and reused for every solve on that mesh.
///
/// The Newton steps are solved in the one-ring chart ([`crate::energy::lifted`]): the
/// matrix factorized is `M = Ĥ + D`, with the inertia of the Hessian and a sixth of its
/// factor, and the step is mapped back, `p = J p̂` — the same step as `H p = −g`. The
/// Hessian in the state's own chart is assembled only for what needs it as such
/// ([`Self::hessian_values`], [`Self::lowest_eigenpairs`], [`Self::solve_constrained`]),
/// its pattern and symbolic analysis built on first use.
pub struct NewtonSolver {
    /// Settings.
    pub settings: NewtonSettings,
    /// Global DOF → free index (`NO_DOF` if pinned).
    pub free: Vec<usize>,
    /// Free index → global DOF.
    pub free_dofs: Vec<usize>,
    /// The matrix of the Newton steps: `M` of the one-ring chart.
    system: LinearSystem,
    /// The one-ring chart with its per-state buffers.
    one_ring: OneRing,
    /// The free-DOF Hessian in the state's chart, built on first use (`None` until then).
    hessian: Option<LinearSystem>,
    grad: Vec<f64>,
    grad_abs: Vec<f64>,
    last_shift: f64,
    /// Full-DOF step buffer (pinned DOFs included once the rigid part is removed).
    full_step: Vec<f64>,
    /// Whether this iteration's line search may extend a full step (see
    /// [`EXTRAPOLATION_ENTRY`]).
    extrapolate_now: bool,
    /// The rigid pins and their DOFs when steps are made rigid-free (six rigid pins and
    /// the setting on), else `None`.
    regauge: Option<(super::rigid::PinSet, [usize; 6])>,
    /// `KIRI_DEBUG` is set: print per-iteration diagnostics to stderr.
    debug: bool,
    /// The self-contact term (`None`: contact off).
    contact: Option<ContactState>,
    /// Bumped whenever the Newton matrix's pattern is rebuilt (the held factorization is
    /// then gone).
    pattern_generation: usize,
    /// Iteration counter of the running solve (for error messages from the assembly).
    current_iteration: usize,
    /// Wall time of every solve so far, converged or not (s).
    spent: NewtonTimings,
    /// A solve gives up ([`NewtonError::Stalled`]) once this many iterations in a
    /// row have neither brought the residual below a tenth of its best before them nor
    /// lowered the energy by [`STALL_ENERGY`] of itself; 0 never.
    /// Set by callers that have a cheaper way on than a stagnating solve (continuation
    /// shortens the step).
    pub stall_window: usize,
}

impl NewtonSolver {
    /// Prepares the solver for `shell` with the given pinned global DOFs.
    pub fn new(
        shell: &Shell,
        pinned: &[usize],
        settings: NewtonSettings,
    ) -> Result<Self, LinearError> {
        let n = shell.n_dofs();
        let mut is_pinned = vec![false; n];
        for &g in pinned {
            if g < n {
                is_pinned[g] = true;
            }
        }
        let mut free = vec![0usize; n];
        let mut free_dofs = Vec::with_capacity(n);
        for g in 0..n {
            if is_pinned[g] {
                free[g] = NO_DOF;
            } else {
                free[g] = free_dofs.len();
                free_dofs.push(g);
            }
        }
        let settings_regauge = settings.rigid_free_steps;
        let t_pattern = Instant::now();
        let chart = OneRingChart::new(shell);
        let pattern = SparsePattern::one_ring(shell, &chart.stencils, &free, free_dofs.len());
        let one_ring = OneRing {
            chart,
            state: OneRingState::default(),
            abs: vec![0.0; n],
            full: vec![0.0; n],
            mapped: vec![0.0; n],
        };
        let pattern_s = t_pattern.elapsed().as_secs_f64();
        let system = LinearSystem::new(pattern)?;
        let debug = std::env::var_os("KIRI_DEBUG").is_some();
        if debug {
            eprintln!(
                "pattern {pattern_s:.3} s, symbolic analysis {:.3} s",
                t_pattern.elapsed().as_secs_f64() - pattern_s
            );
        }
        Ok(NewtonSolver {
            settings,
            free,
            free_dofs,
            system,
            one_ring,
            hessian: None,
            grad: vec![0.0; n],
            grad_abs: vec![0.0; n],
            last_shift: 0.0,
            full_step: vec![0.0; n],
            extrapolate_now: false,
            debug,
            contact: None,
            pattern_generation: 0,
            current_iteration: 0,
            spent: NewtonTimings::default(),
            stall_window: 0,
            regauge: super::rigid::PinSet::from_pins(pinned)
                .filter(|_| settings_regauge)
                .map(|p| {
                    (
                        p,
                        [
                            pinned[0], pinned[1], pinned[2], pinned[3], pinned[4], pinned[5],
                        ],
                    )
                }),
        })
    }

    /// Whether `KIRI_DEBUG` asked for per-iteration diagnostics on stderr.
    pub fn debug(&self) -> bool {
        self.debug
    }

    /// Number of free DOFs.
    pub fn n_free(&self) -> usize {
        self.free_dofs.len()
    }

    /// Free-DOF gradient norm at `x`.
    pub fn residual(&mut self, shell: &Shell, x: &[f64]) -> Result<f64, ShellError> {
        shell.evaluate(x, &mut self.grad, None)?;
        Ok(self.free_norm())
    }

    fn free_norm(&self) -> f64 {
        self.free_dofs
            .iter()
            .map(|&g| self.grad[g] * self.grad[g])
            .sum::<f64>()
            .sqrt()
    }

    /// The pattern of the free-DOF Hessian in the state's chart (built on first use).
    pub fn hessian_pattern(&mut self, shell: &Shell) -> Result<&SparsePattern, LinearError> {
        Ok(&self.hessian_system(shell)?.pattern)
    }

    /// The pattern of the matrix the Newton steps factorize (the one-ring chart's `M`).
    pub fn newton_pattern(&self) -> &SparsePattern {
        &self.system.pattern
    }

    /// The system holding the Hessian in the state's chart, built on first use.
    fn hessian_system(&mut self, shell: &Shell) -> Result<&mut LinearSystem, LinearError> {
        if self.hessian.is_none() {
            let quads = self
                .contact
                .as_ref()
                .map_or(&[][..], |c| &c.hessian_quads[..]);
            let pattern =
                SparsePattern::with_contacts(shell, &self.free, self.free_dofs.len(), quads);
            self.hessian = Some(LinearSystem::new(pattern)?);
        }
        Ok(self.hessian.as_mut().expect("just built"))
    }

    /// Installs (or, with `None`, removes) the self-contact term: from then on every
    /// assembly adds the barrier, every line search is capped by CCD.
    pub fn set_contact(&mut self, contact: Option<ContactState>) {
        self.contact = contact;
    }

    /// The contact term (`None`: contact off), e.g. to install it again in a solver that
    /// works on the same state later.
    pub fn contact_state(&self) -> Option<&ContactState> {
        self.contact.as_ref()
    }

    /// What the contact term did (`None`: contact off).
    pub fn contact_report(&self) -> Option<&ContactReport> {
        self.contact.as_ref().map(|c| &c.report)
    }

    /// Whether a solve may start from `x`: always with contact off; with contact on only
    /// if no two triangles of `x` pass through each other (the exact check of
    /// [`kiri_mesh::self_intersections`]). CCD keeps every step of a solve from crossing,
    /// but an initial guess made by a jump (a secant predictor, a prolonged coarse
    /// solution) must be checked as a whole.
    pub fn admits_start(&self, shell: &Shell, x: &[f64]) -> bool {
        if self.contact.is_none() {
            return true;
        }
        let positions: Vec<[f64; 3]> = (0..shell.n_vertices())
            .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
            .collect();
        kiri_mesh::self_intersections(&positions, &shell.faces, &shell.reference).is_clean()
    }

    /// Assembles the energy, the gradient and the Hessian in the state's own chart (into
    /// [`Self::hessian_system`]), the contact term's exact (unprojected) Hessian included.
    fn assemble(&mut self, shell: &Shell, x: &[f64]) -> Result<f64, NewtonError> {
        loop {
            self.hessian_system(shell)?;
            // Disjoint from `grad`: the field itself, not through `&mut self`.
            let sys = self.hessian.as_mut().expect("just built");
            sys.values.iter_mut().for_each(|v| *v = 0.0);
            let pattern = &sys.pattern;
            let values = &mut sys.values;
            let mut sink = |f: usize, h: &crate::energy::midedge_face::LocalHess| {
                pattern.scatter_face(f, h.as_slice(), values);
            };
            let energy = shell.evaluate_with_magnitude(
                x,
                &mut self.grad,
                Some(&mut self.grad_abs),
                Some(&mut sink),
            )?;
            let Some(contact) = self.contact.as_mut() else {
                return Ok(energy);
            };
            match add_contact(
                contact,
                x,
                false,
                false,
                &self.free,
                3 * shell.n_vertices(),
                sys,
                &mut self.grad,
                &mut self.grad_abs,
                self.current_iteration,
            )? {
                Ok(e) => return Ok(energy + e),
                Err(missing) => {
                    contact.hessian_quads.extend(missing);
                    let pattern = SparsePattern::with_contacts(
                        shell,
                        &self.free,
                        self.free_dofs.len(),
                        &contact.hessian_quads,
                    );
                    self.hessian = Some(LinearSystem::new(pattern)?);
                    contact.report.reanalyses += 1;
                }
            }
        }
    }

    /// Assembles the energy, the gradient (state's chart, into `grad`) and the Newton
    /// system's matrix: `M = Ĥ + D` of the one-ring chart, with `g = Jᵀĝ`, plus the contact
    /// term (its pair Hessians projected to PSD when `project`; κ's growth rule applied
    /// when `adapt`). The contact term depends on positions only, which both charts share,
    /// so it adds to `ĝ` and `M` as it is.
    fn assemble_newton(
        &mut self,
        shell: &Shell,
        x: &[f64],
        project: bool,
        adapt: bool,
    ) -> Result<f64, NewtonError> {
        loop {
            let or = &mut self.one_ring;
            let sys = &mut self.system;
            sys.values.iter_mut().for_each(|v| *v = 0.0);
            let (pattern, values) = (&sys.pattern, &mut sys.values);
            let mut sink = |f: usize, h: &crate::energy::midedge_face::LiftedHess| {
                pattern.scatter_face(f, h.as_slice(), values);
            };
            let mut energy = or
                .chart
                .evaluate(shell, x, &mut or.state, &mut or.abs, &mut sink)?;
            if let Some(contact) = self.contact.as_mut() {
                match add_contact(
                    contact,
                    x,
                    project,
                    adapt,
                    &self.free,
                    3 * shell.n_vertices(),
                    sys,
                    &mut or.state.grad,
                    &mut or.abs,
                    self.current_iteration,
                )? {
                    Ok(e) => energy += e,
                    Err(missing) => {
                        contact.newton_quads.extend(missing);
                        let pattern = SparsePattern::one_ring_with_contacts(
                            shell,
                            &or.chart.stencils,
                            &self.free,
                            self.free_dofs.len(),
                            &contact.newton_quads,
                        );
                        self.system = LinearSystem::new(pattern)?;
                        contact.report.reanalyses += 1;
                        self.pattern_generation += 1;
                        continue;
                    }
                }
            }
            or.chart
                .apply_jt(&or.state, &or.state.grad, &mut self.grad, false);
            or.chart
                .apply_jt(&or.state, &or.abs, &mut self.grad_abs, true);
            return Ok(energy);
        }
    }

    /// The right-hand side of the Newton system on the free DOFs: `−ĝ` in the one-ring
    /// chart.
    fn newton_rhs(&self, out: &mut [f64]) {
        let g = &self.one_ring.state.grad;
        for (o, &d) in out.iter_mut().zip(&self.free_dofs) {
            *o = -g[d];
        }
    }

    /// Maps a free-DOF vector between the charts in place, `v ← J v` (J = J⁻¹: a step
    /// `p̂` of the Newton system becomes the state's step).
    fn map_step(&mut self, v: &mut [f64]) {
        self.map_free(v, false);
    }

    /// `v ← Jᵀ v` on free DOFs.
    fn map_rhs(&mut self, v: &mut [f64]) {
        self.map_free(v, true);
    }

    /// `v ← J v` or `v ← Jᵀ v` on free DOFs (pinned DOFs held at zero).
    fn map_free(&mut self, v: &mut [f64], transpose: bool) {
        let or = &mut self.one_ring;
        or.full.iter_mut().for_each(|x| *x = 0.0);
        for (&d, &vi) in self.free_dofs.iter().zip(v.iter()) {
            or.full[d] = vi;
        }
        if transpose {
            or.chart
                .apply_jt(&or.state, &or.full, &mut or.mapped, false);
        } else {
            or.chart.apply_j(&or.state, &or.full, &mut or.mapped);
        }
        for (vi, &d) in v.iter_mut().zip(&self.free_dofs) {
            *vi = or.mapped[d];
        }
    }

    /// Round-off floor of the free-DOF gradient norm: `ROUNDOFF · |Σ_faces |g_f||`.
    fn residual_floor(&self) -> f64 {
        ROUNDOFF_FACTOR
            * f64::EPSILON
            * self
                .free_dofs
                .iter()
                .map(|&g| self.grad_abs[g] * self.grad_abs[g])
                .sum::<f64>()
                .sqrt()
    }

    /// Absolute floor of the free-DOF gradient norm (see [`ABSOLUTE_FLOOR_FACTOR`]), from the
    /// assembled Newton matrix and the state `x`.
    fn absolute_floor(&self, shell: &Shell, x: &[f64]) -> f64 {
        let n3 = 3 * shell.n_vertices();
        let size = x[..n3.min(x.len())]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let diag: f64 = self
            .system
            .pattern
            .diag_pos
            .iter()
            .map(|&p| self.system.values[p] * self.system.values[p])
            .sum::<f64>()
            .sqrt();
        ABSOLUTE_FLOOR_FACTOR * f64::EPSILON * size * diag
    }

    /// Inertia of the assembled Newton matrix (that of the Hessian: see the type's docs): a
    /// successful Cholesky proves it positive definite; otherwise the LDLᵀ pivots are
    /// counted (an exact zero pivot counts as one zero eigenvalue).
    fn inertia_of_current(&mut self) -> Result<Inertia, LinearError> {
        let n = self.n_free();
        let sys = &mut self.system;
        if sys.ldlt.try_llt_relative(&sys.values, 0.0, 0.0)? {
            return Ok(Inertia {
                negative: 0,
                zero: 0,
                positive: n,
            });
        }
        match sys.ldlt.factorize(&sys.values, 0.0) {
            Ok(i) => Ok(i),
            Err(LinearError::ZeroPivot { .. }) => Ok(Inertia {
                negative: 0,
                zero: 1,
                positive: n - 1,
            }),
            Err(e) => Err(e),
        }
    }

    /// The lowest eigenpairs of the free-DOF Hessian at `x` (shift-invert subspace
    /// iteration on this solver's factorization; see [`super::eigen`]).
    pub fn lowest_eigenpairs(
        &mut self,
        shell: &Shell,
        x: &[f64],
        settings: &super::eigen::EigenSettings,
    ) -> Result<super::eigen::EigenPairs, NewtonError> {
        self.assemble(shell, x)?;
        let sys = self.hessian_system(shell)?;
        Ok(super::eigen::lowest_eigenpairs(
            &sys.pattern,
            &sys.values,
            &mut sys.ldlt,
            settings,
        )?)
    }

    /// The assembled free-DOF Hessian values at `x` in the state's chart (lower triangle,
    /// [`Self::hessian_pattern`] order).
    pub fn hessian_values(&mut self, shell: &Shell, x: &[f64]) -> Result<&[f64], NewtonError> {
        self.assemble(shell, x)?;
        Ok(&self.hessian_system(shell)?.values)
    }

    /// The assembled Newton matrix at `x` (lower triangle, [`Self::newton_pattern`] order):
    /// `M` of the one-ring chart.
    pub fn newton_values(&mut self, shell: &Shell, x: &[f64]) -> Result<&[f64], NewtonError> {
        self.assemble_newton(shell, x, true, false)?;
        Ok(&self.system.values)
    }

    /// Solves `H v = rhs` (free DOFs) with the factorization currently held: after a
    /// converged [`Self::solve`] or [`Self::inertia_at`], that of the unshifted Hessian at the
    /// solution (as `v = J M⁻¹ Jᵀ rhs` in the one-ring chart). Used by adjoint
    /// sensitivities: no new factorization.
    pub fn solve_held(&mut self, rhs: &mut [f64]) -> Result<(), LinearError> {
        self.map_rhs(rhs);
        self.system.ldlt.solve_in_place(rhs)?;
        self.map_step(rhs);
        Ok(())
    }

    /// Assembles and factorizes the free-DOF Newton matrix at `x` (no shift) and returns its
    /// inertia, which is that of the Hessian.
    pub fn inertia_at(&mut self, shell: &Shell, x: &[f64]) -> Result<Inertia, NewtonError> {
        self.assemble_newton(shell, x, false, false)?;
        Ok(self.inertia_of_current()?)
    }

    /// Minimizes the energy from `x` (updated in place) to `|g| ≤ rel_tol·g_ref`
    /// (`g_ref = None`: the initial residual).
    ///
    /// After a full Newton step (a new factorization, shifted until positive definite), the
    /// following iterations solve the Newton system inexactly by PCG preconditioned with that
    /// factorization (at most `max_pcg_iterations`, to a relative residual `PCG_FORCING`, or
    /// the tenth of what the tolerance needs when that is looser), as long as PCG converges
    /// and the residual contracts by `PCG_CONTRACTION` per step; otherwise the Hessian at the
    /// current point is factorized. The inertia reported is always that of a factorization
    /// of the Hessian assembled at the solution.
    pub fn solve(
        &mut self,
        shell: &Shell,
        x: &mut [f64],
        g_ref: Option<f64>,
    ) -> Result<NewtonReport, NewtonError> {
        let start = Instant::now();
        let mut timings = NewtonTimings::default();
        let outcome = self.solve_timed(shell, x, g_ref, &mut timings);
        timings.close(start.elapsed().as_secs_f64());
        self.spent.add(&timings);
        outcome.map(|r| NewtonReport { timings, ..r })
    }

    /// Wall time of every solve of this solver so far, converged or not: a running total
    /// whose difference over a span of work is that work's Newton time.
    pub fn spent(&self) -> NewtonTimings {
        self.spent
    }

    /// [`Self::solve`], adding its phases to `timings`.
    fn solve_timed(
        &mut self,
        shell: &Shell,
        x: &mut [f64],
        g_ref: Option<f64>,
        timings: &mut NewtonTimings,
    ) -> Result<NewtonReport, NewtonError> {
        let s = self.settings.clone();
        let mut factorizations = 0;
        let mut trial = x.to_vec();
        let mut step = vec![0.0; self.n_free()];
        let mut reference = g_ref;
        let mut iteration = 0;
        // The held factorization may precondition the next step.
        let mut preconditioner = false;
        let mut last_was_pcg = false;
        let mut last_alpha = 0.0;
        let mut pcg_steps = 0;
        let mut previous = f64::INFINITY;
        // Per iteration: the least residual so far, and the energy.
        let mut best: Vec<f64> = Vec::new();
        let mut energies: Vec<f64> = Vec::new();
        let debug = self.debug;
        if let Some(c) = self.contact.as_mut() {
            c.begin_solve(shell);
        }
        loop {
            self.current_iteration = iteration;
            let t0 = Instant::now();
            let generation = self.pattern_generation;
            // Contact pairs' Hessians projected to PSD (IPC) until the iteration is in
            // Newton's regime (the last step full and unshifted); then exact, so the tail
            // converges quadratically: the projection drops the barrier's negative
            // curvature, and with it Newton's rate (measured: 0.95 per iteration on the
            // paper disc at λ = 1.27). The shift of an indefinite matrix still guarantees
            // descent.
            let project = !(iteration > 0 && last_alpha == 1.0 && self.last_shift == 0.0);
            let energy = self.assemble_newton(shell, x, project, true)?;
            if self.pattern_generation != generation {
                // A new pattern: no held factorization to precondition with.
                preconditioner = false;
            }
            timings.assembly_s += t0.elapsed().as_secs_f64();
            let residual = self.free_norm();
            if !residual.is_finite() {
                return Err(NewtonError::NonFinite { iteration });
            }
            let g_ref = *reference.get_or_insert(residual);
            self.extrapolate_now = residual <= EXTRAPOLATION_ENTRY * g_ref;
            let target = (s.rel_tol * g_ref)
                .max(self.residual_floor())
                .max(self.absolute_floor(shell, x));
            if residual <= target {
                if self
                    .contact
                    .as_ref()
                    .is_some_and(|c| c.report.active_pairs > 0)
                {
                    // The verdict from the barrier's exact Hessian, not its PSD projection.
                    self.assemble_newton(shell, x, false, false)?;
                }
                let t1 = Instant::now();
                let inertia = self.inertia_of_current();
                timings.factorization_s += t1.elapsed().as_secs_f64();
                factorizations += 1;
                return Ok(NewtonReport {
                    iterations: iteration,
                    factorizations,
                    pcg_steps,
                    residual,
                    residual_reference: g_ref,
                    energy,
                    inertia: inertia?,
                    timings: *timings,
                });
            }
            best.push(residual.min(best.last().copied().unwrap_or(f64::INFINITY)));
            energies.push(energy);
            let w = self.stall_window;
            let stalled = w > 0
                && iteration > w
                && best[iteration] > 0.1 * best[iteration - w]
                && energies[iteration - w] - energy < STALL_ENERGY * energy.abs();
            if stalled {
                if debug {
                    eprintln!(
                        "newton {iteration}: stalled (best residual {:.3e}, {w} iterations ago {:.3e})",
                        best[iteration],
                        best[iteration - w]
                    );
                }
                return Err(NewtonError::Stalled {
                    iterations: iteration,
                    residual: best[iteration],
                    target,
                    window: w,
                });
            }
            if iteration >= s.max_iterations {
                return Err(NewtonError::NotConverged {
                    iterations: iteration,
                    residual,
                    target,
                });
            }
            // Reuse the last factorization only while the steps are in the regime where the
            // model is accurate: the full step that made it, taken whole and unshifted,
            // contracted the residual by `PCG_ENTRY`; a PCG step by `PCG_CONTRACTION`.
            if preconditioner {
                preconditioner = if last_was_pcg {
                    residual <= PCG_CONTRACTION * previous
                } else {
                    last_alpha == 1.0 && self.last_shift == 0.0 && residual <= PCG_ENTRY * previous
                };
            }
            let mut accepted = None;
            let mut pcg_iterations = None;
            if preconditioner && s.max_pcg_iterations > 0 {
                let tol = PCG_FORCING.max(0.1 * target / residual);
                let t2 = Instant::now();
                let outcome = self.pcg_direction(&mut step, tol, s.max_pcg_iterations);
                timings.solve_s += t2.elapsed().as_secs_f64();
                if let PcgOutcome::Converged { iterations } = outcome {
                    pcg_iterations = Some(iterations);
                    accepted = self.search_along(
                        shell,
                        x,
                        energy,
                        &mut step,
                        &mut trial,
                        timings,
                        s.max_backtracks,
                    )?;
                }
                if debug {
                    eprintln!(
                        "newton {iteration}: PCG {outcome:?} in {:.3} s",
                        t2.elapsed().as_secs_f64()
                    );
                }
            }
            let full_step = accepted.is_none();
            if full_step {
                accepted = self.full_newton_step(
                    shell,
                    x,
                    energy,
                    &mut step,
                    &mut trial,
                    timings,
                    &mut factorizations,
                    &s,
                )?;
                if accepted.is_none() {
                    return Err(NewtonError::LineSearch {
                        iteration,
                        residual,
                    });
                }
                preconditioner = true;
            } else if pcg_iterations.is_some_and(|k| 2 * k > s.max_pcg_iterations) {
                // The preconditioner is wearing out: factorize at the next iteration.
                preconditioner = false;
            }
            last_was_pcg = !full_step;
            pcg_steps += usize::from(last_was_pcg);
            let alpha = accepted.unwrap_or(0.0);
            last_alpha = alpha;
            if debug {
                let kind = match pcg_iterations.filter(|_| !full_step) {
                    Some(k) => format!("PCG ({k} it.)"),
                    None => "full".to_string(),
                };
                eprintln!(
                    "newton {iteration}: E = {energy:.12e}, |g| = {residual:.3e} (target {target:.1e}), {kind} step, α = {alpha}, shift = {:.2e}",
                    self.last_shift
                );
            }
            previous = residual;
            x.copy_from_slice(&trial);
            iteration += 1;
        }
    }

    /// The inexact Newton direction `step ≈ −H⁻¹g` by PCG on the assembled Hessian,
    /// preconditioned by the held factorization.
    fn pcg_direction(&mut self, step: &mut [f64], tol: f64, max_iterations: usize) -> PcgOutcome {
        let mut rhs = vec![0.0; step.len()];
        self.newton_rhs(&mut rhs);
        let sys = &mut self.system;
        let (pattern, values, ldlt) = (&sys.pattern, &sys.values, &mut sys.ldlt);
        let outcome = pcg(
            &rhs,
            step,
            tol,
            max_iterations,
            |v, out| super::eigen::sym_matvec(pattern, values, v, out),
            |v| ldlt.solve_single_in_place(v).is_ok(),
        );
        self.map_step(step);
        outcome
    }

    /// Factorizes the assembled Newton matrix (shifted until positive definite), then
    /// [`Self::search_along`] the Newton step `−H⁻¹g` (`J M⁻¹ (−ĝ)` in the one-ring chart);
    /// on a failed line search retries with a larger shift (a shorter, more gradient-like
    /// step). Returns the accepted step length.
    #[allow(clippy::too_many_arguments)]
    fn full_newton_step(
        &mut self,
        shell: &Shell,
        x: &[f64],
        energy: f64,
        step: &mut [f64],
        trial: &mut [f64],
        timings: &mut NewtonTimings,
        factorizations: &mut usize,
        s: &NewtonSettings,
    ) -> Result<Option<f64>, NewtonError> {
        let floor = 1e-8 * self.diag_scale();
        let mut min_shift = 0.0;
        for _attempt in 0..8 {
            let t1 = Instant::now();
            let mut shift = min_shift;
            // Cholesky succeeds exactly when the shifted Hessian is positive definite.
            loop {
                *factorizations += 1;
                if self
                    .system
                    .ldlt
                    .try_llt_relative(&self.system.values, shift, floor)?
                {
                    break;
                }
                shift = if shift == 0.0 {
                    (self.last_shift * 0.25).max(1e-6)
                } else {
                    shift * 4.0
                };
                if shift > 1e8 {
                    return Ok(None);
                }
            }
            self.last_shift = shift;
            timings.factorization_s += t1.elapsed().as_secs_f64();
            if self.debug {
                eprintln!("factorization(s) {:.3} s", t1.elapsed().as_secs_f64());
            }
            min_shift = (shift * 16.0).max(1e-3);
            let t2 = Instant::now();
            self.newton_rhs(step);
            self.system.ldlt.solve_in_place(step)?;
            self.map_step(step);
            timings.solve_s += t2.elapsed().as_secs_f64();
            if let Some(alpha) =
                self.search_along(shell, x, energy, step, trial, timings, s.max_backtracks)?
            {
                return Ok(Some(alpha));
            }
        }
        Ok(None)
    }

    /// Backtracks along the free-DOF `step` (at most `max_backtracks` halvings) until the
    /// Armijo condition holds; `trial` receives the accepted point. `None` if the step is
    /// not a descent direction or no length is accepted.
    #[allow(clippy::too_many_arguments)]
    fn search_along(
        &mut self,
        shell: &Shell,
        x: &[f64],
        energy: f64,
        step: &mut [f64],
        trial: &mut [f64],
        timings: &mut NewtonTimings,
        max_backtracks: usize,
    ) -> Result<Option<f64>, NewtonError> {
        let t3 = Instant::now();
        let nv = shell.n_vertices();
        let mut accepted = None;
        // First the rigid-free step re-pinned by an exact rigid motion; the plain step if
        // the shape cannot be re-pinned.
        let modes: &[bool] = if self.regauge.is_some() {
            &[true, false]
        } else {
            &[false]
        };
        for &rigid_free in modes {
            let full = &mut self.full_step;
            full.iter_mut().for_each(|v| *v = 0.0);
            for (k, &g) in self.free_dofs.iter().enumerate() {
                full[g] = step[k];
            }
            if rigid_free {
                super::rigid::remove_rigid_component(x, nv, full);
            }
            let slope: f64 = self.grad.iter().zip(full.iter()).map(|(g, p)| g * p).sum();
            if !(slope < 0.0) {
                continue;
            }
            let mut alpha = 1.0;
            if let Some(c) = self.contact.as_mut() {
                // No accepted state may have a pair at zero clearance: start below the step
                // additive CCD certifies (the swept pairs also give the barrier energies).
                let t = c.prepare_step(x, &self.full_step);
                if !(t > 0.0) {
                    break;
                }
                alpha = t.min(1.0);
            }
            let tol_e = 1e-12 * energy.abs().max(1e-300);
            for _ in 0..max_backtracks.max(1) {
                self.step_point(x, alpha, trial);
                let e_trial = shell
                    .energy(trial)
                    .map(|e| e + self.contact.as_mut().map_or(0.0, |c| c.swept_energy(trial)));
                if let Ok(e_new) = e_trial {
                    if e_new.is_finite()
                        && e_new <= energy + self.settings.armijo * alpha * slope + tol_e
                    {
                        accepted = Some(alpha);
                        if alpha == 1.0 && self.extrapolate_now && self.contact.is_none() {
                            self.extrapolate(shell, x, e_new, trial, &mut accepted);
                        }
                        break;
                    }
                }
                alpha *= 0.5;
            }
            if accepted.is_none() {
                break;
            }
            if rigid_free {
                let (set, dofs) = self.regauge.expect("rigid-free steps need the pins");
                let values = dofs.map(|d| x[d]);
                if !set.restore(trial, nv, &values) {
                    accepted = None;
                    continue;
                }
            }
            break;
        }
        timings.line_search_s += t3.elapsed().as_secs_f64();
        Ok(accepted)
    }

    /// After an accepted full step (energy `e_full`), tries the multiples 2, 3, 6, 12, … of
    /// `self.full_step` up to `max_extrapolation` while the energy keeps falling; `trial` and
    /// `accepted` end at the lowest-energy length.
    fn extrapolate(
        &mut self,
        shell: &Shell,
        x: &[f64],
        e_full: f64,
        trial: &mut [f64],
        accepted: &mut Option<f64>,
    ) {
        let mut best = (1.0, e_full);
        // 3 is the exact multiple along a quartic; then doubling.
        let mut alpha = 2.0;
        while alpha <= self.settings.max_extrapolation {
            self.step_point(x, alpha, trial);
            match shell.energy(trial) {
                Ok(e) if e.is_finite() && e < best.1 => best = (alpha, e),
                _ => break,
            }
            alpha = if alpha == 2.0 {
                3.0
            } else {
                2.0 * alpha.floor().max(2.0)
            };
        }
        self.step_point(x, best.0, trial);
        *accepted = Some(best.0);
    }

    /// `trial = x + α p`, `p` = `self.full_step`.
    fn step_point(&self, x: &[f64], alpha: f64, trial: &mut [f64]) {
        for ((t, &xi), &p) in trial.iter_mut().zip(x.iter()).zip(self.full_step.iter()) {
            *t = xi + alpha * p;
        }
    }

    /// Equilibrium with the state's components along the orthonormal free-DOF directions
    /// `modes` held at those of `x_ref` (bordered Newton: `[H V; Vᵀ 0]`, solved through the
    /// LDLᵀ factorization of `H` and the small Schur complement). Used to follow a symmetric
    /// branch past its bifurcation: holding the critical modes keeps Newton from sliding onto
    /// the buckled branch that the mesh's imperfect symmetry connects it to. Converged when
    /// the gradient projected off `modes` is below the tolerance; the reported residual is
    /// that projected norm. With no `modes` this is plain unshifted Newton (LDLᵀ handles
    /// indefinite Hessians) with backtracking on the residual norm: an equilibrium near `x`
    /// whatever its stability.
    pub fn solve_constrained(
        &mut self,
        shell: &Shell,
        x: &mut [f64],
        x_ref: &[f64],
        modes: &[Vec<f64>],
        g_ref: Option<f64>,
    ) -> Result<NewtonReport, NewtonError> {
        let s = self.settings.clone();
        let m = modes.len();
        let nf = self.n_free();
        let mut timings = NewtonTimings::default();
        let mut reference = g_ref;
        let project = |g: &[f64], out: &mut Vec<f64>| {
            out.clear();
            out.extend_from_slice(g);
            for v in modes {
                let d: f64 = v.iter().zip(g.iter()).map(|(a, b)| a * b).sum();
                for (o, vi) in out.iter_mut().zip(v) {
                    *o -= d * vi;
                }
            }
        };
        let mut gf = vec![0.0; nf];
        let mut pg = Vec::with_capacity(nf);
        let mut trial = x.to_vec();
        let mut g_trial = vec![0.0; self.grad.len()];
        if let Some(c) = self.contact.as_mut() {
            c.begin_solve(shell);
        }
        for iteration in 0..=s.max_iterations {
            self.current_iteration = iteration;
            let t0 = Instant::now();
            let energy = self.assemble(shell, x)?;
            timings.assembly_s += t0.elapsed().as_secs_f64();
            for (k, &g) in self.free_dofs.iter().enumerate() {
                gf[k] = self.grad[g];
            }
            project(&gf, &mut pg);
            let residual = pg.iter().map(|v| v * v).sum::<f64>().sqrt();
            if !residual.is_finite() {
                return Err(NewtonError::NonFinite { iteration });
            }
            let g_ref = *reference.get_or_insert(residual);
            let target = (s.rel_tol * g_ref).max(self.residual_floor());
            let t1 = Instant::now();
            let factorized = {
                let sys = self.hessian_system(shell)?;
                sys.ldlt.factorize(&sys.values, 0.0)
            };
            let inertia = match factorized {
                Ok(i) => i,
                Err(LinearError::ZeroPivot { .. }) => {
                    return Err(NewtonError::LineSearch {
                        iteration,
                        residual,
                    })
                }
                Err(e) => return Err(e.into()),
            };
            timings.factorization_s += t1.elapsed().as_secs_f64();
            if residual <= target {
                return Ok(NewtonReport {
                    iterations: iteration,
                    factorizations: iteration + 1,
                    pcg_steps: 0,
                    residual,
                    residual_reference: g_ref,
                    energy,
                    inertia,
                    timings,
                });
            }
            if iteration == s.max_iterations {
                return Err(NewtonError::NotConverged {
                    iterations: iteration,
                    residual,
                    target,
                });
            }
            // z = −H⁻¹g, Y = H⁻¹V, S = VᵀY; μ = S⁻¹(Vᵀz − c), c = −Vᵀ(x − x_ref); p = z − Yμ.
            let t2 = Instant::now();
            let mut z: Vec<f64> = gf.iter().map(|v| -v).collect();
            let mut y: Vec<Vec<f64>> = modes.to_vec();
            {
                let sys = self.hessian_system(shell)?;
                sys.ldlt.solve_in_place(&mut z)?;
                for col in y.iter_mut() {
                    sys.ldlt.solve_in_place(col)?;
                }
            }
            timings.solve_s += t2.elapsed().as_secs_f64();
            let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
            let sm = nalgebra::DMatrix::from_fn(m, m, |i, j| dot(&modes[i], &y[j]));
            let rhs = nalgebra::DVector::from_fn(m, |i, _| {
                let c: f64 = -self
                    .free_dofs
                    .iter()
                    .enumerate()
                    .map(|(k, &g)| modes[i][k] * (x[g] - x_ref[g]))
                    .sum::<f64>();
                dot(&modes[i], &z) - c
            });
            let Some(mu) = sm.lu().solve(&rhs) else {
                return Err(NewtonError::LineSearch {
                    iteration,
                    residual,
                });
            };
            let mut step = z;
            for (j, col) in y.iter().enumerate() {
                for (p, yv) in step.iter_mut().zip(col) {
                    *p -= mu[j] * yv;
                }
            }
            // Backtracking on the projected residual.
            let t3 = Instant::now();
            let mut alpha = 1.0;
            if let Some(c) = self.contact.as_mut() {
                let mut full = vec![0.0; x.len()];
                for (k, &g) in self.free_dofs.iter().enumerate() {
                    full[g] = step[k];
                }
                alpha = c.prepare_step(x, &full).min(1.0);
            }
            let mut accepted = false;
            for _ in 0..s.max_backtracks {
                if !(alpha > 0.0) {
                    break;
                }
                trial.copy_from_slice(x);
                for (k, &g) in self.free_dofs.iter().enumerate() {
                    trial[g] += alpha * step[k];
                }
                let mut evaluated = shell.evaluate(&trial, &mut g_trial, None).is_ok();
                if let (true, Some(c)) = (evaluated, self.contact.as_mut()) {
                    if c.swept_energy(&trial).is_finite() {
                        c.add_swept_gradient(&trial, &mut g_trial);
                    } else {
                        evaluated = false;
                    }
                }
                if evaluated {
                    for (k, &g) in self.free_dofs.iter().enumerate() {
                        gf[k] = g_trial[g];
                    }
                    project(&gf, &mut pg);
                    let r = pg.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if r.is_finite() && r <= (1.0 - 1e-4 * alpha) * residual {
                        accepted = true;
                        break;
                    }
                }
                alpha *= 0.5;
            }
            timings.line_search_s += t3.elapsed().as_secs_f64();
            if self.debug {
                eprintln!(
                    "constrained {iteration}: |Pg| = {residual:.3e}, target {target:.3e}, μ = {:?}, α = {alpha}, negative = {}, max fold {:.3}",
                    mu.as_slice(),
                    inertia.negative,
                    shell.max_bending_angle(x)
                );
            }
            if !accepted {
                return Err(NewtonError::LineSearch {
                    iteration,
                    residual,
                });
            }
            x.copy_from_slice(&trial);
        }
        Err(NewtonError::NotConverged {
            iterations: s.max_iterations,
            residual: f64::NAN,
            target: 0.0,
        })
    }

    fn diag_scale(&self) -> f64 {
        let d = &self.system.pattern.diag_pos;
        let sum: f64 = d.iter().map(|&p| self.system.values[p].abs()).sum();
        (sum / d.len().max(1) as f64).max(1e-300)
    }
}

/// Adds the contact term at `x` to `grad` and `grad_abs` (full DOFs, positions first) and
/// its pair Hessians (PSD-projected when `project`) to the matrix of `sys`, first setting κ
/// from the elastic diagonal already in `sys` when the solve has none yet. Returns the
/// contact energy, or the vertex quads of the pairs whose entries `sys`'s pattern lacks
/// (the caller rebuilds the pattern with them and assembles again).
#[allow(clippy::too_many_arguments)]
fn add_contact(
    contact: &mut ContactState,
    x: &[f64],
    project: bool,
    adapt: bool,
    free: &[usize],
    n_position_dofs: usize,
    sys: &mut LinearSystem,
    grad: &mut [f64],
    grad_abs: &mut [f64],
    iteration: usize,
) -> Result<Result<f64, Vec<[usize; 4]>>, NewtonError> {
    contact
        .update_active(x, adapt)
        .map_err(|p| NewtonError::Penetration {
            iteration,
            clearance: p.clearance,
        })?;
    if contact.needs_stiffness() {
        let (mut sum, mut count) = (0.0, 0usize);
        for &r in &free[..n_position_dofs] {
            if r != NO_DOF {
                sum += sys.values[sys.pattern.diag_pos[r]].abs();
                count += 1;
            }
        }
        contact.set_stiffness(sum / count.max(1) as f64);
    }
    let derivatives = contact.derivatives(x, project);
    let mut energy = 0.0;
    let mut missing = Vec::new();
    for (pair, d) in &derivatives {
        energy += d.energy;
        let dofs: [usize; 12] = std::array::from_fn(|l| 3 * pair.vertices[l / 3] + l % 3);
        for (l, &g) in dofs.iter().enumerate() {
            grad[g] += d.grad[l];
            grad_abs[g] += d.grad[l].abs();
        }
        let mut complete = true;
        for (r, &gr) in dofs.iter().enumerate() {
            let fr = free[gr];
            if fr == NO_DOF {
                continue;
            }
            for (c, &gc) in dofs.iter().enumerate() {
                let fc = free[gc];
                if fc == NO_DOF || fr < fc {
                    continue;
                }
                match sys.pattern.position(fr, fc) {
                    Some(p) => sys.values[p] += d.hess[(r, c)],
                    None => complete = false,
                }
            }
        }
        if !complete {
            missing.push(pair.vertices);
        }
    }
    Ok(if missing.is_empty() {
        Ok(energy)
    } else {
        Err(missing)
    })
}
