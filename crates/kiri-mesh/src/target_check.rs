//! What makes a triangle set a usable design target, and the check that enforces it.
//!
//! A target must be **one connected, edge-manifold triangle surface** with finite coordinates
//! and no zero-area triangles. It may be open (a cap, with a rim) or closed, and its faces
//! need not be consistently oriented (the distance to it is unsigned). Connected means
//! connected across edges: pieces meeting only at a vertex count as separate, since a single
//! disc cannot take such a shape. Coincident vertices (bit-identical coordinates, as OBJ
//! exporters write for seams and groups) are merged first, and vertices no face uses are
//! dropped.

use std::collections::HashMap;

use crate::target::TargetSurface;
use crate::target_error::TargetError;

/// A triangle is degenerate when its area is at most this times its longest edge squared
/// (its height under 2·10⁻¹⁰ of its length: below the precision of 9-decimal coordinates
/// on a part of 1 mm and more, and no normal direction is defined).
pub const DEGENERATE_AREA_RATIO: f64 = 1e-10;

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm2(a: [f64; 3]) -> f64 {
    a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
}

fn cross(u: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

/// Root of `x` in a union–find forest (path halving).
fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

impl TargetSurface {
    /// Builds a target from triangles, merging bit-identical vertices into the first (order
    /// kept), dropping unused ones,
    /// and checking it is one connected, edge-manifold surface with finite coordinates and no
    /// zero-area triangles (module docs of `target_check`); `name` labels the errors (a path).
    pub fn from_triangles(
        vertices: Vec<[f64; 3]>,
        faces: Vec<[usize; 3]>,
        name: &str,
    ) -> Result<TargetSurface, TargetError> {
        let path = name.to_string();
        if faces.is_empty() {
            return Err(TargetError::NotASurface {
                path,
                vertices: vertices.len(),
                points: 0,
                lines: 0,
            });
        }
        // Indices in range; the vertices some face uses.
        let mut used = vec![false; vertices.len()];
        for (f, face) in faces.iter().enumerate() {
            for &v in face {
                if v >= vertices.len() {
                    return Err(TargetError::Parse {
                        path,
                        reason: format!(
                            "face {f} refers to vertex {v} of {} (0-based)",
                            vertices.len()
                        ),
                    });
                }
                used[v] = true;
            }
        }
        // Finite coordinates; coincident vertices merged into the first, order kept.
        let mut welded: Vec<[f64; 3]> = Vec::new();
        let mut by_bits: HashMap<[u64; 3], usize> = HashMap::new();
        let mut new_index = vec![usize::MAX; vertices.len()];
        for (v, p) in vertices.iter().enumerate().filter(|(v, _)| used[*v]) {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(TargetError::NonFinite {
                    path,
                    x: p[0],
                    y: p[1],
                    z: p[2],
                });
            }
            // -0.0 and 0.0 are the same point.
            let key = p.map(|c| (c + 0.0).to_bits());
            new_index[v] = *by_bits.entry(key).or_insert_with(|| {
                welded.push(*p);
                welded.len() - 1
            });
        }
        let tris: Vec<[usize; 3]> = faces.iter().map(|f| f.map(|v| new_index[v])).collect();

        // Zero-area triangles.
        let mut degenerate = 0usize;
        let mut first = None;
        for t in &tris {
            let [a, b, c] = t.map(|i| welded[i]);
            let area = 0.5 * norm2(cross(sub(b, a), sub(c, a))).sqrt();
            let longest2 = norm2(sub(b, a)).max(norm2(sub(c, b))).max(norm2(sub(a, c)));
            if area <= DEGENERATE_AREA_RATIO * longest2 {
                degenerate += 1;
                first.get_or_insert(([a, b, c], area));
            }
        }
        if let Some((corners, area_mm2)) = first {
            return Err(TargetError::DegenerateFace {
                path,
                count: degenerate,
                first: corners,
                area_mm2,
            });
        }

        // Edges: at most two triangles each; triangles joined across edges into pieces.
        let mut edges: Vec<(usize, usize, usize)> = Vec::with_capacity(3 * tris.len());
        for (f, t) in tris.iter().enumerate() {
            for j in 0..3 {
                let (a, b) = (t[j], t[(j + 1) % 3]);
                edges.push((a.min(b), a.max(b), f));
            }
        }
        edges.sort_unstable();
        let mut parent: Vec<usize> = (0..tris.len()).collect();
        for run in edges.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
            if run.len() > 2 {
                return Err(TargetError::NonManifoldEdge {
                    path,
                    a: welded[run[0].0],
                    b: welded[run[0].1],
                    faces: run.len(),
                });
            }
            if let [(_, _, f0), (_, _, f1)] = run {
                let (r0, r1) = (find(&mut parent, *f0), find(&mut parent, *f1));
                parent[r0.max(r1)] = r0.min(r1);
            }
        }
        let mut sizes: HashMap<usize, usize> = HashMap::new();
        for f in 0..tris.len() {
            *sizes.entry(find(&mut parent, f)).or_default() += 1;
        }
        if sizes.len() > 1 {
            let mut s: Vec<usize> = sizes.into_values().collect();
            s.sort_unstable_by(|a, b| b.cmp(a));
            let components = s.len();
            s.truncate(5);
            return Err(TargetError::Disconnected {
                path,
                components,
                sizes: s,
            });
        }
        Ok(TargetSurface {
            vertices: welded,
            faces: tris,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_hemisphere_is_a_valid_target() {
        let h = TargetSurface::hemisphere(12.73, 24);
        let t = TargetSurface::from_triangles(h.vertices.clone(), h.faces.clone(), "h").unwrap();
        assert_eq!(t.faces.len(), h.faces.len());
    }
}
