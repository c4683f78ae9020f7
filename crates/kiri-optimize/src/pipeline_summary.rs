//! The pipeline's summary: one row per target in `summary.csv` and `summary.md` (both
//! written atomically), the figures those of each target's `design.json` (fine mesh) and
//! `refinement.json`.

use std::fmt::Write as _;
use std::path::Path;

use crate::artifacts::ArtifactError;
use crate::pipeline::TargetResult;

/// File name of the CSV summary.
pub const SUMMARY_CSV: &str = "summary.csv";
/// File name of the Markdown summary.
pub const SUMMARY_MD: &str = "summary.md";

/// The CSV header: units in the names (mm, %, s; % are of the target's size L).
pub const CSV_HEADER: &str = "target,source,status,n_c,alpha,inner_ratio,gap_rad,lambda,radius_mm,\
rms_mm,rms_pct,max_mm,max_pct,stable,verify_edge_mm,refine_edge_mm,refined_rms_mm,\
refinement_change_mm,refinement_change_pct,wall_s,why";

/// One CSV field: quoted when it holds a comma, quote or line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A number in full precision for the CSV (`""` for none).
fn num(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!("{v}"))
}

/// The CSV text of `rows`.
pub fn summary_csv(rows: &[TargetResult]) -> String {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for r in rows {
        let b = r.block.as_ref();
        let v = b.and_then(|b| b.verified.as_ref());
        let refined = r.refinement.as_ref();
        let fields = [
            csv_field(&r.name),
            csv_field(&r.source),
            csv_field(r.status.word()),
            b.map_or(String::new(), |b| b.n_c.to_string()),
            num(b.map(|b| b.alpha)),
            num(b.map(|b| b.inner_ratio)),
            num(b.map(|b| b.gap_rad)),
            num(b.map(|b| b.lambda)),
            num(b.map(|b| b.radius_mm)),
            num(v.map(|v| v.distances.rms_mm)),
            num(v.map(|v| v.distances.rms_pct)),
            num(v.map(|v| v.distances.max_mm)),
            num(v.map(|v| v.distances.max_pct)),
            v.map_or(String::new(), |v| {
                (v.stable && v.self_intersections == 0).to_string()
            }),
            num(v.map(|v| v.distances.edge_mm)),
            num(refined.map(|f| f.edge_mm)),
            num(refined.and_then(|f| f.verified.as_ref().ok().map(|v| v.distances.rms_mm))),
            num(refined.and_then(|f| f.rms_change_mm)),
            num(refined.and_then(|f| f.rms_change_pct)),
            format!("{:.1}", r.wall_s),
            csv_field(&why(r)),
        ];
        s.push_str(&fields.join(","));
        s.push('\n');
    }
    s
}

/// The explanation of a row: the status's, and a failed refinement's.
fn why(r: &TargetResult) -> String {
    let mut parts: Vec<String> = r.status.why().map(str::to_string).into_iter().collect();
    if let Some(Err(e)) = r.refinement.as_ref().map(|f| &f.verified) {
        parts.push(format!("refinement solve failed: {e}"));
    }
    parts.join("; ")
}

/// The Markdown text of `rows`, headed by the command that made them.
pub fn summary_md(command: &str, rows: &[TargetResult], run: &RunInfo) -> String {
    let mut s = String::from("# Pipeline summary\n\n");
    let _ = writeln!(
        s,
        "Made by `{command}`: {} targets on {} worker threads, {:.1} s wall in all.\n",
        rows.len(),
        run.threads,
        run.wall_s
    );
    s.push_str(
        "RMS and max: two-way distance of the released shape to its target on the verification \
         mesh, after optimal rigid alignment, in % of the target's size L = √(area/2π). \
         Refinement: the same design solved again from flat on a finer mesh; the change is \
         its RMS minus the verification mesh's (mm, and percentage points of L). Stable: no \
         negative or zero eigenvalue and no self-intersection on the verification mesh. Wall: \
         the target's own time (targets run in parallel).\n\n",
    );
    s.push_str(
        "| target | n_c | α | r̄ | λ | R (mm) | RMS % | max % | stable | refinement change | wall (s) | status |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let b = r.block.as_ref();
        let v = b.and_then(|b| b.verified.as_ref());
        let f = |x: Option<f64>, d: usize| x.map_or("–".to_string(), |x| format!("{x:.d$}"));
        let change = match &r.refinement {
            Some(fr) => match (fr.rms_change_mm, fr.rms_change_pct) {
                (Some(mm), Some(pct)) => format!(
                    "{mm:+.3} mm ({pct:+.2}%) at {} → {} mm",
                    fr.verify_edge_mm, fr.edge_mm
                ),
                _ => "solve failed".into(),
            },
            None => "–".into(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {} |",
            r.name,
            b.map_or("–".to_string(), |b| b.n_c.to_string()),
            f(b.map(|b| b.alpha), 3),
            f(b.map(|b| b.inner_ratio), 3),
            f(b.map(|b| b.lambda), 4),
            f(b.map(|b| b.radius_mm), 2),
            f(v.map(|v| v.distances.rms_pct), 2),
            f(v.map(|v| v.distances.max_pct), 2),
            v.map_or("–".to_string(), |v| {
                if v.stable && v.self_intersections == 0 {
                    "yes".into()
                } else {
                    "no".into()
                }
            }),
            change,
            r.wall_s,
            r.status.word(),
        );
    }
    let notes: Vec<(String, String)> = rows
        .iter()
        .map(|r| (r.name.clone(), why(r)))
        .filter(|(_, w)| !w.is_empty())
        .collect();
    if !notes.is_empty() {
        s.push_str("\n## Why not reached, and other notes\n\n");
        for (name, w) in notes {
            let _ = writeln!(s, "- **{name}**: {w}");
        }
    }
    s.push_str("\nPer target: `<target>/design.json` (the design and its result block), `report.md`, `refinement.json`.\n");
    s
}

/// How the pipeline ran, for the summary's heading.
#[derive(Clone, Copy, Debug)]
pub struct RunInfo {
    /// Worker threads of the pool.
    pub threads: usize,
    /// Wall time of the whole pipeline (s).
    pub wall_s: f64,
}

/// Writes `summary.csv` and `summary.md` into `out`, atomically.
pub fn write_summary(
    out: &Path,
    command: &str,
    rows: &[TargetResult],
    run: &RunInfo,
) -> Result<(), ArtifactError> {
    for (name, text) in [
        (SUMMARY_CSV, summary_csv(rows)),
        (SUMMARY_MD, summary_md(command, rows, run)),
    ] {
        let path = out.join(name);
        kiri_mesh::write_atomic(&path, text.as_bytes()).map_err(|e| ArtifactError::io(path, e))?;
    }
    Ok(())
}
