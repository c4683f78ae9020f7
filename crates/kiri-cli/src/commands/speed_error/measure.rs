//! One run of the speed-vs-error benchmark (a design on one mesh, one thread, timed) and its
//! errors against the reference run of its series.

use anyhow::Result;
use kiri_adjoint::target_distance::{Alignment, IcpSettings, TargetDistance};
use kiri_mesh::TargetSurface;
use kiri_shell::design::Design;
use kiri_shell::forward::{simulate, Simulation};
use kiri_shell::reduced::axisym::Axisym;
use kiri_shell::reduced::fourier::{harmonic_stability, DEFAULT_HARMONICS};
use kiri_shell::reduced::sector::simulate::simulate_sector;
use nalgebra::{Matrix3, Vector3};

use super::cases::SeriesModel;
use super::cpu::process_cpu_s;

/// Angular segments of the surface of revolution an axisymmetric run is compared as (the
/// chord's sagitta at R = 20 mm is 1.5e-3 mm).
const SEGMENTS: usize = 256;
/// Meridian samples per element of that surface (its rings follow the Hermite interpolant).
const PER_ELEMENT: usize = 4;

/// What a converged run gives.
#[derive(Clone, Debug)]
pub struct Solved {
    /// Mesh faces (of the whole disc; 0 for the axisymmetric model).
    pub faces: usize,
    /// Meridian elements of the axisymmetric model (`None` for a surface mesh).
    pub elements: Option<usize>,
    /// Degrees of freedom solved for (positions and edge directors of the whole disc; of one
    /// sector for the sector model; of the meridian for the axisymmetric one).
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

/// Solves `design` with `model` on a mesh of edge `edge_mm` on one thread, timing wall and
/// process CPU time, and measures the result against `target` if given.
pub fn run_mesh(
    design: &Design,
    model: SeriesModel,
    edge_mm: f64,
    target: Option<&TargetDistance>,
) -> MeshRun {
    let mut d = design.clone();
    d.mesh_mut().edge_mm = edge_mm;
    MeshRun {
        edge_mm,
        outcome: solve(&d, model, target).map_err(|e| format!("{e:#}")),
    }
}

fn solve(d: &Design, model: SeriesModel, target: Option<&TargetDistance>) -> Result<Solved> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let cpu0 = process_cpu_s();
    let t0 = std::time::Instant::now();
    let mut solved = match model {
        SeriesModel::Full => {
            let sim = pool.install(|| simulate(d, &mut |_| {}))?;
            let s = sim.summary();
            let mut v = surface_run(&sim)?;
            v.stable = s.stable;
            v
        }
        SeriesModel::Sector => {
            let (sim, info) = pool.install(|| simulate_sector(d))?;
            let mut v = surface_run(&sim)?;
            v.dofs = info.sector_free_dofs;
            v.newton_iterations = info.newton_iterations;
            v.stable =
                sim.summary().diagnosis.is_none() && info.harmonics.iter().all(|h| h.negative == 0);
            v
        }
        SeriesModel::Axisym => {
            pool.install(|| axisym_run(d, edge_elements(d, d.mesh().edge_mm)))?
        }
    };
    solved.wall_s = t0.elapsed().as_secs_f64();
    solved.cpu_s = process_cpu_s() - cpu0;
    solved.target_rms_mm = target.map(|t| {
        let x: Vec<f64> = solved.shape.vertices.iter().flatten().copied().collect();
        let n = solved.shape.vertices.len();
        pool.install(|| t.align(&x, &solved.shape.faces, n).rms_mm)
    });
    Ok(solved)
}

/// Meridian elements of the axisymmetric model standing for mesh edge `edge_mm`: ⌈R / edge⌉,
/// at least 4.
pub fn edge_elements(d: &Design, edge_mm: f64) -> usize {
    let radius = super::cases::design_radius_mm(d);
    ((radius / edge_mm).ceil() as usize).max(4)
}

