//! A branch study with self-contact (issue 19): with the design's `solver.contact.enabled`
//! every state the study solves carries the barrier, so none passes through itself.

use kiri_shell::design::Design;
use kiri_shell::stability::branches::{trace_branches, BranchSettings};

/// The paper disc on the 1.5 mm mesh (1454 faces) at λ = 1.25 and 1.3, the k = 2 and 3
/// multi-starts at 1.3: without contact the primary branch's states pass through
/// themselves (6 and 103 triangle pairs when measured); with contact every state of the
/// study is free of intersections and stable, and the report says contact ran.
#[test]
fn a_branch_study_with_contact_has_no_intersecting_state() {
    let mut design = Design::load(std::path::Path::new(
        "../../targets/designs/paper-kirigami.json",
    ))
    .unwrap();
    design.mesh_mut().edge_mm = 1.5;
    let settings = BranchSettings::for_design(&design, 1.25, 1.3, 1, &[], &[2, 3]).unwrap();
    let free = trace_branches(&design, &settings).unwrap();
    assert!(!free.contact);
    assert!(
        free.points.iter().any(|p| p.self_intersections > 0),
        "without contact some state should pass through itself: {:?}",
        free.points
    );
    design.solver_mut().contact.enabled = true;
    let touching = trace_branches(&design, &settings).unwrap();
    assert!(touching.contact);
    assert!(touching.points.len() >= 2, "{:?}", touching.points);
    for p in &touching.points {
        assert_eq!(p.self_intersections, 0, "{p:?}");
        assert!(p.stable, "{p:?}");
    }
}
