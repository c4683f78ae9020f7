//! Checks of a command's input made before any work: a failure is a [`BadInput`] (exit
//! status 2, nothing written).

use kiri_shell::design::Design;

use super::design::BadInput;

/// Wraps any error found while reading or checking input as [`BadInput`].
pub fn bad(e: impl std::fmt::Display) -> anyhow::Error {
    BadInput(e.to_string()).into()
}

/// Checks that `design` is valid at every load value in `values` (λ in [1, 3] for a
/// bilayer, any finite κ0 for a uniform layer; the same rule `simulate` applies to the
/// design's own load), naming `option` in the message.
pub fn check_loads(design: &Design, option: &str, values: &[f64]) -> Result<(), BadInput> {
    for &v in values {
        let mut d = design.clone();
        d.set_param(v);
        d.validate()
            .map_err(|e| BadInput(format!("{option} {} = {v}: {e}", design.param_name())))?;
    }
    Ok(())
}
