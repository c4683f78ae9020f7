//! The sector's energy, gradient and Hessian: the shell's own face kernels on the sector's
//! faces, whose stencils reach across the radial sides into the rotated neighbour copies.
//!
//! On a cyclically symmetric state the disc's energy is `n` times the sector's (each copy's
//! faces see the same rotated geometry, and a face's energy is invariant under rotation).
//! The Hessian is returned per copy offset `d = copy(column) − copy(row)` of the two slots
//! it couples, which is all a Bloch wave needs: its harmonic `k` weights offset `d` by the
//! phase `e^{i k d 2π/n}` (see [`super::bloch`]).

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use super::orbit::{SectorMap, Slot};
use crate::energy::midedge_face::{FaceState, LocalGrad, LocalHess};
use crate::energy::shell::{Shell, ShellError};

/// One entry of the sector Hessian (lower triangle, `row ≥ col`, sector DOF indices):
/// `value` (kPa·mm³ per unit of the two DOFs) couples a DOF of copy `c` with one of copy
/// `c + offset`.
#[derive(Clone, Copy, Debug)]
pub struct HessEntry {
    /// Row (sector DOF).
    pub row: u32,
    /// Column (sector DOF).
    pub col: u32,
    /// Copy offset of the column's slot relative to the row's.
    pub offset: i32,
    /// Value.
    pub value: f64,
}

/// One stencil slot in sector DOFs: its first local row, its sector DOFs, how many (3 or
/// 1), its copy, and its transform (local row `i` = `Σ_j t[i][j]` · sector DOF `j`).
type SlotMap = (usize, [u32; 3], usize, usize, Matrix3<f64>);

/// A shell seen through its sector map.
pub struct SectorShell<'a> {
    /// The disc's shell (its faces `0..map.faces` are the sector's).
    pub shell: &'a Shell,
    /// The cyclic structure.
    pub map: &'a SectorMap,
    rotations: Vec<Matrix3<f64>>,
}

/// Faces per parallel block (the scatter is sequential, in face order).
const BLOCK: usize = 128;

