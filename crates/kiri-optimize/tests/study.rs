//! The α–λ study on a coarse mesh of the paper's disc (R = 20 mm, n_c = 10, r̄ = 0.4, edge
//! 3 mm, about 400 faces per point): a resumed run, a sharded run and a single
//! `find_critical` give the same map as an uninterrupted run.

use std::path::{Path, PathBuf};

use kiri_optimize::study::{
    load_points, merge, run_alpha_lambda, AlphaLambdaStudy, Shard, StudyError, StudyModel, MAP_CSV,
    POINTS_FILE, SETTINGS_FILE,
};
use kiri_shell::design::Design;
use kiri_shell::stability::critical::{find_critical, CriticalSettings};

const ALPHAS: [f64; 3] = [0.2, 0.25, 0.3];
const EDGE_MM: f64 = 3.0;
const STOP_FRACTION: f64 = 0.05;

fn study() -> AlphaLambdaStudy {
    let Ok(Design::Bilayer(base)) = serde_json::from_str(
        r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.0}"#,
    ) else {
        unreachable!("a bilayer design")
    };
    AlphaLambdaStudy {
        base,
        n_c: vec![10],
        rbar: vec![0.4],
        alpha: ALPHAS.to_vec(),
        edge_mm: EDGE_MM,
        lambda_max: 1.5,
        stop_fraction: STOP_FRACTION,
        // This test compares with `find_critical` itself.
        model: StudyModel::Full,
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kiri-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn run(dir: &Path, shard: Shard, threads: usize) -> kiri_optimize::study::StudyOutcome {
    pool(threads)
        .install(|| run_alpha_lambda(&study(), dir, shard, &|_| {}))
        .unwrap()
}

/// map.csv without its wall_s column (the only one that depends on the run).
fn map_without_wall(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join(MAP_CSV)).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let wall = header.iter().position(|h| *h == "wall_s").unwrap();
    text.lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f.remove(wall);
            f.join(",") + "\n"
        })
        .collect()
}

