//! The one-ring chart of the mid-edge shell: the same energy written in absolute director
//! angles, so that each face's energy depends on its own three vertices and three edges
//! only. The Newton system is solved in this chart; its factor is a sixth of the one in the
//! state's own chart.
//!
//! In the state's chart ([`super::shell`]) the director angle `θₑ` of an edge is measured
//! from the bisector of its two face normals, so a face's bending strains depend on the
//! vertices across its edges too (21-DOF stencils; every vertex couples to its two-ring).
//! Measured instead from a fixed reference vector `uₑ` (the in-plane perpendicular of the
//! edge's reference direction), the director angle is
//!
//! `θ̂ₑ = ψₑ(x) − θₑ`, `ψₑ = Σ_{f ∋ e} wₑ σ_fe α_fe`,
//!
//! with `α_fe` the angle of face `f`'s normal about its traversal of `e`
//! ([`crate::geometry::normal_angle()`]), `σ_fe` the orientation of `θₑ` in `f`, and `wₑ = ½`
//! (interior) or 1 (boundary). Then `φ_fe = α_fe − σ_fe θ̂ₑ` (12-DOF stencils).
//!
//! With `y = (x, θ)` the state and `ŷ = Φ(y) = (x, θ̂)`, `E(y) = Ê(Φ(y))`, so
//! `g = Jᵀ ĝ` and `H = Jᵀ (Ĥ + D) J`, where `J = ∂Φ/∂y = [[I, 0], [∇ψ, −I]]` (an involution:
//! `J⁻¹ = J`) and `D = Σₑ ĝₑ ∇²ψₑ`, a sum of face-local 9×9 blocks, vanishes at an
//! equilibrium. The Newton step `H p = −g` is therefore `M p̂ = −ĝ`, `M = Ĥ + D`, `p = J p̂`:
//! the same step, on a one-ring sparsity pattern, and `M` has the inertia of `H`
//! (Sylvester). Singular only where an edge has turned in-plane by a right angle
//! (`t ∥ uₑ`), reported as a degenerate face.

use nalgebra::{SVector, Vector3};
use rayon::prelude::*;

use super::midedge_face::{FaceNormalAngles, LiftedHess, LiftedStrains};
use super::shell::{FaceEval, Shell, ShellError, BLOCK};

/// The one-ring chart of a shell: per-edge reference vectors and per-face 12-DOF stencils.
#[derive(Clone, Debug)]
pub struct OneRingChart {
    /// Per edge: the unit reference vector `uₑ` (in-plane, ⊥ the edge's reference
    /// direction).
    pub refs: Vec<Vector3<f64>>,
    /// Per face: global DOFs of its vertices (`0..9`) and its edges' angles (`9..12`).
    pub stencils: Vec<[usize; 12]>,
    /// Per face and local edge: `wₑ σ_fe`, the coefficient of `α_fe` in `ψₑ`
    /// (`wₑ` = ½ on an interior edge, 1 on a boundary edge).
    pub coefficients: Vec<[f64; 3]>,
    /// Number of position DOFs (`3 · n_vertices`).
    pub n_position_dofs: usize,
}

/// The one-ring chart's derivatives at one state: what the Newton system and the maps
/// between the charts need.
#[derive(Clone, Debug, Default)]
pub struct OneRingState {
    /// `∂Ê/∂ŷ` over all DOFs (kPa·mm³/mm and kPa·mm³/rad).
    pub grad: Vec<f64>,
    /// Per face: its three normal angles' gradients.
    pub angles: Vec<FaceNormalAngles>,
    /// Per face: its strains and layer-law derivatives (the first pass of
    /// [`OneRingChart::evaluate`]).
    strains: Vec<Option<LiftedStrains>>,
}

