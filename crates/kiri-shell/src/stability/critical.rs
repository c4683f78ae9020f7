//! Where the symmetric branch first loses stability: follow the stable branch from the
//! stress-free state, track the lowest eigenvalue μ(t) of the rigid-mode-free Hessian, and
//! locate its zero by successive quadratic extrapolation from the stable side, refining the
//! approach until the predicted critical value moves by less than the tolerance.
//!
//! Approaching from the stable side keeps every sample on the symmetric branch (a
//! minimizer stays there while it is stable), so the result does not depend on which
//! buckled branch a solver would fall into past the critical point. On an unstructured mesh
//! the symmetry is only approximate and the bifurcation slightly imperfect; μ(t) is smooth
//! on the stable side and the extrapolated zero is the critical value of the perfect problem
//! up to the mesh error.

use serde::Serialize;

use crate::analysis::RimFourier;
use crate::design::Design;
use crate::energy::shell::Shell;
use crate::scene::{Scene, SceneError};
use crate::solve::eigen::EigenSettings;
use crate::solve::newton::{NewtonError, NewtonSolver};

/// Settings of the critical-point search.
#[derive(Clone, Debug)]
pub struct CriticalSettings {
    /// First march step in the parameter (`None`: 0.02 in λ; 0.4·h/R² in κ0).
    pub step: Option<f64>,
    /// Stop when successive predictions differ by less than this, in λ or in κ0·R²/h.
    pub tol: f64,
    /// Give up beyond this parameter value.
    pub max_param: f64,
    /// Maximum number of equilibria solved.
    pub max_samples: usize,
    /// Stop approaching once μ is below this fraction of its first sampled value: closer
    /// samples are dominated by the mesh's imperfection of the symmetry, not the perfect
    /// bifurcation.
    pub stop_fraction: f64,
}

impl Default for CriticalSettings {
    fn default() -> Self {
        CriticalSettings {
            step: None,
            tol: 1e-4,
            max_param: f64::INFINITY,
            max_samples: 80,
            stop_fraction: 0.01,
        }
    }
}

impl CriticalSettings {
    /// The settings of a search on `design` with an optional first step and upper bound, as
    /// `kiri-design critical --step --max` takes them: the step must be > 0, the bound finite,
    /// above the stress-free load and valid for the design ([`Design::validate_loads`]); the
    /// bound defaults to the model's λ limit for a bilayer and to none for a uniform layer.
    /// Errors name the option.
    pub fn for_design(
        design: &Design,
        step: Option<f64>,
        max: Option<f64>,
    ) -> Result<CriticalSettings, String> {
        if let Some(s) = step {
            if !(s.is_finite() && s > 0.0) {
                return Err(format!("--step must be > 0 (got {s})"));
            }
        }
        if let Some(m) = max {
            let rest = design.param_rest();
            if !(m.is_finite() && m > rest) {
                return Err(format!(
                    "--max must be finite and above the stress-free {} = {rest} (got {m})",
                    design.param_name()
                ));
            }
            design.validate_loads("--max", &[m])?;
        }
        Ok(CriticalSettings {
            step,
            max_param: max.unwrap_or(match design {
                Design::Bilayer(_) => crate::design::LAMBDA_LIMIT,
                Design::Uniform(_) => f64::INFINITY,
            }),
            ..Default::default()
        })
    }
}

/// One sample of the stable branch.
#[derive(Clone, Debug, Serialize)]
pub struct BranchSample {
    /// Parameter value.
    pub param: f64,
    /// Lowest eigenvalue of the free-DOF Hessian there.
    pub lowest_eigenvalue: f64,
    /// Energy (kPa·mm³).
    pub energy: f64,
}

/// The located loss of stability.
#[derive(Clone, Debug, Serialize)]
pub struct CriticalPoint {
    /// `"lambda"` or `"kappa0"`.
    pub param: &'static str,
    /// Critical value.
    pub critical: f64,
    /// For a uniform disc: κ0·R²/h at the critical value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_dimensionless: Option<f64>,
    /// Dominant rim wavenumber of the critical eigenvector.
    pub mode_k: usize,
    /// Change of the prediction in the last refinement (parameter units): the precision
    /// the extrapolation reached.
    pub last_change: f64,
    /// The samples of the stable branch used.
    pub samples: Vec<BranchSample>,
    /// Wall time (s).
    pub wall_s: f64,
    /// Faces of the mesh.
    pub faces: usize,
    /// The last stable symmetric equilibrium sampled (full DOF vector) and its parameter.
    #[serde(skip)]
    pub last_state: (f64, Vec<f64>),
    /// The lowest eigenvector there (free DOFs, unit norm): the critical mode.
    #[serde(skip)]
    pub critical_mode: Vec<f64>,
    /// The second-lowest eigenvector there (free DOFs): the critical mode's twin for a disc.
    #[serde(skip)]
    pub critical_partner: Option<Vec<f64>>,
    /// Free DOF → global DOF map of `critical_mode`.
    #[serde(skip)]
    pub free_dofs: Vec<usize>,
}

