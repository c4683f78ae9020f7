//! Pseudo-arclength continuation (Keller): follows a path of equilibria `(x(s), λ(s))` in
//! state and load together, so it passes folds, where λ turns back and continuation in λ
//! alone (or a minimizer) cannot follow. Used to go around the fold that ends a stable
//! branch onto its unstable part.
//!
//! Predictor: the path's tangent at the start, then the secant of the last two points, of
//! length `ds` in the scaled norm `‖z‖² = ‖x‖² + θ² λ²` (θ makes the first secant's two
//! parts equal). Corrector: Newton on
//! `g(x, λ) = 0` with the hyperplane through the prediction orthogonal to the secant,
//! `tₓ·(x − xₚ) + θ² t_λ (λ − λₚ) = 0`, solved by bordering through the LDLᵀ factorization
//! of the (indefinite) Hessian: `H a = ∂g/∂λ`, `H b = −g`, then
//! `dλ = (−N − tₓ·b) / (θ² t_λ − tₓ·a)`, `dx = b − a dλ`. `∂g/∂λ` is the central
//! difference of the gradient in the load at fixed state (the energy is smooth in λ).

use crate::energy::shell::Shell;

use super::newton::{NewtonError, NewtonSolver};

/// Settings of the path following.
#[derive(Clone, Debug)]
pub struct ArclengthSettings {
    /// First step length as a multiple of the starting secant's (scaled) length.
    pub first_step: f64,
    /// Most steps.
    pub max_steps: usize,
    /// Newton iterations per corrector.
    pub max_iterations: usize,
    /// Relative tolerance on the free-DOF gradient norm (against the caller's reference).
    pub rel_tol: f64,
    /// Halvings of a step before giving up.
    pub max_halvings: usize,
}

impl Default for ArclengthSettings {
    fn default() -> Self {
        ArclengthSettings {
            first_step: 1.0,
            max_steps: 150,
            max_iterations: 12,
            rel_tol: 1e-8,
            max_halvings: 5,
        }
    }
}

/// One equilibrium on the path.
#[derive(Clone, Debug)]
pub struct PathPoint {
    /// Load (λ or κ0).
    pub param: f64,
    /// State (full DOF vector).
    pub x: Vec<f64>,
    /// Energy (kPa·mm³).
    pub energy: f64,
    /// Negative eigenvalues of the free-DOF Hessian (LDLᵀ inertia).
    pub negative: usize,
}

/// What `stop` decides after each point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathControl {
    /// Keep the point and go on.
    Continue,
    /// Keep the point and stop.
    Stop,
}

