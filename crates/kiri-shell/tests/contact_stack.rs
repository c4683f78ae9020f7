//! Two sheets pressed together (issue 19): a strip lying on an identical, simply supported
//! strip and pressed by a uniform pressure is held by contact alone. The stack carries the
//! whole load through the barrier without crossing, and the lower strip deflects half as
//! far as one strip alone under the same load, as frictionless sheets of equal stiffness do
//! (each carries half the moment at the same curvature).

use kiri_shell::solve::contact::ContactSettings;
use kiri_shell::stack::{press_stack, StackResult, StackSpec};

/// A 30 × 3 × 0.5 mm strip, E = 300 kPa, ν = 0.3, pressed so that one strip alone deflects
/// about L/150 (the linear range: the ends slide, nothing stretches the mid-surface).
fn spec(sheets: usize) -> StackSpec {
    StackSpec {
        length_mm: 30.0,
        width_mm: 3.0,
        thickness_mm: 0.5,
        youngs_kpa: 300.0,
        poisson: 0.3,
        edge_mm: 0.75,
        pressure_kpa: 6e-5,
        sheets,
        contact: ContactSettings::default(),
    }
}

fn press(sheets: usize, threads: usize) -> StackResult {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| press_stack(&spec(sheets)).expect("the pressed scene converges"))
}

/// One strip alone: its mid-span deflection lies between the narrow-beam value
/// `5 q L⁴ / (384 E I)` and the plate strip's `(1 − ν²)` times it, within 3% for the mesh;
/// the supports carry the whole load.
#[test]
fn one_strip_deflects_as_a_simply_supported_beam() {
    let r = press(1, 1);
    let (beam, plate) = (
        r.beam_deflection_mm,
        r.beam_deflection_mm * (1.0 - 0.3f64.powi(2)),
    );
    let d = r.deflection_mm[0];
    assert!(
        d > 0.97 * plate && d < 1.03 * beam,
        "deflection {d} mm outside [{plate}, {beam}] mm ± 3%"
    );
    assert!((r.support_reaction_mn - r.load_mn).abs() < 1e-6 * r.load_mn);
    assert_eq!(r.newton.inertia.negative, 0);
}

/// The stack: a stable equilibrium with no crossing pair and positive clearance between
/// the sheets' facing surfaces (at most d̂: the barrier holds them at its activation
/// distance); the barrier's force on the upper strip is the whole load (it has no other
/// support); the lower strip's deflection is half that of one strip within 2% (the mesh
/// and the sheets' distance differ by d̂/δ ≈ 3% of the deflection at most, and the two
/// runs share the mesh); the upper strip follows the lower one within d̂; one and two
/// threads give the same bits.
#[test]
fn two_stacked_strips_share_the_load_through_contact_without_crossing() {
    let one = press(1, 1);
    let two = press(2, 1);
    let c = two.contact.as_ref().expect("contact is on for the stack");
    assert_eq!(two.intersecting_pairs, 0);
    let gap = two.min_gap_mm.expect("two sheets");
    assert!(
        gap > 0.0 && gap <= c.dhat_mm * (1.0 + 1e-6),
        "gap {gap} mm, d̂ {}",
        c.dhat_mm
    );
    assert!(c.active_pairs > 0);
    assert_eq!(two.newton.inertia.negative, 0);
    assert!(
        (two.contact_force_mn - two.load_mn).abs() < 1e-6 * two.load_mn,
        "contact force {} mN against load {} mN",
        two.contact_force_mn,
        two.load_mn
    );
    assert!((two.support_reaction_mn - two.load_mn).abs() < 1e-6 * two.load_mn);
    let ratio = two.deflection_mm[0] / one.deflection_mm[0];
    assert!((ratio - 0.5).abs() < 0.01, "stack / one strip = {ratio}");
    let follow = (two.deflection_mm[1] - two.deflection_mm[0]).abs();
    assert!(
        follow <= c.dhat_mm,
        "upper strip off the lower by {follow} mm"
    );
    let again = press(2, 2);
    assert_eq!(again.deflection_mm, two.deflection_mm);
    assert_eq!(again.newton.energy, two.newton.energy);
}
