//! The κ0 study's picture (`map.svg`, `map.png`): the dimensionless critical natural
//! curvature κ0_crit·R²/h against the slenderness h/R, one series per Poisson ratio ν, each
//! point labelled with the rim wavenumber k of its critical mode where it is not 2. In
//! plate theory each series is flat; its rise or fall at large h/R is the shell's thickness
//! effect. Points where no loss of stability was found are crosses on the bottom axis.

use std::collections::BTreeMap;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::ArtifactError;
use super::plots::{tick, SERIES};
use super::raster::{pe, render_png, render_svg};
use crate::study::kappa0::Kappa0Record;

/// Pixel size of the κ0 map picture.
pub const KAPPA0_MAP_SIZE: (u32, u32) = (1000, 640);

const FONT: &str = "sans-serif";

/// The slenderness h/R of a record.
fn slenderness(r: &Kappa0Record) -> f64 {
    r.thickness_mm / r.radius_mm
}

/// The (min, max) of `v`, or `fallback` when it is empty.
fn range(v: impl Iterator<Item = f64>, fallback: (f64, f64)) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    });
    if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        fallback
    }
}

/// Draws the map of `records` on `root`.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    records: &[Kappa0Record],
) -> Result<(), String> {
    let found: Vec<&Kappa0Record> = records
        .iter()
        .filter(|r| r.kappa0_crit_dimensionless.is_some())
        .collect();
    let (s0, s1) = range(records.iter().map(slenderness), (0.0, 0.1));
    let spad = 0.05 * (s1 - s0).max(0.01);
    let (x0, x1) = ((s0 - spad).max(0.0), s1 + spad);
    let (k0, k1) = range(
        found.iter().filter_map(|r| r.kappa0_crit_dimensionless),
        (4.0, 6.0),
    );
    // Room above the highest curve for the legend (one line per ν).
    let span = (k1 - k0).max(0.5);
    let (y0, y1) = (k0 - 0.1 * span, k1 + 0.35 * span);
    let model = records.first().map(|r| r.model.name()).unwrap_or("axisym");
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!("Where the naturally curved disc's axisymmetric cup loses stability ({model} model)"),
            (FONT, 22),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(pe)?;
    chart
        .configure_mesh()
        .x_desc("slenderness h/R")
        .y_desc("critical natural curvature κ0·R²/h")
        .x_label_formatter(&|x| tick(*x))
        .y_label_formatter(&|y| tick(*y))
        .label_style((FONT, 14))
        .draw()
        .map_err(pe)?;
    // One series per ν, its points in ascending h/R.
    let mut series: BTreeMap<u64, Vec<&Kappa0Record>> = BTreeMap::new();
    for r in &found {
        series.entry(r.poisson.to_bits()).or_default().push(r);
    }
    let mut keys: Vec<u64> = series.keys().copied().collect();
    keys.sort_by(|a, b| f64::from_bits(*a).total_cmp(&f64::from_bits(*b)));
    for (i, key) in keys.iter().enumerate() {
        let mut pts = series[key].clone();
        pts.sort_by(|a, b| slenderness(a).total_cmp(&slenderness(b)));
        let colour = SERIES[i % SERIES.len()];
        let xy: Vec<(f64, f64)> = pts
            .iter()
            .filter_map(|r| r.kappa0_crit_dimensionless.map(|k| (slenderness(r), k)))
            .collect();
        chart
            .draw_series(LineSeries::new(xy.clone(), colour.stroke_width(2)))
            .map_err(pe)?;
        chart
            .draw_series(xy.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(pe)?
            .label(format!("ν = {}", f64::from_bits(*key)))
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        chart
            .draw_series(pts.iter().filter(|r| r.mode_k != Some(2)).filter_map(|r| {
                let k = r.kappa0_crit_dimensionless?;
                let m = r.mode_k.map(|k| k.to_string()).unwrap_or("?".into());
                Some(Text::new(
                    format!("k = {m}"),
                    (slenderness(r), k + 0.03 * (y1 - y0)),
                    (FONT, 13),
                ))
            }))
            .map_err(pe)?;
    }
    let failed: Vec<f64> = records
        .iter()
        .filter(|r| r.kappa0_crit_dimensionless.is_none())
        .map(slenderness)
        .collect();
    if !failed.is_empty() {
        chart
            .draw_series(
                failed
                    .iter()
                    .map(|&s| Cross::new((s, y0 + 0.03 * (y1 - y0)), 6, RED.stroke_width(2))),
            )
            .map_err(pe)?
            .label("no loss of stability found (map.csv says why)")
            .legend(|(x, y)| Cross::new((x + 10, y), 5, RED.stroke_width(2)));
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
}

/// The κ0 map of `records` as SVG text and PNG bytes.
pub fn kappa0_map_pictures(records: &[Kappa0Record]) -> Result<(String, Vec<u8>), ArtifactError> {
    let svg = render_svg(crate::study::MAP_SVG, KAPPA0_MAP_SIZE, |root| {
        draw(root, records)
    })?;
    let png = render_png(crate::study::MAP_PNG, KAPPA0_MAP_SIZE, |root| {
        draw(root, records)
    })?;
    Ok((svg, png))
}
