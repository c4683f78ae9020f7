//! `summary.json` of a run of a reduced model (the full shell's is
//! [`crate::forward::Summary`]); the fields the two share have the same names and units.

use serde::Serialize;

use super::clt::CltEstimate;
use super::fourier::HarmonicStability;
use super::select::{AxisymRun, ModelSelection};
use crate::design::Design;

/// The description of the axisymmetric model, stated in its summaries.
pub const AXISYM_MODEL: &str = "axisymmetric geometrically exact Kirchhoff–Love shell: \
    cubic Hermite meridian (r, z), the full shell's layer-integrated energy (same layers, \
    material law and prestrain), stability against Fourier harmonics k = 0, 2..6";

/// The description of the laminate estimate.
pub const CLT_MODEL: &str = "closed-form laminate plate theory (Timoshenko bimetal \
    curvature on the model's layers) and the spherical cap of that curvature";

/// `summary.json` of a reduced run.
#[derive(Clone, Debug, Serialize)]
pub struct ReducedSummary {
    /// The solve converged (always true for the closed form).
    pub converged: bool,
    /// The state is physical (a stable axisymmetric state of an uncut disc).
    pub valid: bool,
    /// The model that ran (description).
    pub model: &'static str,
    /// Which model ran, why, and its estimated error.
    pub model_selection: ModelSelection,
    /// `"bilayer"` or `"uniform"`.
    pub scene: &'static str,
    /// `"lambda"` or `"kappa0"`.
    pub param_name: &'static str,
    /// Its value.
    pub param: f64,
    /// Disc radius (mm).
    pub size_mm: f64,
    /// Elastic energy (kPa·mm³; `null` for the closed form).
    pub energy: Option<f64>,
    /// Centre height over the rim plane (mm).
    pub height_mm: f64,
    /// height_mm / R.
    pub height_over_size: f64,
    /// Deformed rim radius (mm; `null` for the closed form).
    pub rim_radius_mm: Option<f64>,
    /// Stable against every tested mode (`null` for the closed form, which cannot tell).
    pub stable: Option<bool>,
    /// Stable among axisymmetric states (k = 0).
    pub axisymmetric_stable: Option<bool>,
    /// Stability against each tested harmonic k ≥ 2.
    pub harmonics: Vec<HarmonicStability>,
    /// Mode number of the state: 0 (axisymmetric).
    pub mode_k: usize,
    /// Meridian elements (axisymmetric model).
    pub elements: Option<usize>,
    /// DOFs (4 per node) and free DOFs.
    pub dofs: Option<usize>,
    /// DOFs after the centre's conditions.
    pub free_dofs: Option<usize>,
    /// Newton iterations (continuation included).
    pub newton_iterations: usize,
    /// Accepted continuation steps.
    pub continuation_steps: usize,
    /// Final free-DOF gradient norm.
    pub residual: Option<f64>,
    /// The laminate estimate (curvature, interface strain, η) at this load.
    pub laminate: Option<CltEstimate>,
    /// Wall time (s).
    pub wall_s: f64,
    /// Units of every field.
    pub units: &'static str,
    /// The design that ran.
    pub design: Design,
}

const UNITS: &str = "mm, kPa, rad; energy kPa·mm³";

fn scene(design: &Design) -> &'static str {
    match design {
        Design::Bilayer(_) => "bilayer",
        Design::Uniform(_) => "uniform",
    }
}

impl ReducedSummary {
    /// The summary of an axisymmetric run.
    pub fn axisym(run: &AxisymRun, selection: ModelSelection) -> ReducedSummary {
        let d = &run.model.design;
        let h = run.state.height_mm();
        ReducedSummary {
            converged: true,
            valid: run.stable(),
            model: AXISYM_MODEL,
            model_selection: selection,
            scene: scene(d),
            param_name: d.param_name(),
            param: d.param(),
            size_mm: run.model.radius_mm,
            energy: Some(run.state.energy),
            height_mm: h,
            height_over_size: h / run.model.radius_mm,
            rim_radius_mm: Some(run.state.rim_radius_mm()),
            stable: Some(run.stable()),
            axisymmetric_stable: Some(run.state.axisym_stable),
            harmonics: run.harmonics.clone(),
            mode_k: 0,
            elements: Some(run.model.elements()),
            dofs: Some(run.model.dofs()),
            free_dofs: Some(run.model.free_dofs()),
            newton_iterations: run.state.newton_iterations,
            continuation_steps: run.state.continuation_steps,
            residual: Some(run.state.residual),
            laminate: CltEstimate::of(d),
            wall_s: run.wall_s,
            units: UNITS,
            design: d.clone(),
        }
    }

    /// The summary of a laminate estimate of `design` (an uncut disc).
    pub fn clt(
        design: &Design,
        c: &CltEstimate,
        selection: ModelSelection,
        wall_s: f64,
    ) -> ReducedSummary {
        let radius = match design {
            Design::Bilayer(b) => b.radius_mm,
            Design::Uniform(u) => match u.domain {
                crate::design::Domain::Disc { radius_mm } => radius_mm,
                crate::design::Domain::Strip { length_mm, .. } => length_mm,
            },
        };
        ReducedSummary {
            converged: true,
            valid: true,
            model: CLT_MODEL,
            model_selection: selection,
            scene: scene(design),
            param_name: design.param_name(),
            param: design.param(),
            size_mm: radius,
            energy: None,
            height_mm: c.height_mm,
            height_over_size: c.height_mm / radius,
            rim_radius_mm: None,
            stable: None,
            axisymmetric_stable: None,
            harmonics: Vec::new(),
            mode_k: 0,
            elements: None,
            dofs: None,
            free_dofs: None,
            newton_iterations: 0,
            continuation_steps: 0,
            residual: None,
            laminate: Some(*c),
            wall_s,
            units: UNITS,
            design: design.clone(),
        }
    }
}
