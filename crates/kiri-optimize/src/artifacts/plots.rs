//! The report's four pictures, drawn with plotters' bitmap backend into PNG bytes: shape over
//! target (side and top view), distance map, objective history, best RMS per n_c.
//! Lengths in mm; every axis is labelled with its unit.

use std::collections::BTreeMap;
use std::ops::Range;

use plotters::prelude::*;

use super::colormap::viridis;
use super::error::ArtifactError;
use super::raster::{pe, render_png, Area};
use super::report::{ReportData, BEST_PER_NC_PNG, DISTANCE_MAP_PNG, HISTORY_PNG, SHAPE_VIEWS_PNG};

/// Pixel size of the shape-over-target picture.
pub(crate) const SHAPE_VIEWS_SIZE: (u32, u32) = (1400, 680);
/// Pixel size of the distance map.
pub(crate) const DISTANCE_MAP_SIZE: (u32, u32) = (1000, 820);
/// Pixel size of the history picture.
pub(crate) const HISTORY_SIZE: (u32, u32) = (1400, 620);
/// Pixel size of the best-per-n_c picture.
pub(crate) const BEST_PER_NC_SIZE: (u32, u32) = (1000, 560);

const MARGIN: u32 = 15;
const X_LABEL_AREA: u32 = 50;
const Y_LABEL_AREA: u32 = 70;
const FONT: &str = "sans-serif";

/// Shape edges in the views.
const SHAPE_BLUE: RGBColor = RGBColor(20, 70, 200);
/// Target edges in the views.
const TARGET_GREY: RGBColor = RGBColor(175, 175, 175);

/// Distinct series colours (matplotlib's "tab10"), repeated beyond ten series.
pub(crate) const SERIES: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// A tick label: plain decimals between 10⁻³ and 10⁴, scientific notation outside.
pub(crate) fn tick(y: f64) -> String {
    let a = y.abs();
    if a == 0.0 || (1e-3..1e4).contains(&a) {
        let s = format!("{y:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{y:.1e}")
    }
}

/// Unique undirected edges of `faces`.
fn edges(faces: &[[usize; 3]]) -> Vec<[usize; 2]> {
    let mut e: Vec<[usize; 2]> = faces
        .iter()
        .flat_map(|f| (0..3).map(move |j| [f[j].min(f[(j + 1) % 3]), f[j].max(f[(j + 1) % 3])]))
        .collect();
    e.sort_unstable();
    e.dedup();
    e
}

/// Ranges for axes `a` and `b` of `points` that show them all with equal scale in a plotting
/// area of `px` pixels (5 % padding).
fn equal_ranges(
    points: impl Iterator<Item = (f64, f64)>,
    px: (u32, u32),
) -> (Range<f64>, Range<f64>) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (a, b) in points {
        lo = [lo[0].min(a), lo[1].min(b)];
        hi = [hi[0].max(a), hi[1].max(b)];
    }
    if !(lo[0].is_finite() && lo[1].is_finite()) {
        return (-1.0..1.0, -1.0..1.0);
    }
    let (w, h) = (px.0.max(1) as f64, px.1.max(1) as f64);
    let scale = ((hi[0] - lo[0]) / w).max((hi[1] - lo[1]) / h).max(1e-9) * 1.1;
    let (ca, cb) = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]));
    (
        (ca - 0.5 * w * scale)..(ca + 0.5 * w * scale),
        (cb - 0.5 * h * scale)..(cb + 0.5 * h * scale),
    )
}

/// Pixels of the plotting area a chart with the standard margins leaves in `area`.
fn plot_px(area: &Area) -> (u32, u32) {
    let (w, h) = area.dim_in_pixel();
    (
        w.saturating_sub(2 * MARGIN + Y_LABEL_AREA),
        h.saturating_sub(2 * MARGIN + X_LABEL_AREA),
    )
}

