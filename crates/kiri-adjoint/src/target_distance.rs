//! Two-way distance between the shell and a target surface after optimal rigid alignment.
//!
//! `D(x) = min_{R,t} ½ [ (1/N_s) Σᵢ |R xᵢ + t − π_T(R xᵢ + t)|² + (1/N_t) Σⱼ |yⱼ − π_S(yⱼ)|² ] / L²`
//! over the shell vertices xᵢ and the target vertices yⱼ, with π_T, π_S the closest points on
//! the target's and on the (aligned) shell's triangles, L the target's size (square root of
//! its area). Both directions count, so a small shell cannot match by covering part of the
//! target. Closest points come from bounding-volume hierarchies ([`kiri_mesh::Bvh`]): the
//! target's is built once in [`TargetDistance::new`], the shell's once per alignment (the
//! target points are mapped into the shell's frame instead of moving the shell).
//!
//! # Alignment
//! Levenberg–Marquardt on the six rigid parameters with the exact gradient and the exact
//! Hessian of each point's squared distance to its closest triangle (`n nᵀ` on a face, the
//! projector across an edge, `I` at a vertex; the rotation's own curvature is left out); a step that does not lower D is retried with 8× the damping up to
//! [`IcpSettings::retries`] times and otherwise replaced by the point-to-point (Kabsch) ICP
//! step, which never raises D. So D decreases monotonically and its fixed points are those of classical ICP. It stops
//! when the relative decrease of D is ≤ [`IcpSettings::rel_tol`] and either the step
//! (rotation angle in rad + translation / L) is ≤ [`IcpSettings::step_tol`] or the decrease
//! has stayed that small for [`IcpSettings::stall`] iterations (a drift along a direction D
//! is flat in, such as the axis of a target of revolution);
//! it also stops, converged, when no step lowers D at all (a fixed point to round-off).
//! [`Alignment::converged`] says whether it stopped so within [`IcpSettings::max_iterations`].
//! [`TargetDistance::align`] starts from the principal axes of both point sets (four
//! orientations, the best kept); [`TargetDistance::align_from`] from a given alignment only
//! (the warm start of an optimizer loop).
//!
//! # Derivatives
//! At the optimum, by the envelope theorem, the derivative of the alignment and of the
//! closest-point parameters drops out: `∂D/∂x` is the partial at fixed (R, t,
//! correspondences), which is what [`TargetDistance::evaluate`] returns, and what
//! [`Correspondences`] linearizes for Gauss–Newton: `D = ½|r|²` with `r` linear in `x`.
//!
//! Closest-point queries run in parallel on the current rayon pool; each is independent and
//! the sums are taken in order afterwards, so results do not depend on the thread count.

use kiri_mesh::{Bvh, ClosestHit, TargetSurface, TriangleIndex};
use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use rayon::prelude::*;

use crate::objective::{Context, Objective};

/// Stopping rule of the alignment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IcpSettings {
    /// Largest number of alignment iterations per start.
    pub max_iterations: usize,
    /// Converged when the relative decrease of D in an iteration is at most this …
    pub rel_tol: f64,
    /// … and the step (rotation angle in rad + translation / L) is at most this.
    pub step_tol: f64,
    /// Damped steps tried per iteration before falling back to the Kabsch step.
    pub retries: usize,
    /// … or the relative decrease has been at most `rel_tol` this many iterations in a row
    /// (the transform drifts along a direction D is flat in, such as a symmetry axis of the
    /// target).
    pub stall: usize,
}

impl Default for IcpSettings {
    fn default() -> Self {
        IcpSettings {
            max_iterations: 100,
            rel_tol: 1e-10,
            step_tol: 1e-7,
            retries: 4,
            stall: 5,
        }
    }
}

