//! Self-contact end to end (issue 19): a strip with natural curvature κ0·L = 3π rolls into
//! one and a half turns. Without contact the coil closes on itself at radius 1/κ0 and its
//! last half turn passes through the first; with the barrier and CCD the turns stay at least
//! one thickness apart, and the result does not depend on the thread count.

use kiri_shell::design::Design;
use kiri_shell::forward::{simulate, Simulation};

/// Layer thickness (mm) of the strip.
const H: f64 = 0.5;

/// The coil design: contact `on` (from the start), or off with or without `auto`.
fn coil(contact: bool, auto: bool) -> Design {
    let mut d: Design = serde_json::from_str(&format!(
        r#"{{"kind":"uniform","domain":{{"strip":{{"length_mm":30,"width_mm":3}}}},
            "layer":{{"thickness_mm":{H},"youngs_kpa":300,"poisson":0.3}},
            "kappa0_per_mm":{},"mesh":{{"edge_mm":0.75}}}}"#,
        3.0 * std::f64::consts::PI / 30.0
    ))
    .expect("test design parses");
    d.solver_mut().contact.enabled = contact;
    d.solver_mut().contact.auto = auto;
    d
}

fn run(design: &Design, threads: usize) -> Simulation {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| simulate(design, &mut |_| {}).expect("converges"))
}

/// Without contact the coil intersects itself (the case the model needs contact for);
/// with contact no triangle pair intersects and every vertex keeps at least the layer
/// thickness from the far turn (the barrier keeps every far pair's mid-surface distance
/// above its offset, here exactly H: both sheets are the same layer), the state is a
/// stable equilibrium with contact pairs active, and one and two threads give the same
/// bits. With contact `auto` (the default) the free solve's intersection switches the
/// barrier on: the state is bit for bit the one contact on from the start gives.
#[test]
fn a_rolled_strip_keeps_its_turns_one_thickness_apart() {
    let free = run(&coil(false, false), 1);
    assert!(
        free.self_intersection.intersecting_pairs > 0,
        "without contact the 1.5-turn coil should pass through itself"
    );
    assert_eq!(free.contact_auto_after_pairs, None);
    let one = run(&coil(false, true), 1);
    assert_eq!(
        one.contact_auto_after_pairs,
        Some(free.self_intersection.intersecting_pairs),
        "auto switches contact on after the free solve's intersection"
    );
    assert!(!one.summary().design.solver().contact.enabled);
    assert_eq!(one.self_intersection.intersecting_pairs, 0);
    let clearance = one
        .self_intersection
        .min_clearance_mm
        .expect("the turns face each other");
    assert!(
        clearance >= H,
        "clearance {clearance} mm < thickness {H} mm"
    );
    // In contact, not merely apart: within d̂ of the offset.
    let report = one.contact.as_ref().expect("contact on");
    assert!(report.active_pairs > 0, "no active contact pair");
    assert!(
        clearance < H + 2.0 * report.dhat_mm,
        "clearance {clearance} mm"
    );
    assert!(
        one.inertia.negative == 0 && one.inertia.zero == 0,
        "not stable"
    );
    let two = run(&coil(true, false), 2);
    assert_eq!(two.contact_auto_after_pairs, None);
    assert_eq!(one.x, two.x, "thread count or auto changed the result");
    println!(
        "coil: without contact {} intersecting pairs; with contact clearance {clearance:.4} mm, {} active pairs, {} re-analyses, {} Newton iterations",
        free.self_intersection.intersecting_pairs,
        report.active_pairs,
        report.reanalyses,
        one.continuation.total_iterations
    );
}
