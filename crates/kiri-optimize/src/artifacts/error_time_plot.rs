//! The speed-vs-error picture (`speed_vs_error.png`): an error measure against a time on
//! log-log axes, one line per series (a case and its model options, over mesh sizes), each
//! point labelled with its mesh edge.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::ArtifactError;
use super::plots::SERIES;
use super::raster::{pe, render_png};

/// Pixel size of the speed-vs-error picture.
pub const ERROR_TIME_SIZE: (u32, u32) = (1200, 800);

const FONT: &str = "sans-serif";

/// One line of the picture.
#[derive(Clone, Debug)]
pub struct ErrorSeries {
    /// Legend text.
    pub label: String,
    /// Points `(time, error, point label)`, in the units of the axis captions; points that
    /// are not positive and finite in both coordinates are left out (a log axis cannot show
    /// them).
    pub points: Vec<(f64, f64, String)>,
    /// Draw the line dashed (a series whose figures are marked as not to be trusted).
    pub dashed: bool,
}

/// Axis captions and title of the picture.
#[derive(Clone, Debug)]
pub struct ErrorTimeAxes {
    /// Title above the chart.
    pub title: String,
    /// Caption of the horizontal (time) axis.
    pub x: String,
    /// Caption of the vertical (error) axis.
    pub y: String,
}

fn shown(p: &(f64, f64, String)) -> bool {
    p.0.is_finite() && p.0 > 0.0 && p.1.is_finite() && p.1 > 0.0
}

/// Decade range `[10^floor(log lo), 10^ceil(log hi)]` around the positive values `v`.
fn decades(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.1, 10.0);
    }
    let lo = 10f64.powf(lo.log10().floor());
    let hi = 10f64.powf(hi.log10().ceil());
    if hi <= lo {
        (lo, lo * 10.0)
    } else {
        (lo, hi)
    }
}

/// A log-axis tick: plain decimals from 0.001 to 10⁵, else `1e-4` style.
fn log_tick(v: f64) -> String {
    if (1e-3..1e5).contains(&v) {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.0e}")
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    axes: &ErrorTimeAxes,
    series: &[ErrorSeries],
) -> Result<(), String> {
    let all = || {
        series
            .iter()
            .flat_map(|s| s.points.iter().filter(|p| shown(p)))
    };
    let (x0, x1) = decades(all().map(|p| p.0));
    let (y0, y1) = decades(all().map(|p| p.1));
    let mut chart = ChartBuilder::on(root)
        .caption(&axes.title, (FONT, 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(pe)?;
    chart
        .configure_mesh()
        .x_desc(&axes.x)
        .y_desc(&axes.y)
        .x_label_formatter(&|x| log_tick(*x))
        .y_label_formatter(&|y| log_tick(*y))
        .label_style((FONT, 14))
        .draw()
        .map_err(pe)?;
    for (i, s) in series.iter().enumerate() {
        let colour = SERIES[i % SERIES.len()];
        let pts: Vec<&(f64, f64, String)> = s.points.iter().filter(|p| shown(p)).collect();
        let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(
                    xy.clone(),
                    6,
                    4,
                    colour.stroke_width(2),
                ))
                .map_err(pe)?;
        } else {
            chart
                .draw_series(LineSeries::new(xy.clone(), colour.stroke_width(2)))
                .map_err(pe)?;
        }
        chart
            .draw_series(xy.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(pe)?
            .label(s.label.clone())
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        chart
            .draw_series(
                pts.iter()
                    .map(|p| Text::new(p.2.clone(), (p.0 * 1.06, p.1 * 1.06), (FONT, 11))),
            )
            .map_err(pe)?;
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

/// The picture of `series` as PNG bytes; `picture` names the file in errors.
pub fn error_time_png(
    picture: &str,
    axes: &ErrorTimeAxes,
    series: &[ErrorSeries],
) -> Result<Vec<u8>, ArtifactError> {
    render_png(picture, ERROR_TIME_SIZE, |root| draw(root, axes, series))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_a_png_and_skips_points_a_log_axis_cannot_show() {
        let series = vec![
            ErrorSeries {
                label: "a".into(),
                points: vec![
                    (0.1, 1e-2, "2".into()),
                    (1.0, 1e-3, "1".into()),
                    (10.0, 0.0, "ref".into()),
                ],
                dashed: false,
            },
            ErrorSeries {
                label: "b".into(),
                points: vec![(0.5, f64::NAN, "x".into()), (2.0, 3e-3, "y".into())],
                dashed: true,
            },
        ];
        let axes = ErrorTimeAxes {
            title: "t".into(),
            x: "CPU s".into(),
            y: "error".into(),
        };
        let png = error_time_png("test.png", &axes, &series).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert_eq!(decades([0.2, 30.0].into_iter()), (0.1, 100.0));
        assert_eq!(decades(std::iter::empty()), (0.1, 10.0));
        assert_eq!(log_tick(0.01), "0.01");
        assert_eq!(log_tick(200.0), "200");
        assert_eq!(log_tick(1e-4), "1e-4");
    }
}
