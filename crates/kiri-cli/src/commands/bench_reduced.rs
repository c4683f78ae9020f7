//! The `bench --reduced-only` set: uncut-disc `simulate` with the axisymmetric model (the
//! work `--model auto` does: the 32- and 16-element solves and the k = 2..6 stability tests)
//! against the full shell on three meshes, heights side by side.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use kiri_shell::design::Design;
use kiri_shell::reduced::select::run_axisym;

use super::bench::run_one;

/// Runs of the axisymmetric model per case; the table reports the fastest.
const AXISYM_RUNS: usize = 5;

fn paper_uncut(lambda: f64, edge: f64) -> Design {
    serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":{lambda},
            "mesh":{{"edge_mm":{edge}}}}}"#
    ))
    .expect("built-in design")
}

fn uniform(kappa0: f64, edge: f64) -> Design {
    serde_json::from_str(&format!(
        r#"{{"kind":"uniform","domain":{{"disc":{{"radius_mm":20}}}},
            "layer":{{"thickness_mm":2.1,"youngs_kpa":300,"poisson":0.45}},
            "kappa0_per_mm":{kappa0},"mesh":{{"edge_mm":{edge}}}}}"#
    ))
    .expect("built-in design")
}

/// A benchmark case: scene, load, and the design on a mesh of a given edge (mm).
type Case = (String, String, Box<dyn Fn(f64) -> Design>);

/// Writes the section into `md`.
pub fn reduced_section(md: &mut String, out: &Path) -> Result<()> {
    writeln!(md, "# Reduced models: uncut discs, axisymmetric vs full\n")?;
    writeln!(
        md,
        "Regenerate: `kiri-design bench --reduced-only --out {}` (one thread, this machine; \
         numbers vary with load — compare ratios within one run).\n",
        out.display()
    )?;
    writeln!(
        md,
        "Axisymmetric: what `simulate --model auto` runs on an uncut disc — 32 cubic Hermite \
         meridian elements, the 16-element solve for the error estimate, and the stability \
         tests against k = 2..6 — fastest of {AXISYM_RUNS} runs. Full: the discrete shell \
         (default solver, mesh sequencing on), one run per mesh. Both neo-Hookean. \
         \"ΔH\": full minus axisymmetric height, relative. \"speed-up\": full time over \
         axisymmetric time.\n"
    )?;
    writeln!(
        md,
        "| scene | load | axisym H (mm) | axisym stable (k = 0, 2..6) | axisym est. error | axisym (s) | full edge (mm) | faces | full H (mm) | ΔH | full (s) | speed-up |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|")?;
    let cases: Vec<Case> = vec![
        (
            "paper-vhb uncut, R = 20".into(),
            "λ = 1.01".into(),
            Box::new(|e| paper_uncut(1.01, e)),
        ),
        (
            "paper-vhb uncut, R = 20".into(),
            "λ = 1.02".into(),
            Box::new(|e| paper_uncut(1.02, e)),
        ),
        (
            "paper-vhb uncut, R = 20".into(),
            "λ = 1.03".into(),
            Box::new(|e| paper_uncut(1.03, e)),
        ),
        (
            "uniform, R = 20, h = 2.1, ν = 0.45".into(),
            "κ0 = 0.01".into(),
            Box::new(|e| uniform(0.01, e)),
        ),
    ];
    for (scene, load, make) in &cases {
        eprintln!("{scene}, {load}: axisymmetric ...");
        let mut best = run_axisym(&make(1.0))?;
        for _ in 1..AXISYM_RUNS {
            let again = run_axisym(&make(1.0))?;
            if again.wall_s < best.wall_s {
                best = again;
            }
        }
        let ha = best.state.height_mm();
        for edge in [1.0, 0.7, 0.5] {
            eprintln!("{scene}, {load}: full, edge {edge} mm ...");
            let sim = run_one(&make(edge), true)?;
            let s = sim.summary();
            let hf = s.height_mm.unwrap_or(f64::NAN);
            writeln!(
                md,
                "| {scene} | {load} | {ha:.6} | {} | {:.1e} | {:.4} | {edge} | {} | {hf:.6} | {:+.3}% | {:.3} | {:.0}× |",
                best.stable(),
                best.estimated_relative_error,
                best.wall_s,
                s.faces,
                100.0 * (hf / ha - 1.0),
                s.wall_s,
                s.wall_s / best.wall_s
            )?;
        }
    }
    Ok(())
}

/// The paper's kirigami pattern (n_c = 10, dθ = 0.1, r̄ = 0.4) at `lambda` on a mesh of
/// `edge` (mm).
fn paper_kirigami(lambda: f64, edge: f64) -> Design {
    serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb",
            "pattern":{{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4}},"lambda":{lambda},
            "mesh":{{"edge_mm":{edge}}}}}"#
    ))
    .expect("built-in design")
}

