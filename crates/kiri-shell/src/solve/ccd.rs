//! Continuous collision detection: additive CCD (Li, Kaufman and Jiang 2021, "Codimensional
//! Incremental Potential Contact", Algorithm 1). For a pair moving linearly from `x` along
//! `p` over `t ∈ [0, t_max]` it returns a step `t` at which the pair's clearance
//! `d − ξ` is still at least `s` times its initial value, and no crossing happened before.
//!
//! Why it is conservative: with the pair's mean motion removed (distances do not see it),
//! the distance between its two primitives changes at most at the rate
//! `l_p = max_{i ∈ A} |p_i| + max_{j ∈ B} |p_j|` (each primitive's points move at most
//! that fast and a primitive's closest point is a convex combination of them). Advancing by
//! `0.9 · clearance / l_p` (the first step `(1 − s) · clearance / l_p`) therefore never
//! crosses; the march stops once the clearance falls below `s` times the initial one,
//! returning the last time at which it was above.

use nalgebra::Vector3;

use crate::energy::contact_barrier::{points_distance, ContactPair, PairKind};

/// The clearance fraction `s` the step keeps: every accepted step leaves a pair at least
/// this fraction of its clearance at the step's start (the value of the paper).
pub const CCD_RESCALE: f64 = 0.1;

/// Most march steps per pair before the current (safe) time is returned.
pub const CCD_MAX_STEPS: usize = 1000;

/// The additive-CCD step for the pair `kind` with points `x`, motions `p` (mm per unit
/// step), offset `offset` (mm), over `[0, t_max]`: `t_max` when no collision is possible
/// within it, else a safe `t < t_max`; 0 when the pair starts at or below zero clearance.
pub fn additive_ccd(
    kind: PairKind,
    x: &[Vector3<f64>; 4],
    p: &[Vector3<f64>; 4],
    offset: f64,
    t_max: f64,
) -> f64 {
    let mean = (p[0] + p[1] + p[2] + p[3]) / 4.0;
    let q = p.map(|v| v - mean);
    let l_p = motion_bound(kind, &q);
    let gap = |t: f64| {
        let y: [Vector3<f64>; 4] = std::array::from_fn(|i| x[i] + t * q[i]);
        points_distance(kind, &y) - offset
    };
    let g0 = gap(0.0);
    if !(g0 > 0.0) {
        return 0.0;
    }
    if !(l_p > 0.0) {
        return t_max;
    }
    let target = CCD_RESCALE * g0;
    let mut t = 0.0;
    let mut tl = (1.0 - CCD_RESCALE) * g0 / l_p;
    for _ in 0..CCD_MAX_STEPS {
        let g = gap(t + tl);
        if t > 0.0 && g < target {
            return t;
        }
        t += tl;
        if t >= t_max {
            return t_max;
        }
        tl = 0.9 * g / l_p;
    }
    t
}

/// The bound `l_p` on how fast the distance of a pair of `kind` changes under motions `p`
/// (mm per unit step): each primitive's largest point motion, summed. Pass motions with
/// the pair's mean removed for the tighter bound.
pub fn motion_bound(kind: PairKind, p: &[Vector3<f64>; 4]) -> f64 {
    let n = p.map(|v| v.norm());
    match kind {
        PairKind::PointTriangle => n[0] + n[1].max(n[2]).max(n[3]),
        PairKind::EdgeEdge => n[0].max(n[1]) + n[2].max(n[3]),
    }
}

