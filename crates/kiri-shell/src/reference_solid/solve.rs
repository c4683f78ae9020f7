//! Equilibria of the axisymmetric solid: Newton's method with the exact Hessian (banded
//! Cholesky, shifted where indefinite) and Armijo backtracking, and continuation in the
//! prestretch λ from the flat, stress-free state at λ = 1.

use super::material::MooneyRivlin;
use super::mesh::MeridianMesh;
use super::model::{Laminate, SolidModel};
use crate::solve::backtracking::armijo_backtrack;

/// Why a solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolidError {
    /// The inputs are not usable (message names the field).
    #[error("reference solid: {0}")]
    Input(String),
    /// Continuation could not reach a load value.
    #[error("reference solid: Newton did not converge at lambda = {lambda} (gradient norm {residual:.3e} after {iterations} iterations)")]
    NoConvergence {
        /// The prestretch that was not reached.
        lambda: f64,
        /// Free-DOF gradient norm reached (kPa·mm²).
        residual: f64,
        /// Newton iterations spent in all.
        iterations: usize,
    },
}

/// The uncut bilayer disc as a solid: geometry, layer laws and mesh resolution.
#[derive(Clone, Copy, Debug)]
pub struct SolidDisc {
    /// Disc radius in the bonded state (mm).
    pub radius_mm: f64,
    /// Bottom (prestretched) layer's natural thickness (mm).
    pub bottom_thickness_mm: f64,
    /// Top layer's natural thickness (mm).
    pub top_thickness_mm: f64,
    /// Bottom layer law.
    pub bottom: MooneyRivlin,
    /// Top layer law.
    pub top: MooneyRivlin,
    /// Q2 elements along the radius.
    pub radial_elements: usize,
    /// Q2 elements through each layer's thickness.
    pub elements_per_layer: usize,
}

/// An equilibrium of the solid.
#[derive(Clone, Debug)]
pub struct SolidState {
    /// Prestretch λ.
    pub lambda: f64,
    /// Node positions `(r, z)` interleaved (mm).
    pub dofs: Vec<f64>,
    /// Elastic energy (kPa·mm³).
    pub energy: f64,
    /// Cup height: `|z|` of the rim's interface point over the centre's (mm), the shell
    /// models' `height_mm` (their reference surface is the interface).
    pub height_mm: f64,
    /// Free-DOF gradient norm at the solution (kPa·mm²).
    pub residual: f64,
    /// Newton iterations spent reaching this λ from the previous state.
    pub newton_iterations: usize,
    /// The Hessian (rigid translation pinned) is positive definite: a minimizer among
    /// axisymmetric states.
    pub stable: bool,
}

/// Newton tolerance: gradient norm relative to the flat state's at the same λ.
const REL_TOL: f64 = 1e-9;
/// Newton iterations per continuation step before the step is halved.
const MAX_NEWTON: usize = 40;
/// First continuation step in λ (halved on failure, grown on easy steps).
const FIRST_STEP: f64 = 0.01;
/// Largest continuation step in λ.
const MAX_STEP: f64 = 0.05;

impl SolidDisc {
    /// Checks the inputs; the message names the field.
    pub fn validate(&self) -> Result<(), SolidError> {
        let positive = [
            ("radius_mm", self.radius_mm),
            ("bottom_thickness_mm", self.bottom_thickness_mm),
            ("top_thickness_mm", self.top_thickness_mm),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(SolidError::Input(format!("{name} must be > 0 (got {v})")));
            }
        }
        if self.radial_elements == 0 || self.elements_per_layer == 0 {
            return Err(SolidError::Input(
                "radial_elements and elements_per_layer must be ≥ 1".into(),
            ));
        }
        self.bottom.validate().map_err(SolidError::Input)?;
        self.top.validate().map_err(SolidError::Input)
    }

    /// The discrete model (mesh at the natural thicknesses; see [`super::model`]).
    pub fn model(&self) -> SolidModel {
        SolidModel::new(MeridianMesh::new(
            self.radius_mm,
            self.bottom_thickness_mm,
            self.top_thickness_mm,
            self.radial_elements,
            self.elements_per_layer,
        ))
    }

    fn laminate(&self, lambda: f64) -> Laminate {
        Laminate {
            bottom: self.bottom,
            top: self.top,
            lambda,
        }
    }

    /// The equilibria at the prestretches `lambdas` (increasing, each > 1), reached in
    /// order by continuation from the flat state at λ = 1 along the axisymmetric cup
    /// branch; one state per entry.
    pub fn solve_path(&self, lambdas: &[f64]) -> Result<Vec<SolidState>, SolidError> {
        self.validate()?;
        let mut last = 1.0;
        for &l in lambdas {
            if !(l.is_finite() && l > last) {
                return Err(SolidError::Input(format!(
                    "lambdas must increase from 1 (got {l} after {last})"
                )));
            }
            last = l;
        }
        let model = self.model();
        let free: Vec<usize> = (0..model.dofs())
            .filter(|i| model.fixed.binary_search(i).is_err())
            .collect();
        let mut x = model.flat(1.0);
        let mut p0 = 1.0;
        let mut prev: Option<(f64, Vec<f64>)> = None;
        let mut step = FIRST_STEP;
        let mut out = Vec::with_capacity(lambdas.len());
        for &target in lambdas {
            let mut iterations = 0;
            loop {
                let p1 = if target - p0 <= step * (1.0 + 1e-12) {
                    target
                } else {
                    p0 + step
                };
                // Secant predictor from the last two converged states; from flat, the flat
                // state at the new λ (its bottom layer at the stretched thickness).
                let guess: Vec<f64> = match &prev {
                    Some((pp, xp)) => {
                        let f = (p1 - p0) / (p0 - pp);
                        x.iter().zip(xp).map(|(a, b)| a + f * (a - b)).collect()
                    }
                    None => model.flat(p1),
                };
                match newton(&model, &self.laminate(p1), guess, &free) {
                    Ok(n) => {
                        iterations += n.iterations;
                        prev = Some((p0, std::mem::replace(&mut x, n.x)));
                        p0 = p1;
                        if n.iterations <= 5 {
                            step = (step * 1.5).min(MAX_STEP);
                        }
                        if p1 == target {
                            let (ia, ib) = (
                                2 * model.mesh.interface_node(0) + 1,
                                2 * model.mesh.interface_node(model.mesh.columns - 1) + 1,
                            );
                            out.push(SolidState {
                                lambda: target,
                                height_mm: (x[ib] - x[ia]).abs(),
                                dofs: x.clone(),
                                energy: n.energy,
                                residual: n.residual,
                                newton_iterations: iterations,
                                stable: n.positive_definite,
                            });
                            break;
                        }
                    }
                    Err((residual, it)) => {
                        iterations += it;
                        step *= 0.5;
                        if step < 1e-6 {
                            return Err(SolidError::NoConvergence {
                                lambda: p1,
                                residual,
                                iterations,
                            });
                        }
                    }
                }
            }
        }
        Ok(out)
    }
}

