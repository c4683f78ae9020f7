//! Leaving an unstable branch along its critical eigenvector: at a predicted state whose
//! Hessian has one negative eigenvalue (a continuation step just past a loss of stability),
//! the state is moved along that eigenvector, in the direction and by the amplitude that
//! lower the energy most, so Newton starts near the new branch instead of descending from
//! the saddle with shifted steps.

use super::eigen::EigenSettings;
use super::newton::{NewtonError, NewtonSolver};
use crate::energy::shell::Shell;

/// What the inspection of a predicted state found and did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Crossing {
    /// The Hessian at the prediction is positive definite: nothing to do.
    Stable,
    /// More than one negative eigenvalue: the step passed more than one loss of stability
    /// (or went far past one); it should be shortened.
    Several(usize),
    /// One negative eigenvalue `mu` (Hessian units): the state was moved by `amplitude`
    /// (mm, largest DOF displacement) along the eigenvector, lowering the energy by `drop`
    /// (kPa·mm³).
    Switched {
        /// The negative eigenvalue.
        mu: f64,
        /// Largest DOF displacement of the move (mm; signed by the chosen direction).
        amplitude: f64,
        /// Energy decrease of the move (kPa·mm³).
        drop: f64,
    },
    /// One negative eigenvalue, but no move along it lowers the energy (or the move would
    /// pass the sheet through itself): Newton starts from the prediction.
    Kept,
}

/// Inspects the predicted state `x` at `shell`'s load and, on a single negative eigenvalue,
/// moves it along the critical eigenvector to the lowest energy on that line (both signs
/// searched; the lower kept). Costs one factorization, a few shift-invert iterations and a
/// few tens of energy evaluations.
pub fn leave_unstable(
    newton: &mut NewtonSolver,
    shell: &Shell,
    x: &mut [f64],
) -> Result<Crossing, NewtonError> {
    let inertia = newton.inertia_at(shell, x)?;
    if inertia.negative == 0 {
        return Ok(Crossing::Stable);
    }
    if inertia.negative > 1 {
        return Ok(Crossing::Several(inertia.negative));
    }
    let settings = EigenSettings {
        nev: 1,
        guard: 3,
        tol: 1e-6,
        max_iterations: 60,
    };
    let pairs = newton.lowest_eigenpairs(shell, x, &settings)?;
    let (Some(&mu), Some(v)) = (pairs.values.first(), pairs.vectors.first()) else {
        return Ok(Crossing::Kept);
    };
    let mut phi = vec![0.0; x.len()];
    for (&g, &vi) in newton.free_dofs.iter().zip(v.iter()) {
        phi[g] = vi;
    }
    let peak = phi.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if !(peak > 0.0) {
        return Ok(Crossing::Kept);
    }
    phi.iter_mut().for_each(|v| *v /= peak);
    let e0 = match shell.energy(x) {
        Ok(e) if e.is_finite() => e,
        _ => return Ok(Crossing::Kept),
    };
    let size = x[..3 * shell.n_vertices()]
        .chunks(3)
        .map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt())
        .fold(0.0f64, f64::max)
        .max(1e-9);
    let mut best = (0.0, e0);
    for sign in [1.0, -1.0] {
        let (a, e) = line_minimum(shell, x, &phi, sign, size, e0);
        if e < best.1 {
            best = (a, e);
        }
    }
    if best.0 == 0.0 {
        return Ok(Crossing::Kept);
    }
    let moved: Vec<f64> = x
        .iter()
        .zip(&phi)
        .map(|(&xi, &p)| xi + best.0 * p)
        .collect();
    if !newton.admits_start(shell, &moved) {
        return Ok(Crossing::Kept);
    }
    x.copy_from_slice(&moved);
    Ok(Crossing::Switched {
        mu,
        amplitude: best.0,
        drop: e0 - best.1,
    })
}

/// The lowest energy along `x + a·sign·φ`, a > 0: amplitudes doubled from `1e-4·size` while
/// the energy falls (up to `size`), then one parabolic refinement on the last three.
/// Returns the signed amplitude and its energy (`(0, e0)` if no amplitude lowers it).
fn line_minimum(
    shell: &Shell,
    x: &[f64],
    phi: &[f64],
    sign: f64,
    size: f64,
    e0: f64,
) -> (f64, f64) {
    let mut trial = vec![0.0; x.len()];
    let mut energy_at = |a: f64| -> f64 {
        for ((t, &xi), &p) in trial.iter_mut().zip(x).zip(phi) {
            *t = xi + a * p;
        }
        shell
            .energy(&trial)
            .ok()
            .filter(|e| e.is_finite())
            .unwrap_or(f64::INFINITY)
    };
    // (amplitude, energy) of the last three samples, oldest first.
    let mut samples: Vec<(f64, f64)> = vec![(0.0, e0)];
    let mut a = 1e-4 * size;
    while a <= size {
        let e = energy_at(sign * a);
        samples.push((a, e));
        if e >= samples[samples.len() - 2].1 {
            break;
        }
        a *= 2.0;
    }
    let (mut best_a, mut best_e) = samples
        .iter()
        .copied()
        .min_by(|p, q| p.1.total_cmp(&q.1))
        .expect("one sample");
    let n = samples.len();
    if n >= 3 && best_a > 0.0 {
        let [(a0, f0), (a1, f1), (a2, f2)] = [samples[n - 3], samples[n - 2], samples[n - 1]];
        // Vertex of the parabola through the three samples.
        let num = (a1 - a0).powi(2) * (f1 - f2) - (a1 - a2).powi(2) * (f1 - f0);
        let den = (a1 - a0) * (f1 - f2) - (a1 - a2) * (f1 - f0);
        if den.abs() > 0.0 {
            let v = a1 - 0.5 * num / den;
            if v > a0 && v < a2 {
                let e = energy_at(sign * v);
                if e < best_e {
                    best_a = v;
                    best_e = e;
                }
            }
        }
    }
    (sign * best_a, best_e)
}
