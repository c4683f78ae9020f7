//! Layer materials and the named presets (small-strain St Venant–Kirchhoff moduli).

use serde::{Deserialize, Serialize};

/// One layer as a user measures it: natural (unstretched) thickness and small-strain moduli.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerSpec {
    /// Natural (unstretched) thickness (mm).
    pub thickness_mm: f64,
    /// Young's modulus (kPa).
    pub youngs_kpa: f64,
    /// Poisson ratio (−1 < ν ≤ 0.5; plane stress).
    pub poisson: f64,
}

impl LayerSpec {
    /// Checks the values are finite and physical; `what` names the layer in the message.
    pub fn validate(&self, what: &str) -> Result<(), String> {
        if !(self.thickness_mm.is_finite() && self.thickness_mm > 0.0) {
            return Err(format!(
                "{what}: thickness_mm must be > 0 (got {})",
                self.thickness_mm
            ));
        }
        if !(self.youngs_kpa.is_finite() && self.youngs_kpa > 0.0) {
            return Err(format!(
                "{what}: youngs_kpa must be > 0 (got {})",
                self.youngs_kpa
            ));
        }
        // Plane stress: ν = 0.5 (incompressible) is admissible; the moduli stay finite.
        if !(self.poisson.is_finite() && self.poisson > -1.0 && self.poisson <= 0.5) {
            return Err(format!(
                "{what}: poisson must lie in (-1, 0.5] (got {})",
                self.poisson
            ));
        }
        Ok(())
    }
}

/// Small-strain moduli of a compressible Mooney–Rivlin solid: `G = 2(C1 + C2)`,
/// `K = 2/D1` with `D1` in MPa⁻¹ (the Abaqus unit), `ν = (3K − 2G)/(6K + 2G)`,
/// `E = 2G(1 + ν)`. Returns `(E in kPa, ν)`.
pub fn mooney_rivlin_small_strain(c1_kpa: f64, c2_kpa: f64, d1_per_mpa: f64) -> (f64, f64) {
    let g = 2.0 * (c1_kpa + c2_kpa);
    let k = 2.0 / d1_per_mpa * 1000.0;
    let nu = (3.0 * k - 2.0 * g) / (6.0 * k + 2.0 * g);
    (2.0 * g * (1.0 + nu), nu)
}

/// The paper's VHB bilayer (Zavodnik et al.; docs/model.md): bottom VHB 4910, 1.0 mm, Mooney–Rivlin
/// C1 = 4.84 kPa, C2 = 14.536 kPa, D1 = 0.96 MPa⁻¹ (E ≈ 115.5 kPa, ν ≈ 0.491); top VHB 4950,
/// 1.1 mm, C1 = 4.00 kPa, C2 = 78.7152 kPa, D1 = 4.1082 MPa⁻¹ (E ≈ 445.8 kPa, ν ≈ 0.347).
/// Returns `(bottom, top)`.
pub fn paper_vhb() -> (LayerSpec, LayerSpec) {
    let (eb, nb) = mooney_rivlin_small_strain(4.84, 14.536, 0.96);
    let (et, nt) = mooney_rivlin_small_strain(4.00, 78.7152, 4.1082);
    (
        LayerSpec {
            thickness_mm: 1.0,
            youngs_kpa: eb,
            poisson: nb,
        },
        LayerSpec {
            thickness_mm: 1.1,
            youngs_kpa: et,
            poisson: nt,
        },
    )
}

/// Names of the material presets accepted in a design's `"layers"` field.
pub const PRESETS: &[&str] = &["paper-vhb"];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_moduli_match_design_notes() {
        let (b, t) = paper_vhb();
        assert!((b.youngs_kpa - 115.5).abs() < 0.1, "{}", b.youngs_kpa);
        assert!((b.poisson - 0.491).abs() < 1e-3, "{}", b.poisson);
        assert!((t.youngs_kpa - 445.8).abs() < 0.1, "{}", t.youngs_kpa);
        assert!((t.poisson - 0.347).abs() < 1e-3, "{}", t.poisson);
    }
}