/// Why a target cannot be used.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TargetError {
    /// No triangle.
    #[error("the target surface has no triangles")]
    NoFaces,
    /// A face refers to a missing vertex.
    #[error("target face {0} refers to a vertex that does not exist")]
    BadIndex(usize),
    /// A coordinate is NaN or infinite.
    #[error("the target surface has a non-finite vertex coordinate")]
    NonFinite,
    /// Total area zero (or not finite).
    #[error("the target surface has zero area")]
    ZeroArea,
}

/// The two-way target distance objective; also reports RMS and max (Hausdorff) distances in
/// mm. Holds the target's closest-point index.
pub struct TargetDistance {
    target: TargetSurface,
    index: TriangleIndex,
    size_mm: f64,
    /// Stopping rule of the alignment.
    pub settings: IcpSettings,
}

/// A rigid alignment of the shell onto the target and the distances it gives.
#[derive(Clone, Debug)]
pub struct Alignment {
    /// Rotation applied to the shell.
    pub rotation: Matrix3<f64>,
    /// Translation applied after it (mm).
    pub translation: Vector3<f64>,
    /// Objective value D (dimensionless).
    pub value: f64,
    /// RMS of the two-way distances, pooled over shell and target vertices (mm).
    pub rms_mm: f64,
    /// Largest distance either way (Hausdorff over the vertices, mm).
    pub max_mm: f64,
    /// Alignment iterations of the start kept.
    pub iterations: usize,
    /// The stopping rule ([`IcpSettings`]) was met within the iteration cap.
    pub converged: bool,
}

impl Alignment {
    /// Applies the alignment to the first `n_vertices` positions of `x` (mm).
    pub fn apply(&self, x: &[f64], n_vertices: usize) -> Vec<[f64; 3]> {
        (0..n_vertices)
            .map(|v| {
                let p = self.rotation * vertex(x, v) + self.translation;
                [p[0], p[1], p[2]]
            })
            .collect()
    }
}

/// The shell vertex `v` of the DOF vector `x`.
fn vertex(x: &[f64], v: usize) -> Vector3<f64> {
    Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2])
}

/// Fixed correspondences at a fixed alignment: the Gauss–Newton linearization of D.
///
/// Residual blocks (3 each): for every shell vertex i, `√(1/N_s)/L · (R xᵢ + t − cᵢ)` with cᵢ
/// its closest target point; then for every target vertex j, `√(1/N_t)/L · (R pⱼ(x) + t − yⱼ)`
/// with pⱼ the point of fixed barycentric coordinates on its closest shell face. So
/// `D = ½|r|²` at the state it was built at, and `r` is affine in `x`.
#[derive(Clone, Debug)]
pub struct Correspondences {
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
    /// √(1/N_s)/L and √(1/N_t)/L (1/mm).
    scale: [f64; 2],
    n_dofs: usize,
    /// Closest target point of each shell vertex (mm).
    shell_to_target: Vec<Vector3<f64>>,
    /// Each target vertex (mm), its closest shell face and barycentric coordinates there.
    target_to_shell: Vec<(Vector3<f64>, [usize; 3], [f64; 3])>,
    /// The state the correspondences were found at.
    x: Vec<f64>,
}

impl Correspondences {
    /// Number of residuals: 3 (N_s + N_t).
    pub fn len(&self) -> usize {
        3 * (self.shell_to_target.len() + self.target_to_shell.len())
    }

    /// Whether there is no residual.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The residuals at the state they were built at (dimensionless; `D = ½|r|²`).
    pub fn residuals(&self) -> Vec<f64> {
        self.residuals_at(&self.x)
    }

    /// The residuals at another state `x` (full DOF vector), correspondences and alignment
    /// held fixed.
    pub fn residuals_at(&self, x: &[f64]) -> Vec<f64> {
        let (r, t) = (&self.rotation, &self.translation);
        let mut out = Vec::with_capacity(self.len());
        for (v, c) in self.shell_to_target.iter().enumerate() {
            let e = (r * vertex(x, v) + t - c) * self.scale[0];
            out.extend_from_slice(e.as_slice());
        }
        for (y, f, w) in &self.target_to_shell {
            let p = vertex(x, f[0]) * w[0] + vertex(x, f[1]) * w[1] + vertex(x, f[2]) * w[2];
            let e = (r * p + t - y) * self.scale[1];
            out.extend_from_slice(e.as_slice());
        }
        out
    }

