//! A bounding-volume hierarchy of axis-aligned boxes over triangles (mm): closest-point
//! queries by branch and bound, and box-overlap pairs of one tree against itself.
//!
//! Built top-down by median splits of the triangle centroids along the widest axis of their
//! bounds (ties broken by index), at most [`LEAF_SIZE`] triangles per leaf. Build and queries
//! are sequential and deterministic; queries take `&self` and may run from many threads.
//!
//! Measured against the alternatives on the paper disc (3034 faces) and the shipped
//! hemisphere target, see `closest_point_index_benchmark` in this crate's tests.

use crate::target::closest_point_on_triangle;

/// Largest number of triangles in a leaf.
pub const LEAF_SIZE: usize = 4;

/// An axis-aligned box (mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner (mm).
    pub lo: [f64; 3],
    /// Upper corner (mm).
    pub hi: [f64; 3],
}

impl Aabb {
    /// The empty box (lower corner +∞, upper −∞).
    pub const EMPTY: Aabb = Aabb {
        lo: [f64::INFINITY; 3],
        hi: [f64::NEG_INFINITY; 3],
    };

    /// The box of a set of points.
    pub fn of(points: &[[f64; 3]]) -> Aabb {
        let mut b = Aabb::EMPTY;
        for p in points {
            b.grow(*p);
        }
        b
    }

    /// Enlarges the box to contain `p`.
    #[allow(clippy::needless_range_loop)] // the three axes index three arrays alike
    pub fn grow(&mut self, p: [f64; 3]) {
        for k in 0..3 {
            self.lo[k] = self.lo[k].min(p[k]);
            self.hi[k] = self.hi[k].max(p[k]);
        }
    }

    /// The smallest box containing both.
    pub fn union(&self, o: &Aabb) -> Aabb {
        let mut b = *self;
        for k in 0..3 {
            b.lo[k] = b.lo[k].min(o.lo[k]);
            b.hi[k] = b.hi[k].max(o.hi[k]);
        }
        b
    }

    /// Squared distance from `p` to the box (0 inside, mm²).
    #[allow(clippy::needless_range_loop)] // the three axes index three arrays alike
    pub fn distance2(&self, p: [f64; 3]) -> f64 {
        let mut d = 0.0;
        for k in 0..3 {
            let e = (self.lo[k] - p[k]).max(p[k] - self.hi[k]).max(0.0);
            d += e * e;
        }
        d
    }

    /// Whether the boxes come within `gap` (mm) of each other (overlap for `gap = 0`).
    pub fn within(&self, o: &Aabb, gap: f64) -> bool {
        (0..3).all(|k| self.lo[k] <= o.hi[k] + gap && o.lo[k] <= self.hi[k] + gap)
    }
}

/// A node: a leaf holds `count > 0` primitives from `first` in [`Bvh::order`]; an inner node
/// has its children at `first` and `first + 1`.
#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    first: u32,
    count: u32,
}

/// A BVH over triangles given by positions and faces (indices into the positions).
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Triangle indices in leaf order.
    order: Vec<u32>,
    /// Each triangle's box, by triangle index.
    boxes: Vec<Aabb>,
}

/// The closest point of a triangle set to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestHit {
    /// Triangle index.
    pub face: usize,
    /// The closest point (mm).
    pub point: [f64; 3],
    /// Its barycentric coordinates in the triangle.
    pub barycentric: [f64; 3],
    /// Squared distance to the query (mm²).
    pub distance2: f64,
}

impl Bvh {
    /// Builds the hierarchy over the triangles `faces` of `vertices`.
    pub fn new(vertices: &[[f64; 3]], faces: &[[usize; 3]]) -> Bvh {
        Bvh::from_boxes(
            faces
                .iter()
                .map(|f| Aabb::of(&[vertices[f[0]], vertices[f[1]], vertices[f[2]]]))
                .collect(),
        )
    }

    /// Builds the hierarchy over arbitrary primitives given by their boxes (e.g. the boxes
    /// a triangle sweeps over a motion). Primitive `i` is `boxes[i]`; [`Bvh::self_pairs`]
    /// works on them as on triangles ([`Bvh::closest`] needs the triangle constructor).
    pub fn from_boxes(boxes: Vec<Aabb>) -> Bvh {
        let n = boxes.len();
        let centroids: Vec<[f64; 3]> = boxes
            .iter()
            .map(|b| [0, 1, 2].map(|k| 0.5 * (b.lo[k] + b.hi[k])))
            .collect();
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut nodes = Vec::with_capacity(2 * n / LEAF_SIZE + 1);
        nodes.push(Node {
            bounds: Aabb::EMPTY,
            first: 0,
            count: 0,
        });
        if n > 0 {
            build(&mut nodes, 0, &mut order, 0, &boxes, &centroids);
        }
        Bvh {
            nodes,
            order,
            boxes,
        }
    }

