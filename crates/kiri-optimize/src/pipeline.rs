//! Running a pipeline: every target of a checked [`Pipeline`] designed (the same search as
//! `kiri-design design`), its winner re-verified on a mesh finer than the verification mesh,
//! its files written under `OUT/<name>/`, then `OUT/summary.csv` and `OUT/summary.md`.
//!
//! Targets run in parallel on the current rayon pool (the design search inside each one
//! uses the same pool), longest first; each target's result depends on its input only, so
//! the figures are the same for any thread count (wall times aside). A target that fails —
//! an error or even a panic — gets a row saying why; the others go on.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::time::Instant;

use kiri_adjoint::target_distance::TargetDistance;
use serde::Serialize;

use crate::artifacts::ArtifactError;
use crate::design_outputs::{
    measure_references, remove_stale, write_design_outputs, write_json, ALL_FILES,
};
use crate::pipeline_spec::{Pipeline, PlannedTarget};
use crate::pipeline_summary::RunInfo;
use crate::search::{run, verify, Event};
use crate::summary::{result_block, verified, ResultBlock, Verified};

/// File name of a target's refinement check (in its folder).
pub const REFINEMENT_JSON: &str = "refinement.json";

/// The winner simulated again on a mesh finer than the verification mesh.
#[derive(Clone, Debug, Serialize)]
pub struct Refinement {
    /// Edge of the verification mesh (mm).
    pub verify_edge_mm: f64,
    /// Edge of the finer mesh (mm).
    pub edge_mm: f64,
    /// The finer mesh's figures, or why its solve failed.
    pub verified: Result<Verified, String>,
    /// Fine-mesh RMS minus verification-mesh RMS (mm).
    pub rms_change_mm: Option<f64>,
    /// The same in % of the target's size L (percentage points).
    pub rms_change_pct: Option<f64>,
}

/// How a target ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", content = "why", rename_all = "snake_case")]
pub enum Status {
    /// The fine RMS is within the tolerance, the state stable and intersection-free.
    Reached,
    /// The best feasible design is farther than the tolerance: by how much and what binds.
    NotReached(String),
    /// No cut count gave a stable, intersection-free state.
    NoFeasibleDesign(String),
    /// The target could not be run (error or panic) or its files not written.
    Failed(String),
}

impl Status {
    /// Short word for tables: `reached`, `not reached`, `no feasible design`, `failed`.
    pub fn word(&self) -> &'static str {
        match self {
            Status::Reached => "reached",
            Status::NotReached(_) => "not reached",
            Status::NoFeasibleDesign(_) => "no feasible design",
            Status::Failed(_) => "failed",
        }
    }

    /// The explanation, if the status has one.
    pub fn why(&self) -> Option<&str> {
        match self {
            Status::Reached => None,
            Status::NotReached(w) | Status::NoFeasibleDesign(w) | Status::Failed(w) => Some(w),
        }
    }
}

/// What one target gave.
#[derive(Clone, Debug)]
pub struct TargetResult {
    /// The target's name (its folder under OUT).
    pub name: String,
    /// Where it came from (OBJ path or shape description).
    pub source: String,
    /// Target size L = √(area/2π) (mm).
    pub target_size_mm: f64,
    /// How it ended.
    pub status: Status,
    /// The winner's result block (as in its `design.json`), if there is a winner.
    pub block: Option<ResultBlock>,
    /// The refinement check, if the winner was verified.
    pub refinement: Option<Refinement>,
    /// Wall time of this target: design, references, refinement and files (s).
    pub wall_s: f64,
}

