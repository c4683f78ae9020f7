//! Sensitivity of the stability margin: the lowest eigenvalue μ of the rigid-mode-free
//! Hessian at the equilibrium, with respect to the load, the disc radius and the per-face
//! coverage field.
//!
//! For a simple eigenpair `(μ, v)` and a parameter p: `dμ/dp = vᵀ(∂H/∂p)v + c·(dx*/dp)` with
//! `c = ∇ₓ(vᵀH(x)v)` and `dx*/dp = −H⁻¹∂g/∂p`. For the load and R, `vᵀ(∂H/∂p)v` and
//! `vᵀ(D_xH[dx*/dp])v` are taken by 4th-order central differences of the assembled Hessian
//! (analytic in both; no re-solve). For the coverage field (one parameter per face) the
//! adjoint form is used: `dμ/dρ_f = v_fᵀ H_top,f v_f − bᵀ∇E_top,f` with `b = H⁻¹c`, one extra
//! solve; `c` is assembled face by face from central differences of each face's local
//! quadratic form `v_fᵀH_f v_f` in its 21 local coordinates (second-order, step 1e-6 of the
//! coordinate scale). A degenerate lowest pair (cos kθ / sin kθ twins of a disc) has no
//! derivative; `next` reports the gap to the second eigenvalue.

use kiri_shell::energy::midedge_face::{LocalGrad, LocalHess};
use kiri_shell::energy::shell::{Shell, NO_DOF};
use kiri_shell::scene::Scene;
use kiri_shell::solve::eigen::{sym_matvec, EigenSettings};
use kiri_shell::solve::newton::NewtonSolver;

use crate::sensitivity::{cut_layer_law, scaled_scene, AdjointError};

/// The stability margin and its derivatives.
#[derive(Clone, Debug)]
pub struct MarginSensitivity {
    /// Lowest eigenvalue μ.
    pub mu: f64,
    /// Second-lowest eigenvalue (μ₂ close to μ: the derivative is ill-conditioned).
    pub next: f64,
    /// dμ/d(load).
    pub d_load: f64,
    /// dμ/dR (reference, pattern and coverage scaled together).
    pub d_radius: f64,
    /// dμ/dρ_f per face (empty without a cut layer).
    pub d_coverage: Vec<f64>,
}

const STENCIL_4: [(f64, f64); 4] = [(2.0, -1.0), (1.0, 8.0), (-1.0, -8.0), (-2.0, 1.0)];