/// Shape over target from the side (x–z) and from above (x–y): the target as a light grey
/// wireframe, the aligned shape's edges in blue over it, equal scales.
pub(crate) fn shape_views(d: &ReportData) -> Result<Vec<u8>, ArtifactError> {
    let target_edges = edges(&d.target_faces);
    let shape_edges = edges(&d.shape_faces);
    render_png(SHAPE_VIEWS_PNG, SHAPE_VIEWS_SIZE, |root| {
        let root = root
            .titled(
                "Shape (blue) over target (grey), after alignment",
                (FONT, 24),
            )
            .map_err(pe)?;
        let panels = root.split_evenly((1, 2));
        let views: [(&str, usize, &str); 2] = [
            ("side view (x–z)", 2, "z (mm)"),
            ("top view (x–y), from +z", 1, "y (mm)"),
        ];
        for (panel, (name, axis, ydesc)) in panels.iter().zip(views) {
            let panel = panel.titled(name, (FONT, 18)).map_err(pe)?;
            let proj = |p: &[f64; 3]| (p[0], p[axis]);
            let all = d.target_vertices.iter().chain(&d.shape_vertices).map(proj);
            let (xr, yr) = equal_ranges(all, plot_px(&panel));
            let mut chart = ChartBuilder::on(&panel)
                .margin(MARGIN)
                .x_label_area_size(X_LABEL_AREA)
                .y_label_area_size(Y_LABEL_AREA)
                .build_cartesian_2d(xr, yr)
                .map_err(pe)?;
            chart
                .configure_mesh()
                .x_desc("x (mm)")
                .y_desc(ydesc)
                .label_style((FONT, 14))
                .light_line_style(WHITE)
                .draw()
                .map_err(pe)?;
            let line = |verts: &[[f64; 3]], e: &[usize; 2], style: ShapeStyle| {
                PathElement::new(vec![proj(&verts[e[0]]), proj(&verts[e[1]])], style)
            };
            let grey = ShapeStyle::from(&TARGET_GREY).stroke_width(1);
            chart
                .draw_series(
                    target_edges
                        .iter()
                        .map(|e| line(&d.target_vertices, e, grey)),
                )
                .map_err(pe)?
                .label("target")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey));
            let blue = ShapeStyle::from(&SHAPE_BLUE.mix(0.7)).stroke_width(1);
            chart
                .draw_series(shape_edges.iter().map(|e| line(&d.shape_vertices, e, blue)))
                .map_err(pe)?
                .label("shape")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue));
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 14))
                .draw()
                .map_err(pe)?;
        }
        Ok(())
    })
}

/// Top view of the aligned shape, each triangle filled with the colour of its vertices' mean
/// distance to the target (viridis, 0 to the largest distance), with a colour bar in mm.
pub(crate) fn distance_map(d: &ReportData) -> Result<Vec<u8>, ArtifactError> {
    let dmax = d
        .distances_mm
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0f64, f64::max)
        .max(1e-9);
    let n = d.distances_mm.len().max(1) as f64;
    let mean = d.distances_mm.iter().filter(|x| x.is_finite()).sum::<f64>() / n;
    // Painter's order: lowest triangles first, so what is seen from +z is drawn last.
    let mut order: Vec<usize> = (0..d.shape_faces.len()).collect();
    let zc = |f: usize| {
        d.shape_faces[f]
            .iter()
            .map(|&v| d.shape_vertices[v][2])
            .sum::<f64>()
    };
    order.sort_by(|&a, &b| zc(a).total_cmp(&zc(b)));
    render_png(DISTANCE_MAP_PNG, DISTANCE_MAP_SIZE, |root| {
        let root = root
            .titled(
                &format!(
                    "Distance of the aligned shape to the target (top view, from +z): \
                     mean {mean:.3} mm, max {dmax:.3} mm"
                ),
                (FONT, 20),
            )
            .map_err(pe)?;
        let (w, _) = root.dim_in_pixel();
        let (map, bar) = root.split_horizontally(w.saturating_sub(170));
        let proj = |p: &[f64; 3]| (p[0], p[1]);
        let (xr, yr) = equal_ranges(d.shape_vertices.iter().map(proj), plot_px(&map));
        let mut chart = ChartBuilder::on(&map)
            .margin(MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(xr, yr)
            .map_err(pe)?;
        chart
            .configure_mesh()
            .x_desc("x (mm)")
            .y_desc("y (mm)")
            .label_style((FONT, 14))
            .light_line_style(WHITE)
            .draw()
            .map_err(pe)?;
        chart
            .draw_series(order.iter().map(|&f| {
                let t = d.shape_faces[f];
                let dist = t.iter().map(|&v| d.distances_mm[v]).sum::<f64>() / 3.0;
                Polygon::new(
                    t.iter()
                        .map(|&v| proj(&d.shape_vertices[v]))
                        .collect::<Vec<_>>(),
                    viridis(dist / dmax).filled(),
                )
            }))
            .map_err(pe)?;

        let mut cb = ChartBuilder::on(&bar)
            .margin(MARGIN)
            .margin_right(25)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA + 10)
            .build_cartesian_2d(0.0..1.0, 0.0..dmax)
            .map_err(pe)?;
        cb.configure_mesh()
            .disable_x_mesh()
            .disable_y_mesh()
            .x_labels(0)
            .y_desc("distance to target (mm)")
            .label_style((FONT, 14))
            .draw()
            .map_err(pe)?;
        let steps = 200;
        cb.draw_series((0..steps).map(|k| {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            Rectangle::new(
                [(0.0, a * dmax), (1.0, b * dmax)],
                viridis(0.5 * (a + b)).filled(),
            )
        }))
        .map_err(pe)?;
        Ok(())
    })
}

