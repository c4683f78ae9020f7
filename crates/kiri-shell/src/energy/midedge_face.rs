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
//! `τⱼ = hⱼ φⱼ`, `φⱼ = δⱼ/2 + σⱼθⱼ` (`hⱼ` the altitude of `qⱼ`), the linear interpolation of
//! the mid-edge normals gives the second fundamental form `b(Eᵢ, Eᵢ) = 2(τᵢ₊₁ + τᵢ₊₂)`
//! (Morley-type, converges on unstructured meshes).
//!
//! The profile `τ = h φ` agrees with the projections `h sin φ` and `h tan φ` (libshell's
//! `MidedgeAngleSin` / `MidedgeAngleTan`) to O(φ³), so all three have the same continuum
//! limit; it is chosen because
//! - the sine gives an edge folded flat (`δ = π`, faces back to back) at `θ = π/2` zero
//!   bending energy on both sides (`sin π = sin 0 = 0`), a spurious mode that compressed
//!   bare gap strips of the kirigami disc fall into on fine meshes;
//! - the tangent removes that mode with a barrier at `|φ| = π/2` that Newton crosses badly;
//! - `τ` proportional to the turning angle closes a naturally curved strip into a ring
//!   exactly in the limit.

use nalgebra::{SMatrix, SVector, Vector3};

use super::face_law::FaceLaw;
use super::neo_hookean::StrainDerivatives;
use crate::geometry::{
    dihedral_angle, dihedral_with, normal_angle_derivatives, FaceAltitudes, NormalAngle,
};

