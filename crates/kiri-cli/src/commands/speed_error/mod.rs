//! `kiri-design bench --set speed-vs-error`: error against a converged reference vs time,
//! over mesh sizes and model options, for the forward solve (uncut disc against Timoshenko,
//! uniform disc, the paper's kirigami disc at λ = 1.05, 1.15 and 1.25) and a design's
//! verification, with the reduced models (axisymmetric, sector) where they apply; writes a Markdown report, a log-log picture (PNG) and the figures as CSV.

pub mod cases;
pub mod cpu;
pub mod measure;
pub mod model_error;
pub mod pick;
pub mod report;
pub mod results;
pub mod richardson;
pub mod table_csv;

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use kiri_adjoint::target_distance::TargetDistance;
use kiri_mesh::{write_atomic, TargetSurface};
use kiri_optimize::artifacts::{error_time_png, ErrorSeries, ErrorTimeAxes};

use cases::Case;
use results::{solved, CaseResult, SeriesResult};

/// Runs every series of `case`, coarse mesh first.
fn run_case(case: Case) -> Result<CaseResult> {
    let target = match &case.target {
        Some(p) => Some(TargetDistance::new(TargetSurface::load_obj(p)?)?),
        None => None,
    };
    let mut series = Vec::new();
    for spec in &case.series {
        let mut runs = Vec::new();
        for &edge in &case.edges_mm {
            eprintln!("{} — {}, edge {edge} mm ...", case.short, spec.label);
            let run = measure::run_mesh(&spec.design, spec.model, edge, target.as_ref());
            match &run.outcome {
                Ok(s) => eprintln!(
                    "  {}, {} Newton iterations, {:.2} s CPU, {:.2} s wall, H {:.5} mm",
                    report::size(s),
                    s.newton_iterations,
                    s.cpu_s,
                    s.wall_s,
                    s.height_mm
                ),
                Err(e) => eprintln!("  failed: {e}"),
            }
            runs.push(run);
        }
        series.push(SeriesResult::new(spec.clone(), runs)?);
    }
    Ok(CaseResult { case, series })
}

/// The picture's lines: shape RMS against the reference vs CPU time, one per series.
fn picture_series(cases: &[CaseResult]) -> Vec<ErrorSeries> {
    let mut out = Vec::new();
    for c in cases {
        for s in &c.series {
            let points = s
                .runs
                .iter()
                .zip(&s.errors)
                .enumerate()
                .filter(|(i, _)| s.reference != Some(*i))
                .filter_map(|(_, (m, e))| {
                    let v = solved(m)?;
                    Some((v.cpu_s, e.as_ref()?.shape_rms_mm, format!("{}", m.edge_mm)))
                })
                .collect();
            out.push(ErrorSeries {
                label: format!("{}: {}", c.case.short, s.spec.label),
                points,
                dashed: c.case.dashed,
            });
        }
    }
    out
}

/// Runs the set and writes `out` (Markdown) with `<stem>.png` and `<stem>.csv` beside it;
/// `command` is the command line printed in the report; `quick` runs the small set.
pub fn run(out: &Path, command: &str, root: &Path, quick: bool) -> Result<()> {
    let cases = if quick {
        cases::quick(root)?
    } else {
        cases::full(root)?
    };
    let stem = out
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("speed_vs_error")
        .to_string();
    let png_path = out.with_file_name(format!("{stem}.png"));
    let csv_path = out.with_file_name(format!("{stem}.csv"));
    let cpu0 = cpu::process_cpu_s();
    let t0 = std::time::Instant::now();
    let results: Vec<CaseResult> = cases.into_iter().map(run_case).collect::<Result<_>>()?;
    // The model error against the 3D solid (the full set only: a few minutes of CPU).
    let model_error = if quick {
        None
    } else {
        Some(model_error::measure()?)
    };
    let (wall, cpu) = (t0.elapsed().as_secs_f64(), cpu::process_cpu_s() - cpu0);

    let axes = ErrorTimeAxes {
        title: "Error against the reference mesh vs CPU time (one thread)".into(),
        x: "CPU time of the solve (s)".into(),
        y: "RMS shape distance to the reference (mm)".into(),
    };
    let png_name = png_path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("speed_vs_error.png")
        .to_string();
    let png = error_time_png(&png_name, &axes, &picture_series(&results))?;
    let mut md = String::new();
    header(&mut md, command, &png_name, wall, cpu)?;
    writeln!(md, "\n## Which mesh for which accuracy\n")?;
    writeln!(md, "{}", pick_intro())?;
    report::pick_table(&mut md, &results)?;
    for c in &results {
        report::case_section(&mut md, c)?;
    }
    if let Some(m) = &model_error {
        let alone = out.with_file_name("model_error.md");
        model_error::section(
            &mut md,
            m,
            &format!(
                "kiri-design bench --set model-error --out {}",
                alone.display()
            ),
        )?;
    }
    write_atomic(&csv_path, table_csv::csv(&results).as_bytes())
        .with_context(|| format!("writing {}", csv_path.display()))?;
    write_atomic(&png_path, &png).with_context(|| format!("writing {}", png_path.display()))?;
    write_atomic(out, md.as_bytes()).with_context(|| format!("writing {}", out.display()))?;
    super::output::print_stdout(&md)
}

