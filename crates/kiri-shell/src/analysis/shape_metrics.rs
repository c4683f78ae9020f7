//! Shape descriptors of a deformed disc: dome height and rim Fourier modes.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::error::AnalysisError;
use super::fourier::RimFourier;
use super::plane::Plane;

/// Default highest rim wavenumber analysed (dimensionless).
pub const DEFAULT_KMAX: usize = 8;

/// A rim mode k ≥ 2 is reported by [`mode_k`] only if its amplitude (mm) exceeds this
/// fraction (dimensionless) of the disc radius R (mm).
pub const MODE_THRESHOLD_FRACTION: f64 = 0.01;

/// Shape summary of a deformed disc (lengths in mm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShapeMetrics {
    /// Dome height (mm): |distance| of the centre vertex from the rim's best-fit plane.
    pub height_mm: f64,
    /// Signed distance (mm) of the centre vertex from the rim plane, positive on the
    /// material +z side (orientation rule of [`rim_plane`]).
    pub centre_offset_mm: f64,
    /// Best-fit plane of the deformed rim vertices (mm), oriented as in [`rim_plane`].
    pub rim_plane: Plane,
    /// Fourier coefficients (mm) of the rim's signed offsets from `rim_plane` versus the
    /// rim vertices' reference polar angle (rad).
    pub rim_fourier: RimFourier,
    /// Dominant non-axisymmetric rim mode k ≥ 2, or 0 if none exceeds
    /// [`MODE_THRESHOLD_FRACTION`]·R (see [`mode_k`]).
    pub mode_k: usize,
}

/// Best-fit plane (mm) of the deformed rim vertices `deformed[rim[i]]` (mm).
///
/// Orientation rule (invariant under rigid motions): the normal points to the
/// *material +z side*, i.e. along the vector area `Σ pᵢ × pᵢ₊₁` of the deformed rim loop
/// taken in the order in which the loop is counter-clockwise in the flat `reference`
/// (mm). For an undeformed disc in the xy-plane this is +z. If the vector area is
/// orthogonal to the normal, the "+z-ish" rule of [`Plane::fit`] is kept.
pub fn rim_plane(
    deformed: &[[f64; 3]],
    reference: &[[f64; 2]],
    rim: &[usize],
) -> Result<Plane, AnalysisError> {
    check_lengths(deformed, reference)?;
    check_indices(rim, deformed.len())?;
    let points: Vec<[f64; 3]> = rim.iter().map(|&i| deformed[i]).collect();
    let plane = Plane::fit(&points)?;

    let n = rim.len();
    let loop_pairs = (0..n).map(|i| (rim[i], rim[(i + 1) % n]));
    let reference_area2: f64 = loop_pairs
        .clone()
        .map(|(a, b)| reference[a][0] * reference[b][1] - reference[b][0] * reference[a][1])
        .sum();
    let origin = Vector3::from(plane.point);
    let vector_area2: Vector3<f64> = loop_pairs
        .map(|(a, b)| {
            (Vector3::from(deformed[a]) - origin).cross(&(Vector3::from(deformed[b]) - origin))
        })
        .sum();
    Ok(plane.oriented_along((vector_area2 * reference_area2.signum()).into()))
}

/// Dome height (mm): |distance| of `deformed[centre]` (mm) from the least-squares plane
/// of the deformed rim vertices `deformed[rim[i]]` (mm).
pub fn height_mm(
    deformed: &[[f64; 3]],
    centre: usize,
    rim: &[usize],
) -> Result<f64, AnalysisError> {
    check_indices(rim, deformed.len())?;
    check_indices(&[centre], deformed.len())?;
    let points: Vec<[f64; 3]> = rim.iter().map(|&i| deformed[i]).collect();
    Ok(Plane::fit(&points)?.signed_distance(deformed[centre]).abs())
}

/// Fourier coefficients (mm), k = 0..=`kmax`, of the rim vertices' signed offsets from
/// [`rim_plane`] (positive on the material +z side) as a function of their reference
/// polar angle θ = atan2(y − y_c, x − x_c) (rad), measured about the centre vertex's
/// reference position (x_c, y_c). Integrals use the periodic trapezoid rule over the
/// sorted, irregularly spaced θ ([`RimFourier::from_samples`]).
pub fn rim_fourier(
    deformed: &[[f64; 3]],
    reference: &[[f64; 2]],
    centre: usize,
    rim: &[usize],
    kmax: usize,
) -> Result<RimFourier, AnalysisError> {
    let plane = rim_plane(deformed, reference, rim)?;
    rim_fourier_about(&plane, deformed, reference, centre, rim, kmax)
}

