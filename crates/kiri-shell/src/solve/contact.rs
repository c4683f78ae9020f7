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

use nalgebra::Vector3;

use super::ccd::{max_step, motion_bound};
use crate::energy::contact_barrier::{clearance, Barrier, ContactPair, PairDerivatives};
use crate::energy::contact_pairs::ContactMesh;
use crate::energy::shell::Shell;

/// κ doubles when the least clearance is below this fraction of d̂ and decreasing.
pub const TINY_CLEARANCE: f64 = 1e-2;

/// κ never grows beyond this multiple of `κ_min`.
pub const KAPPA_GROWTH_LIMIT: f64 = 1e6;

/// Margin of the pair list over d̂, in units of d̂ (see [`ContactState::update_active`]).
pub const LIST_MARGIN: f64 = 4.0;

/// Largest list margin, in units of d̂: a step moving vertices farther than half of it is
/// searched directly over its swept boxes instead.
pub const LIST_MARGIN_MAX: f64 = 20.0;

/// Longest vertex motion (mm) one line search may make with contact on: a step moving a
/// vertex farther starts at the fraction of its length that moves it this far. Bounds the
/// swept boxes CCD searches (a Newton step along a soft mode can be centimetres long and
/// is then cut by the line search anyway).
pub const MAX_SWEEP_MM: f64 = 2.0;

