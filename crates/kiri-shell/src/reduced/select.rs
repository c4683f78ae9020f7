//! Which model a scene needs: `auto` takes the cheapest one that can represent it at the
//! requested accuracy, and says why.
//!
//! - an uncut disc is solved by the axisymmetric model ([`super::axisym`]) and its state is
//!   tested against the harmonics k = 0, 2..6 ([`super::fourier`]); if it is stable, that is
//!   the answer (its error estimated by Richardson extrapolation from half the elements);
//!   if it is unstable, or does not converge, the full shell runs;
//! - the closed-form laminate estimate ([`super::clt`]) is taken only when its estimated
//!   error is within the requested accuracy (small loads);
//! - everything else (kirigami cuts, strips) runs the full shell.

use std::time::Instant;

use super::axisym::{Axisym, AxisymError, AxisymState};
use super::clt::CltEstimate;
use super::fourier::{harmonic_stability, HarmonicStability, DEFAULT_HARMONICS};
use crate::design::{Design, Domain};

/// The model asked for on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelRequest {
    /// The cheapest model that represents the scene at the requested accuracy.
    Auto,
    /// The closed-form laminate estimate (uncut discs).
    Clt,
    /// The axisymmetric 1D shell (uncut discs).
    Axisym,
    /// One sector of an n-fold kirigami disc with Bloch-wave stability (n_c ≥ 3 cuts).
    Sector,
    /// The full discrete shell.
    Full,
}

impl std::str::FromStr for ModelRequest {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(ModelRequest::Auto),
            "clt" => Ok(ModelRequest::Clt),
            "axisym" => Ok(ModelRequest::Axisym),
            "sector" => Ok(ModelRequest::Sector),
            "full" => Ok(ModelRequest::Full),
            _ => Err(format!(
                "unknown model {s:?} (auto, clt, axisym, sector, full)"
            )),
        }
    }
}

/// The model that ran.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// Closed-form laminate estimate.
    Clt,
    /// Axisymmetric 1D shell.
    Axisym,
    /// One sector with cyclic symmetry (on the cyclic mesh).
    Sector,
    /// Full discrete shell.
    Full,
}

/// What ran, why, and how far from the continuum answer it is estimated to be:
/// `summary.json`'s `model_selection`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ModelSelection {
    /// The model asked for.
    pub requested: ModelRequest,
    /// The model that ran.
    pub ran: ModelKind,
    /// Why this model.
    pub reason: String,
    /// Estimated relative error of the centre height against the continuum shell
    /// (dimensionless; `null` for the full shell, whose mesh error is not estimated per run:
    /// docs/verification.md gives its convergence).
    pub estimated_relative_error: Option<f64>,
    /// The requested accuracy (relative height) `auto` chose for.
    pub accuracy: f64,
}

/// A solved axisymmetric run with its stability and error estimate.
#[derive(Clone, Debug)]
pub struct AxisymRun {
    /// The model (mesh of the meridian).
    pub model: Axisym,
    /// Its equilibrium.
    pub state: AxisymState,
    /// Stability against the harmonics k = 2..6.
    pub harmonics: Vec<HarmonicStability>,
    /// Richardson estimate of the height's relative discretization error,
    /// `|H_n − H_{n/2}| / (2⁴ − 1) / H_n` (fourth-order convergence).
    pub estimated_relative_error: f64,
    /// Wall time (s), the half-mesh solve and the stability tests included.
    pub wall_s: f64,
}

impl AxisymRun {
    /// Stable against every tested mode: the axisymmetric Hessian and every `K_k`
    /// positive definite.
    pub fn stable(&self) -> bool {
        self.state.axisym_stable && self.harmonics.iter().all(|h| h.stable)
    }

    /// The first unstable harmonic (0 for an axisymmetric instability), if any.
    pub fn unstable_mode(&self) -> Option<usize> {
        if !self.state.axisym_stable {
            return Some(0);
        }
        self.harmonics.iter().find(|h| !h.stable).map(|h| h.k)
    }
}

/// The outcome of model selection.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// The closed-form estimate.
    Clt(CltEstimate, ModelSelection),
    /// The axisymmetric model.
    Axisym(Box<AxisymRun>, ModelSelection),
    /// The sector model must run (the caller runs it:
    /// [`super::sector::simulate::simulate_sector`]).
    Sector(ModelSelection),
    /// The full shell must run (the caller runs it); with why, and the axisymmetric run
    /// that was tried and rejected, if any.
    Full(ModelSelection, Option<Box<AxisymRun>>),
}

