//! The design report (`report.md`) and the pictures it shows.

use std::fmt::Write as _;
use std::path::Path;

use super::error::ArtifactError;
use super::history::HistoryRow;
use super::plots;

/// File name of the report in the output directory.
pub const REPORT_MD: &str = "report.md";
/// Picture: shape over target, side view (x–z) and top view (x–y).
pub const SHAPE_VIEWS_PNG: &str = "shape_views.png";
/// Picture: per-vertex distance of the aligned shape to the target (top view, colour, mm).
pub const DISTANCE_MAP_PNG: &str = "distance_map.png";
/// Picture: objective and RMS distance against iteration, one series per n_c.
pub const HISTORY_PNG: &str = "history.png";
/// Picture: best RMS distance per n_c, infeasible n_c marked.
pub const BEST_PER_NC_PNG: &str = "best_rms_per_nc.png";

/// The best design found for one number of gaps.
#[derive(Clone, Debug, PartialEq)]
pub struct NcBest {
    /// Number of gaps.
    pub n_c: usize,
    /// Best two-way RMS distance (mm); NaN if no state was evaluated.
    pub rms_mm: f64,
    /// Whether that design satisfies every constraint.
    pub feasible: bool,
    /// Whether this count was optimized (false: only its start point was screened).
    pub optimized: bool,
    /// Objective D of its screened start point (NaN if it failed).
    pub start_objective: f64,
    /// Why its SQP stopped, if it ran.
    pub stop: Option<String>,
    /// The constraint violated at it, or those that bind there (bounds, manufacturing,
    /// stability margin).
    pub binding_constraint: Option<String>,
}

/// Everything the report shows. Lengths in mm.
#[derive(Clone, Debug, Default)]
pub struct ReportData {
    /// Heading of the report (e.g. "Design for hemisphere.obj").
    pub title: String,
    /// Target surface vertices (mm).
    pub target_vertices: Vec<[f64; 3]>,
    /// Target surface triangles.
    pub target_faces: Vec<[usize; 3]>,
    /// The designed shape's vertices, aligned onto the target (mm).
    pub shape_vertices: Vec<[f64; 3]>,
    /// The designed shape's triangles.
    pub shape_faces: Vec<[usize; 3]>,
    /// Distance of each shape vertex to the target (mm), one per shape vertex.
    pub distances_mm: Vec<f64>,
    /// The optimizer's history.
    pub history: Vec<HistoryRow>,
    /// Best design per n_c.
    pub per_nc: Vec<NcBest>,
    /// The result table: (quantity, value with unit) lines — design variables, RMS/max in mm
    /// and % of the target's size, stability margin, mode, self-intersections, energy, wall
    /// time per phase.
    pub table: Vec<(String, String)>,
    /// Paragraphs after the table (Markdown), e.g. what binds when the target is out of reach.
    pub notes: Vec<String>,
    /// Further sections before the file list: (heading, Markdown body), e.g. the starts
    /// table of a multi-start run.
    pub sections: Vec<(String, String)>,
    /// Other files of the run: (file name, what it is), listed at the end.
    pub files: Vec<(String, String)>,
    /// A reference RMS drawn on the best-per-n_c picture: (label, value in mm), e.g.
    /// ("5 % of ρ", 0.64).
    pub rms_reference_mm: Option<(String, f64)>,
}

/// Checks that the meshes' indices are in range, their coordinates finite, and that there is
/// one distance per shape vertex.
fn check(d: &ReportData) -> Result<(), ArtifactError> {
    let bad = |s: String| Err(ArtifactError::InvalidData(format!("report: {s}")));
    for (name, v, f) in [
        ("target", &d.target_vertices, &d.target_faces),
        ("shape", &d.shape_vertices, &d.shape_faces),
    ] {
        if f.is_empty() {
            return bad(format!("the {name} has no triangles"));
        }
        if let Some(p) = v.iter().find(|p| !p.iter().all(|c| c.is_finite())) {
            return bad(format!("the {name} has a non-finite vertex {p:?}"));
        }
        if let Some(t) = f.iter().find(|t| t.iter().any(|&i| i >= v.len())) {
            return bad(format!(
                "{name} triangle {t:?} refers beyond its {} vertices",
                v.len()
            ));
        }
    }
    if d.distances_mm.len() != d.shape_vertices.len() {
        return bad(format!(
            "{} distances for {} shape vertices",
            d.distances_mm.len(),
            d.shape_vertices.len()
        ));
    }
    Ok(())
}

/// A table cell: `|` escaped, line breaks flattened.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace(['\n', '\r'], " ")
}

