//! Error type shared by the analysis routines.

use thiserror::Error;

/// Why an analysis quantity (plane, height, rim modes) could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AnalysisError {
    /// Fewer points/samples were given than the computation needs.
    #[error("need at least {needed} points, got {got}")]
    TooFewPoints {
        /// Minimum number of points required.
        needed: usize,
        /// Number of points supplied.
        got: usize,
    },
    /// An input coordinate, sample value or parameter was NaN or infinite.
    #[error("non-finite input: {what}")]
    NonFinite {
        /// Which input was non-finite.
        what: &'static str,
    },
    /// The points are (numerically) collinear or coincident, so no unique plane exists.
    #[error("point set is degenerate (collinear or coincident): no unique best-fit plane")]
    DegeneratePointSet,
    /// A vertex index lies outside the position array.
    #[error("vertex index {index} out of range for {len} vertices")]
    IndexOutOfRange {
        /// The offending vertex index.
        index: usize,
        /// Number of vertices available.
        len: usize,
    },
    /// Two arrays that must have equal length do not.
    #[error("length mismatch: {what} ({left} vs {right})")]
    LengthMismatch {
        /// Which arrays disagree.
        what: &'static str,
        /// Length of the first array.
        left: usize,
        /// Length of the second array.
        right: usize,
    },
    /// The disc radius (mm) is not strictly positive.
    #[error("disc radius must be > 0 mm, got {0}")]
    InvalidRadius(f64),
    /// A rim vertex coincides with the centre in the reference configuration, so its
    /// reference polar angle is undefined.
    #[error("rim vertex {0} coincides with the centre in the reference configuration")]
    RimVertexAtCentre(usize),
}
