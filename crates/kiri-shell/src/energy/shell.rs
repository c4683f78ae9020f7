//! The discrete shell over a whole mesh: DOF layout, per-face stencils and rest data,
//! and the total energy with its gradient and the per-face Hessian blocks.
//!
//! DOF vector `x` (length `3·n_vertices + n_edges`): vertex positions first
//! (`x[3v..3v+3]`, mm), then one director angle per edge (`x[3·n_vertices + e]`, rad).

use kiri_mesh::{Topology, TriMesh};
use nalgebra::{SMatrix, SVector, Vector3};
use rayon::prelude::*;

use super::face_law::FaceLaw;
use super::midedge_face::{DegenerateFace, FaceState, LocalHess};

/// Receives every face's local Hessian, in face order: `(face, local)`.
pub type HessSink<'a> = &'a mut dyn FnMut(usize, &LocalHess);

/// Marker for a stencil slot with no DOF (boundary: no vertex across the edge).
pub const NO_DOF: usize = usize::MAX;

/// Faces processed per parallel block; the scatter into global arrays is sequential in
/// face order, so results do not depend on the thread count.
pub(crate) const BLOCK: usize = 256;

/// A discrete shell: topology, rest state per face, and DOF bookkeeping.
#[derive(Clone, Debug)]
pub struct Shell {
    /// Reference (flat) vertex positions (mm).
    pub reference: Vec<[f64; 2]>,
    /// Triangles (counter-clockwise in the reference).
    pub faces: Vec<[usize; 3]>,
    /// Number of edges (one director angle each).
    pub n_edges: usize,
    /// Per face: the 21 global DOF indices of its stencil (`NO_DOF` where absent).
    pub stencils: Vec<[usize; 21]>,
    /// Per face: vertex across each local edge.
    pub opposite: Vec<[Option<usize>; 3]>,
    /// Per face: edge index of each local edge.
    pub face_edges: Vec<[usize; 3]>,
    /// Per face: orientation (±1) of each local edge's director angle.
    pub face_edge_sign: Vec<[f64; 3]>,
    /// Per face: the energy as a function of its strain measures.
    pub quads: Vec<FaceLaw>,
    /// Per face: laminate thickness (mm), the extent of the material through the reference
    /// surface at this shell's load (what the contact offset subtracts); zeros unless the
    /// scene sets it ([`crate::scene::Scene::shell_at`] does).
    pub thickness: Vec<f64>,
    /// Dead load: the external force on each position DOF (mN = kPa·mm², length
    /// `3·n_vertices`), or empty for none. Its potential `−f·x` is part of the energy, so
    /// every solver sees it; it adds nothing to the Hessian.
    pub load: Vec<f64>,
}

/// Error from evaluating the shell energy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ShellError {
    /// A face degenerated (zero area or zero-length edge) or produced a non-finite value.
    #[error("face {face} is degenerate or non-finite in the current state")]
    Degenerate {
        /// Index of the face.
        face: usize,
    },
}

impl Shell {
    /// Builds a shell on `mesh` with one material law per face (see [`FaceLaw`]).
    pub fn new(mesh: &TriMesh, topo: &Topology, quads: Vec<FaceLaw>) -> Shell {
        let nv = mesh.vertices.len();
        let mut stencils = Vec::with_capacity(mesh.faces.len());
        for (f, face) in mesh.faces.iter().enumerate() {
            let mut st = [NO_DOF; 21];
            for j in 0..3 {
                for k in 0..3 {
                    st[3 * j + k] = 3 * face[j] + k;
                    if let Some(d) = topo.face_opposite[f][j] {
                        st[9 + 3 * j + k] = 3 * d + k;
                    }
                }
                st[18 + j] = 3 * nv + topo.face_edges[f][j];
            }
            stencils.push(st);
        }
        Shell {
            reference: mesh.vertices.clone(),
            faces: mesh.faces.clone(),
            n_edges: topo.edges.len(),
            stencils,
            opposite: topo.face_opposite.clone(),
            face_edges: topo.face_edges.clone(),
            face_edge_sign: topo.face_edge_sign.clone(),
            thickness: vec![0.0; quads.len()],
            load: Vec::new(),
            quads,
        }
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.reference.len()
    }

