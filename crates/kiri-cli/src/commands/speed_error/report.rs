//! The speed-vs-error report (Markdown): per case the runs over the meshes with their
//! errors and times, the model options' differences, and which mesh gives which accuracy.

use std::fmt::Write as _;

use super::measure::relative;
use super::pick::{coarsest_within, Measure, Pick};
use super::results::{solved, CaseResult, SeriesResult};
use super::richardson::extrapolate;

/// Shape bounds (RMS distance to the reference over the disc radius) of the pick table.
pub const SHAPE_BOUNDS: [f64; 3] = [1e-2, 2.5e-3, 1e-3];
/// Cup-height bounds (relative) of the pick table.
pub const HEIGHT_BOUNDS: [f64; 2] = [1e-2, 1e-3];

fn pct(v: f64) -> String {
    if !v.is_finite() {
        "–".into()
    } else if v == 0.0 {
        "0".into()
    } else if 100.0 * v >= 0.1 {
        format!("{:.2}", 100.0 * v)
    } else {
        format!("{:.1e}", 100.0 * v)
    }
}

fn mm(v: f64) -> String {
    if !v.is_finite() {
        "–".into()
    } else if v == 0.0 {
        "0".into()
    } else if v >= 0.01 {
        format!("{v:.3}")
    } else {
        format!("{v:.1e}")
    }
}

/// Disc radius of a series' design (mm), the scale of its shape errors.
pub fn radius_mm(s: &SeriesResult) -> f64 {
    s.spec.design_radius_mm()
}

/// A run's size: its faces, or its meridian elements for the axisymmetric model.
pub fn size(s: &super::measure::Solved) -> String {
    match s.elements {
        Some(n) => format!("{n} el."),
        None => format!("{} faces", s.faces),
    }
}

fn state(s: &super::measure::Solved) -> String {
    let mut parts = Vec::new();
    if s.contact {
        parts.push("contact on".to_string());
    }
    if s.self_intersections > 0 {
        parts.push(format!("{} intersecting pairs", s.self_intersections));
    }
    parts.join(", ")
}

fn reference_line(md: &mut String, s: &SeriesResult) -> std::fmt::Result {
    let Some(r) = s.reference_run() else {
        return writeln!(md, "- **{}**: no mesh converged.", s.spec.label);
    };
    let i = s.reference.expect("reference run exists");
    let edge = s.runs[i].edge_mm;
    let converged: Vec<(f64, f64)> = s.runs[..=i]
        .iter()
        .filter_map(|m| solved(m).map(|v| (m.edge_mm, v.height_mm)))
        .collect();
    let fit = (converged.len() >= 3)
        .then(|| {
            let n = converged.len();
            extrapolate([converged[n - 3], converged[n - 2], converged[n - 1]])
        })
        .flatten();
    write!(
        md,
        "- **{}**: reference edge {edge} mm ({}), H = {:.5} mm, E = {:.4} kPa·mm³. ",
        s.spec.label,
        size(r),
        r.height_mm,
        r.energy
    )?;
    match fit {
        Some(e) => writeln!(
            md,
            "Richardson extrapolation of H over the three finest meshes: H∞ = {:.5} mm \
             (order {:.2}), so the reference's own H error is about {}%.",
            e.limit,
            e.order,
            pct(relative(r.height_mm, e.limit))
        ),
        None => {
            let n = converged.len();
            let last = (n >= 2).then(|| relative(converged[n - 2].1, converged[n - 1].1));
            writeln!(
                md,
                "H over the three finest meshes is not monotone (or too few converged), so no \
                 Richardson estimate; the reference's H error is of the order of the last \
                 change, {}%.",
                last.map(pct).unwrap_or("–".into())
            )
        }
    }
}

fn runs_table(md: &mut String, c: &CaseResult) -> std::fmt::Result {
    let closed = c.case.closed_form_height_mm.as_ref();
    let target = c.case.target.is_some();
    write!(
        md,
        "| options | edge (mm) | faces | DOFs | Newton it. | steps | wall (s) | CPU (s) | CPU / coarsest | H (mm) | H error (%) |"
    )?;
    if let Some((_, name)) = closed {
        write!(md, " H vs {name} (%) |")?;
    }
    write!(md, " shape RMS vs ref (mm) | E error (%) |")?;
    if target {
        write!(md, " RMS to target (mm) |")?;
    }
    writeln!(md, " k | stable | state |")?;
    let cols = 16 + usize::from(closed.is_some()) + usize::from(target);
    writeln!(md, "|{}", "---|".repeat(cols))?;
    for s in &c.series {
        let unit = s.coarsest_cpu_s();
        for (i, m) in s.runs.iter().enumerate() {
            let v = match &m.outcome {
                Ok(v) => v,
                Err(e) => {
                    writeln!(
                        md,
                        "| {} | {} | failed: {} |{}",
                        s.spec.label,
                        m.edge_mm,
                        e.replace('|', "/"),
                        "|".repeat(cols - 3)
                    )?;
                    continue;
                }
            };
            let e = s.errors[i].expect("a converged run has errors");
            let is_ref = s.reference == Some(i);
            let (he, sh, ee) = if is_ref {
                ("ref".to_string(), "ref".to_string(), "ref".to_string())
            } else {
                (pct(e.height_rel), mm(e.shape_rms_mm), pct(e.energy_rel))
            };
            write!(
                md,
                "| {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.1} | {:.4} | {he} |",
                s.spec.label,
                m.edge_mm,
                v.elements
                    .map(|n| format!("{n} el."))
                    .unwrap_or_else(|| v.faces.to_string()),
                v.dofs,
                v.newton_iterations,
                v.continuation_steps,
                v.wall_s,
                v.cpu_s,
                unit.map(|u| v.cpu_s / u).unwrap_or(f64::NAN),
                v.height_mm
            )?;
            if let Some((h, _)) = closed {
                write!(md, " {} |", pct(relative(v.height_mm, *h)))?;
            }
            write!(md, " {sh} | {ee} |")?;
            if target {
                write!(md, " {} |", mm(v.target_rms_mm.unwrap_or(f64::NAN)))?;
            }
            writeln!(
                md,
                " {} | {} | {} |",
                v.mode_k.map(|k| k.to_string()).unwrap_or("–".into()),
                if v.stable { "yes" } else { "no" },
                state(v)
            )?;
        }
    }
    Ok(())
}

