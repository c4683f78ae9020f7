//! End-to-end runs of `kiri-design critical` and `kiri-design branches` on a coarse thin
//! disc with natural curvature (R/h = 50, ν = 0.5: bifurcation to k = 2 at κ̄R²/h ≈ 4.60).

use std::process::Command;

use kiri_design_e2e::{kiri_design, scratch_dir};

const DESIGN: &str = r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
    "layer":{"thickness_mm":0.4,"youngs_kpa":300,"poisson":0.5},
    "kappa0_per_mm":0.005,"mesh":{"edge_mm":2.0}}"#;

#[test]
fn critical_prints_the_bifurcation() {
    let dir = scratch_dir("critical_cli");
    let file = dir.join("design.json");
    std::fs::write(&file, DESIGN).unwrap();
    let o = Command::new(kiri_design())
        .args([
            "critical",
            "--design",
            file.to_str().unwrap(),
            "--param",
            "kappa0",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["param"], "kappa0");
    assert_eq!(v["model"], "full");
    assert_eq!(v["mode_k"], 2);
    let k = v["critical_dimensionless"].as_f64().unwrap();
    // Coarse mesh (edge R/10): within 5% of the closed form.
    assert!((k - 4.60).abs() < 0.05 * 4.60, "κ̄R²/h = {k}");
    // Wrong parameter for the design kind: clear error, no panic.
    let o = Command::new(kiri_design())
        .args([
            "critical",
            "--design",
            file.to_str().unwrap(),
            "--param",
            "lambda",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("needs a bilayer design"));
}

/// `critical --model auto` on the paper's ten-fold kirigami disc runs the sector model (the
/// same answer as `--model sector`); `--model full` says so and finds the same mode k = 2.
/// (Their λ are compared in kiri-optimize's study test, at the study's stop fraction: with
/// `critical`'s default 1% the full search on this 2 mm mesh extrapolates from the
/// eigenvalue's flat bottom, λ = 1.113 with a last change of 0.017, and warns so.)
#[test]
fn critical_auto_takes_the_sector_model_for_kirigami() {
    let run = |model: &str| -> (serde_json::Value, String) {
        let o = Command::new(kiri_design())
            .args([
                "critical",
                "--design",
                "targets/designs/paper-kirigami.json",
                "--param",
                "lambda",
                "--edge-mm",
                "2",
                "--model",
                model,
            ])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(o.status.success(), "{err}");
        (serde_json::from_slice(&o.stdout).unwrap(), err)
    };
    let ((auto, _), (sector, _), (full, full_err)) = (run("auto"), run("sector"), run("full"));
    // A full search that ends unresolved (last change > 1e-3) says so and points to auto.
    let unresolved = full["last_change"].as_f64().unwrap() > 1e-3;
    assert_eq!(
        full_err.contains("resolved only to") && full_err.contains("--model auto"),
        unresolved,
        "{full_err}"
    );
    assert_eq!(auto["model"], "sector");
    assert_eq!(auto["critical"], sector["critical"]);
    assert_eq!(full["model"], "full");
    assert_eq!((&auto["mode_k"], &full["mode_k"]), (&2.into(), &2.into()));
    let a = auto["critical"].as_f64().unwrap();
    assert!(a > 1.0 && a < 1.1, "sector λ_c = {a}");
}

#[test]
fn branches_writes_csv_svg_and_critical_json() {
    let dir = scratch_dir("branches_cli");
    let file = dir.join("design.json");
    std::fs::write(&file, DESIGN).unwrap();
    let out = dir.join("out");
    let o = Command::new(kiri_design())
        .args([
            "branches",
            "--design",
            file.to_str().unwrap(),
            "--from",
            "0",
            "--to",
            "0.006",
            "--intervals",
            "6",
            "--modes",
            "3",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("branches.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "branch,kappa0,energy_kpa_mm3,height_mm,mode_k,stable,min_eigenvalue,self_intersections"
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert!(rows.len() >= 7);
    // Past the bifurcation some stable state has k = 2.
    assert!(rows.iter().any(|r| r[4] == "2" && r[5] == "true"));
    // A thin disc's shallow caps and saddles (H/R below 0.1) never pass through themselves.
    assert!(rows.iter().all(|r| r[7] == "0"), "{rows:?}");
    let svg = std::fs::read_to_string(out.join("branches.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("energy (kPa·mm³)"));
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("critical.json")).unwrap()).unwrap();
    let b = c["bifurcations"].as_array().unwrap();
    assert_eq!(b.len(), 1);
    assert_eq!(b[0]["mode_k"], 2);
}