/// Local gradient (21) of a face energy.
pub type LocalGrad = SVector<f64, 21>;
/// Local Hessian (21×21) of a face energy.
pub type LocalHess = SMatrix<f64, 21, 21>;
/// Local gradient (12: the face's vertices, then its edges' absolute director angles) of a
/// face energy in the one-ring chart (kPa·mm³/mm, kPa·mm³/rad).
pub type LiftedGrad = SVector<f64, 12>;
/// Local Hessian (12×12) of a face energy in the one-ring chart.
pub type LiftedHess = SMatrix<f64, 12, 12>;
/// A face's energy (kPa·mm³) with its gradient (kPa·mm³/rad) and Hessian (kPa·mm³/rad²)
/// in its three director angles.
pub type DirectorDerivatives = (f64, [f64; 3], [[f64; 3]; 3]);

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
        self.strains_and_altitudes().map(|(s, _, _)| s)
    }

    /// The strain measures, the altitudes `hⱼ` (mm) of each vertex `qⱼ` over its opposite
    /// edge, which scale the bending strains (`∂τⱼ/∂θⱼ = σⱼ hⱼ`), and the mid-edge angles
    /// `φⱼ` (rad).
    #[allow(clippy::type_complexity)]
    fn strains_and_altitudes(&self) -> Result<([f64; 6], [f64; 3], [f64; 3]), DegenerateFace> {
        let q = &self.q;
        let mut s = [0.0; 6];
        let mut tau = [0.0; 3];
        let mut altitudes = [0.0; 3];
        let mut phis = [0.0; 3];
        let twice_area = (q[1] - q[0]).cross(&(q[2] - q[0])).norm();
        for j in 0..3 {
            let (a, b, c) = (&q[(j + 1) % 3], &q[(j + 2) % 3], &q[j]);
            let l = (b - a).norm();
            if !(l > 0.0 && twice_area > 0.0) {
                return Err(DegenerateFace);
            }
            s[j] = l * l;
            let h = twice_area / l;
            altitudes[j] = h;
            let delta = match &self.d[j] {
                Some(d) => dihedral_angle(a, b, c, d).ok_or(DegenerateFace)?,
                None => 0.0,
            };
            phis[j] = 0.5 * delta + self.sign[j] * self.theta[j];
            tau[j] = h * phis[j];
        }
        for i in 0..3 {
            s[3 + i] = 2.0 * (tau[(i + 1) % 3] + tau[(i + 2) % 3]);
        }
        if s.iter().all(|v| v.is_finite()) {
            Ok((s, altitudes, phis))
        } else {
            Err(DegenerateFace)
        }
    }

    /// Face energy (kPa·mm³).
    pub fn energy(&self, law: &FaceLaw) -> Result<f64, DegenerateFace> {
        law.energy(&self.strains()?)
    }

    /// Face energy with its gradient and Hessian in the face's three director angles only
    /// (positions held). The bending strains are linear in the angles,
    /// `∂B_i/∂θ_j = 2 h_j σ_j` for `j ≠ i`, so the Hessian is exactly `J_θᵀ K J_θ`: no
    /// geometric derivatives are needed.
    pub fn director_derivatives(
        &self,
        law: &FaceLaw,
    ) -> Result<DirectorDerivatives, DegenerateFace> {
        let (s, altitudes, _) = self.strains_and_altitudes()?;
        let (energy, w, k_mat) = law.evaluate(&s, true)?;
        let k_mat = k_mat.ok_or(DegenerateFace)?;
        // d[j] = ∂τ_j/∂θ_j; J[i][j] = ∂B_i/∂θ_j.
        let d: [f64; 3] = std::array::from_fn(|j| altitudes[j] * self.sign[j]);
        let jac: [[f64; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| if i == j { 0.0 } else { 2.0 * d[j] }));
        let grad = std::array::from_fn(|j| (0..3).map(|i| w[3 + i] * jac[i][j]).sum());
        let hess = std::array::from_fn(|a| {
            std::array::from_fn(|b| {
                let mut v = 0.0;
                for i in 0..3 {
                    for m in 0..3 {
                        v += jac[i][a] * k_mat[3 + i][3 + m] * jac[m][b];
                    }
                }
                v
            })
        });
        Ok((energy, grad, hess))
    }

    /// Face energy, local gradient and (if `hess` is given) local Hessian.
    ///
    /// The strains and the law are evaluated first (as in [`Self::energy`], so the energy is
    /// the line search's to the last bit); then the three altitudes come from one shared area
    /// derivative ([`FaceAltitudes`]) and, edge by edge, the bending-angle derivatives go into
    /// the strain Jacobian `J` (6 × 21) and, weighted by the law's gradient `w`, into the
    /// Hessian: `H = JᵀKJ + Σ_s w_s ∂²s + (cross terms of τ = hφ)`, the cross terms as the
    /// rank-6 product `U Vᵀ + V Uᵀ`. The second-derivative terms are added on the lower
    /// triangle only, `JᵀKJ + UVᵀ + VUᵀ` as one rank-12 product on it, and the lower
    /// triangle is mirrored, so the returned Hessian is exactly symmetric.
    pub fn derivatives(
        &self,
        law: &FaceLaw,
        grad: &mut LocalGrad,
        hess: Option<&mut LocalHess>,
    ) -> Result<f64, DegenerateFace> {
        let q = &self.q;
        let mut dihedrals: [Option<crate::geometry::Dihedral>; 3] = [None, None, None];
        let mut angles = [EdgeAngle::<21>::default(); 3];
        for j in 0..3 {
            let (ja, jb, jc) = ((j + 1) % 3, (j + 2) % 3, j);
            let angle = &mut angles[j];
            if let Some(d) = &self.d[j] {
                let dh = dihedral_with(&q[ja], &q[jb], &q[jc], d, hess.is_some())
                    .ok_or(DegenerateFace)?;
                for (blk, o) in [3 * ja, 3 * jb, 3 * jc, 9 + 3 * j].into_iter().enumerate() {
                    angle
                        .grad
                        .fixed_rows_mut::<3>(o)
                        .copy_from(&(dh.grad.fixed_rows::<3>(3 * blk) * 0.5));
                }
                angle.value = 0.5 * dh.value;
                dihedrals[j] = Some(dh);
            }
            angle.grad[18 + j] = self.sign[j];
            angle.value += self.sign[j] * self.theta[j];
        }
        let s = self.strains()?;
        let law_derivatives = law.evaluate(&s, hess.is_some())?;
        self.chain_rule(law_derivatives, &angles, grad, hess, |j, weight, hm| {
            let Some(dh) = &dihedrals[j] else {
                return;
            };
            // ∇²φ_j = ∇²δ_j / 2 on the points (a, b, c, d).
            let (ja, jb, jc) = ((j + 1) % 3, (j + 2) % 3, j);
            let off = [3 * ja, 3 * jb, 3 * jc, 9 + 3 * j];
            for (bi, &ri) in off.iter().enumerate() {
                for (bj, &rj) in off.iter().enumerate() {
                    // Lower block triangle only (mirrored later); the (c, d) blocks of the
                    // bending angle's Hessian are zero.
                    if ri < rj || (bi + bj == 5 && bi.min(bj) == 2) {
                        continue;
                    }
                    let mut blk = hm.fixed_view_mut::<3, 3>(ri, rj);
                    blk += dh.hess.fixed_view::<3, 3>(3 * bi, 3 * bj) * (0.5 * weight);
                }
            }
        })
    }

    /// The first half of the one-ring chart's face evaluation: the strains, the mid-edge
    /// angles and the layer law's energy, gradient and (with `want_hess`) Hessian in the
    /// strains, with the face's share of the gradient in its edges' absolute angles,
    /// `∂E/∂θ̂ⱼ = −σⱼ hⱼ 2(w_{B,j+1} + w_{B,j+2})` (`∂B_i/∂θ̂ⱼ = −2σⱼhⱼ`, `i ≠ j`). The
    /// energy is computed as in [`Self::energy`] (the line search's to the last bit).
    pub fn lifted_strains(
        &self,
        law: &FaceLaw,
        want_hess: bool,
    ) -> Result<LiftedStrains, DegenerateFace> {
        let (s, altitudes, phis) = self.strains_and_altitudes()?;
        let law = law.evaluate(&s, want_hess)?;
        let w = &law.1;
        let angle_grad = std::array::from_fn(|j| {
            -self.sign[j] * altitudes[j] * 2.0 * (w[3 + (j + 1) % 3] + w[3 + (j + 2) % 3])
        });
        Ok(LiftedStrains {
            law,
            phis,
            angle_grad,
        })
    }

    /// The face energy's gradient and Hessian in the one-ring chart (see
    /// [`crate::energy::lifted`]): over the face's own vertices (`0..9`) and its three
    /// edges' absolute director angles `θ̂ⱼ` (`9..12`), where `φⱼ = αⱼ − σⱼ θ̂ⱼ` and `αⱼ`
    /// ([`crate::geometry::normal_angle()`]) is the angle of the face normal about the
    /// face's traversal of edge `j` from the edge's reference vector `refs[j]`, given the
    /// face's [`Self::lifted_strains`]. Same energy as [`Self::derivatives`]. `extra[j]` is
    /// added to the weight of `∇²αⱼ` in the Hessian (the curvature term of the chart). The
    /// gradients of the three normal angles, which the maps between the charts need, are
    /// written to `normal_angles`.
    pub fn lifted_derivatives(
        &self,
        strains: &LiftedStrains,
        refs: &[Vector3<f64>; 3],
        extra: &[f64; 3],
        grad: &mut LiftedGrad,
        hess: Option<&mut LiftedHess>,
        normal_angles: &mut FaceNormalAngles,
    ) -> Result<f64, DegenerateFace> {
        let q = &self.q;
        let mut angles = [EdgeAngle::<12>::default(); 3];
        let mut normals: [NormalAngle; 3] = std::array::from_fn(|_| NormalAngle::zero());
        for j in 0..3 {
            let (ja, jb, jc) = ((j + 1) % 3, (j + 2) % 3, j);
            let na = &mut normals[j];
            normal_angle_derivatives(&q[ja], &q[jb], &q[jc], &refs[j], na).ok_or(DegenerateFace)?;
            let angle = &mut angles[j];
            for (blk, o) in [3 * ja, 3 * jb, 3 * jc].into_iter().enumerate() {
                angle
                    .grad
                    .fixed_rows_mut::<3>(o)
                    .copy_from(&na.grad.fixed_rows::<3>(3 * blk));
            }
            angle.grad[9 + j] = -self.sign[j];
            angle.value = strains.phis[j];
            normal_angles.grads[j] = angle.grad.fixed_rows::<9>(0).into_owned();
        }
        self.chain_rule(strains.law, &angles, grad, hess, |j, weight, hm| {
            add_normal_angle_hessian(j, &normals[j].hess, weight + extra[j], hm);
        })
    }

    /// The energy with its gradient and Hessian over an `N`-DOF stencil whose first nine
    /// DOFs are the face's vertices, given the layer law's derivatives in the strains and
    /// the mid-edge angles `φⱼ` with their gradients;
    /// `add_angle_hessian(j, w, H)` adds `w ∇²φⱼ` to the lower triangle of `H`.
    fn chain_rule<const N: usize>(
        &self,
        (energy, w, k_mat): StrainDerivatives,
        angles: &[EdgeAngle<N>; 3],
        grad: &mut SVector<f64, N>,
        mut hess: Option<&mut SMatrix<f64, N, N>>,
        mut add_angle_hessian: impl FnMut(usize, f64, &mut SMatrix<f64, N, N>),
    ) -> Result<f64, DegenerateFace> {
        let q = &self.q;
        let alts = FaceAltitudes::new(q).ok_or(DegenerateFace)?;
        let mut jac = SMatrix::<f64, 6, N>::zeros();
        // Columns j: `2(w_{B,j+1} + w_{B,j+2}) ∇h_j` and `∇φ_j` (local indices).
        let mut u = SMatrix::<f64, N, 3>::zeros();
        let mut v = SMatrix::<f64, N, 3>::zeros();
        // Weights of the altitudes' Hessians: `2(w_{B,j+1} + w_{B,j+2}) φ_j`.
        let mut alt_weights = [0.0; 3];
        if let Some(h) = hess.as_deref_mut() {
            h.as_mut_slice().fill(0.0);
        }
        for j in 0..3 {
            let (ja, jb) = ((j + 1) % 3, (j + 2) % 3);
            let e = q[jb] - q[ja];
            for k in 0..3 {
                jac[(j, 3 * jb + k)] = 2.0 * e[k];
                jac[(j, 3 * ja + k)] = -2.0 * e[k];
            }
            let mut gh = SVector::<f64, N>::zeros();
            gh.fixed_rows_mut::<9>(0).copy_from(&alts.grad[j]);
            let (phi, gphi) = (angles[j].value, &angles[j].grad);
            let h = alts.value[j];
            // ∇τ_j; τ_j enters B_{j+1} and B_{j+2} with factor 2.
            let tau_grad = gh * (2.0 * phi) + gphi * (2.0 * h);
            for i in [(j + 1) % 3, (j + 2) % 3] {
                let mut row = jac.row_mut(3 + i);
                row += tau_grad.transpose();
            }
            if let Some(hm) = hess.as_deref_mut() {
                let cj = 2.0 * (w[3 + (j + 1) % 3] + w[3 + (j + 2) % 3]);
                alt_weights[j] = cj * phi;
                add_angle_hessian(j, cj * h, hm);
                u.set_column(j, &(gh * cj));
                v.set_column(j, gphi);
            }
        }
        if let Some(hm) = hess.as_deref_mut() {
            let h9 = alts.weighted_hessian(alt_weights);
            for c in 0..9 {
                for r in c..9 {
                    hm[(r, c)] += h9[(r, c)];
                }
            }
        }
        let wv = SVector::<f64, 6>::from_column_slice(&w);
        *grad = jac.transpose() * wv;
        if let Some(hm) = hess {
            // A law asked for its Hessian always gives one; without it the half-built local
            // Hessian would not be mirrored.
            let k_mat = k_mat.ok_or(DegenerateFace)?;
            let kmat = SMatrix::<f64, 6, 6>::from_fn(|r, c| k_mat[r][c]);
            let kj = kmat * jac;
            // H += JᵀKJ + UVᵀ + VUᵀ = A Bᵀ with A = [(KJ)ᵀ V U], B = [Jᵀ U V] (N × 12),
            // on the lower triangle, which is then mirrored. B is the sparse factor (the
            // edge-length rows of J and the altitude gradients in U vanish off the face's
            // own vertices), so its zeros skip work.
            let mut a = [[0.0; N]; 12];
            let mut b = [[0.0; N]; 12];
            for r in 0..N {
                for k in 0..6 {
                    a[k][r] = kj[(k, r)];
                    b[k][r] = jac[(k, r)];
                }
                for j in 0..3 {
                    a[6 + j][r] = v[(r, j)];
                    a[9 + j][r] = u[(r, j)];
                    b[6 + j][r] = u[(r, j)];
                    b[9 + j][r] = v[(r, j)];
                }
            }
            add_lower_product(hm, &a, &b);
            // Edge-length terms: ∂²|E_j|² = 2 [[I, −I], [−I, I]] on (a, b).
            for j in 0..3 {
                let (ja, jb) = ((j + 1) % 3, (j + 2) % 3);
                let f = 2.0 * w[j];
                for k in 0..3 {
                    let (ia, ib) = (3 * ja + k, 3 * jb + k);
                    hm[(ia, ia)] += f;
                    hm[(ib, ib)] += f;
                    hm[(ia, ib)] -= f;
                    hm[(ib, ia)] -= f;
                }
            }
        }
        Ok(energy)
    }
}

