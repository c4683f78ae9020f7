//! One run of the speed-vs-error benchmark (a design on one mesh, one thread, timed) and its
//! errors against the reference run of its series.

use anyhow::Result;
use kiri_adjoint::target_distance::{Alignment, IcpSettings, TargetDistance};
use kiri_mesh::TargetSurface;
use kiri_shell::design::Design;
use kiri_shell::forward::simulate;
use nalgebra::{Matrix3, Vector3};

use super::cpu::process_cpu_s;

/// What a converged run gives.
#[derive(Clone, Debug)]
pub struct Solved {
    /// Mesh faces.
    pub faces: usize,
    /// Degrees of freedom (positions and edge directors).
    pub dofs: usize,
    /// Newton iterations in all (continuation steps, coarse levels, a contact re-solve).
    pub newton_iterations: usize,
    /// Accepted continuation steps.
    pub continuation_steps: usize,
    /// Wall time of the solve, stability check included (s).
    pub wall_s: f64,
    /// Process CPU time of the solve (s).
    pub cpu_s: f64,
    /// Cup height (mm).
    pub height_mm: f64,
    /// Total elastic energy (kPa·mm³).
    pub energy: f64,
    /// No negative or zero eigenvalue.
    pub stable: bool,
    /// Rim wavenumber of the shape.
    pub mode_k: Option<usize>,
    /// Intersecting triangle pairs of the final shape.
    pub self_intersections: usize,
    /// The contact barrier was on for the final state.
    pub contact: bool,
    /// The shape in the canonical frame, as a surface to measure other runs against (mm).
    pub shape: TargetSurface,
    /// Two-way RMS distance to the case's target after rigid alignment (mm), if it has one.
    pub target_rms_mm: Option<f64>,
}

/// One mesh of one series: its edge and what came of it.
#[derive(Clone, Debug)]
pub struct MeshRun {
    /// Mesh edge (mm).
    pub edge_mm: f64,
    /// The solve, or why it failed.
    pub outcome: Result<Solved, String>,
}

/// Solves `design` on a mesh of edge `edge_mm` on one thread, timing wall and process CPU
/// time, and measures the result against `target` if given.
pub fn run_mesh(design: &Design, edge_mm: f64, target: Option<&TargetDistance>) -> MeshRun {
    let mut d = design.clone();
    d.mesh_mut().edge_mm = edge_mm;
    MeshRun {
        edge_mm,
        outcome: solve(&d, target).map_err(|e| format!("{e:#}")),
    }
}

fn solve(d: &Design, target: Option<&TargetDistance>) -> Result<Solved> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let cpu0 = process_cpu_s();
    let t0 = std::time::Instant::now();
    let sim = pool.install(|| simulate(d, &mut |_| {}))?;
    let wall_s = t0.elapsed().as_secs_f64();
    let cpu_s = process_cpu_s() - cpu0;
    let s = sim.summary();
    let canonical = sim.canonical_shape()?;
    let faces = sim.scene.mesh.faces.clone();
    let x: Vec<f64> = canonical.positions.iter().flatten().copied().collect();
    let n = canonical.positions.len();
    let target_rms_mm = target.map(|t| pool.install(|| t.align(&x, &faces, n).rms_mm));
    Ok(Solved {
        faces: s.faces,
        dofs: s.dofs,
        newton_iterations: s.newton_iterations,
        continuation_steps: s.continuation_steps,
        wall_s,
        cpu_s,
        height_mm: s.height_mm.unwrap_or(f64::NAN),
        energy: s.energy,
        stable: s.stable,
        mode_k: s.mode_k,
        self_intersections: s.self_intersections,
        contact: s.contact.enabled,
        shape: TargetSurface {
            vertices: canonical.positions,
            faces,
        },
        target_rms_mm,
    })
}

/// Errors of a run against its series' reference run.
#[derive(Clone, Copy, Debug)]
pub struct Errors {
    /// Relative cup-height error |H − H_ref| / |H_ref|.
    pub height_rel: f64,
    /// Two-way RMS distance between the shapes after rigid alignment (mm).
    pub shape_rms_mm: f64,
    /// Relative energy error |E − E_ref| / |E_ref|.
    pub energy_rel: f64,
}

/// Measures runs against `reference` (its shape's closest-point index built once).
pub struct Comparer {
    reference: Solved,
    distance: TargetDistance,
}

impl Comparer {
    /// A comparer against `reference`.
    pub fn new(reference: &Solved) -> Result<Comparer> {
        let mut distance = TargetDistance::new(reference.shape.clone())?;
        // An error measure needs D to a few digits, not to round-off: the design's
        // settings (relative decrease 1e-10) run the full 100 iterations on fine meshes.
        distance.settings = IcpSettings {
            max_iterations: 30,
            rel_tol: 1e-6,
            step_tol: 1e-6,
            ..IcpSettings::default()
        };
        Ok(Comparer {
            distance,
            reference: reference.clone(),
        })
    }

    /// The errors of `run` (the reference itself gives zeros). Both shapes are in the
    /// canonical frame, so the alignment starts from it (and from it turned upside down,
    /// for a nearly flat shape whose "up" a mesh may flip) rather than from the four
    /// principal-axes starts of [`TargetDistance::align`], which cost minutes on fine meshes.
    pub fn errors(&self, run: &Solved) -> Errors {
        let r = &self.reference;
        let x: Vec<f64> = run.shape.vertices.iter().flatten().copied().collect();
        let n = run.shape.vertices.len();
        let start = |rotation: Matrix3<f64>| Alignment {
            rotation,
            translation: Vector3::zeros(),
            value: f64::INFINITY,
            rms_mm: f64::INFINITY,
            max_mm: f64::INFINITY,
            iterations: 0,
            converged: false,
        };
        let flip = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
        let shape_rms_mm = [Matrix3::identity(), flip]
            .map(|rot| {
                self.distance
                    .align_from(&x, &run.shape.faces, n, Some(&start(rot)))
            })
            .into_iter()
            .min_by(|a, b| a.value.total_cmp(&b.value))
            .map(|a| a.rms_mm)
            .unwrap_or(f64::NAN);
        Errors {
            height_rel: relative(run.height_mm, r.height_mm),
            shape_rms_mm,
            energy_rel: relative(run.energy, r.energy),
        }
    }
}

/// |a − b| / |b|.
pub fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
