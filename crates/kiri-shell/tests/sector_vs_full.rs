//! The one-sector model with cyclic symmetry against the full disc on the same (cyclic)
//! mesh: the energy of the symmetric branch, the Bloch spectra against the disc Hessian's,
//! and the critical load of the symmetric branch.

use faer::Mat;
use kiri_shell::design::Design;
use kiri_shell::energy::shell::{Shell, NO_DOF};
use kiri_shell::reduced::sector::bloch::{
    dense_eigenvalues, dense_matrix, pinned_components, Harmonic, Rigid,
};
use kiri_shell::reduced::sector::critical::{
    sector_critical, SectorBranch, SectorCriticalSettings,
};
use kiri_shell::reduced::sector::pattern::SectorPattern;
use kiri_shell::solve::continuation::{continue_to, ContinuationSettings};
use kiri_shell::solve::newton::NewtonSolver;
use kiri_shell::stability::critical::{find_critical_on, CriticalSettings};

/// A paper-vhb kirigami disc (R = 20 mm, r̄ = 0.4) with `n_c` gaps of width `gap` (rad)
/// meshed at `edge` (mm).
fn kirigami(edge: f64, n_c: usize, gap: f64) -> Design {
    serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb",
            "pattern":{{"n_c":{n_c},"gap_rad":{gap},"inner_ratio":0.4}},"lambda":1.1,
            "mesh":{{"edge_mm":{edge}}}}}"#
    ))
    .unwrap()
}

/// Energy (kPa·mm³) and pinned-gradient norm of the full shell at `x`.
fn full_energy_and_residual(shell: &Shell, x: &[f64], pins: &[usize; 6]) -> (f64, f64) {
    let mut g = vec![0.0; shell.n_dofs()];
    let e = shell.evaluate(x, &mut g, None).unwrap();
    for &p in pins {
        g[p] = 0.0;
    }
    (e, g.iter().map(|v| v * v).sum::<f64>().sqrt())
}

/// Largest difference (mm) between the two states' distances from the centre (vertex 0)
/// to every vertex: a comparison of shapes that ignores where the pins put them.
fn shape_difference(a: &[f64], b: &[f64], n_vertices: usize) -> f64 {
    let dist = |x: &[f64], v: usize| {
        ((x[3 * v] - x[0]).powi(2) + (x[3 * v + 1] - x[1]).powi(2) + (x[3 * v + 2] - x[2]).powi(2))
            .sqrt()
    };
    (0..n_vertices)
        .map(|v| (dist(a, v) - dist(b, v)).abs())
        .fold(0.0, f64::max)
}

