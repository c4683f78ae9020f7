//! Candidate contact pairs from a bounding-volume hierarchy (kiri-mesh's [`Bvh`]) over the
//! triangles: every point–triangle and edge–edge pair of primitives sharing no vertex whose
//! boxes come within a gap of each other, with its offset (see
//! [`super::contact_barrier`]). The boxes are those of the state (for the active set) or
//! those a motion sweeps (for continuous collision detection and the line search).
//!
//! Deterministic: the BVH is built and traversed sequentially, and the pairs are sorted
//! (kind, then vertex and triangle or edge indices) and deduplicated, so the list does not
//! depend on the thread count.

use kiri_mesh::{Aabb, Bvh};
use nalgebra::Vector3;
use rayon::prelude::*;

use super::contact_barrier::{points_distance, ContactPair, PairKind};
use super::shell::Shell;

/// IPC's edge–edge mollifier threshold relative to the product of the two edges' squared
/// rest lengths.
pub const MOLLIFIER_REL: f64 = 1e-3;

/// The primitives of a shell's mesh and what the pairs' offsets need.
#[derive(Clone, Debug)]
pub struct ContactMesh {
    /// Triangles (mesh vertex indices).
    pub faces: Vec<[usize; 3]>,
    /// Edges (vertex pairs, lower index first).
    pub edges: Vec<[usize; 2]>,
    /// Per face: its three edges.
    pub face_edges: Vec<[usize; 3]>,
    /// Flat reference positions (mm, z = 0).
    pub reference: Vec<[f64; 3]>,
    /// Per vertex: the largest laminate thickness of its faces (mm).
    pub vertex_thickness: Vec<f64>,
    /// The offset of a pair is at most this fraction of its reference distance.
    pub offset_cap: f64,
}

impl ContactMesh {
    /// The primitives of `shell` with its per-face thickness; `offset_cap` as in
    /// [`super::contact_barrier`] (a fraction in (0, 1)).
    pub fn new(shell: &Shell, offset_cap: f64) -> ContactMesh {
        let mut edges = vec![[0usize; 2]; shell.n_edges];
        for (f, face) in shell.faces.iter().enumerate() {
            for j in 0..3 {
                let (a, b) = (face[(j + 1) % 3], face[(j + 2) % 3]);
                edges[shell.face_edges[f][j]] = [a.min(b), a.max(b)];
            }
        }
        let mut mesh = ContactMesh {
            faces: shell.faces.clone(),
            edges,
            face_edges: shell.face_edges.clone(),
            reference: shell.reference.iter().map(|p| [p[0], p[1], 0.0]).collect(),
            vertex_thickness: Vec::new(),
            offset_cap,
        };
        mesh.set_thickness(shell);
        mesh
    }

    /// Takes the per-face thickness of `shell` (its load may differ from the last one's).
    pub fn set_thickness(&mut self, shell: &Shell) {
        let mut t = vec![0.0f64; self.reference.len()];
        for (face, &h) in self.faces.iter().zip(&shell.thickness) {
            for &v in face {
                t[v] = t[v].max(h);
            }
        }
        self.vertex_thickness = t;
    }

    /// The largest offset any pair can have (mm).
    pub fn max_offset(&self) -> f64 {
        self.vertex_thickness.iter().fold(0.0, |m, &t| m.max(t))
    }

    /// Per-vertex boxes of the state `x` (positions first), or of the segment from `x` to
    /// `x + step` when a step is given.
    pub fn vertex_boxes(&self, x: &[f64], step: Option<&[f64]>) -> Vec<Aabb> {
        (0..self.reference.len())
            .map(|v| {
                let p = [x[3 * v], x[3 * v + 1], x[3 * v + 2]];
                let mut b = Aabb::of(&[p]);
                if let Some(s) = step {
                    b.grow([p[0] + s[3 * v], p[1] + s[3 * v + 1], p[2] + s[3 * v + 2]]);
                }
                b
            })
            .collect()
    }

    /// Every pair (sharing no vertex) whose vertex boxes `boxes` come within `gap` (mm),
    /// sorted and deduplicated, with offsets and mollifier thresholds.
    pub fn candidates(&self, boxes: &[Aabb], gap: f64) -> Vec<ContactPair> {
        let face_box = |f: &[usize; 3]| boxes[f[0]].union(&boxes[f[1]]).union(&boxes[f[2]]);
        let face_boxes: Vec<Aabb> = self.faces.iter().map(face_box).collect();
        let edge_boxes: Vec<Aabb> = self
            .edges
            .iter()
            .map(|e| boxes[e[0]].union(&boxes[e[1]]))
            .collect();
        let bvh = Bvh::from_boxes(face_boxes.clone());
        // Keys: kind (bit 63), then two 31-bit indices: (vertex, face) or (edge, edge).
        let mut keys: Vec<u64> = Vec::new();
        let pt = |v: usize, f: usize| ((v as u64) << 32) | f as u64;
        let ee = |a: usize, b: usize| (1u64 << 63) | ((a.min(b) as u64) << 32) | a.max(b) as u64;
        bvh.self_pairs(gap, |fa, fb| {
            let (a, b) = (self.faces[fa], self.faces[fb]);
            for (tri, other, of) in [(a, b, fb), (b, a, fa)] {
                for &v in &tri {
                    if !other.contains(&v) && boxes[v].within(&face_boxes[of], gap) {
                        keys.push(pt(v, of));
                    }
                }
            }
            for &ea in &self.face_edges[fa] {
                for &eb in &self.face_edges[fb] {
                    let (p, q) = (self.edges[ea], self.edges[eb]);
                    if p[0] != q[0]
                        && p[0] != q[1]
                        && p[1] != q[0]
                        && p[1] != q[1]
                        && edge_boxes[ea].within(&edge_boxes[eb], gap)
                    {
                        keys.push(ee(ea, eb));
                    }
                }
            }
        });
        keys.sort_unstable();
        keys.dedup();
        keys.par_iter()
            .map(|&k| {
                let (i, j) = (
                    ((k >> 32) & 0x7fff_ffff) as usize,
                    (k & 0xffff_ffff) as usize,
                );
                if k >> 63 == 0 {
                    let f = self.faces[j];
                    self.pair(PairKind::PointTriangle, [i, f[0], f[1], f[2]])
                } else {
                    let (p, q) = (self.edges[i], self.edges[j]);
                    self.pair(PairKind::EdgeEdge, [p[0], p[1], q[0], q[1]])
                }
            })
            .collect()
    }

    /// The pair of `kind` on `vertices` with its offset and mollifier threshold.
    pub fn pair(&self, kind: PairKind, vertices: [usize; 4]) -> ContactPair {
        let r = vertices.map(|v| {
            let p = self.reference[v];
            Vector3::new(p[0], p[1], p[2])
        });
        let t = vertices.map(|v| self.vertex_thickness[v]);
        let (ta, tb, eps) = match kind {
            PairKind::PointTriangle => (t[0], (t[1] + t[2] + t[3]) / 3.0, 0.0),
            PairKind::EdgeEdge => (
                0.5 * (t[0] + t[1]),
                0.5 * (t[2] + t[3]),
                MOLLIFIER_REL * (r[1] - r[0]).norm_squared() * (r[3] - r[2]).norm_squared(),
            ),
        };
        let d_ref = points_distance(kind, &r);
        ContactPair {
            kind,
            vertices,
            offset: (0.5 * (ta + tb)).min(self.offset_cap * d_ref),
            mollifier_eps: eps,
        }
    }
}