/// Why a requested reduced model cannot run.
#[derive(Debug, thiserror::Error)]
pub enum SelectError {
    /// The scene is outside the model's reach (bad input).
    #[error("{0}")]
    NotApplicable(String),
    /// The axisymmetric solve failed.
    #[error("{0}")]
    Axisym(AxisymError),
}

/// Meridian elements of the axisymmetric model: 32 uniform Hermite elements put the
/// height's discretization error below 1e-6 relative on the paper discs
/// (`reduced::axisym::tests::height_converges_at_fourth_order`).
pub const AXISYM_ELEMENTS: usize = 32;

/// Relative accuracy of the centre height that `auto` must meet unless told otherwise.
pub const DEFAULT_ACCURACY: f64 = 1e-3;

/// The design is an uncut disc: `Err` with the reason when it is not.
pub fn uncut_disc(design: &Design) -> Result<(), String> {
    match design {
        Design::Bilayer(b) if b.pattern.n_c > 0 => Err(format!(
            "the design has kirigami cuts (n_c = {}), which break the axial symmetry",
            b.pattern.n_c
        )),
        Design::Uniform(u) if matches!(u.domain, Domain::Strip { .. }) => {
            Err("the design is a strip, not a disc".into())
        }
        _ => Ok(()),
    }
}

