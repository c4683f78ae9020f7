//! `kiri-design critical`: where the design's symmetric branch first loses stability.

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, ValueEnum};
use kiri_shell::design::Design;
use kiri_shell::stability::critical::{find_critical, CriticalSettings};

use super::input::bad;
use super::progress::spinner;
use super::size_check::check_size;

/// The load parameter to search in.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Param {
    /// Prestretch λ (bilayer designs).
    Lambda,
    /// Natural curvature κ0, 1/mm (uniform designs).
    Kappa0,
}

/// Locate where the symmetric branch (k = 0 uncut, n_c-fold with cuts) first loses
/// stability, following the stable branch from the stress-free state and extrapolating the
/// lowest eigenvalue of the rigid-mode-free Hessian to zero from the stable side.
///
/// Prints JSON: { "param", "critical", "critical_dimensionless" (κ0R²/h, uniform only),
/// "mode_k" (dominant rim wavenumber of the critical eigenvector), "last_change" (precision
/// of the extrapolation), "samples": [{param, lowest_eigenvalue, energy}], "wall_s", "faces" }.
#[derive(Args)]
#[command(verbatim_doc_comment)]
pub struct CriticalArgs {
    /// Design file (JSON).
    #[arg(long, value_name = "FILE.json")]
    pub design: PathBuf,
    /// Parameter to search in (must match the design kind).
    #[arg(long, value_enum)]
    pub param: Param,
    /// Override the mesh's target edge length (mm).
    #[arg(long, value_name = "H")]
    pub edge_mm: Option<f64>,
    /// First march step in the parameter (default 0.02 in λ, 0.4·h/R² in κ0).
    #[arg(long)]
    pub step: Option<f64>,
    /// Search no further than this parameter value [λ: the model's limit, 3; κ0: none].
    #[arg(long)]
    pub max: Option<f64>,
    /// Run even when the mesh is estimated to need more memory than this machine has
    /// available (otherwise refused with exit status 2 before any work).
    #[arg(long)]
    pub allow_large_mesh: bool,
}

/// Runs the command.
pub fn run(a: CriticalArgs) -> Result<()> {
    let mut design = Design::load(&a.design).map_err(bad)?;
    match (a.param, &design) {
        (Param::Lambda, Design::Bilayer(_)) | (Param::Kappa0, Design::Uniform(_)) => {}
        (Param::Lambda, _) => return Err(bad("--param lambda needs a bilayer design")),
        (Param::Kappa0, _) => return Err(bad("--param kappa0 needs a uniform design")),
    }
    if let Some(h) = a.edge_mm {
        design.mesh_mut().edge_mm = h;
    }
    design.validate().map_err(bad)?;
    let size = check_size(&design, a.allow_large_mesh)?;
    let settings = CriticalSettings::for_design(&design, a.step, a.max).map_err(bad)?;
    let bar = spinner(
        false,
        format!("searching for the critical load on ~{} faces", size.faces),
    );
    let c = find_critical(&design, &settings);
    bar.finish_and_clear();
    let c = c?;
    super::output::print_stdout(&(serde_json::to_string_pretty(&c)? + "\n"))
}