    /// Total number of DOFs (`3·n_vertices + n_edges`).
    pub fn n_dofs(&self) -> usize {
        3 * self.n_vertices() + self.n_edges
    }

    /// The flat reference state: vertices at their reference positions, z = 0, θ = 0.
    pub fn flat_state(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.n_dofs()];
        for (v, p) in self.reference.iter().enumerate() {
            x[3 * v] = p[0];
            x[3 * v + 1] = p[1];
        }
        x
    }

    /// Vertex `v`'s position in state `x` (mm).
    #[inline]
    pub fn position(&self, x: &[f64], v: usize) -> Vector3<f64> {
        Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2])
    }

    /// The stencil geometry of face `f` in state `x`.
    #[inline]
    pub fn face_state(&self, x: &[f64], f: usize) -> FaceState {
        let face = &self.faces[f];
        let nv3 = 3 * self.n_vertices();
        FaceState {
            q: [
                self.position(x, face[0]),
                self.position(x, face[1]),
                self.position(x, face[2]),
            ],
            d: [0, 1, 2].map(|j| self.opposite[f][j].map(|v| self.position(x, v))),
            theta: [0, 1, 2].map(|j| x[nv3 + self.face_edges[f][j]]),
            sign: self.face_edge_sign[f],
        }
    }

    /// Largest |bending angle| over interior edges (rad): how sharply the shell creases
    /// (π would be a face folded flat onto its neighbour).
    pub fn max_bending_angle(&self, x: &[f64]) -> f64 {
        let mut m: f64 = 0.0;
        for (f, face) in self.faces.iter().enumerate() {
            for j in 0..3 {
                if let Some(d) = self.opposite[f][j] {
                    let (a, b, c) = (face[(j + 1) % 3], face[(j + 2) % 3], face[j]);
                    if let Some(delta) = crate::geometry::dihedral_angle(
                        &self.position(x, a),
                        &self.position(x, b),
                        &self.position(x, c),
                        &self.position(x, d),
                    ) {
                        m = m.max(delta.abs());
                    }
                }
            }
        }
        m
    }

    /// Total elastic energy (kPa·mm³ = µJ).
    pub fn energy(&self, x: &[f64]) -> Result<f64, ShellError> {
        let per_face: Vec<Result<f64, DegenerateFace>> = (0..self.faces.len())
            .into_par_iter()
            .with_min_len(BLOCK)
            .map(|f| self.face_state(x, f).energy(&self.quads[f]))
            .collect();
        let mut e = 0.0;
        for (f, r) in per_face.into_iter().enumerate() {
            e += r.map_err(|_| ShellError::Degenerate { face: f })?;
        }
        Ok(e + self.load_potential(x))
    }

    /// The dead load's potential `−f·x` (kPa·mm³; 0 without a load).
    pub fn load_potential(&self, x: &[f64]) -> f64 {
        -self.load.iter().zip(x).map(|(f, xi)| f * xi).sum::<f64>()
    }

    /// Adds the dead load's gradient `−f` to `grad` and `|f|` to `grad_abs` when given.
    pub(crate) fn add_load_gradient(&self, grad: &mut [f64], grad_abs: Option<&mut [f64]>) {
        for (g, f) in grad.iter_mut().zip(&self.load) {
            *g -= f;
        }
        if let Some(ga) = grad_abs {
            for (g, f) in ga.iter_mut().zip(&self.load) {
                *g += f.abs();
            }
        }
    }

    /// Energy and gradient (length `n_dofs`), and, if `hess_sink` is given, every face's local
    /// Hessian handed to it in face order (`hess_sink(face, &local)`).
    pub fn evaluate(
        &self,
        x: &[f64],
        grad: &mut [f64],
        hess_sink: Option<HessSink<'_>>,
    ) -> Result<f64, ShellError> {
        self.evaluate_with_magnitude(x, grad, None, hess_sink)
    }

    /// As [`Shell::evaluate`], also accumulating `Σ_faces |local gradient|` per DOF into
    /// `grad_abs` when given: the scale of the round-off in the summed gradient.
    pub fn evaluate_with_magnitude(
        &self,
        x: &[f64],
        grad: &mut [f64],
        mut grad_abs: Option<&mut [f64]>,
        mut hess_sink: Option<HessSink<'_>>,
    ) -> Result<f64, ShellError> {
        grad.iter_mut().for_each(|g| *g = 0.0);
        if let Some(ga) = grad_abs.as_mut() {
            ga.iter_mut().for_each(|g| *g = 0.0);
        }
        let want_hess = hess_sink.is_some();
        let nf = self.faces.len();
        let mut energy = 0.0;
        let mut block: Vec<FaceEval<21>> =
            (0..BLOCK.min(nf)).map(|_| FaceEval::default()).collect();
        let mut start = 0;
        while start < nf {
            let end = (start + BLOCK).min(nf);
            block[..end - start]
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, out)| {
                    let f = start + i;
                    let st = self.face_state(x, f);
                    out.energy = st.derivatives(
                        &self.quads[f],
                        &mut out.grad,
                        if want_hess { Some(&mut out.hess) } else { None },
                    );
                });
            for (i, out) in block[..end - start].iter().enumerate() {
                let f = start + i;
                energy += out.energy.map_err(|_| ShellError::Degenerate { face: f })?;
                let st = &self.stencils[f];
                for r in 0..21 {
                    if st[r] != NO_DOF {
                        grad[st[r]] += out.grad[r];
                    }
                }
                if let Some(ga) = grad_abs.as_mut() {
                    for r in 0..21 {
                        if st[r] != NO_DOF {
                            ga[st[r]] += out.grad[r].abs();
                        }
                    }
                }
                if let Some(sink) = hess_sink.as_mut() {
                    sink(f, &out.hess);
                }
            }
            start = end;
        }
        self.add_load_gradient(grad, grad_abs);
        Ok(energy + self.load_potential(x))
    }

    /// Energy with its gradient in the director angles only (`grad` has length `n_dofs`;
    /// position entries are set to zero) and every face's 3×3 director Hessian handed to
    /// `hess_sink(face, &local)` in face order; `grad_abs` as in
    /// [`Shell::evaluate_with_magnitude`]. For relaxing the angles with the positions held.
    pub fn evaluate_directors(
        &self,
        x: &[f64],
        grad: &mut [f64],
        grad_abs: &mut [f64],
        hess_sink: &mut dyn FnMut(usize, &[[f64; 3]; 3]),
    ) -> Result<f64, ShellError> {
        grad.iter_mut().for_each(|g| *g = 0.0);
        grad_abs.iter_mut().for_each(|g| *g = 0.0);
        let per_face: Vec<_> = (0..self.faces.len())
            .into_par_iter()
            .with_min_len(BLOCK)
            .map(|f| self.face_state(x, f).director_derivatives(&self.quads[f]))
            .collect();
        let nv3 = 3 * self.n_vertices();
        let mut energy = 0.0;
        for (f, r) in per_face.into_iter().enumerate() {
            let (e, g, h) = r.map_err(|_| ShellError::Degenerate { face: f })?;
            energy += e;
            for j in 0..3 {
                let dof = nv3 + self.face_edges[f][j];
                grad[dof] += g[j];
                grad_abs[dof] += g[j].abs();
            }
            hess_sink(f, &h);
        }
        // Positions are held: the load's potential is a constant, kept for equal energies.
        Ok(energy + self.load_potential(x))
    }
}