/// Objective (left) and two-way RMS distance (right) against iteration, log scale, one
/// colour per n_c: accepted steps joined by lines (per start), rejected ones as crosses.
pub(crate) fn history(d: &ReportData) -> Result<Vec<u8>, ArtifactError> {
    // Rows grouped by n_c, then by start, in the given order.
    let mut by_nc: BTreeMap<usize, BTreeMap<usize, Vec<usize>>> = BTreeMap::new();
    for (i, r) in d.history.iter().enumerate() {
        by_nc
            .entry(r.n_c)
            .or_default()
            .entry(r.start)
            .or_default()
            .push(i);
    }
    let colour = |k: usize| SERIES[k % SERIES.len()];
    render_png(HISTORY_PNG, HISTORY_SIZE, |root| {
        let root = root
            .titled("Optimizer history (one colour per n_c)", (FONT, 24))
            .map_err(pe)?;
        let panels = root.split_evenly((1, 2));
        type Value = fn(&super::history::HistoryRow) -> f64;
        let series: [(&str, &str, Value); 2] = [
            ("objective", "objective D (dimensionless, log)", |r| {
                r.objective
            }),
            ("two-way RMS distance", "RMS distance (mm, log)", |r| {
                r.rms_mm
            }),
        ];
        for (panel, (name, ydesc, value)) in panels.iter().zip(series) {
            let panel = panel.titled(name, (FONT, 18)).map_err(pe)?;
            let good = |r: &super::history::HistoryRow| value(r).is_finite() && value(r) > 0.0;
            let (lo, hi) = d
                .history
                .iter()
                .filter(|r| good(r))
                .map(value)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            if !lo.is_finite() {
                panel
                    .draw(&Text::new(
                        format!("no finite positive {name} recorded"),
                        (40, 60),
                        (FONT, 18),
                    ))
                    .map_err(pe)?;
                continue;
            }
            let (lo, hi) = (lo / 1.5, if hi > lo * 1.01 { hi * 1.5 } else { lo * 3.0 });
            let it_max = d.history.iter().map(|r| r.iteration).max().unwrap_or(0) as f64;
            let mut chart = ChartBuilder::on(&panel)
                .margin(MARGIN)
                .x_label_area_size(X_LABEL_AREA)
                .y_label_area_size(Y_LABEL_AREA + 10)
                .build_cartesian_2d(-0.5..(it_max + 0.5).max(1.5), (lo..hi).log_scale())
                .map_err(pe)?;
            chart
                .configure_mesh()
                .x_desc("iteration")
                .y_desc(ydesc)
                .label_style((FONT, 14))
                .x_label_formatter(&|x| format!("{x:.0}"))
                .y_label_formatter(&|y| tick(*y))
                .draw()
                .map_err(pe)?;
            for (k, (n_c, starts)) in by_nc.iter().enumerate() {
                let c = colour(k);
                for (s, rows) in starts.values().enumerate() {
                    let pts = |accepted: bool| {
                        rows.iter()
                            .map(|&i| &d.history[i])
                            .filter(move |r| r.accepted == accepted && good(r))
                            .map(|r| (r.iteration as f64, value(r)))
                    };
                    let line = chart
                        .draw_series(LineSeries::new(pts(true), c.stroke_width(2)))
                        .map_err(pe)?;
                    if s == 0 {
                        line.label(format!("n_c = {n_c}")).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                        });
                    }
                    chart
                        .draw_series(pts(true).map(|p| Circle::new(p, 3, c.filled())))
                        .map_err(pe)?;
                    chart
                        .draw_series(pts(false).map(|p| Cross::new(p, 4, c.stroke_width(1))))
                        .map_err(pe)?;
                }
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 12))
                .draw()
                .map_err(pe)?;
        }
        Ok(())
    })
}