impl OneRingChart {
    /// The chart of `shell`.
    pub fn new(shell: &Shell) -> OneRingChart {
        let nv = shell.n_vertices();
        let mut refs = vec![Vector3::zeros(); shell.n_edges];
        let mut weights = vec![0.0; shell.n_edges];
        let mut stencils = Vec::with_capacity(shell.faces.len());
        for (f, face) in shell.faces.iter().enumerate() {
            // The shell's stencil without the vertices across the edges.
            let full = &shell.stencils[f];
            stencils.push(std::array::from_fn(|l| full[if l < 9 { l } else { l + 9 }]));
            for j in 0..3 {
                let e = shell.face_edges[f][j];
                weights[e] += 1.0;
                // From the face that orients the edge's angle positively (every edge has one).
                if shell.face_edge_sign[f][j] > 0.0 {
                    let (pa, pb) = (
                        shell.reference[face[(j + 1) % 3]],
                        shell.reference[face[(j + 2) % 3]],
                    );
                    let t = Vector3::new(pb[0] - pa[0], pb[1] - pa[1], 0.0).normalize();
                    refs[e] = Vector3::new(-t.y, t.x, 0.0);
                }
            }
        }
        // One over the number of faces on the edge.
        for w in weights.iter_mut() {
            *w = 1.0 / *w;
        }
        let coefficients = shell
            .face_edges
            .iter()
            .zip(&shell.face_edge_sign)
            .map(|(edges, signs)| std::array::from_fn(|j| weights[edges[j]] * signs[j]))
            .collect();
        OneRingChart {
            refs,
            stencils,
            coefficients,
            n_position_dofs: 3 * nv,
        }
    }

    /// Energy (kPa·mm³) at state `x` (the shell's own chart) with the one-ring chart's
    /// gradient into `state` and every face's 12×12 block of the Newton matrix
    /// `M = Ĥ + D` handed to `sink(face, &local)` in face order; `grad_abs` receives
    /// `Σ_faces |local gradient|` per DOF. Results do not depend on the thread count.
    ///
    /// Two passes: the strains and the layer law of every face first, whose angle
    /// gradients assemble `ĝ_θ̂`; then each face's derivatives, with the curvature term
    /// `D = Σₑ ĝₑ ∇²ψₑ` added to the weights of its normal angles' Hessians, so `D` costs
    /// no pass, storage or scatter of its own.
    pub fn evaluate(
        &self,
        shell: &Shell,
        x: &[f64],
        state: &mut OneRingState,
        grad_abs: &mut [f64],
        sink: &mut dyn FnMut(usize, &LiftedHess),
    ) -> Result<f64, ShellError> {
        let nf = shell.faces.len();
        state.grad.clear();
        state.grad.resize(shell.n_dofs(), 0.0);
        state.angles.resize(nf, FaceNormalAngles::default());
        state.strains.resize(nf, None);
        grad_abs.iter_mut().for_each(|g| *g = 0.0);
        state
            .strains
            .par_iter_mut()
            .with_min_len(BLOCK)
            .enumerate()
            .for_each(|(f, out)| {
                *out = shell
                    .face_state(x, f)
                    .lifted_strains(&shell.quads[f], true)
                    .ok();
            });
        // ĝ in the angles, in face order; it weighs the curvature term.
        let mut angle_grad = vec![0.0; shell.n_edges];
        for (f, st) in state.strains.iter().enumerate() {
            let st = st.as_ref().ok_or(ShellError::Degenerate { face: f })?;
            for j in 0..3 {
                angle_grad[shell.face_edges[f][j]] += st.angle_grad[j];
            }
        }
        let mut block: Vec<FaceEval<12>> =
            (0..BLOCK.min(nf)).map(|_| FaceEval::default()).collect();
        let mut energy = 0.0;
        let mut start = 0;
        while start < nf {
            let end = (start + BLOCK).min(nf);
            block[..end - start]
                .par_iter_mut()
                .zip(state.angles[start..end].par_iter_mut())
                .enumerate()
                .for_each(|(i, (out, angles))| {
                    let f = start + i;
                    let edges = shell.face_edges[f];
                    let refs = edges.map(|e| self.refs[e]);
                    let extra =
                        std::array::from_fn(|j| self.coefficients[f][j] * angle_grad[edges[j]]);
                    let strains = state.strains[f].as_ref().expect("checked above");
                    out.energy = shell.face_state(x, f).lifted_derivatives(
                        strains,
                        &refs,
                        &extra,
                        &mut out.grad,
                        Some(&mut out.hess),
                        angles,
                    );
                });
            for (i, out) in block[..end - start].iter().enumerate() {
                let f = start + i;
                energy += out.energy.map_err(|_| ShellError::Degenerate { face: f })?;
                let st = &self.stencils[f];
                for r in 0..12 {
                    state.grad[st[r]] += out.grad[r];
                    grad_abs[st[r]] += out.grad[r].abs();
                }
                sink(f, &out.hess);
            }
            start = end;
        }
        // The load acts on positions only, the same DOFs in both charts.
        shell.add_load_gradient(&mut state.grad, Some(grad_abs));
        Ok(energy + shell.load_potential(x))
    }

