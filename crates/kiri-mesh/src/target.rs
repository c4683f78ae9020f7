//! Target surfaces (triangle meshes in 3D, mm) for inverse design: loading from OBJ,
//! generating the shipped hemisphere, and closest-point queries (brute force, and through
//! a [`TriangleIndex`]).

use std::path::Path;

use crate::bvh::{Bvh, ClosestHit};
use crate::target_error::TargetError;

/// A triangulated target surface (mm).
#[derive(Clone, Debug)]
pub struct TargetSurface {
    /// Vertex positions (mm).
    pub vertices: Vec<[f64; 3]>,
    /// Triangles (vertex indices).
    pub faces: Vec<[usize; 3]>,
}

/// Closest point of triangle `(a, b, c)` to `p`, with its barycentric coordinates
/// (Ericson, Real-Time Collision Detection §5.1.5).
pub fn closest_point_on_triangle(
    p: [f64; 3],
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
) -> ([f64; 3], [f64; 3]) {
    let sub = |u: [f64; 3], v: [f64; 3]| [u[0] - v[0], u[1] - v[1], u[2] - v[2]];
    let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let at = |w: [f64; 3]| {
        (
            [
                w[0] * a[0] + w[1] * b[0] + w[2] * c[0],
                w[0] * a[1] + w[1] * b[1] + w[2] * c[1],
                w[0] * a[2] + w[1] * b[2] + w[2] * c[2],
            ],
            w,
        )
    };
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return at([1.0, 0.0, 0.0]);
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return at([0.0, 1.0, 0.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return at([1.0 - v, v, 0.0]);
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return at([0.0, 0.0, 1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return at([1.0 - w, 0.0, w]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return at([0.0, 1.0 - w, w]);
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    at([1.0 - v - w, v, w])
}

/// Closest point on a triangle soup to `p`: (face, point, barycentrics). Brute force.
pub fn closest_point(
    vertices: &[[f64; 3]],
    faces: &[[usize; 3]],
    p: [f64; 3],
) -> (usize, [f64; 3], [f64; 3]) {
    let mut best = (0, [0.0; 3], [1.0, 0.0, 0.0], f64::INFINITY);
    for (f, t) in faces.iter().enumerate() {
        let (q, w) = closest_point_on_triangle(p, vertices[t[0]], vertices[t[1]], vertices[t[2]]);
        let d = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2);
        if d < best.3 {
            best = (f, q, w, d);
        }
    }
    (best.0, best.1, best.2)
}

impl TargetSurface {
    /// Loads a target surface from an OBJ file (mm): triangles and polygons (fan-triangulated),
    /// coincident vertices merged. Rejects, naming the problem: a missing or unreadable file,
    /// invalid OBJ, an empty file or one with no faces (only points or lines), face indices out
    /// of range, NaN/infinite coordinates, zero-area triangles, edges shared by more than two
    /// triangles, and several separate pieces (see [`TargetSurface::from_triangles`]).
    pub fn load_obj(path: &Path) -> Result<TargetSurface, TargetError> {
        crate::target_load::load_obj(path)
    }

    /// Parses and checks OBJ text already in memory, as [`TargetSurface::load_obj`] does after
    /// reading the file; `name` labels the errors (a path). Never panics, whatever the bytes.
    pub fn parse_obj(bytes: &[u8], name: &str) -> Result<TargetSurface, TargetError> {
        crate::target_load::parse_obj(bytes, name)
    }

    /// A hemisphere of radius `radius_mm` (pole at +z, rim in z = 0), `rings` latitude rings.
    pub fn hemisphere(radius_mm: f64, rings: usize) -> TargetSurface {
        let rings = rings.max(2);
        let mut vertices = vec![[0.0, 0.0, radius_mm]];
        let mut faces = Vec::new();
        let mut ring_start = vec![0usize];
        let mut ring_len = vec![1usize];
        for i in 1..=rings {
            let phi = std::f64::consts::FRAC_PI_2 * i as f64 / rings as f64;
            let n = 6 * i;
            ring_start.push(vertices.len());
            ring_len.push(n);
            for j in 0..n {
                let th = std::f64::consts::TAU * j as f64 / n as f64;
                vertices.push([
                    radius_mm * phi.sin() * th.cos(),
                    radius_mm * phi.sin() * th.sin(),
                    radius_mm * phi.cos(),
                ]);
            }
        }
        for i in 1..=rings {
            let (s_in, n_in) = (ring_start[i - 1], ring_len[i - 1]);
            let (s_out, n_out) = (ring_start[i], ring_len[i]);
            // Walk both rings by angle, emitting triangles (counter-clockwise seen from outside).
            let (mut a, mut b) = (0usize, 0usize);
            while a < n_out || b < n_in {
                let ta = (a as f64 + 0.5) / n_out as f64;
                let tb = (b as f64 + 0.5) / n_in as f64;
                if b >= n_in || (a < n_out && ta <= tb) {
                    faces.push([s_out + a % n_out, s_out + (a + 1) % n_out, s_in + b % n_in]);
                    a += 1;
                } else {
                    // The pole is a single vertex: no edge of its own, no triangle.
                    if n_in > 1 {
                        faces.push([s_in + b % n_in, s_out + a % n_out, s_in + (b + 1) % n_in]);
                    }
                    b += 1;
                }
            }
        }
        TargetSurface { vertices, faces }
    }

    /// Surface area (mm²).
    pub fn area(&self) -> f64 {
        self.faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| self.vertices[i]);
                let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
                let w = [
                    u[1] * v[2] - u[2] * v[1],
                    u[2] * v[0] - u[0] * v[2],
                    u[0] * v[1] - u[1] * v[0],
                ];
                0.5 * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
            })
            .sum()
    }
}

/// A triangle soup (mm) with its bounding-volume hierarchy, for closest-point queries.
#[derive(Clone, Debug)]
pub struct TriangleIndex {
    vertices: Vec<[f64; 3]>,
    faces: Vec<[usize; 3]>,
    bvh: Bvh,
}

impl TriangleIndex {
    /// Builds the index over triangles `faces` of `vertices` (mm).
    pub fn new(vertices: Vec<[f64; 3]>, faces: Vec<[usize; 3]>) -> TriangleIndex {
        let bvh = Bvh::new(&vertices, &faces);
        TriangleIndex {
            vertices,
            faces,
            bvh,
        }
    }

    /// The vertices (mm).
    pub fn vertices(&self) -> &[[f64; 3]] {
        &self.vertices
    }

    /// The triangles.
    pub fn faces(&self) -> &[[usize; 3]] {
        &self.faces
    }

    /// The closest point of the soup to `p` (`None` if it has no triangle); `hint` is a
    /// triangle likely near `p` (it speeds the search and never changes the answer).
    pub fn closest(&self, p: [f64; 3], hint: Option<usize>) -> Option<ClosestHit> {
        self.bvh.closest(&self.vertices, &self.faces, p, hint)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hemisphere_area_and_closest_points() {
        let h = TargetSurface::hemisphere(20.0, 24);
        let exact = 2.0 * std::f64::consts::PI * 400.0;
        assert!(
            (h.area() - exact).abs() < 0.01 * exact,
            "{} vs {exact}",
            h.area()
        );
        // A point outside on the axis projects to the pole.
        let (_, q, _) = closest_point(&h.vertices, &h.faces, [0.0, 0.0, 30.0]);
        assert!((q[2] - 20.0).abs() < 1e-9);
        // Distance of an outside point at radius 25 is ≈ 5 (faceting error O(h²)).
        let (_, q, _) = closest_point(&h.vertices, &h.faces, [15.0, 0.0, 20.0]);
        let d = ((q[0] - 15.0f64).powi(2) + q[1].powi(2) + (q[2] - 20.0).powi(2)).sqrt();
        assert!((d - 5.0).abs() < 0.05, "{d}");
    }

    #[test]
    fn index_agrees_with_brute_force() {
        let h = TargetSurface::hemisphere(20.0, 16);
        let g = TriangleIndex::new(h.vertices.clone(), h.faces.clone());
        let mut s = 1u64;
        for _ in 0..300 {
            let mut r = || {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (s >> 11) as f64 / (1u64 << 53) as f64 * 60.0 - 30.0
            };
            let p = [r(), r(), r()];
            let (_, q1, _) = closest_point(&h.vertices, &h.faces, p);
            let q2 = g.closest(p, None).unwrap().point;
            let d = |q: [f64; 3]| {
                ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2)).sqrt()
            };
            assert!((d(q1) - d(q2)).abs() < 1e-12, "{p:?}");
        }
    }

    #[test]
    fn triangle_projection_regions() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let q = closest_point_on_triangle([0.2, 0.2, 1.0], a, b, c).0;
        assert!((q[0] - 0.2).abs() < 1e-15 && (q[1] - 0.2).abs() < 1e-15 && q[2] == 0.0);
        assert_eq!(closest_point_on_triangle([-1.0, -1.0, 0.0], a, b, c).0, a);
        let (q, w) = closest_point_on_triangle([0.5, -1.0, 0.0], a, b, c);
        assert_eq!(q, [0.5, 0.0, 0.0]);
        assert!((w[0] - 0.5).abs() < 1e-15 && (w[1] - 0.5).abs() < 1e-15);
    }
}
