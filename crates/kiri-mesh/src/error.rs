//! Error type for mesh generation, validation and topology.

use thiserror::Error;

/// Everything that can go wrong while building or analysing a mesh.
///
/// Lengths in messages are in mm, angles in radians.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MeshError {
    /// A scalar input parameter is out of range (not finite, not positive, ...).
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name as in the function signature.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// Why it was rejected.
        reason: String,
    },

    /// The wedge cuts are inconsistent with each other or with the disc.
    #[error("invalid wedge cuts: {0}")]
    InvalidCuts(String),

    /// A geometric feature (gap, petal, gap depth) is too small for the requested edge length.
    #[error("feature too small for edge length {edge_mm} mm: {what}")]
    FeatureTooSmall {
        /// Requested target edge length (mm).
        edge_mm: f64,
        /// Description of the feature and its size.
        what: String,
    },

    /// The requested edge length would produce more faces than the hard limit.
    #[error(
        "edge length {edge_mm} mm would give about {estimated_faces} faces, \
         more than the limit of {limit}; use a larger edge length"
    )]
    TooManyFaces {
        /// Requested target edge length (mm).
        edge_mm: f64,
        /// Estimated number of faces.
        estimated_faces: usize,
        /// The hard limit on the number of faces.
        limit: usize,
    },

    /// The constrained Delaunay triangulation or its refinement failed.
    #[error("triangulation failed: {0}")]
    Triangulation(String),

    /// The mesh is malformed (index out of range, repeated vertex in a face, non-finite coordinate...).
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),

    /// More than two faces share an edge.
    #[error("non-manifold edge ({a}, {b}): shared by {count} faces")]
    NonManifoldEdge {
        /// Smaller vertex index of the edge.
        a: usize,
        /// Larger vertex index of the edge.
        b: usize,
        /// Number of faces using it.
        count: usize,
    },

    /// Two faces traverse their shared edge in the same direction.
    #[error("inconsistent orientation: faces {f0} and {f1} traverse edge ({a}, {b}) in the same direction")]
    InconsistentOrientation {
        /// Smaller vertex index of the edge.
        a: usize,
        /// Larger vertex index of the edge.
        b: usize,
        /// First face.
        f0: usize,
        /// Second face.
        f1: usize,
    },

    /// A target surface was rejected (see [`crate::TargetError`]).
    #[error(transparent)]
    Target(#[from] crate::target_error::TargetError),

    /// The boundary is not a single simple loop.
    #[error("boundary is not a single simple loop: {0}")]
    Boundary(String),
}
