//! One evaluation of a design point: the released equilibrium on the morphed conforming mesh,
//! its stability margin, self-intersection check and distance to the target, and (on demand)
//! the derivatives the step model needs.
//!
//! The state judged is the one the composite reaches when released: continuation from flat
//! in λ. Nearby points are solved from the previous equilibrium (same mesh topology, moved
//! reference) and accepted only if they stay on its branch — stable, same rim mode, no
//! self-intersection — otherwise they are solved again from flat.

use std::time::Instant;

use kiri_adjoint::target_distance::TargetDistance;
use kiri_shell::analysis::shape_metrics;
use kiri_shell::energy::shell::Shell;
use kiri_shell::scene::Scene;
use kiri_shell::solve::contact::{ContactSettings, ContactState};
use kiri_shell::solve::continuation::{continue_to, ContinuationSettings};
use kiri_shell::solve::eigen::{sym_matvec, EigenSettings};
use kiri_shell::solve::linear::Inertia;
use kiri_shell::solve::newton::{NewtonSettings, NewtonSolver};

use crate::distance::{fit, Fit};
use crate::morph::{min_angle_deg, Morph};
use crate::space::{Space, Vars, N_VARS};

/// Settings of the evaluations (defaults in brackets).
#[derive(Clone, Debug)]
pub struct EvalSettings {
    /// Required stability margin: the lowest non-rigid Hessian eigenvalue must be at least
    /// this fraction of the flat, stress-free disc's lowest one [0.02].
    pub margin_fraction: f64,
    /// Smallest interior angle (degrees) the morph may leave before the mesh is remade [12].
    pub min_angle_deg: f64,
    /// Relative residual tolerance of the margin's eigenpairs [1e-8].
    pub eigen_tol: f64,
    /// Newton settings of the solves.
    pub newton: NewtonSettings,
    /// Continuation settings of the solves from flat.
    pub continuation: ContinuationSettings,
    /// Self-contact: `enabled` solves every point with the barrier on; `auto` (the
    /// default) solves a point whose state passes through itself again with it, from flat.
    pub contact: ContactSettings,
}

impl Default for EvalSettings {
    fn default() -> Self {
        EvalSettings {
            margin_fraction: 0.02,
            min_angle_deg: 12.0,
            eigen_tol: 1e-8,
            newton: NewtonSettings::default(),
            continuation: ContinuationSettings::default(),
            contact: ContactSettings::default(),
        }
    }
}

/// Why an evaluation has no usable state.
#[derive(Debug, Clone, thiserror::Error)]
pub enum EvalError {
    /// The morph distorted the mesh past the quality bound: remake the mesh at this point.
    #[error("morphed mesh too distorted (least angle {0:.1}°)")]
    Distorted(f64),
    /// The forward solve failed.
    #[error("forward solve failed: {0}")]
    Solve(String),
    /// Scene, linear algebra or eigen-solver failure.
    #[error("{0}")]
    Numerics(String),
}

/// The released state of one design point and what it is judged by.
#[derive(Clone, Debug)]
pub struct State {
    /// The variables `[dθ, r̄, λ, R]`.
    pub p: Vars,
    /// Equilibrium DOFs on the morphed mesh.
    pub x: Vec<f64>,
    /// Reference vertices of the morphed mesh (mm).
    pub reference: Vec<[f64; 2]>,
    /// Elastic energy (kPa·mm³).
    pub energy: f64,
    /// Inertia of the free Hessian at the equilibrium.
    pub inertia: Inertia,
    /// Lowest non-rigid eigenvalues (ascending, Hessian units).
    pub eigenvalues: Vec<f64>,
    /// Their unit eigenvectors on the free DOFs.
    pub eigenvectors: Vec<Vec<f64>>,
    /// Required margin μ_min (Hessian units).
    pub mu_min: f64,
    /// Dominant rim mode k (0 = axisymmetric or n_c-fold).
    pub mode_k: usize,
    /// Dome height over the rim plane (mm).
    pub height_mm: f64,
    /// Intersecting triangle pairs of the deformed sheet.
    pub self_intersections: usize,
    /// The contact term as the solve left it (stiffness, pairs), when the state was solved
    /// with self-contact on; its barrier is part of the state's Hessian.
    pub contact: Option<ContactState>,
    /// The distance to the target.
    pub fit: Fit,
    /// Newton iterations this evaluation took.
    pub newton_iterations: usize,
    /// Solved by continuation from flat (not warm-started).
    pub from_flat: bool,
    /// Wall time (s).
    pub wall_s: f64,
}