impl<'a> SectorShell<'a> {
    /// The sector view of `shell` through `map`.
    pub fn new(shell: &'a Shell, map: &'a SectorMap) -> SectorShell<'a> {
        let rotations = (0..map.sectors).map(|j| map.rotation(j)).collect();
        SectorShell {
            shell,
            map,
            rotations,
        }
    }

    /// Rotation of copy `copy` (sector frame → disc frame).
    pub fn rotation(&self, copy: usize) -> &Matrix3<f64> {
        &self.rotations[copy]
    }

    fn position(&self, y: &[f64], v: usize, copy: usize) -> Vector3<f64> {
        self.rotations[copy] * Vector3::new(y[3 * v], y[3 * v + 1], y[3 * v + 2])
    }

    fn slot_position(&self, y: &[f64], s: Slot) -> Option<Vector3<f64>> {
        match s {
            Slot::Vertex { v, copy } => Some(self.position(y, v, copy)),
            _ => None,
        }
    }

    /// The stencil geometry of sector face `f` in sector state `y`.
    pub fn face_state(&self, y: &[f64], f: usize) -> FaceState {
        let s = &self.map.slots[f];
        let nv3 = 3 * self.map.n_vertices;
        let pos = |k: usize| self.slot_position(y, s[k]).unwrap_or_else(Vector3::zeros);
        FaceState {
            q: [pos(0), pos(1), pos(2)],
            d: [3, 4, 5].map(|k| self.slot_position(y, s[k])),
            theta: [6, 7, 8].map(|k| match s[k] {
                Slot::Edge { e, sign, .. } => sign * y[nv3 + e],
                _ => 0.0,
            }),
            sign: self.shell.face_edge_sign[f],
        }
    }

    /// The sector's energy (kPa·mm³): the disc's over n on a symmetric state.
    pub fn energy(&self, y: &[f64]) -> Result<f64, ShellError> {
        let per_face: Vec<_> = (0..self.map.faces)
            .into_par_iter()
            .with_min_len(BLOCK)
            .map(|f| self.face_state(y, f).energy(&self.shell.quads[f]))
            .collect();
        let mut e = 0.0;
        for (f, r) in per_face.into_iter().enumerate() {
            e += r.map_err(|_| ShellError::Degenerate { face: f })?;
        }
        Ok(e)
    }

    /// Energy, gradient in the sector DOFs (`grad`, length `map.n_dofs()`) and, with
    /// `hess`, the Hessian's lower-triangle entries appended in face order. `grad_abs`
    /// receives `Σ_faces |local gradient|` per DOF (the round-off scale of `grad`). The
    /// entries' order and structure depend on the mesh only, not on the state.
    pub fn evaluate(
        &self,
        y: &[f64],
        grad: &mut [f64],
        grad_abs: &mut [f64],
        mut hess: Option<&mut Vec<HessEntry>>,
    ) -> Result<f64, ShellError> {
        grad.iter_mut().for_each(|g| *g = 0.0);
        grad_abs.iter_mut().for_each(|g| *g = 0.0);
        if let Some(h) = hess.as_deref_mut() {
            h.clear();
        }
        let want_hess = hess.is_some();
        let nf = self.map.faces;
        let mut energy = 0.0;
        let mut start = 0;
        while start < nf {
            let end = (start + BLOCK).min(nf);
            let results: Vec<_> = (start..end)
                .into_par_iter()
                .map(|f| {
                    let mut g = LocalGrad::zeros();
                    let mut h = Box::new(LocalHess::zeros());
                    let e = self.face_state(y, f).derivatives(
                        &self.shell.quads[f],
                        &mut g,
                        if want_hess { Some(&mut h) } else { None },
                    );
                    (e, g, h)
                })
                .collect();
            for (i, (e, g, h)) in results.into_iter().enumerate() {
                let f = start + i;
                energy += e.map_err(|_| ShellError::Degenerate { face: f })?;
                self.scatter(
                    f,
                    &g,
                    if want_hess { Some(&h) } else { None },
                    grad,
                    grad_abs,
                    hess.as_deref_mut(),
                );
            }
            start = end;
        }
        Ok(energy)
    }

    /// Slot `k` (`s`) in sector DOFs.
    fn slot_map(&self, s: Slot, k: usize) -> Option<SlotMap> {
        let nv3 = 3 * self.map.n_vertices;
        match s {
            Slot::None => None,
            Slot::Vertex { v, copy } => {
                let dofs = [3 * v as u32, 3 * v as u32 + 1, 3 * v as u32 + 2];
                Some((3 * k, dofs, 3, copy, self.rotations[copy]))
            }
            Slot::Edge { e, copy, sign } => {
                let mut t = Matrix3::zeros();
                t[(0, 0)] = sign;
                Some((18 + (k - 6), [(nv3 + e) as u32, 0, 0], 1, copy, t))
            }
        }
    }

    fn scatter(
        &self,
        f: usize,
        g: &LocalGrad,
        h: Option<&LocalHess>,
        grad: &mut [f64],
        grad_abs: &mut [f64],
        hess: Option<&mut Vec<HessEntry>>,
    ) {
        let slots = &self.map.slots[f];
        let mut maps: [Option<SlotMap>; 9] = [None; 9];
        for k in 0..9 {
            maps[k] = self.slot_map(slots[k], k);
        }
        let maps = maps.iter().flatten();
        for &(r0, dofs, n, _, t) in maps.clone() {
            for j in 0..n {
                let (mut v, mut a) = (0.0, 0.0);
                for i in 0..n {
                    v += t[(i, j)] * g[r0 + i];
                    a += (t[(i, j)] * g[r0 + i]).abs();
                }
                grad[dofs[j] as usize] += v;
                grad_abs[dofs[j] as usize] += a;
            }
        }
        let (Some(h), Some(out)) = (h, hess) else {
            return;
        };
        for &(ra, da, na, ca, ta) in maps.clone() {
            let tat = ta.transpose();
            for &(rb, db, nb, cb, tb) in maps.clone() {
                // Block Taᵀ H_ab Tb (an edge's block padded with zeros to 3×3).
                let mut hab = Matrix3::zeros();
                for i in 0..na {
                    for j in 0..nb {
                        hab[(i, j)] = h[(ra + i, rb + j)];
                    }
                }
                let blk = tat * hab * tb;
                let offset = cb as i32 - ca as i32;
                for p in 0..na {
                    for q in 0..nb {
                        // Every lower entry, zero or not: the list's structure depends on the
                        // mesh only, so scatter maps can be cached.
                        if da[p] >= db[q] {
                            out.push(HessEntry {
                                row: da[p],
                                col: db[q],
                                offset,
                                value: blk[(p, q)],
                            });
                        }
                    }
                }
            }
        }
    }
}
