//! Graded point spacing along straight cut lines that run into narrow features.
//!
//! A radial gap side at radius r is only `κ·r` away from the neighbouring side (across the
//! gap or the petal), so near a small inner radius it needs segments shorter than the target
//! edge; otherwise the triangles squeezed between two long constraint edges (which
//! refinement does not split) would be skinny.

/// Radii `r0 = ρ_0 < ρ_1 < … < ρ_m = r1` (mm) with spacing close to `min(h, slope·r)`:
/// geometric near `r0` while `slope·r < h`, uniform at `h` beyond. `m ≥ 1`.
///
/// `r0 > 0`, `r1 > r0`, `h > 0` and `slope > 0` are required (checked by the callers).
pub(crate) fn graded_radii(r0: f64, r1: f64, h: f64, slope: f64) -> Vec<f64> {
    let r_star = h / slope; // where slope·r reaches h
                            // "Number of segments" coordinate N(r) = ∫ dr / min(h, slope·r) and its inverse.
    let count = |r: f64| {
        if r <= r_star {
            (r / r0).ln() / slope
        } else {
            (r_star / r0).ln().max(0.0) / slope + (r - r_star.max(r0)) / h
        }
    };
    let n_star = count(r_star.max(r0));
    let inverse = |n: f64| {
        if n <= n_star && r0 < r_star {
            r0 * (slope * n).exp()
        } else {
            r_star.max(r0) + (n - n_star) * h
        }
    };
    let total = count(r1);
    let m = (total.round() as usize).max(1);
    let mut out: Vec<f64> = (0..m)
        .map(|k| inverse(total * k as f64 / m as f64))
        .collect();
    out[0] = r0;
    out.push(r1);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_when_slope_is_large() {
        let r = graded_radii(6.0, 20.0, 2.0, 10.0);
        assert_eq!(r.len(), 8);
        for w in r.windows(2) {
            assert!((w[1] - w[0] - 2.0).abs() < 1e-12);
        }
    }

    #[test]
    fn geometric_near_small_radius() {
        let (r0, r1, h, slope) = (0.2, 20.0, 1.0, 0.25);
        let r = graded_radii(r0, r1, h, slope);
        assert_eq!(r[0], r0);
        assert_eq!(*r.last().unwrap(), r1);
        for w in r.windows(2) {
            let step = w[1] - w[0];
            assert!(step > 0.0);
            // Spacing within ~35% of the local target min(h, slope·r).
            let target = h.min(slope * w[0]);
            assert!(
                step < 1.35 * h.min(slope * w[1]) && step > 0.65 * target,
                "{w:?}"
            );
        }
    }
}