/// Dominant rim mode (dimensionless): the k ≥ 2 with the largest `amplitude[k]` (mm;
/// the smallest such k on ties) if that amplitude exceeds
/// [`MODE_THRESHOLD_FRACTION`]·`radius_mm`, otherwise 0 (axisymmetric within tolerance).
pub fn mode_k(fourier: &RimFourier, radius_mm: f64) -> usize {
    let threshold = MODE_THRESHOLD_FRACTION * radius_mm;
    let best = fourier.amplitude.iter().enumerate().skip(2).fold(
        None,
        |best: Option<(usize, f64)>, (k, &a)| match best {
            Some((_, b)) if b >= a => best,
            _ => Some((k, a)),
        },
    );
    match best {
        Some((k, a)) if a > threshold => k,
        _ => 0,
    }
}

/// All shape metrics with the default `kmax` = [`DEFAULT_KMAX`]; see
/// [`shape_metrics_with_kmax`].
pub fn shape_metrics(
    deformed: &[[f64; 3]],
    reference: &[[f64; 2]],
    centre: usize,
    rim: &[usize],
    radius_mm: f64,
) -> Result<ShapeMetrics, AnalysisError> {
    shape_metrics_with_kmax(deformed, reference, centre, rim, radius_mm, DEFAULT_KMAX)
}

/// Shape metrics of a deformed disc.
///
/// * `deformed`: deformed vertex positions (mm), any rigid placement in 3D;
/// * `reference`: flat reference positions (mm) of the same vertices;
/// * `centre`: index of the disc-centre vertex;
/// * `rim`: indices of the rim vertices, a closed loop (counter-clockwise in `reference`
///   by convention; a clockwise loop is detected and handled);
/// * `radius_mm`: disc radius R (mm), used for the [`mode_k`] threshold;
/// * `kmax`: highest rim wavenumber analysed.
pub fn shape_metrics_with_kmax(
    deformed: &[[f64; 3]],
    reference: &[[f64; 2]],
    centre: usize,
    rim: &[usize],
    radius_mm: f64,
    kmax: usize,
) -> Result<ShapeMetrics, AnalysisError> {
    if !radius_mm.is_finite() {
        return Err(AnalysisError::NonFinite {
            what: "disc radius",
        });
    }
    if radius_mm <= 0.0 {
        return Err(AnalysisError::InvalidRadius(radius_mm));
    }
    check_indices(&[centre], deformed.len())?;
    let plane = rim_plane(deformed, reference, rim)?;
    let centre_offset_mm = plane.signed_distance(deformed[centre]);
    let fourier = rim_fourier_about(&plane, deformed, reference, centre, rim, kmax)?;
    Ok(ShapeMetrics {
        height_mm: centre_offset_mm.abs(),
        centre_offset_mm,
        rim_plane: plane,
        mode_k: mode_k(&fourier, radius_mm),
        rim_fourier: fourier,
    })
}

/// Rim Fourier coefficients of signed offsets from a given `plane` (see [`rim_fourier`]).
fn rim_fourier_about(
    plane: &Plane,
    deformed: &[[f64; 3]],
    reference: &[[f64; 2]],
    centre: usize,
    rim: &[usize],
    kmax: usize,
) -> Result<RimFourier, AnalysisError> {
    check_lengths(deformed, reference)?;
    check_indices(rim, deformed.len())?;
    check_indices(&[centre], deformed.len())?;
    let [xc, yc] = reference[centre];
    if !(xc.is_finite() && yc.is_finite()) {
        return Err(AnalysisError::NonFinite {
            what: "centre reference position",
        });
    }
    let mut theta = Vec::with_capacity(rim.len());
    for &i in rim {
        let (dx, dy) = (reference[i][0] - xc, reference[i][1] - yc);
        if dx == 0.0 && dy == 0.0 {
            return Err(AnalysisError::RimVertexAtCentre(i));
        }
        theta.push(dy.atan2(dx));
    }
    let offsets: Vec<f64> = rim
        .iter()
        .map(|&i| plane.signed_distance(deformed[i]))
        .collect();
    RimFourier::from_samples(&theta, &offsets, kmax)
}

fn check_lengths(deformed: &[[f64; 3]], reference: &[[f64; 2]]) -> Result<(), AnalysisError> {
    if deformed.len() == reference.len() {
        Ok(())
    } else {
        Err(AnalysisError::LengthMismatch {
            what: "deformed vs reference positions",
            left: deformed.len(),
            right: reference.len(),
        })
    }
}

