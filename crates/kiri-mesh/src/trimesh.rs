//! Plain triangle mesh in the flat reference plane.

use crate::error::MeshError;

/// Triangle mesh in the flat reference plane (coordinates in mm).
///
/// Faces are vertex-index triples, counter-clockwise seen from +z.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    /// Vertex positions `[x, y]` (mm).
    pub vertices: Vec<[f64; 2]>,
    /// Faces as indices into `vertices`, counter-clockwise seen from +z.
    pub faces: Vec<[usize; 3]>,
}

impl TriMesh {
    /// Number of vertices.
    pub fn num_vertices(&self) -> usize {
        self.vertices.len()
    }

    /// Number of faces.
    pub fn num_faces(&self) -> usize {
        self.faces.len()
    }

    /// The three corner positions of face `f` (mm). Panics if `f` is out of range.
    pub fn face_points(&self, f: usize) -> [[f64; 2]; 3] {
        self.faces[f].map(|v| self.vertices[v])
    }

    /// Signed area of face `f` (mm², positive when counter-clockwise). Panics if `f` is out of range.
    pub fn signed_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.face_points(f);
        0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    }

    /// Centroid of face `f` (mm). Panics if `f` is out of range.
    pub fn centroid(&self, f: usize) -> [f64; 2] {
        let [a, b, c] = self.face_points(f);
        [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0]
    }

    /// Total signed area of the mesh (mm²).
    pub fn area(&self) -> f64 {
        (0..self.faces.len()).map(|f| self.signed_area(f)).sum()
    }

    /// Smallest interior angle over all faces (degrees); 0 for a degenerate face, 180 for an empty mesh.
    /// Panics on out-of-range indices (call [`TriMesh::validate`] first on untrusted input).
    pub fn min_angle_deg(&self) -> f64 {
        let mut min = 180.0_f64;
        for f in 0..self.faces.len() {
            for angle in face_angles(self.face_points(f)) {
                min = min.min(angle.to_degrees());
            }
        }
        min
    }

    /// Embeds the flat mesh in 3D at height z = 0 (mm), e.g. for [`crate::write_obj`].
    pub fn positions_3d(&self) -> Vec<[f64; 3]> {
        self.vertices.iter().map(|p| [p[0], p[1], 0.0]).collect()
    }

    /// Checks that coordinates are finite, indices are in range, no face repeats a vertex and
    /// every face has strictly positive (counter-clockwise) area.
    pub fn validate(&self) -> Result<(), MeshError> {
        if let Some(i) = self
            .vertices
            .iter()
            .position(|p| !p[0].is_finite() || !p[1].is_finite())
        {
            return Err(MeshError::InvalidMesh(format!(
                "vertex {i} has a non-finite coordinate {:?}",
                self.vertices[i]
            )));
        }
        validate_indices(&self.faces, self.vertices.len())?;
        for f in 0..self.faces.len() {
            let area = self.signed_area(f);
            if area.is_nan() || area <= 0.0 {
                return Err(MeshError::InvalidMesh(format!(
                    "face {f} {:?} has non-positive signed area {area} mm² (must be counter-clockwise)",
                    self.faces[f]
                )));
            }
        }
        Ok(())
    }
}

/// Checks that every index is `< num_vertices` and that no face repeats a vertex.
pub(crate) fn validate_indices(faces: &[[usize; 3]], num_vertices: usize) -> Result<(), MeshError> {
    for (f, face) in faces.iter().enumerate() {
        if let Some(&v) = face.iter().find(|&&v| v >= num_vertices) {
            return Err(MeshError::InvalidMesh(format!(
                "face {f} {face:?} refers to vertex {v}, but there are only {num_vertices} vertices"
            )));
        }
        if face[0] == face[1] || face[1] == face[2] || face[0] == face[2] {
            return Err(MeshError::InvalidMesh(format!(
                "face {f} {face:?} repeats a vertex"
            )));
        }
    }
    Ok(())
}

/// Interior angles (radians) of a triangle at its three corners.
fn face_angles(p: [[f64; 2]; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (j, slot) in out.iter_mut().enumerate() {
        let a = p[j];
        let b = p[(j + 1) % 3];
        let c = p[(j + 2) % 3];
        let u = [b[0] - a[0], b[1] - a[1]];
        let v = [c[0] - a[0], c[1] - a[1]];
        let cross = u[0] * v[1] - u[1] * v[0];
        let dot = u[0] * v[0] + u[1] * v[1];
        *slot = cross.abs().atan2(dot);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> TriMesh {
        TriMesh {
            vertices: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            faces: vec![[0, 1, 2], [0, 2, 3]],
        }
    }

    #[test]
    fn area_centroid_angles() {
        let m = square();
        assert!((m.area() - 1.0).abs() < 1e-15);
        let c = m.centroid(0);
        assert!((c[0] - 2.0 / 3.0).abs() < 1e-15 && (c[1] - 1.0 / 3.0).abs() < 1e-15);
        assert!((m.min_angle_deg() - 45.0).abs() < 1e-12);
        assert!(m.validate().is_ok());
        assert_eq!(m.positions_3d()[2], [1.0, 1.0, 0.0]);
    }

    #[test]
    fn validate_rejects_bad_meshes() {
        let mut m = square();
        m.faces[1] = [0, 3, 2];
        assert!(matches!(m.validate(), Err(MeshError::InvalidMesh(_))));
        let mut m = square();
        m.faces[1] = [0, 2, 7];
        assert!(matches!(m.validate(), Err(MeshError::InvalidMesh(_))));
        let mut m = square();
        m.faces[1] = [0, 2, 2];
        assert!(matches!(m.validate(), Err(MeshError::InvalidMesh(_))));
        let mut m = square();
        m.vertices[3][0] = f64::NAN;
        assert!(matches!(m.validate(), Err(MeshError::InvalidMesh(_))));
    }
}
