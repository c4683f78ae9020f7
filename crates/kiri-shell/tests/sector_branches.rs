//! The branch study with the sector model following the symmetric branch: on the paper's
//! ten-fold disc the symmetric branch exists over the whole range, is the primary branch's
//! state below the bifurcation, loses stability exactly where the Bloch-wave search says,
//! and lies above the two-fold branch it sheds.

use kiri_shell::design::Design;
use kiri_shell::reduced::sector::critical::{
    sector_critical, SectorCritical, SectorCriticalSettings,
};
use kiri_shell::stability::branches::{trace_branches, BranchSettings, SymmetricModel};

fn paper_disc() -> Design {
    serde_json::from_str(
        r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.15,
            "pattern":{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4},"mesh":{"edge_mm":2.0}}"#,
    )
    .unwrap()
}

/// The Bloch-wave search for the loss of stability of `d`'s `n`-fold state up to `max`
/// (bisected to 1e-6).
fn critical_n(d: &Design, n: usize, max: f64) -> SectorCritical {
    let settings = SectorCriticalSettings {
        step: 0.01,
        tol: 1e-6,
        max_param: max,
    };
    sector_critical(d, n, &settings).unwrap()
}

/// [`critical_n`] of the ten-fold paper disc.
fn critical(d: &Design, max: f64) -> SectorCritical {
    critical_n(d, 10, max)
}

#[test]
fn sector_model_follows_the_symmetric_branch_through_its_bifurcation() {
    let d = paper_disc();
    let settings = BranchSettings {
        from: 1.0,
        to: 1.15,
        intervals: 6,
        modes: vec![],
        symmetric: SymmetricModel::Sector,
        ..Default::default()
    };
    let r = trace_branches(&d, &settings).expect("branch study runs");
    let grid = settings.grid();
    let of = |b: usize| r.points.iter().filter(move |p| p.branch == b);
    let symmetric = r
        .origins
        .iter()
        .position(|o| o.starts_with("symmetric branch: the sector model"))
        .expect("a symmetric branch");
    // Over the whole grid, ten-fold (rim mode 0 on the disc's measure) at every load.
    assert_eq!(of(symmetric).count(), grid.len(), "{:?}", r.origins);
    assert!(of(symmetric).all(|p| p.mode_k == 0));
    // The bifurcation is the Bloch-wave search's, on the same cyclic mesh.
    let c = critical(&d, 1.15);
    assert_eq!(r.bifurcations.len(), 1);
    let b = &r.bifurcations[0];
    assert!(
        (b.param - c.critical).abs() < 1e-5 && b.mode_k == 2,
        "{b:?}"
    );
    // Stable below it, unstable above it.
    for p in of(symmetric) {
        assert_eq!(p.stable, p.param < b.param, "{p:?}");
    }
    // Below it the primary branch is the same state on the same mesh: equal energies to
    // round-off (the sector energy × n equals the disc's to 1e-14 in sector_vs_full).
    for p in of(symmetric).filter(|p| p.param < b.param && p.param > 1.0) {
        let q = of(0).find(|q| q.param == p.param).expect("primary point");
        assert!(
            (p.energy - q.energy).abs() <= 1e-9 * q.energy.abs(),
            "{} vs {}",
            p.energy,
            q.energy
        );
    }
    // Past it, the stable two-fold states lie below the symmetric saddle.
    let two_fold: Vec<_> = r
        .points
        .iter()
        .filter(|p| p.mode_k == 2 && p.stable && p.param > b.param)
        .collect();
    assert!(!two_fold.is_empty());
    for q in two_fold {
        let p = of(symmetric).find(|p| p.param == q.param).unwrap();
        assert!(q.energy < p.energy, "{q:?} vs {p:?}");
    }
}

/// The paper's disc sheds its two-fold branch at a supercritical pitchfork (the branch
/// study's E_k0 − E_k2 grows as (λ − λ_bif)², results/branches_sector.md): a step below
/// λ_bif the two-fold state falls back to the symmetric one, so λ_cross = λ_bif; a step
/// above it, the two-fold state is lower by an energy of order c·δ² (c ≈ 5e3 kPa·mm³ from
/// that table: 0.5 at δ = 0.01), positive and small against E.
#[test]
fn the_paper_disc_crosses_at_its_bifurcation() {
    use kiri_shell::reduced::sector::crossing::{energy_crossing, CrossingKind, CrossingSettings};
    let d = paper_disc();
    let c = critical(&d, 1.2);
    let x = energy_crossing(
        &d,
        10,
        c.critical,
        c.bracket,
        c.harmonic,
        &CrossingSettings::default(),
    )
    .unwrap();
    eprintln!("{x:?}");
    assert_eq!(x.kind, CrossingKind::Supercritical);
    assert_eq!(x.lambda_cross, c.critical);
    assert_eq!(x.mode_k, 2);
    assert!(
        x.energy_gap_above > 0.05 && x.energy_gap_above < 5.0,
        "{x:?}"
    );
}