fn header(md: &mut String, command: &str, png: &str, wall: f64, cpu: f64) -> std::fmt::Result {
    writeln!(md, "# Speed vs error\n")?;
    writeln!(
        md,
        "Regenerate: `{command}` (run from the repository root; one solver thread; this run took \
         {wall:.0} s wall, {cpu:.0} s CPU). The picture and the CSV of every figure are written \
         beside this file by the same command.\n"
    )?;
    writeln!(
        md,
        "- **Reference.** Each option's finest mesh that converged (the last row of its \
         block); errors are against it, so they are discretization errors of that option. The \
         reference's own error is estimated by Richardson extrapolation of H over the three \
         finest meshes where H is monotone there. The model options are compared with each \
         other on their reference meshes (the \"Model options\" tables); the uncut disc at \
         λ = 1.001 also against Timoshenko's closed form.\n\
         - **Errors.** H: the cup height (relative). Shape: two-way RMS distance between \
         the run's shape and the reference shape after optimal rigid alignment \
         (kiri-adjoint's `TargetDistance`, the design objective's machinery; mm). E: the \
         total elastic energy (relative).\n\
         - **Times.** One solve from flat on one thread (mesh generation, continuation, \
         mesh sequencing, the contact re-solve of `auto`, the stability check), as \
         process CPU time (user + system) and wall time. The machine has 2 cores shared \
         with other jobs, so wall times are noisy; CPU time is steadier and \"CPU / \
         coarsest\" is the ratio to the coarsest mesh of the same option in the same run. \
         \"Newton it.\": all Newton iterations of the solve; \"steps\": accepted \
         continuation steps.\n\
         - **Material laws.** Both layer laws (neo-Hookean, the default, and St Venant–Kirchhoff) \
         are run on every forward case. Their model error at finite strain, against an \
         axisymmetric 3D Mooney–Rivlin solid, is the last section (\"Model error against a \
         3D solid\").\n\
         - **Reduced models.** Where a reduced model represents the state, it is a series of \
         its own, compared with the full disc in the \"Model options\" table: the \
         axisymmetric 1D shell on the uncut and the uniform disc (⌈R / edge⌉ cubic Hermite \
         elements on the meridian for a mesh edge; its shape is measured as the surface of \
         revolution of the interpolant) and the sector model (one sector on a cyclic mesh, \
         Bloch-wave stability) on the paper's disc at λ = 1.05, below its loss of symmetry.\n"
    )?;
    writeln!(
        md,
        "![RMS shape distance to the reference vs CPU time]({png})\n\n\
         *{png}: RMS shape distance to each option's reference mesh against the CPU time \
         of the solve, log-log; each point is labelled with its mesh edge (mm). Dashed: the \
         kirigami disc at λ = 1.25, in the self-contact regime. Made by the command above.*"
    )
}

fn pick_intro() -> String {
    format!(
        "The coarsest mesh edge (mm) from which this mesh and every finer one are within the \
         bound of the reference, with its CPU time as a multiple of the coarsest mesh's. \
         Shape bounds are RMS distance over the disc radius R (20 mm: {} mm); \"finer than \
         the next mesh\": only the reference meets the bound, so the figure is not resolved \
         by this run. The bounds are against the reference mesh: below the reference's own \
         error (its section) they cannot be claimed.\n",
        report::SHAPE_BOUNDS
            .iter()
            .map(|b| format!("{}", b * 20.0))
            .collect::<Vec<_>>()
            .join(" / ")
    )
}