    /// Whether the tree holds no triangle.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// The closest point on the triangles to `p` (`None` for an empty tree). The triangles
    /// must be those the tree was built on. `hint`, a triangle likely to be near (e.g. the
    /// previous answer), tightens the first bound; it never changes the result but the
    /// choice among exactly equidistant triangles, which is still deterministic.
    pub fn closest(
        &self,
        vertices: &[[f64; 3]],
        faces: &[[usize; 3]],
        p: [f64; 3],
        hint: Option<usize>,
    ) -> Option<ClosestHit> {
        self.closest_where(vertices, faces, p, hint, f64::INFINITY, |_| true)
    }

    /// The closest point to `p` on the triangles that `accept` keeps, nearer than
    /// `sqrt(bound2)` (mm); `None` if there is none.
    pub fn closest_where(
        &self,
        vertices: &[[f64; 3]],
        faces: &[[usize; 3]],
        p: [f64; 3],
        hint: Option<usize>,
        bound2: f64,
        accept: impl Fn(usize) -> bool,
    ) -> Option<ClosestHit> {
        if self.is_empty() {
            return None;
        }
        let test = |f: usize| {
            let t = faces[f];
            let (q, w) =
                closest_point_on_triangle(p, vertices[t[0]], vertices[t[1]], vertices[t[2]]);
            let d = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2);
            ClosestHit {
                face: f,
                point: q,
                barycentric: w,
                distance2: d,
            }
        };
        // Strictly smaller distance wins; among equal distances the lower face index, so the
        // answer does not depend on the traversal order or the hint.
        let better = |a: &ClosestHit, b: &Option<ClosestHit>| match b {
            None => a.distance2 < bound2,
            Some(b) => a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.face < b.face),
        };
        let mut best: Option<ClosestHit> = None;
        if let Some(h) = hint.filter(|&h| h < faces.len() && accept(h)) {
            let hit = test(h);
            if better(&hit, &best) {
                best = Some(hit);
            }
        }
        let limit = |best: &Option<ClosestHit>| best.map_or(bound2, |b| b.distance2);
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(64);
        stack.push((0, self.nodes[0].bounds.distance2(p)));
        while let Some((n, d)) = stack.pop() {
            if d > limit(&best) {
                continue;
            }
            let node = self.nodes[n as usize];
            if node.count > 0 {
                let (a, b) = (node.first as usize, (node.first + node.count) as usize);
                for &f in &self.order[a..b] {
                    let f = f as usize;
                    if !accept(f) {
                        continue;
                    }
                    let hit = test(f);
                    if better(&hit, &best) {
                        best = Some(hit);
                    }
                }
            } else {
                let (l, r) = (node.first, node.first + 1);
                let dl = self.nodes[l as usize].bounds.distance2(p);
                let dr = self.nodes[r as usize].bounds.distance2(p);
                // Nearer child on top of the stack.
                if dl <= dr {
                    stack.push((r, dr));
                    stack.push((l, dl));
                } else {
                    stack.push((l, dl));
                    stack.push((r, dr));
                }
            }
        }
        best
    }

    /// Calls `visit(a, b)` once for every pair of triangles `a < b` whose bounding boxes
    /// come within `gap` (mm) of each other, in a deterministic order.
    pub fn self_pairs(&self, gap: f64, mut visit: impl FnMut(usize, usize)) {
        if self.is_empty() {
            return;
        }
        let mut stack: Vec<(u32, u32)> = vec![(0, 0)];
        while let Some((a, b)) = stack.pop() {
            let (na, nb) = (self.nodes[a as usize], self.nodes[b as usize]);
            if a != b && !na.bounds.within(&nb.bounds, gap) {
                continue;
            }
            match (na.count > 0, nb.count > 0) {
                (true, true) => {
                    let fa = &self.order[na.first as usize..(na.first + na.count) as usize];
                    let fb = &self.order[nb.first as usize..(nb.first + nb.count) as usize];
                    for (i, &x) in fa.iter().enumerate() {
                        // Within one leaf, each unordered pair once.
                        let start = if a == b { i + 1 } else { 0 };
                        for &y in &fb[start..] {
                            let (x, y) = (x as usize, y as usize);
                            if self.boxes[x].within(&self.boxes[y], gap) {
                                visit(x.min(y), x.max(y));
                            }
                        }
                    }
                }
                _ if a == b => {
                    let (l, r) = (na.first, na.first + 1);
                    stack.push((l, r));
                    stack.push((r, r));
                    stack.push((l, l));
                }
                (false, true) => {
                    stack.push((na.first + 1, b));
                    stack.push((na.first, b));
                }
                (true, false) => {
                    stack.push((a, nb.first + 1));
                    stack.push((a, nb.first));
                }
                (false, false) => {
                    // Split the larger box.
                    let size = |n: &Node| {
                        (0..3)
                            .map(|k| n.bounds.hi[k] - n.bounds.lo[k])
                            .fold(0.0, f64::max)
                    };
                    if size(&na) >= size(&nb) {
                        stack.push((na.first + 1, b));
                        stack.push((na.first, b));
                    } else {
                        stack.push((a, nb.first + 1));
                        stack.push((a, nb.first));
                    }
                }
            }
        }
    }
}