/// One uninterrupted run, then: (1) a copy of its directory with the last point missing and
/// the second one's line torn mid-way (an interrupt during the write) is resumed: the torn
/// line is dropped, only the two missing points are solved, and the map is identical; (2)
/// shards 0/2 and 1/2 run separately and merged give the identical map; (3) each λ_bif is
/// what `find_critical` finds for the same design written by hand with dθ = 2πα/(n_c(1 − r̄²)).
#[test]
fn resume_shards_and_critical_agree_with_one_run() {
    let full = scratch("full");
    let out = run(&full, Shard::ALL, 2);
    assert_eq!((out.solved, out.skipped), (3, 0));
    assert_eq!(out.records.len(), 3);
    for r in &out.records {
        // The paper's disc at these α: the ten-fold cup buckles into two lobes shortly
        // above λ = 1 (coarse mesh: somewhere in 1.0–1.3).
        let l = r
            .lambda_bif
            .unwrap_or_else(|| panic!("{}: {:?}", r.key, r.error));
        assert!(l > 1.0 && l < 1.3, "{}: λ_bif = {l}", r.key);
        assert_eq!(r.mode_k, Some(2), "{}", r.key);
        assert!(r.lambda_cross.is_none());
    }
    let want = map_without_wall(&full);
    assert_eq!(want.lines().count(), 4);

    // (1) Interrupted: first line whole, second torn, third never written.
    let resumed = scratch("resumed");
    std::fs::create_dir_all(&resumed).unwrap();
    std::fs::copy(full.join(SETTINGS_FILE), resumed.join(SETTINGS_FILE)).unwrap();
    let text = std::fs::read_to_string(full.join(POINTS_FILE)).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    let torn = &lines[1][..lines[1].len() / 2];
    std::fs::write(resumed.join(POINTS_FILE), format!("{}\n{torn}", lines[0])).unwrap();
    let before = load_points(&resumed.join(POINTS_FILE)).unwrap();
    assert_eq!((before.records.len(), before.dropped), (1, 1));
    let again = run(&resumed, Shard::ALL, 1);
    assert_eq!((again.solved, again.skipped), (2, 1));
    assert_eq!(map_without_wall(&resumed), want, "resumed map differs");
    // The kept point was not solved again: its record, wall time included, is the first run's.
    assert_eq!(again.records[0], out.records[0]);
    let after = load_points(&resumed.join(POINTS_FILE)).unwrap();
    assert_eq!((after.records.len(), after.dropped), (3, 0));

    // (2) Two shards, then merged.
    let (s0, s1, merged) = (scratch("shard0"), scratch("shard1"), scratch("merged"));
    let a = run(&s0, Shard { index: 0, count: 2 }, 1);
    let b = run(&s1, Shard { index: 1, count: 2 }, 1);
    assert_eq!((a.records.len(), b.records.len()), (2, 1));
    let m = merge(&[s0.clone(), s1.clone()], &merged).unwrap();
    assert_eq!((m.records.len(), m.repeated, m.dropped), (3, 0, 0));
    assert_eq!(map_without_wall(&merged), want, "merged map differs");

    // A directory holding other settings is refused before any work.
    let mut other = study();
    other.edge_mm = 2.5;
    let e = run_alpha_lambda(&other, &full, Shard::ALL, &|_| {}).unwrap_err();
    assert!(matches!(e, StudyError::Mismatch(_)), "{e}");
    let other_dir = scratch("other");
    std::fs::create_dir_all(&other_dir).unwrap();
    std::fs::write(
        other_dir.join(SETTINGS_FILE),
        r#"{"study":"alpha-lambda","format":1,"edge_mm":2.5}"#,
    )
    .unwrap();
    let e = merge(&[full.clone(), other_dir.clone()], &scratch("bad-merge")).unwrap_err();
    assert!(matches!(e, StudyError::Mismatch(_)), "{e}");

    // (3) The middle point against find_critical on a hand-written design.
    let r = &out.records[1];
    let dtheta = 2.0 * std::f64::consts::PI * r.alpha / (10.0 * (1.0 - 0.4 * 0.4));
    assert!((r.dtheta - dtheta).abs() < 1e-12);
    let design: Design = serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.0,
            "pattern":{{"n_c":10,"gap_rad":{dtheta},"inner_ratio":0.4}},
            "mesh":{{"edge_mm":{EDGE_MM}}}}}"#
    ))
    .unwrap();
    let settings = CriticalSettings {
        max_param: 1.5,
        stop_fraction: STOP_FRACTION,
        ..Default::default()
    };
    let c = pool(1)
        .install(|| find_critical(&design, &settings))
        .unwrap();
    let l = r.lambda_bif.unwrap();
    assert!(
        (c.critical - l).abs() <= settings.tol,
        "study λ_bif {l} vs find_critical {}",
        c.critical
    );
    assert_eq!(Some(c.mode_k), r.mode_k);
    assert_eq!(Some(c.faces), r.faces);

    for d in [full, resumed, s0, s1, merged, other_dir] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The sector model (`auto` at n_c = 10) and the full disc agree on the paper disc at 2 mm:
