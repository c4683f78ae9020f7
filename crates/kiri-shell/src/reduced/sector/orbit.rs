//! The cyclic structure of a shell on an n-fold symmetric mesh: every vertex and edge of
//! the disc as the image of one sector DOF under a rotation by a whole number of sector
//! angles, and the stencils of the sector's faces written in sector DOFs.
//!
//! Sector DOF vector `y` (length `3·n_vertices + n_edges`): sector vertex positions in the
//! sector frame (the disc frame rotated by `start`, so the sector's first radial side is
//! the +x axis; mm), then one director angle per edge orbit (rad). A disc vertex that is
//! copy `j` of sector vertex `v` sits at `Rz(start + j·pitch) y_v`; a disc edge that is copy
//! `j` of edge orbit `e` has director angle `sign · y_e`.

use std::collections::HashMap;

use kiri_mesh::CyclicDiscMesh;
use nalgebra::Matrix3;

use crate::energy::shell::Shell;

/// What one stencil slot of a sector face refers to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Slot {
    /// No DOF (the boundary: no vertex across the edge).
    None,
    /// Sector vertex `v` rotated into copy `copy`.
    Vertex {
        /// Sector vertex.
        v: usize,
        /// Copy (rotation by `copy · pitch`).
        copy: usize,
    },
    /// Edge orbit `e` in copy `copy`; the disc edge's angle is `sign · y_e`.
    Edge {
        /// Edge orbit.
        e: usize,
        /// Copy.
        copy: usize,
        /// Orientation of the disc edge's angle relative to the orbit's (±1).
        sign: f64,
    },
}

/// Why a shell cannot be reduced to a sector.
#[derive(Debug, thiserror::Error)]
pub enum OrbitError {
    /// The shell's mesh is not the cyclic mesh it is paired with.
    #[error("the shell's mesh is not the cyclic mesh's ({0})")]
    Mismatch(String),
}

/// The cyclic structure of a shell (see the module docs).
#[derive(Clone, Debug)]
pub struct SectorMap {
    /// Number of sectors n.
    pub sectors: usize,
    /// Sector angle 2π/n (rad).
    pub pitch: f64,
    /// Angle of the sector frame's +x axis in the disc frame (rad).
    pub start: f64,
    /// Sector vertices (the centre is vertex 0).
    pub n_vertices: usize,
    /// Edge orbits.
    pub n_edges: usize,
    /// The sector's faces: disc faces `0..faces` (copy 0).
    pub faces: usize,
    /// Per sector face: slots of the 21-DOF stencil grouped as the shell's (three own
    /// vertices, three across-edge vertices, three edges).
    pub slots: Vec<[Slot; 9]>,
    /// Per disc vertex: `(sector vertex, copy)`.
    pub vertex_orbit: Vec<(usize, usize)>,
    /// Per disc edge: `(edge orbit, copy, sign)`.
    pub edge_orbit: Vec<(usize, usize, f64)>,
    /// Per sector vertex: its copy-0 disc vertex.
    pub vertex_rep: Vec<usize>,
    /// Per edge orbit: its copy-0 disc edge.
    pub edge_rep: Vec<usize>,
    /// The sector vertex on the first radial side at the rim (pins the rotation about the
    /// axis: its sector-frame y).
    pub side_rim_vertex: usize,
}

