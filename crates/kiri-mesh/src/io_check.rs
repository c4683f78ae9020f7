//! Input checks shared by the mesh writers.

use std::io;

/// An `InvalidInput` I/O error with `msg`.
pub(crate) fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

/// Rejects non-finite positions and faces with out-of-range indices.
pub(crate) fn check_geometry(positions: &[[f64; 3]], faces: &[[usize; 3]]) -> io::Result<()> {
    if let Some(i) = positions
        .iter()
        .position(|p| p.iter().any(|x| !x.is_finite()))
    {
        return Err(invalid(format!(
            "position {i} {:?} is not finite",
            positions[i]
        )));
    }
    let n = positions.len();
    if let Some(f) = faces.iter().position(|f| f.iter().any(|&v| v >= n)) {
        return Err(invalid(format!(
            "face {f} {:?} refers to a vertex >= {n}",
            faces[f]
        )));
    }
    Ok(())
}
