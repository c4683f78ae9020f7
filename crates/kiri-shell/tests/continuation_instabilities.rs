//! Continuation through a loss of stability, and warm starts.
//!
//! The pitchfork is the thin uniform disc's loss of axisymmetry (R/h = 50, ν = 0.5,
//! κ̄R²/h ≈ 4.60, see `branch_switching.rs`): past it the axisymmetric cap is a saddle and
//! the stable states are the k = 2 saddle-shaped ones.

use kiri_shell::design::Design;
use kiri_shell::forward::{simulate, Simulation};
use kiri_shell::warm_start::{
    resolve_from, resolve_from_state, BranchChange, BranchSignature, WarmStartOutcome,
    WarmStartSettings,
};

/// h/R² of the thin disc: κ0 = SCALE · κ̄R²/h.
const SCALE: f64 = 0.4 / 400.0;

fn thin_disc(kappa_bar: f64) -> Design {
    serde_json::from_str(&format!(
        r#"{{"kind":"uniform","domain":{{"disc":{{"radius_mm":20}}}},
            "layer":{{"thickness_mm":0.4,"youngs_kpa":300,"poisson":0.5}},
            "kappa0_per_mm":{},"mesh":{{"edge_mm":1.5}}}}"#,
        kappa_bar * SCALE
    ))
    .expect("test design parses")
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
        .install(f)
}

fn mode(sim: &Simulation) -> usize {
    sim.metrics.as_ref().expect("a disc").mode_k
}

/// From flat to κ̄ = 6 (30% past the pitchfork): the run ends on the stable k = 2 branch,
/// within a bounded number of Newton iterations (every solve counted, rejected ones too),
/// with the same bits on 1 and 2 threads. The bound is a guard with a margin over the 230
/// iterations measured, most of them creeping along the k = 2 shape's near-zero
/// orientation mode (a rotation of the mode relative to the mesh, neutral on a perfect
/// disc), where the Hessian is positive definite.
#[test]
fn continuation_past_the_pitchfork_lands_on_the_stable_k2_branch() {
    let d = thin_disc(6.0);
    let one = in_pool(1, || simulate(&d, &mut |_| {}).expect("converges"));
    let s = one.summary();
    eprintln!(
        "κ̄ = 6: {} Newton iterations, {} steps, {} rejected, E = {:.9e}, negative {}, k = {:?}",
        s.newton_iterations,
        s.continuation_steps,
        s.rejected_steps,
        s.energy,
        s.negative_eigenvalues,
        s.mode_k
    );
    assert!(s.stable, "stable final state");
    assert_eq!(mode(&one), 2);
    assert!(
        s.newton_iterations <= 300,
        "{} Newton iterations",
        s.newton_iterations
    );
    let two = in_pool(2, || simulate(&d, &mut |_| {}).expect("converges"));
    assert_eq!(one.x, two.x, "bit-identical final state on 1 and 2 threads");
    assert_eq!(
        one.continuation.total_iterations,
        two.continuation.total_iterations
    );
}

/// A warm start at a 1% larger κ0, and on the same mesh with the reference vertices moved
/// (the disc scaled by 1.01), stays on the branch within a few Newton iterations; the first
/// reaches the equilibrium continuation from flat reaches. κ0R²/h = 2.86, clear of the
/// disc's loss of axisymmetry (≈ 4.8 at ν = 0.45; at κ0 = 0.025, κ0R²/h = 4.76, scaling the
/// disc by 1.01 crosses it and the warm start rightly falls back, to the k = 2 branch).
#[test]
fn warm_start_at_a_small_change_stays_on_the_branch() {
    let d: Design = serde_json::from_str(
        r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
            "layer":{"thickness_mm":2.1,"youngs_kpa":300,"poisson":0.45},
            "kappa0_per_mm":0.015,"mesh":{"edge_mm":1.5}}"#,
    )
    .unwrap();
    let sim = in_pool(1, || simulate(&d, &mut |_| {}).expect("converges"));
    let warm = in_pool(1, || {
        resolve_from(
            &sim.scene,
            0.015 * 1.01,
            &sim,
            &WarmStartSettings::default(),
        )
        .expect("solves")
    });
    eprintln!("warm start κ0 +1%: {} iterations", warm.warm_iterations);
    assert_eq!(warm.outcome, WarmStartOutcome::SameBranch);
    assert!(warm.warm_iterations <= 10, "{}", warm.warm_iterations);
    let mut d2 = d.clone();
    d2.set_param(0.015 * 1.01);
    let cold = in_pool(1, || simulate(&d2, &mut |_| {}).expect("converges"));
    let (e_warm, e_cold) = (
        warm.simulation.continuation.last.energy,
        cold.continuation.last.energy,
    );
    assert!(
        (e_warm - e_cold).abs() <= 1e-8 * e_cold.abs(),
        "{e_warm} vs {e_cold}"
    );
    // The same topology, the reference scaled by 1.01.
    let mut scene = sim.scene.clone();
    for p in scene.mesh.vertices.iter_mut() {
        p[0] *= 1.01;
        p[1] *= 1.01;
    }
    let moved = in_pool(1, || {
        resolve_from(&scene, 0.015, &sim, &WarmStartSettings::default()).expect("solves")
    });
    eprintln!(
        "warm start, vertices moved 1%: {} iterations, {:?}",
        moved.warm_iterations, moved.outcome
    );
    assert_eq!(moved.outcome, WarmStartOutcome::SameBranch);
    assert!(moved.warm_iterations <= 10, "{}", moved.warm_iterations);
}

/// From the axisymmetric cap below the pitchfork (κ̄ = 3) to κ̄ = 6 past it: the warm solve
/// cannot stay on the branch (it is unstable there), the change is detected and the fall-back
/// continuation from flat lands on the stable k = 2 branch.
#[test]
fn warm_start_detects_a_branch_change_and_falls_back() {
    let sim = in_pool(1, || {
        simulate(&thin_disc(3.0), &mut |_| {}).expect("converges")
    });
    assert_eq!(mode(&sim), 0, "axisymmetric below the pitchfork");
    let sig = BranchSignature::of(&sim);
    assert_eq!(sig.mode_k, Some(0));
    let warm = in_pool(1, || {
        resolve_from_state(
            &sim.scene,
            6.0 * SCALE,
            &sim.x,
            &sig,
            &WarmStartSettings::default(),
        )
        .expect("solves")
    });
    eprintln!(
        "outcome {:?} after {} warm iterations",
        warm.outcome, warm.warm_iterations
    );
    match &warm.outcome {
        WarmStartOutcome::FellBack(
            BranchChange::Inertia { .. }
            | BranchChange::Mode { .. }
            | BranchChange::NotConverged(_)
            | BranchChange::EnergyJump { .. },
        ) => {}
        WarmStartOutcome::SameBranch => panic!("the branch change went unnoticed"),
    }
    assert_eq!(warm.simulation.inertia.negative, 0);
    assert_eq!(mode(&warm.simulation), 2);
}
