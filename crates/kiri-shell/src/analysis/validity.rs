//! Whether an equilibrium is a physical state of the sheet. The energy is finite (and its
//! Newton solve can converge, even to a minimizer) in states no real sheet can take, because
//! the neo-Hookean logarithm is continued below `det C` = 0.01 and nothing in the model
//! stops faces from folding over or the sheet from passing through itself. Such a state is
//! never a valid result:
//!
//! - **inverted layer**: some layer point has `det C ≤ 0` (its deformation is inverted: at
//!   that height the shell is curved tighter than the distance to its reference surface);
//! - **folded edge**: two adjacent faces meet at more than [`MAX_BENDING_ANGLE_RAD`], so the
//!   mesh no longer resolves a smooth surface there (a crease folded over);
//! - **self-intersection**: triangle pairs pass through each other (the model has no
//!   contact; [`kiri_mesh::self_intersections`]).

/// Largest bending angle (rad) between adjacent faces of a valid state: π/2. A resolved
/// smooth shell bends by about edge/curvature radius per edge (the paper disc on a 0.62 mm
/// mesh: 0.06 rad at λ = 1.05, 0.54 rad in its bare gap strips at λ = 1.25,
/// `results/forward_benchmark.md`); beyond a right angle a face is folding back onto
/// its neighbour.
pub const MAX_BENDING_ANGLE_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// What makes a state invalid, in words (with the measured values), or `None` for a valid
/// state. `least_layer_det_c` is the least `det C` over faces and heights
/// ([`super::compression::least_stretch_det`]; NaN counts as inverted),
/// `max_bending_angle_rad` the largest bending angle between adjacent faces, and
/// `self_intersections` the count of intersecting triangle pairs.
pub fn diagnose(
    least_layer_det_c: f64,
    max_bending_angle_rad: f64,
    self_intersections: usize,
) -> Option<String> {
    let mut why = Vec::new();
    if !(least_layer_det_c > 0.0) {
        why.push(format!(
            "a layer is inverted (least det C = {least_layer_det_c:.3} ≤ 0)"
        ));
    }
    if !(max_bending_angle_rad <= MAX_BENDING_ANGLE_RAD) {
        why.push(format!(
            "an edge is folded over (bending angle {max_bending_angle_rad:.3} rad > π/2)"
        ));
    }
    if self_intersections > 0 {
        why.push(format!(
            "the sheet passes through itself ({self_intersections} intersecting triangle pairs; \
             contact was off: without --no-contact, i.e. with solver.contact.auto, such a \
             state is solved again with the contact barrier)"
        ));
    }
    if why.is_empty() {
        None
    } else {
        Some(format!(
            "not a physical state: {} (the elastic energy is finite there, so a solver can \
             reach it)",
            why.join("; ")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each criterion alone makes a state invalid, at its bound exactly on the valid side;
    /// every violated criterion is named.
    #[test]
    fn each_criterion_invalidates_and_is_named() {
        assert_eq!(diagnose(0.4, 0.5, 0), None);
        assert_eq!(diagnose(1e-9, MAX_BENDING_ANGLE_RAD, 0), None);
        let d = diagnose(-0.73, 0.5, 0).unwrap();
        assert!(d.contains("inverted") && d.contains("-0.730"), "{d}");
        assert!(diagnose(0.0, 0.5, 0).unwrap().contains("inverted"));
        assert!(diagnose(f64::NAN, 0.5, 0).unwrap().contains("inverted"));
        let d = diagnose(0.4, 3.08, 0).unwrap();
        assert!(d.contains("folded") && d.contains("3.080"), "{d}");
        let d = diagnose(0.4, 0.5, 7).unwrap();
        assert!(d.contains("7 intersecting"), "{d}");
        let d = diagnose(-0.73, 3.08, 1085).unwrap();
        assert!(d.contains("inverted") && d.contains("folded") && d.contains("1085"));
    }
}