/// Why the search failed.
#[derive(Debug, thiserror::Error)]
pub enum CriticalError {
    /// The scene could not be built.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// A solve failed.
    #[error("at {param_name} = {param:.6}: {cause}")]
    Solve {
        /// Parameter name.
        param_name: &'static str,
        /// Parameter value.
        param: f64,
        /// Cause.
        cause: NewtonError,
    },
    /// No loss of stability found in range.
    #[error("no loss of stability found up to {0}")]
    NotFound(f64),
    /// Linear algebra set-up failed.
    #[error("linear solver set-up: {0}")]
    Linear(#[from] crate::solve::linear::LinearError),
}

/// Root of the quadratic through three points `(t, μ)` nearest to the last point, or of the
/// line through the last two when the quadratic has no real root ahead.
fn extrapolate_root(p: &[(f64, f64)]) -> Option<f64> {
    let n = p.len();
    let linear = |a: (f64, f64), b: (f64, f64)| {
        let slope = (b.1 - a.1) / (b.0 - a.0);
        (slope < 0.0).then(|| b.0 - b.1 / slope)
    };
    if n < 2 {
        return None;
    }
    if n >= 3 {
        let (a, b, c) = (p[n - 3], p[n - 2], p[n - 1]);
        // Newton form through the three points.
        let d1 = (b.1 - a.1) / (b.0 - a.0);
        let d2 = (c.1 - b.1) / (c.0 - b.0);
        let q = (d2 - d1) / (c.0 - a.0);
        // μ(t) = c.1 + s (t − c.0) + q (t − c.0)²,  s = d2 + q (c.0 − b.0).
        let s = d2 + q * (c.0 - b.0);
        let disc = s * s - 4.0 * q * c.1;
        if q.abs() > 1e-300 && disc >= 0.0 {
            let r1 = (-s + disc.sqrt()) / (2.0 * q);
            let r2 = (-s - disc.sqrt()) / (2.0 * q);
            let ahead: Vec<f64> = [r1, r2].into_iter().filter(|r| *r > 0.0).collect();
            if let Some(r) = ahead.into_iter().reduce(f64::min) {
                return Some(c.0 + r);
            }
        }
    }
    linear(p[n - 2], p[n - 1])
}

/// Dominant rim wavenumber (k = 0 or 2..8) of a free-DOF mode's out-of-plane motion.
fn mode_of(shell: &Shell, scene: &Scene, v: &[f64], free_dofs: &[usize]) -> usize {
    let mut full = vec![0.0; shell.n_dofs()];
    for (k, &g) in free_dofs.iter().enumerate() {
        full[g] = v[k];
    }
    let c = scene.mesh.vertices[scene.center_vertex];
    let theta: Vec<f64> = scene
        .rim
        .iter()
        .map(|&r| {
            let p = scene.mesh.vertices[r];
            (p[1] - c[1]).atan2(p[0] - c[0])
        })
        .collect();
    // Rim deflection relative to the centre; k = 1 (tilts) is a rigid motion the pins mix in.
    let wc = full[3 * scene.center_vertex + 2];
    let w: Vec<f64> = scene.rim.iter().map(|&r| full[3 * r + 2] - wc).collect();
    match RimFourier::from_samples(&theta, &w, 8) {
        Ok(f) => (0..f.amplitude.len())
            .filter(|&k| k != 1)
            .max_by(|&a, &b| f.amplitude[a].total_cmp(&f.amplitude[b]))
            .unwrap_or(0),
        Err(_) => 0,
    }
}

/// Locates the first loss of stability of the design's symmetric branch in its load parameter.
pub fn find_critical(
    design: &Design,
    settings: &CriticalSettings,
) -> Result<CriticalPoint, CriticalError> {
    find_critical_reporting(design, settings, &mut |_| {})
}

/// [`find_critical`], calling `progress` with a one-line description after every sample
/// (for a spinner, or to stop the work from a callback that panics).
pub fn find_critical_reporting(
    design: &Design,
    settings: &CriticalSettings,
    progress: &mut dyn FnMut(&str),
) -> Result<CriticalPoint, CriticalError> {
    let start = std::time::Instant::now();
    let scene = Scene::new(design)?;
    find_critical_on(&scene, settings, start, progress)
}

/// [`find_critical_reporting`] on a scene already built (for instance on a cyclically
/// symmetric mesh, [`Scene::cyclic`]); `start` is when the work began (for `wall_s`).
pub fn find_critical_on(
    scene: &Scene,
    settings: &CriticalSettings,
    start: std::time::Instant,
    progress: &mut dyn FnMut(&str),
) -> Result<CriticalPoint, CriticalError> {
    let design = &scene.design;
    let name = design.param_name();
    let rest = design.param_rest();
    let step0 = settings.step.unwrap_or(match design {
        Design::Bilayer(_) => 0.02,
        Design::Uniform(u) => 0.4 * u.layer.thickness_mm / (scene.size_mm * scene.size_mm),
    });
    // The tolerance is on λ, or on κ0·R²/h for a uniform layer.
    let tol = match design {
        Design::Bilayer(_) => settings.tol,
        Design::Uniform(u) => settings.tol * u.layer.thickness_mm / (scene.size_mm * scene.size_mm),
    };
    let shell0 = scene.shell_at(rest)?;
    let flat = shell0.flat_state();
    let mut newton = NewtonSolver::new(&shell0, &scene.pins, design.solver().newton.clone())?;
    let eig = EigenSettings {
        nev: 2,
        guard: 6,
        tol: 1e-9,
        max_iterations: 400,
    };
    let mut step = step0;
    let mut x = flat.clone();
    let mut samples: Vec<BranchSample> = Vec::new();
    let mut pts: Vec<(f64, f64)> = Vec::new();
    let mut states: Vec<Vec<f64>> = Vec::new();
    let mut t = rest;
    let mut prediction: Option<f64> = None;
    let mut last_change = f64::INFINITY;
    let mut lowest_vec = Vec::new();
    let mut partner: Option<Vec<f64>> = None;
    for _ in 0..settings.max_samples {
        // Next sample: march, or approach the predicted root (never past it).
        let next = match prediction {
            None => t + step,
            Some(p) => t + (0.7 * (p - t).max(0.0)).min(step),
        };
        if next > settings.max_param {
            return Err(CriticalError::NotFound(settings.max_param));
        }
        let shell = scene.shell_at(next)?;
        let mut trial = x.clone();
        let g_ref = newton.residual(&shell, &flat).ok().filter(|g| *g > 0.0);
        let fail = |cause| CriticalError::Solve {
            param_name: name,
            param: next,
            cause,
        };
        let report = match newton.solve(&shell, &mut trial, g_ref) {
            Ok(r) => r,
            Err(cause) => {
                // Too far for Newton from the last sample: halve the step and retry.
                step *= 0.5;
                if step < tol {
                    return Err(fail(cause));
                }
                prediction = prediction.map(|p| p.min(next));
                continue;
            }
        };
        let pairs = newton
            .lowest_eigenpairs(&shell, &trial, &eig)
            .map_err(fail)?;
        let mu = pairs.values[0];
        progress(&format!(
            "{name} = {next:.5}: lowest eigenvalue {mu:.3e}{}",
            prediction.map_or(String::new(), |p| format!(", critical point near {p:.5}"))
        ));
        if std::env::var_os("KIRI_DEBUG").is_some() {
            eprintln!(
                "critical: {name} = {next:.6e}: μ = {:?}, negative = {}, iterations {}",
                pairs.values, report.inertia.negative, report.iterations
            );
        }
        if mu <= 0.0 || report.inertia.negative > 0 {
            // Stepped past the critical point: shrink the approach from the last stable sample.
            prediction = Some(match prediction {
                Some(p) => p.min(next),
                None => next,
            });
            if (next - t).abs() < tol {
                break;
            }
            continue;
        }
        if let Some(&(_, mu_prev)) = pts.last() {
            if prediction.is_some() && mu >= mu_prev {
                // μ stopped falling: the imperfection zone; keep the last prediction.
                break;
            }
        }
        t = next;
        x = trial;
        states.push(x.clone());
        lowest_vec = pairs.vectors[0].clone();
        // The second-lowest mode: for a disc the sin kθ twin of the critical cos kθ mode
        // (split only by the mesh), which goes unstable with it.
        partner = pairs.vectors.get(1).cloned();
        samples.push(BranchSample {
            param: t,
            lowest_eigenvalue: mu,
            energy: report.energy,
        });
        pts.push((t, mu));
        if let Some(r) = extrapolate_root(&pts) {
            if pts.len() >= 3 {
                if let Some(p) = prediction {
                    last_change = (r - p).abs();
                }
                prediction = Some(r);
                if last_change < tol || mu < settings.stop_fraction * pts[0].1 {
                    break;
                }
            }
        }
    }
    let critical = prediction.ok_or(CriticalError::NotFound(t))?;
    let shell = scene.shell_at(t)?;
    let mode_k = mode_of(&shell, scene, &lowest_vec, &newton.free_dofs);
    let critical_dimensionless = match design {
        Design::Uniform(u) => Some(critical * scene.size_mm * scene.size_mm / u.layer.thickness_mm),
        Design::Bilayer(_) => None,
    };
    Ok(CriticalPoint {
        param: name,
        critical,
        critical_dimensionless,
        mode_k,
        last_change,
        samples,
        wall_s: start.elapsed().as_secs_f64(),
        faces: scene.mesh.faces.len(),
        last_state: (t, x),
        critical_mode: lowest_vec,
        critical_partner: partner,
        free_dofs: newton.free_dofs.clone(),
    })
}