    /// `out = J p` (= `J⁻¹ p`) for full-length DOF vectors: positions copied, angles
    /// `∇ψₑ·p_x − p_θₑ`. Maps a step between the charts either way.
    pub fn apply_j(&self, state: &OneRingState, p: &[f64], out: &mut [f64]) {
        let nv3 = self.n_position_dofs;
        out[..nv3].copy_from_slice(&p[..nv3]);
        for (o, pi) in out[nv3..].iter_mut().zip(&p[nv3..]) {
            *o = -pi;
        }
        for (f, st) in self.stencils.iter().enumerate() {
            let pf = SVector::<f64, 9>::from_fn(|r, _| p[st[r]]);
            for j in 0..3 {
                out[st[9 + j]] += self.coefficients[f][j] * state.angles[f].grads[j].dot(&pf);
            }
        }
    }

    /// `out = Jᵀ y` for full-length DOF vectors: positions `y_x + Σₑ y_θₑ ∇ψₑ`, angles
    /// `−y_θ`. With `abs`, the same with `|J|` and `|y|` (a magnitude bound).
    pub fn apply_jt(&self, state: &OneRingState, y: &[f64], out: &mut [f64], abs: bool) {
        let nv3 = self.n_position_dofs;
        let m = |v: f64| if abs { v.abs() } else { v };
        for (o, &yi) in out[..nv3].iter_mut().zip(&y[..nv3]) {
            *o = m(yi);
        }
        for (o, &yi) in out[nv3..].iter_mut().zip(&y[nv3..]) {
            *o = if abs { yi.abs() } else { -yi };
        }
        for (f, st) in self.stencils.iter().enumerate() {
            for j in 0..3 {
                let c = self.coefficients[f][j] * y[st[9 + j]];
                let g = &state.angles[f].grads[j];
                for r in 0..9 {
                    out[st[r]] += m(c * g[r]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::shell::NO_DOF;
    use crate::geometry::test_util::Rng;

    /// A curved, twisted state with non-zero director angles of the small cut test scene.
    fn curved_state(shell: &Shell, rng: &mut Rng) -> Vec<f64> {
        let mut x = shell.flat_state();
        for v in 0..shell.n_vertices() {
            let (px, py) = (x[3 * v], x[3 * v + 1]);
            x[3 * v + 2] = 0.04 * (px * px - 0.5 * py * py) + 0.02 * (px * py).sin();
            for k in 0..3 {
                x[3 * v + k] += rng.uniform(-0.02, 0.02);
            }
        }
        for t in x[3 * shell.n_vertices()..].iter_mut() {
            *t = rng.uniform(-0.2, 0.2);
        }
        x
    }

    /// Dense `H` of the shell's own chart, from its per-face 21×21 Hessians.
    fn dense_hessian(shell: &Shell, x: &[f64]) -> (Vec<f64>, nalgebra::DMatrix<f64>) {
        let n = shell.n_dofs();
        let mut h = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut g = vec![0.0; n];
        let mut sink = |f: usize, local: &crate::energy::midedge_face::LocalHess| {
            let st = &shell.stencils[f];
            for r in 0..21 {
                for c in 0..21 {
                    if st[r] != NO_DOF && st[c] != NO_DOF {
                        h[(st[r], st[c])] += local[(r, c)];
                    }
                }
            }
        };
        shell.evaluate(x, &mut g, Some(&mut sink)).unwrap();
        (g, h)
    }

    /// The identities the Newton system rests on, on random curved states of a cut disc
    /// (boundary edges, gap sides, both layer laws' faces): the same energy, `g = Jᵀ ĝ`,
    /// `H = Jᵀ (Ĥ + D) J`, and `J J = I`.
    #[test]
    fn one_ring_chart_reproduces_the_gradient_and_hessian() {
        let (_, shell) = crate::solve::sparse_pattern::tests::small_cut_scene();
        let chart = OneRingChart::new(&shell);
        let n = shell.n_dofs();
        let mut rng = Rng::new(5);
        for _ in 0..3 {
            let x = curved_state(&shell, &mut rng);
            let (g, h) = dense_hessian(&shell, &x);
            let mut state = OneRingState::default();
            let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
            let mut abs = vec![0.0; n];
            let mut sink = |f: usize, local: &LiftedHess| {
                let st = &chart.stencils[f];
                for r in 0..12 {
                    for c in 0..12 {
                        m[(st[r], st[c])] += local[(r, c)];
                    }
                }
            };
            let e = chart
                .evaluate(&shell, &x, &mut state, &mut abs, &mut sink)
                .unwrap();
            assert_eq!(e, shell.energy(&x).unwrap(), "same energy, same bits");
            let mut gt = vec![0.0; n];
            chart.apply_jt(&state, &state.grad, &mut gt, false);
            let gscale = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let gerr = g
                .iter()
                .zip(&gt)
                .fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
            assert!(gerr <= 1e-12 * gscale, "g vs Jᵀĝ: {gerr:e} of {gscale:e}");
            // H v against Jᵀ M J v for a few random v, and J J v = v.
            let hscale = h.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for _ in 0..4 {
                let v: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
                let hv = &h * nalgebra::DVector::from_column_slice(&v);
                let mut jv = vec![0.0; n];
                chart.apply_j(&state, &v, &mut jv);
                let mut jjv = vec![0.0; n];
                chart.apply_j(&state, &jv, &mut jjv);
                let back = v
                    .iter()
                    .zip(&jjv)
                    .fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
                assert!(back <= 1e-13, "J J v − v: {back:e}");
                let mjv: Vec<f64> = (&m * nalgebra::DVector::from_column_slice(&jv))
                    .iter()
                    .copied()
                    .collect();
                let mut out = vec![0.0; n];
                chart.apply_jt(&state, &mjv, &mut out, false);
                let vnorm = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                let err = hv
                    .iter()
                    .zip(&out)
                    .fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
                assert!(
                    err <= 1e-10 * hscale * vnorm,
                    "H v vs JᵀMJ v: {err:e} (scale {hscale:e})"
                );
            }
            // One-ring coupling: no two vertices without a common face are coupled in M.
            let nv = shell.n_vertices();
            let mut share = std::collections::HashSet::new();
            for face in &shell.faces {
                for &a in face {
                    for &b in face {
                        share.insert((a, b));
                    }
                }
            }
            for a in 0..nv {
                for b in 0..nv {
                    if !share.contains(&(a, b)) {
                        for (k, l) in (0..3).flat_map(|k| (0..3).map(move |l| (k, l))) {
                            assert_eq!(m[(3 * a + k, 3 * b + l)], 0.0);
                        }
                    }
                }
            }
        }
    }
}