/// Progress of a pipeline, from worker threads.
pub enum PipelineEvent<'a> {
    /// A target's design started.
    Started(&'a str),
    /// An event of a target's design search.
    Search(&'a str, Event<'a>),
    /// A target's refinement check started, at this edge (mm).
    Refining(&'a str, f64),
    /// A target ended.
    Done(&'a TargetResult),
}

/// Why the output folder cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("output folder {path}: {message}")]
pub struct OutputError {
    /// The folder.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

/// Checks, before any work, that `out` and each target's subfolder can be written: creates
/// them, writes and removes a probe file. A folder created here is removed again if the
/// check fails.
pub fn prepare_output(out: &Path, pipeline: &Pipeline) -> Result<(), OutputError> {
    let fail = |p: &Path, m: String| OutputError {
        path: p.display().to_string(),
        message: m,
    };
    if out.exists() && !out.is_dir() {
        return Err(fail(out, "exists and is not a folder".into()));
    }
    for t in &pipeline.targets {
        let d = out.join(&t.name);
        if d.exists() && !d.is_dir() {
            return Err(fail(&d, "exists and is not a folder".into()));
        }
    }
    let existed = out.exists();
    let check = || -> Result<(), OutputError> {
        std::fs::create_dir_all(out).map_err(|e| fail(out, format!("cannot create: {e}")))?;
        for dir in std::iter::once(out.to_path_buf())
            .chain(pipeline.targets.iter().map(|t| out.join(&t.name)))
        {
            std::fs::create_dir_all(&dir).map_err(|e| fail(&dir, format!("cannot create: {e}")))?;
            let probe = dir.join(".kiri-design-write-check.tmp");
            std::fs::write(&probe, b"").map_err(|e| fail(&dir, format!("not writable: {e}")))?;
            let _ = std::fs::remove_file(&probe);
        }
        Ok(())
    };
    let r = check();
    if r.is_err() && !existed {
        let _ = std::fs::remove_dir_all(out);
    }
    r
}

/// Runs every target of `pipeline` into `out` (prepared by [`prepare_output`]) and writes
/// the summary; `command` is the command line quoted in `summary.md`. Results in the file's
/// order, and how the run went.
pub fn run_pipeline(
    pipeline: &Pipeline,
    out: &Path,
    command: &str,
    progress: &(dyn Fn(PipelineEvent) + Sync),
) -> Result<(Vec<TargetResult>, RunInfo), ArtifactError> {
    let t0 = Instant::now();
    let items: Vec<usize> = (0..pipeline.targets.len()).collect();
    // Longest first: the cost of a search grows with the counts screened and the design
    // mesh's faces (area / edge²).
    let cost = |&i: &usize| {
        let t = &pipeline.targets[i];
        let counts = (t.request.n_c.1 + 1 - t.request.n_c.0) as f64;
        counts * t.surface.area() / (t.request.edge_mm * t.request.edge_mm)
    };
    let results = crate::schedule::map_longest_first(items, cost, |i| {
        let t = &pipeline.targets[i];
        let start = Instant::now();
        progress(PipelineEvent::Started(&t.name));
        let dir = out.join(&t.name);
        let ran = catch_unwind(AssertUnwindSafe(|| run_target(t, &dir, progress)));
        let mut r = match ran {
            Ok(r) => r,
            Err(payload) => {
                let what = payload
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "unknown panic".into());
                failed(
                    t,
                    format!("internal error (a bug, please report it): {what}"),
                )
            }
        };
        r.wall_s = start.elapsed().as_secs_f64();
        progress(PipelineEvent::Done(&r));
        r
    });
    let info = RunInfo {
        threads: rayon::current_num_threads(),
        wall_s: t0.elapsed().as_secs_f64(),
    };
    crate::pipeline_summary::write_summary(out, command, &results, &info)?;
    Ok((results, info))
}

fn failed(t: &PlannedTarget, why: String) -> TargetResult {
    TargetResult {
        name: t.name.clone(),
        source: t.source.clone(),
        target_size_mm: crate::start::target_size_mm(&t.surface),
        status: Status::Failed(why),
        block: None,
        refinement: None,
        wall_s: 0.0,
    }
}

/// One target: design, references, refinement, files into `dir`.
fn run_target(
    t: &PlannedTarget,
    dir: &Path,
    progress: &(dyn Fn(PipelineEvent) + Sync),
) -> TargetResult {
    let start = Instant::now();
    let size = crate::start::target_size_mm(&t.surface);
    let req = &t.request;
    let on_event = |e: Event| progress(PipelineEvent::Search(&t.name, e));
    let outcome = match run(req, &t.surface, &on_event) {
        Ok(o) => o,
        Err(e) => return failed(t, e.to_string()),
    };
    let mut block = result_block(req, &t.source, size, t.tolerance_pct, &outcome, 0.0);
    let distance = match TargetDistance::new(t.surface.clone()) {
        Ok(d) => d,
        Err(e) => return failed(t, format!("target: {e}")),
    };
    let mut refinement = None;
    if let Some(b) = block.as_mut() {
        b.references = measure_references(&t.references, &distance, size, &|_| {});
        b.wall_s = start.elapsed().as_secs_f64();
        if let (Some(v), Some(i)) = (&b.verified, outcome.best) {
            progress(PipelineEvent::Refining(&t.name, t.refine_edge_mm));
            let fine = req
                .space(outcome.counts[i].n_c, &outcome.shape)
                .and_then(|(space, _)| {
                    let state = outcome.counts[i]
                        .state()
                        .ok_or_else(|| "the winner has no state".to_string())?;
                    verify(&space, state, t.refine_edge_mm, &distance)
                })
                .map(|f| verified(size, &f));
            let change = fine
                .as_ref()
                .ok()
                .map(|f| f.distances.rms_mm - v.distances.rms_mm);
            refinement = Some(Refinement {
                verify_edge_mm: req.verify_edge_mm,
                edge_mm: t.refine_edge_mm,
                verified: fine,
                rms_change_mm: change,
                rms_change_pct: change.map(|c| 100.0 * c / size),
            });
        }
    }
    let status = match &block {
        None => Status::NoFeasibleDesign(format!(
            "no cut count in {}:{} gave a stable, intersection-free state",
            req.n_c.0, req.n_c.1
        )),
        Some(b) if b.reached => Status::Reached,
        Some(b) => Status::NotReached(not_reached_why(b)),
    };
    let written = write_target(dir, t, &outcome, block.as_ref(), refinement.as_ref());
    let status = match written {
        Ok(()) => status,
        Err(e) => Status::Failed(format!("writing its files: {e}")),
    };
    TargetResult {
        name: t.name.clone(),
        source: t.source.clone(),
        target_size_mm: size,
        status,
        block,
        refinement,
        wall_s: start.elapsed().as_secs_f64(),
    }
}

/// Why a design is not reached: its distance against the tolerance, what binds, the physics.
fn not_reached_why(b: &ResultBlock) -> String {
    let dist = match &b.verified {
        Some(v) => format!(
            "fine RMS {:.3} mm = {:.2}% of L > {}%",
            v.distances.rms_mm, v.distances.rms_pct, b.tolerance_pct
        ),
        None => format!(
            "verification failed: {}",
            b.verification_error.as_deref().unwrap_or("unknown")
        ),
    };
    let stable = match &b.verified {
        Some(v) if !v.stable => "; the fine state is unstable",
        Some(v) if v.self_intersections > 0 => "; the fine state self-intersects",
        _ => "",
    };
    let binding = if b.binding.is_empty() {
        "no constraint or bound".to_string()
    } else {
        b.binding.join("; ")
    };
    let physics = b
        .physics_note
        .as_ref()
        .map_or(String::new(), |n| format!("; physics: {n}"));
    format!("{dist}{stable}; binding: {binding}{physics}")
}

/// Writes a target's files (earlier runs' removed first, so none is mixed in).
fn write_target(
    dir: &Path,
    t: &PlannedTarget,
    outcome: &crate::search::Outcome,
    block: Option<&ResultBlock>,
    refinement: Option<&Refinement>,
) -> Result<(), ArtifactError> {
    std::fs::create_dir_all(dir).map_err(|e| ArtifactError::io(dir, e))?;
    remove_stale(dir)?;
    let stale = dir.join(REFINEMENT_JSON);
    if stale.exists() {
        std::fs::remove_file(&stale).map_err(|e| ArtifactError::io(&stale, e))?;
    }
    debug_assert!(!ALL_FILES.contains(&REFINEMENT_JSON));
    write_design_outputs(dir, &t.request, outcome, block, &t.surface)?;
    if let Some(r) = refinement {
        write_json(&dir.join(REFINEMENT_JSON), r)?;
    }
    Ok(())
}