/// Why the path could not be followed.
#[derive(Debug, thiserror::Error)]
pub enum ArclengthError {
    /// The starting points coincide.
    #[error("the two starting points coincide")]
    DegenerateStart,
    /// The path's tangent at the start could not be computed (a gradient or the solve
    /// with the Hessian failed).
    #[error("the path's tangent at the start could not be computed")]
    Tangent,
    /// The Newton machinery failed.
    #[error("{0}")]
    Newton(#[from] NewtonError),
}

/// Follows the path through `start` from `previous` (two nearby equilibria, `start` the
/// later one), at the load `shell_at(λ)` gives, until `stop` says so after a point, the
/// steps run out, or a step fails after `max_halvings` halvings. `g_ref` is the gradient
/// norm the tolerance is relative to. Returns the points after `start`, in order.
pub fn follow_path(
    newton: &mut NewtonSolver,
    shell_at: &dyn Fn(f64) -> Shell,
    previous: (f64, &[f64]),
    start: (f64, &[f64]),
    g_ref: f64,
    settings: &ArclengthSettings,
    stop: &mut dyn FnMut(&PathPoint) -> PathControl,
) -> Result<Vec<PathPoint>, ArclengthError> {
    let free = newton.free_dofs.clone();
    let dx0: f64 = free
        .iter()
        .map(|&d| (start.1[d] - previous.1[d]).powi(2))
        .sum::<f64>()
        .sqrt();
    let dl0 = (start.0 - previous.0).abs();
    if !(dx0 > 0.0 && dl0 > 0.0) {
        return Err(ArclengthError::DegenerateStart);
    }
    let theta2 = (dx0 / dl0).powi(2);
    let norm = |dx: &[f64], dl: f64| {
        (free.iter().map(|&d| dx[d] * dx[d]).sum::<f64>() + theta2 * dl * dl).sqrt()
    };
    let mut z0 = (previous.0, previous.1.to_vec());
    let mut z1 = (start.0, start.1.to_vec());
    let mut ds = settings.first_step * norm(&diff(&z1.1, &z0.1), z1.0 - z0.0);
    let mut out = Vec::new();
    let target = settings.rel_tol * g_ref;
    // The first direction is the path's tangent at `start`, `(−H⁻¹ ∂g/∂λ, 1)`, oriented
    // along the secant: near a fold the secant points past it (λ cannot go farther), while
    // the tangent turns with the path (it tends to the critical eigenvector).
    let mut first = {
        let shell = shell_at(z1.0);
        newton.inertia_at(&shell, &z1.1)?;
        let mut tx = held_tangent(newton, shell_at, &z1.1, z1.0).ok_or(ArclengthError::Tangent)?;
        let sec_x = diff(&z1.1, &z0.1);
        let sec_l = z1.0 - z0.0;
        let len = norm(&tx, 1.0);
        let dot: f64 = free.iter().map(|&d| tx[d] * sec_x[d]).sum::<f64>() + theta2 * sec_l;
        let sign = if dot < 0.0 { -1.0 } else { 1.0 };
        tx.iter_mut().for_each(|v| *v *= sign / len);
        Some((tx, sign / len))
    };
    for _ in 0..settings.max_steps {
        let mut halvings = 0;
        let point = loop {
            let (tx, tl): (Vec<f64>, f64) = match &first {
                Some(t) => t.clone(),
                None => {
                    let sec_x = diff(&z1.1, &z0.1);
                    let sec_l = z1.0 - z0.0;
                    let len = norm(&sec_x, sec_l);
                    (sec_x.iter().map(|v| v / len).collect(), sec_l / len)
                }
            };
            let mut x: Vec<f64> = z1.1.iter().zip(&tx).map(|(a, t)| a + ds * t).collect();
            let mut lam = z1.0 + ds * tl;
            let outcome = correct(
                newton, shell_at, &free, &mut x, &mut lam, &tx, tl, theta2, target, settings,
            );
            if newton.debug() {
                eprintln!("arclength: ds {ds:.3e}, λ {lam:.6}, corrector {outcome:?}");
            }
            match outcome {
                Some(iterations) => {
                    let shell = shell_at(lam);
                    let inertia = newton.inertia_at(&shell, &x)?;
                    let energy = shell.energy(&x).map_err(NewtonError::Shell)?;
                    // Easy correctors lengthen the next step: it starts at the scale of
                    // the bisected end, far below the path's own.
                    if iterations <= 3 {
                        ds *= 2.0;
                    } else if iterations <= 5 {
                        ds *= 1.3;
                    }
                    break Some(PathPoint {
                        param: lam,
                        x,
                        energy,
                        negative: inertia.negative,
                    });
                }
                None => {
                    halvings += 1;
                    if halvings > settings.max_halvings {
                        break None;
                    }
                    ds *= 0.5;
                }
            }
        };
        let Some(point) = point else {
            break;
        };
        first = None;
        let control = stop(&point);
        z0 = std::mem::replace(&mut z1, (point.param, point.x.clone()));
        out.push(point);
        if control == PathControl::Stop {
            break;
        }
    }
    Ok(out)
}

/// `∂g/∂λ` on the free DOFs `free` at the fixed state `x` and load `lam`: the central
/// difference of the gradient in the load (the energy is smooth in λ); `None` when a
/// gradient cannot be evaluated.
pub(crate) fn gradient_load_derivative(
    shell_at: &dyn Fn(f64) -> Shell,
    free: &[usize],
    x: &[f64],
    lam: f64,
) -> Option<Vec<f64>> {
    let n = x.len();
    let (mut gp, mut gm) = (vec![0.0; n], vec![0.0; n]);
    let h = 1e-6 * lam.abs().max(1.0);
    shell_at(lam + h).evaluate(x, &mut gp, None).ok()?;
    shell_at(lam - h).evaluate(x, &mut gm, None).ok()?;
    Some(free.iter().map(|&d| (gp[d] - gm[d]) / (2.0 * h)).collect())
}

/// The path's tangent in the state, `dx/dλ = −H⁻¹ ∂g/∂λ`, at the equilibrium `x` at `lam`,
/// through the factorization `newton` holds (that of the Hessian at `x`: after a converged
/// solve or [`NewtonSolver::inertia_at`] there). Full DOF vector, zero on pinned DOFs;
/// `None` when a gradient or the solve fails.
pub(crate) fn held_tangent(
    newton: &mut NewtonSolver,
    shell_at: &dyn Fn(f64) -> Shell,
    x: &[f64],
    lam: f64,
) -> Option<Vec<f64>> {
    let free = newton.free_dofs.clone();
    let mut a = gradient_load_derivative(shell_at, &free, x, lam)?;
    newton.solve_held(&mut a).ok()?;
    if a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut tx = vec![0.0; x.len()];
    for (k, &d) in free.iter().enumerate() {
        tx[d] = -a[k];
    }
    Some(tx)
}

fn diff(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(p, q)| p - q).collect()
}

