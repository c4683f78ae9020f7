//! `kiri-design simulate`: the equilibrium shape of one design.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use kiri_optimize::simulation::{failure_hint, failure_json, summary_json, Target};
use kiri_shell::design::{Design, Overrides};
use kiri_shell::forward::simulate;

use kiri_shell::reduced::select::{select, ModelRequest, Outcome, SelectError};
use kiri_shell::reduced::summary::ReducedSummary;

use super::input::bad;
use super::output::{prepare_out_dir, remove_stale_shapes, write_json, write_simulation};
use super::progress::spinner;
use super::size_check::check_size;

/// Solve the equilibrium shape of a design, starting flat at the stress-free load and
/// continuing in λ (bilayer) or κ0 (uniform layer) to the design's value.
///
/// Writes into DIR:
///   shape.obj     deformed mid-surface (reference surface = bonded interface), mm
///   shape.vtk     legacy VTK (ParaView): per-face `top_layer_coverage`, per-vertex `displacement_mm`
///   summary.json  converged, energy (kPa·mm³), height_mm (centre to best-fit rim plane),
///                 height_over_size (H/R), newton_iterations, continuation_steps, dofs,
///                 free_dofs, faces, vertices, wall_s, timings (assembly/factorization/solve/
///                 line search, s), stable (no negative eigenvalue of the rigid-mode-free
///                 Hessian, from the LDLᵀ inertia), negative_eigenvalues, rim_fourier
///                 (cos/sin/amplitude of the rim's offsets from its best-fit plane, k = 0..8, mm),
///                 mode_k (dominant k ≥ 2 with amplitude > 1% of R, else 0), model, units,
///                 self_intersections (triangle pairs, sharing no vertex, that pass through
///                 each other), min_clearance_mm (least distance between parts of the sheet
///                 more than 3 mean edge lengths apart on the flat sheet; 0 if it intersects),
///                 contact (enabled; auto_after_pairs; when on the active pairs, least
///                 clearance, d̂, κ, re-analyses, CCD cuts and time at the solution).
///
/// --model picks the model: `full` (the default: the discrete shell on a mesh), `axisym`
/// (the axisymmetric 1D shell, uncut discs only: milliseconds; tested against the harmonics
/// k = 0, 2..6, and refused with exit 1 when the state is unstable), `clt` (the closed-form
/// laminate estimate, uncut discs only) or `auto` (the cheapest of them that represents the
/// scene within --accuracy: an uncut disc whose axisymmetric state is stable runs axisym,
/// anything else the full shell), or `sector` (kirigami discs with n_c ≥ 3 cuts: one
/// sector of a cyclic mesh with the periodic identification built in, 1/n_c of the DOFs,
/// and Bloch-wave stability over every harmonic; the state is written for the whole disc,
/// summary.json's `sector` has each harmonic's lowest eigenvalue, and an unstable state is
/// refused with exit 1; no self-contact; `auto` does not pick it yet). summary.json's
/// model_selection says which model ran, why,
/// and its estimated relative height error. A reduced run writes summary.json, shape.obj
/// and shape.vtk (the surface of revolution) and profile.csv (the meridian); the closed form
/// writes summary.json only.
///
/// Self-contact is `auto` by default: a state that passes through itself is solved again
/// from flat with the barrier (as --contact does from the start), and summary.json's
/// contact.auto_after_pairs says how many triangle pairs intersected without it.
/// --no-contact turns that off.
///
/// Before any work the mesh is sized from the domain's area and the edge length: a warning
/// on stderr from about 100000 faces (≈ 1 GB); a mesh estimated to need more than 80% of the
/// machine's available memory is refused with exit status 2 unless --allow-large-mesh. Long
/// solves (from about 20000 faces) show a spinner with the elapsed time on a terminal.
///
/// A failed solve writes summary.json with "converged": false and the error (where it
/// failed: parameter value, step, residual), writes no shape files, and exits with status 1.
/// A converged state that is not physical ("valid": false: a layer inverted, det C ≤ 0; an
/// edge folded beyond π/2; or the sheet passing through itself, possible with --no-contact)
/// is not a result: summary.json (with the "diagnosis"), shape.obj and shape.vtk are still
/// written for inspection, the diagnosis is printed on stderr, and the exit status is 1.
#[derive(Args)]
#[command(verbatim_doc_comment)]
pub struct SimulateArgs {
    /// Design file (JSON; schema in docs/formats.md, examples in targets/designs/).
    #[arg(long, value_name = "FILE.json")]
    pub design: PathBuf,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Override the prestretch λ of a bilayer design.
    #[arg(long, value_name = "L")]
    pub lambda: Option<f64>,
    /// Override the natural curvature κ0 (1/mm) of a uniform design.
    #[arg(long, value_name = "K")]
    pub kappa0: Option<f64>,
    /// Override the mesh's target edge length (mm).
    #[arg(long, value_name = "H")]
    pub edge_mm: Option<f64>,
    /// Override the layers' material law: `neo_hookean` (the default: resists collapse under
    /// strong compression, accurate at finite strain) or `stvk` (St Venant–Kirchhoff, exact
    /// through the thickness; cheapest, for small strains).
    #[arg(long, value_name = "LAW", value_parser = ["stvk", "neo_hookean"])]
    pub material_law: Option<String>,
    /// Relative Newton tolerance on the gradient norm (default 1e-8).
    #[arg(long, value_name = "TOL")]
    pub tol: Option<f64>,
    /// Worker threads for assembly (default 1; the factorization is sequential, so results
    /// are bit-identical for any count).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Self-contact: IPC log barrier on point–triangle and edge–edge clearances (the
    /// layers' thickness subtracted) with additive CCD capping every line-search step, so
    /// no accepted state passes through itself (same as the design's
    /// `solver.contact.enabled`).
    #[arg(long, conflicts_with = "no_contact")]
    pub contact: bool,
    /// No self-contact at all: a state that passes through itself is reported as not
    /// physical (exit 1) instead of being solved again with contact (the default `auto`;
    /// `solver.contact.auto: false`).
    #[arg(long)]
    pub no_contact: bool,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
    /// Run even when the mesh is estimated to need more memory than this machine has
    /// available (otherwise refused with exit status 2 before any work).
    #[arg(long)]
    pub allow_large_mesh: bool,
    /// Model: full (discrete shell, default), axisym (uncut discs), clt (closed-form
    /// laminate estimate, uncut discs), sector (n_c-fold kirigami discs, n_c ≥ 3: one sector
    /// with Bloch-wave stability) or auto (the cheapest that represents the scene).
    #[arg(long, value_name = "MODEL", default_value = "full", value_parser = ["auto", "clt", "axisym", "sector", "full"])]
    pub model: String,
    /// Relative accuracy of the centre height that `--model auto` must meet.
    #[arg(long, value_name = "REL", default_value_t = kiri_shell::reduced::select::DEFAULT_ACCURACY)]
    pub accuracy: f64,
    /// Target surface (OBJ, mm): adds `target_distance` (two-way, after optimal rigid
    /// alignment: RMS and max/Hausdorff in mm, and the normalized objective) to the summary.
    #[arg(long, value_name = "TARGET.obj")]
    pub target: Option<PathBuf>,
}

