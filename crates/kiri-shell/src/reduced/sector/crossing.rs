//! Where the n-fold symmetric state and the state that breaks its symmetry have equal
//! energy (λ_cross), on the cyclic mesh the sector tiles: the symmetric energy from the
//! sector model (it stays on the symmetric branch past its loss of stability), the broken
//! state from the whole disc, minimized from the symmetric state perturbed by a rim wave of
//! the harmonic that went unstable and followed down in the load from just past λ_bif.
//!
//! At a supercritical pitchfork the broken branch leaves the symmetric one at λ_bif with
//! lower energy, E_k0 − E_k ∝ (λ − λ_bif)², and does not exist below it: the two energies
//! are equal only at λ_bif. At a subcritical one the broken state persists below λ_bif and
//! its energy crosses the symmetric one somewhere there.

use serde::Serialize;

use super::critical::{SectorBranch, SectorCriticalError};
use crate::analysis::shape_metrics;
use crate::design::Design;
use crate::scene::Scene;
use crate::solve::newton::NewtonSolver;
use crate::stability::branches::{perturb, END_TOL};

/// Settings of the λ_cross search.
#[derive(Clone, Debug)]
pub struct CrossingSettings {
    /// Load step δ: the broken state is made at λ_bif + δ and followed down in steps of δ.
    pub step: f64,
    /// Amplitude of the rim-wave perturbation, as a fraction of R.
    pub amplitude: f64,
    /// Steps below λ_bif before giving up.
    pub max_steps: usize,
}

impl Default for CrossingSettings {
    fn default() -> Self {
        CrossingSettings {
            step: 0.01,
            amplitude: 0.05,
            max_steps: 10,
        }
    }
}

/// How the broken branch meets the symmetric one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CrossingKind {
    /// The broken state does not exist a step below λ_bif: λ_cross = λ_bif.
    Supercritical,
    /// The broken state persists below λ_bif and its energy crosses the symmetric one there.
    Subcritical,
}

/// The energy crossing of the symmetric and the broken branch.
#[derive(Clone, Debug, Serialize)]
pub struct EnergyCrossing {
    /// Load where E_k0 = E_k (λ or κ0).
    pub lambda_cross: f64,
    /// How the branches meet.
    pub kind: CrossingKind,
    /// Precision of `lambda_cross` (load units): λ_bif's for a supercritical pitchfork, the
    /// width of the bisected bracket (≤ 1e-4 relative) otherwise.
    pub precision: f64,
    /// Rim wavenumber of the broken state just past λ_bif.
    pub mode_k: usize,
    /// E_k0 − E_k at λ_bif + δ (kPa·mm³, > 0).
    pub energy_gap_above: f64,
}

