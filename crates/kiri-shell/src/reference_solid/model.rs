//! The axisymmetric solid's energy on a meridian mesh: each layer's Mooney–Rivlin density
//! of its elastic deformation gradient, integrated over the section with the ring weight
//! `2πR` by 3×3 Gauss quadrature per Q2 element, with its exact gradient and Hessian.
//!
//! **Material coordinates.** A point of the section is labelled `X = (R, Z)` with `R` its
//! radius in the bonded disc and `Z` its height at the layers' *natural* thicknesses: the
//! bottom layer spans `Z ∈ [−h_b, 0]`, the top `Z ∈ [0, h_t]`. The unknowns are the current
//! positions `(r, z)` of the nodes, so `F = ∂(r, z)/∂(R, Z)` in the meridian and `r/R` in
//! the hoop direction.
//!
//! **Prestretch.** The bottom layer was stretched equibiaxially by λ in its plane before
//! bonding: its natural state maps to the labels by `P = diag(λ, 1, λ)` (radial,
//! thickness, hoop), so its elastic deformation gradient is `F P` and its energy
//! `∫ W(F P) dV_X / det P`, `det P = λ²`. This is the same discrete model as meshing the
//! bonded, flat reference (the bottom layer at `h_b/λ²`, isochoric prestretch
//! `diag(λ, 1/λ², λ)`); the labels only keep the mesh fixed while λ changes. The released
//! state does not depend on the prestretch's thickness component at all: it only
//! relabels the bottom layer's material through its thickness. The top layer has `P = I`.

use super::material::{MooneyRivlin, F_COMPONENTS};
use super::mesh::{q2_shape, Layer, MeridianMesh, GAUSS3};
use crate::reduced::band::Band;

/// One Gauss point of an element: shape-function derivatives in the labels and the
/// quadrature weight.
#[derive(Clone, Debug)]
struct GaussPoint {
    /// `∂N_a/∂R` (1/mm).
    dn_dr: [f64; 9],
    /// `∂N_a/∂Z` (1/mm).
    dn_dz: [f64; 9],
    /// `N_a / R` (1/mm): the hoop stretch is `Σ r_a N_a / R`.
    n_over_r: [f64; 9],
    /// `2πR · det J · w` (mm³ per radian turned into the full ring).
    weight: f64,
}

/// The two layers' laws and the bottom layer's prestretch.
#[derive(Clone, Copy, Debug)]
pub struct Laminate {
    /// Bottom (prestretched) layer law.
    pub bottom: MooneyRivlin,
    /// Top (unstretched) layer law.
    pub top: MooneyRivlin,
    /// Equibiaxial in-plane prestretch λ of the bottom layer (≥ 1 in practice, > 0).
    pub lambda: f64,
}

impl Laminate {
    /// `(law, radial and hoop scale of P, 1/det P)` of a layer.
    fn layer(&self, l: Layer) -> (MooneyRivlin, f64, f64) {
        match l {
            Layer::Bottom => (self.bottom, self.lambda, 1.0 / (self.lambda * self.lambda)),
            Layer::Top => (self.top, 1.0, 1.0),
        }
    }
}

/// The assembled energy of one mesh: the mesh, its Gauss points and the DOF layout.
///
/// DOFs: two per node, `(r, z)` (mm), node by node in the mesh's order.
#[derive(Clone, Debug)]
pub struct SolidModel {
    /// The meridian mesh (labels in mm).
    pub mesh: MeridianMesh,
    /// Per element its 9 Gauss points.
    gauss: Vec<[GaussPoint; 9]>,
    /// The fixed DOFs: `r = 0` on the axis and `z` of the axis node on the interface.
    pub fixed: Vec<usize>,
}

/// Energy (kPa·mm³), gradient (all DOFs) and, if asked, the banded Hessian.
pub type Derivatives = (f64, Vec<f64>, Option<Band>);

impl SolidModel {
    /// The model on `mesh`.
    pub fn new(mesh: MeridianMesh) -> SolidModel {
        let gauss = mesh
            .elements
            .iter()
            .map(|e| {
                let mut k = 0;
                std::array::from_fn(|_| {
                    let (xi, wx) = GAUSS3[k % 3];
                    let (eta, wy) = GAUSS3[k / 3];
                    k += 1;
                    gauss_point(&mesh, e, xi, eta, wx * wy)
                })
            })
            .collect();
        let mut fixed: Vec<usize> = mesh.axis_nodes().map(|n| 2 * n).collect();
        fixed.push(2 * mesh.interface_node(0) + 1);
        fixed.sort_unstable();
        SolidModel { mesh, gauss, fixed }
    }

    /// Number of DOFs (fixed included).
    pub fn dofs(&self) -> usize {
        2 * self.mesh.nodes.len()
    }

    /// The flat, bonded state at prestretch λ: `r = R`, the top layer at its labels, the
    /// bottom layer at `Z/λ²` (the thickness an incompressible layer has once stretched).
    pub fn flat(&self, lambda: f64) -> Vec<f64> {
        self.mesh
            .nodes
            .iter()
            .flat_map(|&[r, z]| [r, if z < 0.0 { z / (lambda * lambda) } else { z }])
            .collect()
    }

