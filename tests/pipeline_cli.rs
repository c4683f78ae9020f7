//! End-to-end runs of `kiri-design pipeline`: a two-target file on coarse meshes whose
//! summary rows are the figures of each target's own `design.json` and `refinement.json`,
//! the same for one worker thread as for two; and bad files that exit 2 with nothing written.

use std::path::Path;

use kiri_design_e2e::{root, run, scratch_dir};

fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// The records of a CSV text, header included (through the `csv` crate: RFC 4180 quoting,
/// every record the header's length).
fn csv_records(text: &str) -> Vec<Vec<String>> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(text.as_bytes())
        .records()
        .map(|r| r.unwrap().iter().map(str::to_string).collect())
        .collect()
}

/// The two targets: the shipped hemisphere (OBJ) and a generated 20 mm 45° cap, each one
/// cut count on a 3 mm design mesh, verified at 2.5 mm and re-verified at 1.25 mm.
fn tiny_pipeline(dir: &Path) -> std::path::PathBuf {
    let hemi = root().join("targets/hemisphere.obj");
    let text = format!(
        r#"# two tiny targets
[defaults]
n_c = 8
edge_mm = 3.0
verify_edge_mm = 2.5
max_iterations = 4
polish = 1

[[targets]]
name = "hemi"
obj = "{}"

[[targets]]
name = "cap"
shape = {{ kind = "cap", radius_mm = 20.0, angle_deg = 45.0, rings = 12 }}
options = {{ n_c = "10:10" }}
"#,
        hemi.display()
    );
    let file = dir.join("tiny.toml");
    std::fs::write(&file, text).unwrap();
    file
}

fn run_pipeline(file: &Path, out: &Path, threads: &str) -> Vec<Vec<String>> {
    let o = run(&[
        "pipeline",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--threads",
        threads,
        "--quiet",
    ]);
    let code = o.status.code();
    assert!(
        code == Some(0) || code == Some(3),
        "exit {code:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    csv_records(&csv)
}

/// Each summary row carries its target's `design.json` figures exactly (the CSV writes
/// full precision), the refinement change is the refined RMS minus the verification RMS,
/// a target is "reached" exactly when its fine RMS is within the tolerance and its state is
/// stable, and one worker thread gives the same figures as two.
#[test]
fn summary_rows_are_the_targets_design_results_for_any_thread_count() {
    let dir = scratch_dir("pipeline-tiny");
    let file = tiny_pipeline(&dir);
    let out = dir.join("out");
    let rows = run_pipeline(&file, &out, "2");
    let header = &rows[0];
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    assert_eq!(rows.len(), 3, "header + two targets: {rows:?}");
    assert_eq!(rows[1][col("target")], "hemi", "rows keep the file's order");
    assert_eq!(rows[2][col("target")], "cap");
    let f = |row: &[String], name: &str| -> f64 {
        row[col(name)]
            .parse()
            .unwrap_or_else(|_| panic!("{name} = '{}'", row[col(name)]))
    };
    for row in &rows[1..] {
        let name = &row[col("target")];
        let d = json(&out.join(name).join("design.json"));
        let r = &d["result"];
        let v = &r["verified"]["distances"];
        assert_eq!(row[col("n_c")], r["n_c"].to_string(), "{name}");
        for (c, j) in [
            ("alpha", &r["alpha"]),
            ("inner_ratio", &r["inner_ratio"]),
            ("gap_rad", &r["gap_rad"]),
            ("lambda", &r["lambda"]),
            ("radius_mm", &r["radius_mm"]),
            ("rms_mm", &v["rms_mm"]),
            ("rms_pct", &v["rms_pct"]),
            ("max_pct", &v["max_pct"]),
        ] {
            // Equal to the last bits but one: serde_json's default float parser may be
            // off by an ulp (its exact mode is a feature this crate does not enable).
            let (a, b) = (f(row, c), j.as_f64().unwrap());
            assert!(
                (a - b).abs() <= 4.0 * f64::EPSILON * b.abs(),
                "{name}: {c} {a} vs {b}"
            );
        }
        // The design file's own parameters are the row's (what `simulate --design` runs).
        let lambda = d["lambda"].as_f64().unwrap();
        assert!(
            (lambda - f(row, "lambda")).abs() <= 4.0 * f64::EPSILON * lambda,
            "{name}"
        );
        assert_eq!(d["pattern"]["n_c"].to_string(), row[col("n_c")]);
        let stable = r["verified"]["stable"].as_bool().unwrap()
            && r["verified"]["self_intersections"].as_u64() == Some(0);
        assert_eq!(row[col("stable")], stable.to_string(), "{name}");
        let reached = f(row, "rms_pct") <= r["tolerance_pct"].as_f64().unwrap() && stable;
        assert_eq!(row[col("status")] == "reached", reached, "{name}: {row:?}");
        assert_eq!(r["reached"].as_bool(), Some(reached), "{name}");
        if !reached {
            assert!(
                row[col("why")].contains("binding"),
                "a target not reached says what binds: {row:?}"
            );
        }
        // Refinement: half the verification edge, change = refined − verified RMS; on these
        // 2.5 mm meshes the RMS moves by about a percentage point of L, well under five.
        let refined = json(&out.join(name).join("refinement.json"));
        assert_eq!(refined["edge_mm"].as_f64(), Some(1.25));
        let fine_rms = refined["verified"]["Ok"]["distances"]["rms_mm"]
            .as_f64()
            .unwrap_or_else(|| panic!("{name}: refinement failed: {refined}"));
        assert!((f(row, "refined_rms_mm") - fine_rms).abs() <= 4.0 * f64::EPSILON * fine_rms);
        let change = f(row, "refinement_change_mm");
        assert!((change - (fine_rms - f(row, "rms_mm"))).abs() < 1e-12);
        let change_pct = f(row, "refinement_change_pct");
        assert!(
            change_pct.abs() < 5.0,
            "{name}: refinement moved RMS by {change_pct}% of L"
        );
    }
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("| hemi |") && md.contains("| cap |"), "{md}");
    // One worker thread: the same figures (wall times aside).
    let out1 = dir.join("out-1-thread");
    let rows1 = run_pipeline(&file, &out1, "1");
    let wall = col("wall_s");
    let strip = |rows: &[Vec<String>]| -> Vec<Vec<String>> {
        rows.iter()
            .map(|r| {
                r.iter()
                    .enumerate()
                    .filter(|(i, _)| *i != wall)
                    .map(|(_, s)| s.clone())
                    .collect()
            })
            .collect()
    };
    assert_eq!(
        strip(&rows),
        strip(&rows1),
        "thread count changed the figures"
    );
}

