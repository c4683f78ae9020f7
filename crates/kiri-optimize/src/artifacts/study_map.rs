//! The α–λ study's picture (`map.svg`, `map.png`): λ_bif, where the n_c-fold symmetric
//! state first loses stability, against the removed fraction α, one series per (n_c, r̄),
//! each point labelled with the rim wavenumber k of its critical mode where it is not 2.
//! Points where no loss of stability was found are crosses on the bottom axis.

use std::collections::BTreeMap;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::ArtifactError;
use super::plots::{tick, SERIES};
use super::raster::{pe, render_png, render_svg};
use crate::study::PointRecord;

/// Pixel size of the map picture.
pub const MAP_SIZE: (u32, u32) = (1000, 640);

const FONT: &str = "sans-serif";

/// Draws the map of `records` on `root`.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    records: &[PointRecord],
) -> Result<(), String> {
    let found: Vec<&PointRecord> = records.iter().filter(|r| r.lambda_bif.is_some()).collect();
    let (mut a0, mut a1) = records
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(r.alpha), hi.max(r.alpha))
        });
    if !(a0.is_finite() && a1.is_finite()) {
        (a0, a1) = (0.0, 1.0);
    }
    let apad = 0.05 * (a1 - a0).max(0.02);
    let (x0, x1) = ((a0 - apad).max(0.0), a1 + apad);
    let (mut l0, mut l1) = found
        .iter()
        .filter_map(|r| r.lambda_bif)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), l| {
            (lo.min(l), hi.max(l))
        });
    if !(l0.is_finite() && l1.is_finite()) {
        (l0, l1) = (1.0, 1.1);
    }
    let lpad = 0.1 * (l1 - l0).max(0.01);
    let (y0, y1) = (l0 - lpad, l1 + lpad);
    let mut chart = ChartBuilder::on(root)
        .caption(
            "Where the n_c-fold symmetric state loses stability",
            (FONT, 22),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(pe)?;
    chart
        .configure_mesh()
        .x_desc("removed fraction of the cut layer α")
        .y_desc("prestretch λ_bif")
        .x_label_formatter(&|x| tick(*x))
        .y_label_formatter(&|y| tick(*y))
        .label_style((FONT, 14))
        .draw()
        .map_err(pe)?;
    // One series per (n_c, r̄), in the records' order (they come sorted by n_c, r̄, α).
    let mut series: BTreeMap<(usize, u64), Vec<&PointRecord>> = BTreeMap::new();
    for r in &found {
        series.entry((r.n_c, r.rbar.to_bits())).or_default().push(r);
    }
    for (i, ((n_c, rbar), pts)) in series.iter().enumerate() {
        let colour = SERIES[i % SERIES.len()];
        let xy: Vec<(f64, f64)> = pts
            .iter()
            .filter_map(|r| r.lambda_bif.map(|l| (r.alpha, l)))
            .collect();
        chart
            .draw_series(LineSeries::new(xy.clone(), colour.stroke_width(2)))
            .map_err(pe)?;
        chart
            .draw_series(xy.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(pe)?
            .label(format!("n_c = {n_c}, r̄ = {}", f64::from_bits(*rbar)))
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        chart
            .draw_series(pts.iter().filter(|r| r.mode_k != Some(2)).filter_map(|r| {
                let l = r.lambda_bif?;
                let k = r.mode_k.map(|k| k.to_string()).unwrap_or("?".into());
                Some(Text::new(
                    format!("k = {k}"),
                    (r.alpha, l + 0.03 * (y1 - y0)),
                    (FONT, 13),
                ))
            }))
            .map_err(pe)?;
    }
    let failed: Vec<f64> = records
        .iter()
        .filter(|r| r.lambda_bif.is_none())
        .map(|r| r.alpha)
        .collect();
    if !failed.is_empty() {
        chart
            .draw_series(
                failed
                    .iter()
                    .map(|&a| Cross::new((a, y0 + 0.03 * (y1 - y0)), 6, RED.stroke_width(2))),
            )
            .map_err(pe)?
            .label("no loss of stability found (map.csv says why)")
            .legend(|(x, y)| Cross::new((x + 10, y), 5, RED.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()
        .map_err(pe)?;
    Ok(())
}

/// The map of `records` as SVG text and PNG bytes.
pub fn map_pictures(records: &[PointRecord]) -> Result<(String, Vec<u8>), ArtifactError> {
    let svg = render_svg(crate::study::MAP_SVG, MAP_SIZE, |root| draw(root, records))?;
    let png = render_png(crate::study::MAP_PNG, MAP_SIZE, |root| draw(root, records))?;
    Ok((svg, png))
}
