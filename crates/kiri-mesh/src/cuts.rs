//! Wedge-shaped gaps cut in the top layer of a disc, and their validation.

use std::f64::consts::TAU;

use crate::error::MeshError;

/// Wedge gaps cut in the top layer of a disc of radius R.
///
/// Gap `i` (for `i` in `0..count`) is centred at angle `θ_i = phase_rad + 2π i / count`,
/// spans `|θ − θ_i| ≤ gap_rad / 2` and `inner_ratio·R ≤ r ≤ R`. `count == 0` means no gaps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WedgeCuts {
    /// Number of gaps (evenly spaced in angle).
    pub count: usize,
    /// Angular width of each gap (rad).
    pub gap_rad: f64,
    /// Inner radius of the gaps as a fraction r̄ of the disc radius (dimensionless, in (0, 1)).
    pub inner_ratio: f64,
    /// Angle of the centre of gap 0 (rad, counter-clockwise from +x).
    pub phase_rad: f64,
}

impl WedgeCuts {
    /// Centre angle `θ_i` of gap `i` (rad).
    pub fn gap_center(&self, i: usize) -> f64 {
        self.phase_rad + TAU * i as f64 / self.count.max(1) as f64
    }

    /// Fraction α of the disc area removed from the top layer:
    /// `α = count·gap_rad·(1 − r̄²)/(2π)` (dimensionless).
    pub fn cut_fraction(&self) -> f64 {
        self.count as f64 * self.gap_rad * (1.0 - self.inner_ratio * self.inner_ratio) / TAU
    }

    /// Checks the cuts on a disc of radius `radius_mm` meshed at edge length `edge_mm` (mm).
    ///
    /// Rejects non-finite values, `gap_rad ≤ 0`, `inner_ratio` outside (0, 1), overlapping
    /// gaps (`count·gap_rad ≥ 2π`), and gaps, petals (the top layer between two gaps) or gap
    /// depths `(1 − r̄)R` narrower than half an edge at the rim.
    pub fn validate(&self, radius_mm: f64, edge_mm: f64) -> Result<(), MeshError> {
        if self.count == 0 {
            return Ok(());
        }
        let n = self.count as f64;
        if !self.phase_rad.is_finite() {
            return Err(MeshError::InvalidCuts(format!(
                "phase_rad = {} is not finite",
                self.phase_rad
            )));
        }
        if !(self.gap_rad.is_finite() && self.gap_rad > 0.0) {
            return Err(MeshError::InvalidCuts(format!(
                "gap_rad = {} must be finite and > 0",
                self.gap_rad
            )));
        }
        if !(self.inner_ratio.is_finite() && self.inner_ratio > 0.0 && self.inner_ratio < 1.0) {
            return Err(MeshError::InvalidCuts(format!(
                "inner_ratio = {} must lie strictly between 0 and 1",
                self.inner_ratio
            )));
        }
        if n * self.gap_rad >= TAU {
            return Err(MeshError::InvalidCuts(format!(
                "gaps overlap: count·gap_rad = {}·{} = {} rad ≥ 2π",
                self.count,
                self.gap_rad,
                n * self.gap_rad
            )));
        }
        let half = 0.5 * edge_mm;
        let gap_width = self.gap_rad * radius_mm;
        if gap_width < half {
            return Err(MeshError::FeatureTooSmall {
                edge_mm,
                what: format!(
                    "each gap is {gap_width:.4} mm wide at the rim, under 0.5·edge = {half:.4} mm \
                     (widen the gaps or use a smaller edge length)"
                ),
            });
        }
        let petal_width = (TAU / n - self.gap_rad) * radius_mm;
        if petal_width < half {
            return Err(MeshError::FeatureTooSmall {
                edge_mm,
                what: format!(
                    "the petal between two gaps is {petal_width:.4} mm wide at the rim, under \
                     0.5·edge = {half:.4} mm (use fewer or narrower gaps, or a smaller edge length)"
                ),
            });
        }
        let depth = (1.0 - self.inner_ratio) * radius_mm;
        if depth < half {
            return Err(MeshError::FeatureTooSmall {
                edge_mm,
                what: format!(
                    "the gaps are only {depth:.4} mm deep ((1 − inner_ratio)·R), under \
                     0.5·edge = {half:.4} mm (lower inner_ratio or use a smaller edge length)"
                ),
            });
        }
        Ok(())
    }
}
