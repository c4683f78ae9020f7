//! Self-contact in the Newton solver (IPC): the barrier of [`crate::energy::contact_barrier`]
//! on the pairs the BVH finds near each other ([`crate::energy::contact_pairs`]) at every
//! assembly, and additive CCD ([`super::ccd`]) capping every line-search step so that no
//! accepted iterate has a pair at or below zero clearance.
//!
//! Parameters as IPC chooses them: the activation distance `d̂ = dhat_rel · ℓ` with `ℓ` the
//! diagonal of the flat reference's bounding box (IPC's default 10⁻³); the stiffness starts
//! at `κ_min = stiffness_scale · h̄`, `h̄` the mean diagonal entry of the elastic Newton
//! matrix over the free position DOFs (kPa·mm³/mm²: the elastic stiffness a vertex sees, so
//! a barrier Hessian `κ b''(c)` is of the elastic one's order once `c` is a fraction of
//! `d̂`), at the first assembly of every solve; and doubles (IPC's rule) whenever the least
//! clearance falls below [`TINY_CLEARANCE`]` · d̂` and is still decreasing, so the barrier
//! pushes such pairs back out instead of letting them sit at round-off distance.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::ccd::max_step;
use crate::energy::contact_barrier::{clearance, Barrier, ContactPair, PairDerivatives};
use crate::energy::contact_pairs::ContactMesh;
use crate::energy::shell::Shell;

/// κ doubles when the least clearance is below this fraction of d̂ and decreasing.
pub const TINY_CLEARANCE: f64 = 1e-2;

/// κ never grows beyond this multiple of `κ_min`.
pub const KAPPA_GROWTH_LIMIT: f64 = 1e6;

/// Self-contact settings of a design's solver (defaults in brackets).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ContactSettings {
    /// Barrier contact on [false]: off, a state may pass through itself (the independent
    /// self-intersection check reports it).
    pub enabled: bool,
    /// Activation distance d̂ over the flat reference's bounding-box diagonal [1e-3].
    pub dhat_rel: f64,
    /// A pair's offset is at most this fraction of its flat reference distance (0, 1) [0.4].
    pub offset_cap: f64,
    /// Initial stiffness over the mean elastic Hessian diagonal [1].
    pub stiffness_scale: f64,
}

impl Default for ContactSettings {
    fn default() -> Self {
        ContactSettings {
            enabled: false,
            dhat_rel: 1e-3,
            offset_cap: 0.4,
            stiffness_scale: 1.0,
        }
    }
}

impl ContactSettings {
    /// Checks the values; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.dhat_rel.is_finite() && self.dhat_rel > 0.0 && self.dhat_rel < 1.0) {
            return Err(format!(
                "solver.contact.dhat_rel must lie in (0, 1) (got {})",
                self.dhat_rel
            ));
        }
        if !(self.offset_cap.is_finite() && self.offset_cap > 0.0 && self.offset_cap < 1.0) {
            return Err(format!(
                "solver.contact.offset_cap must lie in (0, 1) (got {})",
                self.offset_cap
            ));
        }
        if !(self.stiffness_scale.is_finite() && self.stiffness_scale > 0.0) {
            return Err(format!(
                "solver.contact.stiffness_scale must be > 0 (got {})",
                self.stiffness_scale
            ));
        }
        Ok(())
    }
}

/// What the contact term did (cumulative counters over the solver's life; the state
/// figures at the last assembly, i.e. at the solution after a converged solve).
#[derive(Clone, Debug, Default, Serialize)]
pub struct ContactReport {
    /// Pairs with clearance below d̂ at the last assembly.
    pub active_pairs: usize,
    /// Candidate pairs (boxes within the offset plus d̂) at the last assembly.
    pub candidate_pairs: usize,
    /// Least clearance `d − ξ` over the candidates at the last assembly (mm; `None`: no
    /// candidate).
    pub min_clearance_mm: Option<f64>,
    /// Mid-surface distance `d` of that pair (mm).
    pub min_distance_mm: Option<f64>,
    /// Activation distance d̂ (mm).
    pub dhat_mm: f64,
    /// Stiffness κ at the last assembly (kPa·mm).
    pub kappa: f64,
    /// Times κ was doubled.
    pub kappa_doublings: usize,
    /// Symbolic re-analyses forced by contact pairs outside the matrix pattern.
    pub reanalyses: usize,
    /// Line searches whose first step CCD shortened.
    pub ccd_cuts: usize,
    /// Wall time in contact work: pair search, barrier derivatives, CCD, line-search
    /// barrier energies (s).
    pub time_s: f64,
}