/// The gradients of a face's three normal angles `αⱼ`
/// ([`crate::geometry::normal_angle()`]).
#[derive(Clone, Copy, Debug)]
pub struct FaceNormalAngles {
    /// `∇αⱼ` over the face's local vertex coordinates `0..9` (rad/mm).
    pub grads: [SVector<f64, 9>; 3],
}

impl Default for FaceNormalAngles {
    fn default() -> Self {
        FaceNormalAngles {
            grads: [SVector::zeros(); 3],
        }
    }
}

/// A face's strains evaluated for the one-ring chart ([`FaceState::lifted_strains`]).
#[derive(Clone, Copy, Debug)]
pub struct LiftedStrains {
    /// The layer law's energy (kPa·mm³), gradient and Hessian in the six strains.
    pub law: StrainDerivatives,
    /// Mid-edge angles `φⱼ` (rad).
    pub phis: [f64; 3],
    /// `∂E/∂θ̂ⱼ` (kPa·mm³/rad): the face's share of its edges' angle gradients.
    pub angle_grad: [f64; 3],
}

/// One edge's mid-edge angle `φⱼ` (rad) with its gradient over an `N`-DOF stencil.
#[derive(Clone, Copy)]
struct EdgeAngle<const N: usize> {
    value: f64,
    grad: SVector<f64, N>,
}

