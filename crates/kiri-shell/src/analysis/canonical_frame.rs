//! The canonical frame every written shape is placed in, independent of where the solver's
//! rigid-motion pins happened to hold the body:
//!
//! - **origin**: the sheet's centre of mass (vertices weighted by their share of the flat
//!   reference area, so a uniform sheet's mass centroid) is at (0, 0, 0);
//! - **vertical**: the best-fit plane of the rim (the outer boundary) is horizontal, and the
//!   apex (the disc centre) lies above it, so a cap opens toward −z. When the centre lies on
//!   that plane (to 1e-9 of the size), the side of the mean height of the sheet decides, and
//!   for a flat sheet the material's own top side (+z of the flat reference) is up;
//! - **in-plane orientation**: rotated about z so that the material's reference +x direction
//!   (the direction of the first cut's centre line when `phase_rad` = 0) points along +x:
//!   the rotation about z that best fits the flat reference onto the shape seen from above
//!   (weighted least squares; seen from below, i.e. a sheet turned over, the reference is
//!   mirrored y → −y first, which keeps its x axis).
//!
//! The displacement written beside a shape is its deformation only: the canonical position
//! minus the flat reference placed by the proper rigid motion that best fits it onto the
//! canonical shape (weighted least squares, Kabsch), so it has zero weighted mean and no
//! net rotation; a rigid motion of the flat sheet has zero displacement.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use super::error::AnalysisError;
use super::shape_metrics::rim_plane;

/// Relative size (to the shape's extent) below which the apex counts as on the rim plane.
const ON_PLANE: f64 = 1e-9;

/// A shape in the canonical frame ([module docs](self)).
#[derive(Clone, Debug)]
pub struct CanonicalShape {
    /// Vertex positions in the canonical frame (mm).
    pub positions: Vec<[f64; 3]>,
    /// Per-vertex displacement with the rigid motion removed (mm).
    pub displacements: Vec<[f64; 3]>,
}

/// Lumped vertex weights: a third of the flat reference area of each face at its corners
/// (mm²).
fn vertex_weights(reference: &[[f64; 2]], faces: &[[usize; 3]]) -> Vec<f64> {
    let mut w = vec![0.0; reference.len()];
    for f in faces {
        let [a, b, c] = f.map(|i| reference[i]);
        let area = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])).abs();
        for &i in f {
            w[i] += area / 3.0;
        }
    }
    w
}

