//! `kiri-design pipeline FILE`: design every target of a pipeline file, re-verify each
//! winner on a finer mesh, and summarize (the work is `kiri_optimize::pipeline`'s).

use std::path::PathBuf;
use std::sync::Mutex;

use anyhow::{Context, Result};
use clap::Args;
use kiri_optimize::pipeline::{prepare_output, run_pipeline, PipelineEvent, Status};
use kiri_optimize::pipeline_spec::Pipeline;
use kiri_optimize::search::Event;

use super::design::{BadInput, NotReached};

/// Design a batch of targets listed in a pipeline file (JSON or TOML; docs/formats.md).
///
/// Each target (an OBJ file relative to FILE, or a generated hemisphere, cap or paraboloid)
/// is designed with its own options — the ones `kiri-design design` takes — and its winner
/// is simulated again, from flat, on a mesh finer than the verification mesh (half its
/// edge unless `refine_edge_mm` says otherwise) to show how much the error changes.
/// The whole file (every target, every option, the output folder) is checked before any
/// work. Targets run in parallel on one pool of --threads workers; a failed target does
/// not stop the others.
///
/// Example:
///   kiri-design pipeline targets/pipeline.json --out results/pipeline
///
/// Writes, each file atomically:
///   OUT/<name>/   the files `kiri-design design` writes (design.json, report.md, cuts.svg,
///                 shape.obj, shape.vtk, history.csv, pictures) and refinement.json
///   OUT/summary.csv, OUT/summary.md   one row per target: n_c, α, r̄, λ, R, RMS %, max %,
///                 stable, refinement change, wall time, status and why
/// Exit status: 0 when every target is reached, 3 when some are not (reported with what
/// binds), 1 when a target failed or has no feasible design, 2 for a bad file (nothing is
/// written).
#[derive(Args, Clone, Debug)]
#[command(verbatim_doc_comment)]
pub struct PipelineArgs {
    /// The pipeline file (JSON or TOML).
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Output folder [out/<file stem>/].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads, shared by all targets (results are identical for any count).
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs the command.
pub fn run(a: PipelineArgs) -> Result<()> {
    if a.threads == 0 {
        return Err(BadInput("--threads must be ≥ 1".into()).into());
    }
    let pipeline = Pipeline::load(&a.file).map_err(|e| BadInput(e.to_string()))?;
    let stem = a
        .file
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "pipeline".into());
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(stem));
    prepare_output(&out, &pipeline).map_err(|e| BadInput(e.to_string()))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()
        .context("starting worker threads")?;
    let command = format!(
        "kiri-design pipeline {} --out {}",
        a.file.display(),
        out.display()
    );
    let quiet = a.quiet;
    let log = Mutex::new(());
    let say = |line: String| {
        if !quiet {
            let _g = log.lock();
            eprintln!("{line}");
        }
    };
    let progress = |e: PipelineEvent| match e {
        PipelineEvent::Started(n) => say(format!("[{n}] designing")),
        PipelineEvent::Search(n, Event::Finished(c, why)) => say(format!("[{n}] n_c = {c}: {why}")),
        PipelineEvent::Search(n, Event::Verifying(c)) => {
            say(format!("[{n}] verifying n_c = {c} on the fine mesh"))
        }
        PipelineEvent::Search(..) => {}
        PipelineEvent::Refining(n, edge) => {
            say(format!("[{n}] re-verifying the winner on a {edge} mm mesh"))
        }
        PipelineEvent::Done(r) => say(format!(
            "[{}] {} ({:.1} s){}",
            r.name,
            r.status.word(),
            r.wall_s,
            r.status.why().map_or(String::new(), |w| format!(": {w}"))
        )),
    };
    let (rows, info) = pool
        .install(|| run_pipeline(&pipeline, &out, &command, &progress))
        .context("writing the summary")?;
    if !quiet {
        eprintln!(
            "\n{}",
            kiri_optimize::pipeline_summary::summary_md(&command, &rows, &info)
        );
    }
    let failed = rows
        .iter()
        .filter(|r| matches!(r.status, Status::Failed(_) | Status::NoFeasibleDesign(_)))
        .count();
    let missed = rows
        .iter()
        .filter(|r| matches!(r.status, Status::NotReached(_)))
        .count();
    let summary = out.join("summary.md");
    if failed > 0 {
        return Err(NotReached(
            1,
            format!(
                "{failed} of {} targets failed or have no feasible design; see {}",
                rows.len(),
                summary.display()
            ),
        )
        .into());
    }
    if missed > 0 {
        return Err(NotReached(
            3,
            format!(
                "{missed} of {} targets not reached within their tolerance; see {}",
                rows.len(),
                summary.display()
            ),
        )
        .into());
    }
    Ok(())
}
