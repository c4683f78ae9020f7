//! Disc meshes conforming to kirigami cuts, mesh topology, OBJ/VTK output.
//!
//! All lengths are in mm, angles in radians. Meshes live in the flat reference plane
//! with counter-clockwise faces seen from +z.
//!
//! Meshing uses spade's constrained Delaunay triangulation with Delaunay refinement
//! (minimum angle [`ANGLE_LIMIT_DEG`], area bound calibrated so the mean edge length is close
//! to the requested edge). Boundaries and cut lines are pre-split into segments of about the
//! requested edge length and refinement never splits them, so rim vertices lie exactly on
//! the circle and faces never straddle a cut.

mod atomic;
mod disc;
mod error;
mod grading;
mod io_check;
mod io_obj;
mod io_vtk;
mod refine;
mod strip;
mod topology;
mod trimesh;
mod validate;

pub use atomic::write_atomic;
pub use disc::{disc_mesh, DiscMesh, WedgeCuts};
pub use error::MeshError;
pub use io_obj::write_obj;
pub use io_vtk::write_vtk;
pub use refine::{ANGLE_LIMIT_DEG, MAX_FACES};
pub use strip::strip_mesh;
pub use topology::Topology;
pub use trimesh::TriMesh;