/// Reusable buffer for one face's evaluation over an `N`-DOF stencil (21 in the shell's
/// own chart, 12 in the one-ring chart).
pub(crate) struct FaceEval<const N: usize> {
    /// Face energy (kPa·mm³), or the face's degeneracy.
    pub energy: Result<f64, DegenerateFace>,
    /// Local gradient.
    pub grad: SVector<f64, N>,
    /// Local Hessian (boxed: 21×21 is 3.5 kB).
    pub hess: Box<SMatrix<f64, N, N>>,
}

impl<const N: usize> Default for FaceEval<N> {
    fn default() -> Self {
        FaceEval {
            energy: Ok(0.0),
            grad: SVector::zeros(),
            hess: Box::new(SMatrix::zeros()),
        }
    }
}

#[cfg(test)]
mod tests {
    /// A dead load adds exactly `−f·x` to the energy and `−f` to the gradient, in the
    /// shell's chart and in the one-ring chart, and nothing to the Hessian.
    #[test]
    fn dead_load_adds_its_potential_and_nothing_to_the_hessian() {
        let (_, mut shell) = crate::solve::sparse_pattern::tests::small_cut_scene();
        let mut x = shell.flat_state();
        for v in 0..shell.n_vertices() {
            x[3 * v + 2] = 0.02 * (x[3 * v] * x[3 * v] + x[3 * v + 1]);
        }
        let n = shell.n_dofs();
        let (mut g0, mut g1) = (vec![0.0; n], vec![0.0; n]);
        let mut h0 = Vec::new();
        let e0 = shell
            .evaluate(
                &x,
                &mut g0,
                Some(&mut |_, h: &super::LocalHess| h0.push(*h)),
            )
            .unwrap();
        let load: Vec<f64> = (0..3 * shell.n_vertices())
            .map(|i| ((i * 37 % 11) as f64 - 5.0) * 1e-3)
            .collect();
        shell.load = load.clone();
        let mut h1 = Vec::new();
        let e1 = shell
            .evaluate(
                &x,
                &mut g1,
                Some(&mut |_, h: &super::LocalHess| h1.push(*h)),
            )
            .unwrap();
        let work: f64 = load.iter().zip(&x).map(|(f, xi)| f * xi).sum();
        assert!((e1 - (e0 - work)).abs() <= 1e-12 * (e0.abs() + work.abs()));
        assert_eq!(shell.energy(&x).unwrap(), e1);
        for i in 0..n {
            let f = load.get(i).copied().unwrap_or(0.0);
            assert!((g1[i] - (g0[i] - f)).abs() <= 1e-12 * (1.0 + g0[i].abs()));
        }
        assert_eq!(h0, h1);
        let chart = crate::energy::lifted::OneRingChart::new(&shell);
        let mut state = crate::energy::lifted::OneRingState::default();
        let mut abs = vec![0.0; n];
        let e2 = chart
            .evaluate(&shell, &x, &mut state, &mut abs, &mut |_, _| {})
            .unwrap();
        assert!((e2 - e1).abs() <= 1e-12 * e1.abs().max(work.abs()));
    }

