//! Fourier coefficients of a periodic signal sampled at irregular angles.

use std::f64::consts::{PI, TAU};

use serde::{Deserialize, Serialize};

use super::error::AnalysisError;

/// Fourier coefficients (mm) of a rim signal `d(θ)` (mm) over the polar angle θ (rad):
/// `d(θ) ≈ cos[0] + Σ_{k=1..=kmax} (cos[k]·cos kθ + sin[k]·sin kθ)`.
///
/// All three vectors have length `kmax + 1` and are indexed by the wavenumber k.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RimFourier {
    /// Cosine coefficients (mm): `cos[0]` is the mean `(1/2π)∫d dθ`, `cos[k] = (1/π)∫d cos kθ dθ`.
    pub cos: Vec<f64>,
    /// Sine coefficients (mm): `sin[k] = (1/π)∫d sin kθ dθ`; `sin[0]` is always 0.
    pub sin: Vec<f64>,
    /// Mode amplitudes (mm): `hypot(cos[k], sin[k])`, and `|cos[0]|` for k = 0.
    pub amplitude: Vec<f64>,
}

impl RimFourier {
    /// Coefficients for k = 0..=`kmax` of the samples `values[i]` (mm) taken at angles
    /// `theta[i]` (rad, any range; reduced modulo 2π). The samples need not be equally
    /// spaced or ordered: the integrals use the periodic trapezoid rule over the sorted
    /// angles, i.e. each sample gets weight `(Δθ_before + Δθ_after)/2`.
    ///
    /// Errors: fewer than 3 samples, mismatched lengths, or non-finite input.
    pub fn from_samples(theta: &[f64], values: &[f64], kmax: usize) -> Result<Self, AnalysisError> {
        if theta.len() != values.len() {
            return Err(AnalysisError::LengthMismatch {
                what: "Fourier sample angles vs values",
                left: theta.len(),
                right: values.len(),
            });
        }
        if theta.len() < 3 {
            return Err(AnalysisError::TooFewPoints {
                needed: 3,
                got: theta.len(),
            });
        }
        if theta.iter().chain(values).any(|x| !x.is_finite()) {
            return Err(AnalysisError::NonFinite {
                what: "Fourier sample angles or values",
            });
        }

        let mut samples: Vec<(f64, f64)> = theta
            .iter()
            .zip(values)
            .map(|(&t, &v)| (t.rem_euclid(TAU), v))
            .collect();
        samples.sort_by(|a, b| a.0.total_cmp(&b.0));
        let weights = periodic_trapezoid_weights(&samples);

        let mut cos = vec![0.0; kmax + 1];
        let mut sin = vec![0.0; kmax + 1];
        for (&(t, v), &w) in samples.iter().zip(&weights) {
            let wv = w * v;
            cos[0] += wv;
            for k in 1..=kmax {
                let (s, c) = (k as f64 * t).sin_cos();
                cos[k] += wv * c;
                sin[k] += wv * s;
            }
        }
        cos[0] /= TAU;
        for k in 1..=kmax {
            cos[k] /= PI;
            sin[k] /= PI;
        }
        let amplitude = cos.iter().zip(&sin).map(|(c, s)| c.hypot(*s)).collect();
        Ok(RimFourier {
            cos,
            sin,
            amplitude,
        })
    }

    /// Highest wavenumber k represented (dimensionless).
    pub fn kmax(&self) -> usize {
        self.cos.len().saturating_sub(1)
    }

    /// The truncated series evaluated at angle `theta` (rad), in mm.
    pub fn evaluate(&self, theta: f64) -> f64 {
        (1..=self.kmax()).fold(self.cos.first().copied().unwrap_or(0.0), |acc, k| {
            let (s, c) = (k as f64 * theta).sin_cos();
            acc + self.cos[k] * c + self.sin[k] * s
        })
    }

    /// Phase φ_k (rad) of mode k, with `cos[k] cos kθ + sin[k] sin kθ = amplitude[k]·cos(kθ − φ_k)`.
    pub fn phase(&self, k: usize) -> f64 {
        self.sin[k].atan2(self.cos[k])
    }
}

