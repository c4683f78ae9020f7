//! Exact geometric primitives of the mid-edge discrete shell, with hand-derived first and
//! second derivatives.
//!
//! Every routine here is allocation-free and works on nalgebra fixed-size types
//! (`Vector3<f64>`, `SVector<f64, N>`, `SMatrix<f64, N, N>`). Lengths are in mm, angles in
//! rad; a derivative of a quantity with unit `U` by a coordinate has unit `U/mm`, a second
//! derivative `U/mm²`.
//!
//! - [`dihedral()`]: signed bending angle `δ` at an interior edge, its gradient and Hessian with
//!   respect to the 12 coordinates of the edge stencil `[a, b, c, d]`. Smooth through the
//!   flat state `δ = 0` and valid for `|δ|` up to `π − ε` (the derivatives are even smooth
//!   through `±π`; only the value wraps there). [`dihedral_angle`] gives the value alone.
//! - [`altitude()`]: distance of a vertex `c` from the line through `a`, `b`, its gradient and
//!   Hessian with respect to `[c, a, b]`. [`altitude_value`] gives the value alone.
//! - [`FaceAltitudes`]: the three altitudes of one triangle with their gradients and a
//!   weighted sum of their Hessians from one shared area Hessian (what the face energy needs).
//! - [`normal_angle()`]: angle of a face normal about one of its edges from a fixed
//!   reference vector, with gradient and Hessian over the face's `[a, b, c]`: the bending
//!   angle split into two one-face terms.
//!
//! The formulas, derivations, variable orderings and units are in the docs of the
//! [`dihedral`](mod@dihedral) and [`altitude`](mod@altitude) submodules; their items are
//! re-exported here.
//!
//! Degenerate input — a zero-length edge, a triangle whose area is zero to working precision
//! (see [`DEGENERACY_TOLERANCE`]), or a non-finite coordinate — makes every routine return
//! `None` instead of producing NaN or meaningless huge numbers.

pub mod altitude;
pub mod contact_distance;
pub mod dihedral;
pub mod face_altitudes;
pub mod normal_angle;
#[cfg(test)]
pub(crate) mod test_util;

pub use altitude::{altitude, altitude_value, Altitude};
pub use dihedral::{dihedral, dihedral_angle, dihedral_with, Dihedral};
pub use face_altitudes::FaceAltitudes;
pub use normal_angle::{normal_angle, normal_angle_derivatives, NormalAngle};

use nalgebra::{Matrix3, Vector3};

/// A triangle `(p, q, r)` counts as degenerate when `|(q − p) × (r − p)| ≤ τ |q − p| |r − p|`,
/// with this `τ`, i.e. when the sine of its angle at `p` is below `τ`.
///
/// The cross product is computed with an absolute error of about `ε |q − p| |r − p|`
/// (`ε` = `f64::EPSILON`), so below this threshold the normal, and every derivative that
/// divides by the area, has no correct digit left.
pub const DEGENERACY_TOLERANCE: f64 = 16.0 * f64::EPSILON;

/// Skew-symmetric cross-product matrix: `skew(v) * w == v × w`.
#[inline(always)]
pub(crate) fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Whether the triangle with edge vectors `p`, `q` from a common vertex, and normal
/// `n = p × q`, is non-degenerate and finite (see [`DEGENERACY_TOLERANCE`]).
#[inline(always)]
pub(crate) fn triangle_ok(p: &Vector3<f64>, q: &Vector3<f64>, n2: f64) -> bool {
    let scale = p.norm_squared() * q.norm_squared();
    let tol2 = DEGENERACY_TOLERANCE * DEGENERACY_TOLERANCE;
    // `n2 > tol2 * scale` is false for NaN; the finiteness checks reject ±∞.
    n2.is_finite() && scale.is_finite() && n2 > tol2 * scale
}

/// Whether an edge of squared length `l2` is non-zero and finite.
#[inline(always)]
pub(crate) fn edge_ok(l2: f64) -> bool {
    l2.is_finite() && l2 > 0.0
}
