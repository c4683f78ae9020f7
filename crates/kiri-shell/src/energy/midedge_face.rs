//! Mid-edge second fundamental form of one face and the face energy with its exact
//! gradient and Hessian over the face's 21-DOF stencil.
//!
//! Stencil layout (local indices):
//! - `0..9`: the face's own vertices `q₀, q₁, q₂` (x, y, z each, mm);
//! - `9..18`: the vertex `dⱼ` across local edge `j` (opposite vertex of the neighbour), for
//!   `j = 0, 1, 2`; zero rows on the boundary;
//! - `18..21`: the edge director angles `θⱼ` (rad) of the face's edges `j = 0, 1, 2`.
//!
//! Each edge carries a unit mid-edge normal `nₑ ⊥ edge`, at angle `δ/2 + σθ` from the face
//! normal toward the face's interior, where `δ` is the signed bending angle of the edge
//! (0 on the boundary) and `σ = ±1` orients the shared DOF `θ`. With
//! `τⱼ = nⱼ · (qⱼ − qⱼ₊₁) = hⱼ sin(δⱼ/2 + σⱼθⱼ)` (`hⱼ` the altitude of `qⱼ`), the linear
//! interpolation of the mid-edge normals gives the second fundamental form
//! `b(Eᵢ, Eᵢ) = 2(τᵢ₊₁ + τᵢ₊₂)` (Morley-type, converges on unstructured meshes).

use nalgebra::{SMatrix, SVector, Vector3};

use super::face_quadratic::FaceQuadratic;
use crate::geometry::{altitude, dihedral, dihedral_angle};

/// Local gradient (21) of a face energy.
pub type LocalGrad = SVector<f64, 21>;
/// Local Hessian (21×21) of a face energy.
pub type LocalHess = SMatrix<f64, 21, 21>;

/// Geometry of one face's stencil at the current state.
#[derive(Clone, Copy, Debug)]
pub struct FaceState {
    /// The face's vertices (mm), counter-clockwise in the reference.
    pub q: [Vector3<f64>; 3],
    /// Vertex across each local edge, `None` on the boundary (mm).
    pub d: [Option<Vector3<f64>>; 3],
    /// Edge director angles (rad).
    pub theta: [f64; 3],
    /// Orientation of each edge's θ in this face (±1).
    pub sign: [f64; 3],
}

/// Error from a face whose current geometry is degenerate (zero area or edge).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DegenerateFace;

impl FaceState {
    /// The six strain measures `s = (|E₀|², |E₁|², |E₂|², B₀, B₁, B₂)` (mm², mm).
    pub fn strains(&self) -> Result<[f64; 6], DegenerateFace> {
        let q = &self.q;
        let mut s = [0.0; 6];
        let mut tau = [0.0; 3];
        let twice_area = (q[1] - q[0]).cross(&(q[2] - q[0])).norm();
        for j in 0..3 {
            let (a, b, c) = (&q[(j + 1) % 3], &q[(j + 2) % 3], &q[j]);
            let l = (b - a).norm();
            if !(l > 0.0 && twice_area > 0.0) {
                return Err(DegenerateFace);
            }
            s[j] = l * l;
            let h = twice_area / l;
            let delta = match &self.d[j] {
                Some(d) => dihedral_angle(a, b, c, d).ok_or(DegenerateFace)?,
                None => 0.0,
            };
            tau[j] = h * (0.5 * delta + self.sign[j] * self.theta[j]).sin();
        }
        for i in 0..3 {
            s[3 + i] = 2.0 * (tau[(i + 1) % 3] + tau[(i + 2) % 3]);
        }
        if s.iter().all(|v| v.is_finite()) {
            Ok(s)
        } else {
            Err(DegenerateFace)
        }
    }

    /// Face energy (kPa·mm³).
    pub fn energy(&self, quad: &FaceQuadratic) -> Result<f64, DegenerateFace> {
        Ok(quad.energy(&self.strains()?))
    }

