//! Hard corners a user will hit, each run through `kiri-design` on coarse meshes: every one
//! ends in a verified equilibrium (converged, valid, no NaN) or in a diagnostic that names
//! its cause — never a panic, never a NaN, never an unbounded run.
//!
//! Physics checked: λ = 1 is the stress-free flat state (zero energy, zero height); across a
//! bifurcation the energy follows the smooth E ∝ (λ − 1)² scaling (no jump); two gaps give a
//! two-fold shape, forty an axisymmetric cup; a nearly uncut disc behaves like the uncut
//! one; a nearly flat target needs almost no prestretch; a target too big for the disc is
//! reported as not reached with what binds; a target whose every face holds a sliver
//! designs like the clean one.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_kiri-design")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kiri-hard-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn kiri(args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .output()
        .expect("running kiri-design")
}

/// A bilayer design (paper layers unless `layers` is given) on a coarse mesh.
fn bilayer(radius: f64, pattern: &str, lambda: f64, edge: f64, layers: &str) -> String {
    format!(
        r#"{{"kind":"bilayer","radius_mm":{radius},"layers":{layers},"pattern":{pattern},
            "lambda":{lambda},"mesh":{{"edge_mm":{edge}}}}}"#
    )
}

fn wedges(n_c: usize, gap: f64, inner: f64) -> String {
    format!(r#"{{"n_c":{n_c},"gap_rad":{gap},"inner_ratio":{inner}}}"#)
}

const PAPER: &str = r#""paper-vhb""#;
const UNCUT: &str = r#"{"n_c":0}"#;

/// `simulate` of `design`: (exit code, stderr, summary.json).
fn simulate(name: &str, design: &str, extra: &[&str]) -> (Option<i32>, String, serde_json::Value) {
    let d = scratch(name);
    let file = d.join("design.json");
    std::fs::write(&file, design).unwrap();
    let out = d.join("out");
    let mut args = vec![
        "simulate",
        "--design",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let o = kiri(&args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!err.contains("panicked"), "{name}: panic: {err}");
    let summary = std::fs::read_to_string(out.join("summary.json"))
        .map(|t| serde_json::from_str(&t).unwrap())
        .unwrap_or(serde_json::Value::Null);
    let _ = std::fs::remove_dir_all(&d);
    (o.status.code(), err, summary)
}

/// A converged, physical equilibrium: exit 0, valid, residual within its target, every
/// figure finite.
fn assert_equilibrium(name: &str, code: Option<i32>, err: &str, s: &serde_json::Value) {
    assert_eq!(code, Some(0), "{name}: {err}");
    assert_eq!(s["converged"], true, "{name}");
    assert_eq!(s["valid"], true, "{name}: {}", s["diagnosis"]);
    for k in ["energy", "height_mm", "residual", "least_layer_det_c"] {
        let v = s[k].as_f64().unwrap_or(f64::NAN);
        assert!(v.is_finite(), "{name}: {k} = {v}");
    }
    // Newton's own criterion: |g| ≤ rel_tol·|g_ref| (1e-8), or the round-off floor for a
    // state already at rest.
    let (r, r0) = (
        s["residual"].as_f64().unwrap(),
        s["residual_reference"].as_f64().unwrap(),
    );
    assert!(
        r <= 1e-8 * r0 || r < 1e-9,
        "{name}: residual {r} vs reference {r0}"
    );
}

fn f(s: &serde_json::Value, k: &str) -> f64 {
    s[k].as_f64().unwrap_or_else(|| panic!("{k} missing: {s}"))
}

#[test]
fn lambda_one_is_the_flat_stress_free_state() {
    let (code, err, s) = simulate(
        "lambda1",
        &bilayer(20.0, &wedges(10, 0.1, 0.4), 1.0, 2.5, PAPER),
        &[],
    );
    assert_equilibrium("λ = 1", code, &err, &s);
    // No prestretch: nothing to relax, the energy is zero to round-off and the disc flat.
    assert!(f(&s, "energy").abs() < 1e-9, "E = {}", s["energy"]);
    assert_eq!(f(&s, "height_mm"), 0.0);
    assert_eq!(s["stable"], true);
    assert!((f(&s, "least_layer_det_c") - 1.0).abs() < 1e-12);
}

#[test]
fn lambda_1_5_on_the_paper_disc_is_diagnosed_not_returned() {
    // λ = 1.5 on the paper pattern: the contact-free equilibrium passes through itself, and
    // re-solved with the contact barrier (solver.contact.auto) an edge folds beyond π/2.
    // Neither is a result: exit 1, valid false, the cause named, the energy still finite.
    let (code, err, s) = simulate(
        "lambda15",
        &bilayer(20.0, &wedges(10, 0.1, 0.4), 1.5, 2.5, PAPER),
        &[],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("not a physical state"), "{err}");
    assert!(
        err.contains("passes through itself") || err.contains("folded"),
        "{err}"
    );
    assert_eq!(s["valid"], false);
    assert!(s["diagnosis"].as_str().is_some_and(|d| !d.is_empty()));
    assert!(f(&s, "energy").is_finite() && f(&s, "energy") > 0.0);
}

#[test]
fn energy_is_continuous_through_a_bifurcation() {
    let d = scratch("critical");
    let file = d.join("design.json");
    std::fs::write(
        &file,
        bilayer(20.0, &wedges(10, 0.1, 0.4), 1.15, 2.5, PAPER),
    )
    .unwrap();
    let o = kiri(&[
        "critical",
        "--design",
        file.to_str().unwrap(),
        "--param",
        "lambda",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let lc = f(&c, "critical");
    assert!(lc > 1.0 && lc < 1.4, "λc = {lc}");
    // 1e-3 either side of the critical λ: both solves converge to physical states.
    let mut e = Vec::new();
    for l in [lc - 1e-3, lc + 1e-3] {
        let (code, err, s) = simulate(
            "near-critical",
            &bilayer(20.0, &wedges(10, 0.1, 0.4), l, 2.5, PAPER),
            &[],
        );
        assert_equilibrium(&format!("λ = {l}"), code, &err, &s);
        e.push(f(&s, "energy"));
    }
    // The energy of a bending bilayer scales as (λ − 1)²; across the 2e-3 window it follows
    // that scaling to 1% — no snap, no jump to a far state.
    let expected = ((lc + 1e-3 - 1.0) / (lc - 1e-3 - 1.0)).powi(2);
    let ratio = e[1] / e[0];
    assert!(
        (ratio / expected - 1.0).abs() < 0.01,
        "E ratio {ratio} vs (λ−1)² {expected}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn two_gaps_give_a_two_fold_shape_and_forty_an_axisymmetric_cup() {
    let (code, err, s) = simulate(
        "nc2",
        &bilayer(20.0, &wedges(2, 0.3, 0.4), 1.15, 2.5, PAPER),
        &[],
    );
    assert_equilibrium("n_c = 2", code, &err, &s);
    assert_eq!(
        s["mode_k"], 2,
        "two gaps: the rim's dominant harmonic is the pattern's"
    );
    // Forty gaps 0.8 mm wide at the rim of a 10 mm disc (edge 1.5 mm, the coarsest that
    // meshes them): the rim's harmonics k = 2..8 stay under 1% of R — an axisymmetric cup.
    let (code, err, s) = simulate(
        "nc40",
        &bilayer(10.0, &wedges(40, 0.08, 0.4), 1.15, 1.5, PAPER),
        &[],
    );
    assert_equilibrium("n_c = 40", code, &err, &s);
    assert_eq!(s["mode_k"], 0);
    let amp = s["rim_fourier"]["amplitude"].as_array().unwrap();
    for (k, a) in amp.iter().enumerate().skip(2) {
        assert!(a.as_f64().unwrap() < 0.1, "k = {k}: {a} mm");
    }
    assert!(
        f(&s, "height_mm") > 1.0,
        "the cup rises: H = {}",
        s["height_mm"]
    );
}

#[test]
fn nearly_uncut_disc_behaves_like_the_uncut_one() {
    // α = 2·0.0625·(1 − 0.4²)/2π = 0.017 against the uncut disc at λ = 1.05: the cup height
    // differs by less than 10% (4.06 vs 3.87 mm on this mesh).
    let (c0, e0, uncut) = simulate("uncut", &bilayer(20.0, UNCUT, 1.05, 2.5, PAPER), &[]);
    assert_equilibrium("uncut", c0, &e0, &uncut);
    let (c, e, s) = simulate(
        "alpha0",
        &bilayer(20.0, &wedges(2, 0.0625, 0.4), 1.05, 2.5, PAPER),
        &[],
    );
    assert_equilibrium("α → 0", c, &e, &s);
    let alpha = f(&s, "alpha");
    assert!(
        (alpha - 2.0 * 0.0625 * 0.84 / std::f64::consts::TAU).abs() < 1e-3,
        "α = {alpha}"
    );
    let (h, h0) = (f(&s, "height_mm"), f(&uncut, "height_mm"));
    assert!((h - h0).abs() < 0.1 * h0, "H = {h} vs uncut {h0}");
    // Narrower still (dθ = 1e-3: 0.02 mm at the rim) cannot be meshed at this edge: the
    // mesher says which feature and what to change, at once.
    let (c, e, _) = simulate(
        "alpha-tiny",
        &bilayer(20.0, &wedges(10, 1e-3, 0.4), 1.05, 2.5, PAPER),
        &[],
    );
    assert_eq!(c, Some(1), "{e}");
    assert!(
        e.contains("0.0200 mm wide") && e.contains("smaller edge length"),
        "{e}"
    );
}

#[test]
fn alpha_at_the_petal_limit_still_gives_a_stable_cup() {
    // Petals exactly 1.0 mm wide at r̄R (the default manufacturing limit):
    // dθ = 2π/10 − 1.0/(0.4·20) = 0.50332 rad, α = 0.673 — two thirds of the top removed.
    let gap = std::f64::consts::TAU / 10.0 - 1.0 / 8.0;
    let (code, err, s) = simulate(
        "petal",
        &bilayer(20.0, &wedges(10, gap, 0.4), 1.15, 2.5, PAPER),
        &[],
    );
    assert_equilibrium("petal limit", code, &err, &s);
    let alpha = 10.0 * gap * (1.0 - 0.16) / std::f64::consts::TAU;
    assert!((f(&s, "alpha") - alpha).abs() < 1e-3, "α = {}", s["alpha"]);
    assert_eq!(s["stable"], true);
    assert!(f(&s, "height_mm") > 1.0 && f(&s, "energy") > 0.0);
}

#[test]
fn very_thin_gaps_are_refused_with_the_fix() {
    // dθ = 0.005: 0.1 mm at the rim of a 20 mm disc, under half the 2.5 mm edge.
    let (c, e, s) = simulate(
        "thin-gap",
        &bilayer(20.0, &wedges(10, 0.005, 0.4), 1.15, 2.5, PAPER),
        &[],
    );
    assert_eq!(c, Some(1), "{e}");
    assert!(
        e.contains("0.1000 mm wide") && e.contains("smaller edge length"),
        "{e}"
    );
    assert_eq!(s["converged"], false);
}

#[test]
fn thin_laminate_ends_in_a_diagnostic_naming_where_it_stopped() {
    // h/R = 0.005 (two 0.05 mm layers on a 20 mm disc) at λ = 1.0005. Known limitation
    // (reported on issue 21): Newton stagnates at |g| ≈ 5e-5 on the first continuation step
    // on this mesh. What is required here: no NaN, no panic, a bounded run and a message
    // that says where and how it failed.
    let layers = r#"{"bottom":{"thickness_mm":0.05,"youngs_kpa":115.5,"poisson":0.491},
                     "top":{"thickness_mm":0.05,"youngs_kpa":445.8,"poisson":0.347}}"#;
    let start = std::time::Instant::now();
    let (c, e, s) = simulate(
        "thin-laminate",
        &bilayer(20.0, UNCUT, 1.0005, 2.5, layers),
        &[],
    );
    assert!(start.elapsed().as_secs() < 60, "bounded time");
    match c {
        Some(0) => {
            assert_equilibrium("thin laminate", c, &e, &s);
            // κR²/h far above the ≈ 4.6 of the first bifurcation: the disc is not a
            // spherical cap but buckled (cylinder-like, k = 2).
            assert_eq!(s["mode_k"], 2);
        }
        _ => {
            assert_eq!(c, Some(1), "{e}");
            assert!(e.contains("lambda =") && e.contains("residual"), "{e}");
            assert_eq!(s["converged"], false);
            assert!(
                s["error"].as_str().is_some_and(|m| !m.contains("NaN")),
                "{s}"
            );
        }
    }
}

/// `design` on a coarse mesh: one cut count, a few SQP iterations.
fn coarse_design(
    name: &str,
    target: &Path,
    extra: &[&str],
) -> (Option<i32>, String, serde_json::Value) {
    let d = scratch(name);
    let out = d.join("out");
    let mut args = vec![
        "design",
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
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let o = kiri(&args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!err.contains("panicked"), "{name}: panic: {err}");
    let v =
        serde_json::from_str(&std::fs::read_to_string(out.join("design.json")).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(&d);
    (o.status.code(), err, v)
}

#[test]
fn nearly_flat_target_needs_almost_no_prestretch() {
    // A paraboloid 0.5 mm high over a 20 mm rim: curvature 2H/R² = 0.0025 /mm, 1/30 of the
    // hemisphere's, so by laminate theory λ − 1 is ~1/30 of the hemisphere's ≈ 0.16.
    let d = scratch("flat-target");
    let obj = d.join("flat.obj");
    let o = kiri(&[
        "make-target",
        "--shape",
        "paraboloid",
        "--radius-mm",
        "20",
        "--height-mm",
        "0.5",
        "--rings",
        "12",
        "--out",
        obj.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (code, err, v) = coarse_design("flat", &obj, &[]);
    assert!(code == Some(0) || code == Some(3), "{code:?}: {err}");
    let r = &v["result"];
    let lambda = f(r, "lambda");
    assert!(lambda > 1.0 && lambda < 1.05, "λ = {lambda}");
    let rms = f(&r["verified"]["distances"], "rms_mm");
    assert!(
        rms.is_finite() && rms < 0.5,
        "a 0.5 mm high target fitted within 0.5 mm: {rms}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn target_larger_than_the_disc_is_reported_not_reached() {
    // The hemisphere (area 1018 mm²) from a disc held at R = 10 mm: even stretched by
    // λ_max = 1.4 in both directions the disc covers 2·π·10² = 616 mm². Not reached, exit 3,
    // with the distance and what binds.
    let target = repo().join("targets/hemisphere.obj");
    let (code, err, v) = coarse_design("too-large", &target, &["--radius-mm", "10"]);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("above the 5% tolerance") && err.contains("binding"),
        "{err}"
    );
    let r = &v["result"];
    assert_eq!(r["reached"], false);
    assert_eq!(f(r, "radius_mm"), 10.0);
    let pct = f(&r["verified"]["distances"], "rms_pct");
    assert!(pct > 5.0 && pct.is_finite(), "RMS {pct}% of L");
}

/// `targets/hemisphere.obj` with every triangle (a, b, c) split into the two triangles
/// (a, p, c), (p, b, c) and the sliver (a, b, p), p the midpoint of ab moved towards c by
/// `rel` of the triangle's height over ab: the same surface (to O(rel) of the height), one
/// sliver per original face, still a consistently oriented manifold. Returns the OBJ text
/// and the sliver's smallest angle (degrees).
fn hemisphere_with_slivers(rel: f64) -> (String, f64) {
    let t = kiri_mesh::TargetSurface::load_obj(&repo().join("targets/hemisphere.obj")).unwrap();
    let mut v = t.vertices.clone();
    let mut faces = Vec::new();
    let mut least_angle = f64::INFINITY;
    let sub = |p: [f64; 3], q: [f64; 3]| [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    let dot = |p: [f64; 3], q: [f64; 3]| p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
    for &[a, b, c] in &t.faces {
        let (pa, pb, pc) = (v[a], v[b], v[c]);
        let mid = [0, 1, 2].map(|k| 0.5 * (pa[k] + pb[k]));
        let p = [0, 1, 2].map(|k| mid[k] + rel * (pc[k] - mid[k]));
        let ip = v.len();
        v.push(p);
        faces.extend([[a, ip, c], [ip, b, c], [a, b, ip]]);
        // The sliver's angle at a: between ab and ap.
        let (u, w) = (sub(pb, pa), sub(p, pa));
        let cos = dot(u, w) / (dot(u, u).sqrt() * dot(w, w).sqrt());
        least_angle = least_angle.min(cos.clamp(-1.0, 1.0).acos().to_degrees());
    }
    let mut obj = String::from("# targets/hemisphere.obj with a sliver in every face\n");
    for p in &v {
        obj.push_str(&format!("v {:.12} {:.12} {:.12}\n", p[0], p[1], p[2]));
    }
    for f in &faces {
        obj.push_str(&format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1));
    }
    (obj, least_angle)
}

#[test]
fn target_with_slivers_designs_like_the_clean_one() {
    // Every face of the hemisphere target gets a sliver whose least angle is below 0.1°:
    // the closest-point queries and the alignment must not care. The surface is the same
    // (to 1e-3 of a face height), so one shape must be as far from either target, and the
    // coarse design must come out as for the clean target.
    let d = scratch("slivers");
    let obj = d.join("slivers.obj");
    let (text, angle) = hemisphere_with_slivers(1e-3);
    assert!(angle < 0.1, "least sliver angle {angle}°");
    std::fs::write(&obj, text).unwrap();
    // The two coarse designs side by side.
    let clean_target = repo().join("targets/hemisphere.obj");
    let ((code, err, v), (clean_code, clean_err, clean)) = std::thread::scope(|s| {
        let sliver = s.spawn(|| coarse_design("slivers-design", &obj, &[]));
        let clean = coarse_design("slivers-clean", &clean_target, &[]);
        (sliver.join().unwrap(), clean)
    });
    assert!(code == Some(0) || code == Some(3), "{code:?}: {err}");
    assert!(
        clean_code == Some(0) || clean_code == Some(3),
        "{clean_code:?}: {clean_err}"
    );
    let (r, c) = (&v["result"], &clean["result"]);
    for k in ["lambda", "radius_mm", "gap_rad", "inner_ratio"] {
        assert!(f(r, k).is_finite(), "{k} = {}", r[k]);
    }
    assert_eq!(r["verified"]["stable"], true, "{}", r["verified"]);
    // The clean design's shape measured against both targets.
    let design = serde_json::to_string(&clean).unwrap();
    let distance_to = |name: &str, target: &Path| {
        let (code, err, s) = simulate(name, &design, &["--target", target.to_str().unwrap()]);
        assert_eq!(code, Some(0), "{name}: {err}");
        f(&s["target_distance"], "rms_mm")
    };
    let (to_slivers, to_clean) = (
        distance_to("slivers-shape", &obj),
        distance_to("clean-shape", &clean_target),
    );
    // Measured: the slivers' extra vertices sample the target→shell half differently,
    // 0.26% (2.263 against 2.269 mm); 1% is well above that.
    assert!(
        (to_slivers - to_clean).abs() <= 0.01 * to_clean,
        "one shape: RMS {to_slivers} mm to the target with slivers, {to_clean} mm to the clean one"
    );
    let (rms, rms_clean) = (
        f(&r["verified"]["distances"], "rms_mm"),
        f(&c["verified"]["distances"], "rms_mm"),
    );
    eprintln!(
        "slivers: λ {} R {} rms {rms} mm; clean: λ {} R {} rms {rms_clean} mm; clean shape to slivers {to_slivers} mm, to clean {to_clean} mm",
        r["lambda"], r["radius_mm"], c["lambda"], c["radius_mm"]
    );
    // Four SQP steps from the same start end where each evaluation's continuation path
    // leads them, and the two objectives differ slightly (above): measured 0.6% and 5.1%
    // apart at two solver versions. 10% is above that and far below what a sliver-induced
    // failure would give.
    assert!(
        (rms - rms_clean).abs() <= 0.1 * rms_clean,
        "RMS {rms} mm with slivers vs {rms_clean} mm clean"
    );
    let _ = std::fs::remove_dir_all(&d);
}
