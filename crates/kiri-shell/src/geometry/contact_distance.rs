//! Distances between contact primitives (point–triangle, edge–edge) as IPC computes them:
//! first the closest-feature pair is classified in `f64` ([`point_triangle_kind`],
//! [`edge_edge_kind`]), then the squared distance of that feature pair is one smooth closed
//! form ([`squared_distance`]), generic over dual numbers so its derivatives are exact.
//!
//! A primitive pair has four vertices, ordered `[p, t0, t1, t2]` (point, triangle) or
//! `[a0, a1, b0, b1]` (edge `a`, edge `b`). Lengths in mm, squared distances in mm².

use nalgebra::Vector3;
use num_dual::DualNum;

/// Which pair of closest features realises the distance of a primitive pair (local vertex
/// indices 0–3 into the pair's four vertices).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DistanceKind {
    /// Vertex to vertex: `|x_a − x_b|²`.
    PointPoint(u8, u8),
    /// Vertex `p` to the line through `a`, `b`: `|(x_a − x_p) × (x_b − x_p)|² / |x_b − x_a|²`.
    PointLine(u8, u8, u8),
    /// Vertex 0 to the plane of vertices 1, 2, 3.
    PointPlane,
    /// Line 0–1 to line 2–3 (not parallel).
    LineLine,
}

/// Below this `(ac − b²)/(ac)` (squared sine of the angle between two edges) the edges are
/// treated as parallel and their distance is taken from the endpoints (the line–line form
/// is ill-conditioned there; the edge–edge mollifier makes the barrier vanish long before).
pub const PARALLEL_SIN2: f64 = 1e-10;

type V<D> = [D; 3];

fn sub<D: DualNum<Primitive = f64>>(p: &V<D>, q: &V<D>) -> V<D> {
    [
        p[0].clone() - q[0].clone(),
        p[1].clone() - q[1].clone(),
        p[2].clone() - q[2].clone(),
    ]
}

fn dot<D: DualNum<Primitive = f64>>(p: &V<D>, q: &V<D>) -> D {
    p[0].clone() * q[0].clone() + p[1].clone() * q[1].clone() + p[2].clone() * q[2].clone()
}

fn cross<D: DualNum<Primitive = f64>>(p: &V<D>, q: &V<D>) -> V<D> {
    [
        p[1].clone() * q[2].clone() - p[2].clone() * q[1].clone(),
        p[2].clone() * q[0].clone() - p[0].clone() * q[2].clone(),
        p[0].clone() * q[1].clone() - p[1].clone() * q[0].clone(),
    ]
}

/// `|u × v|²` of the two edges `x[0]x[1]` and `x[2]x[3]` (mm⁴): what the edge–edge
/// mollifier measures parallelism by.
pub fn edge_cross_squared<D: DualNum<Primitive = f64>>(x: &[V<D>; 4]) -> D {
    let n = cross(&sub(&x[1], &x[0]), &sub(&x[3], &x[2]));
    dot(&n, &n)
}

/// The squared distance (mm²) of the feature pair `kind` of the four points `x`.
pub fn squared_distance<D: DualNum<Primitive = f64>>(kind: DistanceKind, x: &[V<D>; 4]) -> D {
    match kind {
        DistanceKind::PointPoint(a, b) => {
            let r = sub(&x[a as usize], &x[b as usize]);
            dot(&r, &r)
        }
        DistanceKind::PointLine(p, a, b) => {
            let (p, a, b) = (&x[p as usize], &x[a as usize], &x[b as usize]);
            let n = cross(&sub(a, p), &sub(b, p));
            let e = sub(b, a);
            dot(&n, &n) / dot(&e, &e)
        }
        DistanceKind::PointPlane => {
            let n = cross(&sub(&x[2], &x[1]), &sub(&x[3], &x[1]));
            let h = dot(&sub(&x[0], &x[1]), &n);
            h.clone() * h / dot(&n, &n)
        }
        DistanceKind::LineLine => {
            let n = cross(&sub(&x[1], &x[0]), &sub(&x[3], &x[2]));
            let h = dot(&sub(&x[2], &x[0]), &n);
            h.clone() * h / dot(&n, &n)
        }
    }
}

