//! Checks of scalar input parameters shared by the mesh generators.

use crate::error::MeshError;

/// Rejects a length (mm) that is not finite or not strictly positive.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<(), MeshError> {
    if !(value.is_finite() && value > 0.0) {
        return Err(MeshError::InvalidParameter {
            name,
            value,
            reason: "must be finite and > 0 (mm)".into(),
        });
    }
    Ok(())
}

/// Rejects an edge length (mm) that is not finite, not positive, or larger than `limit_mm`
/// (the smallest dimension of the domain, described by `limit_what`).
pub(crate) fn check_edge(edge_mm: f64, limit_mm: f64, limit_what: &str) -> Result<(), MeshError> {
    check_positive("edge_mm", edge_mm)?;
    if edge_mm > limit_mm {
        return Err(MeshError::InvalidParameter {
            name: "edge_mm",
            value: edge_mm,
            reason: format!("must not exceed {limit_what} ({limit_mm} mm)"),
        });
    }
    Ok(())
}