/// The contact term's state in a Newton solver.
#[derive(Clone, Debug)]
pub struct ContactState {
    /// Settings.
    pub settings: ContactSettings,
    /// The mesh's primitives.
    pub mesh: ContactMesh,
    /// d̂ and the current κ.
    pub barrier: Barrier,
    /// κ_min of the current solve (`None` until its first assembly sets it).
    kappa_min: Option<f64>,
    /// Least clearance at the previous assembly (for κ's growth rule).
    previous_min: f64,
    /// Pairs with clearance below d̂ at the last assembly.
    active: Vec<ContactPair>,
    /// Pairs the current line-search step sweeps near each other.
    swept: Vec<ContactPair>,
    /// Vertex quads added to the Newton matrix's pattern.
    pub newton_quads: Vec<[usize; 4]>,
    /// Vertex quads added to the state-chart Hessian's pattern.
    pub hessian_quads: Vec<[usize; 4]>,
    /// Report.
    pub report: ContactReport,
}

/// Why the contact term cannot be evaluated: a pair at or below zero clearance (the state
/// passes through the sheet or into its thickness).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penetration {
    /// The least clearance found (mm, ≤ 0).
    pub clearance: f64,
}

impl ContactState {
    /// The contact term of `shell` (its mesh, its per-face thickness).
    pub fn new(shell: &Shell, settings: ContactSettings) -> ContactState {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &shell.reference {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let diag = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt();
        let dhat = settings.dhat_rel * diag;
        ContactState {
            mesh: ContactMesh::new(shell, settings.offset_cap),
            barrier: Barrier { dhat, kappa: 0.0 },
            settings,
            kappa_min: None,
            previous_min: f64::INFINITY,
            active: Vec::new(),
            swept: Vec::new(),
            newton_quads: Vec::new(),
            hessian_quads: Vec::new(),
            report: ContactReport {
                dhat_mm: dhat,
                ..Default::default()
            },
        }
    }

    /// Starts a solve on `shell` (its thickness at its load): κ is set anew at the first
    /// assembly.
    pub fn begin_solve(&mut self, shell: &Shell) {
        self.mesh.set_thickness(shell);
        self.kappa_min = None;
        self.previous_min = f64::INFINITY;
    }

    /// Whether κ still needs its scale (the first assembly of a solve).
    pub fn needs_stiffness(&self) -> bool {
        self.kappa_min.is_none()
    }

    /// Sets `κ = κ_min = stiffness_scale · h̄` from the mean elastic diagonal `h̄`
    /// (kPa·mm³/mm²).
    pub fn set_stiffness(&mut self, mean_diagonal: f64) {
        let k = self.settings.stiffness_scale * mean_diagonal.max(1e-300);
        self.kappa_min = Some(k);
        self.barrier.kappa = k;
        self.report.kappa = k;
    }

    fn gap(&self) -> f64 {
        self.mesh.max_offset() + self.barrier.dhat
    }

    /// Finds the pairs active at `x` (clearance below d̂) by a BVH over the state's
    /// triangles, and applies κ's growth rule when `adapt`. Returns the number of active
    /// pairs, or the penetration when a candidate is at or below zero clearance.
    pub fn update_active(&mut self, x: &[f64], adapt: bool) -> Result<usize, Penetration> {
        use rayon::prelude::*;
        let t0 = Instant::now();
        let boxes = self.mesh.vertex_boxes(x, None);
        let candidates = self.mesh.candidates(&boxes, self.gap());
        let clear: Vec<f64> = candidates.par_iter().map(|p| clearance(p, x)).collect();
        let mut min = (f64::INFINITY, 0.0);
        self.active.clear();
        for (p, &c) in candidates.iter().zip(&clear) {
            if c < min.0 {
                min = (c, c + p.offset);
            }
            if c < self.barrier.dhat {
                self.active.push(*p);
            }
        }
        self.report.candidate_pairs = candidates.len();
        self.report.active_pairs = self.active.len();
        self.report.min_clearance_mm = min.0.is_finite().then_some(min.0);
        self.report.min_distance_mm = min.0.is_finite().then_some(min.1);
        self.report.time_s += t0.elapsed().as_secs_f64();
        if !(min.0 > 0.0) && min.0.is_finite() || min.0.is_nan() {
            return Err(Penetration { clearance: min.0 });
        }
        if adapt {
            if let Some(k_min) = self.kappa_min {
                let tiny = TINY_CLEARANCE * self.barrier.dhat;
                if min.0 < tiny
                    && min.0 < self.previous_min
                    && self.barrier.kappa < KAPPA_GROWTH_LIMIT * k_min
                {
                    self.barrier.kappa *= 2.0;
                    self.report.kappa_doublings += 1;
                }
            }
            self.previous_min = min.0;
        }
        self.report.kappa = self.barrier.kappa;
        Ok(self.active.len())
    }

    /// Energy and derivatives of every active pair at `x` (the state of the last
    /// [`Self::update_active`]), in pair order; Hessians projected to PSD when `project`.
    pub fn derivatives(&mut self, x: &[f64], project: bool) -> Vec<(ContactPair, PairDerivatives)> {
        use rayon::prelude::*;
        let t0 = Instant::now();
        let b = self.barrier;
        let out = self
            .active
            .par_iter()
            .filter_map(|p| b.pair_derivatives(p, x, project).map(|d| (*p, d)))
            .collect();
        self.report.time_s += t0.elapsed().as_secs_f64();
        out
    }

    /// Prepares a line search from `x` along `step` (full DOF vector): the pairs whose boxes
    /// the motion sweeps within the offset plus d̂, and the largest step in (0, 1] additive
    /// CCD certifies for them (0 if a pair starts at zero clearance).
    pub fn prepare_step(&mut self, x: &[f64], step: &[f64]) -> f64 {
        let t0 = Instant::now();
        let boxes = self.mesh.vertex_boxes(x, Some(step));
        self.swept = self.mesh.candidates(&boxes, self.gap());
        let t = max_step(&self.swept, x, step);
        if t < 1.0 {
            self.report.ccd_cuts += 1;
        }
        self.report.time_s += t0.elapsed().as_secs_f64();
        t
    }

    /// The barrier energy at a state on the prepared step (kPa·mm³; +∞ at zero clearance),
    /// summed in pair order.
    pub fn swept_energy(&mut self, x: &[f64]) -> f64 {
        use rayon::prelude::*;
        let t0 = Instant::now();
        let b = self.barrier;
        let e: Vec<f64> = self.swept.par_iter().map(|p| b.pair_energy(p, x)).collect();
        self.report.time_s += t0.elapsed().as_secs_f64();
        e.iter().sum()
    }

    /// Adds the barrier gradient at a state on the prepared step to `grad` (full DOFs).
    pub fn add_swept_gradient(&mut self, x: &[f64], grad: &mut [f64]) {
        use rayon::prelude::*;
        let t0 = Instant::now();
        let b = self.barrier;
        let d: Vec<_> = self
            .swept
            .par_iter()
            .filter_map(|p| b.pair_derivatives(p, x, false).map(|d| (*p, d)))
            .collect();
        for (p, d) in &d {
            for (l, &v) in p.vertices.iter().enumerate() {
                for k in 0..3 {
                    grad[3 * v + k] += d.grad[3 * l + k];
                }
            }
        }
        self.report.time_s += t0.elapsed().as_secs_f64();
    }
}
