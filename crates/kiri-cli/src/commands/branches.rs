//! `kiri-design branches`: every equilibrium branch in a parameter range.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use kiri_shell::design::Design;
use kiri_shell::stability::branches::{trace_branches_reporting, BranchSettings, SymmetricModel};

use super::input::bad;
use super::output::{prepare_out_dir, write_json};
use super::plot::branch_diagram;
use super::progress::spinner;
use super::size_check::check_size;

/// Find the equilibrium branches of a design between two load values, follow them, and
/// classify them.
///
/// Method: the primary branch is what a minimizer follows from the flat state; the
/// symmetric branch is followed past its bifurcation by unshifted Newton (--model full) or
/// over the whole range by the sector model (--model sector); other branches come from
/// multi-start (k-fold rim-wave perturbations of the primary state, minimized) at the --at
/// values and are followed up and down the grid while their mode persists. Where a followed
/// branch ends at a fold, pseudo-arclength continuation goes around it onto the branch's
/// unstable part (a branch of its own in the files) and follows it while it stays in range
/// and keeps its rim wave, e.g. back to the bifurcation a subcritical branch came from.
///
/// Writes into DIR:
///   branches.csv   branch, lambda (or kappa0), energy (kPa·mm³), height_mm, mode_k, stable,
///                  min_eigenvalue (lowest eigenvalue of the rigid-mode-free Hessian),
///                  self_intersections (triangle pairs passing through each other:
///                  without --contact such a state is marked, not physical)
///   branches.svg   energy and H vs the parameter per branch; stable solid, unstable dashed
///   critical.json  bifurcations (parameter, mode k, precision), energy crossings (parameter
///                  where two branches of different modes have equal energy), branch ends
///                  (where a followed branch stops inside the range, bisected to 1e-4: a
///                  fold, a mode change or a failed solve), branch origins, contact
///
/// With --contact (or the design's solver.contact.enabled) every full-disc solve carries
/// the self-contact barrier from the start, so no state passes through itself and the
/// energies include the barrier's; the critical-point search and the sector model run
/// without it (their states are symmetric and far from touching). There is no `auto`
/// here: a branch study compares states, so they all need the same energy.
#[derive(Args)]
#[command(verbatim_doc_comment)]
pub struct BranchesArgs {
    /// Design file (JSON).
    #[arg(long, value_name = "FILE.json")]
    pub design: PathBuf,
    /// First parameter value (λ or κ0).
    #[arg(long)]
    pub from: f64,
    /// Last parameter value.
    #[arg(long)]
    pub to: f64,
    /// Grid intervals between --from and --to.
    #[arg(long, default_value_t = 12)]
    pub intervals: usize,
    /// Parameter values (grid points) at which to multi-start; default: --to.
    #[arg(long, value_delimiter = ',')]
    pub at: Vec<f64>,
    /// Rim wavenumbers of the multi-start perturbations.
    #[arg(long, value_delimiter = ',', default_value = "2,3,4,5")]
    pub modes: Vec<usize>,
    /// Override the mesh's target edge length (mm).
    #[arg(long, value_name = "H")]
    pub edge_mm: Option<f64>,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Run even when the mesh is estimated to need more memory than this machine has
    /// available (otherwise refused with exit status 2 before any work).
    #[arg(long)]
    pub allow_large_mesh: bool,
    /// Model of the n_c-fold symmetric branch. full: the whole disc with the critical
    /// modes held past the bifurcation (on the design's mesh). sector: one sector on a
    /// cyclic mesh with Bloch-wave stability, which follows the symmetric branch over the
    /// whole range (stable or not), so E of the symmetric state and of the branches that
    /// break its symmetry exist at the same λ; every branch then runs on the cyclic mesh
    /// (kirigami discs with n_c ≥ 3).
    #[arg(long, value_name = "MODEL", default_value = "full", value_parser = ["full", "sector"])]
    pub model: String,
    /// Solve every full-disc state with the self-contact barrier (as the design's
    /// `solver.contact.enabled` does).
    #[arg(long)]
    pub contact: bool,
}

/// Runs the command.
pub fn run(a: BranchesArgs) -> Result<()> {
    let mut design = Design::load(&a.design).map_err(bad)?;
    if let Some(h) = a.edge_mm {
        design.mesh_mut().edge_mm = h;
    }
    design.validate().map_err(bad)?;
    let size = check_size(&design, a.allow_large_mesh)?;
    let mut settings =
        BranchSettings::for_design(&design, a.from, a.to, a.intervals, &a.at, &a.modes)
            .map_err(bad)?;
    settings.symmetric =
        SymmetricModel::for_design(&a.model, &design).map_err(|e| bad(format!("--{e}")))?;
    prepare_out_dir(&a.out).map_err(|e| bad(format!("{e:#}")))?;
    if a.contact {
        design.solver_mut().contact.enabled = true;
    }
    if design.solver().contact.enabled && settings.symmetric == SymmetricModel::Sector {
        eprintln!(
            "note: with --model sector the symmetric branch runs without self-contact; the \
             other branches' full-disc solves carry the barrier"
        );
    }
    let what = format!("tracing branches on ~{} faces", size.faces);
    let bar = spinner(false, what.clone());
    let report = trace_branches_reporting(&design, &settings, &mut |line| {
        bar.set_message(format!("{what}: {line}"))
    });
    bar.finish_and_clear();
    let report = report?;
    let mut csv = format!(
        "branch,{},energy_kpa_mm3,height_mm,mode_k,stable,min_eigenvalue,self_intersections\n",
        report.param
    );
    for p in &report.points {
        writeln!(
            csv,
            "{},{:.6},{:.9e},{:.6},{},{},{:.6e},{}",
            p.branch,
            p.param,
            p.energy,
            p.height_mm,
            p.mode_k,
            p.stable,
            p.min_eigenvalue,
            p.self_intersections
        )?;
    }
    kiri_mesh::write_atomic(&a.out.join("branches.csv"), csv.as_bytes())?;
    branch_diagram(&report, &a.out.join("branches.svg"))?;
    write_json(
        &a.out.join("critical.json"),
        &report.critical_json(settings.symmetric),
    )?;
    eprintln!(
        "{} branches, {} points, {} bifurcations, {} energy crossings, {} branch ends, {:.1} s → {}",
        report.origins.len(),
        report.points.len(),
        report.bifurcations.len(),
        report.crossings.len(),
        report.ends.len(),
        report.wall_s,
        a.out.display()
    );
    Ok(())
}