/// Meshes with at least this many faces (estimated) show a spinner with the elapsed time
/// and the load reached (on a terminal): their solves take long enough to need one.
const PROGRESS_FACES: usize = 20_000;

/// Runs the command.
pub fn run(a: SimulateArgs) -> Result<()> {
    let mut design = Design::load(&a.design).map_err(bad)?;
    Overrides {
        lambda: a.lambda,
        kappa0: a.kappa0,
        edge_mm: a.edge_mm,
        material_law: a.material_law.clone(),
        tol: a.tol,
        contact: a.contact,
        no_contact: a.no_contact,
    }
    .apply(&mut design)
    .map_err(bad)?;
    design.validate().map_err(bad)?;
    if !(a.accuracy.is_finite() && a.accuracy > 0.0) {
        return Err(bad(format!("--accuracy must be > 0 (got {})", a.accuracy)));
    }
    let request: ModelRequest = a.model.parse().map_err(bad)?;
    if !matches!(request, ModelRequest::Full | ModelRequest::Sector) && a.target.is_some() {
        return Err(bad(
            "--target needs a model with a mesh (use --model full or sector)",
        ));
    }
    let target = match &a.target {
        Some(p) => Some(
            kiri_adjoint::TargetDistance::new(
                kiri_mesh::TargetSurface::load_obj(p).map_err(|e| bad(format!("target {e}")))?,
            )
            .map_err(|e| bad(format!("target {}: {e}", p.display())))?,
        ),
        None => None,
    };
    let start = std::time::Instant::now();
    let selection = match select(&design, request, a.accuracy) {
        Ok(Outcome::Full(sel, _)) => sel,
        Ok(Outcome::Sector(sel)) => return run_sector(&a, &design, sel, target.as_ref()),
        Ok(outcome) => return write_reduced(&a, &design, outcome, start),
        Err(SelectError::NotApplicable(m)) => return Err(bad(m)),
        Err(SelectError::Axisym(e)) => {
            prepare_out_dir(&a.out).map_err(|e| bad(format!("{e:#}")))?;
            remove_stale_shapes(&a.out)?;
            let failure = serde_json::json!({
                "converged": false,
                "error": e.to_string(),
                "model_selection": {"requested": request, "ran": "axisym"},
                "param_name": design.param_name(),
                "param": design.param(),
            });
            write_json(&a.out.join("summary.json"), &failure)?;
            bail!("simulation failed: {e}");
        }
    };
    if !a.quiet && request != ModelRequest::Full {
        eprintln!("model: full ({})", selection.reason);
    }
    let size = check_size(&design, a.allow_large_mesh)?;
    prepare_out_dir(&a.out).map_err(|e| bad(format!("{e:#}")))?;
    let threads = a.threads.max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the thread pool")?;
    let quiet = a.quiet;
    let name = design.param_name();
    let target_param = design.param();
    let bar = spinner(
        quiet || size.faces < PROGRESS_FACES,
        format!(
            "meshing and solving ~{} faces to {name} = {target_param}",
            size.faces
        ),
    );
    let result = pool.install(|| {
        simulate(&design, &mut |s| {
            if !quiet {
                bar.suspend(|| {
                    eprintln!(
                        "  [{} faces] {name} = {:.6}: {} Newton iterations, energy {:.6e} kPa·mm³, {} negative eigenvalues",
                        s.faces, s.param, s.iterations, s.energy, s.negative_eigenvalues
                    )
                });
                bar.set_message(format!(
                    "solving: {name} = {:.6} of {target_param} reached on {} faces",
                    s.param, s.faces
                ));
            }
        })
    });
    bar.finish_and_clear();
    match result {
        Ok(sim) => {
            let s = sim.summary();
            let target = target.as_ref().map(|distance| Target {
                distance,
                label: a.target.as_ref().map(|p| p.display().to_string()),
            });
            let (mut summary, alignment) = summary_json(&sim, target.as_ref())?;
            summary["model_selection"] = serde_json::to_value(&selection)?;
            if let (Some(al), false) = (alignment, quiet) {
                eprintln!(
                    "target distance: RMS {:.4} mm, max {:.4} mm",
                    al.rms_mm, al.max_mm
                );
            }
            write_simulation(&a.out, &sim, &summary)?;
            let law = sim.scene.design.material_law();
            if s.least_layer_det_c < law.compression_limit() {
                eprintln!(
                    "warning: a layer is compressed to det C = {:.3} (< {:.3}): {}",
                    s.least_layer_det_c,
                    law.compression_limit(),
                    match law {
                        kiri_shell::design::MaterialLaw::Stvk => {
                            "St Venant–Kirchhoff layers are past their compressive peak; \
                             consider --material-law neo_hookean"
                        }
                        kiri_shell::design::MaterialLaw::NeoHookean => {
                            "neo-Hookean layers are in the continued (non-physical) range"
                        }
                    }
                );
            }
            if let Some(why) = &s.diagnosis {
                bail!(
                    "the equilibrium at {name} = {} is {why}; it is not a result (summary.json \
                     says \"valid\": false; summary.json, shape.obj and shape.vtk in {} are for \
                     inspection only)",
                    design.param(),
                    a.out.display()
                );
            }
            if !quiet {
                eprintln!(
                    "converged: H = {:.4} mm (H/R = {:.4}), mode k = {}, stable = {}, {} faces, {} DOFs, {} Newton iterations, {:.3} s → {}",
                    s.height_mm.unwrap_or(f64::NAN),
                    s.height_over_size.unwrap_or(f64::NAN),
                    s.mode_k.map(|k| k.to_string()).unwrap_or_else(|| "n/a".into()),
                    s.stable,
                    s.faces,
                    s.dofs,
                    s.newton_iterations,
                    s.wall_s,
                    a.out.display()
                );
            }
            Ok(())
        }
        Err(e) => {
            remove_stale_shapes(&a.out)?;
            let failure = failure_json(&design, &e.to_string());
            write_json(&a.out.join("summary.json"), &failure)?;
            let hint = failure_hint(&design);
            bail!("simulation failed: {e}{hint}");
        }
    }
}

