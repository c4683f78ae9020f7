//! The material law of one face as a function of its six strain measures: the exact
//! quadratic of St Venant–Kirchhoff layers or the quadrature of neo-Hookean layers.

use super::face_quadratic::FaceQuadratic;
use super::layer_law::LayerLaw;
use super::midedge_face::DegenerateFace;
use super::neo_hookean::{FaceNeoHookean, StrainDerivatives};

/// Which hyperelastic density the layers follow.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaterialLaw {
    /// St Venant–Kirchhoff, integrated through the thickness exactly (cheapest, but its cup
    /// heights drift above a finite-strain solid's as λ grows; docs/model.md).
    Stvk,
    /// Compressible neo-Hookean with the same small-strain moduli (resists collapse, and
    /// stays close to a finite-strain solid): the default.
    #[default]
    NeoHookean,
}

impl MaterialLaw {
    /// The least `det C` (squared area ratio of a layer to its rest state) at which the law
    /// is still in its useful range: St Venant–Kirchhoff's uniaxial compressive peak (stretch
    /// 1/√3, det C = 1/3), or where the neo-Hookean logarithm is continued
    /// ([`super::neo_hookean::DET_FLOOR`]).
    pub fn compression_limit(self) -> f64 {
        match self {
            MaterialLaw::Stvk => 1.0 / 3.0,
            MaterialLaw::NeoHookean => super::neo_hookean::DET_FLOOR,
        }
    }
}

/// One face's energy in its strain measures `s` (kPa·mm³).
// The common variant is the large one; boxing it would put an indirection in assembly.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum FaceLaw {
    /// St Venant–Kirchhoff layers: an exact quadratic in `s`.
    Quadratic(FaceQuadratic),
    /// Neo-Hookean layers: Gauss quadrature through each layer.
    NeoHookean(FaceNeoHookean),
}

impl FaceLaw {
    /// The face law of `law` for reference squared edge lengths `ref_l2` (mm²) and the
    /// layers present with their weights; `None` for a degenerate reference triangle.
    pub fn new(law: MaterialLaw, ref_l2: [f64; 3], layers: &[(LayerLaw, f64)]) -> Option<Self> {
        Some(match law {
            MaterialLaw::Stvk => FaceLaw::Quadratic(FaceQuadratic::new(ref_l2, layers)?),
            MaterialLaw::NeoHookean => FaceLaw::NeoHookean(FaceNeoHookean::new(ref_l2, layers)?),
        })
    }

    /// Energy at `s`.
    #[inline]
    pub fn energy(&self, s: &[f64; 6]) -> Result<f64, DegenerateFace> {
        match self {
            FaceLaw::Quadratic(q) => Ok(q.energy(s)),
            FaceLaw::NeoHookean(n) => n.energy(s),
        }
    }

    /// Energy, gradient in `s` and (if `want_hess`) the 6×6 Hessian in `s`.
    #[inline]
    pub fn evaluate(
        &self,
        s: &[f64; 6],
        want_hess: bool,
    ) -> Result<StrainDerivatives, DegenerateFace> {
        match self {
            FaceLaw::Quadratic(q) => Ok((q.energy(s), q.gradient(s), want_hess.then_some(q.k_mat))),
            FaceLaw::NeoHookean(n) => n.evaluate(s, want_hess),
        }
    }
}
