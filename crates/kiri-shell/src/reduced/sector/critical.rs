//! Where the n-fold symmetric branch loses stability, from the sector model alone: follow
//! the branch with the sector solver (which stays on it past the critical point, since the
//! symmetry-breaking modes are not in its space), test every harmonic's pinned Bloch
//! matrix for a negative eigenvalue (the signs of its LDLᵀ pivots), and locate the first
//! load where one appears by marching and bisection. The zero crossing of a pinned matrix's
//! lowest eigenvalue is the free disc's (at an equilibrium the rigid modes are exact null
//! vectors the pins remove), so this is the disc's critical load on the same mesh.

use std::time::Instant;

use serde::Serialize;

use super::bloch::{BlochSystem, Harmonic};
use super::newton::{SectorReport, SectorSolveError, SectorSolver};
use super::orbit::{OrbitError, SectorMap};
use crate::design::Design;
use crate::scene::{Scene, SceneError};
use crate::solve::eigen::EigenSettings;
use crate::solve::linear::{Inertia, LinearError};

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
    /// Lowest eigenvalue of harmonic `k = 0..=n/2` (kPa·mm³ per unit DOF²; empty where
    /// only the inertia was computed).
    pub lowest: Vec<f64>,
    /// Negative eigenvalues of harmonic `k = 0..=n/2`'s pinned matrix (for `0 < k < n/2`,
    /// of `k` and `n − k` together).
    pub negative: Vec<usize>,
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
    last_energy: f64,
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
            last_energy: f64::NAN,
        })
    }

    /// Solves the sector at `param` (continuing from the nearest solved state below it)
    /// and returns the sample: energy and lowest eigenvalue per harmonic.
    pub fn sample(&mut self, param: f64) -> Result<HarmonicSample, SectorCriticalError> {
        self.solve_at(param)?;
        let report_energy = self.last_energy;
        let mut lowest = Vec::with_capacity(self.systems.len());
        for s in self.systems.iter_mut() {
            lowest.push(s.lowest_eigenvalue(
                self.solver.map(),
                self.solver.entries(),
                &self.eig,
            )?);
        }
        let negative = self.inertias()?.iter().map(|i| i.negative).collect();
        Ok(HarmonicSample {
            param,
            energy: report_energy,
            lowest,
            negative,
        })
    }

    /// Inertia of every harmonic's pinned matrix at the last solved state, `k = 0..=n/2`.
    pub fn inertias(&mut self) -> Result<Vec<Inertia>, SectorCriticalError> {
        let mut out = Vec::with_capacity(self.systems.len());
        for s in self.systems.iter_mut() {
            out.push(s.inertia(self.solver.map(), self.solver.entries())?);
        }
        Ok(out)
    }

    /// Solves the sector at `param` (continuing from the nearest solved state below it),
    /// keeps the state, and returns the last solve's report and the continuation's Newton
    /// iterations.
    pub fn solve_at(&mut self, param: f64) -> Result<(SectorReport, usize), SectorCriticalError> {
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
        let (y, report, iterations) =
            self.solver
                .continue_to(&mut shell_at, rest, param, self.first_step, start)?;
        let pos = self.states.partition_point(|(t, _)| *t < param);
        if self.states.get(pos).is_some_and(|(t, _)| *t == param) {
            self.states[pos].1 = y;
        } else {
            self.states.insert(pos, (param, y));
        }
        self.last_energy = report.energy * self.solver.map().sectors as f64;
        Ok((report, iterations))
    }

    /// Solves at `param` and returns the sample with every harmonic's negative-eigenvalue
    /// count only (LDLᵀ inertia: no eigen-solve).
    pub fn sample_inertia(&mut self, param: f64) -> Result<HarmonicSample, SectorCriticalError> {
        let all: Vec<usize> = (0..self.systems.len()).collect();
        self.sample_inertia_of(param, &all)
    }

    /// As [`Self::sample_inertia`], factorizing only the harmonics `which` (the others'
    /// counts are reported as 0).
    pub fn sample_inertia_of(
        &mut self,
        param: f64,
        which: &[usize],
    ) -> Result<HarmonicSample, SectorCriticalError> {
        self.solve_at(param)?;
        let mut negative = vec![0; self.systems.len()];
        for &k in which {
            negative[k] = self.systems[k]
                .inertia(self.solver.map(), self.solver.entries())?
                .negative;
        }
        Ok(HarmonicSample {
            param,
            energy: self.last_energy,
            lowest: Vec::new(),
            negative,
        })
    }
}

/// The first harmonic with a negative eigenvalue in `s`, if any.
fn unstable_harmonic(s: &HarmonicSample) -> Option<usize> {
    s.negative.iter().position(|&n| n > 0)
}

/// Locates the first loss of stability of `design`'s n-fold symmetric branch with the
/// sector model on a cyclic mesh of `sectors` sectors: march in `settings.step` until some
/// harmonic's pinned Bloch matrix has a negative eigenvalue (LDLᵀ inertia), then bisect on
/// that test to `settings.tol`, factorizing only the harmonics unstable at the bracket's
/// upper end. Only factorizations: no eigen-solve.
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
    let mut a = rest;
    let mut t = rest;
    let (mut b, mut harmonic) = loop {
        t += settings.step;
        if t > settings.max_param {
            return Err(SectorCriticalError::NotFound(settings.max_param));
        }
        let s = branch.sample_inertia(t)?;
        let unstable = unstable_harmonic(&s);
        samples.push(s);
        if let Some(k) = unstable {
            break (t, k);
        }
        a = t;
    };
    // Within the bracket only the harmonics unstable at its upper end can cross (the others
    // are stable at both ends; one that went unstable and back within a march step would
    // be missed by the march anyway).
    let unstable_at_b: Vec<usize> = samples
        .last()
        .map(|s: &HarmonicSample| {
            (0..s.negative.len())
                .filter(|&k| s.negative[k] > 0)
                .collect()
        })
        .unwrap_or_default();
    while b - a > settings.tol {
        let m = 0.5 * (a + b);
        let s = branch.sample_inertia_of(m, &unstable_at_b)?;
        match unstable_harmonic(&s) {
            Some(k) => {
                b = m;
                harmonic = k;
            }
            None => a = m,
        }
        samples.push(s);
    }
    let critical = 0.5 * (a + b);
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
