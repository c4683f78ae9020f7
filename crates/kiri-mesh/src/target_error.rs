//! Why a target surface file was rejected.

use thiserror::Error;

/// A target file that cannot serve as a design target, with the problem named.
///
/// `path` is the file as given (or `"target"` for a surface built in memory). Coordinates in
/// messages are in the file's units (mm).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TargetError {
    /// The file does not exist or cannot be read.
    #[error("{path}: cannot read the target file: {reason}")]
    Unreadable {
        /// The file.
        path: String,
        /// The operating system's reason (e.g. "file not found").
        reason: String,
    },

    /// The file is not valid OBJ text.
    #[error("{path}: not a valid OBJ file: {reason}")]
    Parse {
        /// The file.
        path: String,
        /// What the parser rejected.
        reason: String,
    },

    /// A face refers to a vertex the file does not define.
    #[error(
        "{path}:{line}: face refers to vertex {index}, but the file defines vertices 1..={vertices}"
    )]
    IndexOutOfRange {
        /// The file.
        path: String,
        /// 1-based line of the face.
        line: usize,
        /// The index as written (1-based; negative is relative).
        index: i64,
        /// Number of vertices (`v` lines) in the file.
        vertices: usize,
    },

    /// Nothing in the file: no vertices, no elements.
    #[error("{path}: the target file is empty (no vertices, no faces)")]
    Empty {
        /// The file.
        path: String,
    },

    /// The file holds no triangles or polygons, only vertices, points or lines.
    #[error(
        "{path}: not a surface: no faces (triangles or polygons) — the file has {vertices} \
         vertices, {points} point and {lines} line elements"
    )]
    NotASurface {
        /// The file.
        path: String,
        /// Number of vertices (`v` lines).
        vertices: usize,
        /// Number of point elements (`p`, or `f`/`l` with one vertex).
        points: usize,
        /// Number of line elements (`l`, or `f` with two vertices).
        lines: usize,
    },

    /// A face uses a vertex with a NaN or infinite coordinate.
    #[error("{path}: vertex ({x}, {y}, {z}) has a non-finite coordinate")]
    NonFinite {
        /// The file.
        path: String,
        /// x (mm).
        x: f64,
        /// y (mm).
        y: f64,
        /// z (mm).
        z: f64,
    },

    /// Triangles of (numerically) zero area: repeated or collinear corners.
    #[error(
        "{path}: {count} zero-area (degenerate) triangle(s), the first with corners {first:?} \
         (area {area_mm2:e} mm²)"
    )]
    DegenerateFace {
        /// The file.
        path: String,
        /// How many triangles are degenerate.
        count: usize,
        /// Corners of the first one (mm).
        first: [[f64; 3]; 3],
        /// Its area (mm²).
        area_mm2: f64,
    },

    /// An edge shared by more than two triangles.
    #[error(
        "{path}: non-manifold edge from {a:?} to {b:?}: shared by {faces} triangles \
         (a surface edge has one or two)"
    )]
    NonManifoldEdge {
        /// The file.
        path: String,
        /// One end of the edge (mm).
        a: [f64; 3],
        /// The other end (mm).
        b: [f64; 3],
        /// Number of triangles on it.
        faces: usize,
    },

    /// The triangles form several separate pieces (pieces touching only at a vertex count
    /// as separate).
    #[error(
        "{path}: not one connected surface: {components} separate pieces of {sizes:?} \
         triangles (the largest first; pieces meeting only at a vertex count as separate)"
    )]
    Disconnected {
        /// The file.
        path: String,
        /// Number of pieces.
        components: usize,
        /// Triangles per piece, largest first (at most 5 listed).
        sizes: Vec<usize>,
    },
}
