//! Checks of a command's input made before any work: a failure is a [`BadInput`] (exit
//! status 2, nothing written).

use super::design::BadInput;

/// Wraps any error found while reading or checking input as [`BadInput`].
pub fn bad(e: impl std::fmt::Display) -> anyhow::Error {
    BadInput(e.to_string()).into()
}
