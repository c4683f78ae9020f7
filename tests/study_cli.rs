//! `kiri-design study`: bad arguments are refused before any work with exit status 2 and a
//! message naming the argument; a tiny study runs end to end and merges.

use std::process::Command;

use kiri_design_e2e::{kiri_design, scratch_dir};

/// Exit status 2 at once, stderr names `needle`, no panic, nothing solved.
fn refused(args: &[&str], needle: &str) {
    let bin = kiri_design();
    let t = std::time::Instant::now();
    let o = Command::new(bin).args(args).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(
        err.contains(needle),
        "{args:?}: stderr lacks '{needle}': {err}"
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert!(
        t.elapsed().as_secs_f64() < 10.0,
        "{args:?} took {:?}",
        t.elapsed()
    );
}

#[test]
fn bad_study_arguments_exit_2_naming_the_argument() {
    let dir = scratch_dir("study_bad_args");
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    let base = ["study", "alpha-lambda", "--out", out];
    let with = |extra: &[&'static str]| -> Vec<&str> {
        let mut v: Vec<&str> = base.to_vec();
        v.extend_from_slice(extra);
        v
    };
    refused(&with(&["--alpha", "0:0.4:x"]), "--alpha");
    refused(&with(&["--alpha", "0.1:0.4"]), "--alpha");
    refused(&with(&["--alpha", "1.2"]), "--alpha");
    refused(&with(&["--alpha", "0"]), "--alpha");
    // α ≥ 1 − r̄²: the gaps would overlap.
    refused(&with(&["--alpha", "0.9"]), "--alpha");
    refused(&with(&["--alpha", "0.1", "--rbar", "1.0"]), "--rbar");
    refused(&with(&["--alpha", "0.1", "--n-c", "1"]), "--n-c");
    refused(&with(&["--alpha", "0.1", "--n-c", "ten"]), "--n-c");
    refused(&with(&["--alpha", "0.1", "--shard", "2/2"]), "--shard");
    refused(&with(&["--alpha", "0.1", "--shard", "1"]), "--shard");
    refused(&with(&["--alpha", "0.1", "--edge-mm", "0"]), "--edge-mm");
    refused(
        &with(&["--alpha", "0.1", "--lambda-max", "5"]),
        "--lambda-max",
    );
    refused(&with(&["--alpha", "0.1", "--threads", "0"]), "--threads");
    // The sector model needs n_c ≥ 3 (auto takes the full disc there).
    refused(
        &with(&["--alpha", "0.1", "--n-c", "2,10", "--model", "sector"]),
        "--model",
    );
    refused(&with(&["--alpha", "0.1", "--model", "axisym"]), "--model");
    refused(
        &with(&[
            "--alpha",
            "0.1",
            "--design",
            "targets/designs/thin-disc-nu05.json",
        ]),
        "--design",
    );
    assert!(!dir.join("out").join("points.jsonl").exists());
    // Merging directories that hold no study.
    refused(
        &["study", "merge", dir.to_str().unwrap(), "--out", out],
        "study.json",
    );
}
