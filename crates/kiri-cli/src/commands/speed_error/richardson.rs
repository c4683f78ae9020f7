//! Richardson extrapolation of a quantity computed on three meshes: `q(h) = q∞ + C hᵖ`
//! through the three points, so that the finest mesh's own error can be estimated.

/// The fit through three meshes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extrapolation {
    /// Extrapolated value q∞ (units of q).
    pub limit: f64,
    /// Observed order p.
    pub order: f64,
}

/// Fits `q = q∞ + C hᵖ` through `(h, q)` for three edges `h1 > h2 > h3 > 0`. `None` when the
/// differences change sign (the meshes are not in the asymptotic range) or the order falls
/// outside `[0.5, 6]`.
pub fn extrapolate(points: [(f64, f64); 3]) -> Option<Extrapolation> {
    let [(h1, q1), (h2, q2), (h3, q3)] = points;
    let ordered = h1 > h2 && h2 > h3 && h3 > 0.0;
    if !ordered || [q1, q2, q3].iter().any(|q| !q.is_finite()) {
        return None;
    }
    let (d12, d23) = (q1 - q2, q2 - q3);
    if d23 == 0.0 || d12 * d23 <= 0.0 {
        return None;
    }
    let ratio = d12 / d23;
    // (h1ᵖ − h2ᵖ)/(h2ᵖ − h3ᵖ) grows monotonically with p: bisect.
    let f = |p: f64| (h1.powf(p) - h2.powf(p)) / (h2.powf(p) - h3.powf(p)) - ratio;
    let (mut lo, mut hi) = (0.5, 6.0);
    if f(lo) > 0.0 || f(hi) < 0.0 {
        return None;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let p = 0.5 * (lo + hi);
    let c = d23 / (h2.powf(p) - h3.powf(p));
    Some(Extrapolation {
        limit: q3 - c * h3.powf(p),
        order: p,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_power_law() {
        let q = |h: f64| 3.25 - 0.04 * h.powf(1.8);
        let e = extrapolate([(1.0, q(1.0)), (0.7, q(0.7)), (0.5, q(0.5))]).unwrap();
        assert!((e.order - 1.8).abs() < 1e-9, "{e:?}");
        assert!((e.limit - 3.25).abs() < 1e-12, "{e:?}");
    }

    #[test]
    fn refuses_oscillating_or_disordered_data() {
        assert!(extrapolate([(1.0, 1.0), (0.7, 1.1), (0.5, 1.05)]).is_none());
        assert!(extrapolate([(0.5, 1.0), (0.7, 1.1), (1.0, 1.15)]).is_none());
        assert!(extrapolate([(1.0, 1.0), (0.7, 1.0), (0.5, 1.0)]).is_none());
    }
}