/// Best two-way RMS per optimized n_c: a bar per n_c, blue when a feasible design was found
/// (the best one dark), grey with a red cross when not (the reason is in the report's
/// table); counts only screened get no bar; optionally a dashed reference line (e.g. the acceptance bound).
pub(crate) fn best_per_nc(d: &ReportData) -> Result<Vec<u8>, ArtifactError> {
    let finite = |x: f64| x.is_finite() && x >= 0.0;
    let ymax = d
        .per_nc
        .iter()
        .map(|b| b.rms_mm)
        .chain(d.rms_reference_mm.as_ref().map(|r| r.1))
        .filter(|x| finite(*x))
        .fold(0.0f64, f64::max)
        .max(1e-6)
        * 1.4; // headroom for the legend
    let best = d
        .per_nc
        .iter()
        .filter(|b| b.feasible && finite(b.rms_mm))
        .min_by(|a, b| a.rms_mm.total_cmp(&b.rms_mm))
        .map(|b| b.n_c);
    let (n_lo, n_hi) = d
        .per_nc
        .iter()
        .fold((usize::MAX, 0), |(a, b), x| (a.min(x.n_c), b.max(x.n_c)));
    let (x0, x1) = if n_lo > n_hi {
        (0.0, 2.0)
    } else {
        (n_lo as f64 - 1.0, n_hi as f64 + 1.0)
    };
    render_png(BEST_PER_NC_PNG, BEST_PER_NC_SIZE, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption("Best two-way RMS distance per number of gaps", (FONT, 22))
            .margin(MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(x0..x1, 0.0..ymax)
            .map_err(pe)?;
        chart
            .configure_mesh()
            .x_desc("number of gaps n_c")
            .y_desc("best RMS distance (mm)")
            .label_style((FONT, 14))
            .x_labels(((x1 - x0) as usize + 1).min(60))
            .x_label_formatter(&|x| {
                if (x - x.round()).abs() < 1e-6 {
                    format!("{:.0}", x.round())
                } else {
                    String::new()
                }
            })
            .disable_x_mesh()
            .draw()
            .map_err(pe)?;
        let blue = RGBColor(110, 150, 215);
        let dark = RGBColor(20, 60, 160);
        let grey = RGBColor(200, 200, 200);
        let bar = |n: f64, h: f64| [(n - 0.35, 0.0), (n + 0.35, h)];
        let feasible: Vec<_> = d
            .per_nc
            .iter()
            .filter(|b| b.feasible && finite(b.rms_mm))
            .collect();
        chart
            .draw_series(feasible.iter().map(|b| {
                let c = if Some(b.n_c) == best { dark } else { blue };
                Rectangle::new(bar(b.n_c as f64, b.rms_mm), c.filled())
            }))
            .map_err(pe)?
            .label("feasible (best: dark)")
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], blue.filled()));
        let infeasible: Vec<_> = d
            .per_nc
            .iter()
            .filter(|b| b.optimized && !b.feasible)
            .collect();
        chart
            .draw_series(
                infeasible
                    .iter()
                    .filter(|b| finite(b.rms_mm))
                    .map(|b| Rectangle::new(bar(b.n_c as f64, b.rms_mm), grey.filled())),
            )
            .map_err(pe)?;
        chart
            .draw_series(infeasible.iter().map(|b| {
                let y = if finite(b.rms_mm) { b.rms_mm } else { 0.0 } + 0.03 * ymax;
                Cross::new((b.n_c as f64, y), 7, RED.stroke_width(3))
            }))
            .map_err(pe)?
            .label("infeasible (binding constraint in the table)")
            .legend(|(x, y)| Cross::new((x + 7, y), 6, RED.stroke_width(3)));
        if let Some(b) = best.and_then(|n| d.per_nc.iter().find(|b| b.n_c == n)) {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("best {:.3} mm", b.rms_mm),
                    (b.n_c as f64 - 0.5, b.rms_mm + 0.06 * ymax),
                    (FONT, 14),
                )))
                .map_err(pe)?;
        }
        if let Some((label, value)) = d.rms_reference_mm.as_ref().filter(|r| finite(r.1)) {
            let v = *value;
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(x0, v), (x1, v)],
                    8,
                    5,
                    BLACK.stroke_width(2),
                ))
                .map_err(pe)?
                .label(format!("{label} ({v:.3} mm)"))
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()
            .map_err(pe)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_ranges_keep_the_aspect() {
        let pts = [(0.0, 0.0), (10.0, 2.0)];
        let (x, y) = equal_ranges(pts.into_iter(), (500, 250));
        let sx = (x.end - x.start) / 500.0;
        let sy = (y.end - y.start) / 250.0;
        assert!((sx - sy).abs() < 1e-12 * sx);
        assert!(x.start < 0.0 && x.end > 10.0 && y.start < 0.0 && y.end > 2.0);
    }

    #[test]
    fn tick_labels() {
        assert_eq!(tick(0.5), "0.5");
        assert_eq!(tick(100.0), "100");
        assert_eq!(tick(2.5e-5), "2.5e-5");
        assert_eq!(tick(0.0), "0");
    }

    #[test]
    fn unique_edges() {
        assert_eq!(
            edges(&[[0, 1, 2], [2, 1, 3]]),
            vec![[0, 1], [0, 2], [1, 2], [1, 3], [2, 3]]
        );
    }
}