/// The report's Markdown text.
fn markdown(d: &ReportData) -> String {
    let mut s = String::new();
    let title = if d.title.is_empty() {
        "Design report"
    } else {
        &d.title
    };
    let _ = writeln!(s, "# {title}\n");
    if !d.table.is_empty() {
        let _ = writeln!(s, "## Result\n\n| quantity | value |\n|---|---|");
        for (k, v) in &d.table {
            let _ = writeln!(s, "| {} | {} |", cell(k), cell(v));
        }
        s.push('\n');
    }
    for n in &d.notes {
        let _ = writeln!(s, "{n}\n");
    }
    let _ = writeln!(
        s,
        "## Shape over target\n\n![Shape over target: side view (x–z) and top view (x–y)]\
         ({SHAPE_VIEWS_PNG})\n\nThe designed shape (blue edges), rigidly aligned onto the target \
         (grey wireframe); equal scales, mm.\n"
    );
    let _ = writeln!(
        s,
        "## Distance to the target\n\n![Distance of the aligned shape to the target, top view]\
         ({DISTANCE_MAP_PNG})\n\nEach triangle coloured by the mean distance of its vertices to \
         the target surface (mm), seen from +z.\n"
    );
    let _ = writeln!(
        s,
        "## Optimizer history\n\n![Objective and RMS distance against iteration, per n_c]\
         ({HISTORY_PNG})\n\nLines join accepted steps (one colour per n_c), crosses are rejected \
         trial steps; log scale. {} steps recorded, {} accepted.\n",
        d.history.len(),
        d.history.iter().filter(|r| r.accepted).count()
    );
    let _ = writeln!(
        s,
        "## Best design per number of gaps\n\n![Best RMS distance per n_c]({BEST_PER_NC_PNG})\n"
    );
    if !d.per_nc.is_empty() {
        let _ = writeln!(
            s,
            "| n_c | start D (screening) | best two-way RMS (mm) | status | SQP stop | infeasible because, or what binds |\n|---|---|---|---|---|---|"
        );
        for b in &d.per_nc {
            let num = |v: f64, digits: usize| {
                if v.is_finite() {
                    format!("{v:.digits$}")
                } else {
                    "—".to_string()
                }
            };
            let status = match (b.optimized, b.feasible) {
                (false, _) => "screened only",
                (true, true) => "optimized, feasible",
                (true, false) => "optimized, **infeasible**",
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {status} | {} | {} |",
                b.n_c,
                if b.start_objective.is_finite() {
                    format!("{:.3e}", b.start_objective)
                } else {
                    "—".to_string()
                },
                num(b.rms_mm, 4),
                cell(b.stop.as_deref().unwrap_or("—")),
                cell(b.binding_constraint.as_deref().unwrap_or("—"))
            );
        }
        s.push('\n');
    }
    for (heading, body) in &d.sections {
        let _ = writeln!(s, "## {heading}\n\n{body}\n");
    }
    if !d.files.is_empty() {
        let _ = writeln!(s, "## Files\n");
        for (f, what) in &d.files {
            let _ = writeln!(s, "- [`{f}`]({f}): {what}");
        }
    }
    s
}

