//! The optimizer's history as CSV (`history.csv`): one row per trial step.

use std::fmt::Write as _;
use std::path::Path;

use super::error::ArtifactError;

/// File name of the history in the output directory.
pub const HISTORY_CSV: &str = "history.csv";

/// One trial step of the optimizer (accepted or rejected).
#[derive(Clone, Debug, PartialEq)]
pub struct HistoryRow {
    /// Iteration number within this n_c and start (0 is the start point).
    pub iteration: usize,
    /// Number of wedge gaps.
    pub n_c: usize,
    /// Index of the start point within this n_c (several starts per n_c).
    pub start: usize,
    /// Gap width dθ (rad).
    pub dtheta_rad: f64,
    /// Gap inner radius ratio r̄ (dimensionless).
    pub inner_ratio: f64,
    /// Prestretch λ (dimensionless).
    pub lambda: f64,
    /// Disc radius R (mm).
    pub radius_mm: f64,
    /// Objective: the two-way distance D normalized by the target's area (dimensionless).
    pub objective: f64,
    /// Two-way RMS distance to the target (mm).
    pub rms_mm: f64,
    /// Largest distance either way (mm).
    pub max_mm: f64,
    /// Trust-region radius (in the optimizer's scaled design variables).
    pub trust_radius: f64,
    /// Lowest eigenvalue μ of the rigid-mode-free Hessian (kPa·mm: energy in kPa·mm³ per mm²).
    pub min_eigenvalue: f64,
    /// Largest constraint violation (in the constraints' scaled units; 0 when feasible).
    pub constraint_violation: f64,
    /// Ratio of actual to predicted decrease of the step (NaN at a start point).
    pub ratio: f64,
    /// Whether the step was accepted.
    pub accepted: bool,
    /// Wall time since the optimizer started (s).
    pub wall_s: f64,
    /// Why a step was rejected, or other remarks ("unstable", "self-intersecting",
    /// "other branch k = 2", ...); empty for none.
    pub note: String,
}

/// The CSV header: column names with their units.
pub const HISTORY_HEADER: &str = "iteration,n_c,start,dtheta_rad,inner_ratio,lambda,radius_mm,\
objective,rms_mm,max_mm,trust_radius_scaled,min_eigenvalue_kPa_mm,constraint_violation_scaled,\
ratio,accepted,wall_s,note";

/// Quotes a CSV field when it holds a comma, quote or line break (RFC 4180).
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The history as CSV text: [`HISTORY_HEADER`], then one line per row in the given order.
/// Numbers are written in full precision (shortest round-trip form); NaN and infinities as
/// `NaN`, `inf`, `-inf`; `accepted` as `true`/`false`.
pub fn history_csv(rows: &[HistoryRow]) -> String {
    let mut s = String::with_capacity(64 + 160 * rows.len());
    s.push_str(HISTORY_HEADER);
    s.push('\n');
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.iteration,
            r.n_c,
            r.start,
            r.dtheta_rad,
            r.inner_ratio,
            r.lambda,
            r.radius_mm,
            r.objective,
            r.rms_mm,
            r.max_mm,
            r.trust_radius,
            r.min_eigenvalue,
            r.constraint_violation,
            r.ratio,
            r.accepted,
            r.wall_s,
            field(&r.note)
        );
    }
    s
}

/// Writes [`history_csv`] of `rows` atomically to `path` (usually `<out>/history.csv`).
pub fn write_history_csv(path: &Path, rows: &[HistoryRow]) -> Result<(), ArtifactError> {
    kiri_mesh::write_atomic(path, history_csv(rows).as_bytes())
        .map_err(|e| ArtifactError::io(path, e))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A plausible row for tests.
    pub(crate) fn row(iteration: usize, n_c: usize, rms_mm: f64, accepted: bool) -> HistoryRow {
        HistoryRow {
            iteration,
            n_c,
            start: 0,
            dtheta_rad: 0.1,
            inner_ratio: 0.4,
            lambda: 1.2,
            radius_mm: 20.0,
            objective: (rms_mm / 20.0).powi(2),
            rms_mm,
            max_mm: 3.0 * rms_mm,
            trust_radius: 0.5,
            min_eigenvalue: 12.5,
            constraint_violation: 0.0,
            ratio: f64::NAN,
            accepted,
            wall_s: 1.25,
            note: String::new(),
        }
    }

    /// The records of a CSV text, header included (RFC 4180, through the `csv` crate; every
    /// record must have the header's length).
    fn records(text: &str) -> Vec<Vec<String>> {
        csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(text.as_bytes())
            .records()
            .map(|r| r.unwrap().iter().map(str::to_string).collect())
            .collect()
    }

    #[test]
    fn header_and_rows_round_trip() {
        let mut r1 = row(3, 12, 0.6400000000000001, false);
        r1.note = "rejected: unstable, \"k = 2\"".into();
        r1.ratio = -0.25;
        r1.trust_radius = f64::INFINITY;
        let csv = history_csv(&[row(0, 12, 2.5, true), r1.clone()]);
        let lines = records(&csv);
        assert_eq!(lines.len(), 3);
        let header = &lines[0];
        assert_eq!(header.len(), 17);
        assert!(
            header.contains(&"radius_mm".to_string()) && header.contains(&"wall_s".to_string())
        );
        let f = &lines[2];
        assert_eq!(f.len(), header.len());
        let col = |name: &str| &f[header.iter().position(|h| h == name).unwrap()];
        assert_eq!(col("iteration"), "3");
        assert_eq!(col("n_c"), "12");
        assert_eq!(col("rms_mm").parse::<f64>().unwrap(), r1.rms_mm);
        assert_eq!(col("objective").parse::<f64>().unwrap(), r1.objective);
        assert_eq!(col("trust_radius_scaled"), "inf");
        assert_eq!(col("ratio"), "-0.25");
        assert_eq!(col("accepted"), "false");
        assert_eq!(col("note"), &r1.note);
        assert_eq!(lines[1][13], "NaN");
        assert_eq!(history_csv(&[]), format!("{HISTORY_HEADER}\n"));
    }
}
