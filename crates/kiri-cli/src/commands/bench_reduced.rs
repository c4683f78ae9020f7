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
