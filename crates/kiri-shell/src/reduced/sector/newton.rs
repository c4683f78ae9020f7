//! Equilibria of the sector model: Newton on the sector DOFs with the cyclic
//! identification built in (harmonic 0, pinned: the centre on the axis and at height 0, one
//! rim vertex of the sector side held against the rotation about the axis), the full
//! solver's tolerances ([`NewtonSettings`]: relative gradient tolerance, iteration and
//! backtracking caps, Armijo constant), a unit-consistent diagonal shift where the Hessian
//! is not positive definite, and continuation in the load from the flat state.

use super::assembly::{HessEntry, SectorShell};
use super::bloch::{pinned_components, Harmonic, Rigid, ScatterMap};
use super::orbit::SectorMap;
use super::pattern::SectorPattern;
use crate::energy::shell::{Shell, ShellError};
use crate::solve::linear::{Inertia, LdltSolver, LinearError};
use crate::solve::newton::NewtonSettings;

/// Why a sector solve failed.
#[derive(Debug, thiserror::Error)]
pub enum SectorSolveError {
    /// The energy could not be evaluated.
    #[error("{0}")]
    Shell(#[from] ShellError),
    /// The linear algebra failed.
    #[error("{0}")]
    Linear(#[from] LinearError),
    /// Newton ran out of iterations.
    #[error("sector Newton did not converge in {iterations} iterations (residual {residual:.3e}, target {target:.3e})")]
    NotConverged {
        /// Iterations used.
        iterations: usize,
        /// Last free gradient norm (kPa·mm²).
        residual: f64,
        /// The tolerance it had to reach.
        target: f64,
    },
    /// The shell at a load could not be built.
    #[error("{0}")]
    Scene(String),
    /// The line search found no decrease.
    #[error("sector line search failed at iteration {0}")]
    LineSearch(usize),
    /// The continuation step fell below its floor.
    #[error("sector continuation stalled at {param:.6} (step below {floor:e})")]
    Stalled {
        /// Last load reached.
        param: f64,
        /// Smallest step tried.
        floor: f64,
    },
}

/// The result of one sector solve.
#[derive(Clone, Debug)]
pub struct SectorReport {
    /// Newton iterations.
    pub iterations: usize,
    /// Sector energy (kPa·mm³); the disc's is `sectors ×` this.
    pub energy: f64,
    /// Final free gradient norm (kPa·mm², per sector DOF).
    pub residual: f64,
    /// Inertia of the pinned harmonic-0 Hessian at the solution.
    pub inertia: Inertia,
}

/// A Newton solver for one sector map (pattern and symbolic factorization built once).
pub struct SectorSolver {
    map: SectorMap,
    pattern: SectorPattern,
    solver: LdltSolver,
    settings: NewtonSettings,
    values: Vec<f64>,
    entries: Vec<HessEntry>,
    scatter: ScatterMap,
}

impl SectorSolver {
    /// A solver for the sector of `shell` (any load: only the mesh is used) through `map`.
    pub fn new(
        shell: &Shell,
        map: SectorMap,
        settings: NewtonSettings,
    ) -> Result<SectorSolver, LinearError> {
        let h = Harmonic {
            k: 0,
            n: map.sectors,
        };
        let pinned = pinned_components(&map, h, Rigid::Pinned);
        let pattern = SectorPattern::new(shell, &map, 1, &pinned);
        let solver = LdltSolver::new(&pattern.pattern)?;
        let values = vec![0.0; pattern.pattern.nnz()];
        Ok(SectorSolver {
            map,
            pattern,
            solver,
            settings,
            values,
            entries: Vec::new(),
            scatter: ScatterMap::default(),
        })
    }

    /// Number of free DOFs of the sector solve.
    pub fn n_free(&self) -> usize {
        self.pattern.pattern.n
    }

    /// The sector map.
    pub fn map(&self) -> &SectorMap {
        &self.map
    }

    /// The sector Hessian entries of the last evaluation with Hessian (at the last solution
    /// after [`Self::solve`]).
    pub fn entries(&self) -> &[HessEntry] {
        &self.entries
    }

    fn free_norm(&self, g: &[f64]) -> f64 {
        self.pattern
            .component_of
            .iter()
            .map(|&c| g[c] * g[c])
            .sum::<f64>()
            .sqrt()
    }

    /// Free gradient norm of `shell` at sector state `y` (kPa·mm²).
    pub fn residual(&self, shell: &Shell, y: &[f64]) -> Result<f64, ShellError> {
        let sector = SectorShell::new(shell, &self.map);
        let nd = self.map.n_dofs();
        let (mut g, mut ga) = (vec![0.0; nd], vec![0.0; nd]);
        sector.evaluate(y, &mut g, &mut ga, None)?;
        Ok(self.free_norm(&g))
    }

    fn assemble(&mut self) {
        if !self.scatter.fits(&self.entries) {
            let h = Harmonic {
                k: 0,
                n: self.map.sectors,
            };
            self.scatter = ScatterMap::new(&self.map, &self.entries, h, &self.pattern);
        }
        self.scatter.fill(&self.entries, &mut self.values);
    }

    /// Solves for the sector equilibrium of `shell` from `y` (updated in place); converged
    /// when the free gradient norm is below `rel_tol · g_ref` (`g_ref`: the first residual
    /// if `None`) or the round-off floor.
    pub fn solve(
        &mut self,
        shell: &Shell,
        y: &mut [f64],
        g_ref: Option<f64>,
    ) -> Result<SectorReport, SectorSolveError> {
        let nd = self.map.n_dofs();
        let s = self.settings.clone();
        let (mut g, mut ga) = (vec![0.0; nd], vec![0.0; nd]);
        let mut reference = g_ref;
        let mut trial = y.to_vec();
        let mut iteration = 0;
        loop {
            let mut entries = std::mem::take(&mut self.entries);
            let energy = SectorShell::new(shell, &self.map).evaluate(
                y,
                &mut g,
                &mut ga,
                Some(&mut entries),
            )?;
            self.entries = entries;
            let residual = self.free_norm(&g);
            let g_ref = *reference.get_or_insert(residual);
            let floor = 1e-13 * self.free_norm(&ga);
            let target = (s.rel_tol * g_ref).max(floor);
            self.assemble();
            if residual <= target {
                let inertia = self.solver.factorize(&self.values, 0.0)?;
                return Ok(SectorReport {
                    iterations: iteration,
                    energy,
                    residual,
                    inertia,
                });
            }
            if iteration >= s.max_iterations {
                return Err(SectorSolveError::NotConverged {
                    iterations: iteration,
                    residual,
                    target,
                });
            }
            // Newton step, shifted (relative to the diagonal) until positive definite.
            let mut rel = 0.0;
            loop {
                let ok = match self.solver.factorize_relative(&self.values, rel, 1e-12) {
                    Ok(inertia) => inertia.negative == 0 && inertia.zero == 0,
                    Err(LinearError::ZeroPivot { .. }) => false,
                    Err(e) => return Err(e.into()),
                };
                if ok {
                    break;
                }
                rel = if rel == 0.0 { 1e-8 } else { rel * 10.0 };
                if rel > 1e6 {
                    return Err(SectorSolveError::LineSearch(iteration));
                }
            }
            let mut step: Vec<f64> = self.pattern.component_of.iter().map(|&c| -g[c]).collect();
            self.solver.solve_in_place(&mut step)?;
            let slope: f64 = self
                .pattern
                .component_of
                .iter()
                .zip(&step)
                .map(|(&c, d)| g[c] * d)
                .sum();
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..=s.max_backtracks {
                trial.copy_from_slice(y);
                for (&c, d) in self.pattern.component_of.iter().zip(&step) {
                    trial[c] += alpha * d;
                }
                if let Ok(e) = SectorShell::new(shell, &self.map).energy(&trial) {
                    let decrease_ok = e <= energy + s.armijo * alpha * slope;
                    // Near convergence the decrease is below round-off: accept a full
                    // unshifted step that lowers the residual.
                    let roundoff = (e - energy).abs() <= 1e-12 * energy.abs().max(1e-300)
                        && alpha == 1.0
                        && rel == 0.0
                        && self.residual(shell, &trial)? < residual;
                    if decrease_ok || roundoff {
                        accepted = true;
                        break;
                    }
                }
                alpha *= 0.5;
            }
            if !accepted {
                return Err(SectorSolveError::LineSearch(iteration));
            }
            y.copy_from_slice(&trial);
            iteration += 1;
        }
    }

    /// Follows the sector's symmetric branch from the flat state of `shell_at(rest)` to
    /// `target` (λ or κ0) by continuation with a secant predictor, `step` the first load
    /// step; returns the state, the last report and the Newton iterations of all steps.
    /// `shell_at` builds the shell at a load.
    pub fn continue_to(
        &mut self,
        shell_at: &mut dyn FnMut(f64) -> Result<Shell, SectorSolveError>,
        rest: f64,
        target: f64,
        step: f64,
        start: Option<(f64, Vec<f64>)>,
    ) -> Result<(Vec<f64>, SectorReport, usize), SectorSolveError> {
        let mut total = 0;
        let flat = self.map.flat_state(&shell_at(rest)?);
        let (mut t, mut y) = start.unwrap_or((rest, flat.clone()));
        let mut previous: Option<(f64, Vec<f64>)> = None;
        let mut h = step.min((target - t).abs().max(1e-12)) * (target - t).signum();
        let floor = 1e-6 * step.abs();
        let mut last = None;
        while (target - t).abs() > 1e-14 * target.abs().max(1.0) || last.is_none() {
            let next = if (target - t).abs() <= h.abs() * 1.0001 {
                target
            } else {
                t + h
            };
            let shell = shell_at(next)?;
            let mut trial = y.clone();
            if let Some((tp, yp)) = &previous {
                let r = (next - t) / (t - tp);
                for ((v, a), b) in trial.iter_mut().zip(&y).zip(yp) {
                    *v = a + r * (a - b);
                }
            }
            let g_ref = self.residual(&shell, &flat).ok().filter(|g| *g > 0.0);
            match self.solve(&shell, &mut trial, g_ref) {
                Ok(report) => {
                    total += report.iterations;
                    previous = Some((t, std::mem::replace(&mut y, trial)));
                    t = next;
                    if report.iterations <= 6 {
                        h *= 1.5;
                    }
                    last = Some(report);
                }
                Err(e) => {
                    h *= 0.5;
                    if h.abs() < floor {
                        return Err(match e {
                            SectorSolveError::Shell(_)
                            | SectorSolveError::Linear(_)
                            | SectorSolveError::Scene(_) => e,
                            _ => SectorSolveError::Stalled { param: t, floor },
                        });
                    }
                }
            }
            if t == target {
                break;
            }
        }
        let report = last.ok_or(SectorSolveError::Stalled { param: t, floor })?;
        Ok((y, report, total))
    }
}