/// Runs the sector model and writes its whole-disc state as the full model's files, with
/// summary.json's `sector` block (harmonics' lowest eigenvalues and negative counts); an
/// unstable or invalid state is not a result (exit 1, files written for inspection).
fn run_sector(
    a: &SimulateArgs,
    design: &Design,
    selection: kiri_shell::reduced::select::ModelSelection,
    target: Option<&kiri_adjoint::TargetDistance>,
) -> Result<()> {
    use kiri_shell::reduced::sector::simulate::simulate_sector;
    prepare_out_dir(&a.out).map_err(|e| bad(format!("{e:#}")))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.max(1))
        .build()
        .context("starting the thread pool")?;
    let (sim, info) = match pool.install(|| simulate_sector(design)) {
        Ok(r) => r,
        Err(e) => {
            remove_stale_shapes(&a.out)?;
            let mut failure = failure_json(design, &e.to_string());
            failure["model_selection"] = serde_json::to_value(&selection)?;
            write_json(&a.out.join("summary.json"), &failure)?;
            bail!("simulation failed (sector model): {e}");
        }
    };
    let s = sim.summary();
    let target = target.map(|distance| Target {
        distance,
        label: a.target.as_ref().map(|p| p.display().to_string()),
    });
    let (mut summary, alignment) = summary_json(&sim, target.as_ref())?;
    if let (Some(al), false) = (alignment, a.quiet) {
        eprintln!(
            "target distance: RMS {:.4} mm, max {:.4} mm",
            al.rms_mm, al.max_mm
        );
    }
    summary["model_selection"] = serde_json::to_value(&selection)?;
    summary["sector"] = serde_json::to_value(&info)?;
    let unstable: Vec<usize> = info
        .harmonics
        .iter()
        .filter(|h| h.negative > 0)
        .map(|h| h.k)
        .collect();
    // An unstable symmetric state is not what the disc takes (it breaks the symmetry on
    // the way), so it is not a result either.
    let why = s.diagnosis.clone().or_else(|| {
        (!unstable.is_empty()).then(|| {
            format!(
                "unstable to the Bloch harmonic(s) k = {unstable:?} (rim wavenumbers k, n_c − k, \
                 k + n_c, …): the disc leaves the n_c-fold symmetric branch before this load \
                 (run --model full)"
            )
        })
    });
    if let Some(why) = &why {
        summary["valid"] = serde_json::Value::Bool(false);
        summary["diagnosis"] = serde_json::Value::String(why.clone());
    }
    write_simulation(&a.out, &sim, &summary)?;
    let name = design.param_name();
    if let Some(why) = why {
        bail!(
            "the sector model's symmetric equilibrium at {name} = {} is {why}; it is not a \
             result (summary.json says \"valid\": false; files in {} are for inspection only)",
            design.param(),
            a.out.display()
        );
    }
    if !a.quiet {
        eprintln!(
            "converged (sector, 1/{} of the disc): H = {:.4} mm (H/R = {:.4}), stable = {} (Bloch harmonics k = 0..{}), {} faces ({} per sector), {} sector DOFs, {} Newton iterations, {:.3} s → {}",
            info.sectors,
            s.height_mm.unwrap_or(f64::NAN),
            s.height_over_size.unwrap_or(f64::NAN),
            s.stable,
            info.sectors / 2,
            s.faces,
            info.sector_faces,
            info.sector_free_dofs,
            info.newton_iterations,
            s.wall_s,
            a.out.display()
        );
    }
    Ok(())
}

