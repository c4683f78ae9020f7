//! The adjoint solve and the parameter derivatives.

use std::time::Instant;

use kiri_shell::energy::face_law::FaceLaw;
use kiri_shell::energy::midedge_face::{LocalGrad, LocalHess};
use kiri_shell::energy::shell::{Shell, NO_DOF};
use kiri_shell::scene::Scene;
use kiri_shell::solve::newton::NewtonSolver;

use crate::objective::{Context, Objective};

/// Design derivatives of one objective at an equilibrium.
#[derive(Clone, Debug)]
pub struct Sensitivity {
    /// Objective value.
    pub value: f64,
    /// `dJ/d(load)` (per unit λ, or per 1/mm of κ0).
    pub d_load: f64,
    /// `dJ/dρ_f` for every face (empty for a uniform layer, which has no cut layer).
    pub d_coverage: Vec<f64>,
    /// `dJ/dR` (per mm of disc radius): the reference disc, its cut pattern and the coverage
    /// field scaled together (objectives with no explicit R dependence).
    pub d_radius: f64,
    /// Wall time of the whole gradient (s).
    pub wall_s: f64,
}

/// Errors of the sensitivity computation.
#[derive(Debug, thiserror::Error)]
pub enum AdjointError {
    /// The scene's rest state could not be built.
    #[error("{0}")]
    Scene(#[from] kiri_shell::scene::SceneError),
    /// The adjoint solve failed.
    #[error("adjoint solve: {0}")]
    Linear(#[from] kiri_shell::solve::linear::LinearError),
    /// The objective is not finite.
    #[error("objective or its gradient is not finite")]
    NonFinite,
}

/// 4th-order central difference in the load parameter of a function of the shell (the
/// shell's rest state is analytic in the load). Step `1e-3·|p|` (or 1e-6 at p = 0).
pub fn load_derivative(scene: &Scene, param: f64, f: impl Fn(&Shell) -> f64) -> f64 {
    let h = if param != 0.0 {
        1e-3 * param.abs()
    } else {
        1e-6
    };
    let at = |t: f64| scene.shell_at(t).map(|s| f(&s)).unwrap_or(f64::NAN);
    (-at(param + 2.0 * h) + 8.0 * at(param + h) - 8.0 * at(param - h) + at(param - 2.0 * h))
        / (12.0 * h)
}

/// 4th-order central difference in the disc radius R of a function of the shell: the
/// reference mesh is scaled by `(R + δ)/R` (same topology, coverage and pins), so the state
/// vector keeps its meaning. Step `1e-3·R`.
pub fn radius_derivative(scene: &Scene, param: f64, f: impl Fn(&Shell) -> f64) -> f64 {
    let h = 1e-3 * scene.size_mm;
    let at = |dr: f64| {
        scaled_scene(scene, dr)
            .shell_at(param)
            .map(|sh| f(&sh))
            .unwrap_or(f64::NAN)
    };
    (-at(2.0 * h) + 8.0 * at(h) - 8.0 * at(-h) + at(-2.0 * h)) / (12.0 * h)
}

/// The scene with its disc radius changed by `dr` mm: reference mesh scaled by
/// `(R + dr)/R` (same topology, coverage and pins, so state vectors keep their meaning).
pub fn scaled_scene(scene: &Scene, dr: f64) -> Scene {
    let mut s = scene.clone();
    let k = (s.size_mm + dr) / s.size_mm;
    for v in s.mesh.vertices.iter_mut() {
        v[0] *= k;
        v[1] *= k;
    }
    s.size_mm += dr;
    s
}

/// The energy of the cut layer alone on face `f` at full coverage, if the scene has a cut
/// layer (the face energy is linear in the coverage weight, for either material law).
pub fn cut_layer_law(scene: &Scene, param: f64, f: usize) -> Option<FaceLaw> {
    let laws = scene.layer_laws(param);
    let (law, _) = laws.iter().find(|(_, cut)| *cut)?;
    FaceLaw::new(
        scene.design.material_law(),
        scene.reference_l2(f),
        &[(*law, 1.0)],
    )
}

/// Derivatives of `objective` at the equilibrium `x` of `scene` at load `param`.
///
/// `newton` must hold the factorization of the Hessian at `x` — as it does right after a
/// converged `newton.solve(..)` (or `newton.inertia_at(shell, x)`): no factorization is
/// done here, one triangular solve is.
pub fn sensitivities(
    scene: &Scene,
    newton: &mut NewtonSolver,
    x: &[f64],
    param: f64,
    objective: &dyn Objective,
) -> Result<Sensitivity, AdjointError> {
    let start = Instant::now();
    let shell = scene.shell_at(param)?;
    let ctx = Context {
        scene,
        shell: &shell,
        param,
    };
    let n = shell.n_dofs();
    let mut dj_dx = vec![0.0; n];
    let value = objective.evaluate(&ctx, x, &mut dj_dx);
    // Adjoint: H a = ∂J/∂x on the free DOFs.
    let mut a: Vec<f64> = newton.free_dofs.iter().map(|&g| dj_dx[g]).collect();
    newton.solve_held(&mut a)?;
    let mut a_full = vec![0.0; n];
    for (k, &g) in newton.free_dofs.iter().enumerate() {
        a_full[g] = a[k];
    }
    // Load: dJ/dp = ∂J/∂p − aᵀ ∂g/∂p.
    let a_dot_g = |s: &Shell| {
        let mut g = vec![0.0; n];
        s.evaluate(x, &mut g, None).ok();
        g.iter().zip(&a_full).map(|(gi, ai)| gi * ai).sum::<f64>()
    };
    let d_load = objective.partial_load(&ctx, x) - load_derivative(scene, param, a_dot_g);
    // Radius: the objectives here have no explicit R dependence at fixed x (the energy does).
    let d_radius = objective.partial_radius(&ctx, x) - radius_derivative(scene, param, a_dot_g);
    // Coverage field: dJ/dρ_f = ∂J/∂ρ_f − a_fᵀ ∇E_top,f.
    let has_cut = scene.layer_laws(param).iter().any(|(_, cut)| *cut);
    let mut d_coverage = Vec::new();
    if has_cut {
        d_coverage = vec![0.0; shell.faces.len()];
        objective.partial_coverage(&ctx, x, &mut d_coverage);
        let mut local = LocalGrad::zeros();
        for (f, dc) in d_coverage.iter_mut().enumerate() {
            let Some(q) = cut_layer_law(scene, param, f) else {
                continue;
            };
            if shell
                .face_state(x, f)
                .derivatives(&q, &mut local, None::<&mut LocalHess>)
                .is_err()
            {
                *dc = f64::NAN;
                continue;
            }
            let st = &shell.stencils[f];
            let mut dot = 0.0;
            for r in 0..21 {
                if st[r] != NO_DOF {
                    dot += a_full[st[r]] * local[r];
                }
            }
            *dc -= dot;
        }
    }
    if !(value.is_finite()
        && d_load.is_finite()
        && d_radius.is_finite()
        && d_coverage.iter().all(|v| v.is_finite()))
    {
        return Err(AdjointError::NonFinite);
    }
    Ok(Sensitivity {
        value,
        d_load,
        d_coverage,
        d_radius,
        wall_s: start.elapsed().as_secs_f64(),
    })
}
