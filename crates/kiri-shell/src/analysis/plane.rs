//! Least-squares best-fit plane of a 3D point set.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

use super::error::AnalysisError;

/// Ratio of the middle to the largest covariance eigenvalue (both in mm²) below which
/// a point set is treated as collinear: the plane through it would not be unique.
const DEGENERACY_RATIO: f64 = 1e-12;

/// An oriented plane in 3D: a point on it (mm) and a unit normal (dimensionless).
///
/// Planes produced by [`Plane::fit`] have a deterministic normal orientation, see there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plane {
    /// A point on the plane (mm); for a fitted plane, the centroid of the fitted points.
    pub point: [f64; 3],
    /// Unit normal vector (dimensionless).
    pub normal: [f64; 3],
}

impl Plane {
    /// Least-squares best-fit plane (mm) of `points` (mm): it passes through their
    /// centroid and its normal is the eigenvector of the smallest eigenvalue of the
    /// 3×3 covariance matrix, i.e. it minimises the sum of squared orthogonal distances.
    ///
    /// Orientation rule ("+z-ish"): the normal has `normal[2] > 0`; if its z component
    /// is exactly zero then `normal[1] > 0`; if that is also zero then `normal[0] > 0`.
    /// Use [`Plane::oriented_along`] or [`Plane::fit_toward`] for other rules.
    ///
    /// Errors: fewer than 3 points, non-finite coordinates, or a collinear/coincident
    /// set ([`AnalysisError::DegeneratePointSet`]).
    pub fn fit(points: &[[f64; 3]]) -> Result<Self, AnalysisError> {
        if points.len() < 3 {
            return Err(AnalysisError::TooFewPoints {
                needed: 3,
                got: points.len(),
            });
        }
        if points.iter().flatten().any(|c| !c.is_finite()) {
            return Err(AnalysisError::NonFinite {
                what: "plane-fit point coordinates",
            });
        }
        let n = points.len() as f64;
        let centroid = points
            .iter()
            .fold(Vector3::zeros(), |acc, p| acc + Vector3::from(*p))
            / n;
        let covariance = points.iter().fold(Matrix3::zeros(), |acc, p| {
            let d = Vector3::from(*p) - centroid;
            acc + d * d.transpose()
        }) / n;

        let eigen = SymmetricEigen::new(covariance);
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
        let (lambda_mid, lambda_max) = (eigen.eigenvalues[order[1]], eigen.eigenvalues[order[2]]);
        if !lambda_max.is_finite() {
            return Err(AnalysisError::NonFinite {
                what: "plane-fit covariance (coordinates overflow)",
            });
        }
        if lambda_max <= 0.0 || lambda_mid <= DEGENERACY_RATIO * lambda_max {
            return Err(AnalysisError::DegeneratePointSet);
        }
        let normal = eigen.eigenvectors.column(order[0]).normalize();
        let plane = Plane {
            point: centroid.into(),
            normal: normal.into(),
        };
        Ok(plane.canonically_oriented())
    }

    /// Best-fit plane as in [`Plane::fit`], with the normal pointing to the side where
    /// `reference` (mm) lies, so that `signed_distance(reference) >= 0`. If `reference`
    /// lies exactly on the plane, the "+z-ish" rule of [`Plane::fit`] is kept.
    pub fn fit_toward(points: &[[f64; 3]], reference: [f64; 3]) -> Result<Self, AnalysisError> {
        let plane = Self::fit(points)?;
        let offset = Vector3::from(reference) - Vector3::from(plane.point);
        Ok(plane.oriented_along(offset.into()))
    }

    /// Signed orthogonal distance (mm) of `p` (mm) from the plane; positive on the side
    /// the normal points to.
    pub fn signed_distance(&self, p: [f64; 3]) -> f64 {
        (Vector3::from(p) - Vector3::from(self.point)).dot(&Vector3::from(self.normal))
    }

    /// The same plane with the normal reversed.
    #[must_use]
    pub fn flipped(self) -> Self {
        Plane {
            point: self.point,
            normal: self.normal.map(|c| -c),
        }
    }

    /// The same plane with the normal flipped if needed so that `normal · direction > 0`.
    /// `direction` is any vector (unit irrelevant); if it is orthogonal to the normal
    /// the plane is returned unchanged.
    #[must_use]
    pub fn oriented_along(self, direction: [f64; 3]) -> Self {
        if Vector3::from(self.normal).dot(&Vector3::from(direction)) < 0.0 {
            self.flipped()
        } else {
            self
        }
    }

