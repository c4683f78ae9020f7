//! The shell energy: layer laws (through-thickness integration), the per-face quadratic
//! in the strain measures, the mid-edge bending kinematics of a face, and the sum over
//! the mesh.

pub mod face_quadratic;
pub mod layer_law;
pub mod midedge_face;
pub mod shell;

#[cfg(test)]
mod derivative_checks;
