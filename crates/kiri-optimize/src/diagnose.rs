//! What the physics says about a design, beside its distance: the other stable states the
//! disc has at the design's λ (is the design the lowest-energy one, or metastable?), and
//! where the pattern's symmetric (n_c-fold) state loses stability compared with the λ whose
//! laminate curvature matches the target — the reason a deep target can be out of reach.

use std::time::Instant;

use kiri_shell::stability::branches::{equilibria_with_release, BranchPoint};
use kiri_shell::stability::critical::{find_critical, CriticalSettings};
use serde::Serialize;

use crate::space::{Space, Vars};
use crate::start::laminate_lambda;

/// Rim wavenumbers of the perturbations that look for other stable states.
pub const PROBE_MODES: [usize; 2] = [2, 3];
/// Amplitude of those perturbations (fraction of R).
pub const PROBE_AMPLITUDE: f64 = 0.05;

/// One stable state at the design's λ.
#[derive(Clone, Debug, Serialize)]
pub struct OtherState {
    /// Dominant rim mode k (0 = symmetric).
    pub mode_k: usize,
    /// Energy (kPa·mm³).
    pub energy: f64,
    /// Height of the centre above the rim plane (mm).
    pub height_mm: f64,
    /// Lowest eigenvalue of the Hessian without rigid modes (kPa·mm).
    pub min_eigenvalue: f64,
    /// No negative eigenvalue.
    pub stable: bool,
    /// This is the state continuation from flat reaches (the design's own).
    pub released: bool,
}

/// Loss of stability of the pattern's symmetric state in λ.
#[derive(Clone, Debug, Serialize)]
pub struct SymmetricLimit {
    /// λ at which the n_c-fold state loses stability.
    pub lambda_critical: f64,
    /// Rim wavenumber of the mode it loses stability to.
    pub mode_k: usize,
}

/// The physics around a design, on the design mesh.
#[derive(Clone, Debug, Serialize)]
pub struct Diagnosis {
    /// Cut count of the design.
    pub n_c: usize,
    /// Mesh edge of these solves (mm).
    pub edge_mm: f64,
    /// States found at the design's λ (continuation from flat and the stable minima reached
    /// from k-fold perturbations of it, k in [`PROBE_MODES`]), by energy.
    pub states: Vec<OtherState>,
    /// Why that search failed, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub states_error: Option<String>,
    /// Where the symmetric state loses stability (searched up to the design's λ); `None`
    /// when it stays stable that far (or the search failed).
    pub symmetric_limit: Option<SymmetricLimit>,
    /// Why that search failed, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub symmetric_limit_error: Option<String>,
    /// λ at which the uncut laminate's natural curvature (Timoshenko) is that of the target's
    /// fitted sphere.
    pub lambda_laminate: f64,
    /// Wall time (s).
    pub wall_s: f64,
}

impl Diagnosis {
    /// A sentence on why the target's curvature is or is not within the pattern's reach.
    pub fn physics_sentence(&self, lambda: f64) -> Option<String> {
        let Some(lim) = &self.symmetric_limit else {
            return None;
        };
        // A released state that is itself symmetric (k = 0 or a multiple of n_c) has found a
        // stable symmetric shape past the loss of stability: this is not what limits it.
        let symmetric = |k: usize| k == 0 || k.is_multiple_of(self.n_c.max(1));
        let released = self.states.iter().find(|s| s.released);
        if released.is_none_or(|s| symmetric(s.mode_k)) {
            return None;
        }
        if lim.lambda_critical < self.lambda_laminate {
            Some(format!(
                "this pattern's {}-fold symmetric cap loses stability to a k = {} mode at λ = {:.3}, below the λ = {:.3} at which the laminate curls to the target's sphere, so at λ = {lambda:.3} the disc takes a less symmetric shape",
                self.n_c, lim.mode_k, lim.lambda_critical, self.lambda_laminate
            ))
        } else {
            None
        }
    }
}

/// Diagnoses design `p` of `space` on its design mesh; `rho_mm` is the target's fitted sphere
/// radius and `lambda_max` the search's largest prestretch.
pub fn diagnose(space: &Space, p: &Vars, rho_mm: f64, lambda_max: f64) -> Diagnosis {
    let t0 = Instant::now();
    let design = space.design(p, space.edge_mm);
    let lambda = p[2];
    let states = equilibria_with_release(&design, lambda, &PROBE_MODES, PROBE_AMPLITUDE)
        .map(|(found, released)| {
            found
                .iter()
                .enumerate()
                .map(|(i, b): (usize, &BranchPoint)| OtherState {
                    mode_k: b.mode_k,
                    energy: b.energy,
                    height_mm: b.height_mm,
                    min_eigenvalue: b.min_eigenvalue,
                    stable: b.stable,
                    released: i == released,
                })
                .collect::<Vec<_>>()
        })
        .map_err(|e| e.to_string());
    let settings = CriticalSettings {
        tol: 2e-3,
        max_param: lambda,
        max_samples: 16,
        ..CriticalSettings::default()
    };
    let symmetric_limit = match find_critical(&design, &settings) {
        Ok(c) => Ok(Some(SymmetricLimit {
            lambda_critical: c.critical,
            mode_k: c.mode_k,
        })),
        Err(kiri_shell::stability::critical::CriticalError::NotFound(_)) => Ok(None),
        Err(e) => Err(e.to_string()),
    };
    let lambda_laminate = match space.layers.resolve() {
        Ok((bottom, top, _)) => laminate_lambda(&bottom, &top, rho_mm, lambda_max),
        Err(_) => f64::NAN,
    };
    let (states, states_error) = match states {
        Ok(v) => (v, None),
        Err(e) => (Vec::new(), Some(e)),
    };
    let (symmetric_limit, symmetric_limit_error) = match symmetric_limit {
        Ok(v) => (v, None),
        Err(e) => (None, Some(e)),
    };
    Diagnosis {
        n_c: space.n_c,
        edge_mm: space.edge_mm,
        states,
        states_error,
        symmetric_limit,
        symmetric_limit_error,
        lambda_laminate,
        wall_s: t0.elapsed().as_secs_f64(),
    }
}
