//! The top layer's cut outline as one closed contour of corners joined by straight lines
//! and counter-clockwise circular arcs: the geometry both `cuts.svg` and `cuts.dxf` draw.

use std::f64::consts::TAU;

use super::cuts_svg::CutPattern;

/// One corner of a closed contour about the disc centre, and the segment to the next one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    /// Distance from the disc centre (mm).
    pub radius_mm: f64,
    /// Polar angle, counter-clockwise from +x seen from +z (rad).
    pub angle_rad: f64,
    /// Sweep (rad, > 0: counter-clockwise) of the arc about the centre to the next corner;
    /// 0 for a straight segment.
    pub arc_to_next_rad: f64,
}

/// Contour of the top layer, counter-clockwise: per gap the outer arc of the petal before
/// it, the gap's edge in from R to r̄R, its inner arc at r̄R and its edge back out to R (the
/// last one closes the contour). Empty when the top layer is uncut (a circle of radius R).
pub fn top_layer_outline(p: &CutPattern) -> Vec<Corner> {
    let (n, big, small) = (p.n_c, p.radius_mm, p.inner_ratio * p.radius_mm);
    if n == 0 {
        return Vec::new();
    }
    let pitch = TAU / n as f64;
    let half = 0.5 * p.gap_rad;
    let centre = |i: usize| p.phase_rad + pitch * i as f64;
    let corner = |radius_mm, angle_rad, arc_to_next_rad| Corner {
        radius_mm,
        angle_rad,
        arc_to_next_rad,
    };
    (1..=n)
        .flat_map(|i| {
            let (start, end) = (centre(i) - half, centre(i) + half);
            [
                corner(big, centre(i - 1) + half, pitch - p.gap_rad),
                corner(big, start, 0.0),
                corner(small, start, p.gap_rad),
                corner(small, end, 0.0),
            ]
        })
        .collect()
}