/// A paper-vhb disc of R = 20 mm with `n_c` gaps of `gap_rad` from r̄ = 0.4, on an
/// `edge_mm` mesh: its loss of stability (Bloch search to 1.3) and the energy crossing of
/// its broken branch.
fn crossing_of(
    n_c: usize,
    gap_rad: f64,
    edge_mm: f64,
) -> (
    SectorCritical,
    Result<
        kiri_shell::reduced::sector::crossing::EnergyCrossing,
        kiri_shell::reduced::sector::critical::SectorCriticalError,
    >,
) {
    use kiri_shell::reduced::sector::crossing::{energy_crossing, CrossingSettings};
    let d: Design = serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.2,
            "pattern":{{"n_c":{n_c},"gap_rad":{gap_rad},"inner_ratio":0.4}},
            "mesh":{{"edge_mm":{edge_mm}}}}}"#
    ))
    .unwrap();
    let c = critical_n(&d, n_c, 1.3);
    let x = energy_crossing(
        &d,
        n_c,
        c.critical,
        c.bracket,
        c.harmonic,
        &CrossingSettings::default(),
    );
    (c, x)
}

/// The six-gap disc at α = 0.15 (results/alpha_lambda_grid) sheds its two-fold branch at a
/// subcritical pitchfork: the two-fold state persists below λ_bif, lower than the symmetric
/// one, and ends there without the energies crossing. The end is bisected to 1e-4
/// (relative) and lies below λ_bif.
#[test]
fn a_subcritical_branch_end_is_bisected_below_the_bifurcation() {
    let (c, x) = crossing_of(6, 0.18699956271367815, 1.5);
    assert_eq!(c.harmonic, 2);
    let e = x
        .expect_err("no crossing: the broken branch ends first")
        .to_string();
    let numbers: Vec<f64> = e
        .split(|ch: char| !(ch.is_ascii_digit() || ch == '.'))
        .filter_map(|w| w.parse().ok())
        .collect();
    assert!(e.contains("subcritical") && e.contains("bisected"), "{e}");
    let (last, beyond) = (numbers[0], numbers[1]);
    assert!(
        beyond < last && last < c.critical,
        "{e}, λ_bif = {}",
        c.critical
    );
    assert!(last - beyond <= 1e-4 * last, "{e}");
}

/// The four-gap disc at α = 0.1 (2 mm mesh) sheds its two-fold branch at a subcritical
/// pitchfork whose broken state crosses the symmetric one below λ_bif: the crossing is
/// bisected to 1e-4 (relative).
#[test]
fn a_subcritical_crossing_is_bisected_below_the_bifurcation() {
    use kiri_shell::reduced::sector::crossing::CrossingKind;
    let (c, x) = crossing_of(4, 0.18699956271367818, 2.0);
    let x = x.unwrap();
    assert_eq!(x.kind, CrossingKind::Subcritical, "{x:?}");
    assert!(x.lambda_cross < c.critical, "{x:?}, λ_bif = {}", c.critical);
    assert!(
        x.precision > 0.0 && x.precision <= 1e-4 * x.lambda_cross,
        "{x:?}"
    );
    assert!(x.energy_gap_above > 0.0, "{x:?}");
}

/// The branch study (`--model sector`, k = 2 multi-start) of a paper-vhb disc of R = 20 mm
/// with `n_c` gaps of `gap_rad` from r̄ = 0.4 on a 2 mm mesh, over `(from, to, intervals)`.
fn sector_study(
    n_c: usize,
    gap_rad: f64,
    (from, to, intervals): (f64, f64, usize),
) -> kiri_shell::stability::branches::BranchReport {
    let d: Design = serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.2,
            "pattern":{{"n_c":{n_c},"gap_rad":{gap_rad},"inner_ratio":0.4}},
            "mesh":{{"edge_mm":2.0}}}}"#
    ))
    .unwrap();
    let mut settings = BranchSettings::for_design(&d, from, to, intervals, &[], &[2]).unwrap();
    settings.symmetric = SymmetricModel::Sector;
    trace_branches(&d, &settings).unwrap()
}