/// A converged Newton solve.
struct Converged {
    x: Vec<f64>,
    energy: f64,
    residual: f64,
    iterations: usize,
    positive_definite: bool,
}

/// Newton's method at fixed λ from `x` to a free-DOF gradient norm below `REL_TOL` times
/// the flat state's; `Err((gradient norm, iterations))` on failure.
fn newton(
    model: &SolidModel,
    lam: &Laminate,
    mut x: Vec<f64>,
    free: &[usize],
) -> Result<Converged, (f64, usize)> {
    let norm_free = |g: &[f64]| free.iter().map(|&i| g[i] * g[i]).sum::<f64>().sqrt();
    let g_ref = model
        .derivatives(lam, &model.flat(lam.lambda), false)
        .map(|(_, g, _)| norm_free(&g))
        .unwrap_or(1.0);
    let g_tol = (REL_TOL * g_ref).max(1e-12);
    let radius = model.mesh.nodes.last().map(|p| p[0]).unwrap_or(1.0);
    let mut norm = f64::INFINITY;
    for it in 0..=MAX_NEWTON {
        let Some((e, mut g, Some(mut h))) = model.derivatives(lam, &x, true) else {
            return Err((norm, it));
        };
        // Fixed DOFs: identity rows and columns, zero gradient.
        for &i in &model.fixed {
            g[i] = 0.0;
            let lo = i.saturating_sub(model.mesh.half_bandwidth());
            let hi = (i + model.mesh.half_bandwidth() + 1).min(model.dofs());
            for j in lo..hi {
                let v = h.get(i, j);
                if v != 0.0 {
                    h.add(i, j, -v);
                }
            }
            h.add(i, i, 1.0);
        }
        norm = norm_free(&g);
        let chol = h.cholesky();
        if norm <= g_tol {
            return Ok(Converged {
                x,
                energy: e,
                residual: norm,
                iterations: it,
                positive_definite: chol.is_some(),
            });
        }
        if it == MAX_NEWTON {
            break;
        }
        let positive_definite = chol.is_some();
        let Some(factor) = chol.or_else(|| h.shifted_cholesky()) else {
            return Err((norm, it));
        };
        let p = factor.cholesky_solve(&g.iter().map(|v| -v).collect::<Vec<_>>());
        let step_max = p.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        // A pure Newton step below 1e-11 R on a positive definite Hessian: converged to
        // rounding.
        if positive_definite && step_max <= 1e-11 * radius {
            for (xi, pi) in x.iter_mut().zip(&p) {
                *xi += pi;
            }
            return Ok(Converged {
                x,
                energy: e,
                residual: norm,
                iterations: it + 1,
                positive_definite: true,
            });
        }
        let slope: f64 = p.iter().zip(&g).map(|(a, b)| a * b).sum();
        let accepted = armijo_backtrack(e, slope, 30, |t| {
            let xt: Vec<f64> = x.iter().zip(&p).map(|(a, b)| a + t * b).collect();
            model.energy(lam, &xt).map(|et| (et, xt))
        });
        match accepted {
            Some(xt) => x = xt,
            None => return Err((norm, it)),
        }
    }
    Err((norm, MAX_NEWTON))
}
