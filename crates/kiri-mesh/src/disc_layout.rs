//! Planar straight-line graph of a disc: rim, gap sides and inner arcs, all pre-split.
//!
//! Rim and inner-arc vertices are placed exactly on their circles (`r·(cos θ, sin θ)`); the
//! radial gap sides are graded (see [`crate::grading`]) and the inner arcs use segments no
//! longer than the narrowest channel at the inner radius, so refinement (which never splits
//! these segments) produces no slivers next to them.

use std::f64::consts::{PI, TAU};

use crate::cuts::WedgeCuts;
use crate::grading::graded_radii;
use crate::refine::{num_segments, Pslg};

/// Input geometry for meshing a disc.
pub(crate) struct DiscLayout {
    /// Points and constraint segments; point 0 is the centre (0, 0).
    pub pslg: Pslg,
    /// Number of rim vertices.
    pub n_rim: usize,
    /// Closed polygon (mm) of every gap, in gap order (empty without cuts).
    pub gaps: Vec<Vec<[f64; 2]>>,
}

/// Point at radius `rad` (mm) and angle `t` (rad).
fn at(rad: f64, t: f64) -> [f64; 2] {
    [rad * t.cos(), rad * t.sin()]
}

/// Builds the layout of a disc of radius `r` meshed at edge `h` (mm); `cuts` must be
/// validated and have `count > 0` if given.
pub(crate) fn disc_layout(r: f64, h: f64, cuts: Option<&WedgeCuts>) -> DiscLayout {
    let mut pslg = Pslg::default();
    pslg.add_point([0.0, 0.0]);
    match cuts {
        None => {
            let m = num_segments(TAU * r, h).max(3);
            let rim: Vec<usize> = (0..m)
                .map(|k| pslg.add_point(at(r, TAU * k as f64 / m as f64)))
                .collect();
            close_chain(&mut pslg, &rim);
            DiscLayout {
                pslg,
                n_rim: m,
                gaps: Vec::new(),
            }
        }
        Some(c) => cut_layout(pslg, r, h, c),
    }
}

/// Layout with wedge gaps.
fn cut_layout(mut pslg: Pslg, r: f64, h: f64, c: &WedgeCuts) -> DiscLayout {
    let n = c.count;
    let g = c.gap_rad;
    let phase0 = c.phase_rad.rem_euclid(TAU);
    let pitch = TAU / n as f64;
    let side_angles = |i: usize| {
        let centre = phase0 + pitch * i as f64;
        (centre - 0.5 * g, centre + 0.5 * g)
    };

    // Rim, counter-clockwise from the start side of gap 0: gap arc, then petal arc.
    let m_gap = num_segments(g * r, h);
    let m_petal = num_segments((pitch - g) * r, h);
    let mut rim = Vec::new();
    let mut rim_gap_ranges = Vec::with_capacity(n);
    for i in 0..n {
        let (a, b) = side_angles(i);
        let a_next = side_angles(i + 1).0;
        let start = rim.len();
        for k in 0..m_gap {
            rim.push(pslg.add_point(at(r, a + g * k as f64 / m_gap as f64)));
        }
        let end = rim.len();
        for k in 0..m_petal {
            let t = b + (a_next - b) * k as f64 / m_petal as f64;
            rim.push(pslg.add_point(at(r, t)));
        }
        rim_gap_ranges.push((start, end));
    }
    close_chain(&mut pslg, &rim);

    let rho_r = c.inner_ratio * r;
    // Narrowest angle between two neighbouring sides (across a gap or a petal); the side
    // chains are graded so their segments stay under the local channel width slope·r.
    let narrowest = g.min(pitch - g).min(PI);
    let slope = 2.0 * (0.5 * narrowest).sin();
    let radii = graded_radii(rho_r, r, h, slope);
    // Inner arc: segments no longer than h nor the narrowest channel at r̄R (which meets the
    // arc ends), and at most ~0.6 rad each (the fan towards the centre stays well shaped).
    let arc_step = h.min(slope * rho_r);
    let m_arc = num_segments(g * rho_r, arc_step).max((g / 0.6).ceil() as usize);

    let mut gaps = Vec::with_capacity(n);
    for (i, &(start, end)) in rim_gap_ranges.iter().enumerate() {
        let (a, b) = side_angles(i);
        // Inner arc a → b at radius r̄R (end points computed from the exact side angles).
        let mut arc = Vec::with_capacity(m_arc + 1);
        arc.push(pslg.add_point(at(rho_r, a)));
        for k in 1..m_arc {
            arc.push(pslg.add_point(at(rho_r, a + g * k as f64 / m_arc as f64)));
        }
        arc.push(pslg.add_point(at(rho_r, b)));
        pslg.add_chain(&arc);
        // Radial sides from the inner arc to the rim, on the exact rays θ = a and θ = b.
        let mut side = |t: f64, inner: usize, outer: usize| {
            let mut chain = vec![inner];
            for &rad in &radii[1..radii.len() - 1] {
                chain.push(pslg.add_point(at(rad, t)));
            }
            chain.push(outer);
            pslg.add_chain(&chain);
            chain
        };
        let side_a = side(a, arc[0], rim[start]);
        let side_b = side(b, arc[m_arc], rim[end % rim.len()]);
        // Gap polygon: inner arc a→b, side b outwards, rim b→a, side a inwards.
        let mut poly: Vec<usize> = arc;
        poly.extend(&side_b[1..]);
        poly.extend(rim[start..end].iter().rev());
        poly.extend(side_a[1..side_a.len() - 1].iter().rev());
        gaps.push(poly.iter().map(|&v| pslg.points[v]).collect());
    }
    DiscLayout {
        pslg,
        n_rim: rim.len(),
        gaps,
    }
}

/// Adds the segments of the closed polygon `chain`.
fn close_chain(pslg: &mut Pslg, chain: &[usize]) {
    pslg.add_chain(chain);
    if let (Some(&last), Some(&first)) = (chain.last(), chain.first()) {
        pslg.segments.push([last, first]);
    }
}
