//! Where the n-fold symmetric branch loses stability, from the sector model alone: follow
//! the branch with the sector solver (which stays on it past the critical point, since the
//! symmetry-breaking modes are not in its space), take the lowest eigenvalue of every
//! harmonic's pinned Bloch matrix, and locate the first zero of their minimum in the load
//! by bracketing and a safeguarded secant (Illinois) iteration.

use std::time::Instant;

use serde::Serialize;

use super::bloch::{BlochSystem, Harmonic};
use super::newton::{SectorSolveError, SectorSolver};
use super::orbit::{OrbitError, SectorMap};
use crate::design::Design;
use crate::scene::{Scene, SceneError};
use crate::solve::eigen::EigenSettings;
use crate::solve::linear::LinearError;

/// Settings of the sector critical-point search.
#[derive(Clone, Debug)]
pub struct SectorCriticalSettings {
    /// March step in the load (λ or κ0) while every harmonic is stable.
    pub step: f64,
    /// Tolerance on the critical load (λ or κ0).
    pub tol: f64,
    /// Give up beyond this load.
    pub max_param: f64,
}

/// One sample of the symmetric branch: the lowest pinned eigenvalue per harmonic.
#[derive(Clone, Debug, Serialize)]
pub struct HarmonicSample {
    /// Load (λ or κ0).
    pub param: f64,
    /// Disc energy (kPa·mm³): sectors × the sector's.
    pub energy: f64,
    /// Lowest eigenvalue of harmonic `k = 0..=n/2` (kPa·mm³ per unit DOF²).
    pub lowest: Vec<f64>,
}

/// The loss of stability found by the sector model.
#[derive(Clone, Debug, Serialize)]
pub struct SectorCritical {
    /// Critical load (λ or κ0).
    pub critical: f64,
    /// The harmonic that goes unstable (it stands for disc wavenumbers `k + m·n`, `n − k
    /// + m·n`).
    pub harmonic: usize,
    /// Width of the final bracket (load units).
    pub bracket: f64,
    /// Samples of the branch, in the order evaluated.
    pub samples: Vec<HarmonicSample>,
    /// Faces of the sector (the disc has sectors × as many).
    pub sector_faces: usize,
    /// Number of sectors.
    pub sectors: usize,
    /// Wall time (s).
    pub wall_s: f64,
}

