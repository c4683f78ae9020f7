//! The kirigami pattern of the cut (unstretched) layer: `n_c` wedge gaps.

use serde::{Deserialize, Serialize};

/// Wedge gaps in the cut layer. Give exactly one of `gap_rad` and `alpha`; `n_c = 0` is uncut.
/// Removed area fraction: `α = n_c · dθ · (1 − r̄²) / (2π)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pattern {
    /// Number of gaps `n_c` (0 = uncut).
    pub n_c: usize,
    /// Angular width of each gap `dθ` (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gap_rad: Option<f64>,
    /// Removed area fraction α (alternative to `gap_rad`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// Inner radius of the gaps over the disc radius, r̄ ∈ (0, 1).
    #[serde(default = "default_inner_ratio")]
    pub inner_ratio: f64,
    /// Angle of the first gap's centre line (rad) [0].
    #[serde(default)]
    pub phase_rad: f64,
}

fn default_inner_ratio() -> f64 {
    0.4
}

impl Pattern {
    /// An uncut layer.
    pub fn uncut() -> Pattern {
        Pattern {
            n_c: 0,
            gap_rad: None,
            alpha: None,
            inner_ratio: default_inner_ratio(),
            phase_rad: 0.0,
        }
    }

    /// Gap angular width dθ (rad), from `gap_rad` or from `alpha`; `None` if uncut.
    pub fn gap(&self) -> Result<Option<f64>, String> {
        if self.n_c == 0 {
            return Ok(None);
        }
        if !(self.inner_ratio.is_finite() && self.inner_ratio > 0.0 && self.inner_ratio < 1.0) {
            return Err(format!(
                "pattern.inner_ratio must lie in (0, 1) (got {})",
                self.inner_ratio
            ));
        }
        let dtheta = match (self.gap_rad, self.alpha) {
            (Some(g), None) => g,
            (None, Some(a)) => {
                if !(a.is_finite() && a > 0.0 && a < 1.0) {
                    return Err(format!("pattern.alpha must lie in (0, 1) (got {a})"));
                }
                2.0 * std::f64::consts::PI * a
                    / (self.n_c as f64 * (1.0 - self.inner_ratio.powi(2)))
            }
            (Some(_), Some(_)) => return Err("pattern: give gap_rad or alpha, not both".into()),
            (None, None) => return Err("pattern: n_c > 0 needs gap_rad or alpha".into()),
        };
        if !(dtheta.is_finite() && dtheta > 0.0) {
            return Err(format!("pattern: gap width must be > 0 (got {dtheta} rad)"));
        }
        if dtheta * self.n_c as f64 >= 2.0 * std::f64::consts::PI {
            return Err(format!(
                "pattern: {} gaps of {dtheta:.4} rad overlap (n_c·dθ ≥ 2π)",
                self.n_c
            ));
        }
        Ok(Some(dtheta))
    }

    /// Removed area fraction α (0 if uncut).
    pub fn alpha(&self) -> Result<f64, String> {
        Ok(match self.gap()? {
            None => 0.0,
            Some(d) => removed_fraction(self.n_c, d, self.inner_ratio),
        })
    }
}

/// `α = n_c · dθ · (1 − r̄²) / (2π)`.
pub fn removed_fraction(n_c: usize, gap_rad: f64, inner_ratio: f64) -> f64 {
    n_c as f64 * gap_rad * (1.0 - inner_ratio * inner_ratio) / (2.0 * std::f64::consts::PI)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_alpha() {
        // The paper's pattern: n_c = 10, r̄ = 0.4, dθ = 0.1 → α = 10·0.1·0.84/(2π) = 0.13369.
        let a = removed_fraction(10, 0.1, 0.4);
        assert!((a - 0.84 / (2.0 * std::f64::consts::PI)).abs() < 1e-15);
        assert!((a - 0.134).abs() < 5e-4);
        let p = Pattern {
            n_c: 10,
            gap_rad: None,
            alpha: Some(a),
            inner_ratio: 0.4,
            phase_rad: 0.0,
        };
        assert!((p.gap().unwrap().unwrap() - 0.1).abs() < 1e-14);
    }

    #[test]
    fn overlapping_gaps_rejected() {
        let p = Pattern {
            n_c: 10,
            gap_rad: Some(0.7),
            alpha: None,
            inner_ratio: 0.4,
            phase_rad: 0.0,
        };
        assert!(p.gap().unwrap_err().contains("overlap"));
    }
}
