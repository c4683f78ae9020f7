//! Disc meshes conforming to kirigami cuts, mesh topology, OBJ/VTK output.
//!
//! All lengths are in mm, angles in radians. Meshes live in the flat reference plane
//! with counter-clockwise faces seen from +z.
//!
//! # How the meshes are made
//!
//! spade's constrained Delaunay triangulation plus Delaunay refinement (minimum angle
//! [`ANGLE_LIMIT_DEG`]; maximum area `1.46·(√3/4)·h²`, calibrated so that the mean edge length
//! is within about 1 % of the requested `h` for R = 20 mm, h = 0.4–2 mm).
//!
//! Rim, gap sides and inner arcs are input constraint segments, pre-split to about `h`, and
//! refinement runs with `keep_constraint_edges`, so spade **never inserts a vertex on a
//! constraint segment**. Consequences:
//! - every rim vertex is exactly `R·(cos θ, sin θ)` — no off-circle chord midpoints; the disc
//!   is the inscribed polygon, whose area falls short of πR² by a relative `≈ (L/R)²/6` for
//!   chord length L (4e-4 at h = 1 mm, R = 20 mm);
//! - inner-arc vertices are exactly on the circle of radius r̄R and gap-side vertices exactly
//!   on their rays, so every face lies entirely inside or outside a gap;
//! - near narrow features (thin petals or gaps close to a small inner radius) the gap sides
//!   are graded (segments ≈ the local channel width) and inner-arc segments are limited to the
//!   narrowest channel at r̄R, so no slivers form against the unsplittable segments; such
//!   meshes have more faces than the uniform estimate.
//!
//! The output is deterministic: input points are inserted one by one in a fixed order,
//! spade's refinement is driven by queues (its hash maps are only looked up, never iterated),
//! and vertices/faces are read out in spade's storage order.

#![warn(missing_docs)]

mod atomic;
mod bvh;
mod coverage;
mod cuts;
mod cyclic;
mod disc;
mod disc_layout;
mod ears;
mod error;
mod grading;
mod io_check;
mod io_obj;
mod io_vtk;
mod refine;
mod self_intersection;
mod strip;
mod target;
mod target_check;
mod target_error;
mod target_load;
mod target_revolution;
mod topology;
mod trimesh;
mod validate;

pub use atomic::write_atomic;
pub use bvh::{Aabb, Bvh, ClosestHit, LEAF_SIZE};
pub use cuts::WedgeCuts;
pub use cyclic::{cyclic_disc_mesh, CyclicDiscMesh};
pub use disc::{disc_mesh, DiscMesh};
pub use error::MeshError;
pub use io_obj::write_obj;
pub use io_vtk::{write_vtk, write_vtk_fields};
pub use refine::{ANGLE_LIMIT_DEG, MAX_FACES};
pub use self_intersection::{
    self_intersections, triangles_intersect, SelfIntersection, FAR_ON_SHEET_EDGES,
};
pub use strip::strip_mesh;
pub use target::{closest_point, closest_point_on_triangle, TargetSurface, TriangleIndex};
pub use target_check::DEGENERATE_AREA_RATIO;
pub use target_error::TargetError;
pub use topology::Topology;
pub use trimesh::TriMesh;
