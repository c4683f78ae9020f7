//! Self-intersection of a deformed sheet: how many of its triangles pass through each other,
//! and how close parts of the sheet that are far apart on it come in space.
//!
//! # Definitions
//! - **Intersecting pair**: two triangles sharing no vertex such that an edge of one crosses
//!   the open interior of the other (segment and triangle decided with Shewchuk's exact
//!   orientation predicates, `robust::orient3d`, on the given coordinates), or, when the two
//!   are exactly coplanar, whose interiors overlap (an edge crossing an edge properly, or the
//!   centroid of one strictly inside the other, exact `orient2d` on the projection). The test
//!   is exact, so the tolerance is zero: a pair that merely touches (a vertex on a face, an
//!   edge on an edge) is not counted; it shows as a clearance of 0. Pairs sharing a vertex
//!   or an edge are never counted (their contact is the mesh's connectivity).
//! - **Clearance** (`min_clearance_mm`): the least 3D distance from a vertex to a triangle
//!   not containing it whose flat reference distance to that vertex exceeds
//!   [`FAR_ON_SHEET_EDGES`] mean reference edge lengths. Parts nearer than that on the sheet
//!   are neighbours (their 3D distance is about their sheet distance unless the sheet is
//!   folded sharper than a few elements, which the bending angles report). The reference
//!   distance is the flat Euclidean one: the sheet is one connected piece of material (the
//!   kirigami gaps are bare bottom layer, not holes), convex for discs and strips, so that is
//!   the distance along it. Lengths are of the mid (reference) surface: the layers'
//!   thickness is not subtracted. 0 when any pair intersects (the sheets meet there);
//!   `None` when no vertex has a far triangle.

use robust::{orient2d, orient3d, Coord, Coord3D};

use crate::bvh::Bvh;
use crate::target::closest_point_on_triangle;

/// Vertex–triangle pairs count for the clearance when their flat reference distance exceeds
/// this many mean reference edge lengths.
pub const FAR_ON_SHEET_EDGES: f64 = 3.0;

/// The self-intersection check of one deformed state.
#[derive(Clone, Debug, PartialEq)]
pub struct SelfIntersection {
    /// Number of intersecting triangle pairs (see the module docs).
    pub intersecting_pairs: usize,
    /// The intersecting pairs `(a, b)`, `a < b`, in increasing order.
    pub pairs: Vec<(usize, usize)>,
    /// Least distance between parts of the sheet far apart on it (mm; module docs), `None`
    /// when the sheet has no such parts.
    pub min_clearance_mm: Option<f64>,
}

impl SelfIntersection {
    /// No triangle passes through another.
    pub fn is_clean(&self) -> bool {
        self.intersecting_pairs == 0
    }
}

/// Checks the deformed sheet `positions` (mm) with triangles `faces`, whose flat reference
/// (rest) positions are `reference` (mm), for intersecting triangle pairs and its clearance.
/// Deterministic; sequential.
pub fn self_intersections(
    positions: &[[f64; 3]],
    faces: &[[usize; 3]],
    reference: &[[f64; 2]],
) -> SelfIntersection {
    let bvh = Bvh::new(positions, faces);
    let mut pairs = Vec::new();
    bvh.self_pairs(0.0, |a, b| {
        let (fa, fb) = (faces[a], faces[b]);
        if fa.iter().any(|v| fb.contains(v)) {
            return;
        }
        if triangles_intersect(fa.map(|v| positions[v]), fb.map(|v| positions[v])) {
            pairs.push((a, b));
        }
    });
    pairs.sort_unstable();
    let min_clearance_mm = if pairs.is_empty() {
        min_clearance(positions, faces, reference, &bvh)
    } else {
        Some(0.0)
    };
    SelfIntersection {
        intersecting_pairs: pairs.len(),
        pairs,
        min_clearance_mm,
    }
}