/// Squared distance (mm²) from `x[p]` to the segment `x[a]x[b]` and its feature pair.
fn point_segment(x: &[Vector3<f64>; 4], p: u8, a: u8, b: u8) -> (f64, DistanceKind) {
    let (xp, xa, xb) = (x[p as usize], x[a as usize], x[b as usize]);
    let e = xb - xa;
    let l2 = e.norm_squared();
    let t = if l2 > 0.0 {
        (xp - xa).dot(&e) / l2
    } else {
        0.0
    };
    if t <= 0.0 {
        ((xp - xa).norm_squared(), DistanceKind::PointPoint(p, a))
    } else if t >= 1.0 {
        ((xp - xb).norm_squared(), DistanceKind::PointPoint(p, b))
    } else {
        (
            (xp - (xa + t * e)).norm_squared(),
            DistanceKind::PointLine(p, a, b),
        )
    }
}

/// The closest-feature pair of point `x[0]` and triangle `x[1] x[2] x[3]`: the plane when
/// the point projects inside the triangle, else the nearest edge or vertex.
pub fn point_triangle_kind(x: &[Vector3<f64>; 4]) -> DistanceKind {
    let n = (x[2] - x[1]).cross(&(x[3] - x[1]));
    if n.norm_squared() > 0.0 {
        let inside = [(1usize, 2usize), (2, 3), (3, 1)]
            .iter()
            .all(|&(i, j)| (x[j] - x[i]).cross(&(x[0] - x[i])).dot(&n) >= 0.0);
        if inside {
            return DistanceKind::PointPlane;
        }
    }
    nearest([
        point_segment(x, 0, 1, 2),
        point_segment(x, 0, 2, 3),
        point_segment(x, 0, 3, 1),
    ])
}

/// The closest-feature pair of edges `x[0]x[1]` and `x[2]x[3]`: the two lines when their
/// closest points lie inside both edges (and the edges are not parallel, see
/// [`PARALLEL_SIN2`]), else an endpoint against the other edge.
pub fn edge_edge_kind(x: &[Vector3<f64>; 4]) -> DistanceKind {
    let (u, v, w) = (x[1] - x[0], x[3] - x[2], x[0] - x[2]);
    let (a, b, c, d, e) = (u.dot(&u), u.dot(&v), v.dot(&v), u.dot(&w), v.dot(&w));
    let den = a * c - b * b;
    if den > PARALLEL_SIN2 * a * c {
        let s = (b * e - c * d) / den;
        let t = (a * e - b * d) / den;
        if s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0 {
            return DistanceKind::LineLine;
        }
    }
    // The minimum of the (convex) squared distance over the parameter square lies on its
    // boundary: an endpoint against the other segment.
    nearest([
        point_segment(x, 0, 2, 3),
        point_segment(x, 1, 2, 3),
        point_segment(x, 2, 0, 1),
        point_segment(x, 3, 0, 1),
    ])
}

/// The candidate with the least squared distance (the first of equals).
fn nearest<const N: usize>(c: [(f64, DistanceKind); N]) -> DistanceKind {
    let mut best = c[0];
    for &k in &c[1..] {
        if k.0 < best.0 {
            best = k;
        }
    }
    best.1
}

