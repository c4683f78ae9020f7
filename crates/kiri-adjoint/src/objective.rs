//! Scalar objectives of an equilibrium with their partial derivatives.

use kiri_shell::energy::shell::Shell;
use kiri_shell::scene::Scene;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// What an objective sees: the scene, the shell at the current load and the load value.
pub struct Context<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// The shell at `param`.
    pub shell: &'a Shell,
    /// The load parameter (λ or κ0).
    pub param: f64,
}

/// A scalar objective `J(x, p)`.
pub trait Objective {
    /// Value and `∂J/∂x` over all DOFs (`grad` has length `n_dofs`, overwritten).
    fn evaluate(&self, ctx: &Context, x: &[f64], grad: &mut [f64]) -> f64;
    /// Explicit `∂J/∂(load)` at fixed `x` (default 0).
    fn partial_load(&self, _ctx: &Context, _x: &[f64]) -> f64 {
        0.0
    }
    /// Explicit `∂J/∂R` (disc radius, reference scaled) at fixed `x` (default 0).
    fn partial_radius(&self, _ctx: &Context, _x: &[f64]) -> f64 {
        0.0
    }
    /// Explicit `∂J/∂ρ_f` at fixed `x`, added into `out` (default none).
    fn partial_coverage(&self, _ctx: &Context, _x: &[f64], _out: &mut [f64]) {}
}

/// The elastic energy (kPa·mm³). At an equilibrium `∂E/∂x = 0` on the free DOFs, so its
/// design derivative is its explicit partial.
pub struct Energy;

impl Objective for Energy {
    fn evaluate(&self, ctx: &Context, x: &[f64], grad: &mut [f64]) -> f64 {
        ctx.shell.evaluate(x, grad, None).unwrap_or(f64::NAN)
    }

    fn partial_load(&self, ctx: &Context, x: &[f64]) -> f64 {
        crate::sensitivity::load_derivative(ctx.scene, ctx.param, |s| {
            s.energy(x).unwrap_or(f64::NAN)
        })
    }

    fn partial_radius(&self, ctx: &Context, x: &[f64]) -> f64 {
        crate::sensitivity::radius_derivative(ctx.scene, ctx.param, |s| {
            s.energy(x).unwrap_or(f64::NAN)
        })
    }

    fn partial_coverage(&self, ctx: &Context, x: &[f64], out: &mut [f64]) {
        for (f, o) in out.iter_mut().enumerate() {
            if let Some(q) = crate::sensitivity::cut_layer_law(ctx.scene, ctx.param, f) {
                *o += ctx.shell.face_state(x, f).energy(&q).unwrap_or(f64::NAN);
            }
        }
    }
}

/// Height of the disc centre above the least-squares plane of the rim (mm), as
/// `height_mm` in the summary: `h = |n·(c − p̄)|`, `n` the plane normal (smallest
/// eigenvector of the rim covariance). Its gradient includes the plane's motion:
/// `∂h/∂p_i = s[u (d_i·n) + n (d_i·u) − n/N]`, `∂h/∂c = s n`, with `d_i = p_i − p̄`,
/// `u = −(C − μ₀I)⁺(c − p̄)`, `s = sign(n·(c − p̄))`.
pub struct Height;

impl Objective for Height {
    fn evaluate(&self, ctx: &Context, x: &[f64], grad: &mut [f64]) -> f64 {
        grad.iter_mut().for_each(|g| *g = 0.0);
        let rim = &ctx.scene.rim;
        let plane = RimPlane::new(x, rim);
        let cv = ctx.scene.center_vertex;
        let c = Vector3::new(x[3 * cv], x[3 * cv + 1], x[3 * cv + 2]);
        let signed = plane.n.dot(&(c - plane.mean));
        let s = if signed >= 0.0 { 1.0 } else { -1.0 };
        // n·(c − p̄) moves with the plane as a rim functional with weights −1/N (the p̄ term)
        // and u = −(C − μ₀I)⁺(c − p̄) (the normal's rotation).
        let u = plane.pinv(&(c - plane.mean));
        let n_rim = rim.len() as f64;
        for &v in rim {
            let d = Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]) - plane.mean;
            let gi = (u * d.dot(&plane.n) + plane.n * d.dot(&u) - plane.n / n_rim) * s;
            for k in 0..3 {
                grad[3 * v + k] += gi[k];
            }
        }
        for k in 0..3 {
            grad[3 * cv + k] += s * plane.n[k];
        }
        signed.abs()
    }
}

/// Amplitude (mm) of the rim's k-th Fourier mode of its offsets from the best-fit plane,
/// as `rim_fourier.amplitude[k]` in the summary (trapezoid weights over the reference
/// angle). Derivative: each Fourier coefficient is a linear functional `Σ αᵢ dᵢ` of the
/// offsets `dᵢ = n·(pᵢ − p̄)`, differentiated with the plane's motion as in [`Height`].
pub struct RimMode(pub usize);

/// The best-fit plane of the rim: centroid, normal, and the pseudo-inverse pieces.
struct RimPlane {
    mean: Vector3<f64>,
    n: Vector3<f64>,
    others: [(Vector3<f64>, f64); 2],
}

