//! Reading a target surface from an OBJ file (parsed by tobj), naming what is wrong with it.

use std::io::{BufReader, ErrorKind};
use std::path::Path;

use crate::target::TargetSurface;
use crate::target_error::TargetError;

/// What the text says before tobj parses it: counts of elements, and its faces' lines only.
struct Scan {
    vertices: usize,
    points: usize,
    lines: usize,
    faces: usize,
    /// The text without `p` and `l` elements (tobj would read an `l` of three vertices as a
    /// polygon), without texture coordinates and normals (`vt`, `vn`, `vp`), and with each
    /// face's corners cut to their vertex index (`f 1/2/3 …` → `f 1 …`): only positions are
    /// used, and tobj overflows on a texture index far out of range (found by fuzzing).
    surface_text: String,
}

/// Counts the elements and checks every face's vertex indices against the `v` lines, so an
/// out-of-range index is reported with its line (tobj only says "out of bounds").
fn scan(path: &str, text: &str) -> Result<Scan, TargetError> {
    let is = |line: &str, tag: &str| line.split_whitespace().next() == Some(tag);
    let total_vertices = text.lines().filter(|l| is(l, "v")).count();
    let mut s = Scan {
        vertices: 0,
        points: 0,
        lines: 0,
        faces: 0,
        surface_text: String::with_capacity(text.len()),
    };
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let xyz: Vec<Option<f64>> = words.take(3).map(|w| w.parse().ok()).collect();
                if xyz.len() < 3 || xyz.contains(&None) {
                    return Err(TargetError::Parse {
                        path: path.to_string(),
                        reason: format!(
                            "line {}: a vertex needs three numbers x y z, got `{}`",
                            n + 1,
                            line.trim()
                        ),
                    });
                }
                s.vertices += 1;
            }
            Some("p") => {
                s.points += words.count();
                continue;
            }
            Some("l") => {
                s.lines += 1;
                continue;
            }
            Some("vt" | "vn" | "vp") => continue,
            Some("f") => {
                let corners: Vec<&str> = words.collect();
                match corners.len() {
                    0 => {}
                    1 => s.points += 1,
                    2 => s.lines += 1,
                    _ => s.faces += 1,
                }
                s.surface_text.push('f');
                for c in corners {
                    let Ok(index) = c.split('/').next().unwrap_or("").parse::<i64>() else {
                        return Err(TargetError::Parse {
                            path: path.to_string(),
                            reason: format!(
                                "line {}: face corner `{c}` does not start with a vertex index",
                                n + 1
                            ),
                        });
                    };
                    // Positive indices may refer ahead; negative ones count back from here.
                    let ok = if index > 0 {
                        index as u64 <= total_vertices as u64
                    } else {
                        index < 0 && index.unsigned_abs() <= s.vertices as u64
                    };
                    if !ok {
                        return Err(TargetError::IndexOutOfRange {
                            path: path.to_string(),
                            line: n + 1,
                            index,
                            vertices: total_vertices,
                        });
                    }
                    s.surface_text.push_str(&format!(" {index}"));
                }
                s.surface_text.push('\n');
                continue;
            }
            _ => {}
        }
        s.surface_text.push_str(line);
        s.surface_text.push('\n');
    }
    Ok(s)
}

/// Loads and checks the target OBJ at `path` (see [`TargetSurface::load_obj`]).
pub(crate) fn load_obj(path: &Path) -> Result<TargetSurface, TargetError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| TargetError::Unreadable {
        path: name.clone(),
        reason: match e.kind() {
            ErrorKind::NotFound => "file not found".to_string(),
            ErrorKind::IsADirectory => "it is a directory".to_string(),
            _ => e.to_string(),
        },
    })?;
    parse_obj(&bytes, &name)
}

