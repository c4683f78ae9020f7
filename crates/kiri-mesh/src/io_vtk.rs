//! Legacy ASCII VTK output (opens in ParaView).

use std::fmt::Write as _;
use std::io;
use std::path::Path;

use crate::atomic::write_atomic;
use crate::io_check::{check_geometry, invalid};

/// Writes a triangle mesh as a legacy ASCII VTK file (`# vtk DataFile Version 3.0`,
/// `DATASET POLYDATA`): `POINTS` (mm), `POLYGONS`, then `CELL_DATA` with one `SCALARS` array per
/// entry of `cell_scalars` (one value per face) and `POINT_DATA` with one `VECTORS` array per
/// entry of `point_vectors` (one vector per position). Written atomically via [`write_atomic`].
///
/// `title` is written on the header line (newlines replaced by spaces, cut to 255 bytes).
/// Errors (`InvalidInput`) on non-finite values, out-of-range face indices, arrays of the
/// wrong length, and array names that are empty or contain whitespace.
pub fn write_vtk(
    path: &Path,
    title: &str,
    positions: &[[f64; 3]],
    faces: &[[usize; 3]],
    cell_scalars: &[(&str, &[f64])],
    point_vectors: &[(&str, &[[f64; 3]])],
) -> io::Result<()> {
    write_vtk_fields(
        path,
        title,
        positions,
        faces,
        cell_scalars,
        &[],
        point_vectors,
    )
}

/// As [`write_vtk`], with `POINT_DATA` `SCALARS` arrays too (one value per position), written
/// before the point vectors.
pub fn write_vtk_fields(
    path: &Path,
    title: &str,
    positions: &[[f64; 3]],
    faces: &[[usize; 3]],
    cell_scalars: &[(&str, &[f64])],
    point_scalars: &[(&str, &[f64])],
    point_vectors: &[(&str, &[[f64; 3]])],
) -> io::Result<()> {
    check_geometry(positions, faces)?;
    for (name, values) in point_scalars {
        check_name(name)?;
        if values.len() != positions.len() || values.iter().any(|x| !x.is_finite()) {
            return Err(invalid(format!(
                "point scalar `{name}` needs one finite value per point ({} for {})",
                values.len(),
                positions.len()
            )));
        }
    }
    for (name, values) in cell_scalars {
        check_name(name)?;
        if values.len() != faces.len() {
            return Err(invalid(format!(
                "cell scalar `{name}` has {} values for {} faces",
                values.len(),
                faces.len()
            )));
        }
        if values.iter().any(|x| !x.is_finite()) {
            return Err(invalid(format!(
                "cell scalar `{name}` has a non-finite value"
            )));
        }
    }
    for (name, values) in point_vectors {
        check_name(name)?;
        if values.len() != positions.len() {
            return Err(invalid(format!(
                "point vector `{name}` has {} values for {} points",
                values.len(),
                positions.len()
            )));
        }
        if values.iter().flatten().any(|x| !x.is_finite()) {
            return Err(invalid(format!(
                "point vector `{name}` has a non-finite value"
            )));
        }
    }

    let mut s = String::with_capacity(
        64 * positions.len() * (1 + point_vectors.len())
            + 32 * faces.len() * (1 + cell_scalars.len()),
    );
    let mut title: String = title
        .chars()
        .map(|c| if c == '\n' || c == '\r' { ' ' } else { c })
        .collect();
    while title.len() > 255 {
        title.pop();
    }
    let _ = write!(
        s,
        "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA\nPOINTS {} double\n",
        positions.len()
    );
    for p in positions {
        let _ = writeln!(s, "{:.9} {:.9} {:.9}", p[0], p[1], p[2]);
    }
    let _ = writeln!(s, "POLYGONS {} {}", faces.len(), 4 * faces.len());
    for f in faces {
        let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
    }
    if !cell_scalars.is_empty() {
        let _ = writeln!(s, "CELL_DATA {}", faces.len());
        for (name, values) in cell_scalars {
            let _ = writeln!(s, "SCALARS {name} double 1\nLOOKUP_TABLE default");
            for x in *values {
                let _ = writeln!(s, "{x:.9e}");
            }
        }
    }
    if !point_vectors.is_empty() || !point_scalars.is_empty() {
        let _ = writeln!(s, "POINT_DATA {}", positions.len());
        for (name, values) in point_scalars {
            let _ = writeln!(s, "SCALARS {name} double 1\nLOOKUP_TABLE default");
            for x in *values {
                let _ = writeln!(s, "{x:.9e}");
            }
        }
        for (name, values) in point_vectors {
            let _ = writeln!(s, "VECTORS {name} double");
            for v in *values {
                let _ = writeln!(s, "{:.9e} {:.9e} {:.9e}", v[0], v[1], v[2]);
            }
        }
    }
    write_atomic(path, s.as_bytes())
}

/// VTK array names are single tokens.
fn check_name(name: &str) -> io::Result<()> {
    if name.is_empty() || name.chars().any(char::is_whitespace) {
        return Err(invalid(format!(
            "VTK array name `{name}` must be non-empty and contain no whitespace"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vtk_structure_parses_back() {
        let d = std::env::temp_dir().join(format!("kiri-mesh-vtk-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join("m.vtk");
        let pos = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let faces = [[0, 1, 2], [0, 2, 3]];
        let cov = [1.0, 0.0];
        let energy = [1e-12, 3.5];
        let disp = [[0.0, 0.0, 1e-3]; 4];
        write_vtk(
            &p,
            "test\nmesh",
            &pos,
            &faces,
            &[("coverage", &cov), ("energy", &energy)],
            &[("displacement", &disp)],
        )
        .unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "# vtk DataFile Version 3.0");
        assert_eq!(lines[1], "test mesh");
        assert_eq!(lines[2], "ASCII");
        assert_eq!(lines[3], "DATASET POLYDATA");
        assert_eq!(lines[4], "POINTS 4 double");
        let at = |key: &str| lines.iter().position(|l| l.starts_with(key)).unwrap();
        assert_eq!(at("POLYGONS"), 5 + 4);
        assert_eq!(lines[at("POLYGONS")], "POLYGONS 2 8");
        assert_eq!(lines[at("CELL_DATA")], "CELL_DATA 2");
        assert_eq!(lines[at("POINT_DATA")], "POINT_DATA 4");
        let e = at("SCALARS energy");
        let v: f64 = lines[e + 2].parse().unwrap();
        assert_eq!(v, 1e-12);
        let vec_start = at("VECTORS displacement") + 1;
        assert_eq!(lines.len(), vec_start + 4);
        let dz: f64 = lines[vec_start].split(' ').nth(2).unwrap().parse().unwrap();
        assert_eq!(dz, 1e-3);
        // Bad input is an error.
        assert!(write_vtk(&p, "t", &pos, &faces, &[("bad name", &cov)], &[]).is_err());
        assert!(write_vtk(&p, "t", &pos, &faces, &[("short", &cov[..1])], &[]).is_err());
        assert!(write_vtk(&p, "t", &pos, &faces, &[], &[("v", &disp[..2])]).is_err());
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