/// The four points as generic vectors.
pub fn to_generic<D: DualNum<Primitive = f64>>(x: &[Vector3<f64>; 4]) -> [V<D>; 4] {
    x.map(|p| [D::from(p.x), D::from(p.y), D::from(p.z)])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(p: [[f64; 3]; 4]) -> [Vector3<f64>; 4] {
        p.map(|q| Vector3::new(q[0], q[1], q[2]))
    }

    fn dist(kind: DistanceKind, x: &[Vector3<f64>; 4]) -> f64 {
        squared_distance::<f64>(kind, &to_generic(x)).sqrt()
    }

    /// Constructed configurations with known distances and feature pairs.
    #[test]
    fn classifies_and_measures_constructed_pairs() {
        let tri = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
        // Above the interior: the plane, at height 0.7.
        let x = pts([[0.5, 0.5, 0.7], tri[0], tri[1], tri[2]]);
        assert_eq!(point_triangle_kind(&x), DistanceKind::PointPlane);
        assert!((dist(DistanceKind::PointPlane, &x) - 0.7).abs() < 1e-15);
        // Beside the hypotenuse: that edge; distance √((0.5)² + 0.3²)... along its normal.
        let x = pts([[1.5, 1.5, 0.3], tri[0], tri[1], tri[2]]);
        let k = point_triangle_kind(&x);
        assert_eq!(k, DistanceKind::PointLine(0, 2, 3));
        let off = (1.5 + 1.5 - 2.0) / 2f64.sqrt();
        assert!((dist(k, &x) - (off * off + 0.09f64).sqrt()).abs() < 1e-14);
        // Beyond a corner: the vertex.
        let x = pts([[-1.0, -1.0, 1.0], tri[0], tri[1], tri[2]]);
        assert_eq!(point_triangle_kind(&x), DistanceKind::PointPoint(0, 1));
        assert!((dist(DistanceKind::PointPoint(0, 1), &x) - 3f64.sqrt()).abs() < 1e-15);
        // Crossing edges 0.4 apart: the lines.
        let x = pts([
            [-1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.2, -1.0, 0.4],
            [0.2, 1.0, 0.4],
        ]);
        assert_eq!(edge_edge_kind(&x), DistanceKind::LineLine);
        assert!((dist(DistanceKind::LineLine, &x) - 0.4).abs() < 1e-15);
        // Parallel edges offset along their length: endpoint to endpoint.
        let x = pts([
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.5, 0.0],
            [3.0, 0.5, 0.0],
        ]);
        let k = edge_edge_kind(&x);
        assert_eq!(k, DistanceKind::PointPoint(1, 2));
        assert!((dist(k, &x) - (1.25f64).sqrt()).abs() < 1e-15);
        // Parallel and overlapping: an endpoint to the other line, 0.5 apart.
        let x = pts([
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 0.5, 0.0],
            [1.5, 0.5, 0.0],
        ]);
        let k = edge_edge_kind(&x);
        assert!(matches!(k, DistanceKind::PointLine(..)), "{k:?}");
        assert!((dist(k, &x) - 0.5).abs() < 1e-15);
    }

    /// The classified distance is the true minimum: no sampled point pair of the two
    /// primitives is closer (random configurations, 40×40 samples each).
    #[test]
    fn classified_distance_is_the_minimum_over_samples() {
        let mut rng = crate::geometry::test_util::Rng::new(19);
        for case in 0..400 {
            let x: [Vector3<f64>; 4] = std::array::from_fn(|_| rng.vector(-1.0, 1.0));
            let pt = case % 2 == 0;
            let kind = if pt {
                point_triangle_kind(&x)
            } else {
                edge_edge_kind(&x)
            };
            let d = dist(kind, &x);
            let mut sampled = f64::INFINITY;
            let n = 40;
            for i in 0..=n {
                for j in 0..=n {
                    let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
                    let q = if pt {
                        if s + t > 1.0 {
                            continue;
                        }
                        (x[0] - (x[1] + s * (x[2] - x[1]) + t * (x[3] - x[1]))).norm()
                    } else {
                        ((x[0] + s * (x[1] - x[0])) - (x[2] + t * (x[3] - x[2]))).norm()
                    };
                    sampled = sampled.min(q);
                }
            }
            // Never above a sampled distance; within the sampling resolution below it.
            assert!(d <= sampled + 1e-12, "case {case}: {d} > sampled {sampled}");
            assert!(d >= sampled - 0.1, "case {case}: {d} ≪ sampled {sampled}");
        }
    }
}