/// The paper pattern (n_c = 10, dθ = 0.1) at λ = 1.04 on a 1.5 mm cyclic mesh: the sector
/// solution repeated ten times is an equilibrium of the full disc (free gradient 1e-7 of
/// the flat state's or less: the sector solve's tolerance is 1e-8), its energy is ten times
/// the sector's to 1e-6 (measured: 1e-16, both sum the same face energies), and the full
/// solver's own continuation from flat on the same mesh reaches the same energy and height
/// (to 1e-6: both solutions meet the 1e-8 gradient tolerance, which bounds their energy
/// difference far below that), with the same shape (distances from the centre within
/// 1e-6 R).
#[test]
fn sector_energy_is_the_full_disc_energy_over_n() {
    let d = kirigami(1.5, 10, 0.1);
    let lambda = 1.04;
    let t = std::time::Instant::now();
    let mut branch = SectorBranch::new(&d, 10, 0.02).unwrap();
    let sample = branch.sample(lambda).unwrap();
    let t_sector = t.elapsed().as_secs_f64();
    let y = branch.states.last().unwrap().1.clone();
    let scene = &branch.scene;
    let shell = scene.shell_at(lambda).unwrap();
    let x = branch.solver.map().replicate(&y);
    let (e_rep, r_rep) = full_energy_and_residual(&shell, &x, &scene.pins);
    let (_, r_flat) = full_energy_and_residual(&shell, &shell.flat_state(), &scene.pins);
    let rel_rep = sample.energy / e_rep - 1.0;

    let t = std::time::Instant::now();
    let mut newton = NewtonSolver::new(&shell, &scene.pins, d.solver().newton.clone()).unwrap();
    let mut xf = shell.flat_state();
    let settings = ContinuationSettings {
        max_step: Some(0.02),
        ..Default::default()
    };
    let report = continue_to(
        &mut newton,
        &settings,
        "lambda",
        1.0,
        lambda,
        &mut xf,
        &|p| scene.shell_at(p).unwrap(),
        &|s, n| n.residual(s, &s.flat_state()).ok(),
        &mut |_| {},
    )
    .unwrap();
    let t_full = t.elapsed().as_secs_f64();
    let (e_full, _) = full_energy_and_residual(&shell, &xf, &scene.pins);
    let rel_full = sample.energy / e_full - 1.0;
    let shape = shape_difference(&x, &xf, shell.n_vertices());
    println!(
        "{} faces ({} per sector): sector×10 {:.12e} ({t_sector:.2} s), replicated {e_rep:.12e} \
         (rel {rel_rep:.2e}, full residual {r_rep:.2e} vs flat {r_flat:.2e}), full solve \
         {e_full:.12e} ({t_full:.2} s, {} steps; rel {rel_full:.2e}); shapes differ by \
         {shape:.2e} mm; lowest per harmonic {:?}",
        shell.faces.len(),
        branch.solver.map().faces,
        sample.energy,
        report.steps.len(),
        sample.lowest
    );
    assert!(rel_rep.abs() < 1e-6, "replicated energy off by {rel_rep:e}");
    assert!(
        r_rep <= 1e-7 * r_flat,
        "not a full-disc equilibrium: {r_rep:e}"
    );
    assert!(
        rel_full.abs() < 1e-6,
        "full solve energy off by {rel_full:e}"
    );
    assert!(shape < 1e-6 * 20.0, "shapes differ by {shape} mm");
    assert!(
        sample.lowest.iter().all(|&m| m > 0.0),
        "state must be stable here"
    );
}

/// Dense Hessian of the whole shell (all DOFs, no pins) at `x`.
fn full_hessian(shell: &Shell, x: &[f64]) -> Mat<f64> {
    let n = shell.n_dofs();
    let mut h = Mat::<f64>::zeros(n, n);
    let mut g = vec![0.0; n];
    let mut sink = |f: usize, local: &kiri_shell::energy::midedge_face::LocalHess| {
        let st = &shell.stencils[f];
        for r in 0..21 {
            for c in 0..21 {
                if st[r] != NO_DOF && st[c] != NO_DOF {
                    h[(st[r], st[c])] += local[(r, c)];
                }
            }
        }
    };
    shell.evaluate(x, &mut g, Some(&mut sink)).unwrap();
    h
}

/// On a small six-gap disc (edge 4 mm, 1416 DOFs) bent by λ = 1.05 along its symmetric
/// branch: the union of the Bloch spectra (harmonic 0 and 3 real, 1 and 2 in real form, each
/// of those holding k and 6 − k) is the full disc Hessian's spectrum, all 1416 eigenvalues
/// (free, rigid modes included), to 1e-8 of the largest (measured: see the printout; both
/// are dense eigen-decompositions of matrices equal up to the summation order).
#[test]
fn bloch_spectra_are_the_full_disc_hessian_spectrum() {
    let n = 6;
    let d = kirigami(4.0, n, 0.3);
    let mut branch = SectorBranch::new(&d, n, 0.05).unwrap();
    branch.sample(1.05).unwrap();
    let y = branch.states.last().unwrap().1.clone();
    let shell = branch.scene.shell_at(1.05).unwrap();
    let map = branch.solver.map();
    let entries = branch.solver.entries();
    let mut bloch = Vec::new();
    for k in 0..=n / 2 {
        let h = Harmonic { k, n };
        let pinned = pinned_components(map, h, Rigid::Free);
        let pattern = SectorPattern::new(&shell, map, h.parts(), &pinned);
        let m = dense_matrix(map, entries, h, Rigid::Free, &pattern);
        bloch.extend(dense_eigenvalues(&m).unwrap());
    }
    bloch.sort_by(f64::total_cmp);
    let x = map.replicate(&y);
    let full = dense_eigenvalues(&full_hessian(&shell, &x)).unwrap();
    assert_eq!(
        bloch.len(),
        full.len(),
        "the harmonics must split the DOF space"
    );
    let scale = full.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let worst = bloch
        .iter()
        .zip(&full)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "{} DOFs: largest |eigenvalue| {scale:.4e}, worst difference {worst:.3e} ({:.2e} \
         relative); lowest full {:?}, Bloch {:?}",
        full.len(),
        worst / scale,
        &full[..10],
        &bloch[..10]
    );
    assert!(worst <= 1e-8 * scale);
    // The spectrum is not trivially matched: it spans decades, with six rigid zeros.
    assert!(full[6] > 1e-9 * scale && full[5].abs() < 1e-7 * scale);
}

