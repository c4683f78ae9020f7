//! `kiri-design bench`: forward-solver benchmark. Times the uniform disc (R = 20 mm,
//! h = 2.1 mm, E = 300 kPa, ν = 0.45, κ0 = 0.025/mm) at about 1k, 4k and 8k faces and the
//! paper's kirigami disc (paper-vhb, n_c = 10, r̄ = 0.4, dθ = 0.1) at λ = 1.05, 1.15, 1.25
//! with St Venant–Kirchhoff and with neo-Hookean layers, one thread, and writes a Markdown
//! report. Other sets: `--set adjoint` (the adjoint-gradient cost), `--set
//! speed-vs-error` (error against a converged reference vs time over meshes and model
//! options; [`super::speed_error`]), `--set model-error` (its section comparing the shell's
//! layer laws with a 3D solid) and `--set instabilities` (solves through a loss of
//! symmetry, and warm starts; [`super::bench_instabilities`]).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use kiri_mesh::write_atomic;
use kiri_shell::design::Design;
use kiri_shell::forward::{simulate, Simulation};

/// Which benchmark to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BenchSet {
    /// Forward solver: times and iteration counts (`results/forward_benchmark.md`).
    Forward,
    /// Adjoint-gradient cost only (`results/adjoint_benchmark.md`; same as --adjoint-only).
    Adjoint,
    /// Error against a converged reference vs wall and CPU time, over mesh sizes and model
    /// options, with a log-log picture and a CSV beside the report
    /// (`results/speed_vs_error.md`; about 15 min of CPU; run from the repository root).
    SpeedVsError,
    /// Only the speed-vs-error report's "model error against a 3D solid" section: the
    /// uncut paper disc's cup height, axisymmetric Mooney–Rivlin solid against the shell's
    /// layer laws over λ (`results/model_error.md`; a few minutes of CPU).
    ModelError,
    /// Forward solves through a loss of symmetry (kirigami discs, the buckled uniform
    /// disc) and warm starts (`results/continuation_benchmark.md`; about 3 min of CPU).
    Instabilities,
    /// Two strips pressed together, held by contact alone, against one strip
    /// (`results/contact/stack.md`; about a minute).
    ContactStack,
}

/// Forward-solver benchmark (build with --release). Single-threaded; writes a Markdown table.
#[derive(Args)]
pub struct BenchArgs {
    /// Report file to write (the committed copies are regenerated with `--out
    /// results/forward_benchmark.md`, `--set adjoint --out results/adjoint_benchmark.md`,
    /// `--set speed-vs-error --out results/speed_vs_error.md`, `--set model-error --out
    /// results/model_error.md` and `--set instabilities --out
    /// results/continuation_benchmark.md`).
    #[arg(long, default_value = "out/forward_benchmark.md")]
    pub out: PathBuf,
    /// Which benchmark.
    #[arg(long, value_enum, default_value_t = BenchSet::Forward)]
    pub set: BenchSet,
    /// With `--set speed-vs-error`: the uniform disc on three coarse meshes only (seconds;
    /// checks the machinery, not a result).
    #[arg(long)]
    pub quick: bool,
    /// Mesh edge length (mm) of the kirigami runs.
    #[arg(long, default_value_t = 0.62)]
    pub kirigami_edge_mm: f64,
    /// Skip the kirigami runs (uniform disc only).
    #[arg(long)]
    pub skip_kirigami: bool,
    /// Turn mesh sequencing off (every mesh solved from the flat state).
    #[arg(long)]
    pub no_sequencing: bool,
    /// Only the adjoint-gradient cost (e.g. `--out results/adjoint_benchmark.md`).
    #[arg(long)]
    pub adjoint_only: bool,
    /// Only the reduced-model set: uncut discs with the axisymmetric model (as `--model
    /// auto` runs it) against the full shell at equal answers (e.g. `--out
    /// results/reduced_benchmark.md`).
    #[arg(long)]
    pub reduced_only: bool,
    /// Only the sector-model set: the paper's kirigami disc with the one-sector model and
    /// Bloch-wave stability against the full shell on the same cyclic mesh (e.g. `--out
    /// results/sector_benchmark.md`).
    #[arg(long)]
    pub sector_only: bool,
}

/// The benchmark's uniform disc: St Venant–Kirchhoff, set explicitly (the solver was tuned
/// and its figures recorded on this law; the default is neo-Hookean).
fn uniform(edge: f64) -> Design {
    serde_json::from_str(&format!(
        r#"{{"kind":"uniform","material_law":"stvk","domain":{{"disc":{{"radius_mm":20}}}},
            "layer":{{"thickness_mm":2.1,"youngs_kpa":300,"poisson":0.45}},
            "kappa0_per_mm":0.025,"mesh":{{"edge_mm":{edge}}}}}"#
    ))
    .expect("built-in design")
}

