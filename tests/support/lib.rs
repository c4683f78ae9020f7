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