/// Writes the files of a reduced run and reports it; an unstable axisymmetric state is not a
/// result (exit 1, files written for inspection).
fn write_reduced(
    a: &SimulateArgs,
    design: &Design,
    outcome: Outcome,
    start: std::time::Instant,
) -> Result<()> {
    prepare_out_dir(&a.out).map_err(|e| bad(format!("{e:#}")))?;
    match outcome {
        Outcome::Clt(c, sel) => {
            remove_stale_shapes(&a.out)?;
            let summary = ReducedSummary::clt(design, &c, sel, start.elapsed().as_secs_f64());
            write_json(&a.out.join("summary.json"), &summary)?;
            if !a.quiet {
                eprintln!(
                    "laminate estimate: H = {:.4} mm (H/R = {:.4}), κ = {:.5} 1/mm, η = {:.3}, estimated error {:.1e} → {}",
                    summary.height_mm,
                    summary.height_over_size,
                    c.curvature_per_mm,
                    c.eta,
                    c.estimated_relative_error,
                    a.out.display()
                );
            }
            Ok(())
        }
        Outcome::Axisym(run, sel) => {
            let summary = ReducedSummary::axisym(&run, sel);
            super::reduced_output::write_axisym(&a.out, &run, &summary)?;
            if let Some(k) = run.unstable_mode() {
                bail!(
                    "the axisymmetric state at {} = {} is unstable to the k = {k} mode: the disc \
                     does not take it, so it is not a result (summary.json says \"valid\": false); \
                     run --model full (or auto)",
                    summary.param_name,
                    summary.param
                );
            }
            if !a.quiet {
                eprintln!(
                    "converged (axisym): H = {:.4} mm (H/R = {:.4}), mode k = 0, stable = true (k = 0, 2..6), {} elements, {} DOFs, {} Newton iterations, estimated error {:.1e}, {:.3} s → {}",
                    summary.height_mm,
                    summary.height_over_size,
                    run.model.elements(),
                    run.model.dofs(),
                    run.state.newton_iterations,
                    run.estimated_relative_error,
                    run.wall_s,
                    a.out.display()
                );
            }
            Ok(())
        }
        Outcome::Full(..) | Outcome::Sector(..) => {
            bail!("internal: the full and sector models are run by the caller")
        }
    }
}