fn kirigami(edge: f64, lambda: f64, law: &str) -> Design {
    serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb",
            "pattern":{{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4}},"lambda":{lambda},
            "material_law":"{law}","mesh":{{"edge_mm":{edge}}}}}"#
    ))
    .expect("built-in design")
}

fn seq(s: &kiri_shell::forward::Summary) -> String {
    match &s.sequencing {
        Some(q) => format!("{} ({})", q.levels, q.coarse_newton_iterations),
        None => "–".into(),
    }
}

pub(crate) fn run_one(d: &Design, sequencing: bool) -> Result<Simulation> {
    let mut d = d.clone();
    d.solver_mut().sequencing.enabled = sequencing;
    let d = &d;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    Ok(pool.install(|| simulate(d, &mut |_| {}))?)
}

/// Runs per uniform-disc mesh; the table reports the fastest.
const UNIFORM_RUNS: usize = 5;

/// Runs the benchmark.
pub fn run(a: BenchArgs) -> Result<()> {
    if let Some(dir) = a.out.parent() {
        super::output::prepare_out_dir(dir)?;
    }
    if a.quick && a.set != BenchSet::SpeedVsError {
        return Err(
            super::design::BadInput("--quick applies to --set speed-vs-error only".into()).into(),
        );
    }
    if a.set == BenchSet::Instabilities {
        let command = format!(
            "kiri-design bench --set instabilities --out {}",
            a.out.display()
        );
        return super::bench_instabilities::run(&a.out, &command);
    }
    if a.set == BenchSet::ContactStack {
        let command = format!(
            "kiri-design bench --set contact-stack --out {}",
            a.out.display()
        );
        return super::bench_contact_stack::run(&a.out, &command);
    }
    if a.set == BenchSet::ModelError {
        let command = format!(
            "kiri-design bench --set model-error --out {}",
            a.out.display()
        );
        return super::speed_error::model_error::run(&a.out, &command);
    }
    if a.set == BenchSet::SpeedVsError {
        let command = format!(
            "kiri-design bench --set speed-vs-error{} --out {}",
            if a.quick { " --quick" } else { "" },
            a.out.display()
        );
        return super::speed_error::run(&a.out, &command, std::path::Path::new("."), a.quick);
    }
    let mut md = String::new();
    if a.adjoint_only || a.set == BenchSet::Adjoint {
        writeln!(md, "# Adjoint-gradient benchmark\n")?;
        writeln!(
            md,
            "Regenerate: `kiri-design bench --adjoint-only --kirigami-edge-mm {} --out {}` (one thread).",
            a.kirigami_edge_mm,
            a.out.display()
        )?;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
        pool.install(|| adjoint_section(&mut md, a.kirigami_edge_mm))?;
        write_atomic(&a.out, md.as_bytes())
            .with_context(|| format!("writing {}", a.out.display()))?;
        return super::output::print_stdout(&md);
    }
    if a.sector_only {
        super::bench_reduced::sector_section(&mut md, &a.out)?;
        write_atomic(&a.out, md.as_bytes())
            .with_context(|| format!("writing {}", a.out.display()))?;
        return super::output::print_stdout(&md);
    }
    if a.reduced_only {
        super::bench_reduced::reduced_section(&mut md, &a.out)?;
        write_atomic(&a.out, md.as_bytes())
            .with_context(|| format!("writing {}", a.out.display()))?;
        return super::output::print_stdout(&md);
    }
    writeln!(md, "# Forward-solver benchmark\n")?;
    let mut flags = String::new();
    if a.kirigami_edge_mm != 0.62 {
        write!(flags, " --kirigami-edge-mm {}", a.kirigami_edge_mm)?;
    }
    if a.skip_kirigami {
        flags.push_str(" --skip-kirigami");
    }
    if a.no_sequencing {
        flags.push_str(" --no-sequencing");
    }
    writeln!(
        md,
        "Regenerate: `kiri-design bench{flags} --out {}` \
         (one thread, this machine; numbers vary with load — compare ratios within one run).\n",
        a.out.display()
    )?;
    let defaults = kiri_shell::design::SequencingSettings::default();
    writeln!(
        md,
        "Convergence: free-DOF gradient norm ≤ 1e-8 × that of the flat state at the target load (or the \
         round-off floor). \"Newton it.\" and the per-iteration times are on the finest mesh; meshes with \
         ≥ {} faces start from a coarser mesh's solution (mesh sequencing: recursively, each level {}× \
         coarser where that keeps ≥ {} faces, else {}× coarser; a cut design's level only while its edge \
         is ≤ {} narrowest gap widths), whose levels \
         and iterations are listed and included in the total time. \"PCG steps\": Newton iterations solved by \
         conjugate gradients preconditioned with a held factorization (no new factorization); \
         their iterations (one triangular solve and one sparse product each) count in \
         \"solve / it.\". Uniform-disc rows: the fastest of {UNIFORM_RUNS} runs \
         (identical work; the spread is load). Kirigami rows: one run each.\n",
        defaults.min_faces,
        defaults.wide_ratio,
        defaults.min_coarse_faces,
        defaults.ratio,
        defaults.max_edge_per_gap
    )?;
    writeln!(
        md,
        "## Uniform disc (R = 20 mm, h = 2.1 mm, E = 300 kPa, ν = 0.45, κ0 = 0.025/mm, St Venant–Kirchhoff)\n"
    )?;
    writeln!(
        md,
        "| edge (mm) | faces | DOFs | Newton it. | factorizations | PCG steps | coarse levels (it.) | total (s) | assembly / it. (ms) | factorization / it. (ms) | solve / it. (ms) | line search (s) | H (mm) |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|")?;
    for edge in [1.75, 0.87, 0.62] {
        eprintln!("uniform disc, edge {edge} mm ...");
        // Fastest of `UNIFORM_RUNS` runs (the work is deterministic; the spread is machine load).
        let mut sim = run_one(&uniform(edge), !a.no_sequencing)?;
        for _ in 1..UNIFORM_RUNS {
            let again = run_one(&uniform(edge), !a.no_sequencing)?;
            if again.wall_s < sim.wall_s {
                sim = again;
            }
        }
        let s = sim.summary();
        let it = s.newton_iterations.max(1) as f64;
        let t = s.timings;
        writeln!(
            md,
            "| {edge} | {} | {} | {} | {} | {} | {} | {:.3} | {:.1} | {:.1} | {:.1} | {:.3} | {:.4} |",
            s.faces,
            s.dofs,
            s.newton_iterations,
            sim.continuation.last.factorizations,
            sim.continuation.last.pcg_steps,
            seq(&s),
            s.wall_s,
            1e3 * t.assembly_s / it,
            1e3 * t.factorization_s / it,
            1e3 * t.solve_s / it,
            t.line_search_s,
            s.height_mm.unwrap_or(f64::NAN)
        )?;
    }
    ablation_section(&mut md, !a.no_sequencing)?;
    if !a.skip_kirigami {
        writeln!(
            md,
            "\n## Paper kirigami disc (paper-vhb, R = 20 mm, n_c = 10, r̄ = 0.4, dθ = 0.1, edge {} mm)\n\n\
             \"least layer det C\": squared area ratio of the most compressed layer point to its rest \
             state; below 1/3 St Venant–Kirchhoff layers are past their compressive peak.\n",
            a.kirigami_edge_mm
        )?;
        writeln!(
            md,
            "| layers | λ | faces | DOFs | continuation steps | rejected | snap-throughs | Newton it. | coarse levels (it.) | total (s) | H/R | mode k | stable | negative eigenvalues | max bending angle (rad) | least layer det C |"
        )?;
        writeln!(
            md,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        )?;
        for law in ["stvk", "neo_hookean"] {
            for lambda in [1.05, 1.15, 1.25] {
                eprintln!("kirigami disc, {law}, λ = {lambda} ...");
                match run_one(&kirigami(a.kirigami_edge_mm, lambda, law), !a.no_sequencing) {
                    Ok(sim) => {
                        let s = sim.summary();
                        writeln!(
                        md,
                        "| {law} | {lambda} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.4} | {} | {} | {} | {:.2} | {:.3} |",
                        s.faces,
                        s.dofs,
                        s.continuation_steps,
                        s.rejected_steps,
                        s.snap_throughs,
                        s.newton_iterations,
                        seq(&s),
                        s.wall_s,
                        s.height_over_size.unwrap_or(f64::NAN),
                        s.mode_k.unwrap_or(0),
                        s.stable,
                        s.negative_eigenvalues,
                        s.max_bending_angle_rad,
                        s.least_layer_det_c
                    )?;
                    }
                    Err(e) => writeln!(md, "| {law} | {lambda} | failed: {e} |||||||||||||")?,
                }
            }
        }
    }
    if !a.skip_kirigami {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
        pool.install(|| adjoint_section(&mut md, a.kirigami_edge_mm))?;
    }
    write_atomic(&a.out, md.as_bytes()).with_context(|| format!("writing {}", a.out.display()))?;
    super::output::print_stdout(&md)
}

