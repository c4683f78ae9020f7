//! Removal of the six rigid-body modes of a free–free shell by pinning six position
//! DOFs. The pins fix only where the body sits, never its shape: for an unloaded body
//! the equilibrium shape and the inertia of the Hessian on the remaining DOFs are those of
//! the free body (its rigid modes are exactly the null space the pins remove).

/// The six pinned global DOFs for a flat reference with an anchor vertex `center`.
///
/// With `u` the long axis of the reference's bounding box and `w` the in-plane axis
/// perpendicular to it: `c1` is the vertex farthest along `u` from the anchor and closest to
/// the axis through it (maximizing `(p − c)·u − |(p − c)·w|`), `c2` likewise along `w`.
/// Pinned: all of `center`; the `w` and `z` components of `c1`; `z` of `c2`. Choosing the
/// pins on perpendicular axes keeps the rigid rotation the pins impose on a deforming body
/// small, which keeps Newton's linearization of that rotation accurate. Returns `None` if
/// the reference is degenerate.
pub fn rigid_pins(reference: &[[f64; 2]], center: usize) -> Option<[usize; 6]> {
    let p0 = *reference.get(center)?;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in reference {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let (u, w) = if hi[0] - lo[0] >= hi[1] - lo[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    let pick = |a: usize, b: usize| {
        (0..reference.len()).max_by(|&i, &j| {
            let score = |v: usize| {
                let d = [reference[v][0] - p0[0], reference[v][1] - p0[1]];
                d[a] - d[b].abs()
            };
            score(i).total_cmp(&score(j)).then(j.cmp(&i))
        })
    };
    let c1 = pick(u, w)?;
    let c2 = pick(w, u)?;
    let d1 = [reference[c1][0] - p0[0], reference[c1][1] - p0[1]];
    let d2 = [reference[c2][0] - p0[0], reference[c2][1] - p0[1]];
    let cross = d1[0] * d2[1] - d1[1] * d2[0];
    let scale = (d1[0].hypot(d1[1])) * (d2[0].hypot(d2[1]));
    if !(cross.abs() > 1e-9 * scale && scale > 0.0) {
        return None;
    }
    Some([
        3 * center,
        3 * center + 1,
        3 * center + 2,
        3 * c1 + w,
        3 * c1 + 2,
        3 * c2 + 2,
    ])
}

/// Removes from the full-DOF `step` its least-squares infinitesimal rigid motion (a
/// translation plus a rotation about the centroid of the positions in `x`, fitted over the
/// first `3·n_vertices` entries; director angles are rigid-invariant and untouched).
///
/// With pins, a Newton step carries a linearized rotation of the whole body whenever the
/// pinned Hessian has soft near-rigid modes (rigid motions plus a dimple at a pin); a
/// linearized rotation by ω stretches the body by O(ω²), and that spurious strain is what
/// limits Newton's contraction. The energy is invariant under rigid motions, so removing
/// the rigid part leaves the first-order energy change `g·step` unchanged (`g ⊥` rigid
/// modes) and only re-gauges where the body sits: the pinned DOFs then move, which is
/// harmless (any 6 pin values are met by a rigid placement of the shape). Returns `false`
/// (step unchanged) if the positions are collinear.
pub fn remove_rigid_component(x: &[f64], n_vertices: usize, step: &mut [f64]) -> bool {
    use nalgebra::{Matrix3, Vector3};
    let nv = n_vertices;
    if nv == 0 {
        return false;
    }
    let pos = |v: usize| Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
    let vec = |s: &[f64], v: usize| Vector3::new(s[3 * v], s[3 * v + 1], s[3 * v + 2]);
    let mut centroid = Vector3::zeros();
    let mut mean_step = Vector3::zeros();
    for v in 0..nv {
        centroid += pos(v);
        mean_step += vec(step, v);
    }
    centroid /= nv as f64;
    mean_step /= nv as f64;
    // Rotation ω minimizing Σ|sᵢ − t − ω×rᵢ|² with rᵢ = xᵢ − x̄ and t = s̄:
    // (Σ (|rᵢ|² I − rᵢrᵢᵀ)) ω = Σ rᵢ × sᵢ.
    let mut inertia = Matrix3::zeros();
    let mut moment = Vector3::zeros();
    for v in 0..nv {
        let r = pos(v) - centroid;
        inertia += Matrix3::identity() * r.norm_squared() - r * r.transpose();
        moment += r.cross(&(vec(step, v) - mean_step));
    }
    let scale = inertia.trace().max(f64::MIN_POSITIVE);
    let Some(inv) = inertia.try_inverse().filter(|_| {
        let e = inertia.symmetric_eigenvalues();
        e.min() > 1e-10 * scale
    }) else {
        return false;
    };
    let omega = inv * moment;
    for v in 0..nv {
        let r = pos(v) - centroid;
        let rigid = mean_step + omega.cross(&r);
        for k in 0..3 {
            step[3 * v + k] -= rigid[k];
        }
    }
    true
}

/// The structure of the six rigid pins of [`rigid_pins`]: all of vertex `center`, the
/// in-plane component `w` (0 = x, 1 = y) and z of vertex `c1`, z of vertex `c2`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PinSet {
    /// Fully pinned anchor vertex.
    pub center: usize,
    /// Vertex pinned in its `w` and z components.
    pub c1: usize,
    /// The in-plane axis (0 = x, 1 = y) pinned at `c1`.
    pub w: usize,
    /// Vertex pinned in z.
    pub c2: usize,
}

impl PinSet {
    /// Recognizes the pin list of [`rigid_pins`]; `None` for any other list.
    pub fn from_pins(p: &[usize]) -> Option<PinSet> {
        let ok = p.len() == 6
            && p[0].is_multiple_of(3)
            && p[1] == p[0] + 1
            && p[2] == p[0] + 2
            && p[3] / 3 == p[4] / 3
            && p[3] % 3 < 2
            && p[4] % 3 == 2
            && p[5] % 3 == 2;
        ok.then(|| PinSet {
            center: p[0] / 3,
            c1: p[3] / 3,
            w: p[3] % 3,
            c2: p[5] / 3,
        })
    }

    /// Moves the body in state `x` by the exact rigid motion (rotation and translation of
    /// all `n_vertices` positions; director angles are invariant) that gives the six pinned
    /// DOFs the values they have in `pinned`. The shape, hence the energy, is unchanged.
    /// Of the two placements that meet the pins, the one nearer the current one is taken.
    /// Returns `false` (x unchanged) if the shape cannot meet them (the pinned in-plane
    /// offset exceeds the current distance between the anchor and `c1`, or likewise for
    /// `c2`).
    pub fn restore(&self, x: &mut [f64], n_vertices: usize, pinned: &[f64]) -> bool {
        use nalgebra::{Rotation3, Unit, Vector3};
        let pos = |x: &[f64], v: usize| Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
        let anchor = Vector3::new(pinned[0], pinned[1], pinned[2]);
        let origin = pos(x, self.center);
        let a = pos(x, self.c1) - origin;
        let b = pos(x, self.c2) - origin;
        let u = 1 - self.w;
        // Target of a: its w and z components are pinned, its u component keeps its sign.
        let (tw, tz) = (pinned[3] - anchor[self.w], pinned[4] - anchor[2]);
        let s2 = a.norm_squared() - tw * tw - tz * tz;
        if !(s2 >= 0.0) || a.norm() == 0.0 {
            return false;
        }
        let mut target = Vector3::zeros();
        target[u] = s2.sqrt().copysign(a[u]);
        target[self.w] = tw;
        target[2] = tz;
        // The rotation taking a onto target, its angle from atan2 (acos of the cosine would
        // lose half the digits for the tiny angles of a Newton step).
        let axis = a.cross(&target);
        let (sin, cos) = (axis.norm(), a.dot(&target));
        let r1 = if sin > 1e-300 {
            Rotation3::from_axis_angle(&Unit::new_unchecked(axis / sin), sin.atan2(cos))
        } else if cos >= 0.0 {
            Rotation3::identity()
        } else {
            // Antiparallel: a half turn about any axis perpendicular to a.
            let perp = a
                .cross(&Vector3::z())
                .try_normalize(1e-12)
                .unwrap_or(Vector3::x());
            Rotation3::from_axis_angle(&Unit::new_unchecked(perp), std::f64::consts::PI)
        };
        // Then about the axis of the target so that b's z component is met:
        // A cos φ + B sin φ = C.
        let n = target / target.norm();
        let v = r1 * b;
        let tb = pinned[5] - anchor[2];
        let nv = n.dot(&v);
        let (ca, cb, cc) = (v.z - n.z * nv, n.cross(&v).z, tb - n.z * nv);
        let r = ca.hypot(cb);
        if !(r > 0.0) || (cc / r).abs() > 1.0 {
            return false;
        }
        let phi0 = cb.atan2(ca);
        let spread = (cc / r).acos();
        let wrap = |p: f64| {
            (p + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
        };
        let (p1, p2) = (wrap(phi0 + spread), wrap(phi0 - spread));
        let phi = if p1.abs() <= p2.abs() { p1 } else { p2 };
        let rot = Rotation3::from_axis_angle(&Unit::new_unchecked(n), phi) * r1;
        for vtx in 0..n_vertices {
            let q = anchor + rot * (pos(x, vtx) - origin);
            x[3 * vtx..3 * vtx + 3].copy_from_slice(q.as_slice());
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Vector3};

    /// A curved, irregular cloud of vertices in the DOF layout (3 per vertex, then 5
    /// director angles) and its rigid pins.
    fn cloud() -> (Vec<[f64; 2]>, Vec<f64>, [usize; 6]) {
        let mut reference = Vec::new();
        for i in 0..9 {
            for j in 0..7 {
                let (x, y) = (i as f64 - 4.0 + 0.1 * (j as f64).sin(), j as f64 - 3.0);
                reference.push([x, y]);
            }
        }
        let center = 31;
        let mut x = Vec::new();
        for p in &reference {
            x.extend_from_slice(&[p[0], p[1], 0.05 * (p[0] * p[0] - 0.5 * p[1] * p[1])]);
        }
        x.extend_from_slice(&[0.1, -0.2, 0.3, 0.0, 0.05]);
        let pins = rigid_pins(&reference, center).unwrap();
        // Put the body where its pins say: pinned values from the flat reference.
        (reference, x, pins)
    }

    #[test]
    fn restore_undoes_a_finite_rigid_motion_exactly() {
        let (reference, x, pins) = cloud();
        let nv = reference.len();
        let set = PinSet::from_pins(&pins).expect("rigid_pins gives a pin set");
        let values = pins.map(|d| x[d]);
        // A finite motion, and one as small as a converging Newton step's (where an angle
        // taken from its cosine would be off by ~1e-8).
        for (angles, shift) in [
            ((0.3, -0.2, 0.5), Vector3::new(1.0, -2.0, 0.7)),
            ((2e-9, -1e-9, 3e-9), Vector3::new(1e-9, 0.0, -2e-9)),
        ] {
            let rot = Rotation3::from_euler_angles(angles.0, angles.1, angles.2);
            let mut moved = x.clone();
            for v in 0..nv {
                let p = rot * Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]) + shift;
                moved[3 * v..3 * v + 3].copy_from_slice(p.as_slice());
            }
            assert!(set.restore(&mut moved, nv, &values));
            // The pinned placement is unique up to the mirror choice, which `restore`
            // resolves toward the current one: the original state comes back.
            for (a, b) in moved.iter().zip(&x) {
                assert!((a - b).abs() < 1e-12, "{a} vs {b}");
            }
        }
    }

    #[test]
    fn rigid_component_is_removed_and_deformation_kept() {
        let (reference, x, _) = cloud();
        let nv = reference.len();
        let omega = Vector3::new(0.02, -0.01, 0.03);
        let t = Vector3::new(0.1, 0.2, -0.3);
        // A pure infinitesimal rigid motion vanishes.
        let mut step = vec![0.0; x.len()];
        for v in 0..nv {
            let p = Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
            let d = t + omega.cross(&p);
            step[3 * v..3 * v + 3].copy_from_slice(d.as_slice());
        }
        step[3 * nv] = 0.4;
        assert!(remove_rigid_component(&x, nv, &mut step));
        assert!(step[..3 * nv].iter().all(|s| s.abs() < 1e-12));
        assert_eq!(step[3 * nv], 0.4, "director angles untouched");
        // Adding a rigid motion to a deformation and removing it again is idempotent:
        // the result has no rigid part left.
        let mut deform: Vec<f64> = (0..x.len())
            .map(|i| ((i * 7919) % 13) as f64 * 0.01)
            .collect();
        assert!(remove_rigid_component(&x, nv, &mut deform));
        let mut again = deform.clone();
        for v in 0..nv {
            let p = Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
            let d = t + omega.cross(&p);
            for k in 0..3 {
                again[3 * v + k] += d[k];
            }
        }
        assert!(remove_rigid_component(&x, nv, &mut again));
        for (a, b) in again.iter().zip(&deform) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}
