//! End-to-end runs of `kiri-design simulate`: files written, summary fields, and clear
//! errors on bad input without partial output.

use std::path::Path;

use kiri_design_e2e::{root, run, scratch_dir};

/// `kiri-design simulate` on the uncut paper disc (`targets/designs/paper-uncut.json`) at
/// edge 2 mm, writing to `out`, with `extra` flags appended.
fn simulate_uncut(out: &Path, extra: &[&str]) -> std::process::Output {
    let design = root().join("targets/designs/paper-uncut.json");
    let mut args = vec![
        "simulate",
        "--design",
        design.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--edge-mm",
        "2.0",
    ];
    args.extend_from_slice(extra);
    run(&args)
}

/// The `summary.json` written to `out`.
fn read_summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn simulate_writes_shape_vtk_and_summary() {
    let out = scratch_dir("simulate_ok");
    let o = simulate_uncut(&out, &["--lambda", "1.01"]);
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s = read_summary(&out);
    for key in [
        "converged",
        "energy",
        "height_mm",
        "newton_iterations",
        "dofs",
        "faces",
        "wall_s",
        "stable",
        "rim_fourier",
        "mode_k",
        "self_intersections",
        "min_clearance_mm",
    ] {
        assert!(s.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(s["converged"], true);
    assert_eq!(s["stable"], true);
    assert_eq!(s["mode_k"], 0);
    // A shallow cup: no crossing, and far parts of the sheet stay well apart.
    assert_eq!(s["self_intersections"], 0);
    assert!(s["min_clearance_mm"].as_f64().unwrap() > 1.0);
    assert_eq!(s["rim_fourier"]["amplitude"].as_array().unwrap().len(), 9);
    let faces = s["faces"].as_u64().unwrap() as usize;
    let obj = std::fs::read_to_string(out.join("shape.obj")).unwrap();
    assert_eq!(obj.lines().filter(|l| l.starts_with("f ")).count(), faces);
    let vtk = std::fs::read_to_string(out.join("shape.vtk")).unwrap();
    assert!(vtk.starts_with("# vtk DataFile Version"));
    assert!(vtk.contains("top_layer_coverage") && vtk.contains("displacement_mm"));
    // Height is the cap height: positive and below R.
    let h = s["height_mm"].as_f64().unwrap();
    assert!(h > 0.0 && h < 20.0);
}

fn expect_failure(name: &str, design_json: &str, extra: &[&str], needle: &str) {
    let out = scratch_dir(name);
    let file = out.join("design.json");
    std::fs::write(&file, design_json).unwrap();
    let res = out.join("result");
    let mut args = vec![
        "simulate",
        "--design",
        file.to_str().unwrap(),
        "--out",
        res.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = run(&args);
    assert!(!o.status.success(), "{name}: should fail");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(needle),
        "{name}: stderr lacks '{needle}': {err}"
    );
    assert!(
        !err.contains("panicked"),
        "{name}: panic reached the user: {err}"
    );
    assert!(!res.join("shape.obj").exists(), "{name}: left a shape file");
}

#[test]
fn bad_inputs_fail_cleanly() {
    expect_failure("malformed", "{ not json", &[], "not a valid design");
    let base = r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1,"mesh":{"edge_mm":2}"#;
    expect_failure(
        "lambda_below_one",
        &format!("{base}}}"),
        &["--lambda", "0.9"],
        "lambda",
    );
    expect_failure(
        "nan_lambda",
        &format!("{base}}}"),
        &["--lambda", "NaN"],
        "lambda",
    );
    expect_failure(
        "inner_ratio",
        &format!(r#"{base},"pattern":{{"n_c":8,"gap_rad":0.1,"inner_ratio":1.0}}}}"#),
        &[],
        "inner_ratio",
    );
    expect_failure(
        "overlap",
        &format!(r#"{base},"pattern":{{"n_c":10,"gap_rad":0.7,"inner_ratio":0.4}}}}"#),
        &[],
        "overlap",
    );
    expect_failure(
        "unknown_field",
        r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1,"lamda":2}"#,
        &[],
        "unknown field",
    );
}

#[test]
fn missing_design_file_is_reported() {
    let out = scratch_dir("missing_file");
    let o = run(&[
        "simulate",
        "--design",
        "/nonexistent/x.json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read design file"));
}

#[test]
fn simulate_reports_target_distance_and_rejects_bad_obj() {
    let out = scratch_dir("target");
    let target = root().join("targets/hemisphere.obj");
    let o = simulate_uncut(
        &out,
        &["--lambda", "1.02", "--target", target.to_str().unwrap()],
    );
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s = read_summary(&out);
    let rms = s["target_distance"]["rms_mm"].as_f64().unwrap();
    let max = s["target_distance"]["max_mm"].as_f64().unwrap();
    // A shallow cap is far from the hemisphere, but within its size.
    assert!(
        rms > 0.5 && rms <= max && max < 20.0,
        "rms {rms}, max {max}"
    );
    // A malformed OBJ is a clear error and nothing is written.
    let bad = out.join("bad.obj");
    std::fs::write(&bad, "v 1 2\nf 1 2 3\n").unwrap();
    let out2 = out.join("second");
    let o = simulate_uncut(&out2, &["--target", bad.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("OBJ") && !err.contains("panicked"), "{err}");
    assert!(!out2.join("shape.obj").exists());
}

/// `--material-law` switches the layers' law and says so in the summary's `model`. The laws
/// share their small-strain moduli and differ at relative order strain, so at λ − 1 = 0.01
/// the cups agree to within 2%; an unknown law is refused.
#[test]
fn material_law_override_is_applied_and_agrees_at_small_strain() {
    let mut heights = Vec::new();
    for law in ["stvk", "neo_hookean"] {
        let out = scratch_dir(&format!("simulate_law_{law}"));
        let o = simulate_uncut(
            &out,
            &["--lambda", "1.01", "--material-law", law, "--quiet"],
        );
        assert!(
            o.status.success(),
            "stderr: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let s = read_summary(&out);
        let model = s["model"].as_str().unwrap().to_string();
        let named = if law == "stvk" {
            "St Venant–Kirchhoff"
        } else {
            "neo-Hookean"
        };
        assert!(model.contains(named), "{law}: model says {model}");
        heights.push(s["height_mm"].as_f64().unwrap());
    }
    let (a, b) = (heights[0], heights[1]);
    assert!((a - b).abs() <= 0.02 * a, "heights {a} vs {b} mm");
    let bad = simulate_uncut(
        &scratch_dir("simulate_law_bad"),
        &["--material-law", "rubber"],
    );
    assert!(!bad.status.success(), "an unknown law is refused");
}

/// The stress-free load is its own equilibrium: λ = 1 (and κ0 = 0) converge at once, flat and
/// stable, instead of chasing a tolerance below round-off.
#[test]
fn stress_free_load_converges_flat_at_once() {
    let out = scratch_dir("simulate-stress-free");
    let o = simulate_uncut(&out, &["--lambda", "1.0", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_summary(&out);
    assert_eq!(s["converged"], true);
    assert_eq!(s["newton_iterations"], 0);
    assert_eq!(s["stable"], true);
    assert!(s["height_mm"].as_f64().unwrap().abs() < 1e-9);
    let design = root().join("targets/designs/uniform-disc.json");
    let out = scratch_dir("simulate-zero-curvature");
    let o = run(&[
        "simulate",
        "--design",
        design.to_str().unwrap(),
        "--kappa0",
        "0",
        "--edge-mm",
        "2.0",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read_summary(&out)["newton_iterations"], 0);
}

/// `--model`: `auto` on the uncut disc below its k = 2 bifurcation runs the axisymmetric
/// model (summary says so, with its height within 0.5% of the full shell's on the same
/// command line and a 2 mm mesh, and the revolved shape and the meridian written); past it (λ = 1.05) `auto`
/// runs the full shell and says why; `--model axisym` there is refused with exit 1 naming
/// k = 2; `--model axisym` on the kirigami disc is bad input (exit 2, nothing written).
#[test]
fn model_auto_chooses_axisym_where_it_is_stable() {
    let out = scratch_dir("simulate_model_auto");
    let o = simulate_uncut(&out, &["--lambda", "1.02", "--model", "auto"]);
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s = read_summary(&out);
    assert_eq!(s["model_selection"]["ran"], "axisym");
    assert_eq!(s["stable"], true);
    assert!(out.join("shape.obj").exists() && out.join("profile.csv").exists());
    let full_out = scratch_dir("simulate_model_full");
    let o = simulate_uncut(&full_out, &["--lambda", "1.02"]);
    assert!(o.status.success());
    let f = read_summary(&full_out);
    assert_eq!(f["model_selection"]["ran"], "full");
    let (ha, hf) = (
        s["height_mm"].as_f64().unwrap(),
        f["height_mm"].as_f64().unwrap(),
    );
    assert!((ha / hf - 1.0).abs() < 5e-3, "{ha} vs {hf}");

    let past = scratch_dir("simulate_model_past");
    let o = simulate_uncut(&past, &["--lambda", "1.05", "--model", "auto"]);
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let p = read_summary(&past);
    assert_eq!(p["model_selection"]["ran"], "full");
    assert!(p["model_selection"]["reason"]
        .as_str()
        .unwrap()
        .contains("k = 2"));
    let o = simulate_uncut(&past, &["--lambda", "1.05", "--model", "axisym"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("k = 2"));

    let cut = scratch_dir("simulate_model_cut");
    let design = root().join("targets/designs/paper-kirigami.json");
    let o = run(&[
        "simulate",
        "--design",
        design.to_str().unwrap(),
        "--out",
        cut.to_str().unwrap(),
        "--model",
        "axisym",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("n_c = 10"));
    assert!(!cut.join("summary.json").exists());
}

/// `--model sector` on the paper's kirigami disc (2 mm cyclic mesh): at λ = 1.05 it runs the
/// one-sector model (summary says so; the whole disc is written, ten sectors of the stated
/// size; stable over every Bloch harmonic); at λ = 1.1, past the k = 2 loss of stability of
/// the symmetric branch (λc ≈ 1.0754 on this mesh), it is refused with exit 1 naming the
/// harmonic; on an uncut disc it is bad input (exit 2). `critical --model sector` finds
/// λc = 1.0754 with k = 2 (tests/sector_vs_full.rs checks it against the full disc).
#[test]
fn model_sector_runs_on_a_kirigami_disc() {
    let design = root().join("targets/designs/paper-kirigami.json");
    let sim = |out: &Path, lambda: &str| {
        run(&[
            "simulate",
            "--design",
            design.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--edge-mm",
            "2.0",
            "--lambda",
            lambda,
            "--model",
            "sector",
        ])
    };
    let out = scratch_dir("simulate_model_sector");
    let o = sim(&out, "1.05");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_summary(&out);
    assert_eq!(s["model_selection"]["ran"], "sector");
    assert_eq!(s["stable"], true);
    assert_eq!(s["sector"]["sectors"], 10);
    assert_eq!(
        s["faces"].as_u64().unwrap(),
        10 * s["sector"]["sector_faces"].as_u64().unwrap()
    );
    assert_eq!(s["sector"]["harmonics"].as_array().unwrap().len(), 6);
    assert!(out.join("shape.obj").exists() && out.join("shape.vtk").exists());

    let past = scratch_dir("simulate_model_sector_past");
    let o = sim(&past, "1.1");
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("k = [2]"));
    assert_eq!(read_summary(&past)["valid"], false);

    // --target: the symmetric state at λ = 1.05 is the stable one, so its distance to the
    // hemisphere is the full model's up to the two 2 mm meshes' shape error (the triangle
    // inequality bounds the change by it; results/speed_vs_error.md puts a 2 mm kirigami
    // mesh 0.32 mm RMS from the converged shape).
    let target = root().join("targets/hemisphere.obj");
    let rms = |model: &str| {
        let out = scratch_dir(&format!("simulate_model_sector_target_{model}"));
        let o = run(&[
            "simulate",
            "--design",
            design.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--edge-mm",
            "2.0",
            "--lambda",
            "1.05",
            "--model",
            model,
            "--target",
            target.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        read_summary(&out)["target_distance"]["rms_mm"]
            .as_f64()
            .unwrap()
    };
    let (sector, full) = (rms("sector"), rms("full"));
    assert!(
        (sector - full).abs() <= 0.32,
        "RMS to the target: sector {sector} mm, full {full} mm"
    );

    let uncut = scratch_dir("simulate_model_sector_uncut");
    let o = simulate_uncut(&uncut, &["--model", "sector"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!uncut.join("summary.json").exists());

    let o = run(&[
        "critical",
        "--design",
        design.to_str().unwrap(),
        "--param",
        "lambda",
        "--edge-mm",
        "2.0",
        "--model",
        "sector",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(c["model"], "sector");
    assert_eq!(c["mode_k"], 2);
    let lc = c["critical"].as_f64().unwrap();
    assert!((lc - 1.075445).abs() < 1e-5, "{lc}");
}