/// A branch study's energy crossing is narrowed to 1e-4 (relative) inside its grid bracket:
/// the four-gap disc at α = 0.1 (2 mm mesh, grid 1.19, 1.21, 1.23) sheds a two-fold branch
/// at λ_bif ≈ 1.2146 that persists below it and crosses the four-fold symmetric state
/// between 1.19 and 1.21. The symmetric state is there twice, independently: the full
/// disc's minimizer (the primary branch, four-fold below λ_bif) and the sector model. Both
/// crossings with the two-fold branch are narrowed, each bracket holds a sign change of
/// E_sym − E_k2 by construction, and the two agree within their brackets.
#[test]
fn a_branch_study_narrows_its_energy_crossing() {
    let r = sector_study(4, 0.18699956271367818, (1.19, 1.23, 2));
    let two_fold = r
        .points
        .iter()
        .find(|p| p.mode_k == 2)
        .expect("a two-fold branch")
        .branch;
    let narrowed: Vec<_> = r
        .crossings
        .iter()
        .filter(|c| c.branches[1] == two_fold && c.modes == [4, 2])
        .collect();
    assert_eq!(narrowed.len(), 2, "{:?}", r.crossings);
    for c in &narrowed {
        assert!(c.bracket[0] > 1.19 && c.bracket[1] < 1.21, "{c:?}");
        assert!(c.bracket[0] <= c.param && c.param <= c.bracket[1], "{c:?}");
        assert!(c.precision > 0.0 && c.precision <= 1e-4 * c.param, "{c:?}");
        assert_eq!(
            c.sign_above, 1,
            "the two-fold state is the lower one above: {c:?}"
        );
    }
    let (a, b) = (narrowed[0], narrowed[1]);
    assert!(
        (a.param - b.param).abs() <= a.precision + b.precision,
        "primary {a:?} and sector {b:?}"
    );
}

/// Past the fold that ends a subcritical branch, pseudo-arclength continuation follows its
/// unstable part back to the bifurcation it came from: the six-gap disc at α = 0.15 (2 mm
/// mesh) sheds its two-fold branch at λ_bif, the stable branch runs down to a fold below
/// it, and the path around the fold is a saddle (one negative eigenvalue, the stable
/// branch's zero eigenvalue crossing at the fold) whose load rises from the fold towards
/// λ_bif while its lowest eigenvalue rises towards zero, meeting the symmetric branch
/// where that one loses stability: the path ends at its first state whose rim wave is below
/// 0.1% of R (at the 1% of R of the rim-mode threshold it is 0.01 below λ_bif here, and at
/// a pitchfork the wave's square falls linearly to zero at λ_bif, so a tenth of the wave
/// is a hundredth of that distance: the bound below leaves a factor 10).
#[test]
fn the_unstable_part_past_a_fold_rejoins_the_bifurcation() {
    let r = sector_study(6, 0.18699956271367815, (1.15, 1.2, 5));
    let bif = r
        .bifurcations
        .first()
        .expect("the six-fold branch loses stability")
        .param;
    let fold = r
        .ends
        .iter()
        .find(|e| e.kind == "fold" && e.mode_k == 2 && e.last < bif)
        .unwrap_or_else(|| panic!("a fold below λ_bif = {bif}: {:?}", r.ends));
    let path = r
        .origins
        .iter()
        .position(|o| o.starts_with("pseudo-arclength around the fold"))
        .unwrap_or_else(|| panic!("no path past the fold: {:?}", r.origins));
    let pts: Vec<_> = r.points.iter().filter(|p| p.branch == path).collect();
    assert!(pts.len() >= 5, "{pts:?}");
    // From the second point on: saddles with rising load and rising lowest eigenvalue.
    for w in pts[1..].windows(2) {
        assert!(w[1].param > w[0].param, "{w:?}");
    }
    let last = pts.last().unwrap();
    assert!((last.param - bif).abs() < 1e-3, "{last:?}, bif {bif}");
    let inner = &pts[1..pts.len() - 1];
    for p in inner {
        assert!(!p.stable && p.min_eigenvalue < 0.0, "{p:?}");
        assert!(
            p.param > fold.last - 1e-4 && p.param < bif,
            "{p:?}, bif {bif}"
        );
    }
    let tail = &inner[inner.len() - 4..];
    for w in tail.windows(2) {
        assert!(w[1].min_eigenvalue > w[0].min_eigenvalue, "{tail:?}");
    }
}