/// The clearance of the module docs, searched vertex by vertex with the best distance so far
/// as the bound (exact: the minimum does not depend on the order).
fn min_clearance(
    positions: &[[f64; 3]],
    faces: &[[usize; 3]],
    reference: &[[f64; 2]],
    bvh: &Bvh,
) -> Option<f64> {
    let mut edge_sum = 0.0;
    for f in faces {
        for k in 0..3 {
            let (a, b) = (reference[f[k]], reference[f[(k + 1) % 3]]);
            edge_sum += (a[0] - b[0]).hypot(a[1] - b[1]);
        }
    }
    let h = edge_sum / (3 * faces.len()).max(1) as f64;
    let far2 = (FAR_ON_SHEET_EDGES * h).powi(2);
    let flat = |v: usize| [reference[v][0], reference[v][1], 0.0];
    let mut best2 = f64::INFINITY;
    for (v, &p) in positions.iter().enumerate() {
        let pv = flat(v);
        let far = |f: usize| {
            let t = faces[f];
            if t.contains(&v) {
                return false;
            }
            let (q, _) = closest_point_on_triangle(pv, flat(t[0]), flat(t[1]), flat(t[2]));
            (q[0] - pv[0]).powi(2) + (q[1] - pv[1]).powi(2) > far2
        };
        if let Some(hit) = bvh.closest_where(positions, faces, p, None, best2, far) {
            best2 = hit.distance2;
        }
    }
    best2.is_finite().then(|| best2.sqrt())
}