/// The largest step `t ∈ (0, 1]` along `step` (full DOF vector, positions first) from `x`
/// that [`additive_ccd`] certifies for every pair of `pairs` (the pairs whose boxes the
/// motion sweeps near each other). 0 when a pair starts at or below zero clearance.
pub fn max_step(pairs: &[ContactPair], x: &[f64], step: &[f64]) -> f64 {
    use rayon::prelude::*;
    let point = |v: &[f64], i: usize| Vector3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    pairs
        .par_iter()
        .map(|pair| {
            let xs = pair.vertices.map(|v| point(x, v));
            let ps = pair.vertices.map(|v| point(step, v));
            additive_ccd(pair.kind, &xs, &ps, pair.offset, 1.0)
        })
        .reduce(|| 1.0, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(a: [f64; 3]) -> Vector3<f64> {
        Vector3::new(a[0], a[1], a[2])
    }

    /// A point falling through the middle of a triangle within one step: crossing at
    /// t = 0.5 (at offset 0) or 0.4 (offset 0.1); the step is cut before that, leaves at
    /// least `s` of the clearance, and is not needlessly short (beyond 80% of the way).
    #[test]
    fn point_crossing_a_triangle_is_stopped_before_the_crossing() {
        let tri = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]].map(v);
        let x = [v([0.5, 0.5, 0.5]), tri[0], tri[1], tri[2]];
        let p = [
            v([0.0, 0.0, -1.0]),
            Vector3::zeros(),
            Vector3::zeros(),
            Vector3::zeros(),
        ];
        for (offset, t_hit) in [(0.0, 0.5), (0.1, 0.4)] {
            let t = additive_ccd(PairKind::PointTriangle, &x, &p, offset, 1.0);
            assert!(t < t_hit, "offset {offset}: t = {t} ≥ crossing {t_hit}");
            assert!(t > 0.8 * t_hit, "offset {offset}: t = {t} too conservative");
            let y: [Vector3<f64>; 4] = std::array::from_fn(|i| x[i] + t * p[i]);
            let c = points_distance(PairKind::PointTriangle, &y) - offset;
            assert!(
                c >= CCD_RESCALE * (0.5 - offset) * (1.0 - 1e-12),
                "clearance {c}"
            );
        }
        // The triangle moving up onto the point (only relative motion matters), and a
        // point that would come back out the other side still stops at the first crossing.
        let p_up = [
            Vector3::zeros(),
            v([0.0, 0.0, 1.0]),
            v([0.0, 0.0, 1.0]),
            v([0.0, 0.0, 1.0]),
        ];
        let t = additive_ccd(PairKind::PointTriangle, &x, &p_up, 0.0, 1.0);
        assert!(t < 0.5 && t > 0.4, "{t}");
        let p_far = [
            v([0.0, 0.0, -4.0]),
            Vector3::zeros(),
            Vector3::zeros(),
            Vector3::zeros(),
        ];
        let t = additive_ccd(PairKind::PointTriangle, &x, &p_far, 0.0, 1.0);
        assert!(t < 0.125 && t > 0.1, "{t}");
    }

    /// Two edges crossing each other (one sweeping down through the other at t = 0.6) are
    /// cut before the crossing; a rotation that brings them into contact mid-step too.
    #[test]
    fn edge_crossing_an_edge_is_stopped_before_the_crossing() {
        let x = [
            v([-1.0, 0.0, 0.6]),
            v([1.0, 0.0, 0.6]),
            v([0.0, -1.0, 0.0]),
            v([0.0, 1.0, 0.0]),
        ];
        let down = v([0.0, 0.0, -1.0]);
        let p = [down, down, Vector3::zeros(), Vector3::zeros()];
        let t = additive_ccd(PairKind::EdgeEdge, &x, &p, 0.0, 1.0);
        assert!(t < 0.6 && t > 0.5, "{t}");
        // Edge a tilted through edge b: its end a1 sinks by 2.4 per unit step, so its
        // midpoint (above b) reaches b at t = 0.5.
        let p_tilt = [
            Vector3::zeros(),
            v([0.0, 0.0, -2.4]),
            Vector3::zeros(),
            Vector3::zeros(),
        ];
        let t = additive_ccd(PairKind::EdgeEdge, &x, &p_tilt, 0.0, 1.0);
        assert!(t < 0.5 && t > 0.35, "{t}");
        // With an offset 0.2 the down-sweep stops before clearance 0 at t = 0.4.
        let t = additive_ccd(PairKind::EdgeEdge, &x, &p, 0.2, 1.0);
        assert!(t < 0.4 && t > 0.3, "{t}");
    }

    /// Motions that never bring the pair closer than its start are not cut: a point
    /// sliding parallel to a triangle, a point moving away, edges translating together, and
    /// parallel edges sliding along each other.
    #[test]
    fn clean_motions_are_not_cut() {
        let tri = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]].map(v);
        let x = [v([0.5, 0.5, 0.5]), tri[0], tri[1], tri[2]];
        let z = Vector3::zeros();
        for p0 in [v([0.5, 0.5, 0.0]), v([0.0, 0.0, 3.0])] {
            let p = [p0, z, z, z];
            assert_eq!(additive_ccd(PairKind::PointTriangle, &x, &p, 0.0, 1.0), 1.0);
        }
        let s = v([3.0, -2.0, 5.0]);
        let p = [s, s, s, s];
        assert_eq!(additive_ccd(PairKind::PointTriangle, &x, &p, 0.2, 1.0), 1.0);
        let e = [
            v([0.0, 0.0, 0.0]),
            v([1.0, 0.0, 0.0]),
            v([0.0, 0.0, 0.5]),
            v([1.0, 0.0, 0.5]),
        ];
        let p = [z, z, v([0.3, 0.0, 0.0]), v([0.3, 0.0, 0.0])];
        assert_eq!(additive_ccd(PairKind::EdgeEdge, &e, &p, 0.1, 1.0), 1.0);
        // A pair already at zero clearance gets no step.
        assert_eq!(additive_ccd(PairKind::EdgeEdge, &e, &p, 0.5, 1.0), 0.0);
    }
}
