//! Two-way distance between the shell and a target surface after optimal rigid alignment.
//!
//! `D(x) = min_{R,t} ½ [ (1/N_s) Σᵢ |R xᵢ + t − π_T(R xᵢ + t)|² + (1/N_t) Σⱼ |yⱼ − π_S(yⱼ)|² ] / L²`
//! over the shell vertices xᵢ and the target vertices yⱼ, with π_T, π_S the closest points on
//! the target and on the (aligned) shell, L the target's size (square root of its area). Both
//! directions count, so a small shell cannot match by covering part of the target. The
//! alignment is ICP (closest-point correspondences alternated with weighted Kabsch), run to
//! a fixed point from several initial frames (principal axes, both orientations), the best
//! kept. At that optimum, by the envelope theorem, the derivative of the alignment and of
//! the closest-point parameters drops out: `∂D/∂x` is the partial at fixed (R, t,
//! correspondences), which is what [`TargetDistance::evaluate`] returns.

use kiri_mesh::{ClosestPointGrid, TargetSurface};
use nalgebra::{Matrix3, Vector3};

use crate::objective::{Context, Objective};

/// The objective; also reports RMS and max (Hausdorff) distances in mm.
pub struct TargetDistance {
    /// The target surface (mm).
    pub target: TargetSurface,
}

/// The alignment and the distances it gives.
#[derive(Clone, Debug)]
pub struct Alignment {
    /// Rotation applied to the shell.
    pub rotation: Matrix3<f64>,
    /// Translation applied after it (mm).
    pub translation: Vector3<f64>,
    /// Objective value D (dimensionless).
    pub value: f64,
    /// RMS of the two-way distances (mm).
    pub rms_mm: f64,
    /// Largest distance either way (Hausdorff, mm).
    pub max_mm: f64,
    /// ICP iterations of the best start.
    pub iterations: usize,
}

/// A correspondence: shell-side point, target-side point, weight.
type Pair = (Vector3<f64>, Vector3<f64>, f64);

fn frame(points: &[Vector3<f64>]) -> (Vector3<f64>, Matrix3<f64>) {
    let c = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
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
fn kabsch(pairs: &[Pair]) -> (Matrix3<f64>, Vector3<f64>) {
    let wsum: f64 = pairs.iter().map(|p| p.2).sum();
    let ca = pairs.iter().map(|(a, _, w)| a * *w).sum::<Vector3<f64>>() / wsum;
    let cb = pairs.iter().map(|(_, b, w)| b * *w).sum::<Vector3<f64>>() / wsum;
    let mut h = Matrix3::zeros();
    for (a, b, w) in pairs {
        h += (a - ca) * (b - cb).transpose() * *w;
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let mut d = Matrix3::identity();
    if (vt.transpose() * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    let r = vt.transpose() * d * u.transpose();
    (r, cb - r * ca)
}

impl TargetDistance {
    fn size(&self) -> f64 {
        self.target.area().sqrt()
    }

    /// Aligns the shell state `x` (vertex positions; faces from the scene) to the target.
    pub fn align(&self, x: &[f64], faces: &[[usize; 3]], n_vertices: usize) -> Alignment {
        let xs: Vec<Vector3<f64>> = (0..n_vertices)
            .map(|v| Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]))
            .collect();
        let ys: Vec<Vector3<f64>> = self
            .target
            .vertices
            .iter()
            .map(|p| Vector3::from(*p))
            .collect();
        let tgrid = ClosestPointGrid::new(&self.target.vertices, &self.target.faces);
        let shell_pts: Vec<[f64; 3]> = xs.iter().map(|p| [p[0], p[1], p[2]]).collect();
        let sgrid = ClosestPointGrid::new(&shell_pts, faces);
        let (cs, fs) = frame(&xs);
        let (ct, ft) = frame(&ys);
        let mut best: Option<Alignment> = None;
        for flip in [
            Matrix3::identity(),
            Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
            Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0)),
            Matrix3::from_diagonal(&Vector3::new(-1.0, -1.0, 1.0)),
        ] {
            let mut r = ft * flip * fs.transpose();
            let mut t = ct - r * cs;
            let mut value = f64::INFINITY;
            let mut iterations = 0;
            for it in 0..300 {
                let (v, pairs) =
                    self.correspondences(&xs, &ys, &shell_pts, faces, &tgrid, &sgrid, &r, &t);
                iterations = it;
                if (value - v).abs() <= 1e-14 * v.max(1e-300) {
                    value = v;
                    break;
                }
                value = v;
                let (r2, t2) = kabsch(&pairs);
                r = r2;
                t = t2;
            }
            if best.as_ref().is_none_or(|b| value < b.value) {
                let (rms, max) = self.distances(&xs, &ys, &shell_pts, &tgrid, &sgrid, &r, &t);
                best = Some(Alignment {
                    rotation: r,
                    translation: t,
                    value,
                    rms_mm: rms,
                    max_mm: max,
                    iterations,
                });
            }
        }
        best.expect("four starts")
    }

    #[allow(clippy::too_many_arguments)]
    fn correspondences(
        &self,
        xs: &[Vector3<f64>],
        ys: &[Vector3<f64>],
        shell_pts: &[[f64; 3]],
        faces: &[[usize; 3]],
        tgrid: &ClosestPointGrid,
        sgrid: &ClosestPointGrid,
        r: &Matrix3<f64>,
        t: &Vector3<f64>,
    ) -> (f64, Vec<Pair>) {
        let l2 = self.size().powi(2);
        let (ws, wt) = (1.0 / xs.len() as f64, 1.0 / ys.len() as f64);
        let mut pairs = Vec::with_capacity(xs.len() + ys.len());
        let mut value = 0.0;
        for x in xs {
            let q = r * x + t;
            let (_, c, _, d2) = tgrid.closest([q[0], q[1], q[2]]);
            value += 0.5 * ws * d2;
            pairs.push((*x, Vector3::from(c), ws));
        }
        for y in ys {
            // Closest point on the aligned shell = R·(closest point on the shell to Rᵀ(y − t)) + t.
            let yl = r.transpose() * (y - t);
            let (f, _, w, d2) = sgrid.closest([yl[0], yl[1], yl[2]]);
            let p = Vector3::from(shell_pts[faces[f][0]]) * w[0]
                + Vector3::from(shell_pts[faces[f][1]]) * w[1]
                + Vector3::from(shell_pts[faces[f][2]]) * w[2];
            value += 0.5 * wt * d2;
            pairs.push((p, *y, wt));
        }
        (value / l2, pairs)
    }

    #[allow(clippy::too_many_arguments)]
    fn distances(
        &self,
        xs: &[Vector3<f64>],
        ys: &[Vector3<f64>],
        _shell_pts: &[[f64; 3]],
        tgrid: &ClosestPointGrid,
        sgrid: &ClosestPointGrid,
        r: &Matrix3<f64>,
        t: &Vector3<f64>,
    ) -> (f64, f64) {
        let mut sum = 0.0;
        let mut max: f64 = 0.0;
        for x in xs {
            let q = r * x + t;
            let d2 = tgrid.closest([q[0], q[1], q[2]]).3;
            sum += d2;
            max = max.max(d2.sqrt());
        }
        for y in ys {
            let yl = r.transpose() * (y - t);
            let d2 = sgrid.closest([yl[0], yl[1], yl[2]]).3;
            sum += d2;
            max = max.max(d2.sqrt());
        }
        ((sum / (xs.len() + ys.len()) as f64).sqrt(), max)
    }
}