/// The full shell's equilibrium at `lambda` on the scene's mesh by continuation from flat
/// (steps of at most 0.02): energy (kPa·mm³) and wall time (s).
fn full_equilibrium(scene: &kiri_shell::scene::Scene, lambda: f64) -> Result<(f64, f64)> {
    use kiri_shell::solve::continuation::{continue_to, ContinuationSettings};
    use kiri_shell::solve::newton::NewtonSolver;
    let t = std::time::Instant::now();
    let shell0 = scene.shell_at(1.0)?;
    let mut newton = NewtonSolver::new(&shell0, &scene.pins, scene.design.solver().newton.clone())?;
    let mut x = shell0.flat_state();
    let settings = ContinuationSettings {
        max_step: Some(0.02),
        ..Default::default()
    };
    let shell_at = |p: f64| scene.shell_at(p).expect("validated load");
    continue_to(
        &mut newton,
        &settings,
        "lambda",
        1.0,
        lambda,
        &mut x,
        &shell_at,
        &|s, n| n.residual(s, &s.flat_state()).ok(),
        &mut |_| {},
    )?;
    let energy = scene.shell_at(lambda)?.energy(&x)?;
    Ok((energy, t.elapsed().as_secs_f64()))
}

/// Writes the sector-model section into `md`: the paper's kirigami disc on cyclic meshes,
/// the symmetric equilibrium and the critical load by the sector model (with Bloch-wave
/// stability) against the full shell on the same mesh.
pub fn sector_section(md: &mut String, out: &Path) -> Result<()> {
    use kiri_shell::reduced::sector::critical::{
        sector_critical, SectorBranch, SectorCriticalSettings,
    };
    use kiri_shell::stability::critical::{find_critical_on, CriticalSettings};
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    writeln!(
        md,
        "# Reduced models: n-fold kirigami, one sector vs full disc\n"
    )?;
    writeln!(
        md,
        "Regenerate: `kiri-design bench --sector-only --out {}` (one thread, this machine).\n",
        out.display()
    )?;
    writeln!(
        md,
        "The paper's pattern (paper-vhb, R = 20 mm, n_c = 10, dθ = 0.1, r̄ = 0.4, \
         neo-Hookean) on a cyclic mesh (ten rotated copies of one meshed sector); both models \
         on that same mesh. Equilibrium at λ = 1.05: continuation from flat in steps of at \
         most 0.02, both to the full solver's tolerance (gradient 1e-8 of the flat state's); \
         the sector time includes building its cyclic scene and solvers and the stability \
         verdict (the LDLᵀ inertia of every harmonic's pinned Bloch matrix), the full time \
         the continuation with its final inertia. Critical λ: sector = first load where a \
         harmonic k = 0..5 of the pinned Bloch matrices has a negative eigenvalue (march \
         0.01, bisection to 1e-6, LDLᵀ inertia only); full = `find_critical` (step 0.005, tolerance \
         1e-4). \"ΔE\": relative energy difference.\n"
    )?;
    writeln!(
        md,
        "| edge (mm) | faces (sector) | E sector×10 (kPa·mm³) | ΔE | sector (s) | full (s) | speed-up | λc sector (k) | sector (s) | λc full (k) | full (s) | Δλc | speed-up |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|")?;
    for edge in [1.5, 1.0, 0.7] {
        eprintln!("sector vs full, edge {edge} mm ...");
        let d = paper_kirigami(1.05, edge);
        let row = pool.install(|| -> Result<String> {
            let t = std::time::Instant::now();
            let mut branch = SectorBranch::new(&d, 10, 0.02)?;
            branch.solve_at(1.05)?;
            // The stability verdict (the full solve reports its Hessian's inertia too).
            let stable = branch.inertias()?.iter().all(|i| i.negative == 0);
            let t_sector = t.elapsed().as_secs_f64();
            let energy = branch.sample_inertia(1.05)?.energy;
            let (e_full, t_full) = full_equilibrium(&branch.scene, 1.05)?;
            let sc = sector_critical(
                &d,
                10,
                &SectorCriticalSettings {
                    step: 0.01,
                    tol: 1e-6,
                    max_param: 1.3,
                },
            )?;
            let settings = CriticalSettings {
                step: Some(0.005),
                max_param: 1.3,
                ..Default::default()
            };
            let fc = find_critical_on(
                &branch.scene,
                &settings,
                std::time::Instant::now(),
                &mut |_| {},
            )?;
            Ok(format!(
                "| {edge} | {} ({}) | {:.8} | {:.1e} | {t_sector:.3}{} | {t_full:.3} | {:.0}× | {:.6} ({}) | {:.3} | {:.6} ({}) | {:.3} | {:+.1e} | {:.0}× |",
                branch.scene.mesh.faces.len(),
                branch.solver.map().faces,
                energy,
                energy / e_full - 1.0,
                if stable { "" } else { " (unstable)" },
                t_full / t_sector,
                sc.critical,
                sc.harmonic,
                sc.wall_s,
                fc.critical,
                fc.mode_k,
                fc.wall_s,
                sc.critical - fc.critical,
                fc.wall_s / sc.wall_s
            ))
        })?;
        writeln!(md, "{row}")?;
    }
    Ok(())
}
