//! Candidate contact pairs from a bounding-volume hierarchy (kiri-mesh's [`Bvh`]) over the
//! triangles: every point–triangle and edge–edge pair of primitives sharing no vertex whose
//! boxes come within a gap of each other, with its offset (see
//! [`super::contact_barrier`]). The boxes are those of the state (for the active set) or
//! those a motion sweeps (for continuous collision detection and the line search).
//!
//! Deterministic: the BVH is built and traversed sequentially, each pair is emitted once
//! (by the triangle pair of its primitives' lowest-index faces) and the pairs are sorted
//! (kind, then vertex and triangle or edge indices), so the list does not depend on the
//! thread count.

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
    /// Per vertex: the lowest-index face holding it (the one triangle pair that emits its
    /// point–triangle pairs, so none is emitted twice).
    pub vertex_owner: Vec<usize>,
    /// Per edge: the lowest-index face holding it.
    pub edge_owner: Vec<usize>,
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
        let mut vertex_owner = vec![usize::MAX; shell.n_vertices()];
        let mut edge_owner = vec![usize::MAX; shell.n_edges];
        for (f, face) in shell.faces.iter().enumerate() {
            for j in 0..3 {
                vertex_owner[face[j]] = vertex_owner[face[j]].min(f);
                edge_owner[shell.face_edges[f][j]] = edge_owner[shell.face_edges[f][j]].min(f);
            }
        }
        let mut mesh = ContactMesh {
            vertex_owner,
            edge_owner,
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

    /// Every pair (sharing no vertex) whose vertex boxes `boxes` may come within its
    /// offset plus `extra` (mm), sorted, with offsets and mollifier
    /// thresholds. Conservative: a pair left out has box distance, hence distance, above
    /// `min(ξ_max, cap · U_ref) + extra ≥ ξ + extra`, with `U_ref` the largest reference
    /// distance between its vertices (≥ its reference distance).
    pub fn candidates(&self, boxes: &[Aabb], extra: f64) -> Vec<ContactPair> {
        let xi_max = self.max_offset();
        let gap = xi_max + extra;
        let far = |a: &[usize], b: &[usize]| {
            let mut m: f64 = 0.0;
            for &i in a {
                for &j in b {
                    let (p, q) = (self.reference[i], self.reference[j]);
                    m = m.max((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2));
                }
            }
            xi_max.min(self.offset_cap * m.sqrt()) + extra
        };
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
            for (tri, other, own, of) in [(a, b, fa, fb), (b, a, fb, fa)] {
                for &v in &tri {
                    // Emitted by the owner's pair only: its box holds the vertex's, so it is
                    // visited whenever the vertex's box comes near.
                    if self.vertex_owner[v] == own
                        && !other.contains(&v)
                        && boxes[v].within(&face_boxes[of], far(&[v], &self.faces[of]))
                    {
                        keys.push(pt(v, of));
                    }
                }
            }
            for &ea in &self.face_edges[fa] {
                for &eb in &self.face_edges[fb] {
                    let (p, q) = (self.edges[ea], self.edges[eb]);
                    if self.edge_owner[ea] == fa
                        && self.edge_owner[eb] == fb
                        && p[0] != q[0]
                        && p[0] != q[1]
                        && p[1] != q[0]
                        && p[1] != q[1]
                        && edge_boxes[ea].within(&edge_boxes[eb], far(&p, &q))
                    {
                        keys.push(ee(ea, eb));
                    }
                }
            }
        });
        keys.sort_unstable();
        debug_assert!(keys.windows(2).all(|w| w[0] < w[1]), "a pair emitted twice");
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

    fn ref_points(&self, vs: &[usize]) -> Vec<[f64; 3]> {
        vs.iter().map(|&v| self.reference[v]).collect()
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
        let mean = 0.5 * (ta + tb);
        // The reference distance matters only when the cap can bind: skip it when the
        // primitives' reference boxes are already far enough apart.
        let split = match kind {
            PairKind::PointTriangle => 1,
            PairKind::EdgeEdge => 2,
        };
        let (a, b) = (
            Aabb::of(&self.ref_points(&vertices[..split])),
            Aabb::of(&self.ref_points(&vertices[split..])),
        );
        let lower = [0, 1]
            .map(|k| (a.lo[k] - b.hi[k]).max(b.lo[k] - a.hi[k]).max(0.0))
            .iter()
            .map(|e| e * e)
            .sum::<f64>()
            .sqrt();
        let offset = if self.offset_cap * lower >= mean {
            mean
        } else {
            mean.min(self.offset_cap * points_distance(kind, &r))
        };
        ContactPair {
            kind,
            vertices,
            offset,
            mollifier_eps: eps,
        }
    }
}
