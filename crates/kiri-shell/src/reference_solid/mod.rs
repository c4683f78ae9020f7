//! A finite-strain **solid** model of the uncut bilayer disc, for verifying the shell's layer
//! laws (not a solver of the product): the axisymmetric meridian section `(R, Z)` of both
//! layers meshed by 9-node quadratic quadrilaterals, compressible Mooney–Rivlin (or
//! neo-Hookean) layers, the bottom layer prestretched equibiaxially by λ through a
//! multiplicative prestretch, the layers perfectly bonded, and Newton's method with the
//! exact Hessian and continuation in λ from the flat state at λ = 1.
//!
//! - [`material`]: the Mooney–Rivlin density of the axisymmetric deformation gradient and
//!   the paper's constants;
//! - [`mesh`]: the structured Q2 mesh of the section;
//! - [`model`]: the energy, gradient and Hessian on a mesh (and the prestretch);
//! - [`solve`]: Newton and continuation.
//!
//! It lives in `kiri-shell`, next to the shell models it checks, because it reuses their
//! pieces (the hyper-dual numbers and banded Cholesky of [`crate::reduced`], the material
//! preset of [`crate::design`]) and because tests of this crate compare the two directly.
//!
//! Units: mm, kPa, kPa·mm³.

pub mod material;
pub mod mesh;
pub mod model;
pub mod solve;

pub use material::{paper_vhb_mooney_rivlin, MooneyRivlin};
pub use solve::{SolidDisc, SolidError, SolidState};

/// Which law the paper disc's layers follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolidLaw {
    /// The paper's Mooney–Rivlin constants.
    MooneyRivlin,
    /// Their neo-Hookean equivalents (same small-strain moduli, `C2 = 0`).
    NeoHookean,
}

/// The uncut paper disc (`paper-vhb`: R = 20 mm, bottom VHB 4910 1.0 mm prestretched, top
/// VHB 4950 1.1 mm) as a solid with `radial` Q2 elements along the radius and
/// `per_layer` through each layer.
pub fn paper_disc(law: SolidLaw, radial: usize, per_layer: usize) -> SolidDisc {
    let (mut bottom, mut top) = paper_vhb_mooney_rivlin();
    if law == SolidLaw::NeoHookean {
        bottom = bottom.neo_hookean_equivalent();
        top = top.neo_hookean_equivalent();
    }
    let (sb, st) = crate::design::paper_vhb();
    SolidDisc {
        radius_mm: 20.0,
        bottom_thickness_mm: sb.thickness_mm,
        top_thickness_mm: st.thickness_mm,
        bottom,
        top,
        radial_elements: radial,
        elements_per_layer: per_layer,
    }
}

/// Richardson extrapolation of `q` on three meshes refined by 2 each time,
/// `q(h) = q∞ + C hᵖ`: `(q∞, p)`; `None` unless the two differences have the same sign
/// (monotone convergence) and are non-zero.
pub fn richardson_ratio2(q: [f64; 3]) -> Option<(f64, f64)> {
    let (d12, d23) = (q[0] - q[1], q[1] - q[2]);
    if !(d12 * d23 > 0.0) {
        return None;
    }
    let p = (d12 / d23).log2();
    Some((q[2] - d23 / (2f64.powf(p) - 1.0), p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn richardson_recovers_a_power_law() {
        let q = |h: f64| 1.5 + 0.3 * h.powf(3.0);
        let (l, p) = richardson_ratio2([q(1.0), q(0.5), q(0.25)]).unwrap();
        assert!(
            (l - 1.5).abs() < 1e-12 && (p - 3.0).abs() < 1e-12,
            "{l} {p}"
        );
        assert!(richardson_ratio2([1.0, 1.1, 1.05]).is_none());
    }
}