impl State {
    /// Stable with the required margin and free of self-intersection.
    pub fn feasible(&self) -> bool {
        self.inertia.negative == 0
            && self.inertia.zero == 0
            && self.eigenvalues.first().is_some_and(|&m| m >= self.mu_min)
            && self.self_intersections == 0
    }

    /// Which physical requirement fails, if any.
    pub fn infeasibility(&self) -> Option<String> {
        if self.inertia.negative > 0 {
            Some(format!(
                "unstable ({} negative eigenvalues)",
                self.inertia.negative
            ))
        } else if self.self_intersections > 0 {
            Some(format!(
                "self-intersecting ({} triangle pairs)",
                self.self_intersections
            ))
        } else if self.eigenvalues.first().is_none_or(|&m| m < self.mu_min) {
            Some(format!(
                "stability margin μ = {:.3e} below μ_min = {:.3e}",
                self.eigenvalues.first().copied().unwrap_or(f64::NAN),
                self.mu_min
            ))
        } else {
            None
        }
    }
}

/// Derivatives of a state with respect to `[dθ, r̄, λ, R]`.
#[derive(Clone, Debug)]
pub struct Derivatives {
    /// `dx*/dp_i` (full DOF vectors, pinned DOFs 0), one per variable.
    pub dx: Vec<Vec<f64>>,
    /// `∂r/∂p_i = (∂r/∂x)(dx*/dp_i)`, one column per variable (residuals of the fit).
    pub residual_jacobian: [Vec<f64>; N_VARS],
    /// `dμ_k/dp_i` for each computed eigenvalue μ_k (rows) and variable (columns).
    pub eigenvalue_gradients: Vec<Vars>,
    /// Wall time (s).
    pub wall_s: f64,
}

/// 4th-order central difference stencil `(offset, weight)`, weights over 12h.
const STENCIL_4: [(f64, f64); 4] = [(2.0, -1.0), (1.0, 8.0), (-1.0, -8.0), (-2.0, 1.0)];

/// Evaluates design points of one cut count on one conforming mesh topology.
pub struct Evaluator<'t> {
    /// The design space of this n_c.
    pub space: Space,
    /// The scene of the base mesh (its design is the base point).
    base: Scene,
    /// The morph from the base mesh.
    pub morph: Morph,
    newton: NewtonSolver,
    target: &'t TargetDistance,
    /// Settings.
    pub settings: EvalSettings,
    /// Required margin μ_min (Hessian units).
    pub mu_min: f64,
    /// Forward solves from flat so far.
    pub solves_from_flat: usize,
    /// Warm-started solves so far.
    pub warm_solves: usize,
}

fn numerics(e: impl std::fmt::Display) -> EvalError {
    EvalError::Numerics(e.to_string())
}

/// Eigen-solver settings of the margin: the lowest pair and guards for degenerate twins.
fn eigen_settings(tol: f64) -> EigenSettings {
    EigenSettings {
        nev: 2,
        guard: 4,
        tol,
        max_iterations: 300,
    }
}