fn check_indices(indices: &[usize], len: usize) -> Result<(), AnalysisError> {
    match indices.iter().find(|&&i| i >= len) {
        Some(&index) => Err(AnalysisError::IndexOutOfRange { index, len }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Rotation3, Unit};
    use std::f64::consts::{PI, TAU};

    const R: f64 = 10.0;

    /// Tiny deterministic pseudo-random generator in [−1, 1) (no rand dependency).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    /// Mesh-like flat disc: centre vertex 0, interior rings with jittered angles, and a
    /// rim ring (returned, ccw) with irregular angular spacing.
    fn flat_disc(n_rim: usize, rng: &mut Lcg) -> (Vec<[f64; 2]>, Vec<usize>) {
        let mut reference = vec![[0.0, 0.0]];
        for ring in 1..6 {
            let r = R * ring as f64 / 6.0 * (1.0 + 0.05 * rng.next());
            let n = 6 * ring;
            for j in 0..n {
                let t = (j as f64 + 0.3 * rng.next()) * TAU / n as f64;
                reference.push([r * t.cos(), r * t.sin()]);
            }
        }
        let start = reference.len();
        let offset = rng.next();
        for j in 0..n_rim {
            let t = (j as f64 + 0.4 * rng.next()) * TAU / n_rim as f64 + offset;
            reference.push([R * t.cos(), R * t.sin()]);
        }
        (reference, (start..start + n_rim).collect())
    }

    fn lift(reference: &[[f64; 2]], z: impl Fn(f64, f64) -> f64) -> Vec<[f64; 3]> {
        reference.iter().map(|&[x, y]| [x, y, z(x, y)]).collect()
    }

    fn random_rigid_motion(points: &[[f64; 3]], rng: &mut Lcg) -> Vec<[f64; 3]> {
        let axis = Unit::new_normalize(Vector3::new(rng.next(), rng.next(), rng.next()));
        let rotation = Rotation3::from_axis_angle(&axis, PI * rng.next());
        let shift = Vector3::new(rng.next(), rng.next(), rng.next()) * 50.0;
        points
            .iter()
            .map(|p| (rotation * Vector3::from(*p) + shift).into())
            .collect()
    }

    #[test]
    fn recovers_k3_rim_mode_on_irregular_spacing() {
        let mut rng = Lcg(7);
        let (reference, rim) = flat_disc(400, &mut rng);
        let amp = 0.8;
        let noise = 1e-4 * amp;
        let mut deformed = lift(&reference, |x, y| 0.02 * (x * x + y * y));
        for &i in &rim {
            let [x, y] = reference[i];
            deformed[i][2] += amp * (3.0 * y.atan2(x) + 0.4).cos() + noise * rng.next();
        }
        let m = shape_metrics(&deformed, &reference, 0, &rim, R).unwrap();
        assert_relative_eq!(m.rim_fourier.amplitude[3], amp, max_relative = 1e-3);
        assert_relative_eq!(m.rim_fourier.phase(3), -0.4, epsilon = 1e-3);
        assert_eq!(m.mode_k, 3);
        // Other modes only pick up noise and irregular-sampling leakage (the unweighted
        // plane fit vs the trapezoid weights leaks ~1e-3 of the k = 3 signal into k = 1).
        for k in [0, 1, 2, 4, 5, 6, 7, 8] {
            assert!(m.rim_fourier.amplitude[k] < 5e-3 * amp, "k = {k}");
        }
        // Rim at z ≈ 0.02 R², centre at 0: centre lies on the material −z side.
        assert_relative_eq!(m.height_mm, 0.02 * R * R, max_relative = 1e-3);
        assert!(m.centre_offset_mm < 0.0);
    }

    #[test]
    fn axisymmetric_cap_height_and_no_mode() {
        let mut rng = Lcg(11);
        let (reference, rim) = flat_disc(97, &mut rng);
        let kappa = 0.013;
        let deformed = lift(&reference, |x, y| 0.5 * kappa * (x * x + y * y));
        let m = shape_metrics(&deformed, &reference, 0, &rim, R).unwrap();
        let expected = 0.5 * kappa * R * R;
        assert_relative_eq!(m.height_mm, expected, max_relative = 1e-12);
        assert_relative_eq!(
            height_mm(&deformed, 0, &rim).unwrap(),
            expected,
            max_relative = 1e-12
        );
        assert_eq!(m.mode_k, 0);
        assert!(m.rim_fourier.amplitude.iter().all(|&a| a < 1e-12 * R));
        // Material +z normal is +z here; the centre sits below the rim plane.
        assert_relative_eq!(m.rim_plane.normal[2], 1.0, max_relative = 1e-12);
        assert_relative_eq!(m.centre_offset_mm, -expected, max_relative = 1e-12);
    }

    #[test]
    fn invariant_under_rigid_motion() {
        let mut rng = Lcg(23);
        let (reference, rim) = flat_disc(150, &mut rng);
        let deformed = lift(&reference, |x, y| {
            let t = y.atan2(x);
            let r2 = (x * x + y * y) / (R * R);
            0.04 * (x * x + y * y) + r2 * (0.6 * (2.0 * t).cos() + 0.3 * (5.0 * t - 1.0).sin())
        });
        let moved = random_rigid_motion(&deformed, &mut rng);
        let a = shape_metrics(&deformed, &reference, 0, &rim, R).unwrap();
        let b = shape_metrics(&moved, &reference, 0, &rim, R).unwrap();
        assert_relative_eq!(a.height_mm, b.height_mm, max_relative = 1e-10);
        assert_relative_eq!(a.centre_offset_mm, b.centre_offset_mm, max_relative = 1e-10);
        for k in 0..=DEFAULT_KMAX {
            assert_relative_eq!(a.rim_fourier.cos[k], b.rim_fourier.cos[k], epsilon = 1e-10);
            assert_relative_eq!(a.rim_fourier.sin[k], b.rim_fourier.sin[k], epsilon = 1e-10);
            assert_relative_eq!(
                a.rim_fourier.amplitude[k],
                b.rim_fourier.amplitude[k],
                epsilon = 1e-10
            );
        }
        assert_eq!(a.mode_k, 2);
        assert_eq!(b.mode_k, 2);
    }

    #[test]
    fn clockwise_rim_gives_same_orientation() {
        let mut rng = Lcg(5);
        let (reference, rim) = flat_disc(60, &mut rng);
        let deformed = lift(&reference, |x, y| -0.01 * (x * x + y * y) + 0.1 * x);
        let ccw = rim_plane(&deformed, &reference, &rim).unwrap();
        let reversed: Vec<usize> = rim.iter().rev().copied().collect();
        let cw = rim_plane(&deformed, &reference, &reversed).unwrap();
        for (a, b) in ccw.normal.iter().zip(&cw.normal) {
            assert_relative_eq!(a, b, epsilon = 1e-14);
        }
        assert!(ccw.normal[2] > 0.0);
        let flipped: Vec<[f64; 3]> = deformed.iter().map(|&[x, y, z]| [x, -y, -z]).collect();
        // Rotation by π about x: material +z now points to −z.
        assert!(rim_plane(&flipped, &reference, &rim).unwrap().normal[2] < 0.0);
    }

    #[test]
    fn mode_threshold_and_ties() {
        let f = |amplitude: Vec<f64>| RimFourier {
            cos: amplitude.clone(),
            sin: vec![0.0; amplitude.len()],
            amplitude,
        };
        assert_eq!(mode_k(&f(vec![5.0, 5.0, 0.09, 0.05]), R), 0);
        assert_eq!(mode_k(&f(vec![5.0, 5.0, 0.11, 0.05]), R), 2);
        assert_eq!(mode_k(&f(vec![0.0, 0.0, 0.2, 0.3, 0.3]), R), 3);
        assert_eq!(mode_k(&f(vec![0.0, 1.0]), R), 0);
    }

    #[test]
    fn rejects_bad_input() {
        let mut rng = Lcg(3);
        let (reference, rim) = flat_disc(20, &mut rng);
        let deformed = lift(&reference, |_, _| 0.0);
        assert!(matches!(
            shape_metrics(&deformed, &reference, 0, &rim, 0.0),
            Err(AnalysisError::InvalidRadius(_))
        ));
        assert!(matches!(
            shape_metrics(&deformed, &reference, deformed.len(), &rim, R),
            Err(AnalysisError::IndexOutOfRange { .. })
        ));
        assert!(matches!(
            shape_metrics(&deformed[1..], &reference, 0, &rim, R),
            Err(AnalysisError::LengthMismatch { .. })
        ));
        let with_centre: Vec<usize> = rim.iter().copied().chain([0]).collect();
        assert_eq!(
            rim_fourier(&deformed, &reference, 0, &with_centre, 4),
            Err(AnalysisError::RimVertexAtCentre(0))
        );
    }
}
