//! `simulate --model sector`: the n-fold symmetric equilibrium of a kirigami design at its
//! load by the sector model, its Bloch-wave stability, and the state repeated over the
//! whole cyclic mesh as a [`Simulation`] (so every output the full model writes is written
//! the same way).

use std::time::Instant;

use serde::Serialize;

use super::critical::{sectors_of, SectorBranch, SectorCriticalError};
use crate::analysis::shape_metrics;
use crate::design::Design;
use crate::forward::{check_self_intersection, Simulation};
use crate::solve::continuation::{ContinuationReport, ContinuationStep};
use crate::solve::linear::Inertia;
use crate::solve::newton::{NewtonReport, NewtonTimings};

/// What the sector model adds to a run's summary (`summary.json`'s `sector`).
#[derive(Clone, Debug, Serialize)]
pub struct SectorRunInfo {
    /// Number of sectors n.
    pub sectors: usize,
    /// Faces of one sector (the disc mesh has n × as many).
    pub sector_faces: usize,
    /// Free DOFs of the sector solve (harmonic 0, pinned).
    pub sector_free_dofs: usize,
    /// Per harmonic `k = 0..=n/2`: the lowest pinned Bloch eigenvalue
    /// (kPa·mm³ per unit DOF²) and its negative-eigenvalue count (for `0 < k < n/2`,
    /// harmonics `k` and `n − k` together).
    pub harmonics: Vec<HarmonicInfo>,
    /// Newton iterations of the continuation from flat.
    pub newton_iterations: usize,
}

/// One harmonic's stability at the solved state.
#[derive(Clone, Debug, Serialize)]
pub struct HarmonicInfo {
    /// Harmonic number k.
    pub k: usize,
    /// Lowest eigenvalue of its pinned matrix.
    pub lowest_eigenvalue: f64,
    /// Negative eigenvalues it contributes to the disc's pinned Hessian.
    pub negative: usize,
}

/// Solves `design` (a bilayer with n_c ≥ 3 cuts) with the sector model at its load.
pub fn simulate_sector(
    design: &Design,
) -> Result<(Simulation, SectorRunInfo), SectorCriticalError> {
    let start = Instant::now();
    let n = match design {
        Design::Bilayer(b) if b.pattern.n_c > 0 => {
            sectors_of(design, 0).map_err(SectorCriticalError::Unsupported)?
        }
        _ => {
            return Err(SectorCriticalError::Unsupported(format!(
                "the sector model needs a kirigami design with n_c ≥ 3 cuts{}",
                match design {
                    Design::Bilayer(_) => " (this disc is uncut: use --model axisym or auto)",
                    Design::Uniform(_) => " (this is a uniform layer)",
                }
            )))
        }
    };
    let param = design.param();
    let mut branch = SectorBranch::new(design, n, 0.02)?;
    let (report, iterations) = branch.solve_at(param)?;
    let sample = branch.sample(param)?;
    let inertias = branch.inertias()?;
    let map = branch.solver.map().clone();
    let y = branch
        .states
        .iter()
        .find(|(t, _)| *t == param)
        .map(|(_, y)| y.clone())
        .ok_or_else(|| SectorCriticalError::Unsupported("internal: no solved state".into()))?;
    let scene = branch.scene;
    let shell = scene.shell_at(param)?;
    let x = map.replicate(&y);
    let energy = shell
        .energy(&x)
        .map_err(super::newton::SectorSolveError::from)?;
    let inertia = inertias.iter().fold(Inertia::default(), |a, b| Inertia {
        negative: a.negative + b.negative,
        zero: a.zero + b.zero,
        positive: a.positive + b.positive,
    });
    let deformed: Vec<[f64; 3]> = (0..scene.mesh.vertices.len())
        .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
        .collect();
    let metrics = shape_metrics(
        &deformed,
        &scene.mesh.vertices,
        scene.center_vertex,
        &scene.rim,
        scene.size_mm,
    )
    .map_err(|e| SectorCriticalError::Unsupported(format!("shape metrics: {e}")))?;
    let self_intersection = check_self_intersection(&scene, &x);
    let scale = (n as f64).sqrt();
    let last = NewtonReport {
        iterations: report.iterations,
        factorizations: 0,
        pcg_steps: 0,
        // The disc's free gradient norm is √n times the sector's on a symmetric state.
        residual: report.residual * scale,
        residual_reference: f64::NAN,
        energy,
        inertia,
        timings: NewtonTimings::default(),
    };
    let continuation = ContinuationReport {
        steps: vec![ContinuationStep {
            param,
            iterations: report.iterations,
            energy,
            negative_eigenvalues: inertia.negative,
            faces: scene.mesh.faces.len(),
        }],
        rejected_steps: 0,
        jumps: 0,
        switches: 0,
        halved_at_crossings: 0,
        total_iterations: iterations,
        last,
        timings: NewtonTimings::default(),
        rejected_s: 0.0,
        steps_s: 0.0,
    };
    let info = SectorRunInfo {
        sectors: n,
        sector_faces: map.faces,
        sector_free_dofs: branch.solver.n_free(),
        harmonics: sample
            .lowest
            .iter()
            .zip(&inertias)
            .enumerate()
            .map(|(k, (&l, i))| HarmonicInfo {
                k,
                lowest_eigenvalue: l,
                negative: i.negative,
            })
            .collect(),
        newton_iterations: iterations,
    };
    let free_dofs = info.sector_free_dofs;
    Ok((
        Simulation {
            phases: crate::forward::PhaseTimings::default(),
            scene,
            shell,
            x,
            continuation,
            metrics: Some(metrics),
            inertia,
            wall_s: start.elapsed().as_secs_f64(),
            free_dofs,
            sequencing: None,
            self_intersection,
            contact: None,
            contact_auto_after_pairs: None,
        },
        info,
    ))
}