/// Builds node `n` over `order[offset..offset + items.len()]` (here `items`).
fn build(
    nodes: &mut Vec<Node>,
    n: usize,
    items: &mut [u32],
    offset: usize,
    boxes: &[Aabb],
    centroids: &[[f64; 3]],
) {
    let bounds = items
        .iter()
        .fold(Aabb::EMPTY, |b, &i| b.union(&boxes[i as usize]));
    if items.len() <= LEAF_SIZE {
        nodes[n] = Node {
            bounds,
            first: offset as u32,
            count: items.len() as u32,
        };
        return;
    }
    let mut cb = Aabb::EMPTY;
    for &i in items.iter() {
        cb.grow(centroids[i as usize]);
    }
    let axis = (0..3)
        .max_by(|&a, &b| (cb.hi[a] - cb.lo[a]).total_cmp(&(cb.hi[b] - cb.lo[b])))
        .unwrap_or(0);
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |&a, &b| {
        centroids[a as usize][axis]
            .total_cmp(&centroids[b as usize][axis])
            .then(a.cmp(&b))
    });
    let first = nodes.len();
    let blank = Node {
        bounds: Aabb::EMPTY,
        first: 0,
        count: 0,
    };
    nodes.push(blank);
    nodes.push(blank);
    nodes[n] = Node {
        bounds,
        first: first as u32,
        count: 0,
    };
    let (left, right) = items.split_at_mut(mid);
    build(nodes, first, left, offset, boxes, centroids);
    build(nodes, first + 1, right, offset + mid, boxes, centroids);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::target::{closest_point, TargetSurface};

    fn rng(mut s: u64) -> impl FnMut() -> f64 {
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn closest_agrees_with_brute_force_near_and_far() {
        let h = TargetSurface::hemisphere(20.0, 16);
        let bvh = Bvh::new(&h.vertices, &h.faces);
        let mut r = rng(7);
        for i in 0..600 {
            // Near the surface, and far outside it (up to 10 sizes away).
            let scale = if i % 3 == 0 { 400.0 } else { 60.0 };
            let p = [0, 1, 2].map(|_| (r() - 0.5) * scale);
            let (_, q, _) = closest_point(&h.vertices, &h.faces, p);
            let exact = (0..3).map(|k| (q[k] - p[k]).powi(2)).sum::<f64>();
            let hint = Some(i % h.faces.len());
            for hint in [None, hint] {
                let hit = bvh.closest(&h.vertices, &h.faces, p, hint).unwrap();
                assert!(
                    (hit.distance2.sqrt() - exact.sqrt()).abs() < 1e-12,
                    "{p:?}: {} vs {}",
                    hit.distance2.sqrt(),
                    exact.sqrt()
                );
            }
        }
    }

    #[test]
    fn self_pairs_are_exactly_the_overlapping_boxes() {
        let h = TargetSurface::hemisphere(10.0, 8);
        let bvh = Bvh::new(&h.vertices, &h.faces);
        let boxes: Vec<Aabb> = h
            .faces
            .iter()
            .map(|f| Aabb::of(&f.map(|v| h.vertices[v])))
            .collect();
        for gap in [0.0, 0.7] {
            let mut got = Vec::new();
            bvh.self_pairs(gap, |a, b| got.push((a, b)));
            got.sort_unstable();
            let mut want = Vec::new();
            for a in 0..boxes.len() {
                for b in a + 1..boxes.len() {
                    if boxes[a].within(&boxes[b], gap) {
                        want.push((a, b));
                    }
                }
            }
            assert!(!want.is_empty());
            assert_eq!(got, want, "gap {gap}");
        }
    }
}
