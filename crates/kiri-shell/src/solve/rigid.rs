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
