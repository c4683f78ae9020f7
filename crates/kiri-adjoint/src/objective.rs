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

    fn partial_coverage(&self, ctx: &Context, x: &[f64], out: &mut [f64]) {
        for (f, o) in out.iter_mut().enumerate() {
            if let Some(q) = crate::sensitivity::cut_layer_quadratic(ctx.scene, ctx.param, f) {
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
        let n_rim = rim.len() as f64;
        let pos = |v: usize| Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
        let mean = rim.iter().map(|&v| pos(v)).sum::<Vector3<f64>>() / n_rim;
        let mut cov = Matrix3::zeros();
        for &v in rim {
            let d = pos(v) - mean;
            cov += d * d.transpose();
        }
        let eig = SymmetricEigen::new(cov);
        let mut idx = [0usize, 1, 2];
        idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let n: Vector3<f64> = eig.eigenvectors.column(idx[0]).into();
        let mu0 = eig.eigenvalues[idx[0]];
        let c = pos(ctx.scene.center_vertex);
        let signed = n.dot(&(c - mean));
        let s = if signed >= 0.0 { 1.0 } else { -1.0 };
        // u = −(C − μ₀ I)⁺ (c − p̄)
        let mut u = Vector3::zeros();
        for &j in &idx[1..] {
            let e: Vector3<f64> = eig.eigenvectors.column(j).into();
            u -= e * (e.dot(&(c - mean)) / (eig.eigenvalues[j] - mu0));
        }
        for &v in rim {
            let d = pos(v) - mean;
            let gi = (u * d.dot(&n) + n * d.dot(&u) - n / n_rim) * s;
            for k in 0..3 {
                grad[3 * v + k] += gi[k];
            }
        }
        let cv = ctx.scene.center_vertex;
        for k in 0..3 {
            grad[3 * cv + k] += s * n[k];
        }
        signed.abs()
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