    /// Time per face of the gradient + Hessian evaluation (one thread), on the small cut
    /// scene bent into a bowl: `cargo test --release -p kiri-shell bench_face_derivatives --
    /// --ignored --nocapture`.
    #[test]
    #[ignore = "micro-benchmark; run in release with --ignored --nocapture"]
    fn bench_face_derivatives() {
        use std::time::Instant;
        let (_, shell) = crate::solve::sparse_pattern::tests::small_cut_scene();
        let mut x = shell.flat_state();
        for v in 0..shell.n_vertices() {
            let (px, py) = (x[3 * v], x[3 * v + 1]);
            x[3 * v + 2] = 0.03 * (px * px + 0.5 * py * py) + 0.01 * (px * py).sin();
        }
        let mut grad = vec![0.0; shell.n_dofs()];
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let mut acc = 0.0;
        let reps = 4000;
        let t = Instant::now();
        pool.install(|| {
            for _ in 0..reps {
                let mut sink = |_: usize, h: &super::LocalHess| acc += h[(3, 5)];
                shell.evaluate(&x, &mut grad, Some(&mut sink)).unwrap();
            }
        });
        let per_face = t.elapsed().as_secs_f64() / (reps * shell.faces.len()) as f64;
        println!(
            "face energy + gradient + Hessian: {:.2} µs/face ({} faces, checksum {acc:.6e})",
            per_face * 1e6,
            shell.faces.len()
        );
    }
}
