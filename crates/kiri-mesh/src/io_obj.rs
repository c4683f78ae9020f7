//! Wavefront OBJ output.

use std::fmt::Write as _;
use std::io;
use std::path::Path;

use crate::atomic::write_atomic;
use crate::io_check::check_geometry;

/// Writes a triangle mesh as Wavefront OBJ: one `v x y z` line per position (mm, 9 decimals)
/// and one `f i j k` line per face (1-based indices). Written atomically via [`write_atomic`].
///
/// Errors (`InvalidInput`) on non-finite positions or out-of-range face indices.
pub fn write_obj(path: &Path, positions: &[[f64; 3]], faces: &[[usize; 3]]) -> io::Result<()> {
    check_geometry(positions, faces)?;
    write_atomic(path, obj_string(positions, faces).as_bytes())
}

/// The OBJ text written by [`write_obj`].
fn obj_string(positions: &[[f64; 3]], faces: &[[usize; 3]]) -> String {
    let mut s = String::with_capacity(40 * positions.len() + 24 * faces.len() + 64);
    s.push_str("# kiri-mesh OBJ, units mm\n");
    for p in positions {
        let _ = writeln!(s, "v {:.9} {:.9} {:.9}", p[0], p[1], p[2]);
    }
    for f in faces {
        let _ = writeln!(s, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obj_round_trip() {
        let d = std::env::temp_dir().join(format!("kiri-mesh-obj-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join("m.obj");
        let pos = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.5], [0.0, 1.0, -0.25]];
        write_obj(&p, &pos, &[[0, 1, 2]]).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let v: Vec<Vec<f64>> = text
            .lines()
            .filter(|l| l.starts_with("v "))
            .map(|l| l[2..].split(' ').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(v.len(), 3);
        assert_eq!(v[2], vec![0.0, 1.0, -0.25]);
        let f: Vec<&str> = text.lines().filter(|l| l.starts_with("f ")).collect();
        assert_eq!(f, vec!["f 1 2 3"]);
        assert!(write_obj(&p, &pos, &[[0, 1, 3]]).is_err());
        assert!(write_obj(&p, &[[f64::NAN, 0.0, 0.0]], &[]).is_err());
        let names: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
        assert_eq!(names.len(), 1, "no temporary file left behind");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