    /// `∂r/∂x · dx` for a full DOF vector `dx` (director angles do not enter).
    pub fn jvp(&self, dx: &[f64]) -> Vec<f64> {
        let r = &self.rotation;
        let mut out = Vec::with_capacity(self.len());
        for v in 0..self.shell_to_target.len() {
            let e = r * vertex(dx, v) * self.scale[0];
            out.extend_from_slice(e.as_slice());
        }
        for (_, f, w) in &self.target_to_shell {
            let d = vertex(dx, f[0]) * w[0] + vertex(dx, f[1]) * w[1] + vertex(dx, f[2]) * w[2];
            let e = r * d * self.scale[1];
            out.extend_from_slice(e.as_slice());
        }
        out
    }

    /// `(∂r/∂x)ᵀ · u` for `u` of length [`Self::len`]: a full DOF vector (zero director part).
    /// With `u = r` it is `∂D/∂x`.
    pub fn vjp(&self, u: &[f64]) -> Vec<f64> {
        let rt = self.rotation.transpose();
        let mut out = vec![0.0; self.n_dofs];
        let ns = self.shell_to_target.len();
        for v in 0..ns {
            let g = rt * Vector3::new(u[3 * v], u[3 * v + 1], u[3 * v + 2]) * self.scale[0];
            for k in 0..3 {
                out[3 * v + k] += g[k];
            }
        }
        for (j, (_, f, w)) in self.target_to_shell.iter().enumerate() {
            let b = 3 * (ns + j);
            let g = rt * Vector3::new(u[b], u[b + 1], u[b + 2]) * self.scale[1];
            for (corner, wk) in f.iter().zip(w) {
                for k in 0..3 {
                    out[3 * corner + k] += wk * g[k];
                }
            }
        }
        out
    }
}

/// The closest points of one evaluation at a fixed transform.
struct Matches {
    /// Per shell vertex: its aligned position and the closest target hit.
    shell: Vec<(Vector3<f64>, ClosestHit)>,
    /// Per target vertex: the closest hit on the shell in the shell's own frame.
    target: Vec<ClosestHit>,
    value: f64,
}

/// The shell's positions and index for one alignment.
struct ShellIndex {
    points: Vec<[f64; 3]>,
    faces: Vec<[usize; 3]>,
    bvh: Bvh,
}

fn frame(points: &[Vector3<f64>]) -> (Vector3<f64>, Matrix3<f64>) {
    let c = points.iter().sum::<Vector3<f64>>() / points.len().max(1) as f64;
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = p - c;
        cov += d * d.transpose();
    }
    let e = nalgebra::SymmetricEigen::new(cov);
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| e.eigenvalues[b].total_cmp(&e.eigenvalues[a]));
    let col = |j: usize| -> Vector3<f64> { e.eigenvectors.column(j).into() };
    let mut m = Matrix3::from_columns(&[col(idx[0]), col(idx[1]), col(idx[2])]);
    if m.determinant() < 0.0 {
        m.set_column(2, &(-m.column(2)));
    }
    (c, m)
}

