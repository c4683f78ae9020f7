//! Why an artifact could not be made.

use std::path::PathBuf;

use thiserror::Error;

/// An artifact that could not be rendered or written.
#[derive(Debug, Error)]
pub enum ArtifactError {
    /// Writing a file (or creating its directory) failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The input is inconsistent (e.g. a face index beyond the vertices, one distance per
    /// vertex missing, a cut pattern whose gaps overlap).
    #[error("invalid artifact input: {0}")]
    InvalidData(String),
    /// Drawing or encoding a picture failed.
    #[error("cannot draw {picture}: {reason}")]
    Plot {
        /// The picture's file name.
        picture: String,
        /// What plotters or the PNG encoder reported.
        reason: String,
    },
}

impl ArtifactError {
    /// An [`ArtifactError::Io`] for `path`.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> ArtifactError {
        ArtifactError::Io {
            path: path.into(),
            source,
        }
    }
}