/// The 8k-face uniform disc with parts of the solver path switched off, interleaved
/// (three rounds, median), and the cost of one assembly + Cholesky factorization at the
/// solution: the time of a solve in units of that factorization is the machine-independent
/// figure.
fn ablation_section(md: &mut String, sequencing: bool) -> Result<()> {
    let edge = 0.62;
    // (name, director relaxation, rigid-free steps, PCG steps on held factorizations)
    let variants: [(&str, bool, bool, bool); 5] = [
        ("default", true, true, true),
        (
            "no PCG steps (a factorization per iteration)",
            true,
            true,
            false,
        ),
        ("no director relaxation", false, true, true),
        ("no rigid-free steps", true, false, true),
        (
            "neither relaxation nor rigid-free steps",
            false,
            false,
            true,
        ),
    ];
    let mut times = vec![Vec::new(); variants.len()];
    let mut stats = vec![(0, 0, 0); variants.len()];
    let mut last = None;
    for round in 0..3 {
        for (i, (name, relax, rigid_free, pcg)) in variants.iter().enumerate() {
            eprintln!("ablation round {round}: {name} ...");
            let mut d = uniform(edge);
            d.solver_mut().sequencing.relax_directors = *relax;
            d.solver_mut().newton.rigid_free_steps = *rigid_free;
            if !pcg {
                d.solver_mut().newton.max_pcg_iterations = 0;
            }
            let sim = run_one(&d, sequencing)?;
            times[i].push(sim.wall_s);
            stats[i] = (
                sim.continuation.last.iterations,
                sim.continuation.last.factorizations,
                sim.continuation.last.pcg_steps,
            );
            if i == 0 {
                last = Some(sim);
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let sim = last.expect("three rounds ran");
    let factor_s = {
        let d = uniform(edge);
        let shell = sim.scene.shell_at(d.param())?;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
        pool.install(|| -> Result<f64> {
            let mut newton = kiri_shell::solve::newton::NewtonSolver::new(
                &shell,
                &sim.scene.pins,
                d.solver().newton.clone(),
            )?;
            let mut best = f64::INFINITY;
            for _ in 0..3 {
                let t = std::time::Instant::now();
                newton.inertia_at(&shell, &sim.x)?;
                best = best.min(t.elapsed().as_secs_f64());
            }
            Ok(best)
        })?
    };
    let base = median(&mut times[0].clone());
    writeln!(
        md,
        "\n### Solver path, uniform disc at edge {edge} mm ({} faces), same run\n",
        sim.scene.mesh.faces.len()
    )?;
    writeln!(
        md,
        "One assembly + Cholesky factorization at the solution: {:.3} s (best of 3). Total times: \
         median of 3 interleaved rounds.\n",
        factor_s
    )?;
    writeln!(
        md,
        "| variant | fine Newton it. | fine factorizations | fine PCG steps | total (s) | total / default | total / one factorization |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|")?;
    for (i, (name, ..)) in variants.iter().enumerate() {
        let t = median(&mut times[i]);
        writeln!(
            md,
            "| {name} | {} | {} | {} | {t:.3} | {:.2} | {:.1} |",
            stats[i].0,
            stats[i].1,
            stats[i].2,
            t / base,
            t / factor_s
        )?;
    }
    Ok(())
}

/// Adjoint gradient cost on the kirigami disc at λ = 1.05: one objective (centre height),
/// the load plus one coverage value per face as parameters, in units of one Newton iteration
/// of the same run.
fn adjoint_section(md: &mut String, edge: f64) -> Result<()> {
    use kiri_adjoint::{sensitivities, Height};
    use kiri_shell::scene::Scene;
    use kiri_shell::solve::newton::NewtonSolver;
    eprintln!("adjoint gradient cost ...");
    let design = kirigami(edge, 1.05, "stvk");
    let scene = Scene::new(&design)?;
    let shell0 = scene.shell_at(1.0)?;
    let mut newton = NewtonSolver::new(&shell0, &scene.pins, design.solver().newton.clone())?;
    let shell = scene.shell_at(1.05)?;
    let mut x = shell0.flat_state();
    let report = newton.solve(&shell, &mut x, None)?;
    let t = report.timings;
    let per_iteration = (t.assembly_s + t.factorization_s + t.solve_s + t.line_search_s)
        / report.iterations.max(1) as f64;
    let s = sensitivities(&scene, &mut newton, &x, 1.05, &Height)?;
    writeln!(
        md,
        "\n## Adjoint gradient cost (kirigami disc, λ = 1.05, edge {edge} mm)\n\n\
         Objective: centre height. Parameters: λ and the top-layer coverage of each of the {} faces \
         ({} parameters). One triangular solve with the forward factorization, four gradient \
         evaluations for ∂g/∂λ, one pass over the faces for the coverage field.\n",
        scene.mesh.faces.len(),
        scene.mesh.faces.len() + 1
    )?;
    writeln!(md, "| Newton iterations | time per Newton iteration (s) | gradient time (s) | gradient / iteration |")?;
    writeln!(md, "|---|---|---|---|")?;
    writeln!(
        md,
        "| {} | {:.4} | {:.4} | {:.2} |",
        report.iterations,
        per_iteration,
        s.wall_s,
        s.wall_s / per_iteration
    )?;
    Ok(())
}