/// Weighted Kabsch: (R, t) minimizing Σ w |R a + t − b|².
fn kabsch(pairs: &[(Vector3<f64>, Vector3<f64>, f64)]) -> (Matrix3<f64>, Vector3<f64>) {
    let wsum: f64 = pairs.iter().map(|p| p.2).sum();
    let ca = pairs.iter().map(|(a, _, w)| a * *w).sum::<Vector3<f64>>() / wsum;
    let cb = pairs.iter().map(|(_, b, w)| b * *w).sum::<Vector3<f64>>() / wsum;
    let mut h = Matrix3::zeros();
    for (a, b, w) in pairs {
        h += (a - ca) * (b - cb).transpose() * *w;
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return (Matrix3::identity(), cb - ca);
    };
    let mut d = Matrix3::identity();
    if (vt.transpose() * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    let r = vt.transpose() * d * u.transpose();
    (r, cb - r * ca)
}

impl TargetDistance {
    /// The objective for `target` (mm), with its closest-point index built once.
    pub fn new(target: TargetSurface) -> Result<TargetDistance, TargetError> {
        if target.faces.is_empty() {
            return Err(TargetError::NoFaces);
        }
        if let Some(f) = target
            .faces
            .iter()
            .position(|f| f.iter().any(|&v| v >= target.vertices.len()))
        {
            return Err(TargetError::BadIndex(f));
        }
        if !target.vertices.iter().flatten().all(|c| c.is_finite()) {
            return Err(TargetError::NonFinite);
        }
        let area = target.area();
        if !(area.is_finite() && area > 0.0) {
            return Err(TargetError::ZeroArea);
        }
        let index = TriangleIndex::new(target.vertices.clone(), target.faces.clone());
        Ok(TargetDistance {
            target,
            index,
            size_mm: area.sqrt(),
            settings: IcpSettings::default(),
        })
    }

    /// The target surface (mm).
    pub fn target(&self) -> &TargetSurface {
        &self.target
    }

    /// The target's size L = √area (mm), the length D is normalized by.
    pub fn size_mm(&self) -> f64 {
        self.size_mm
    }

    fn shell_index(&self, x: &[f64], faces: &[[usize; 3]], n_vertices: usize) -> ShellIndex {
        let points: Vec<[f64; 3]> = (0..n_vertices)
            .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
            .collect();
        let bvh = Bvh::new(&points, faces);
        ShellIndex {
            points,
            faces: faces.to_vec(),
            bvh,
        }
    }

    /// Closest points both ways at the transform (r, t), hinted by `prev`.
    fn matches(
        &self,
        shell: &ShellIndex,
        r: &Matrix3<f64>,
        t: &Vector3<f64>,
        prev: Option<&Matches>,
    ) -> Matches {
        let shell_hits: Vec<(Vector3<f64>, ClosestHit)> = shell
            .points
            .par_iter()
            .enumerate()
            .map(|(v, p)| {
                let q = r * Vector3::from(*p) + t;
                let hint = prev.map(|m| m.shell[v].1.face);
                let hit = self
                    .index
                    .closest([q[0], q[1], q[2]], hint)
                    .unwrap_or(far_hit());
                (q, hit)
            })
            .collect();
        let rt = r.transpose();
        let target_hits: Vec<ClosestHit> = self
            .target
            .vertices
            .par_iter()
            .enumerate()
            .map(|(j, y)| {
                let yl = rt * (Vector3::from(*y) - t);
                let hint = prev.map(|m| m.target[j].face);
                shell
                    .bvh
                    .closest(&shell.points, &shell.faces, [yl[0], yl[1], yl[2]], hint)
                    .unwrap_or(far_hit())
            })
            .collect();
        let (ws, wt) = self.weights(shell.points.len());
        let ss: f64 = shell_hits.iter().map(|h| h.1.distance2).sum();
        let st: f64 = target_hits.iter().map(|h| h.distance2).sum();
        Matches {
            value: 0.5 * (ws * ss + wt * st) / (self.size_mm * self.size_mm),
            shell: shell_hits,
            target: target_hits,
        }
    }

    fn weights(&self, n_shell: usize) -> (f64, f64) {
        (
            1.0 / n_shell.max(1) as f64,
            1.0 / self.target.vertices.len() as f64,
        )
    }

    /// The Gauss–Newton (point-to-plane) normal equations `A δ = −b` for the step
    /// δ = (ω, τ) of the aligned points `q ↦ exp([ω]) (q − c) + c + τ` about their centroid
    /// c, c, and the Kabsch (point-to-point) transform.
    #[allow(clippy::type_complexity)]
    fn steps(
        &self,
        shell: &ShellIndex,
        r: &Matrix3<f64>,
        t: &Vector3<f64>,
        m: &Matches,
    ) -> (
        Matrix6<f64>,
        Vector6<f64>,
        Vector3<f64>,
        (Matrix3<f64>, Vector3<f64>),
    ) {
        let (ws, wt) = self.weights(shell.points.len());
        let mut a = Matrix6::<f64>::zeros();
        let mut b = Vector6::<f64>::zeros();
        let mut pairs = Vec::with_capacity(m.shell.len() + m.target.len());
        // Rotations about the aligned shell's centroid decouple from translations.
        let centre = m.shell.iter().map(|(q, _)| q).sum::<Vector3<f64>>() / m.shell.len() as f64;
        // δq = ω × (q − centre) + τ = G δ, G = [−[q − centre]×, I].
        let mut add = |q: Vector3<f64>, c: Vector3<f64>, h: Matrix3<f64>, w: f64| {
            let d = q - c;
            let mut g = nalgebra::Matrix3x6::<f64>::zeros();
            let cross = (q - centre).cross_matrix();
            g.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-cross));
            g.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&Matrix3::identity());
            a += g.transpose() * h * g * w;
            b += g.transpose() * d * w;
        };
        let tv = self.index.vertices();
        let tf = self.index.faces();
        for (v, (q, hit)) in m.shell.iter().enumerate() {
            let h = distance_hessian(hit, tf[hit.face].map(|i| tv[i]));
            add(*q, Vector3::from(hit.point), h, ws);
            pairs.push((Vector3::from(shell.points[v]), Vector3::from(hit.point), ws));
        }
        for (y, hit) in self.target.vertices.iter().zip(&m.target) {
            let p = Vector3::from(hit.point);
            let h = distance_hessian(hit, shell.faces[hit.face].map(|i| shell.points[i]));
            add(r * p + t, Vector3::from(*y), r * h * r.transpose(), wt);
            pairs.push((p, Vector3::from(*y), wt));
        }
        (a, b, centre, kabsch(&pairs))
    }

    /// Aligns the shell state `x` (its first `3 n_vertices` entries are vertex positions;
    /// `faces` the shell's triangles) to the target, starting from the principal axes of
    /// both (four orientations; the lowest D is kept).
    pub fn align(&self, x: &[f64], faces: &[[usize; 3]], n_vertices: usize) -> Alignment {
        self.align_from(x, faces, n_vertices, None)
    }

    /// Aligns from `start` only (a warm start, e.g. the previous optimizer iterate's
    /// alignment), or as [`Self::align`] when `start` is `None`.
    pub fn align_from(
        &self,
        x: &[f64],
        faces: &[[usize; 3]],
        n_vertices: usize,
        start: Option<&Alignment>,
    ) -> Alignment {
        let shell = self.shell_index(x, faces, n_vertices);
        let starts: Vec<(Matrix3<f64>, Vector3<f64>)> = match start {
            Some(a) => vec![(a.rotation, a.translation)],
            None => {
                let xs: Vec<Vector3<f64>> = shell.points.iter().map(|p| (*p).into()).collect();
                let ys: Vec<Vector3<f64>> =
                    self.target.vertices.iter().map(|p| (*p).into()).collect();
                let (cs, fs) = frame(&xs);
                let (ct, ft) = frame(&ys);
                [
                    Vector3::new(1.0, 1.0, 1.0),
                    Vector3::new(1.0, -1.0, -1.0),
                    Vector3::new(-1.0, 1.0, -1.0),
                    Vector3::new(-1.0, -1.0, 1.0),
                ]
                .iter()
                .map(|s| {
                    let r = ft * Matrix3::from_diagonal(s) * fs.transpose();
                    (r, ct - r * cs)
                })
                .collect()
            }
        };
        let mut best: Option<(Alignment, Matches)> = None;
        for (r, t) in starts {
            let (al, m) = self.icp(&shell, r, t);
            if best.as_ref().is_none_or(|b| al.value < b.0.value) {
                best = Some((al, m));
            }
        }
        let (mut al, m) = best.unwrap_or_else(|| {
            let (r, t) = (Matrix3::identity(), Vector3::zeros());
            let m = self.matches(&shell, &r, &t, None);
            (self.alignment(&r, &t, &m, 0, false), m)
        });
        let (rms, max) = distances(&m);
        al.rms_mm = rms;
        al.max_mm = max;
        al
    }

    fn alignment(
        &self,
        r: &Matrix3<f64>,
        t: &Vector3<f64>,
        m: &Matches,
        iterations: usize,
        converged: bool,
    ) -> Alignment {
        let (rms_mm, max_mm) = distances(m);
        Alignment {
            rotation: *r,
            translation: *t,
            value: m.value,
            rms_mm,
            max_mm,
            iterations,
            converged,
        }
    }

    /// One alignment run from (r, t).
    fn icp(
        &self,
        shell: &ShellIndex,
        mut r: Matrix3<f64>,
        mut t: Vector3<f64>,
    ) -> (Alignment, Matches) {
        let s = self.settings;
        let mut m = self.matches(shell, &r, &t, None);
        let mut mu = 1e-3;
        let mut stalled = 0;
        for it in 0..s.max_iterations {
            let (a, b, centre, (rk, tk)) = self.steps(shell, &r, &t, &m);
            // Marquardt scaling: the damping acts on each parameter in its own units, and
            // keeps flat directions (symmetries of the target) still.
            let floor = 1e-12 * a.diagonal().max();
            let scaling = Matrix6::from_diagonal(&a.diagonal().map(|v| v + floor));
            let mut accepted = None;
            for _ in 0..=s.retries {
                let Some(chol) = (a + scaling * mu).cholesky() else {
                    mu *= 8.0;
                    continue;
                };
                let d = -chol.solve(&b);
                let rot = Rotation3::new(Vector3::new(d[0], d[1], d[2])).into_inner();
                let tau = Vector3::new(d[3], d[4], d[5]);
                let (r2, t2) = (rot * r, rot * (t - centre) + centre + tau);
                let m2 = self.matches(shell, &r2, &t2, Some(&m));
                if m2.value < m.value {
                    accepted = Some((r2, t2, m2));
                    mu = (mu / 3.0).max(1e-12);
                    break;
                }
                mu *= 8.0;
            }
            let (r2, t2, m2) = match accepted {
                Some(a) => a,
                None => {
                    let m2 = self.matches(shell, &rk, &tk, Some(&m));
                    (rk, tk, m2)
                }
            };
            let angle = rotation_angle(&(r2 * r.transpose()));
            let step = angle + (t2 - t).norm() / self.size_mm;
            let decrease = m.value - m2.value;
            let flat = decrease <= s.rel_tol * m.value + f64::MIN_POSITIVE;
            stalled = if flat { stalled + 1 } else { 0 };
            let small = flat && (step <= s.step_tol || stalled >= s.stall);
            // Keep the lower value (Kabsch never raises D, up to round-off); when no step
            // lowers it, this is a fixed point to round-off.
            if decrease < 0.0 {
                return (self.alignment(&r, &t, &m, it + 1, true), m);
            }
            r = r2;
            t = t2;
            m = m2;
            if small {
                return (self.alignment(&r, &t, &m, it + 1, true), m);
            }
        }
        (self.alignment(&r, &t, &m, s.max_iterations, false), m)
    }

    /// The fixed correspondences (and Gauss–Newton residuals) of `alignment` at the state
    /// `x` (full DOF vector; vertex positions first).
    pub fn correspondences(
        &self,
        x: &[f64],
        faces: &[[usize; 3]],
        n_vertices: usize,
        alignment: &Alignment,
    ) -> Correspondences {
        let shell = self.shell_index(x, faces, n_vertices);
        let (r, t) = (alignment.rotation, alignment.translation);
        let m = self.matches(&shell, &r, &t, None);
        let (ws, wt) = self.weights(n_vertices);
        Correspondences {
            rotation: r,
            translation: t,
            scale: [ws.sqrt() / self.size_mm, wt.sqrt() / self.size_mm],
            n_dofs: x.len(),
            shell_to_target: m.shell.iter().map(|(_, h)| h.point.into()).collect(),
            target_to_shell: self
                .target
                .vertices
                .iter()
                .zip(&m.target)
                .map(|(y, h)| ((*y).into(), faces[h.face], h.barycentric))
                .collect(),
            x: x.to_vec(),
        }
    }

    /// Distance of every aligned shell vertex to the target (mm), for a distance field.
    pub fn vertex_distances(
        &self,
        x: &[f64],
        n_vertices: usize,
        alignment: &Alignment,
    ) -> Vec<f64> {
        alignment
            .apply(x, n_vertices)
            .par_iter()
            .map(|q| {
                self.index
                    .closest(*q, None)
                    .map_or(f64::INFINITY, |h| h.distance2.sqrt())
            })
            .collect()
    }
}

