//! Sensitivity of the stability margin: the lowest eigenvalue μ of the rigid-mode-free
//! Hessian at the equilibrium, as the load changes.
//!
//! For a simple eigenpair `(μ, v)`, `dμ/dp = vᵀ (∂H/∂p) v + vᵀ (D_x H[w]) v` with
//! `w = dx*/dp = −H⁻¹ ∂g/∂p` (one solve with the forward factorization). Both quadratic
//! forms are taken by 4th-order central differences of the assembled Hessian at fixed `x`
//! (in p) and along `w` (in x): the Hessian is analytic in both, so the error is that of the
//! differences (~1e-10 relative), not of a re-solve. A degenerate lowest pair (the cos kθ /
//! sin kθ twins of a disc) has no derivative; the result is then that of whichever vector the
//! eigen-solver returns, and `gap` says how close the next eigenvalue is.

use kiri_shell::scene::Scene;
use kiri_shell::solve::eigen::{sym_matvec, EigenSettings};
use kiri_shell::solve::newton::NewtonSolver;

use crate::sensitivity::AdjointError;

/// The stability margin and its load derivative.
#[derive(Clone, Debug)]
pub struct MarginSensitivity {
    /// Lowest eigenvalue μ.
    pub mu: f64,
    /// Second-lowest eigenvalue (μ₂ − μ small: the derivative is ill-conditioned).
    pub next: f64,
    /// dμ/d(load).
    pub d_load: f64,
}

/// dμ/dp at the equilibrium `x` of `scene` at load `param`; `newton` must hold the
/// factorization at `x` (as after a converged solve). The factorization is replaced.
pub fn margin_sensitivity(
    scene: &Scene,
    newton: &mut NewtonSolver,
    x: &[f64],
    param: f64,
) -> Result<MarginSensitivity, AdjointError> {
    let shell = scene.shell_at(param)?;
    let n = shell.n_dofs();
    let free = newton.free_dofs.clone();
    // ∂g/∂p on the free DOFs (4th-order in p, fixed x), then w = −H⁻¹ ∂g/∂p.
    let mut dg = vec![0.0; free.len()];
    {
        let h = if param != 0.0 {
            1e-3 * param.abs()
        } else {
            1e-6
        };
        let mut acc = vec![0.0; n];
        for (t, c) in [(2.0, -1.0), (1.0, 8.0), (-1.0, -8.0), (-2.0, 1.0)] {
            let s = scene.shell_at(param + t * h)?;
            let mut g = vec![0.0; n];
            s.evaluate(x, &mut g, None)
                .map_err(|_| AdjointError::NonFinite)?;
            for (a, gi) in acc.iter_mut().zip(&g) {
                *a += c * gi / (12.0 * h);
            }
        }
        for (k, &gdof) in free.iter().enumerate() {
            dg[k] = acc[gdof];
        }
    }
    let mut w: Vec<f64> = dg.iter().map(|v| -v).collect();
    newton.solve_held(&mut w)?;
    // Lowest eigenpair.
    let pairs = newton
        .lowest_eigenpairs(
            &shell,
            x,
            &EigenSettings {
                nev: 2,
                guard: 6,
                tol: 1e-11,
                max_iterations: 500,
            },
        )
        .map_err(|_| AdjointError::NonFinite)?;
    let (mu, v) = (pairs.values[0], pairs.vectors[0].clone());
    let next = pairs.values.get(1).copied().unwrap_or(f64::INFINITY);
    // vᵀ H(x, p) v as a function of the state and the load.
    let quad =
        |newton: &mut NewtonSolver, shell: &kiri_shell::energy::shell::Shell, y: &[f64]| -> f64 {
            let pattern = newton.pattern.clone();
            let values = newton
                .hessian_values(shell, y)
                .map(|v| v.to_vec())
                .unwrap_or_default();
            let mut hv = vec![0.0; v.len()];
            sym_matvec(&pattern, &values, &v, &mut hv);
            hv.iter().zip(&v).map(|(a, b)| a * b).sum()
        };
    let d_param = {
        let mut total = 0.0;
        let h = if param != 0.0 {
            1e-3 * param.abs()
        } else {
            1e-6
        };
        for (t, c) in [(2.0, -1.0), (1.0, 8.0), (-1.0, -8.0), (-2.0, 1.0)] {
            let s = scene.shell_at(param + t * h)?;
            total += c * quad(newton, &s, x) / (12.0 * h);
        }
        total
    };
    let d_state = {
        let wmax = w.iter().fold(0.0f64, |m, a| m.max(a.abs())).max(1e-300);
        let eps = 1e-3 / wmax;
        let mut total = 0.0;
        for (t, c) in [(2.0, -1.0), (1.0, 8.0), (-1.0, -8.0), (-2.0, 1.0)] {
            let mut y = x.to_vec();
            for (k, &gdof) in free.iter().enumerate() {
                y[gdof] += t * eps * w[k];
            }
            total += c * quad(newton, &shell, &y) / (12.0 * eps);
        }
        total
    };
    Ok(MarginSensitivity {
        mu,
        next,
        d_load: d_param + d_state,
    })
}
