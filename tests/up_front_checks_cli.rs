//! Settings and output folders are checked before any work, with a message naming what is
//! wrong; a failed run leaves no other run's shape files beside its summary.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use kiri_design_e2e::{kiri_design, scratch_dir};

fn run(args: &[&str]) -> (Output, Duration) {
    // The binary first: building it (when stale) is not the command's time.
    let bin = kiri_design();
    let t = Instant::now();
    let o = Command::new(bin)
        .args(args)
        .output()
        .expect("running kiri-design");
    (o, t.elapsed())
}

/// The command fails at once (well before any solve of its fine mesh could end), says
/// `needle`, and does not panic.
fn fails_up_front(args: &[&str], needle: &str) {
    let (o, took) = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} should fail");
    assert!(
        err.contains(needle),
        "{args:?}: stderr lacks '{needle}': {err}"
    );
    assert!(!err.contains("panicked"), "{args:?}: panic: {err}");
    assert!(
        took < Duration::from_secs(10),
        "{args:?}: failed only after {took:?}"
    );
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// A paper-disc design on a fine mesh: any solve of it takes far longer than the checks.
const FINE: &str = r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1,
    "pattern":{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4},"mesh":{"edge_mm":0.3}}"#;

#[test]
fn bad_settings_are_rejected_before_any_solve() {
    let dir = scratch_dir("up_front_settings");
    let fine = write(&dir, "fine.json", FINE);
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    // Solver settings in the design file.
    let bad_tol = write(
        &dir,
        "bad_tol.json",
        &FINE.replace(r#""mesh""#, r#""solver":{"newton":{"rel_tol":-1}},"mesh""#),
    );
    fails_up_front(
        &["simulate", "--design", &bad_tol, "--out", out],
        "solver.newton.rel_tol",
    );
    let typo = write(
        &dir,
        "typo.json",
        &FINE.replace(r#""mesh""#, r#""solver":{"newton":{"rel_tl":1e-6}},"mesh""#),
    );
    fails_up_front(
        &["simulate", "--design", &typo, "--out", out],
        "unknown field `rel_tl`",
    );
    let growth = write(
        &dir,
        "growth.json",
        &FINE.replace(
            r#""mesh""#,
            r#""solver":{"continuation":{"growth":0.5}},"mesh""#,
        ),
    );
    fails_up_front(
        &["simulate", "--design", &growth, "--out", out],
        "solver.continuation.growth",
    );
    // branches: rim wavenumbers, multi-start values off the grid (of 1.0, 1.05, …, 1.2), no
    // interval.
    let branches = |extra: &[&str], needle: &str| {
        let mut args = vec![
            "branches", "--design", &fine, "--from", "1.0", "--to", "1.2", "--out", out,
        ];
        args.extend_from_slice(extra);
        fails_up_front(&args, needle);
    };
    branches(&["--intervals", "4", "--modes", "0,1"], "rim wavenumber 0");
    branches(&["--intervals", "4", "--modes", "2,9"], "rim wavenumber 9");
    branches(
        &["--intervals", "4", "--at", "1.17"],
        "1.17 is not a grid point",
    );
    branches(&["--intervals", "0"], "at least one interval");
    assert!(
        !Path::new(out).exists(),
        "a rejected run created its output folder"
    );
    // critical: a bound below the stress-free load.
    fails_up_front(
        &[
            "critical", "--design", &fine, "--param", "lambda", "--max", "0.9",
        ],
        "--max",
    );
}

#[test]
fn output_folder_is_checked_before_the_solve() {
    let dir = scratch_dir("up_front_out");
    let fine = write(&dir, "fine.json", FINE);
    // A regular file where a folder must be made.
    let blocker = write(&dir, "blocker", "not a folder");
    let out = format!("{blocker}/result");
    fails_up_front(
        &["simulate", "--design", &fine, "--out", &out],
        "creating output directory",
    );
    fails_up_front(
        &[
            "branches", "--design", &fine, "--from", "1.0", "--to", "1.2", "--out", &out,
        ],
        "creating output directory",
    );
}

#[test]
fn a_failed_run_leaves_no_stale_shapes() {
    let dir = scratch_dir("stale_shapes");
    let out = dir.join("out");
    let out_s = out.to_str().unwrap();
    let good = write(
        &dir,
        "good.json",
        r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.01,
            "mesh":{"edge_mm":2.0}}"#,
    );
    let (o, _) = run(&["simulate", "--design", &good, "--out", out_s, "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("shape.obj").is_file() && out.join("shape.vtk").is_file());
    // The same folder, a run that cannot converge (one Newton iteration allowed).
    let failing = write(
        &dir,
        "failing.json",
        r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1,
            "mesh":{"edge_mm":2.0},
            "solver":{"newton":{"max_iterations":1},
                      "continuation":{"step_iterations":1,"min_step":0.05,"jump_iterations":1}}}"#,
    );
    let (o, _) = run(&["simulate", "--design", &failing, "--out", out_s, "--quiet"]);
    assert!(!o.status.success(), "the run should fail");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["converged"], false);
    assert_eq!(summary["param"], 1.1);
    assert!(
        !out.join("shape.obj").exists(),
        "stale shape.obj beside a failed summary"
    );
    assert!(
        !out.join("shape.vtk").exists(),
        "stale shape.vtk beside a failed summary"
    );
}

/// Issue 21, defects 3 and 6: `branches` and `critical` check their loads against the
/// design's range (λ ≤ 3) as `simulate` checks the design's own, and a mesh estimated to need
/// more memory than the machine has (edge 0.001 mm on R = 20 mm: ~3·10⁹ faces, ~30 TB) is
/// refused naming `--edge-mm`; each exits 2 at once and creates no output folder.
#[test]
fn out_of_range_loads_and_oversized_meshes_exit_2() {
    let dir = scratch_dir("up_front_range");
    let fine = write(&dir, "fine.json", FINE);
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    let exits_2 = |args: &[&str], needle: &str| {
        fails_up_front(args, needle);
        let (o, _) = run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    };
    let base = ["branches", "--design", &fine, "--out", out];
    exits_2(
        &[&base[..], &["--from", "1.0", "--to", "3.5"]].concat(),
        "--to lambda = 3.5",
    );
    exits_2(
        &[&base[..], &["--from", "3.2", "--to", "3.5"]].concat(),
        "--from lambda = 3.2",
    );
    exits_2(
        &[
            "critical", "--design", &fine, "--param", "lambda", "--max", "4",
        ],
        "--max lambda = 4",
    );
    exits_2(
        &[
            "simulate", "--design", &fine, "--lambda", "3.01", "--out", out,
        ],
        "beyond the model's range",
    );
    let tiny = ["--edge-mm", "0.001"];
    exits_2(
        &[&["simulate", "--design", &fine, "--out", out][..], &tiny].concat(),
        "--edge-mm",
    );
    exits_2(
        &[&base[..], &["--from", "1.0", "--to", "1.2"], &tiny].concat(),
        "--allow-large-mesh",
    );
    exits_2(
        &[
            &["critical", "--design", &fine, "--param", "lambda"][..],
            &tiny,
        ]
        .concat(),
        "mesh too large",
    );
    assert!(
        !Path::new(out).exists(),
        "a rejected run created its output folder"
    );
}
