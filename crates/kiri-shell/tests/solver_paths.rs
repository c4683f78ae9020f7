//! The solver path (mesh sequencing, director relaxation, rigid-free steps, inexact PCG
//! steps on a held factorization) changes how the equilibrium is reached, never which one:
//! every path lands on the same state.

use kiri_shell::design::Design;
use kiri_shell::forward::simulate;

fn uniform(relax: bool, rigid_free: bool, sequencing: bool, pcg: bool) -> Design {
    let mut d: Design = serde_json::from_str(
        r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
            "layer":{"thickness_mm":2.1,"youngs_kpa":300,"poisson":0.45},
            "kappa0_per_mm":0.025,"mesh":{"edge_mm":1.2},
            "solver":{"sequencing":{"min_faces":1000}}}"#,
    )
    .expect("test design parses");
    d.solver_mut().sequencing.enabled = sequencing;
    d.solver_mut().sequencing.relax_directors = relax;
    d.solver_mut().newton.rigid_free_steps = rigid_free;
    if !pcg {
        d.solver_mut().newton.max_pcg_iterations = 0;
    }
    d
}

/// Height and energy agree across all paths to the tolerance of the converged solve
/// (|g| ≤ 1e-8·|g₀| puts the state error near 1e-8 relative; 1e-7 leaves room for the
/// conditioning), and rigid-free steps keep the pins at their values to round-off.
#[test]
fn every_solver_path_reaches_the_same_equilibrium() {
    let reference = simulate(&uniform(false, false, false, false), &mut |_| {}).expect("converges");
    assert_eq!(
        reference.continuation.last.pcg_steps, 0,
        "PCG off means none"
    );
    let h0 = reference.metrics.as_ref().unwrap().height_mm;
    let e0 = reference.continuation.last.energy;
    let mut pcg_steps = 0;
    for (relax, rigid_free, seq, pcg) in [
        (true, true, true, true),
        (true, true, true, false),
        (false, true, true, true),
        (true, false, true, true),
        (false, true, false, true),
    ] {
        let sim = simulate(&uniform(relax, rigid_free, seq, pcg), &mut |_| {}).expect("converges");
        pcg_steps += sim.continuation.last.pcg_steps;
        assert!(
            seq == sim.sequencing.is_some(),
            "sequencing ran as asked ({seq})"
        );
        let h = sim.metrics.as_ref().unwrap().height_mm;
        let e = sim.continuation.last.energy;
        eprintln!(
            "relax {relax}, rigid-free {rigid_free}, sequencing {seq}, PCG {pcg}: H = {h:.10} mm, \
             E = {e:.10}, fine iterations {}, factorizations {}, PCG steps {}",
            sim.continuation.last.iterations,
            sim.continuation.last.factorizations,
            sim.continuation.last.pcg_steps
        );
        assert!((h - h0).abs() <= 1e-7 * h0, "height {h} vs {h0}");
        assert!((e - e0).abs() <= 1e-9 * e0, "energy {e} vs {e0}");
        // Without sequencing both solves start from the same flat state, so the pins hold the
        // same values (re-pinning is an exact rigid motion evaluated in floating point); a
        // sequenced solve pins the prolongated coarse shape instead, a rigid motion away.
        for &p in sim.scene.pins.iter().filter(|_| !seq) {
            assert!(
                (sim.x[p] - reference.x[p]).abs() <= 1e-9,
                "pinned DOF {p} moved on path ({relax}, {rigid_free}, {seq}, {pcg}): {} vs {} (pins {:?}, flat {:?})", sim.x[p], reference.x[p], sim.scene.pins, sim.scene.mesh.vertices[p / 3]
            );
        }
    }
    // The inexact steps were exercised, not just allowed.
    assert!(pcg_steps > 0, "no PCG step was taken on any path");
}