/// Solves `design` with the axisymmetric model, estimates its error and tests its
/// stability.
pub fn run_axisym(design: &Design) -> Result<AxisymRun, AxisymError> {
    let start = Instant::now();
    let model = Axisym::new(design, AXISYM_ELEMENTS, 1.0)?;
    let state = model.solve()?;
    let coarse = Axisym::new(design, AXISYM_ELEMENTS / 2, 1.0)?.solve()?;
    let h = state.height_mm();
    let estimated_relative_error = if h > 0.0 {
        (h - coarse.height_mm()).abs() / 15.0 / h
    } else {
        0.0
    };
    let harmonics = harmonic_stability(&model, &state, DEFAULT_HARMONICS);
    Ok(AxisymRun {
        model,
        state,
        harmonics,
        estimated_relative_error,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Chooses the model for `design` (validated) under `request` at relative height
/// `accuracy`, running the reduced model where it is chosen.
pub fn select(
    design: &Design,
    request: ModelRequest,
    accuracy: f64,
) -> Result<Outcome, SelectError> {
    let selection = |ran, reason: String, err| ModelSelection {
        requested: request,
        ran,
        reason,
        estimated_relative_error: err,
        accuracy,
    };
    match request {
        ModelRequest::Full => Ok(Outcome::Full(
            selection(ModelKind::Full, "requested (--model full)".into(), None),
            None,
        )),
        ModelRequest::Sector => {
            match design {
                Design::Bilayer(b) if b.pattern.n_c >= 3 => {}
                _ => {
                    return Err(SelectError::NotApplicable(
                        "--model sector needs a kirigami disc with n_c ≥ 3 cuts (uncut discs: \
                         --model axisym or auto)"
                            .into(),
                    ))
                }
            }
            Ok(Outcome::Sector(selection(
                ModelKind::Sector,
                "requested (--model sector): the n_c-fold symmetric branch on a cyclic mesh, \
                 Bloch-wave stability over every harmonic; no self-contact"
                    .into(),
                None,
            )))
        }
        ModelRequest::Clt => {
            uncut_disc(design).map_err(|why| {
                SelectError::NotApplicable(format!(
                    "--model clt needs an uncut disc: {why}; use --model full or auto"
                ))
            })?;
            let c = CltEstimate::of(design).ok_or_else(|| {
                SelectError::NotApplicable("--model clt: no laminate estimate".into())
            })?;
            let err = c.estimated_relative_error;
            Ok(Outcome::Clt(
                c,
                selection(ModelKind::Clt, "requested (--model clt)".into(), Some(err)),
            ))
        }
        ModelRequest::Axisym => {
            uncut_disc(design).map_err(|why| {
                SelectError::NotApplicable(format!(
                    "--model axisym needs an uncut disc: {why}; use --model full or auto"
                ))
            })?;
            let run = run_axisym(design).map_err(SelectError::Axisym)?;
            let mut reason = "requested (--model axisym)".to_string();
            if let Some(k) = run.unstable_mode() {
                reason.push_str(&format!(
                    "; the axisymmetric state is UNSTABLE to the k = {k} mode, so the disc \
                     does not take it (run --model full)"
                ));
            }
            let err = run.estimated_relative_error;
            Ok(Outcome::Axisym(
                Box::new(run),
                selection(ModelKind::Axisym, reason, Some(err)),
            ))
        }
        ModelRequest::Auto => {
            if let Err(why) = uncut_disc(design) {
                return Ok(Outcome::Full(
                    selection(ModelKind::Full, format!("auto: {why}"), None),
                    None,
                ));
            }
            if let Some(c) = CltEstimate::of(design) {
                if c.estimated_relative_error <= accuracy {
                    let err = c.estimated_relative_error;
                    return Ok(Outcome::Clt(
                        c,
                        selection(
                            ModelKind::Clt,
                            format!(
                                "auto: uncut disc at small load (η = {:.3}); the laminate \
                                 estimate's error {:.1e} is within the accuracy {:.1e}",
                                c.eta, err, accuracy
                            ),
                            Some(err),
                        ),
                    ));
                }
            }
            let run = match run_axisym(design) {
                Ok(r) => r,
                Err(e) => {
                    return Ok(Outcome::Full(
                        selection(
                            ModelKind::Full,
                            format!("auto: the axisymmetric model failed ({e})"),
                            None,
                        ),
                        None,
                    ))
                }
            };
            if let Some(k) = run.unstable_mode() {
                return Ok(Outcome::Full(
                    selection(
                        ModelKind::Full,
                        format!(
                            "auto: uncut disc, but its axisymmetric state is unstable to the \
                             k = {k} mode (Fourier-harmonic stability), so the full shell runs"
                        ),
                        None,
                    ),
                    Some(Box::new(run)),
                ));
            }
            if run.estimated_relative_error > accuracy {
                return Ok(Outcome::Full(
                    selection(
                        ModelKind::Full,
                        format!(
                            "auto: the axisymmetric model's estimated error {:.1e} exceeds the \
                             accuracy {:.1e}",
                            run.estimated_relative_error, accuracy
                        ),
                        None,
                    ),
                    Some(Box::new(run)),
                ));
            }
            let err = run.estimated_relative_error;
            Ok(Outcome::Axisym(
                Box::new(run),
                selection(
                    ModelKind::Axisym,
                    "auto: uncut disc whose axisymmetric state is stable against k = 0 and \
                     k = 2..6 (Fourier-harmonic stability)"
                        .into(),
                    Some(err),
                ),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper(lambda: f64, cuts: &str) -> Design {
        serde_json::from_str(&format!(
            r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":{lambda}{cuts}}}"#
        ))
        .unwrap()
    }

    /// auto: kirigami → full; an uncut disc below its k = 2 bifurcation → axisym; past it
    /// (λ = 1.05 > λ_c ≈ 1.035) → full, with the unstable mode named; explicit axisym on a
    /// cut design → an error.
    #[test]
    fn auto_picks_by_scene_and_stability() {
        let cut = r#","pattern":{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4}"#;
        assert!(matches!(
            select(&paper(1.05, cut), ModelRequest::Auto, 1e-3).unwrap(),
            Outcome::Full(_, None)
        ));
        match select(&paper(1.02, ""), ModelRequest::Auto, 1e-3).unwrap() {
            Outcome::Axisym(run, sel) => {
                assert_eq!(sel.ran, ModelKind::Axisym);
                assert!(run.stable() && sel.estimated_relative_error.unwrap() < 1e-5);
            }
            o => panic!("{o:?}"),
        }
        match select(&paper(1.05, ""), ModelRequest::Auto, 1e-3).unwrap() {
            Outcome::Full(sel, Some(run)) => {
                assert_eq!(run.unstable_mode(), Some(2), "{sel:?}");
            }
            o => panic!("{o:?}"),
        }
        assert!(matches!(
            select(&paper(1.05, cut), ModelRequest::Axisym, 1e-3),
            Err(SelectError::NotApplicable(_))
        ));
    }
}
