//! Helpers shared by the end-to-end tests: building and locating the `kiri-design` binary.

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

/// Path of the `kiri-design` binary, built once (same profile as the tests) on first use.
pub fn kiri_design() -> PathBuf {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let release = !cfg!(debug_assertions);
        let mut cmd = Command::new(&cargo);
        cmd.current_dir(&root)
            .args(["build", "-q", "-p", "kiri-cli", "--bin", "kiri-design"]);
        if release {
            cmd.arg("--release");
        }
        let status = cmd.status().expect("running cargo build for kiri-design");
        assert!(status.success(), "building kiri-design failed");
        let target = std::env::var("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|_| root.join("target"));
        target
            .join(if release { "release" } else { "debug" })
            .join("kiri-design")
    })
    .clone()
}

/// A fresh, empty scratch directory under the target directory.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join("e2e-scratch")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("creating scratch dir");
    dir
}

/// Runs `kiri-design` with `args` and returns its output.
pub fn run(args: &[&str]) -> std::process::Output {
    Command::new(kiri_design())
        .args(args)
        .output()
        .expect("running kiri-design")
}

/// The repository's root (where `targets/` and `README.md` are).
pub fn root() -> &'static std::path::Path {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A triangle mesh with per-vertex vectors, as `kiri-design` writes it in legacy VTK.
pub struct VtkShape {
    /// Vertex positions (mm).
    pub points: Vec<[f64; 3]>,
    /// Triangles (vertex indices).
    pub faces: Vec<[usize; 3]>,
    /// The `displacement_mm` vectors, one per vertex (mm).
    pub displacement: Vec<[f64; 3]>,
}

/// Reads the points, triangles and `displacement_mm` of a `shape.vtk` (panics on anything
/// else: it is a test helper).
pub fn read_vtk_shape(path: &std::path::Path) -> VtkShape {
    let text = std::fs::read_to_string(path).expect("reading shape.vtk");
    let mut lines = text.lines();
    let numbers = |line: &str| -> Vec<f64> {
        line.split_whitespace()
            .map(|t| t.parse().expect("a number"))
            .collect()
    };
    let (mut points, mut faces, mut displacement) = (Vec::new(), Vec::new(), Vec::new());
    while let Some(line) = lines.next() {
        let head: Vec<&str> = line.split_whitespace().collect();
        match head.as_slice() {
            ["POINTS", n, ..] => {
                for _ in 0..n.parse::<usize>().unwrap() {
                    let v = numbers(lines.next().unwrap());
                    points.push([v[0], v[1], v[2]]);
                }
            }
            ["POLYGONS", n, ..] => {
                for _ in 0..n.parse::<usize>().unwrap() {
                    let v = numbers(lines.next().unwrap());
                    assert_eq!(v[0], 3.0, "triangles only");
                    faces.push([v[1] as usize, v[2] as usize, v[3] as usize]);
                }
            }
            ["VECTORS", "displacement_mm", ..] => {
                for _ in 0..points.len() {
                    let v = numbers(lines.next().unwrap());
                    displacement.push([v[0], v[1], v[2]]);
                }
            }
            _ => {}
        }
    }
    VtkShape {
        points,
        faces,
        displacement,
    }
}