/// Locates λ_cross of `design`'s `sectors`-fold symmetric branch, which loses stability at
/// `critical` (bracket `precision`) to the Bloch harmonic `harmonic` (≥ 2).
pub fn energy_crossing(
    design: &Design,
    sectors: usize,
    critical: f64,
    precision: f64,
    harmonic: usize,
    settings: &CrossingSettings,
) -> Result<EnergyCrossing, SectorCriticalError> {
    let fail = |m: String| SectorCriticalError::Unsupported(m);
    if harmonic < 2 {
        return Err(fail(format!(
            "the symmetric branch loses stability to harmonic {harmonic}, not to a rim wave"
        )));
    }
    let mut sb = SectorBranch::new(design, sectors, 0.02)?;
    let scene: Scene = sb.scene.clone();
    let rest = design.param_rest();
    let shell0 = scene.shell_at(rest)?;
    let flat = shell0.flat_state();
    let mut newton = NewtonSolver::new(&shell0, &scene.pins, design.solver().newton.clone())?;
    // The symmetric state at `lam` on the disc and its energy.
    let mut symmetric = |lam: f64| -> Result<(Vec<f64>, f64), SectorCriticalError> {
        sb.solve_at(lam)?;
        let y = sb
            .states
            .iter()
            .find(|(t, _)| *t == lam)
            .map(|(_, y)| y.clone())
            .ok_or_else(|| fail("internal: no solved state".into()))?;
        let x = sb.solver.map().replicate(&y);
        let e = scene
            .shell_at(lam)?
            .energy(&x)
            .map_err(|e| fail(e.to_string()))?;
        Ok((x, e))
    };
    let above = critical + settings.step;
    let (x0, e0) = symmetric(above)?;
    // The broken state past λ_bif: minimized from the symmetric state perturbed by rim
    // waves of amplitude ±A, 0.4 A and 2 A, the first that reaches a stable broken state.
    let good = |r: &Option<(f64, usize, usize)>| {
        r.is_some_and(|(e, negative, k)| k != 0 && negative == 0 && e < e0)
    };
    let mut x = x0.clone();
    let mut found = None;
    for a in [1.0, -1.0, 0.4, 2.0] {
        x = perturb(&scene, &x0, harmonic, a * settings.amplitude);
        found = minimize(&mut newton, &scene, &flat, above, &mut x);
        if good(&found) {
            break;
        }
    }
    let Some((e, _, mode_k)) = found.filter(|_| good(&found)) else {
        return Err(fail(format!(
            "no stable state breaking the symmetry below the symmetric one at {above:.4} \
             (from the rim waves: {found:?} as (E, negative eigenvalues, mode))"
        )));
    };
    let energy_gap_above = e0 - e;
    let mut prev = (above, e - e0);
    // The broken state at `prev.0`, where each step down starts.
    let mut x_prev = x.clone();
    for i in 1..=settings.max_steps {
        let lam = critical - settings.step * i as f64;
        if lam <= rest {
            break;
        }
        let (_, e0) = symmetric(lam)?;
        let Some((e, negative, k)) = minimize(&mut newton, &scene, &flat, lam, &mut x) else {
            return Err(fail(format!(
                "the broken state did not converge at {lam:.4}"
            )));
        };
        let back = k == 0 || (e - e0).abs() <= 1e-9 * e0.abs();
        if back && i == 1 {
            return Ok(EnergyCrossing {
                lambda_cross: critical,
                kind: CrossingKind::Supercritical,
                precision,
                mode_k,
                energy_gap_above,
            });
        }
        let d = e - e0;
        if back || negative > 0 {
            // The broken branch ended (a fold, or it lost stability) between `lam` and the
            // previous load while still below the symmetric state: no crossing. The end is
            // bisected to END_TOL (relative): a load is on the branch when the minimizer
            // from the last broken state there reaches a stable broken state.
            let (mut lo, mut hi) = (prev.0, lam);
            let tol = END_TOL * lo.abs().max(hi.abs());
            while (lo - hi).abs() > tol {
                let mid = 0.5 * (lo + hi);
                let (_, e0_mid) = symmetric(mid)?;
                let mut y = x_prev.clone();
                let on = minimize(&mut newton, &scene, &flat, mid, &mut y).is_some_and(
                    |(e, negative, k)| {
                        k != 0 && negative == 0 && (e - e0_mid).abs() > 1e-9 * e0_mid.abs()
                    },
                );
                if on {
                    lo = mid;
                    x_prev = y;
                } else {
                    hi = mid;
                }
            }
            return Err(fail(format!(
                "subcritical: the broken state is lower than the symmetric one down to {lo:.5} \
                 and ends between {hi:.5} and it (bisected) without their energies crossing"
            )));
        }
        if d >= 0.0 {
            // ΔE changed sign between `lam` and the previous load: the bracket is bisected
            // to END_TOL (relative; the broken state minimized from the last one below the
            // symmetric state, a load where it is not reached counting as above), then
            // interpolated linearly.
            let (mut lo, mut d_lo) = prev;
            let (mut hi, mut d_hi) = (lam, d);
            let tol = END_TOL * lo.abs().max(hi.abs());
            while (lo - hi).abs() > tol {
                let mid = 0.5 * (lo + hi);
                let (_, e0_mid) = symmetric(mid)?;
                let mut y = x_prev.clone();
                match minimize(&mut newton, &scene, &flat, mid, &mut y) {
                    Some((e, 0, k)) if k != 0 && e < e0_mid => {
                        (lo, d_lo) = (mid, e - e0_mid);
                        x_prev = y;
                    }
                    Some((e, _, _)) => (hi, d_hi) = (mid, (e - e0_mid).max(0.0)),
                    None => (hi, d_hi) = (mid, 0.0),
                }
            }
            let lambda_cross = if d_hi > d_lo {
                lo + (hi - lo) * (-d_lo) / (d_hi - d_lo)
            } else {
                hi
            };
            return Ok(EnergyCrossing {
                lambda_cross,
                kind: CrossingKind::Subcritical,
                precision: (hi - lo).abs(),
                mode_k,
                energy_gap_above,
            });
        }
        prev = (lam, d);
        x_prev.copy_from_slice(&x);
    }
    Err(fail(format!(
        "the broken state is still below the symmetric one {} steps under λ_bif",
        settings.max_steps
    )))
}

/// Minimizes the whole disc from `x` at `lam`: its energy, negative eigenvalues and rim mode.
fn minimize(
    newton: &mut NewtonSolver,
    scene: &Scene,
    flat: &[f64],
    lam: f64,
    x: &mut [f64],
) -> Option<(f64, usize, usize)> {
    let shell = scene.shell_at(lam).ok()?;
    let g = newton.residual(&shell, flat).ok().filter(|g| *g > 0.0);
    let r = newton.solve(&shell, x, g).ok()?;
    let deformed: Vec<[f64; 3]> = (0..scene.mesh.vertices.len())
        .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
        .collect();
    let m = shape_metrics(
        &deformed,
        &scene.mesh.vertices,
        scene.center_vertex,
        &scene.rim,
        scene.size_mm,
    )
    .ok()?;
    Some((r.energy, r.inertia.negative, m.mode_k))
}