    /// The deformation gradient `(F_rR, F_rZ, F_zR, F_zZ, F_θΘ)` of the layer's elastic
    /// part at a Gauss point from the element's positions `q` (`r_a, z_a` interleaved).
    fn gradient_at(gp: &GaussPoint, q: &[f64; 18], s: f64) -> [f64; F_COMPONENTS] {
        let mut f = [0.0; F_COMPONENTS];
        for a in 0..9 {
            let (r, z) = (q[2 * a], q[2 * a + 1]);
            f[0] += r * gp.dn_dr[a];
            f[1] += r * gp.dn_dz[a];
            f[2] += z * gp.dn_dr[a];
            f[3] += z * gp.dn_dz[a];
            f[4] += r * gp.n_over_r[a];
        }
        [s * f[0], f[1], s * f[2], f[3], s * f[4]]
    }

    fn element_dofs(&self, e: usize, x: &[f64]) -> [f64; 18] {
        let nodes = &self.mesh.elements[e];
        std::array::from_fn(|k| x[2 * nodes[k / 2] + k % 2])
    }

    /// Energy (kPa·mm³) of the state `x` (all DOFs); `None` if some Gauss point is
    /// inverted (`J ≤ 0`) or the energy is not finite.
    pub fn energy(&self, lam: &Laminate, x: &[f64]) -> Option<f64> {
        let mut e = 0.0;
        for (el, gps) in self.gauss.iter().enumerate() {
            let (law, s, vol) = lam.layer(self.mesh.layer[el]);
            let q = self.element_dofs(el, x);
            for gp in gps {
                e += gp.weight * vol * law.density(&Self::gradient_at(gp, &q, s))?;
            }
        }
        e.is_finite().then_some(e)
    }

    /// Energy, gradient (all DOFs; the fixed ones included, not zeroed) and, if
    /// `want_hess`, the exact Hessian (banded, all DOFs): per Gauss point `Bᵀ ∂W/∂F` and
    /// `Bᵀ ∂²W/∂F² B`, exact because `F` is linear in the positions. `None` as
    /// [`Self::energy`].
    pub fn derivatives(&self, lam: &Laminate, x: &[f64], want_hess: bool) -> Option<Derivatives> {
        let n = self.dofs();
        let mut e = 0.0;
        let mut g = vec![0.0; n];
        let mut h = want_hess.then(|| Band::zeros(n, self.mesh.half_bandwidth()));
        for (el, gps) in self.gauss.iter().enumerate() {
            let (law, s, vol) = lam.layer(self.mesh.layer[el]);
            let q = self.element_dofs(el, x);
            let mut ge = [0.0; 18];
            let mut he = [[0.0; 18]; 18];
            for gp in gps {
                let d = law.density_derivatives(&Self::gradient_at(gp, &q, s))?;
                let w = gp.weight * vol;
                e += w * d.v;
                // B: column k of ∂F/∂q, five rows.
                let b: [[f64; F_COMPONENTS]; 18] = std::array::from_fn(|k| {
                    let a = k / 2;
                    if k % 2 == 0 {
                        [s * gp.dn_dr[a], gp.dn_dz[a], 0.0, 0.0, s * gp.n_over_r[a]]
                    } else {
                        [0.0, 0.0, s * gp.dn_dr[a], gp.dn_dz[a], 0.0]
                    }
                });
                for k in 0..18 {
                    ge[k] += w * (0..F_COMPONENTS).map(|i| d.g[i] * b[k][i]).sum::<f64>();
                }
                if h.is_some() {
                    for k in 0..18 {
                        let kb: [f64; F_COMPONENTS] = std::array::from_fn(|i| {
                            (0..F_COMPONENTS).map(|j| d.h[i][j] * b[k][j]).sum()
                        });
                        for m in 0..=k {
                            he[k][m] += w * (0..F_COMPONENTS).map(|i| b[m][i] * kb[i]).sum::<f64>();
                        }
                    }
                }
            }
            let nodes = &self.mesh.elements[el];
            let global = |k: usize| 2 * nodes[k / 2] + k % 2;
            for k in 0..18 {
                g[global(k)] += ge[k];
            }
            if let Some(h) = h.as_mut() {
                for k in 0..18 {
                    for m in 0..=k {
                        h.add(global(k), global(m), he[k][m]);
                    }
                }
            }
        }
        (e.is_finite() && g.iter().all(|v| v.is_finite())).then_some((e, g, h))
    }
}