/// Parses and checks the bytes of an OBJ file (see [`TargetSurface::parse_obj`]).
pub(crate) fn parse_obj(bytes: &[u8], name: &str) -> Result<TargetSurface, TargetError> {
    let name = name.to_string();
    let text = std::str::from_utf8(bytes).map_err(|e| TargetError::Parse {
        path: name.clone(),
        reason: format!("not UTF-8 text (byte {})", e.valid_up_to()),
    })?;
    let s = scan(&name, text)?;
    if s.vertices == 0 && s.points == 0 && s.lines == 0 && s.faces == 0 {
        return Err(TargetError::Empty { path: name });
    }
    if s.faces == 0 {
        return Err(TargetError::NotASurface {
            path: name,
            vertices: s.vertices,
            points: s.points,
            lines: s.lines,
        });
    }
    // tobj's optional features add fields to LoadOptions; keep the default for those.
    #[allow(clippy::needless_update)]
    let opts = tobj::LoadOptions {
        triangulate: false,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    // Materials are not needed: never open the files an `mtllib` names.
    let (models, _) = tobj::load_obj_buf(
        &mut BufReader::new(s.surface_text.as_bytes()),
        &opts,
        |_| Ok(Default::default()),
    )
    .map_err(|e| TargetError::Parse {
        path: name.clone(),
        reason: e.to_string(),
    })?;

    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    for m in models {
        let base = vertices.len();
        vertices.extend(m.mesh.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
        let idx = &m.mesh.indices;
        let corner = |k: usize| base + idx[k] as usize;
        if m.mesh.face_arities.is_empty() {
            // All triangles.
            for k in (0..idx.len() / 3).map(|t| 3 * t) {
                faces.push([corner(k), corner(k + 1), corner(k + 2)]);
            }
        } else {
            // Polygons: fan from the first corner (as tobj's own triangulation does).
            let mut start = 0usize;
            for &arity in &m.mesh.face_arities {
                let arity = arity as usize;
                for j in 1..arity.saturating_sub(1) {
                    faces.push([corner(start), corner(start + j), corner(start + j + 1)]);
                }
                start += arity;
            }
        }
    }
    TargetSurface::from_triangles(vertices, faces, &name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// Writes `text` to a fresh file in a per-test temporary directory.
    fn obj(tag: &str, text: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("kiri-target-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join(format!("{tag}.obj"));
        std::fs::write(&p, text).unwrap();
        p
    }

    fn load(tag: &str, text: &str) -> Result<TargetSurface, TargetError> {
        TargetSurface::load_obj(&obj(tag, text))
    }

    /// A unit square of two triangles (z = 0), as OBJ vertex lines.
    const SQUARE_V: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    #[test]
    fn valid_files_load() {
        let t = load("square", &format!("{SQUARE_V}f 1 2 3\nf 1 3 4\n")).unwrap();
        assert_eq!((t.vertices.len(), t.faces.len()), (4, 2));
        assert!((t.area() - 1.0).abs() < 1e-15);
        // A quad is fan-triangulated; relative indices and v/vt/vn corners are read.
        let t = load(
            "quad",
            &format!("{SQUARE_V}vn 0 0 1\nf -4//1 -3//1 -2//1 -1//1\n"),
        )
        .unwrap();
        assert_eq!(t.faces.len(), 2);
        assert!((t.area() - 1.0).abs() < 1e-15);
        // Two groups sharing an edge through duplicated vertices are merged into one surface,
        // and an unused vertex is dropped.
        let text = "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no b\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
                    v 9 9 9\nf 4 5 6\n";
        let t = load("groups", text).unwrap();
        assert_eq!((t.vertices.len(), t.faces.len()), (4, 2));
        // Points and lines beside faces are ignored; an `l` of three vertices is no face.
        let t = load(
            "mixed",
            &format!("{SQUARE_V}f 1 2 3\nf 1 3 4\nl 1 2 3\np 4\n"),
        )
        .unwrap();
        assert_eq!(t.faces.len(), 2);
    }

    #[test]
    fn texture_and_normal_indices_are_ignored() {
        // Found by `cargo fuzz run obj_target`: a texture index far out of range (`-12` of
        // one `vt`) overflowed inside tobj (a panic with overflow checks on). Only positions
        // are read, so the face is the triangle of its vertex indices.
        let t = TargetSurface::parse_obj(b"v 0 0 0\nv 1 1 0\nv 0 1 0\nf 1 3/-12 2\nvt 2 -1\n", "t")
            .unwrap();
        assert_eq!(t.faces.len(), 1);
        // Malformed or missing texture coordinates and normals do not matter either.
        let t = TargetSurface::parse_obj(
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt x\nvn 0 0\nf 1/9/9 2/-7/-8 3//5\n",
            "t",
        )
        .unwrap();
        assert!((t.area() - 0.5).abs() < 1e-15);
    }

    #[test]
    fn shipped_targets_load() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../targets");
        for name in ["hemisphere.obj", "cap-20mm-45deg.obj", "paraboloid.obj"] {
            let p = dir.join(name);
            if name != "hemisphere.obj" && !p.exists() {
                continue; // generated later by make-target; checked once present
            }
            let t = TargetSurface::load_obj(&p).unwrap_or_else(|e| panic!("{e}"));
            assert!(t.faces.len() > 1000, "{name}");
        }
    }

    #[test]
    fn unreadable_and_empty_files() {
        let missing = std::env::temp_dir().join("kiri-target-no-such-dir/none.obj");
        let e = TargetSurface::load_obj(&missing).unwrap_err();
        assert!(matches!(&e, TargetError::Unreadable { reason, .. } if reason == "file not found"));
        assert!(e.to_string().contains("none.obj"), "{e}");
        let e = TargetSurface::load_obj(&std::env::temp_dir()).unwrap_err();
        assert!(matches!(e, TargetError::Unreadable { .. }), "{e}");
        assert_eq!(
            load("empty", "").unwrap_err(),
            TargetError::Empty {
                path: obj("empty", "").display().to_string()
            }
        );
        assert!(matches!(
            load("comments", "# nothing\n\n").unwrap_err(),
            TargetError::Empty { .. }
        ));
        let binary = obj("binary", "");
        std::fs::write(&binary, [0x76u8, 0x20, 0xff, 0xfe, 0x00]).unwrap();
        let e = TargetSurface::load_obj(&binary).unwrap_err();
        assert!(matches!(e, TargetError::Parse { .. }), "{e}");
        // Malformed lines are named with their line number, before any index check.
        for (tag, text, line) in [
            ("short-vertex", "v 1 2\nf 1 2 3\n", 1),
            ("word-vertex", "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n", 2),
            ("word-face", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 a\n", 4),
        ] {
            let e = load(tag, text).unwrap_err();
            assert!(matches!(e, TargetError::Parse { .. }), "{tag}: {e}");
            let msg = e.to_string();
            assert!(
                msg.contains("OBJ") && msg.contains(&format!("line {line}:")),
                "{msg}"
            );
        }
    }

    #[test]
    fn points_and_lines_are_not_a_surface() {
        let e = load(
            "points",
            &format!("{SQUARE_V}p 1 2 3\nl 1 2\nl 2 3 4\nf 1 2\n"),
        )
        .unwrap_err();
        assert_eq!(
            e,
            TargetError::NotASurface {
                path: obj("points", "").display().to_string(),
                vertices: 4,
                points: 3,
                lines: 3,
            }
        );
        assert!(e.to_string().contains("not a surface"), "{e}");
        let e = load("vertices-only", SQUARE_V).unwrap_err();
        assert!(
            matches!(e, TargetError::NotASurface { vertices: 4, .. }),
            "{e}"
        );
    }

    #[test]
    fn non_finite_coordinates() {
        for (tag, bad) in [("nan", "NaN"), ("inf", "inf"), ("overflow", "1e400")] {
            let text = format!("v 0 0 0\nv 1 0 {bad}\nv 0 1 0\nf 1 2 3\n");
            let e = load(tag, &text).unwrap_err();
            assert!(
                matches!(e, TargetError::NonFinite { x: 1.0, .. }),
                "{tag}: {e}"
            );
            assert!(e.to_string().contains("non-finite"), "{e}");
        }
    }

    #[test]
    fn indices_out_of_range() {
        for (tag, face, index) in [
            ("big", "f 1 2 5", 5),
            ("zero", "f 0 1 2", 0),
            ("neg", "f -1 -2 -5", -5),
        ] {
            let e = load(tag, &format!("{SQUARE_V}f 1 2 3\n{face}\n")).unwrap_err();
            let path = obj(tag, "").display().to_string();
            assert_eq!(
                e,
                TargetError::IndexOutOfRange {
                    path: path.clone(),
                    line: 6,
                    index,
                    vertices: 4
                },
                "{tag}"
            );
            assert!(e.to_string().starts_with(&format!("{path}:6:")), "{e}");
        }
    }

    #[test]
    fn zero_area_triangles() {
        // Collinear corners, and a repeated corner.
        let e = load(
            "collinear",
            "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 4\nf 1 3 2\n",
        )
        .unwrap_err();
        assert!(
            matches!(e, TargetError::DegenerateFace { count: 1, area_mm2, .. } if area_mm2 == 0.0),
            "{e}"
        );
        let e = load(
            "repeated",
            &format!("{SQUARE_V}f 1 2 3\nf 1 3 4\nf 1 3 3\n"),
        )
        .unwrap_err();
        assert!(
            matches!(e, TargetError::DegenerateFace { count: 1, .. }),
            "{e}"
        );
        // Two vertices with the same coordinates merge into one: the face degenerates.
        let e = load("coincident", "v 0 0 0\nv 1 0 0\nv 1 0 0\nf 1 2 3\n").unwrap_err();
        assert!(matches!(e, TargetError::DegenerateFace { .. }), "{e}");
        // A thin but honest sliver (height 1e-6 of its length) is kept.
        load("sliver", "v 0 0 0\nv 1 0 0\nv 0.5 0.000001 0\nf 1 2 3\n").unwrap();
    }

    #[test]
    fn non_manifold_edge() {
        // Three triangles on the edge (0,0,0)–(1,0,0): a "book" of three pages.
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
        let e = load("book", text).unwrap_err();
        assert_eq!(
            e,
            TargetError::NonManifoldEdge {
                path: obj("book", "").display().to_string(),
                a: [0.0, 0.0, 0.0],
                b: [1.0, 0.0, 0.0],
                faces: 3
            }
        );
        assert!(e.to_string().contains("shared by 3 triangles"), "{e}");
    }

    #[test]
    fn separate_pieces_are_not_one_surface() {
        let two = format!("{SQUARE_V}f 1 2 3\nf 1 3 4\nv 5 0 0\nv 6 0 0\nv 5 1 0\nf 5 6 7\n");
        let e = load("two", &two).unwrap_err();
        assert!(
            matches!(&e, TargetError::Disconnected { components: 2, sizes, .. } if sizes == &vec![2, 1]),
            "{e}"
        );
        // A bowtie: two triangles meeting only at a vertex.
        let bowtie = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n";
        let e = load("bowtie", bowtie).unwrap_err();
        assert!(
            matches!(e, TargetError::Disconnected { components: 2, .. }),
            "{e}"
        );
    }

    #[test]
    fn errors_convert_to_mesh_error() {
        let e: crate::MeshError = load("empty2", "").unwrap_err().into();
        assert!(e.to_string().contains("empty"), "{e}");
    }
}