    /// Applies the "+z-ish" orientation rule documented on [`Plane::fit`].
    fn canonically_oriented(self) -> Self {
        let [x, y, z] = self.normal;
        let first_nonzero = [z, y, x].into_iter().find(|&c| c != 0.0).unwrap_or(0.0);
        if first_nonzero < 0.0 {
            self.flipped()
        } else {
            self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// Points on the plane through `o` spanned by `u`, `v`, plus `noise` along `n`.
    fn points_on_plane(o: [f64; 3], u: [f64; 3], v: [f64; 3]) -> Vec<[f64; 3]> {
        let (o, u, v) = (Vector3::from(o), Vector3::from(u), Vector3::from(v));
        (0..40)
            .map(|i| {
                let s = (i as f64 * 0.7).sin() * 3.0;
                let t = (i as f64 * 1.3).cos() * 2.0 + 0.1 * i as f64;
                (o + s * u + t * v).into()
            })
            .collect()
    }

    #[test]
    fn recovers_tilted_plane() {
        let u = Vector3::new(1.0, 0.0, 0.3).normalize();
        let v = Vector3::new(0.2, 1.0, -0.5).normalize();
        let n_true = u.cross(&v).normalize();
        let pts = points_on_plane([1.0, -2.0, 5.0], u.into(), v.into());
        let plane = Plane::fit(&pts).unwrap();
        let n = Vector3::from(plane.normal);
        assert_abs_diff_eq!(n.norm(), 1.0, epsilon = 1e-14);
        assert_abs_diff_eq!(n.cross(&n_true).norm(), 0.0, epsilon = 1e-12);
        assert!(plane.normal[2] > 0.0, "+z-ish orientation rule");
        for p in &pts {
            assert_abs_diff_eq!(plane.signed_distance(*p), 0.0, epsilon = 1e-12);
        }
    }

    #[test]
    fn least_squares_offset_and_signed_distance() {
        // Two layers at z = ±0.5: best fit is z = 0.
        let mut pts = Vec::new();
        for i in 0..10 {
            let (x, y) = ((i as f64).cos() * 2.0, (i as f64 * 2.1).sin() * 3.0);
            pts.push([x, y, 0.5]);
            pts.push([x, y, -0.5]);
        }
        let plane = Plane::fit(&pts).unwrap();
        assert_abs_diff_eq!(plane.normal[2], 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(
            plane.signed_distance([7.0, -3.0, 2.0]),
            2.0,
            epsilon = 1e-12
        );
        assert_abs_diff_eq!(
            plane.flipped().signed_distance([0.0, 0.0, 2.0]),
            -2.0,
            epsilon = 1e-12
        );
    }

    #[test]
    fn orientation_rules() {
        // Vertical plane x = 1: normal is ±x (z and y components zero), so the rule picks +x.
        let pts = [
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 0.0, 1.0],
            [1.0, 2.0, 3.0],
        ];
        let plane = Plane::fit(&pts).unwrap();
        assert_abs_diff_eq!(plane.normal[0], 1.0, epsilon = 1e-12);
        let toward = Plane::fit_toward(&pts, [-4.0, 0.0, 0.0]).unwrap();
        assert_abs_diff_eq!(toward.normal[0], -1.0, epsilon = 1e-12);
        assert!(toward.signed_distance([-4.0, 0.0, 0.0]) > 0.0);
        let along = plane.oriented_along([-1.0, 5.0, 5.0]);
        assert_abs_diff_eq!(along.normal[0], -1.0, epsilon = 1e-12);
    }

    #[test]
    fn rejects_bad_input() {
        assert_eq!(
            Plane::fit(&[[0.0; 3], [1.0, 0.0, 0.0]]),
            Err(AnalysisError::TooFewPoints { needed: 3, got: 2 })
        );
        let collinear: Vec<[f64; 3]> = (0..5).map(|i| [i as f64, 2.0 * i as f64, 1.0]).collect();
        assert_eq!(
            Plane::fit(&collinear),
            Err(AnalysisError::DegeneratePointSet)
        );
        assert_eq!(
            Plane::fit(&[[2.0; 3]; 4]),
            Err(AnalysisError::DegeneratePointSet)
        );
        assert!(matches!(
            Plane::fit(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, f64::NAN, 0.0]]),
            Err(AnalysisError::NonFinite { .. })
        ));
    }
}