/// Places `deformed` (mm, solver frame) in the canonical frame. `reference` is the flat
/// reference mesh (mm, counter-clockwise faces), `faces` its triangles, `rim` the outer
/// boundary loop in order, `apex` the disc centre vertex.
///
/// Errors: mismatched lengths, indices out of range, non-finite coordinates, a degenerate
/// rim, or a mesh without area.
pub fn canonical_shape(
    deformed: &[[f64; 3]],
    reference: &[[f64; 2]],
    faces: &[[usize; 3]],
    rim: &[usize],
    apex: usize,
) -> Result<CanonicalShape, AnalysisError> {
    let n = deformed.len();
    if apex >= n {
        return Err(AnalysisError::IndexOutOfRange {
            index: apex,
            len: n,
        });
    }
    if let Some(&index) = faces.iter().flatten().find(|&&i| i >= n) {
        return Err(AnalysisError::IndexOutOfRange { index, len: n });
    }
    // rim_plane checks lengths, indices and finiteness; its normal follows the material's
    // orientation (the rim's vector area agrees with the reference's counter-clockwise turn).
    let plane = rim_plane(deformed, reference, rim)?;
    let w = vertex_weights(reference, faces);
    let total: f64 = w.iter().sum();
    if !(total > 0.0) {
        return Err(AnalysisError::DegeneratePointSet);
    }
    let mean3 = |p: &dyn Fn(usize) -> Vector3<f64>| -> Vector3<f64> {
        (0..n).fold(Vector3::zeros(), |acc, i| acc + p(i) * w[i]) / total
    };
    let centre = mean3(&|i| Vector3::from(deformed[i]));
    let ref_centre = mean3(&|i| Vector3::new(reference[i][0], reference[i][1], 0.0));
    let extent = (0..n)
        .map(|i| (Vector3::from(deformed[i]) - centre).norm())
        .fold(0.0, f64::max);

    // Up: apex above the rim plane; ties by the mean height, then the material's top side.
    let material_up = Vector3::from(plane.normal);
    let apex_height = plane.signed_distance(deformed[apex]);
    let mean_height = (0..n)
        .map(|i| w[i] * plane.signed_distance(deformed[i]))
        .sum::<f64>()
        / total;
    let tie = ON_PLANE * extent;
    let sign = if apex_height.abs() > tie {
        apex_height.signum()
    } else if mean_height.abs() > tie {
        mean_height.signum()
    } else {
        1.0
    };
    let up = material_up * sign;

    // Tilt: the least rotation taking `up` to +z (half a turn about x when `up` is −z).
    let z = Vector3::z();
    let tilt = Rotation3::rotation_between(&up, &z).unwrap_or_else(|| {
        Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::x()), std::f64::consts::PI)
    });

    // Turn about z: the 2D Procrustes rotation of the (mirrored, if turned over) reference
    // onto the tilted shape's plan view.
    let mirror = if sign < 0.0 { -1.0 } else { 1.0 };
    let (mut dot, mut cross) = (0.0, 0.0);
    for i in 0..n {
        let p = tilt * (Vector3::from(deformed[i]) - centre);
        let (rx, ry) = (
            reference[i][0] - ref_centre.x,
            mirror * (reference[i][1] - ref_centre.y),
        );
        dot += w[i] * (rx * p.x + ry * p.y);
        cross += w[i] * (rx * p.y - ry * p.x);
    }
    let psi = if dot == 0.0 && cross == 0.0 {
        0.0
    } else {
        cross.atan2(dot)
    };
    let rotation = Rotation3::from_axis_angle(&Unit::new_normalize(z), -psi) * tilt;
    let positions: Vec<[f64; 3]> = deformed
        .iter()
        .map(|p| (rotation * (Vector3::from(*p) - centre)).into())
        .collect();

    // Displacement: minus the best-fitting rigid placement of the flat reference (Kabsch).
    let refs: Vec<Vector3<f64>> = reference
        .iter()
        .map(|r| Vector3::new(r[0], r[1], 0.0) - ref_centre)
        .collect();
    let mut h = Matrix3::zeros();
    for i in 0..n {
        h += w[i] * refs[i] * Vector3::from(positions[i]).transpose();
    }
    let fit = kabsch(&h);
    let displacements = (0..n)
        .map(|i| (Vector3::from(positions[i]) - fit * refs[i]).into())
        .collect();
    Ok(CanonicalShape {
        positions,
        displacements,
    })
}