impl Objective for TargetDistance {
    fn evaluate(&self, ctx: &Context, x: &[f64], grad: &mut [f64]) -> f64 {
        grad.iter_mut().for_each(|g| *g = 0.0);
        let faces = &ctx.scene.mesh.faces;
        let nv = ctx.scene.mesh.vertices.len();
        let al = self.align(x, faces, nv);
        let (r, t) = (al.rotation, al.translation);
        let l2 = self.size().powi(2);
        let xs: Vec<Vector3<f64>> = (0..nv)
            .map(|v| Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]))
            .collect();
        let shell_pts: Vec<[f64; 3]> = xs.iter().map(|p| [p[0], p[1], p[2]]).collect();
        let tgrid = ClosestPointGrid::new(&self.target.vertices, &self.target.faces);
        let sgrid = ClosestPointGrid::new(&shell_pts, faces);
        let (ws, wt) = (1.0 / nv as f64, 1.0 / self.target.vertices.len() as f64);
        let mut value = 0.0;
        for (v, xv) in xs.iter().enumerate() {
            let q = r * xv + t;
            let (_, c, _, d2) = tgrid.closest([q[0], q[1], q[2]]);
            value += 0.5 * ws * d2;
            let g = r.transpose() * (q - Vector3::from(c)) * (ws / l2);
            for k in 0..3 {
                grad[3 * v + k] += g[k];
            }
        }
        for y in &self.target.vertices {
            let y = Vector3::from(*y);
            let yl = r.transpose() * (y - t);
            let (f, _, w, d2) = sgrid.closest([yl[0], yl[1], yl[2]]);
            value += 0.5 * wt * d2;
            let fv = faces[f];
            let p = xs[fv[0]] * w[0] + xs[fv[1]] * w[1] + xs[fv[2]] * w[2];
            let dir = r.transpose() * (r * p + t - y) * (wt / l2);
            for (corner, wk) in fv.iter().zip(w) {
                for k in 0..3 {
                    grad[3 * corner + k] += wk * dir[k];
                }
            }
        }
        value / l2
    }
}
