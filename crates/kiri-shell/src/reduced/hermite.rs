//! Cubic Hermite elements on the reference radius `[0, R]`: C¹ interpolation of a field
//! from its nodal values and slopes, so that second derivatives (curvatures) are square
//! integrable and the Kirchhoff–Love energy is conforming.

/// Gauss–Legendre nodes and weights on [0, 1], 4 points (exact to degree 7).
pub const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_9),
    (0.330_009_478_207_571_9, 0.326_072_577_431_273_1),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_1),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_9),
];

/// The four Hermite shape functions on an element of length `len` (mm) at `ξ ∈ [0, 1]`,
/// in the order (value at node a, slope at a, value at b, slope at b), with their first
/// and second derivatives in `R`: `(N, N', N'')` (1, 1/mm, 1/mm²; slope functions × mm).
pub fn shape(xi: f64, len: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    let n = [
        1.0 - 3.0 * x2 + 2.0 * x3,
        len * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        len * (x3 - x2),
    ];
    let d = [
        (-6.0 * xi + 6.0 * x2) / len,
        1.0 - 4.0 * xi + 3.0 * x2,
        (6.0 * xi - 6.0 * x2) / len,
        3.0 * x2 - 2.0 * xi,
    ];
    let dd = [
        (-6.0 + 12.0 * xi) / (len * len),
        (-4.0 + 6.0 * xi) / len,
        (6.0 - 12.0 * xi) / (len * len),
        (6.0 * xi - 2.0) / len,
    ];
    (n, d, dd)
}

/// Node radii of a meridian mesh of `n` elements on `[0, radius]` (mm), graded toward the
/// rim, where the membrane boundary layer is: `R_i = radius · (1 − (1 − i/n)^g)` with
/// `g = grading` (1: uniform).
pub fn nodes(radius: f64, n: usize, grading: f64) -> Vec<f64> {
    (0..=n)
        .map(|i| radius * (1.0 - (1.0 - i as f64 / n as f64).powf(grading)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cubic is interpolated exactly, with its first and second derivatives.
    #[test]
    fn reproduces_cubics() {
        let f = |x: f64| {
            (
                1.0 + 2.0 * x - 0.5 * x * x + 0.3 * x * x * x,
                2.0 - x + 0.9 * x * x,
                -1.0 + 1.8 * x,
            )
        };
        let (a, len) = (0.7, 1.3);
        let (fa, fb) = (f(a), f(a + len));
        let dofs = [fa.0, fa.1, fb.0, fb.1];
        for xi in [0.0, 0.2, 0.5, 0.9] {
            let (n, d, dd) = shape(xi, len);
            let v: f64 = (0..4).map(|k| n[k] * dofs[k]).sum();
            let dv: f64 = (0..4).map(|k| d[k] * dofs[k]).sum();
            let ddv: f64 = (0..4).map(|k| dd[k] * dofs[k]).sum();
            let e = f(a + xi * len);
            assert!(
                (v - e.0).abs() < 1e-13 && (dv - e.1).abs() < 1e-13 && (ddv - e.2).abs() < 1e-12
            );
        }
    }

    /// The quadrature integrates x⁷ on [0, 1] exactly; the graded nodes span [0, R].
    #[test]
    fn quadrature_and_nodes() {
        let s: f64 = GAUSS4.iter().map(|(x, w)| w * x.powi(7)).sum();
        assert!((s - 0.125).abs() < 1e-15);
        let r = nodes(20.0, 8, 1.5);
        assert!(r[0] == 0.0 && (r[8] - 20.0).abs() < 1e-12);
        assert!(r.windows(2).all(|w| w[1] > w[0]));
    }
}