/// The Hessian of ½ d² (d the distance to a flat triangle) at a point whose closest point is
/// `hit` on the triangle `t`: `n nᵀ` over the interior, `I − e eᵀ` over an edge (e its unit
/// direction), `I` over a vertex: exact for the triangle, so Gauss–Newton on it is Newton
/// on each triangle's distance.
fn distance_hessian(hit: &ClosestHit, t: [[f64; 3]; 3]) -> Matrix3<f64> {
    let w = hit.barycentric;
    let zeros = w.iter().filter(|&&x| x == 0.0).count();
    let [a, b, c] = t.map(Vector3::from);
    match zeros {
        0 => {
            let n = (b - a).cross(&(c - a));
            let len = n.norm();
            if len > 0.0 {
                let n = n / len;
                n * n.transpose()
            } else {
                Matrix3::identity()
            }
        }
        1 => {
            let k = w.iter().position(|&x| x == 0.0).unwrap_or(0);
            let (p, q) = match k {
                0 => (b, c),
                1 => (a, c),
                _ => (a, b),
            };
            let e = q - p;
            let len = e.norm();
            if len > 0.0 {
                let e = e / len;
                Matrix3::identity() - e * e.transpose()
            } else {
                Matrix3::identity()
            }
        }
        _ => Matrix3::identity(),
    }
}