/// The Gauss point at `(ξ, η)` of element `e` with tensor weight `w`.
fn gauss_point(mesh: &MeridianMesh, e: &[usize; 9], xi: f64, eta: f64, w: f64) -> GaussPoint {
    let (n, dxi, deta) = q2_shape(xi, eta);
    let mut jac = [[0.0; 2]; 2];
    let mut r = 0.0;
    for a in 0..9 {
        let p = mesh.nodes[e[a]];
        r += n[a] * p[0];
        for c in 0..2 {
            jac[c][0] += p[c] * dxi[a];
            jac[c][1] += p[c] * deta[a];
        }
    }
    // jac = ∂(R, Z)/∂(ξ, η); its inverse maps ∂/∂(ξ, η) to ∂/∂(R, Z).
    let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
    let inv = [
        [jac[1][1] / det, -jac[0][1] / det],
        [-jac[1][0] / det, jac[0][0] / det],
    ];
    GaussPoint {
        dn_dr: std::array::from_fn(|a| dxi[a] * inv[0][0] + deta[a] * inv[1][0]),
        dn_dz: std::array::from_fn(|a| dxi[a] * inv[0][1] + deta[a] * inv[1][1]),
        n_over_r: std::array::from_fn(|a| n[a] / r),
        weight: 2.0 * std::f64::consts::PI * r * det * w,
    }
}

#[cfg(test)]
mod tests {
    use super::super::material::paper_vhb_mooney_rivlin;
    use super::*;

    fn model() -> (SolidModel, Laminate) {
        let (bottom, top) = paper_vhb_mooney_rivlin();
        let m = SolidModel::new(MeridianMesh::new(20.0, 1.0, 1.1, 3, 1));
        (
            m,
            Laminate {
                bottom,
                top,
                lambda: 1.2,
            },
        )
    }

    /// A curved, stretched, sheared state (a cap of radius 30 mm with perturbations).
    fn curved(m: &SolidModel) -> Vec<f64> {
        m.mesh
            .nodes
            .iter()
            .enumerate()
            .flat_map(|(i, &[rr, zz])| {
                let t = rr / 30.0;
                let wob = 0.01 * ((i * 7 % 11) as f64 - 5.0);
                let rad = 30.0 - zz * (0.9 + 0.02 * wob);
                [
                    rad * t.sin() * (0.95 + 0.1 * wob * t),
                    30.0 - rad * t.cos() + 0.05 * wob,
                ]
            })
            .collect()
    }

    /// Gradient and Hessian against central differences of the energy and the gradient
    /// (Mooney–Rivlin and its neo-Hookean equivalent; every DOF and every pair).
    #[test]
    fn derivatives_match_central_differences() {
        let (m, lam0) = model();
        for lam in [
            lam0,
            Laminate {
                bottom: lam0.bottom.neo_hookean_equivalent(),
                top: lam0.top.neo_hookean_equivalent(),
                ..lam0
            },
        ] {
            let x = curved(&m);
            let (_, g, h) = m.derivatives(&lam, &x, true).unwrap();
            let h = h.unwrap();
            let step = 1e-6;
            let (mut worst_g, mut worst_h) = (0.0_f64, 0.0_f64);
            let gscale = g.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            for i in 0..m.dofs() {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[i] += step;
                xm[i] -= step;
                let fd =
                    (m.energy(&lam, &xp).unwrap() - m.energy(&lam, &xm).unwrap()) / (2.0 * step);
                worst_g = worst_g.max((fd - g[i]).abs() / gscale);
                let gp = m.derivatives(&lam, &xp, false).unwrap().1;
                let gm = m.derivatives(&lam, &xm, false).unwrap().1;
                for j in 0..m.dofs() {
                    let fd = (gp[j] - gm[j]) / (2.0 * step);
                    let scale = h.get(i, i).abs().max(h.get(j, j).abs());
                    worst_h = worst_h.max((fd - h.get(i, j)).abs() / scale);
                }
            }
            println!(
                "largest relative FD differences: gradient {worst_g:.2e}, Hessian {worst_h:.2e}"
            );
            assert!(worst_g < 1e-6, "gradient {worst_g}");
            assert!(worst_h < 1e-6, "Hessian {worst_h}");
        }
    }

    /// The flat state at λ = 1 is stress-free; a rigid vertical translation of any state
    /// changes neither energy nor gradient.
    #[test]
    fn stress_free_and_translation_invariant() {
        let (m, mut lam) = model();
        // Scales: the flat state's energy and largest force at λ = 1.2.
        let (e_scale, g_scale) = {
            let (e, g, _) = m.derivatives(&lam, &m.flat(1.2), false).unwrap();
            (e, g.iter().fold(0.0_f64, |a, v| a.max(v.abs())))
        };
        lam.lambda = 1.0;
        let (e, g, _) = m.derivatives(&lam, &m.flat(1.0), false).unwrap();
        let g_max = g.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        assert!(e.abs() < 1e-13 * e_scale, "{e} against {e_scale}");
        assert!(g_max < 1e-12 * g_scale, "{g_max} against {g_scale}");
        lam.lambda = 1.2;
        let x = curved(&m);
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, v)| if i % 2 == 1 { v + 3.7 } else { *v })
            .collect();
        let (ex, ey) = (m.energy(&lam, &x).unwrap(), m.energy(&lam, &y).unwrap());
        assert!((ex - ey).abs() < 1e-12 * ex.abs(), "{ex} vs {ey}");
    }
}