impl<const N: usize> Default for EdgeAngle<N> {
    fn default() -> Self {
        EdgeAngle {
            value: 0.0,
            grad: SVector::zeros(),
        }
    }
}

/// Adds `weight · ∇²αⱼ` (the normal angle of local edge `j`, ordering `[a, b, c]` =
/// vertices `j + 1, j + 2, j`) to the lower triangle of the face-vertex block `0..9` of `h`.
#[inline]
pub fn add_normal_angle_hessian<const N: usize>(
    j: usize,
    hess: &SMatrix<f64, 9, 9>,
    weight: f64,
    h: &mut SMatrix<f64, N, N>,
) {
    let off = [3 * ((j + 1) % 3), 3 * ((j + 2) % 3), 3 * j];
    for (bi, &ri) in off.iter().enumerate() {
        for (bj, &rj) in off.iter().enumerate() {
            if ri < rj {
                continue;
            }
            let mut blk = h.fixed_view_mut::<3, 3>(ri, rj);
            blk += hess.fixed_view::<3, 3>(3 * bi, 3 * bj) * weight;
        }
    }
}

/// `H ← sym(H_lower + A Bᵀ)`: adds `Σ_k a[k] b[k]ᵀ` (columns of the N × 12 factors) to the
/// lower triangle of `h` and mirrors the lower triangle onto the upper. The product is
/// symmetric by construction (`A Bᵀ = JᵀKJ + UVᵀ + VUᵀ`), so half of it is enough (whole
/// columns are accumulated, which vectorizes, and their upper parts discarded), and the
/// result is exactly symmetric; whatever `h`'s upper triangle held is overwritten. Zero
/// entries of `b` are skipped.
#[inline]
fn add_lower_product<const N: usize>(
    h: &mut SMatrix<f64, N, N>,
    a: &[[f64; N]; 12],
    b: &[[f64; N]; 12],
) {
    let hs = h.as_mut_slice();
    for c in 0..N {
        // The whole column (fixed length, so it vectorizes); its upper part is overwritten
        // by the mirror below, and each lower entry sums the same terms in the same order.
        let col = &mut hs[N * c..N * c + N];
        for k in 0..12 {
            let bk = b[k][c];
            if bk == 0.0 {
                continue;
            }
            for (hr, ar) in col.iter_mut().zip(&a[k]) {
                *hr += ar * bk;
            }
        }
    }
    for c in 0..N {
        for r in c + 1..N {
            hs[N * r + c] = hs[N * c + r];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// τ of the shared edge seen from each face of a hinge folded by `fold` (rad), with
    /// director angle `theta`; the hinge's other edges are free boundary edges.
    fn hinge_taus(fold: f64, theta: f64) -> (f64, f64) {
        let s = 0.75f64.sqrt();
        let (a, b) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0));
        let c = Vector3::new(0.5, -s, 0.0);
        // The second face turned about the shared edge: flat at 0, back to back at π.
        let d = Vector3::new(0.5, s * fold.cos(), s * fold.sin());
        let face = |q: [Vector3<f64>; 3], other: Vector3<f64>, sign: f64| FaceState {
            q,
            d: [Some(other), None, None],
            theta: [theta, 0.0, 0.0],
            sign: [sign, 1.0, 1.0],
        };
        // Only edge 0 bends, so B₁ = B₂ = 2τ₀.
        let ta = face([c, a, b], d, 1.0).strains().unwrap()[4] / 2.0;
        let tb = face([d, b, a], c, -1.0).strains().unwrap()[4] / 2.0;
        (ta, tb)
    }

    /// Folding a hinge toward flat (faces back to back) must cost bending whatever the
    /// director does: the least `τ_A² + τ_B²` over θ grows with δ and stays near δ²/2 (h² δ²/2
    /// exactly for the linear profile; asserted to within a factor 2 so that the test is about
    /// the fold, not the profile's O(δ³) terms). The sine profile fails it: at δ = π,
    /// θ = π/2 gives τ = 0 on both faces.
    #[test]
    fn a_flat_fold_is_not_free() {
        let h2 = 0.75;
        let mut last = 0.0;
        for i in 1..=31 {
            let fold = 0.1 * i as f64;
            let least = (0..=2000)
                .map(|k| {
                    let (ta, tb) = hinge_taus(fold, -3.2 + 6.4 * k as f64 / 2000.0);
                    (ta * ta + tb * tb) / h2
                })
                .fold(f64::INFINITY, f64::min);
            let bound = 0.5 * fold * fold;
            assert!(
                least >= 0.5 * bound,
                "fold {fold}: least bending measure {least} < δ²/2 = {bound}"
            );
            assert!(least > last, "bending measure grows with the fold");
            last = least;
        }
    }
}
