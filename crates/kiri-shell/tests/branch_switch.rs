//! The continuation's inertia check of each prediction: a step whose prediction is past
//! several losses of stability is halved before any solve, and this changes which state is
//! reached by nothing (same energy to round-off, same rim mode, stable), on the 20-gap
//! disc across its loss of symmetry (1548 faces), where the check engages.

use kiri_shell::design::Design;
use kiri_shell::forward::simulate;

fn run(branch_switch: bool) -> kiri_shell::forward::Summary {
    let mut d: Design = serde_json::from_str(
        r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.18,
            "pattern":{"n_c":20,"gap_rad":0.113,"inner_ratio":0.3},"mesh":{"edge_mm":1.5}}"#,
    )
    .unwrap();
    d.solver_mut().continuation.branch_switch = branch_switch;
    simulate(&d, &mut |_| {}).unwrap().summary()
}

#[test]
fn checked_predictions_reach_the_same_state() {
    let on = run(true);
    let off = run(false);
    assert!(on.halved_at_crossings >= 1, "the check engages here");
    assert_eq!(off.halved_at_crossings + off.branch_switches, 0);
    assert!(on.stable && off.stable);
    assert_eq!(on.mode_k, off.mode_k);
    let rel = (on.energy - off.energy).abs() / off.energy.abs();
    assert!(rel <= 1e-9, "energies {} and {}", on.energy, off.energy);
}