    /// Face energy, local gradient and (if `hess` is given) local Hessian.
    pub fn derivatives(
        &self,
        quad: &FaceQuadratic,
        grad: &mut LocalGrad,
        hess: Option<&mut LocalHess>,
    ) -> Result<f64, DegenerateFace> {
        let q = &self.q;
        let want_hess = hess.is_some();
        // Jacobian of s (6 × 21) and the pieces needed for the Hessian of each τ.
        let mut jac = SMatrix::<f64, 6, 21>::zeros();
        let mut s = [0.0; 6];
        let mut tau = [0.0; 3];
        // Per edge: 13-vector ordering [a, b, c, d, θ] → local index.
        let mut tau_grad = [SVector::<f64, 13>::zeros(); 3];
        let mut tau_hess = [SMatrix::<f64, 13, 13>::zeros(); 3];
        let mut maps = [[0usize; 13]; 3];
        for j in 0..3 {
            let (ja, jb, jc) = ((j + 1) % 3, (j + 2) % 3, j);
            let (a, b, c) = (&q[ja], &q[jb], &q[jc]);
            let e = b - a;
            s[j] = e.norm_squared();
            for k in 0..3 {
                jac[(j, 3 * jb + k)] = 2.0 * e[k];
                jac[(j, 3 * ja + k)] = -2.0 * e[k];
            }
            let map = &mut maps[j];
            for k in 0..3 {
                map[k] = 3 * ja + k;
                map[3 + k] = 3 * jb + k;
                map[6 + k] = 3 * jc + k;
                map[9 + k] = 9 + 3 * j + k;
            }
            map[12] = 18 + j;
            // Altitude of c over edge ab: ordering [c, a, b] → 13-ordering [6..9, 0..3, 3..6].
            let alt = altitude(c, a, b).ok_or(DegenerateFace)?;
            let alt_map = [6usize, 7, 8, 0, 1, 2, 3, 4, 5];
            let mut gh = SVector::<f64, 13>::zeros();
            for r in 0..9 {
                gh[alt_map[r]] = alt.grad[r];
            }
            // Bending angle and its derivatives, ordering [a, b, c, d] = 13-ordering 0..12.
            let mut gphi = SVector::<f64, 13>::zeros();
            let mut delta = 0.0;
            let dih = match &self.d[j] {
                Some(d) => {
                    let dh = dihedral(a, b, c, d).ok_or(DegenerateFace)?;
                    delta = dh.value;
                    for r in 0..12 {
                        gphi[r] = 0.5 * dh.grad[r];
                    }
                    Some(dh)
                }
                None => None,
            };
            gphi[12] = self.sign[j];
            let phi = 0.5 * delta + self.sign[j] * self.theta[j];
            let (sp, cp) = phi.sin_cos();
            let h = alt.value;
            tau[j] = h * sp;
            tau_grad[j] = gh * sp + gphi * (h * cp);
            if want_hess {
                let th = &mut tau_hess[j];
                for r in 0..9 {
                    for cidx in 0..9 {
                        th[(alt_map[r], alt_map[cidx])] += sp * alt.hess[(r, cidx)];
                    }
                }
                if let Some(dh) = &dih {
                    let f = 0.5 * h * cp;
                    for r in 0..12 {
                        for cidx in 0..12 {
                            th[(r, cidx)] += f * dh.hess[(r, cidx)];
                        }
                    }
                }
                let cross = gh * gphi.transpose();
                *th += (cross + cross.transpose()) * cp - gphi * gphi.transpose() * (h * sp);
            }
        }
        for i in 0..3 {
            let (j1, j2) = ((i + 1) % 3, (i + 2) % 3);
            s[3 + i] = 2.0 * (tau[j1] + tau[j2]);
            for jj in [j1, j2] {
                for r in 0..13 {
                    jac[(3 + i, maps[jj][r])] += 2.0 * tau_grad[jj][r];
                }
            }
        }
        if !s.iter().all(|v| v.is_finite()) {
            return Err(DegenerateFace);
        }
        let energy = quad.energy(&s);
        let w = quad.gradient(&s);
        let wv = SVector::<f64, 6>::from_column_slice(&w);
        *grad = jac.transpose() * wv;
        if let Some(hess) = hess {
            let kmat = SMatrix::<f64, 6, 6>::from_fn(|r, c| quad.k_mat[r][c]);
            let kj = kmat * jac;
            *hess = jac.transpose() * kj;
            // Edge-length terms: ∂²|E_j|² = 2 [[I, −I], [−I, I]] on (a, b).
            for j in 0..3 {
                let (ja, jb) = ((j + 1) % 3, (j + 2) % 3);
                let f = 2.0 * w[j];
                for k in 0..3 {
                    let (ia, ib) = (3 * ja + k, 3 * jb + k);
                    hess[(ia, ia)] += f;
                    hess[(ib, ib)] += f;
                    hess[(ia, ib)] -= f;
                    hess[(ib, ia)] -= f;
                }
            }
            // τ terms: τ_j enters B_{j+1} and B_{j+2} with factor 2.
            for j in 0..3 {
                let cj = 2.0 * (w[3 + (j + 1) % 3] + w[3 + (j + 2) % 3]);
                let map = &maps[j];
                let th = &tau_hess[j];
                for r in 0..13 {
                    for c in 0..13 {
                        hess[(map[r], map[c])] += cj * th[(r, c)];
                    }
                }
            }
        }
        Ok(energy)
    }
}
