//! Removal of the six rigid-body modes of a free–free shell by pinning six position
//! DOFs. The pins fix only where the body sits, never its shape: for an unloaded body
//! the equilibrium shape and the inertia of the Hessian on the remaining DOFs are those of
//! the free body (its rigid modes are exactly the null space the pins remove).

/// The six pinned global DOFs for a flat reference with an anchor vertex `center`:
/// all of `center`; two components of the vertex `c1` farthest from it (those other than
/// the dominant in-plane direction of `c1 − center`); `z` of the vertex `c2` farthest from
/// the line `center–c1`. Returns `None` if the reference is degenerate (collinear).
pub fn rigid_pins(reference: &[[f64; 2]], center: usize) -> Option<[usize; 6]> {
    let p0 = reference.get(center)?;
    let dist2 = |p: &[f64; 2]| (p[0] - p0[0]).powi(2) + (p[1] - p0[1]).powi(2);
    let c1 = (0..reference.len()).max_by(|&a, &b| {
        dist2(&reference[a])
            .total_cmp(&dist2(&reference[b]))
            .then(b.cmp(&a))
    })?;
    let d = [reference[c1][0] - p0[0], reference[c1][1] - p0[1]];
    let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if len == 0.0 {
        return None;
    }
    let off_line = |p: &[f64; 2]| ((p[0] - p0[0]) * d[1] - (p[1] - p0[1]) * d[0]).abs() / len;
    let c2 = (0..reference.len()).max_by(|&a, &b| {
        off_line(&reference[a])
            .total_cmp(&off_line(&reference[b]))
            .then(b.cmp(&a))
    })?;
    if off_line(&reference[c2]) <= 1e-9 * len {
        return None;
    }
    let c1_free_axis = if d[0].abs() >= d[1].abs() { 0 } else { 1 };
    let c1_pinned = 1 - c1_free_axis;
    Some([
        3 * center,
        3 * center + 1,
        3 * center + 2,
        3 * c1 + c1_pinned,
        3 * c1 + 2,
        3 * c2 + 2,
    ])
}