/// Why the sector search failed.
#[derive(Debug, thiserror::Error)]
pub enum SectorCriticalError {
    /// The scene could not be built.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// The mesh is not cyclic.
    #[error("{0}")]
    Orbit(#[from] OrbitError),
    /// A solve failed.
    #[error("sector solve: {0}")]
    Solve(#[from] SectorSolveError),
    /// The linear algebra failed.
    #[error("{0}")]
    Linear(#[from] LinearError),
    /// The design cannot be reduced to a sector.
    #[error("{0}")]
    Unsupported(String),
    /// No loss of stability in range.
    #[error("no loss of stability found up to {0}")]
    NotFound(f64),
}

/// The sector count of a design's cyclic symmetry: its cut count (≥ 3), or `fallback` for
/// an uncut disc.
pub fn sectors_of(design: &Design, fallback: usize) -> Result<usize, String> {
    match design {
        Design::Bilayer(b) if b.pattern.n_c > 0 => {
            if b.pattern.n_c < 3 {
                Err(format!(
                    "the sector model needs at least 3 cuts (the design has {})",
                    b.pattern.n_c
                ))
            } else {
                Ok(b.pattern.n_c)
            }
        }
        _ => Ok(fallback),
    }
}

/// The sector model's branch follower with one Bloch system per harmonic.
pub struct SectorBranch {
    /// The scene on the cyclic mesh (the same mesh a full-disc comparison runs on).
    pub scene: Scene,
    /// The sector Newton solver.
    pub solver: SectorSolver,
    systems: Vec<BlochSystem>,
    eig: EigenSettings,
    /// Solved states `(load, sector state)`, sorted by load.
    pub states: Vec<(f64, Vec<f64>)>,
    first_step: f64,
}

impl SectorBranch {
    /// Builds the cyclic scene of `design` with `sectors` sectors and the solvers.
    pub fn new(
        design: &Design,
        sectors: usize,
        first_step: f64,
    ) -> Result<SectorBranch, SectorCriticalError> {
        let (scene, cyclic) = Scene::cyclic(design, sectors)?;
        let shell0 = scene.shell_at(design.param_rest())?;
        let map = SectorMap::new(&shell0, &cyclic)?;
        let systems = (0..=sectors / 2)
            .map(|k| BlochSystem::new(&shell0, &map, Harmonic { k, n: sectors }))
            .collect::<Result<Vec<_>, _>>()?;
        let solver = SectorSolver::new(&shell0, map, design.solver().newton.clone())?;
        Ok(SectorBranch {
            scene,
            solver,
            systems,
            eig: EigenSettings {
                nev: 2,
                guard: 6,
                tol: 1e-9,
                max_iterations: 400,
            },
            states: Vec::new(),
            first_step,
        })
    }

    /// Solves the sector at `param` (continuing from the nearest solved state below it)
    /// and returns the sample: energy and lowest eigenvalue per harmonic.
    pub fn sample(&mut self, param: f64) -> Result<HarmonicSample, SectorCriticalError> {
        let rest = self.scene.design.param_rest();
        let start = self
            .states
            .iter()
            .filter(|(t, _)| *t <= param)
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .cloned();
        let scene = &self.scene;
        let mut shell_at = |t: f64| {
            scene
                .shell_at(t)
                .map_err(|e| SectorSolveError::Scene(e.to_string()))
        };
        let (y, report) =
            self.solver
                .continue_to(&mut shell_at, rest, param, self.first_step, start)?;
        let pos = self.states.partition_point(|(t, _)| *t < param);
        self.states.insert(pos, (param, y));
        let mut lowest = Vec::with_capacity(self.systems.len());
        for s in self.systems.iter_mut() {
            lowest.push(s.lowest_eigenvalue(
                self.solver.map(),
                self.solver.entries(),
                &self.eig,
            )?);
        }
        Ok(HarmonicSample {
            param,
            energy: report.energy * self.solver.map().sectors as f64,
            lowest,
        })
    }
}

fn min_of(s: &HarmonicSample) -> (usize, f64) {
    s.lowest
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, f64::INFINITY))
}

/// Locates the first loss of stability of `design`'s n-fold symmetric branch with the
/// sector model on a cyclic mesh of `sectors` sectors.
pub fn sector_critical(
    design: &Design,
    sectors: usize,
    settings: &SectorCriticalSettings,
) -> Result<SectorCritical, SectorCriticalError> {
    let start = Instant::now();
    if !(settings.step > 0.0 && settings.tol > 0.0) {
        return Err(SectorCriticalError::Unsupported(
            "step and tolerance must be > 0".into(),
        ));
    }
    let mut branch = SectorBranch::new(design, sectors, settings.step)?;
    let rest = design.param_rest();
    let mut samples = Vec::new();
    let (mut lo, mut mu_lo) = (rest, f64::NAN);
    let mut t = rest;
    // March until some harmonic is unstable.
    let (hi, mu_hi) = loop {
        t += settings.step;
        if t > settings.max_param {
            return Err(SectorCriticalError::NotFound(settings.max_param));
        }
        let s = branch.sample(t)?;
        let (_, mu) = min_of(&s);
        samples.push(s);
        if mu <= 0.0 {
            break (t, mu);
        }
        (lo, mu_lo) = (t, mu);
    };
    if mu_lo.is_nan() {
        // Unstable at the first step: bracket from the stress-free state (stable).
        mu_lo = f64::INFINITY;
    }
    // Illinois iteration on μ_min(t) over [lo, hi].
    let (mut a, mut fa, mut b, mut fb) = (lo, mu_lo, hi, mu_hi);
    let mut side = 0i32;
    let mut harmonic = min_of(samples.last().expect("one sample")).0;
    while b - a > settings.tol {
        let secant = if fa.is_finite() {
            b - fb * (b - a) / (fb - fa)
        } else {
            0.5 * (a + b)
        };
        // Safeguard: stay inside the bracket, away from its ends.
        let m = secant.clamp(a + 0.05 * (b - a), b - 0.05 * (b - a));
        let s = branch.sample(m)?;
        let (k, fm) = min_of(&s);
        samples.push(s);
        if fm > 0.0 {
            (a, fa) = (m, fm);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (m, fm);
            harmonic = k;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    let critical = if fa.is_finite() {
        a - fa * (b - a) / (fb - fa)
    } else {
        0.5 * (a + b)
    };
    Ok(SectorCritical {
        critical,
        harmonic,
        bracket: b - a,
        samples,
        sector_faces: branch.solver.map().faces,
        sectors,
        wall_s: start.elapsed().as_secs_f64(),
    })
}
