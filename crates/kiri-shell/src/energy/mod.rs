//! The shell energy: layer laws (through-thickness integration), the per-face material
//! law in the strain measures (St Venant–Kirchhoff quadratic or neo-Hookean quadrature), the mid-edge bending kinematics of a face, and the sum over
//! the mesh; [`lifted`] writes the same energy in a one-ring chart for the Newton system.

pub mod contact_barrier;
pub mod contact_pairs;
pub mod face_law;
pub mod face_quadratic;
pub mod layer_law;
pub mod lifted;
pub mod midedge_face;
pub mod neo_hookean;
pub mod shell;

#[cfg(test)]
mod derivative_checks;