/// Writes `report.md` and its four PNG pictures into `dir` (created if missing).
///
/// All pictures are rendered in memory first, so on any error nothing is written; each file
/// is then written atomically (the report last).
pub fn write_report(dir: &Path, data: &ReportData) -> Result<(), ArtifactError> {
    check(data)?;
    let pictures = [
        (SHAPE_VIEWS_PNG, plots::shape_views(data)?),
        (DISTANCE_MAP_PNG, plots::distance_map(data)?),
        (HISTORY_PNG, plots::history(data)?),
        (BEST_PER_NC_PNG, plots::best_per_nc(data)?),
    ];
    std::fs::create_dir_all(dir).map_err(|e| ArtifactError::io(dir, e))?;
    for (name, bytes) in &pictures {
        let path = dir.join(name);
        kiri_mesh::write_atomic(&path, bytes).map_err(|e| ArtifactError::io(&path, e))?;
    }
    let path = dir.join(REPORT_MD);
    kiri_mesh::write_atomic(&path, markdown(data).as_bytes())
        .map_err(|e| ArtifactError::io(&path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::artifacts::history::tests::row;
    use crate::artifacts::plots::{
        BEST_PER_NC_SIZE, DISTANCE_MAP_SIZE, HISTORY_SIZE, SHAPE_VIEWS_SIZE,
    };

    /// A hemisphere target (ρ = 10 mm) and, as the "shape", a slightly larger, flatter cap
    /// shifted by 0.3 mm, with true closest-point distances.
    fn data() -> ReportData {
        let target = kiri_mesh::TargetSurface::hemisphere(10.0, 12);
        let cap = kiri_mesh::TargetSurface::spherical_cap(11.0, 75f64.to_radians(), 10).unwrap();
        let shape_vertices: Vec<[f64; 3]> = cap
            .vertices
            .iter()
            .map(|p| [p[0] + 0.3, p[1], p[2]])
            .collect();
        let distances_mm = shape_vertices
            .iter()
            .map(|&p| {
                let (_, q, _) = kiri_mesh::closest_point(&target.vertices, &target.faces, p);
                ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
            })
            .collect();
        let mut history = Vec::new();
        for n_c in [6, 8, 10] {
            for it in 0..6 {
                let mut r = row(it, n_c, 3.0 / (1.0 + it as f64) / n_c as f64, it != 3);
                r.start = it / 4; // two starts each
                history.push(r);
            }
        }
        history[2].rms_mm = f64::NAN; // a failed evaluation must not break the plot
        ReportData {
            title: "Design for test | target".into(),
            target_vertices: target.vertices,
            target_faces: target.faces,
            shape_vertices,
            shape_faces: cap.faces,
            distances_mm,
            history,
            per_nc: vec![
                NcBest {
                    n_c: 6,
                    rms_mm: 0.9,
                    feasible: true,
                    optimized: true,
                    start_objective: 1e-3,
                    stop: None,
                    binding_constraint: None,
                },
                NcBest {
                    n_c: 8,
                    rms_mm: 0.5,
                    feasible: true,
                    optimized: true,
                    start_objective: 1e-3,
                    stop: None,
                    binding_constraint: Some("min gap 0.5 mm".into()),
                },
                NcBest {
                    n_c: 10,
                    rms_mm: 0.4,
                    feasible: false,
                    optimized: true,
                    start_objective: 1e-3,
                    stop: None,
                    binding_constraint: Some("stability margin μ ≥ μ_min".into()),
                },
                NcBest {
                    n_c: 12,
                    rms_mm: f64::NAN,
                    feasible: false,
                    optimized: false,
                    start_objective: f64::NAN,
                    stop: None,
                    binding_constraint: None,
                },
            ],
            table: vec![
                ("n_c".into(), "8".into()),
                ("RMS distance".into(), "0.500 mm (3.9 % of ρ)".into()),
            ],
            notes: vec!["The wedge family reaches the target.".into()],
            sections: Vec::new(),
            files: vec![("cuts.svg".into(), "cut pattern, true scale".into())],
            rms_reference_mm: Some(("5 % of ρ".into(), 0.64)),
        }
    }

    fn png_size(path: &Path) -> (u32, u32) {
        let file = std::fs::File::open(path).unwrap();
        let mut reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        // Not a blank picture: some pixels are not white.
        assert!(
            buf[..info.buffer_size()].iter().any(|&b| b < 200),
            "{} is blank",
            path.display()
        );
        (info.width, info.height)
    }

    fn scratch(tag: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("kiri-report-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn report_and_pictures_are_written() {
        let dir = scratch("ok");
        write_report(&dir, &data()).unwrap();
        let md = std::fs::read_to_string(dir.join(REPORT_MD)).unwrap();
        for (name, size) in [
            (SHAPE_VIEWS_PNG, SHAPE_VIEWS_SIZE),
            (DISTANCE_MAP_PNG, DISTANCE_MAP_SIZE),
            (HISTORY_PNG, HISTORY_SIZE),
            (BEST_PER_NC_PNG, BEST_PER_NC_SIZE),
        ] {
            assert_eq!(png_size(&dir.join(name)), size, "{name}");
            assert!(
                md.contains(&format!("]({name})")),
                "report does not show {name}"
            );
        }
        assert!(md.starts_with("# Design for test | target\n"));
        assert!(md.contains("| RMS distance | 0.500 mm (3.9 % of ρ) |"));
        assert!(md.contains(
            "| 10 | 1.000e-3 | 0.4000 | optimized, **infeasible** | — | stability margin μ ≥ μ_min |"
        ));
        assert!(md.contains("| 12 | — | — | screened only | — | — |"));
        assert!(md.contains("[`cuts.svg`](cuts.svg)"));
        assert!(md.contains("18 steps recorded, 15 accepted"));
        // Only the report and its pictures, no temporary files.
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(
            names,
            vec![
                BEST_PER_NC_PNG,
                DISTANCE_MAP_PNG,
                HISTORY_PNG,
                REPORT_MD,
                SHAPE_VIEWS_PNG
            ]
        );
        if let Some(keep) = std::env::var_os("KIRI_KEEP_REPORT") {
            // For looking at the pictures: KIRI_KEEP_REPORT=/some/dir cargo test ...
            write_report(Path::new(&keep), &data()).unwrap();
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn empty_history_and_no_per_nc_still_draw() {
        let dir = scratch("empty");
        let d = ReportData {
            history: vec![],
            per_nc: vec![],
            rms_reference_mm: None,
            ..data()
        };
        write_report(&dir, &d).unwrap();
        assert_eq!(png_size(&dir.join(HISTORY_PNG)), HISTORY_SIZE);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn inconsistent_data_writes_nothing() {
        let dir = scratch("bad");
        let mut d = data();
        d.distances_mm.pop();
        assert!(matches!(
            write_report(&dir, &d),
            Err(ArtifactError::InvalidData(_))
        ));
        let mut d = data();
        d.shape_faces.push([0, 1, 10_000]);
        assert!(matches!(
            write_report(&dir, &d),
            Err(ArtifactError::InvalidData(_))
        ));
        let mut d = data();
        d.target_vertices[3][1] = f64::NAN;
        assert!(matches!(
            write_report(&dir, &d),
            Err(ArtifactError::InvalidData(_))
        ));
        assert!(!dir.exists());
    }
}
