//! The α–λ study's heat map (`heat.svg`, `heat.png`) for grids over more than one (n_c, r̄):
//! one row per (n_c, r̄), one column per α, each cell coloured by λ_bif (viridis, from the
//! grid's lowest to its highest) and labelled with it; grey cells found no loss of
//! stability. A one-row grid has no heat map (its `map.svg` says everything).

use std::collections::BTreeSet;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::colormap::viridis;
use super::error::ArtifactError;
use super::plots::tick;
use super::raster::{pe, render_png, render_svg};
use crate::study::PointRecord;

/// Pixel size of the heat map.
pub const HEAT_SIZE: (u32, u32) = (1100, 640);

const FONT: &str = "sans-serif";

/// The grid's axes: the distinct (n_c, r̄) rows and α columns, sorted.
fn axes(records: &[PointRecord]) -> (Vec<(usize, u64)>, Vec<u64>) {
    let rows: BTreeSet<(usize, u64)> = records.iter().map(|r| (r.n_c, r.rbar.to_bits())).collect();
    let mut cols: Vec<u64> = records
        .iter()
        .map(|r| r.alpha.to_bits())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    cols.sort_by(|a, b| f64::from_bits(*a).total_cmp(&f64::from_bits(*b)));
    (rows.into_iter().collect(), cols)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    records: &[PointRecord],
) -> Result<(), String> {
    let (rows, cols) = axes(records);
    let found: Vec<f64> = records.iter().filter_map(|r| r.lambda_bif).collect();
    let lo = found.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = found.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = if hi > lo { hi - lo } else { 1.0 };
    let caption = if found.is_empty() {
        "λ_bif over the grid: no loss of stability found".to_string()
    } else {
        format!(
            "λ_bif over the grid (colour: {} dark … {} bright)",
            tick(lo),
            tick(hi)
        )
    };
    let (nx, ny) = (cols.len() as f64, rows.len() as f64);
    let mut chart = ChartBuilder::on(root)
        .caption(caption, (FONT, 20))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(120)
        .build_cartesian_2d(0.0..nx, 0.0..ny)
        .map_err(pe)?;
    let col_label = |x: &f64| {
        let i = x.floor() as usize;
        if (x - x.floor() - 0.5).abs() < 1e-9 && i < cols.len() {
            tick(f64::from_bits(cols[i]))
        } else {
            String::new()
        }
    };
    let row_label = |y: &f64| {
        let i = y.floor() as usize;
        if (y - y.floor() - 0.5).abs() < 1e-9 && i < rows.len() {
            let (n_c, rbar) = rows[i];
            format!("n_c = {n_c}, r̄ = {}", f64::from_bits(rbar))
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(2 * cols.len() + 1)
        .y_labels(2 * rows.len() + 1)
        .x_desc("removed fraction of the cut layer α")
        .x_label_formatter(&col_label)
        .y_label_formatter(&row_label)
        .label_style((FONT, 14))
        .draw()
        .map_err(pe)?;
    for r in records {
        let Some(i) = cols.iter().position(|&a| a == r.alpha.to_bits()) else {
            continue;
        };
        let Some(j) = rows.iter().position(|&k| k == (r.n_c, r.rbar.to_bits())) else {
            continue;
        };
        let (x, y) = (i as f64, j as f64);
        let (fill, label) = match r.lambda_bif {
            Some(l) => (viridis((l - lo) / span), format!("{l:.3}")),
            None => (RGBColor(200, 200, 200), "—".to_string()),
        };
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x, y), (x + 1.0, y + 1.0)],
                fill.filled(),
            )))
            .map_err(pe)?;
        let ink = match r.lambda_bif {
            Some(l) if (l - lo) / span > 0.6 => BLACK,
            Some(_) => WHITE,
            None => BLACK,
        };
        chart
            .draw_series(std::iter::once(Text::new(
                label,
                (x + 0.5, y + 0.5),
                (FONT, 16)
                    .into_font()
                    .color(&ink)
                    .pos(plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Center,
                        plotters::style::text_anchor::VPos::Center,
                    )),
            )))
            .map_err(pe)?;
    }
    Ok(())
}

/// The heat map of `records` as SVG text and PNG bytes, or `None` for a grid of one
/// (n_c, r̄) row.
pub fn heat_pictures(records: &[PointRecord]) -> Result<Option<(String, Vec<u8>)>, ArtifactError> {
    if axes(records).0.len() < 2 {
        return Ok(None);
    }
    let svg = render_svg(crate::study::HEAT_SVG, HEAT_SIZE, |root| {
        draw(root, records)
    })?;
    let png = render_png(crate::study::HEAT_PNG, HEAT_SIZE, |root| {
        draw(root, records)
    })?;
    Ok(Some((svg, png)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::store::sample_record as record;

    /// One row: no heat map. Two rows × two α with one point unsolved: every cell drawn,
    /// labelled with its λ_bif to three decimals (or a dash), and a PNG.
    #[test]
    fn draws_one_labelled_cell_per_point_of_a_grid() {
        let one = [record(10, 0.1, Some(1.07)), record(10, 0.2, Some(1.08))];
        assert!(heat_pictures(&one).unwrap().is_none());
        let grid = [
            record(8, 0.1, Some(1.0751)),
            record(8, 0.2, None),
            record(10, 0.1, Some(1.0704)),
            record(10, 0.2, Some(1.0772)),
        ];
        let (svg, png) = heat_pictures(&grid).unwrap().expect("a heat map");
        for label in [
            "1.075",
            "1.070",
            "1.077",
            "—",
            "n_c = 8, r̄ = 0.4",
            "n_c = 10, r̄ = 0.4",
        ] {
            assert!(svg.contains(label), "{label} missing");
        }
        assert!(svg.matches("<rect").count() >= 4);
        assert_eq!(&png[..4], b"\x89PNG");
    }
}