/// Derivatives of μ at the equilibrium `x` of `scene` at load `param`. `newton` is used for
/// its pattern and factorizations (refactorized here).
pub fn margin_sensitivity(
    scene: &Scene,
    newton: &mut NewtonSolver,
    x: &[f64],
    param: f64,
) -> Result<MarginSensitivity, AdjointError> {
    let shell = scene.shell_at(param)?;
    let n = shell.n_dofs();
    let free = newton.free_dofs.clone();
    let h_load = if param != 0.0 {
        1e-3 * param.abs()
    } else {
        1e-6
    };
    let h_radius = 1e-3 * scene.size_mm;
    let shell_load = |t: f64| scene.shell_at(param + t);
    let shell_radius = |t: f64| scaled_scene(scene, t).shell_at(param);
    // ∂g/∂p (free DOFs) for p = load, R.
    let dg = |make: &dyn Fn(f64) -> Result<Shell, kiri_shell::scene::SceneError>,
              h: f64|
     -> Result<Vec<f64>, AdjointError> {
        let mut acc = vec![0.0; n];
        for (t, c) in STENCIL_4 {
            let s = make(t * h)?;
            let mut g = vec![0.0; n];
            s.evaluate(x, &mut g, None)
                .map_err(|_| AdjointError::NonFinite)?;
            for (a, gi) in acc.iter_mut().zip(&g) {
                *a += c * gi / (12.0 * h);
            }
        }
        Ok(free.iter().map(|&g| acc[g]).collect())
    };
    newton
        .inertia_at(&shell, x)
        .map_err(|_| AdjointError::NonFinite)?;
    let mut w_load: Vec<f64> = dg(&shell_load, h_load)?.iter().map(|v| -v).collect();
    newton.solve_held(&mut w_load)?;
    let mut w_radius: Vec<f64> = dg(&shell_radius, h_radius)?.iter().map(|v| -v).collect();
    newton.solve_held(&mut w_radius)?;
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
    let quad = |newton: &mut NewtonSolver, shell: &Shell, y: &[f64]| -> f64 {
        let Ok(values) = newton.hessian_values(shell, y).map(|v| v.to_vec()) else {
            return f64::NAN;
        };
        let Ok(pattern) = newton.hessian_pattern(shell) else {
            return f64::NAN;
        };
        let mut hv = vec![0.0; v.len()];
        sym_matvec(pattern, &values, &v, &mut hv);
        hv.iter().zip(&v).map(|(a, b)| a * b).sum()
    };
    let total = |newton: &mut NewtonSolver,
                 make: &dyn Fn(f64) -> Result<Shell, kiri_shell::scene::SceneError>,
                 h: f64,
                 w: &[f64]|
     -> Result<f64, AdjointError> {
        let mut d_param = 0.0;
        for (t, c) in STENCIL_4 {
            d_param += c * quad(newton, &make(t * h)?, x) / (12.0 * h);
        }
        let wmax = w.iter().fold(0.0f64, |m, a| m.max(a.abs())).max(1e-300);
        let eps = 1e-3 / wmax;
        let mut d_state = 0.0;
        for (t, c) in STENCIL_4 {
            let mut y = x.to_vec();
            for (k, &g) in free.iter().enumerate() {
                y[g] += t * eps * w[k];
            }
            d_state += c * quad(newton, &shell, &y) / (12.0 * eps);
        }
        Ok(d_param + d_state)
    };
    let d_load = total(newton, &shell_load, h_load, &w_load)?;
    let d_radius = total(newton, &shell_radius, h_radius, &w_radius)?;
    // Coverage field.
    let mut d_coverage = Vec::new();
    if scene.layer_laws(param).iter().any(|(_, cut)| *cut) {
        let mut to_free = vec![NO_DOF; n];
        for (k, &g) in free.iter().enumerate() {
            to_free[g] = k;
        }
        let v_local = |f: usize| -> [f64; 21] {
            let st = &shell.stencils[f];
            std::array::from_fn(|r| {
                if st[r] != NO_DOF && to_free[st[r]] != NO_DOF {
                    v[to_free[st[r]]]
                } else {
                    0.0
                }
            })
        };
        let form = |h: &LocalHess, vl: &[f64; 21]| -> f64 {
            let mut s = 0.0;
            for r in 0..21 {
                for c in 0..21 {
                    s += vl[r] * h[(r, c)] * vl[c];
                }
            }
            s
        };
        // c = ∇ₓ(vᵀHv), assembled from per-face local differences.
        let mut c = vec![0.0; n];
        let mut y = x.to_vec();
        let mut g = LocalGrad::zeros();
        let mut hl = LocalHess::zeros();
        for f in 0..shell.faces.len() {
            let vl = v_local(f);
            let st = shell.stencils[f];
            for &gdof in st.iter() {
                if gdof == NO_DOF {
                    continue;
                }
                let eps = 1e-6 * (1.0 + x[gdof].abs());
                let mut phi = [0.0; 2];
                for (i, sgn) in [1.0, -1.0].iter().enumerate() {
                    y[gdof] = x[gdof] + sgn * eps;
                    shell
                        .face_state(&y, f)
                        .derivatives(&shell.quads[f], &mut g, Some(&mut hl))
                        .map_err(|_| AdjointError::NonFinite)?;
                    phi[i] = form(&hl, &vl);
                }
                y[gdof] = x[gdof];
                c[gdof] += (phi[0] - phi[1]) / (2.0 * eps);
            }
        }
        let mut b: Vec<f64> = free.iter().map(|&g| c[g]).collect();
        newton
            .inertia_at(&shell, x)
            .map_err(|_| AdjointError::NonFinite)?;
        newton.solve_held(&mut b)?;
        let mut b_full = vec![0.0; n];
        for (k, &gdof) in free.iter().enumerate() {
            b_full[gdof] = b[k];
        }
        d_coverage = vec![0.0; shell.faces.len()];
        for (f, d) in d_coverage.iter_mut().enumerate() {
            let Some(q) = cut_layer_law(scene, param, f) else {
                continue;
            };
            shell
                .face_state(x, f)
                .derivatives(&q, &mut g, Some(&mut hl))
                .map_err(|_| AdjointError::NonFinite)?;
            let st = &shell.stencils[f];
            let dot: f64 = (0..21)
                .filter(|&r| st[r] != NO_DOF)
                .map(|r| b_full[st[r]] * g[r])
                .sum();
            *d = form(&hl, &v_local(f)) - dot;
        }
    }
    Ok(MarginSensitivity {
        mu,
        next,
        d_load,
        d_radius,
        d_coverage,
    })
}