/// Periodic trapezoid weights (rad) for samples sorted by angle in [0, 2π); they sum to 2π.
fn periodic_trapezoid_weights(sorted: &[(f64, f64)]) -> Vec<f64> {
    let n = sorted.len();
    let gap = |i: usize| {
        // Angular gap from sample i to the next one, wrapping around at 2π.
        if i + 1 < n {
            sorted[i + 1].0 - sorted[i].0
        } else {
            sorted[0].0 + TAU - sorted[n - 1].0
        }
    };
    (0..n)
        .map(|i| 0.5 * (gap((i + n - 1) % n) + gap(i)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// Irregular angles: uniform grid jittered by up to ±40% of the spacing.
    fn irregular_angles(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let jitter = 0.4 * (i as f64 * 12.9898).sin();
                (i as f64 + jitter) * TAU / n as f64 - PI
            })
            .collect()
    }

    #[test]
    fn weights_sum_to_two_pi() {
        let mut s: Vec<(f64, f64)> = irregular_angles(17)
            .into_iter()
            .map(|t| (t.rem_euclid(TAU), 0.0))
            .collect();
        s.sort_by(|a, b| a.0.total_cmp(&b.0));
        let w = periodic_trapezoid_weights(&s);
        assert_abs_diff_eq!(w.iter().sum::<f64>(), TAU, epsilon = 1e-13);
        assert!(w.iter().all(|&x| x > 0.0));
    }

    #[test]
    fn uniform_grid_is_exact_for_band_limited_signal() {
        let n = 32;
        let theta: Vec<f64> = (0..n).map(|i| i as f64 * TAU / n as f64).collect();
        let d: Vec<f64> = theta
            .iter()
            .map(|&t| 0.3 + 1.5 * (2.0 * t).cos() - 0.7 * (5.0 * t).sin())
            .collect();
        let f = RimFourier::from_samples(&theta, &d, 8).unwrap();
        assert_abs_diff_eq!(f.cos[0], 0.3, epsilon = 1e-14);
        assert_abs_diff_eq!(f.cos[2], 1.5, epsilon = 1e-14);
        assert_abs_diff_eq!(f.sin[5], -0.7, epsilon = 1e-14);
        assert_abs_diff_eq!(f.amplitude[0], 0.3, epsilon = 1e-14);
        assert_abs_diff_eq!(f.amplitude[3], 0.0, epsilon = 1e-14);
        assert_abs_diff_eq!(f.evaluate(0.9), d_at(0.9), epsilon = 1e-13);
        fn d_at(t: f64) -> f64 {
            0.3 + 1.5 * (2.0 * t).cos() - 0.7 * (5.0 * t).sin()
        }
    }

    #[test]
    fn order_and_angle_range_do_not_matter() {
        let theta = irregular_angles(50);
        let d: Vec<f64> = theta.iter().map(|&t| (3.0 * t + 0.4).cos()).collect();
        let a = RimFourier::from_samples(&theta, &d, 6).unwrap();
        let (mut t2, mut d2): (Vec<f64>, Vec<f64>) = (theta.clone(), d.clone());
        t2.reverse();
        d2.reverse();
        t2.iter_mut()
            .enumerate()
            .for_each(|(i, t)| *t += TAU * (i % 3) as f64);
        let b = RimFourier::from_samples(&t2, &d2, 6).unwrap();
        for k in 0..=6 {
            assert_abs_diff_eq!(a.cos[k], b.cos[k], epsilon = 1e-12);
            assert_abs_diff_eq!(a.sin[k], b.sin[k], epsilon = 1e-12);
        }
        assert_abs_diff_eq!(a.phase(3), -0.4, epsilon = 1e-2);
    }

    #[test]
    fn rejects_bad_input() {
        assert!(matches!(
            RimFourier::from_samples(&[0.0, 1.0], &[0.0, 1.0], 4),
            Err(AnalysisError::TooFewPoints { .. })
        ));
        assert!(matches!(
            RimFourier::from_samples(&[0.0, 1.0, 2.0], &[0.0, 1.0], 4),
            Err(AnalysisError::LengthMismatch { .. })
        ));
        assert!(matches!(
            RimFourier::from_samples(&[0.0, 1.0, 2.0], &[0.0, f64::INFINITY, 1.0], 4),
            Err(AnalysisError::NonFinite { .. })
        ));
    }
}