/// The angle (rad) of a rotation matrix, robust to round-off in its trace.
fn rotation_angle(r: &Matrix3<f64>) -> f64 {
    let s = 0.5
        * Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        )
        .norm();
    s.atan2((r.trace() - 1.0) / 2.0)
}

/// A placeholder hit at infinite distance (only for an empty index, which the constructors
/// exclude).
fn far_hit() -> ClosestHit {
    ClosestHit {
        face: 0,
        point: [0.0; 3],
        barycentric: [1.0, 0.0, 0.0],
        distance2: f64::INFINITY,
    }
}

/// RMS (pooled) and max of the two-way distances (mm).
fn distances(m: &Matches) -> (f64, f64) {
    let all = m
        .shell
        .iter()
        .map(|(_, h)| h.distance2)
        .chain(m.target.iter().map(|h| h.distance2));
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0usize);
    for d2 in all {
        sum += d2;
        max = max.max(d2);
        n += 1;
    }
    ((sum / n.max(1) as f64).sqrt(), max.sqrt())
}

impl Objective for TargetDistance {
    fn evaluate(&self, ctx: &Context, x: &[f64], grad: &mut [f64]) -> f64 {
        let faces = &ctx.scene.mesh.faces;
        let nv = ctx.scene.mesh.vertices.len();
        let al = self.align(x, faces, nv);
        let c = self.correspondences(x, faces, nv, &al);
        let r = c.residuals();
        let g = c.vjp(&r);
        grad.copy_from_slice(&g);
        0.5 * r.iter().map(|v| v * v).sum::<f64>()
    }
}