/// The paper pattern (n_c = 10, dθ = 0.1) on a 2 mm cyclic mesh (1110 faces): the Bloch
/// search (every harmonic's pinned lowest eigenvalue along the sector branch, root to
/// 1e-6) gives the critical λ of `find_critical` on the full disc on the same mesh within
/// 1e-3 (measured 4.3e-4, which is `find_critical`'s extrapolation error: the full disc's
/// inertia changes within ±5e-5 of the sector's value), with the same mode (k = 2).
#[test]
fn bloch_critical_load_matches_find_critical_on_the_full_disc() {
    let d = kirigami(2.0, 10, 0.1);
    let sector = sector_critical(
        &d,
        10,
        &SectorCriticalSettings {
            step: 0.01,
            tol: 1e-6,
            max_param: 1.3,
        },
    )
    .unwrap();
    let (scene, _) = kiri_shell::scene::Scene::cyclic(&d, 10).unwrap();
    let settings = CriticalSettings {
        step: Some(0.005),
        max_param: 1.3,
        ..Default::default()
    };
    let full = find_critical_on(&scene, &settings, std::time::Instant::now(), &mut |_| {}).unwrap();
    println!(
        "sector: λc = {:.6} (harmonic {}, {} samples, {:.2} s); full: λc = {:.6} (k = {}, {} \
         samples, {:.2} s); difference {:.2e}",
        sector.critical,
        sector.harmonic,
        sector.samples.len(),
        sector.wall_s,
        full.critical,
        full.mode_k,
        full.samples.len(),
        full.wall_s,
        sector.critical - full.critical
    );
    assert_eq!(sector.harmonic, 2);
    assert_eq!(full.mode_k, 2);
    assert!((sector.critical - full.critical).abs() < 1e-3);
    // Sharper than find_critical's extrapolation: the full disc's own Hessian at the
    // replicated sector equilibria is positive definite (pinned) 5e-5 below the sector's
    // λc and has the two negative eigenvalues of the k = 2 pair 5e-5 above it.
    let mut branch = SectorBranch::new(&d, 10, 0.01).unwrap();
    let mut newton = NewtonSolver::new(
        &scene.shell_at(1.0).unwrap(),
        &scene.pins,
        d.solver().newton.clone(),
    )
    .unwrap();
    let mut negative = Vec::new();
    for lambda in [sector.critical - 5e-5, sector.critical + 5e-5] {
        branch.sample(lambda).unwrap();
        let x = branch
            .solver
            .map()
            .replicate(&branch.states.last().unwrap().1);
        let shell = branch.scene.shell_at(lambda).unwrap();
        let inertia = newton.inertia_at(&shell, &x).unwrap();
        negative.push(inertia.negative);
    }
    println!("full-disc negative eigenvalues at λc ∓ 5e-5: {negative:?}");
    assert_eq!(negative, [0, 2]);
}

/// The sector solve and its Bloch eigenvalues are the same to the last bit on one thread
/// and on two (the faces are evaluated in parallel blocks and scattered in face order).
#[test]
fn sector_results_do_not_depend_on_the_thread_count() {
    let d = kirigami(2.0, 10, 0.1);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut b = SectorBranch::new(&d, 10, 0.02).unwrap();
            let s = b.sample(1.06).unwrap();
            (s.energy, s.lowest, b.states.last().unwrap().1.clone())
        })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.0.to_bits(), two.0.to_bits());
    assert!(one
        .1
        .iter()
        .zip(&two.1)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    assert!(one
        .2
        .iter()
        .zip(&two.2)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
}