/// Self-contact settings of a design's solver (defaults in brackets).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ContactSettings {
    /// Barrier contact on [false]: off, a state may pass through itself (the independent
    /// self-intersection check reports it).
    pub enabled: bool,
    /// With `enabled` false: a converged state that passes through itself is solved again
    /// from flat with the barrier on [true] (`auto`; false: `off`, the state is reported as
    /// not physical).
    pub auto: bool,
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
            auto: true,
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
    /// Pair-list rebuilds (BVH searches).
    pub list_rebuilds: usize,
    /// Pairs in the list at the last assembly.
    pub list_pairs: usize,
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
    /// Every pair with clearance below `d̂ + list_margin` at `list_origin`.
    list: Vec<ContactPair>,
    /// Vertex positions where the list was built (empty: no list).
    list_origin: Vec<f64>,
    /// The list's margin over d̂ (mm).
    list_margin: f64,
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
            list: Vec::new(),
            list_origin: Vec::new(),
            list_margin: 0.0,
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
        // The offsets changed with the thickness.
        self.list_origin.clear();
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

    /// Whether the list still holds every pair that can have clearance below d̂ at `x`
    /// (and, with `step`, anywhere on the segment from `x` to `x + step`): no vertex has
    /// moved (or moves) farther than half the margin from where the list was built, so no
    /// pair's distance changed by more than the margin.
    fn list_covers(&self, x: &[f64], step: Option<&[f64]>) -> bool {
        if self.list_origin.is_empty() {
            return false;
        }
        let half = 0.5 * self.list_margin;
        let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        (0..self.list_origin.len() / 3).all(|v| {
            let moved = norm([0, 1, 2].map(|k| x[3 * v + k] - self.list_origin[3 * v + k]));
            let ahead = step.map_or(0.0, |p| norm([0, 1, 2].map(|k| p[3 * v + k])));
            moved + ahead <= half
        })
    }

    /// Rebuilds the list at `x` with margin `margin` (mm): BVH candidates, kept when their
    /// clearance is below `d̂ + margin`.
    fn rebuild_list(&mut self, x: &[f64], margin: f64) {
        use rayon::prelude::*;
        let boxes = self.mesh.vertex_boxes(x, None);
        let extra = self.barrier.dhat + margin;
        let candidates = self.mesh.candidates(&boxes, extra);
        self.list = candidates
            .into_par_iter()
            .filter(|p| clearance(p, x) < extra)
            .collect();
        self.list_origin = x[..3 * self.mesh.reference.len()].to_vec();
        self.list_margin = margin;
        self.report.list_rebuilds += 1;
        if std::env::var_os("KIRI_DEBUG").is_some() {
            eprintln!(
                "contact: pair list rebuilt (margin {margin:.3e} mm): {} pairs",
                self.list.len()
            );
        }
    }

    /// Finds the pairs active at `x` (clearance below d̂), and applies κ's growth rule when
    /// `adapt`. The pairs come from a list of those within `d̂ + m` (margin `m` =
    /// [`LIST_MARGIN`]` · d̂` or more) of clearance where it was built, rebuilt by a BVH
    /// search over the state's triangles once a vertex has moved by `m/2` (a Verlet list:
    /// until then no pair outside it can be within d̂). Returns the number of active pairs,
    /// or the penetration when a pair is at or below zero clearance.
    pub fn update_active(&mut self, x: &[f64], adapt: bool) -> Result<usize, Penetration> {
        use rayon::prelude::*;
        let t0 = Instant::now();
        if !self.list_covers(x, None) {
            self.rebuild_list(x, LIST_MARGIN * self.barrier.dhat);
        }
        let clear: Vec<f64> = self.list.par_iter().map(|p| clearance(p, x)).collect();
        let mut min = (f64::INFINITY, 0.0);
        self.active.clear();
        for (p, &c) in self.list.iter().zip(&clear) {
            if c < min.0 || c.is_nan() {
                min = (c, c + p.offset);
            }
            if c < self.barrier.dhat {
                self.active.push(*p);
            }
        }
        self.report.candidate_pairs = self.list.len();
        self.report.list_pairs = self.list.len();
        self.report.active_pairs = self.active.len();
        self.report.min_clearance_mm = min.0.is_finite().then_some(min.0);
        self.report.min_distance_mm = min.0.is_finite().then_some(min.1);
        self.report.time_s += t0.elapsed().as_secs_f64();
        if min.0.is_nan() || min.0 <= 0.0 {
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

    /// Prepares a line search from `x` along `step` (full DOF vector), over the part of
    /// the step that moves no vertex farther than [`MAX_SWEEP_MM`]: the pairs that can
    /// come within d̂ of clearance on that segment (from the list when it covers it, rebuilt with a margin of 2.2 times the step's largest vertex motion when
    /// that is at most [`LIST_MARGIN_MAX`]` · d̂`, else a BVH search over the swept boxes),
    /// kept when `clearance − l_p < d̂` (`l_p` [`crate::solve::ccd::motion_bound`]); and
    /// the largest step in (0, 1] additive CCD certifies for them, at most that part (0 if
    /// a pair starts at zero clearance).
    pub fn prepare_step(&mut self, x: &[f64], step: &[f64]) -> f64 {
        use rayon::prelude::*;
        let t0 = Instant::now();
        let nv = self.mesh.reference.len();
        let full = (0..nv)
            .map(|v| {
                (step[3 * v].powi(2) + step[3 * v + 1].powi(2) + step[3 * v + 2].powi(2)).sqrt()
            })
            .fold(0.0f64, f64::max);
        // The part of the step searched: at most MAX_SWEEP_MM of vertex motion.
        let reach = if full > MAX_SWEEP_MM {
            MAX_SWEEP_MM / full
        } else {
            1.0
        };
        let scaled: Vec<f64>;
        let part: &[f64] = if reach < 1.0 {
            scaled = step.iter().map(|v| v * reach).collect();
            &scaled
        } else {
            step
        };
        let largest = reach * full;
        let dhat = self.barrier.dhat;
        let direct;
        let candidates: &[ContactPair] = if self.list_covers(x, Some(part)) {
            &self.list
        } else if 2.2 * largest <= LIST_MARGIN_MAX * dhat {
            self.rebuild_list(x, (2.2 * largest).max(LIST_MARGIN * dhat));
            &self.list
        } else {
            let boxes = self.mesh.vertex_boxes(x, Some(part));
            direct = self.mesh.candidates(&boxes, dhat);
            &direct
        };
        let point = |a: &[f64], v: usize| Vector3::new(a[3 * v], a[3 * v + 1], a[3 * v + 2]);
        self.swept = candidates
            .par_iter()
            .filter(|p| {
                let q = p.vertices.map(|v| point(part, v));
                let mean = (q[0] + q[1] + q[2] + q[3]) / 4.0;
                clearance(p, x) - motion_bound(p.kind, &q.map(|v| v - mean)) < dhat
            })
            .copied()
            .collect();
        let t = reach * max_step(&self.swept, x, part);
        if t < 1.0 {
            self.report.ccd_cuts += 1;
        }
        self.report.time_s += t0.elapsed().as_secs_f64();
        if std::env::var_os("KIRI_DEBUG").is_some() {
            eprintln!(
                "contact: step's largest vertex motion {full:.3e} mm, {} candidates, {} swept, CCD step {t:.3e}, {:.3} s",
                candidates.len(),
                self.swept.len(),
                t0.elapsed().as_secs_f64()
            );
        }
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
