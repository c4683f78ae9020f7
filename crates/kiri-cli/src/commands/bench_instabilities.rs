//! `bench --set instabilities`: the forward solves that cross a loss of symmetry (kirigami
//! discs at edge 1 mm with neo-Hookean layers, and the buckled uniform disc at 0.62 mm), each
//! from flat on one thread, then a warm start at a 1% larger load. Reports Newton
//! iterations over every solve (rejected ones included), steps, the final state, and the
//! warm start's iterations and verdict.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use kiri_mesh::write_atomic;
use kiri_shell::design::Design;
use kiri_shell::forward::simulate;
use kiri_shell::warm_start::{resolve_from, WarmStartSettings};

/// The set: a label and the design file under `targets/designs/instabilities/`.
const DESIGNS: &[(&str, &str)] = &[
    (
        "paper disc 10, 0.1, 0.4, λ 1.2",
        include_str!("../../../../targets/designs/instabilities/paper-10-0.1-0.4-1.2.json"),
    ),
    (
        "20, 0.113, 0.3, λ 1.14",
        include_str!("../../../../targets/designs/instabilities/kirigami-20-0.113-0.3-1.14.json"),
    ),
    (
        "20, 0.113, 0.3, λ 1.18",
        include_str!("../../../../targets/designs/instabilities/kirigami-20-0.113-0.3-1.18.json"),
    ),
    (
        "16, 0.14, 0.3, λ 1.12",
        include_str!("../../../../targets/designs/instabilities/kirigami-16-0.14-0.3-1.12.json"),
    ),
    (
        "30, 0.075, 0.25, λ 1.14",
        include_str!("../../../../targets/designs/instabilities/kirigami-30-0.075-0.25-1.14.json"),
    ),
    (
        "uniform disc κ0R = 1.5",
        include_str!("../../../../targets/designs/instabilities/uniform-buckled-k1.5.json"),
    ),
];