/// The corrector from `(x, λ)` (the prediction) on the hyperplane orthogonal to `(tx, tl)`:
/// the iterations it took, or `None` if it did not converge.
#[allow(clippy::too_many_arguments)]
fn correct(
    newton: &mut NewtonSolver,
    shell_at: &dyn Fn(f64) -> Shell,
    free: &[usize],
    x: &mut [f64],
    lam: &mut f64,
    tx: &[f64],
    tl: f64,
    theta2: f64,
    target: f64,
    settings: &ArclengthSettings,
) -> Option<usize> {
    let n = x.len();
    let mut grad = vec![0.0; n];
    let mut trial_grad = vec![0.0; n];
    for iteration in 0..=settings.max_iterations {
        let shell = shell_at(*lam);
        shell.evaluate(x, &mut grad, None).ok()?;
        let residual = free.iter().map(|&d| grad[d] * grad[d]).sum::<f64>().sqrt();
        if !residual.is_finite() {
            return None;
        }
        if residual <= target {
            return Some(iteration);
        }
        if iteration == settings.max_iterations {
            return None;
        }
        let mut a = gradient_load_derivative(shell_at, free, x, *lam)?;
        let mut b: Vec<f64> = free.iter().map(|&d| -grad[d]).collect();
        newton.inertia_at(&shell, x).ok()?;
        newton.solve_held(&mut a).ok()?;
        newton.solve_held(&mut b).ok()?;
        let txa: f64 = free.iter().zip(&a).map(|(&d, v)| tx[d] * v).sum();
        let txb: f64 = free.iter().zip(&b).map(|(&d, v)| tx[d] * v).sum();
        // The hyperplane residual is zero after the first step (it is linear in z), kept
        // for round-off.
        let denom = theta2 * tl - txa;
        if denom == 0.0 || !denom.is_finite() {
            return None;
        }
        let dl = -txb / denom;
        // Damped: the step halved until the residual falls (any fraction of it keeps the
        // state on the hyperplane).
        let x0 = x.to_vec();
        let lam0 = *lam;
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..=DAMPING_HALVINGS {
            for (k, &d) in free.iter().enumerate() {
                x[d] = x0[d] + alpha * (b[k] - a[k] * dl);
            }
            *lam = lam0 + alpha * dl;
            if shell_at(*lam).evaluate(x, &mut trial_grad, None).is_ok() {
                let r = free
                    .iter()
                    .map(|&d| trial_grad[d] * trial_grad[d])
                    .sum::<f64>()
                    .sqrt();
                if r.is_finite() && r < residual {
                    accepted = true;
                    break;
                }
            }
            alpha *= 0.5;
        }
        if !accepted {
            return None;
        }
    }
    None
}

/// Most halvings of one corrector step.
const DAMPING_HALVINGS: usize = 6;