impl RimPlane {
    fn new(x: &[f64], rim: &[usize]) -> RimPlane {
        let pos = |v: usize| Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
        let mean = rim.iter().map(|&v| pos(v)).sum::<Vector3<f64>>() / rim.len() as f64;
        let mut cov = Matrix3::zeros();
        for &v in rim {
            let d = pos(v) - mean;
            cov += d * d.transpose();
        }
        let eig = SymmetricEigen::new(cov);
        let mut idx = [0usize, 1, 2];
        idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let mu0 = eig.eigenvalues[idx[0]];
        let col = |j: usize| -> Vector3<f64> { eig.eigenvectors.column(j).into() };
        RimPlane {
            mean,
            n: col(idx[0]),
            others: [
                (col(idx[1]), eig.eigenvalues[idx[1]] - mu0),
                (col(idx[2]), eig.eigenvalues[idx[2]] - mu0),
            ],
        }
    }

    /// `u = −(C − μ₀I)⁺ v`.
    fn pinv(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.others
            .iter()
            .fold(Vector3::zeros(), |u, (e, gap)| u - e * (e.dot(v) / gap))
    }

    /// Gradient of `F = Σ αᵢ n·(pᵢ − p̄)` over the rim positions, added into `grad` scaled by `scale`.
    fn functional_grad(
        &self,
        x: &[f64],
        rim: &[usize],
        alpha: &[f64],
        scale: f64,
        grad: &mut [f64],
    ) {
        let pos = |v: usize| Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
        let sum_alpha: f64 = alpha.iter().sum();
        let w: Vector3<f64> = rim
            .iter()
            .zip(alpha)
            .map(|(&v, a)| (pos(v) - self.mean) * *a)
            .sum();
        let u = self.pinv(&w);
        let nr = rim.len() as f64;
        for (&v, a) in rim.iter().zip(alpha) {
            let d = pos(v) - self.mean;
            let gi = self.n * (a - sum_alpha / nr) + u * d.dot(&self.n) + self.n * d.dot(&u);
            for k in 0..3 {
                grad[3 * v + k] += scale * gi[k];
            }
        }
    }
}

impl Objective for RimMode {
    fn evaluate(&self, ctx: &Context, x: &[f64], grad: &mut [f64]) -> f64 {
        grad.iter_mut().for_each(|g| *g = 0.0);
        let rim = &ctx.scene.rim;
        let plane = RimPlane::new(x, rim);
        let c0 = ctx.scene.mesh.vertices[ctx.scene.center_vertex];
        let theta: Vec<f64> = rim
            .iter()
            .map(|&v| {
                let p = ctx.scene.mesh.vertices[v];
                (p[1] - c0[1]).atan2(p[0] - c0[0])
            })
            .collect();
        let m = rim.len();
        let tau = std::f64::consts::TAU;
        let wrap = |d: f64| d.rem_euclid(tau);
        let weights: Vec<f64> = (0..m)
            .map(|i| {
                0.5 * (wrap(theta[(i + 1) % m] - theta[i])
                    + wrap(theta[i] - theta[(i + m - 1) % m]))
            })
            .collect();
        let k = self.0 as f64;
        let scale = if self.0 == 0 {
            1.0 / tau
        } else {
            1.0 / std::f64::consts::PI
        };
        let ac: Vec<f64> = (0..m)
            .map(|i| scale * weights[i] * (k * theta[i]).cos())
            .collect();
        let as_: Vec<f64> = (0..m)
            .map(|i| scale * weights[i] * (k * theta[i]).sin())
            .collect();
        let pos = |v: usize| Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
        let d: Vec<f64> = rim
            .iter()
            .map(|&v| plane.n.dot(&(pos(v) - plane.mean)))
            .collect();
        let c: f64 = ac.iter().zip(&d).map(|(a, b)| a * b).sum();
        let s: f64 = as_.iter().zip(&d).map(|(a, b)| a * b).sum();
        let amp = c.hypot(s);
        if amp > 0.0 {
            plane.functional_grad(x, rim, &ac, c / amp, grad);
            plane.functional_grad(x, rim, &as_, s / amp, grad);
        }
        amp
    }
}

/// `Σ wᵢ Jᵢ`.
pub struct Weighted(pub Vec<(f64, Box<dyn Objective>)>);

impl Objective for Weighted {
    fn evaluate(&self, ctx: &Context, x: &[f64], grad: &mut [f64]) -> f64 {
        grad.iter_mut().for_each(|g| *g = 0.0);
        let mut tmp = vec![0.0; grad.len()];
        let mut value = 0.0;
        for (w, j) in &self.0 {
            value += w * j.evaluate(ctx, x, &mut tmp);
            for (g, t) in grad.iter_mut().zip(&tmp) {
                *g += w * t;
            }
        }
        value
    }

    fn partial_load(&self, ctx: &Context, x: &[f64]) -> f64 {
        self.0.iter().map(|(w, j)| w * j.partial_load(ctx, x)).sum()
    }

    fn partial_radius(&self, ctx: &Context, x: &[f64]) -> f64 {
        self.0
            .iter()
            .map(|(w, j)| w * j.partial_radius(ctx, x))
            .sum()
    }

    fn partial_coverage(&self, ctx: &Context, x: &[f64], out: &mut [f64]) {
        let mut tmp = vec![0.0; out.len()];
        for (w, j) in &self.0 {
            tmp.iter_mut().for_each(|t| *t = 0.0);
            j.partial_coverage(ctx, x, &mut tmp);
            for (o, t) in out.iter_mut().zip(&tmp) {
                *o += w * t;
            }
        }
    }
}