/// Runs the set and writes the Markdown report to `out`; `command` is the line that
/// regenerates it.
pub fn run(out: &Path, command: &str) -> Result<()> {
    let mut md = String::new();
    writeln!(md, "# Continuation through instabilities\n")?;
    writeln!(
        md,
        "Regenerate: `{command}` (one thread; designs in `targets/designs/instabilities/`: \
         kirigami discs at edge 1 mm with neo-Hookean layers, the uniform disc at 0.62 mm). \
         Newton iterations count every solve, rejected ones included; the uniform disc's \
         fine-mesh iterations come after its coarse level's. Wall times depend on the \
         machine's load; iterations do not. \"In rejected solves\", \"in coarse levels\" and \
         \"accounted\" are shares of the run's `wall_s` from summary.json's `timings` \
         (`rejected_s`, `coarse_levels_s`, `accounted_s`: the sum of every timed phase). \
         \"Halved at crossings\": steps shortened before any solve because the Hessian at \
         their prediction had several negative eigenvalues; \"switches\": steps started \
         from the prediction moved along its one negative-curvature eigenvector.\n"
    )?;
    writeln!(
        md,
        "| design (n_c, dθ, r̄, λ) | faces | Newton it. | coarse it. | steps | rejected | halved at crossings | switches | snap-throughs | wall s | in rejected solves | in coarse levels | accounted | energy kPa·mm³ | stable | k | H mm | warm start +1%: it. | outcome | wall s |"
    )?;
    writeln!(
        md,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    )?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    // (iterations + coarse iterations, energy) of each design with the default settings.
    let mut defaults = Vec::new();
    for (name, json) in DESIGNS {
        eprintln!("{name} ...");
        let d: Design = serde_json::from_str(json).context("built-in design")?;
        let t0 = Instant::now();
        let sim = pool.install(|| simulate(&d, &mut |_| {}))?;
        let wall = t0.elapsed().as_secs_f64();
        let s = sim.summary();
        let p_new = d.param_rest() + 1.01 * (d.param() - d.param_rest());
        let t1 = Instant::now();
        let warm =
            pool.install(|| resolve_from(&sim.scene, p_new, &sim, &WarmStartSettings::default()))?;
        let warm_wall = t1.elapsed().as_secs_f64();
        defaults.push((
            s.newton_iterations
                + s.sequencing
                    .as_ref()
                    .map_or(0, |q| q.coarse_newton_iterations),
            s.energy,
        ));
        writeln!(
            md,
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {wall:.2} | {:.0}% | {:.0}% | {:.1}% | {:.9e} | {} | {} | {:.4} | {} | {:?} | {warm_wall:.2} |",
            s.faces,
            s.newton_iterations,
            s.sequencing.as_ref().map_or(0, |q| q.coarse_newton_iterations),
            s.continuation_steps,
            s.rejected_steps,
            s.halved_at_crossings,
            s.branch_switches,
            s.snap_throughs,
            100.0 * s.timings.rejected_s / s.wall_s,
            100.0 * s.timings.coarse_levels_s / s.wall_s,
            100.0 * s.timings.accounted_s / s.wall_s,
            s.energy,
            s.stable,
            s.mode_k.unwrap_or(0),
            s.height_mm.unwrap_or(f64::NAN),
            warm.warm_iterations,
            warm.outcome,
        )?;
    }
    writeln!(
        md,
        "\nWarm start: `kiri_shell::warm_start::resolve_from` from the equilibrium at the \
         design's load to 1 + 1.01·(λ − 1) (1.01·κ0 for the uniform disc); \"it.\" are its \
         Newton iterations, \"outcome\" whether it stayed on the branch (same inertia, rim mode \
         and continuous energy) or fell back to continuation from flat."
    )?;
    writeln!(
        md,
        "\n## With the secant predictor\n\nThe same runs with `solver.continuation.predictor: \
         \"secant\"` (each step after the first starts from the secant through the last two \
         equilibria instead of the path's tangent `dx/dλ = −H⁻¹ ∂g/∂λ`). \"All it.\" adds the \
         coarse levels' iterations; \"ΔE\" is the final energy minus the default's \
         (relative).\n"
    )?;
    writeln!(
        md,
        "| design (n_c, dθ, r̄, λ) | Newton it. | coarse it. | all it. (default) | rejected | wall s | energy kPa·mm³ | ΔE | stable | k | warm start +1%: it. |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|")?;
    for ((name, json), (it0, e0)) in DESIGNS.iter().zip(&defaults) {
        eprintln!("{name} (secant predictor) ...");
        let mut d: Design = serde_json::from_str(json).context("built-in design")?;
        d.solver_mut().continuation.predictor = kiri_shell::solve::continuation::Predictor::Secant;
        let t0 = Instant::now();
        let sim = pool.install(|| simulate(&d, &mut |_| {}))?;
        let wall = t0.elapsed().as_secs_f64();
        let s = sim.summary();
        let p_new = d.param_rest() + 1.01 * (d.param() - d.param_rest());
        let warm =
            pool.install(|| resolve_from(&sim.scene, p_new, &sim, &WarmStartSettings::default()))?;
        let coarse = s
            .sequencing
            .as_ref()
            .map_or(0, |q| q.coarse_newton_iterations);
        writeln!(
            md,
            "| {name} | {} | {coarse} | {} ({it0}) | {} | {wall:.2} | {:.9e} | {:+.1e} | {} | {} | {} |",
            s.newton_iterations,
            s.newton_iterations + coarse,
            s.rejected_steps,
            s.energy,
            (s.energy - e0) / e0.abs(),
            s.stable,
            s.mode_k.unwrap_or(0),
            warm.warm_iterations,
        )?;
    }
    write_atomic(out, md.as_bytes()).with_context(|| format!("writing {}", out.display()))?;
    super::output::print_stdout(&md)
}