fn c3(p: [f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// The sign of `orient3d(a, b, c, d)`: −1, 0 or 1 (exact).
fn side(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> i8 {
    let o = orient3d(c3(a), c3(b), c3(c), c3(d));
    (o > 0.0) as i8 - (o < 0.0) as i8
}

/// Whether the segment `pq`, whose ends lie strictly on opposite sides of the plane of `t`,
/// passes through the open triangle `t`.
fn crosses_interior(p: [f64; 3], q: [f64; 3], t: [[f64; 3]; 3]) -> bool {
    let s = [
        side(p, q, t[0], t[1]),
        side(p, q, t[1], t[2]),
        side(p, q, t[2], t[0]),
    ];
    s[0] != 0 && s[0] == s[1] && s[1] == s[2]
}

/// Whether an edge of `a` crosses the interior of `b` (exactly).
fn edge_through(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> bool {
    let s = a.map(|p| side(b[0], b[1], b[2], p));
    (0..3).any(|k| {
        let (i, j) = (k, (k + 1) % 3);
        s[i] * s[j] < 0 && crosses_interior(a[i], a[j], b)
    })
}

/// Whether triangles `a` and `b` pass through each other (exact; see the module docs).
pub fn triangles_intersect(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> bool {
    let sa = a.map(|p| side(b[0], b[1], b[2], p));
    if sa.iter().all(|&s| s == 0) {
        return coplanar_overlap(a, b);
    }
    if sa.iter().all(|&s| s > 0) || sa.iter().all(|&s| s < 0) {
        return false;
    }
    edge_through(a, b) || edge_through(b, a)
}

/// Coplanar triangles: do their interiors overlap? Projected (exactly) onto the coordinate
/// plane most nearly parallel to theirs.
fn coplanar_overlap(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> bool {
    let u = [0, 1, 2].map(|k| a[1][k] - a[0][k]);
    let v = [0, 1, 2].map(|k| a[2][k] - a[0][k]);
    let n = [
        (u[1] * v[2] - u[2] * v[1]).abs(),
        (u[2] * v[0] - u[0] * v[2]).abs(),
        (u[0] * v[1] - u[1] * v[0]).abs(),
    ];
    let drop = if n[0] >= n[1] && n[0] >= n[2] {
        0
    } else if n[1] >= n[2] {
        1
    } else {
        2
    };
    let (i, j) = ((drop + 1) % 3, (drop + 2) % 3);
    let pa = a.map(|p| Coord { x: p[i], y: p[j] });
    let pb = b.map(|p| Coord { x: p[i], y: p[j] });
    let sgn = |o: f64| (o > 0.0) as i8 - (o < 0.0) as i8;
    for k in 0..3 {
        for l in 0..3 {
            let (p, q) = (pa[k], pa[(k + 1) % 3]);
            let (r, s) = (pb[l], pb[(l + 1) % 3]);
            let (o1, o2) = (sgn(orient2d(p, q, r)), sgn(orient2d(p, q, s)));
            let (o3, o4) = (sgn(orient2d(r, s, p)), sgn(orient2d(r, s, q)));
            if o1 * o2 < 0 && o3 * o4 < 0 {
                return true;
            }
        }
    }
    let inside = |t: [Coord<f64>; 3], c: [f64; 3]| {
        let c = Coord { x: c[i], y: c[j] };
        let s = [0, 1, 2].map(|k| sgn(orient2d(t[k], t[(k + 1) % 3], c)));
        s[0] != 0 && s[0] == s[1] && s[1] == s[2]
    };
    let centroid = |t: [[f64; 3]; 3]| [0, 1, 2].map(|k| (t[0][k] + t[1][k] + t[2][k]) / 3.0);
    inside(pb, centroid(a)) || inside(pa, centroid(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_touching_and_coplanar_triangles() {
        let a = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
        // Pierces a's interior.
        let b = [[0.5, 0.5, -1.0], [0.5, 0.5, 1.0], [3.0, 3.0, 0.5]];
        assert!(triangles_intersect(a, b) && triangles_intersect(b, a));
        // Above a, parallel: no.
        let up = [[0.2, 0.2, 0.1], [1.0, 0.2, 0.1], [0.2, 1.0, 0.1]];
        assert!(!triangles_intersect(a, up));
        // A vertex resting on a's face: touching, not crossing.
        let rest = [[0.5, 0.5, 0.0], [0.5, 0.0, 1.0], [0.0, 0.5, 1.0]];
        assert!(!triangles_intersect(a, rest) && !triangles_intersect(rest, a));
        // Coplanar overlapping, coplanar disjoint, one inside the other.
        let over = [[1.0, 1.0, 0.0], [-1.0, 0.5, 0.0], [1.0, -1.0, 0.0]];
        assert!(triangles_intersect(a, over));
        let apart = [[3.0, 3.0, 0.0], [4.0, 3.0, 0.0], [3.0, 4.0, 0.0]];
        assert!(!triangles_intersect(a, apart));
        let inner = [[0.2, 0.2, 0.0], [0.6, 0.2, 0.0], [0.2, 0.6, 0.0]];
        assert!(triangles_intersect(a, inner) && triangles_intersect(inner, a));
        // Edge-on: b's edge runs through a's interior within a's plane (coplanar edge,
        // non-coplanar triangle) — decided by the other triangle's edges.
        let cut = [[0.5, 0.5, 0.0], [0.5, 0.5, 0.0001], [1.0, 1.5, -1.0]];
        assert_eq!(triangles_intersect(a, cut), triangles_intersect(cut, a));
    }

    #[test]
    fn two_triangles_through_each_other_count_once() {
        let positions = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.5, 0.5, -1.0],
            [0.5, 0.5, 1.0],
            [3.0, 3.0, 0.5],
        ];
        let faces = [[0, 1, 2], [3, 4, 5]];
        let reference = [
            [0.0, 0.0],
            [2.0, 0.0],
            [0.0, 2.0],
            [10.0, 0.0],
            [12.0, 0.0],
            [10.0, 2.0],
        ];
        let r = self_intersections(&positions, &faces, &reference);
        assert_eq!(r.intersecting_pairs, 1);
        assert_eq!(r.pairs, vec![(0, 1)]);
        assert_eq!(r.min_clearance_mm, Some(0.0));
    }
}
