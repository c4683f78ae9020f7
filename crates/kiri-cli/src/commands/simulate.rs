//! `kiri-design simulate`: the equilibrium shape of one design.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use kiri_optimize::simulation::{failure_hint, failure_json, summary_json, Target};
use kiri_shell::design::{Design, Overrides};
use kiri_shell::forward::simulate;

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
    let size = check_size(&design, a.allow_large_mesh)?;
    let target = match &a.target {
        Some(p) => Some(
            kiri_adjoint::TargetDistance::new(
                kiri_mesh::TargetSurface::load_obj(p).map_err(|e| bad(format!("target {e}")))?,
            )
            .map_err(|e| bad(format!("target {}: {e}", p.display())))?,
        ),
        None => None,
    };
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
            let (summary, alignment) = summary_json(&sim, target.as_ref())?;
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