/// The figures of a solved surface run (full or sector), timings left to the caller.
fn surface_run(sim: &Simulation) -> Result<Solved> {
    let s = sim.summary();
    let canonical = sim.canonical_shape()?;
    Ok(Solved {
        faces: s.faces,
        elements: None,
        dofs: s.dofs,
        newton_iterations: s.newton_iterations,
        continuation_steps: s.continuation_steps,
        wall_s: 0.0,
        cpu_s: 0.0,
        height_mm: s.height_mm.unwrap_or(f64::NAN),
        energy: s.energy,
        stable: s.stable,
        mode_k: s.mode_k,
        self_intersections: s.self_intersections,
        contact: s.contact.enabled,
        shape: TargetSurface {
            vertices: canonical.positions,
            faces: sim.scene.mesh.faces.clone(),
        },
        target_rms_mm: None,
    })
}

/// The axisymmetric model with `elements` meridian elements: its equilibrium, stability
/// against k = 0 and the harmonics k = 2..6, and its surface of revolution in the canonical
/// frame.
fn axisym_run(d: &Design, elements: usize) -> Result<Solved> {
    let model = Axisym::new(d, elements, 1.0)?;
    let state = model.solve()?;
    let harmonics = harmonic_stability(&model, &state, DEFAULT_HARMONICS);
    let unstable = (!state.axisym_stable)
        .then_some(0)
        .or_else(|| harmonics.iter().find(|h| !h.stable).map(|h| h.k));
    let (vertices, faces) = model.revolve_canonical(&state, SEGMENTS, PER_ELEMENT);
    Ok(Solved {
        faces: 0,
        elements: Some(elements),
        dofs: model.free_dofs(),
        newton_iterations: state.newton_iterations,
        continuation_steps: state.continuation_steps,
        wall_s: 0.0,
        cpu_s: 0.0,
        height_mm: state.height_mm(),
        energy: state.energy,
        stable: unstable.is_none(),
        mode_k: Some(unstable.unwrap_or(0)),
        self_intersections: 0,
        contact: false,
        shape: TargetSurface { vertices, faces },
        target_rms_mm: None,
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

#[cfg(test)]
mod tests {
    use super::*;

    fn design(rel: &str) -> Design {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        Design::load(&root.join(rel)).unwrap()
    }

    /// The reduced models' runs are measured against a full-disc run in the same frame: on
    /// the uniform disc the axisymmetric run (converged: fourth order in its elements) is
    /// within the 2 mm full mesh's own discretization error of it (H 0.57%, shape RMS
    /// 0.023 mm against the 0.35 mm mesh in results/speed_vs_error.md); on the paper disc at
    /// λ = 1.05 (ten-fold symmetric) the sector run on its cyclic mesh is within the same
    /// mesh size's error of the full disc's run.
    #[test]
    fn reduced_runs_agree_with_the_full_disc_in_the_same_frame() {
        let uniform = design(super::super::cases::UNIFORM_DISC);
        let full = run_mesh(&uniform, SeriesModel::Full, 2.0, None)
            .outcome
            .unwrap();
        let axi = run_mesh(&uniform, SeriesModel::Axisym, 2.0, None)
            .outcome
            .unwrap();
        assert_eq!(axi.elements, Some(10));
        assert!(axi.stable && axi.mode_k == Some(0));
        let e = Comparer::new(&full).unwrap().errors(&axi);
        eprintln!("axisym vs full: {e:?}");
        assert!(e.height_rel < 1e-2 && e.energy_rel < 1e-2, "{e:?}");
        assert!(e.shape_rms_mm < 0.05, "{e:?}");

        let mut kirigami = design(super::super::cases::PAPER_KIRIGAMI);
        kirigami.set_param(1.05);
        let full = run_mesh(&kirigami, SeriesModel::Full, 2.0, None)
            .outcome
            .unwrap();
        let sector = run_mesh(&kirigami, SeriesModel::Sector, 2.0, None)
            .outcome
            .unwrap();
        assert!(full.stable && sector.stable);
        assert!(
            sector.dofs * 5 < full.dofs,
            "{} vs {}",
            sector.dofs,
            full.dofs
        );
        let e = Comparer::new(&full).unwrap().errors(&sector);
        eprintln!("sector vs full: {e:?}");
        assert!(e.height_rel < 1e-2 && e.energy_rel < 1e-2, "{e:?}");
        assert!(e.shape_rms_mm < 0.05, "{e:?}");
    }
}