impl<'t> Evaluator<'t> {
    /// Meshes the design space's pattern at `p0` and prepares its solver; μ_min is
    /// `margin_fraction` times the lowest non-rigid eigenvalue of that disc flat and
    /// stress-free (λ = 1).
    pub fn new(
        space: Space,
        p0: &Vars,
        target: &'t TargetDistance,
        settings: EvalSettings,
    ) -> Result<Evaluator<'t>, EvalError> {
        let mut design = space.design(p0, space.edge_mm);
        if let kiri_shell::design::Design::Bilayer(b) = &mut design {
            b.solver.newton = settings.newton.clone();
        }
        let base = Scene::new(&design).map_err(numerics)?;
        let morph = Morph::new(&base.mesh, Space::geometry(p0), space.n_c, 0.0);
        let flat_shell = base.shell_at(1.0).map_err(numerics)?;
        let mut newton = NewtonSolver::new(&flat_shell, &base.pins, settings.newton.clone())
            .map_err(numerics)?;
        let flat = flat_shell.flat_state();
        let pairs = newton
            .lowest_eigenpairs(&flat_shell, &flat, &eigen_settings(settings.eigen_tol))
            .map_err(numerics)?;
        let mu_flat = pairs.values.first().copied().unwrap_or(f64::NAN);
        if !(mu_flat > 0.0) {
            return Err(EvalError::Numerics(format!(
                "the flat disc's lowest eigenvalue is {mu_flat:e}, not positive"
            )));
        }
        Ok(Evaluator {
            mu_min: settings.margin_fraction * mu_flat,
            space,
            base,
            morph,
            newton,
            target,
            settings,
            solves_from_flat: 0,
            warm_solves: 0,
        })
    }

    /// The scene of point `p` on the morphed base mesh.
    pub fn scene(&self, p: &Vars) -> Scene {
        let mut s = self.base.clone();
        s.mesh.vertices = self.morph.vertices(&Space::geometry(p));
        s.design = self.space.design(p, self.space.edge_mm);
        s.size_mm = p[3];
        s
    }

    /// The released state at `p`: from `start`'s equilibrium when given (kept only if it
    /// stays on `start`'s branch), else by continuation from flat.
    pub fn evaluate(&mut self, p: &Vars, start: Option<&State>) -> Result<State, EvalError> {
        let t0 = Instant::now();
        let scene = self.scene(p);
        let angle = min_angle_deg(&scene.mesh.vertices, &scene.mesh.faces);
        if angle < self.settings.min_angle_deg {
            return Err(EvalError::Distorted(angle));
        }
        if let Some(s) = start {
            self.warm_solves += 1;
            if let Ok(state) = self.solve(&scene, p, Some(s), t0) {
                let same_branch = state.mode_k == s.mode_k
                    && (state.inertia.negative == 0) == (s.inertia.negative == 0);
                if same_branch {
                    return Ok(state);
                }
            }
        }
        self.solves_from_flat += 1;
        self.solve(&scene, p, None, t0)
    }

    /// The state at `p` from `start` (or from flat): with self-contact when `start` was
    /// solved with it or the settings enable it; with `auto`, a state that passes through
    /// itself is solved again from flat with contact on.
    fn solve(
        &mut self,
        scene: &Scene,
        p: &Vars,
        start: Option<&State>,
        t0: Instant,
    ) -> Result<State, EvalError> {
        let settings = self.settings.contact.clone();
        let new_contact = || -> Result<ContactState, EvalError> {
            let shell = scene.shell_at(p[2]).map_err(numerics)?;
            Ok(ContactState::new(&shell, settings.clone()))
        };
        let contact = match start.and_then(|s| s.contact.clone()) {
            Some(c) => Some(c),
            None if settings.enabled => Some(new_contact()?),
            None => None,
        };
        let state = self.solve_with(scene, p, start, t0, contact)?;
        if state.self_intersections > 0 && state.contact.is_none() && settings.auto {
            return self.solve_with(scene, p, None, t0, Some(new_contact()?));
        }
        Ok(state)
    }

    /// [`Self::solve`] with the contact term given (`None`: off).
    fn solve_with(
        &mut self,
        scene: &Scene,
        p: &Vars,
        start: Option<&State>,
        t0: Instant,
        contact: Option<ContactState>,
    ) -> Result<State, EvalError> {
        self.newton.set_contact(contact);
        let lambda = p[2];
        let shell = scene.shell_at(lambda).map_err(numerics)?;
        let flat = shell.flat_state();
        let (x, report_iterations, energy, inertia) = match start {
            Some(s) => {
                let mut x = s.x.clone();
                let g_ref = self.newton.residual(&shell, &flat).map_err(numerics)?;
                let r = self
                    .newton
                    .solve(&shell, &mut x, Some(g_ref).filter(|g| *g > 0.0))
                    .map_err(|e| EvalError::Solve(e.to_string()))?;
                (x, r.iterations, r.energy, r.inertia)
            }
            None => {
                let mut x = flat.clone();
                let shell_at = |t: f64| scene.shell_at(t).expect("reference checked");
                let flat_ref = flat.clone();
                let g_ref = move |s: &Shell, nw: &mut NewtonSolver| {
                    nw.residual(s, &flat_ref).ok().filter(|g| *g > 0.0)
                };
                let rep = continue_to(
                    &mut self.newton,
                    &self.settings.continuation,
                    "lambda",
                    1.0,
                    lambda,
                    &mut x,
                    &shell_at,
                    &g_ref,
                    &mut |_| {},
                )
                .map_err(|e| EvalError::Solve(e.to_string()))?;
                (x, rep.total_iterations, rep.last.energy, rep.last.inertia)
            }
        };
        let nv = scene.mesh.vertices.len();
        let deformed: Vec<[f64; 3]> = (0..nv)
            .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
            .collect();
        let metrics = shape_metrics(
            &deformed,
            &scene.mesh.vertices,
            scene.center_vertex,
            &scene.rim,
            scene.size_mm,
        )
        .map_err(numerics)?;
        let self_intersections =
            kiri_mesh::self_intersections(&deformed, &scene.mesh.faces, &scene.mesh.vertices)
                .intersecting_pairs;
        let (fit, _) = fit(
            self.target,
            &x,
            &scene.mesh.faces,
            nv,
            start.map(|s| &s.fit.alignment),
        );
        let pairs = self
            .newton
            .lowest_eigenpairs(&shell, &x, &eigen_settings(self.settings.eigen_tol))
            .map_err(numerics)?;
        Ok(State {
            p: *p,
            reference: scene.mesh.vertices.clone(),
            energy,
            inertia,
            eigenvalues: pairs.values,
            eigenvectors: pairs.vectors,
            mu_min: self.mu_min,
            mode_k: metrics.mode_k,
            height_mm: metrics.height_mm,
            self_intersections,
            contact: self.newton.contact_state().cloned(),
            fit,
            newton_iterations: report_iterations,
            from_flat: start.is_none(),
            x,
            wall_s: t0.elapsed().as_secs_f64(),
        })
    }

    /// Finite-difference steps of `[dθ, r̄, λ, R]` for the rest-state derivatives (the rest
    /// state is smooth in each, so 4th-order central differences are exact to ~1e-10).
    fn steps(p: &Vars) -> Vars {
        [1e-3 * p[0], 1e-3 * p[1], 1e-3 * p[2], 1e-3 * p[3]]
    }

    /// The shell of point `p`, with variable `i` moved by `t`.
    fn shell_moved(&self, p: &Vars, i: usize, t: f64) -> Result<Shell, EvalError> {
        let mut q = *p;
        q[i] += t;
        self.scene(&q).shell_at(q[2]).map_err(numerics)
    }

    /// The derivatives of `state` (an equilibrium this evaluator produced): direct
    /// sensitivities `dx*/dp_i = −H⁻¹ ∂g/∂p_i` (one solve each with the factorization of the
    /// Hessian at the equilibrium; `∂g/∂p_i` at fixed x by 4th-order central differences of
    /// the rest state), the residual Jacobian of the fit at its fixed alignment, and the
    /// eigenvalues' gradients `dμ/dp_i = d/dt vᵀH(x* + t·dx*/dp_i, p + t·e_i)v` (central
    /// differences of the assembled Hessian).
    pub fn derivatives(&mut self, state: &State) -> Result<Derivatives, EvalError> {
        let t0 = Instant::now();
        let p = &state.p;
        let scene = self.scene(p);
        let shell = scene.shell_at(p[2]).map_err(numerics)?;
        let nv = scene.mesh.vertices.len();
        let n = shell.n_dofs();
        // Factorization at the equilibrium (the eigen-solver replaced the held one), with
        // the state's contact term: its barrier Hessian belongs to the state's. The barrier
        // depends on the positions only (at the solve's stiffness and d̂), so ∂g/∂p below
        // is the shell's; what it leaves out is the layers' thickness offsets' dependence on
        // λ at pairs in contact.
        self.newton.set_contact(state.contact.clone());
        self.newton.inertia_at(&shell, &state.x).map_err(numerics)?;
        // The state's alignment is already optimal: linearize at it, no new alignment.
        let corr =
            self.target
                .correspondences(&state.x, &scene.mesh.faces, nv, &state.fit.alignment);
        let h = Self::steps(p);
        let free = self.newton.free_dofs.clone();
        let mut dx_full: Vec<Vec<f64>> = Vec::with_capacity(N_VARS);
        for i in 0..N_VARS {
            let mut dg = vec![0.0; n];
            for (t, c) in STENCIL_4 {
                let s = self.shell_moved(p, i, t * h[i])?;
                let mut g = vec![0.0; n];
                s.evaluate(&state.x, &mut g, None).map_err(numerics)?;
                for (a, gi) in dg.iter_mut().zip(&g) {
                    *a += c * gi / (12.0 * h[i]);
                }
            }
            let mut rhs: Vec<f64> = free.iter().map(|&g| -dg[g]).collect();
            self.newton.solve_held(&mut rhs).map_err(numerics)?;
            let mut full = vec![0.0; n];
            for (k, &g) in free.iter().enumerate() {
                full[g] = rhs[k];
            }
            dx_full.push(full);
        }
        let residual_jacobian: [Vec<f64>; N_VARS] = std::array::from_fn(|i| corr.jvp(&dx_full[i]));
        // Eigenvalue gradients along the equilibrium path.
        let mut eigenvalue_gradients = vec![[0.0; N_VARS]; state.eigenvalues.len()];
        let mut y = vec![0.0; free.len()];
        for i in 0..N_VARS {
            let mut acc = vec![0.0; state.eigenvalues.len()];
            for (t, c) in STENCIL_4 {
                let s = self.shell_moved(p, i, t * h[i])?;
                let xt: Vec<f64> = state
                    .x
                    .iter()
                    .zip(&dx_full[i])
                    .map(|(a, d)| a + t * h[i] * d)
                    .collect();
                let values = self
                    .newton
                    .hessian_values(&s, &xt)
                    .map_err(numerics)?
                    .to_vec();
                let pattern = self.newton.hessian_pattern(&s).map_err(numerics)?;
                for (k, v) in state.eigenvectors.iter().enumerate() {
                    sym_matvec(pattern, &values, v, &mut y);
                    acc[k] += c * v.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>();
                }
            }
            for (k, a) in acc.iter().enumerate() {
                eigenvalue_gradients[k][i] = a / (12.0 * h[i]);
            }
        }
        Ok(Derivatives {
            dx: dx_full,
            residual_jacobian,
            eigenvalue_gradients,
            wall_s: t0.elapsed().as_secs_f64(),
        })
    }

    /// The alignment of the base target, for reports.
    pub fn target(&self) -> &TargetDistance {
        self.target
    }

    /// Faces of the mesh (mm reference; topology shared by every state of this evaluator).
    pub fn faces(&self) -> &[[usize; 3]] {
        &self.base.mesh.faces
    }

    /// The base scene (topology, coverage, rim).
    pub fn base_scene(&self) -> &Scene {
        &self.base
    }
}
