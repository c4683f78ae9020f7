//! The mesh size check of every solving command ([`kiri_shell::design::size`]): a refusal
//! is a [`BadInput`] (exit status 2), the large-mesh warning goes to stderr.

use kiri_shell::design::size::{self, SizeEstimate};
use kiri_shell::design::Design;

use super::design::BadInput;

/// Checks the mesh size of `design` before any work ([`size::check_size`]), warns on stderr
/// from [`size::WARN_FACES`] faces, and returns the estimate.
pub fn check_size(design: &Design, allow_large: bool) -> Result<SizeEstimate, BadInput> {
    let e = size::check_size(design, allow_large).map_err(BadInput)?;
    if let Some(w) = size::large_mesh_warning(design, &e) {
        eprintln!("{w}");
    }
    Ok(e)
}