impl SectorMap {
    /// The cyclic structure of `shell`, which must be built on `mesh`'s disc.
    pub fn new(shell: &Shell, mesh: &CyclicDiscMesh) -> Result<SectorMap, OrbitError> {
        let n = mesh.sectors;
        let nsf = mesh.faces_per_sector;
        if shell.faces != mesh.disc.mesh.faces {
            return Err(OrbitError::Mismatch("faces differ".into()));
        }
        let vertex_orbit = mesh.vertex_orbit.clone();
        let rotate_vertex = |v: usize| {
            let (r, j) = vertex_orbit[v];
            mesh.disc_vertex(r, j + 1)
        };
        let rotate_face = |f: usize| ((f / nsf + 1) % n) * nsf + f % nsf;
        let n_full_edges = shell.n_edges;
        // Disc edges by vertex pair, and each edge's first face and local index.
        let mut by_pair = HashMap::with_capacity(n_full_edges);
        let mut first_face = vec![(usize::MAX, 0usize); n_full_edges];
        let mut pairs = vec![[0usize; 2]; n_full_edges];
        for (f, face) in shell.faces.iter().enumerate() {
            for l in 0..3 {
                let e = shell.face_edges[f][l];
                let (a, b) = (face[(l + 1) % 3], face[(l + 2) % 3]);
                by_pair.insert((a.min(b), a.max(b)), e);
                pairs[e] = [a, b];
                if first_face[e].0 == usize::MAX {
                    first_face[e] = (f, l);
                }
            }
        }
        const UNSET: usize = usize::MAX;
        let mut edge_orbit = vec![(UNSET, 0usize, 0.0f64); n_full_edges];
        let mut edge_rep = Vec::new();
        for e0 in 0..n_full_edges {
            if edge_orbit[e0].0 != UNSET {
                continue;
            }
            let r = edge_rep.len();
            edge_rep.push(e0);
            let (f0, l) = first_face[e0];
            let sign0 = shell.face_edge_sign[f0][l];
            let (mut e, mut f) = (e0, f0);
            for j in 0..n {
                if shell.face_edges[f][l] != e {
                    return Err(OrbitError::Mismatch(format!(
                        "edge {e} is not the rotated image of edge {e0}"
                    )));
                }
                if edge_orbit[e].0 != UNSET {
                    return Err(OrbitError::Mismatch(format!("edge {e} in two orbits")));
                }
                edge_orbit[e] = (r, j, shell.face_edge_sign[f][l] * sign0);
                let [a, b] = pairs[e];
                let (ra, rb) = (rotate_vertex(a), rotate_vertex(b));
                e = *by_pair
                    .get(&(ra.min(rb), ra.max(rb)))
                    .ok_or_else(|| OrbitError::Mismatch(format!("edge {e} has no image")))?;
                f = rotate_face(f);
            }
            if e != e0 {
                return Err(OrbitError::Mismatch(format!(
                    "edge {e0}'s orbit does not close"
                )));
            }
        }
        let vertex_slot = |v: usize| {
            let (r, j) = vertex_orbit[v];
            Slot::Vertex { v: r, copy: j }
        };
        let slots = (0..nsf)
            .map(|f| {
                let face = shell.faces[f];
                let mut s = [Slot::None; 9];
                for l in 0..3 {
                    s[l] = vertex_slot(face[l]);
                    if let Some(d) = shell.opposite[f][l] {
                        s[3 + l] = vertex_slot(d);
                    }
                    let (e, copy, sign) = edge_orbit[shell.face_edges[f][l]];
                    s[6 + l] = Slot::Edge { e, copy, sign };
                }
                s
            })
            .collect();
        let mut vertex_rep = vec![0; mesh.sector_vertices];
        for (v, &(r, j)) in vertex_orbit.iter().enumerate() {
            if j == 0 {
                vertex_rep[r] = v;
            }
        }
        Ok(SectorMap {
            sectors: n,
            pitch: mesh.pitch_rad,
            start: mesh.start_rad,
            n_vertices: mesh.sector_vertices,
            n_edges: edge_rep.len(),
            faces: nsf,
            slots,
            vertex_orbit,
            edge_orbit,
            vertex_rep,
            edge_rep,
            side_rim_vertex: mesh.side_rim_vertex,
        })
    }

    /// Length of the sector DOF vector.
    pub fn n_dofs(&self) -> usize {
        3 * self.n_vertices + self.n_edges
    }

    /// Rotation from the sector frame to copy `copy` in the disc frame.
    pub fn rotation(&self, copy: usize) -> Matrix3<f64> {
        let (s, c) = (self.start + copy as f64 * self.pitch).sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// The sector state of the flat reference of `shell`.
    pub fn flat_state(&self, shell: &Shell) -> Vec<f64> {
        let mut y = vec![0.0; self.n_dofs()];
        let r = self.rotation(0).transpose();
        for (v, &d) in self.vertex_rep.iter().enumerate() {
            let p = shell.reference[d];
            let q = r * nalgebra::Vector3::new(p[0], p[1], 0.0);
            y[3 * v] = q[0];
            y[3 * v + 1] = q[1];
        }
        // The centre sits on the axis exactly.
        y[0] = 0.0;
        y[1] = 0.0;
        y
    }

    /// The disc state (shell DOF vector) that repeats sector state `y` in every copy.
    pub fn replicate(&self, y: &[f64]) -> Vec<f64> {
        let nv = self.vertex_orbit.len();
        let mut x = vec![0.0; 3 * nv + self.edge_orbit.len()];
        let rotations: Vec<Matrix3<f64>> = (0..self.sectors).map(|j| self.rotation(j)).collect();
        for (v, &(r, j)) in self.vertex_orbit.iter().enumerate() {
            let p = rotations[j] * nalgebra::Vector3::new(y[3 * r], y[3 * r + 1], y[3 * r + 2]);
            x[3 * v..3 * v + 3].copy_from_slice(p.as_slice());
        }
        for (e, &(r, _, sign)) in self.edge_orbit.iter().enumerate() {
            x[3 * nv + e] = sign * y[3 * self.n_vertices + r];
        }
        x
    }
}
