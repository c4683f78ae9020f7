//! Self-contact in the design evaluations: a design point whose released state passes
//! through itself (a thirteen-gap trial the hemisphere search rejected for 20 crossing
//! triangle pairs) is solved again with the contact barrier under `auto`, and the state the
//! optimizer then judges is intersection-free, carries its contact term (whose barrier is
//! part of its Hessian), and is warm-started from with contact on.

use kiri_adjoint::target_distance::TargetDistance;
use kiri_mesh::TargetSurface;
use kiri_optimize::evaluate::{EvalSettings, Evaluator};
use kiri_optimize::space::{Space, Vars};
use kiri_shell::design::{Layers, MaterialLaw};

const P: Vars = [0.2620, 0.662, 1.2604, 18.08];

fn space() -> Space {
    Space {
        n_c: 13,
        lower: [0.01, 0.1, 1.001, 12.0],
        upper: [0.38, 0.8, 1.4, 24.0],
        min_gap_mm: 0.5,
        min_petal_mm: 1.0,
        layers: Layers::Preset("paper-vhb".into()),
        material_law: MaterialLaw::NeoHookean,
        edge_mm: 1.6,
    }
}

#[test]
fn an_intersecting_state_is_solved_again_with_contact() {
    let target = TargetDistance::new(TargetSurface::hemisphere(12.73, 16)).unwrap();
    let mut off = EvalSettings::default();
    off.contact.auto = false;
    let mut eval = Evaluator::new(space(), &P, &target, off).unwrap();
    let bare = eval.evaluate(&P, None).unwrap();
    assert!(
        bare.self_intersections > 0,
        "this point passes through itself"
    );
    assert!(bare.contact.is_none() && !bare.feasible());

    let mut eval = Evaluator::new(space(), &P, &target, EvalSettings::default()).unwrap();
    let s = eval.evaluate(&P, None).unwrap();
    assert!(s.contact.is_some(), "auto re-solved it with contact");
    assert_eq!(s.self_intersections, 0);
    assert_eq!(s.inertia.negative, 0);
    let d = eval.derivatives(&s).unwrap();
    assert!(d.dx.iter().flatten().all(|v| v.is_finite()));
    // A nearby point is warm-started from the contact state, with contact on.
    let mut q = P;
    q[2] += 1e-3;
    let t = eval.evaluate(&q, Some(&s)).unwrap();
    assert!(t.contact.is_some() && t.self_intersections == 0);
}