fn options_table(md: &mut String, c: &CaseResult) -> std::fmt::Result {
    let Some(base) = c.series.first().and_then(|s| s.reference_run()) else {
        return Ok(());
    };
    let cmp = match super::measure::Comparer::new(base) {
        Ok(cmp) => cmp,
        Err(_) => return Ok(()),
    };
    writeln!(
        md,
        "\nModel options against the default, each on its own reference mesh:\n\n\
         | options | H (mm) | H vs default (%) | shape RMS vs default (mm) | E vs default (%) | CPU at the reference mesh / default's |\n\
         |---|---|---|---|---|---|"
    )?;
    for s in &c.series[1..] {
        match s.reference_run() {
            Some(r) => {
                let e = cmp.errors(r);
                writeln!(
                    md,
                    "| {} | {:.4} | {} | {} | {} | {:.2} |",
                    s.spec.label,
                    r.height_mm,
                    pct(e.height_rel),
                    mm(e.shape_rms_mm),
                    pct(e.energy_rel),
                    r.cpu_s / base.cpu_s
                )?;
            }
            None => writeln!(md, "| {} | no mesh converged ||||||", s.spec.label)?,
        }
    }
    Ok(())
}

/// One case's section.
pub fn case_section(md: &mut String, c: &CaseResult) -> std::fmt::Result {
    writeln!(md, "\n## {}\n\n{}\n", c.case.title, c.case.note)?;
    if let Some((h, name)) = &c.case.closed_form_height_mm {
        writeln!(md, "Closed form: {name} = {h:.6} mm.\n")?;
    }
    for s in &c.series {
        reference_line(md, s)?;
    }
    writeln!(md)?;
    runs_table(md, c)?;
    if c.series.len() > 1 {
        options_table(md, c)?;
    }
    Ok(())
}

fn pick_cell(s: &SeriesResult, measure: Measure, bound: f64) -> String {
    match coarsest_within(s, measure, bound, radius_mm(s)) {
        None => "–".into(),
        Some(Pick::OnlyReference) => {
            let edge = s.reference.map(|i| s.runs[i].edge_mm).unwrap_or(f64::NAN);
            format!("finer than the next mesh (≤ {edge})")
        }
        Some(Pick::Mesh(i)) => {
            let cpu = solved(&s.runs[i]).map(|v| v.cpu_s).unwrap_or(f64::NAN);
            let unit = s.coarsest_cpu_s().unwrap_or(f64::NAN);
            format!("{} ({:.1}×)", s.runs[i].edge_mm, cpu / unit)
        }
    }
}

/// The "which mesh for which accuracy" table over all cases' series.
pub fn pick_table(md: &mut String, cases: &[CaseResult]) -> std::fmt::Result {
    write!(md, "| case | options |")?;
    for b in SHAPE_BOUNDS {
        write!(md, " shape RMS ≤ {}% of R |", 100.0 * b)?;
    }
    for b in HEIGHT_BOUNDS {
        write!(md, " H within {}% |", 100.0 * b)?;
    }
    writeln!(md)?;
    writeln!(
        md,
        "|---|---|{}",
        "---|".repeat(SHAPE_BOUNDS.len() + HEIGHT_BOUNDS.len())
    )?;
    for c in cases {
        for s in &c.series {
            write!(md, "| {} | {} |", c.case.short, s.spec.label)?;
            for b in SHAPE_BOUNDS {
                write!(md, " {} |", pick_cell(s, Measure::ShapeOverRadius, b))?;
            }
            for b in HEIGHT_BOUNDS {
                if c.case.height_meaningful {
                    write!(md, " {} |", pick_cell(s, Measure::Height, b))?;
                } else {
                    write!(md, " (H ≈ 0) |")?;
                }
            }
            writeln!(md)?;
        }
    }
    Ok(())
}