/// Bad files: a misspelt key deep inside, a missing OBJ, an out-of-range value, a clashing
/// output folder. Each exits 2 naming the entry and field, and writes nothing.
#[test]
fn bad_files_exit_2_name_the_field_and_write_nothing() {
    let dir = scratch_dir("pipeline-bad");
    let hemi = root().join("targets/hemisphere.obj");
    let h = hemi.display();
    let cases: Vec<(&str, String, &str, Vec<&str>)> = vec![
        (
            "unknown-key.json",
            format!(
                r#"{{"targets": [{{"obj": "{h}", "options": {{"layers": {{
                    "bottom": {{"thickness_mm": 1, "youngs_kpa": 100, "poisson": 0.45}},
                    "top": {{"thickness_mm": 0.5, "youngs_kpa": 400, "poisson": 0.35}},
                    "prestreched": "top"}}}}}}]}}"#
            ),
            "out",
            vec!["targets[0]", "options.layers", "prestreched"],
        ),
        (
            "unknown-top.toml",
            format!("verbose = true\n[[targets]]\nobj = \"{h}\"\n"),
            "out",
            vec!["verbose"],
        ),
        (
            "missing-obj.json",
            format!(r#"{{"targets": [{{"obj": "{h}"}}, {{"obj": "no-such.obj"}}]}}"#),
            "out",
            vec!["targets[1] (no-such)", "obj", "no-such.obj"],
        ),
        (
            "bad-value.toml",
            format!(
                "[[targets]]\nname = \"h\"\nobj = \"{h}\"\n[targets.options]\nlambda_max = 2.5\n"
            ),
            "out",
            vec!["targets[0] (h)", "lambda_max", "2.5"],
        ),
        (
            "bad-shape.json",
            r#"{"targets": [{"shape": {"kind": "paraboloid", "radius_mm": 20}}]}"#.to_string(),
            "out",
            vec!["targets[0] (paraboloid)", "shape.height_mm"],
        ),
        (
            "clash.json",
            format!(r#"{{"targets": [{{"obj": "{h}"}}]}}"#),
            "a-file",
            vec!["a-file", "not a folder"],
        ),
    ];
    std::fs::write(dir.join("a-file"), b"not a folder").unwrap();
    for (name, text, out, words) in cases {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        let out = dir.join(out);
        let before = std::fs::read_dir(&dir).unwrap().count();
        let o = run(&[
            "pipeline",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        for w in words {
            assert!(err.contains(w), "{name}: '{w}' not in: {err}");
        }
        assert!(
            out.is_file() || !out.exists(),
            "{name}: the output folder was created"
        );
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            before,
            "{name}: something was written next to the file"
        );
    }
}
