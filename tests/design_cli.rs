//! End-to-end runs of `kiri-design --target`: a coarse design whose objective falls from its
//! start, whose constraints hold and whose design file re-simulates to the reported shape;
//! and bad targets that exit 2 with nothing written.

use std::path::Path;

use kiri_design_e2e::{root, run, scratch_dir};

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// One cut count on a 3 mm design mesh against the shipped hemisphere: the SQP lowers the
/// objective from the laminate-theory start, the result keeps the manufacturing limits, and
/// `design.json` simulates (from flat, on the verification mesh) to the energy and distance
/// reported in its `result` block.
#[test]
fn coarse_design_improves_keeps_constraints_and_round_trips() {
    let out = scratch_dir("design-coarse");
    let target = root().join("targets/hemisphere.obj");
    let o = run(&[
        "--target",
        target.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--n-c",
        "8:8",
        "--edge-mm",
        "3.0",
        "--verify-edge-mm",
        "2.5",
        "--max-iterations",
        "4",
        "--polish",
        "1",
        "--starts",
        "2",
        "--quiet",
    ]);
    let code = o.status.code();
    assert!(
        code == Some(0) || code == Some(3),
        "exit {code:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let d = json(&out.join("design.json"));
    let r = &d["result"];
    assert_eq!(r["n_c"], 8);
    // Constraints at the result: gap ≥ 0.5 mm, petal ≥ 1.0 mm (defaults), λ within bounds.
    let gap = r["narrowest_gap_mm"].as_f64().unwrap();
    let petal = r["narrowest_petal_mm"].as_f64().unwrap();
    assert!(gap >= 0.5 - 1e-9 && petal >= 1.0 - 1e-9, "{gap} {petal}");
    let lambda = r["lambda"].as_f64().unwrap();
    assert!((1.0..=1.4).contains(&lambda));
    assert!(r["margin_ratio"].as_f64().unwrap() >= 1.0);
    // The DXF cut sheet is there beside the SVG: one closed outline with the 8 gaps' 4·8
    // corners (its geometry is checked against πR²(1 − α) in the optimizer crate).
    let dxf = std::fs::read_to_string(out.join("cuts.dxf")).unwrap();
    let lw = dxf
        .find("LWPOLYLINE")
        .expect("top-layer outline in cuts.dxf");
    let count: Vec<&str> = dxf[lw..].lines().map(str::trim).collect();
    let at = count.iter().position(|l| *l == "90").unwrap();
    assert_eq!(count[at + 1], "32", "vertex count of the top-layer outline");
    // The objective fell: last accepted trial below the start.
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header: Vec<&str> = hist.lines().next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.starts_with(name))
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    let (c_obj, c_acc, c_start) = (col("objective"), col("accepted"), col("start"));
    // Two starts: the one kept is the better after the first round (feasible first, by
    // objective D: its last accepted D is the lower when both are feasible), and
    // history.csv holds both runs.
    let row = &r["counts"][0];
    let kept = row["start"].as_u64().unwrap() as usize;
    let other = &row["other_starts"][0];
    assert_eq!(row["other_starts"].as_array().unwrap().len(), 1);
    assert_eq!(other["start"].as_u64().unwrap() as usize, 1 - kept);
    let starts_seen: std::collections::BTreeSet<&str> = hist
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(c_start).unwrap())
        .collect();
    assert_eq!(starts_seen.len(), 2, "{starts_seen:?}");
    if other["feasible"] == true {
        let kept_obj = hist
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|f| f[c_start] == kept.to_string() && f[c_acc] == "true")
            .map(|f| f[c_obj].parse::<f64>().unwrap())
            .last()
            .unwrap();
        let other_obj: f64 = hist
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|f| f[c_start] == (1 - kept).to_string() && f[c_acc] == "true")
            .map(|f| f[c_obj].parse::<f64>().unwrap())
            .last()
            .unwrap();
        assert!(kept_obj <= other_obj, "{kept_obj} vs {other_obj}");
    }
    let accepted: Vec<f64> = hist
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[c_acc] == "true" && f[c_start] == kept.to_string())
        .map(|f| f[c_obj].parse().unwrap())
        .collect();
    assert!(accepted.len() >= 2, "no accepted step:\n{hist}");
    assert!(
        accepted.last().unwrap() < &accepted[0],
        "objective did not fall: {accepted:?}"
    );
    // Round trip: the design file as is, simulated from flat, gives the verified shape.
    let sim_out = out.join("resim");
    let o = run(&[
        "simulate",
        "--design",
        out.join("design.json").to_str().unwrap(),
        "--out",
        sim_out.to_str().unwrap(),
        "--target",
        target.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = json(&sim_out.join("summary.json"));
    // The summary echoes the design that ran.
    assert_eq!(s["design"]["pattern"]["n_c"], 8);
    assert_eq!(s["design"]["lambda"].as_f64(), Some(lambda));
    let e_design = r["verified"]["energy"].as_f64().unwrap();
    let e_sim = s["energy"].as_f64().unwrap();
    assert!(
        (e_design - e_sim).abs() <= 1e-9 * e_design.abs(),
        "{e_design} vs {e_sim}"
    );
    let rms_design = r["verified"]["distances"]["rms_mm"].as_f64().unwrap();
    let rms_sim = s["target_distance"]["rms_mm"].as_f64().unwrap();
    assert!(
        (rms_design - rms_sim).abs() <= 1e-6 * rms_design,
        "{rms_design} vs {rms_sim}"
    );
}

/// The error message `err` (lower case) of the bad target `<word>.obj` states its cause once:
/// one `error:` line naming the file once, and for a missing file "not found" once.
fn assert_once(err: &str, word: &str) {
    assert_eq!(err.matches("error:").count(), 1, "{word}: {err}");
    assert_eq!(
        err.matches(&format!("{word}.obj")).count(),
        1,
        "{word}: {err}"
    );
    if word == "missing" {
        assert_eq!(err.matches("not found").count(), 1, "{word}: {err}");
    }
    if word == "degenerate" {
        assert!(err.contains("zero-area"), "{word}: {err}");
    }
}

/// Missing, empty, NaN, non-manifold, zero-area, disconnected and points-and-lines-only
/// targets each exit 2, name the target, print their cause once, and write nothing; the
/// same for `simulate --target` (issue 21, defect 9: a one-triangle target of zero area was
/// accepted, and causes were printed twice).
#[test]
fn bad_targets_exit_2_and_write_nothing() {
    let dir = scratch_dir("design-bad-targets");
    let empty = dir.join("empty.obj");
    std::fs::write(&empty, "").unwrap();
    let nan = dir.join("nan.obj");
    std::fs::write(&nan, "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n").unwrap();
    // Three triangles on one edge (non-manifold), a zero-area triangle, two separate
    // triangles (not one surface), points and lines only (not a surface).
    let nonmanifold = dir.join("nonmanifold.obj");
    std::fs::write(
        &nonmanifold,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n",
    )
    .unwrap();
    let degenerate = dir.join("degenerate.obj");
    std::fs::write(&degenerate, "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").unwrap();
    let disconnected = dir.join("disconnected.obj");
    std::fs::write(
        &disconnected,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 0\nv 6 5 0\nv 5 6 0\nf 1 2 3\nf 4 5 6\n",
    )
    .unwrap();
    let lines = dir.join("lines.obj");
    std::fs::write(&lines, "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n").unwrap();
    for (file, word) in [
        (dir.join("missing.obj"), "missing"),
        (empty, "empty"),
        (nan, "nan"),
        (nonmanifold, "nonmanifold"),
        (degenerate, "degenerate"),
        (disconnected, "disconnected"),
        (lines, "lines"),
    ] {
        let out = dir.join(format!("out-{word}"));
        let o = run(&[
            "--target",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{word}: {o:?}");
        let err = String::from_utf8_lossy(&o.stderr).to_lowercase();
        assert!(err.contains("target"), "{word}: {err}");
        assert_once(&err, word);
        assert!(!out.exists(), "{word}: output directory was created");
        let o = run(&[
            "simulate",
            "--design",
            root()
                .join("targets/designs/paper-uncut.json")
                .to_str()
                .unwrap(),
            "--target",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "simulate, {word}: {o:?}");
        let err = String::from_utf8_lossy(&o.stderr).to_lowercase();
        assert!(err.contains("target"), "simulate, {word}: {err}");
        assert_once(&err, word);
        assert!(
            !out.exists(),
            "simulate, {word}: output directory was created"
        );
    }
    // Impossible options are bad input too.
    let o = run(&[
        "--target",
        root().join("targets/hemisphere.obj").to_str().unwrap(),
        "--lambda-max",
        "0.9",
        "--out",
        dir.join("out-lambda").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.join("out-lambda").exists());
}