/// λ_bif within 1e-3 (they solve different meshes of the same disc, cyclic and free;
/// results/alpha_lambda_models.md has the whole sweep) and the mode k = 2. `auto` runs
/// the full disc at n_c = 2, records which model ran, and the model is part of the
/// settings: a rerun with another model is refused; a `study.json` without the field (made
/// before studies had a model) is a full-disc study.
#[test]
fn sector_and_full_agree_and_auto_picks_by_gap_count() {
    let with = |model, n_c: Vec<usize>| AlphaLambdaStudy {
        n_c,
        alpha: vec![0.2, 0.3],
        edge_mm: 2.0,
        lambda_max: 1.2,
        model,
        ..study()
    };
    let run_in = |dir: &Path, model, n_c: Vec<usize>, threads: usize| {
        pool(threads).install(|| run_alpha_lambda(&with(model, n_c), dir, Shard::ALL, &|_| {}))
    };
    let (auto_dir, full_dir) = (scratch("auto"), scratch("full-model"));
    let auto = run_in(&auto_dir, StudyModel::Auto, vec![2, 10], 2).unwrap();
    let full = run_in(&full_dir, StudyModel::Full, vec![10], 2).unwrap();
    assert_eq!((auto.records.len(), full.records.len()), (4, 2));
    for r in &auto.records {
        let want = if r.n_c == 2 {
            StudyModel::Full
        } else {
            StudyModel::Sector
        };
        assert_eq!(r.model, want, "{}", r.key);
    }
    let sector: Vec<_> = auto.records.iter().filter(|r| r.n_c == 10).collect();
    for (s, f) in sector.iter().zip(&full.records) {
        assert_eq!(s.key, f.key);
        assert_eq!(f.model, StudyModel::Full);
        let (ls, lf) = (s.lambda_bif.unwrap(), f.lambda_bif.unwrap());
        assert!(
            (ls - lf).abs() < 1e-3,
            "{}: sector {ls} vs full {lf}",
            s.key
        );
        assert_eq!((s.mode_k, f.mode_k), (Some(2), Some(2)), "{}", s.key);
        assert!(s.last_change.unwrap() <= 1e-6, "{}", s.key);
        // λ_cross: the broken state's energy meets the symmetric one at λ_bif
        // (supercritical) or below it (subcritical), never above; the full model does not
        // compute it.
        let kind = s.crossing.as_deref().unwrap_or("");
        let lc = s
            .lambda_cross
            .unwrap_or_else(|| panic!("{}: {kind}", s.key));
        match kind {
            "supercritical" => assert_eq!(lc, ls, "{}", s.key),
            "subcritical" => assert!(lc < ls, "{}: {lc} vs {ls}", s.key),
            other => panic!("{}: {other}", s.key),
        }
        assert!(f.lambda_cross.is_none() && f.crossing.is_none());
    }
    let csv = std::fs::read_to_string(auto_dir.join(MAP_CSV)).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "model").unwrap();
    let models: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(col).unwrap())
        .collect();
    assert_eq!(models, ["full", "full", "sector", "sector"]);

    // Another model in the same directory is refused; a study.json without the field is the
    // full disc's: the full study resumes in it (nothing solved again), auto is refused.
    let e = run_in(&auto_dir, StudyModel::Full, vec![2, 10], 1).unwrap_err();
    assert!(matches!(e, StudyError::Mismatch(_)), "{e}");
    let settings = full_dir.join(SETTINGS_FILE);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&settings).unwrap()).unwrap();
    assert_eq!(v["model"], "full");
    v.as_object_mut().unwrap().remove("model");
    std::fs::write(&settings, v.to_string()).unwrap();
    let again = run_in(&full_dir, StudyModel::Full, vec![10], 1).unwrap();
    assert_eq!((again.solved, again.skipped), (0, 2));
    let e = run_in(&full_dir, StudyModel::Auto, vec![10], 1).unwrap_err();
    assert!(matches!(e, StudyError::Mismatch(_)), "{e}");
    // An explicit sector study cannot hold n_c = 2.
    let e = with(StudyModel::Sector, vec![2, 10])
        .validate()
        .unwrap_err();
    assert_eq!(e.field, "model");

    // The narrow-gap edge rule holds on the sector's cyclic mesh: at α = 0.02 the gaps are
    // 0.30 mm wide at the rim, a 2 mm edge is refused for the cyclic scene, and the point is
    // meshed at 1.9 gap widths.
    let narrow = AlphaLambdaStudy {
        alpha: vec![0.02],
        ..with(StudyModel::Auto, vec![10])
    };
    let p = narrow.points()[0];
    let mut d = narrow.point_design(&p).unwrap();
    let gap_mm = p.pattern().gap().unwrap().unwrap() * 20.0;
    assert!((d.mesh().edge_mm - 1.9 * gap_mm).abs() < 1e-12);
    assert!(kiri_shell::scene::Scene::cyclic(&d, 10).is_ok());
    d.mesh_mut().edge_mm = 2.0;
    assert!(kiri_shell::scene::Scene::cyclic(&d, 10).is_err());

    for d in [auto_dir, full_dir] {
        let _ = std::fs::remove_dir_all(d);
    }
}