/// The proper rotation `R` maximizing `tr(R·H)` for `H = Σ wᵢ rᵢ pᵢᵀ`: the best rigid
/// rotation taking the points `rᵢ` onto `pᵢ` (Kabsch, with the reflection corrected).
fn kabsch(h: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = h.svd(true, true);
    let (u, v_t) = (svd.u.expect("requested"), svd.v_t.expect("requested"));
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let d = if d == 0.0 { 1.0 } else { d };
    v * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The uncut disc mesh (R = 10 mm) and a non-symmetric cap on it: a paraboloid opening
    /// toward −z with a k = 2 rim wave and an in-plane shear, so no rotation maps it onto
    /// itself.
    fn cap() -> (kiri_mesh::DiscMesh, Vec<[f64; 3]>) {
        let d = kiri_mesh::disc_mesh(10.0, 2.0, None).unwrap();
        let x = d
            .mesh
            .vertices
            .iter()
            .map(|&[x, y]| {
                let r2 = x * x + y * y;
                let t = y.atan2(x);
                [
                    x + 0.05 * y,
                    y,
                    -0.03 * r2 + 0.002 * r2 * (2.0 * t).cos() + 0.01 * x,
                ]
            })
            .collect();
        (d, x)
    }

    /// `R·x + t` for every point, with `R` about an oblique axis.
    fn moved(x: &[[f64; 3]], axis: [f64; 3], angle: f64, t: [f64; 3]) -> Vec<[f64; 3]> {
        let r = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), angle);
        x.iter()
            .map(|p| (r * Vector3::from(*p) + Vector3::from(t)).into())
            .collect()
    }

    fn canon(d: &kiri_mesh::DiscMesh, x: &[[f64; 3]]) -> CanonicalShape {
        canonical_shape(x, &d.mesh.vertices, &d.mesh.faces, &d.rim, d.center_vertex).unwrap()
    }

    fn max_diff(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
        a.iter()
            .zip(b)
            .flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k]).abs()))
            .fold(0.0, f64::max)
    }

    /// Rotated and translated copies of a state (one turned upside down) have the same
    /// canonical positions and displacements, to 1e-9 mm.
    #[test]
    fn rigid_copies_map_to_the_same_coordinates() {
        let (d, x) = cap();
        let c = canon(&d, &x);
        for (axis, angle, t) in [
            ([0.3, -0.5, 0.8], 0.7, [12.0, -3.0, 40.0]),
            ([1.0, 0.2, 0.0], 2.9, [-5.0, 7.0, -1.0]),
            ([0.0, 0.0, 1.0], -2.0, [0.0, 0.0, 0.0]),
        ] {
            let m = canon(&d, &moved(&x, axis, angle, t));
            assert!(max_diff(&c.positions, &m.positions) < 1e-9);
            assert!(max_diff(&c.displacements, &m.displacements) < 1e-9);
        }
    }

    /// In the canonical frame the rim's best-fit plane is horizontal (normal ±z to 1e-12),
    /// the centre of mass is the origin, and the apex is above the rim: the cap opens toward
    /// −z. The input cap opened toward −z already and is kept; turned over it is put back.
    #[test]
    fn rim_plane_is_horizontal_and_the_apex_up() {
        let (d, x) = cap();
        for state in [
            x.clone(),
            moved(&x, [1.0, 0.0, 0.0], std::f64::consts::PI, [0.0; 3]),
        ] {
            let c = canon(&d, &state);
            let rim: Vec<[f64; 3]> = d.rim.iter().map(|&i| c.positions[i]).collect();
            let plane = super::super::Plane::fit(&rim).unwrap();
            assert!(
                (plane.normal[2].abs() - 1.0).abs() < 1e-12,
                "{:?}",
                plane.normal
            );
            let rim_z = plane.point[2];
            assert!(c.positions[d.center_vertex][2] > rim_z + 1.0);
            let w = vertex_weights(&d.mesh.vertices, &d.mesh.faces);
            for k in 0..3 {
                let m: f64 = (0..w.len()).map(|i| w[i] * c.positions[i][k]).sum();
                assert!(m.abs() < 1e-9, "centre of mass {k}: {m}");
            }
        }
    }

    /// A state that needs no rigid motion (rim plane already horizontal, apex up, reference
    /// orientation kept) only moves by its centre of mass: the +x material direction stays
    /// +x. A flat sheet moved rigidly, or turned over, comes back to the centred reference
    /// with zero displacement.
    #[test]
    fn unrotated_states_keep_their_orientation_and_rigid_motions_vanish() {
        let d = kiri_mesh::disc_mesh(10.0, 2.0, None).unwrap();
        let bowl: Vec<[f64; 3]> = d
            .mesh
            .vertices
            .iter()
            .map(|&[x, y]| [x, y, -0.03 * (x * x + y * y)])
            .collect();
        let c = canon(&d, &bowl);
        let w = vertex_weights(&d.mesh.vertices, &d.mesh.faces);
        let total: f64 = w.iter().sum();
        let com: Vec<f64> = (0..3)
            .map(|k| (0..w.len()).map(|i| w[i] * bowl[i][k]).sum::<f64>() / total)
            .collect();
        let shifted: Vec<[f64; 3]> = bowl
            .iter()
            .map(|p| [p[0] - com[0], p[1] - com[1], p[2] - com[2]])
            .collect();
        assert!(max_diff(&c.positions, &shifted) < 1e-9);
        let flat: Vec<[f64; 3]> = d.mesh.vertices.iter().map(|&[x, y]| [x, y, 0.0]).collect();
        let centred: Vec<[f64; 3]> = flat
            .iter()
            .map(|p| [p[0] - com[0], p[1] - com[1], 0.0])
            .collect();
        for (axis, angle) in [
            ([0.2, 0.9, -0.4], 1.1),
            ([0.0, 1.0, 0.0], std::f64::consts::PI),
        ] {
            let c = canon(&d, &moved(&flat, axis, angle, [3.0, -4.0, 5.0]));
            assert!(max_diff(&c.positions, &centred) < 1e-9);
            assert!(max_diff(&c.displacements, &vec![[0.0; 3]; flat.len()]) < 1e-9);
        }
    }
}
