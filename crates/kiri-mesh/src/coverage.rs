//! Per-face top-layer coverage of a disc mesh with wedge gaps.

use std::f64::consts::TAU;

use crate::cuts::WedgeCuts;
use crate::trimesh::TriMesh;

/// Coverage of every face: 0.0 if its centroid lies in a gap polygon, else 1.0.
///
/// The mesh conforms to the gap polygons (their sides are mesh edges), so each face lies
/// entirely inside or outside a gap and the centroid decides exactly. `gaps[i]` is the
/// polygon of gap `i`; `cuts.count > 0`.
pub(crate) fn top_coverage(mesh: &TriMesh, cuts: &WedgeCuts, gaps: &[Vec<[f64; 2]>]) -> Vec<f64> {
    let n = cuts.count;
    let phase0 = cuts.phase_rad.rem_euclid(TAU);
    let pitch = TAU / n as f64;
    (0..mesh.faces.len())
        .map(|f| {
            let p = mesh.centroid(f);
            // Only the gap whose centre angle is nearest can contain p.
            let t = p[1].atan2(p[0]) - phase0;
            let i = ((t / pitch).round().rem_euclid(n as f64) as usize) % n;
            if point_in_polygon(p, &gaps[i]) {
                0.0
            } else {
                1.0
            }
        })
        .collect()
}

/// Crossing-number point-in-polygon test (polygon given by its vertices, either orientation).
pub(crate) fn point_in_polygon(p: [f64; 2], poly: &[[f64; 2]]) -> bool {
    let mut inside = false;
    let mut j = poly.len().wrapping_sub(1);
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::point_in_polygon;

    #[test]
    fn polygon_membership() {
        let sq = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        assert!(point_in_polygon([1.0, 1.0], &sq));
        assert!(!point_in_polygon([3.0, 1.0], &sq));
        assert!(!point_in_polygon([1.0, -0.1], &sq));
        assert!(!point_in_polygon([1.0, 1.0], &[]));
    }
}
