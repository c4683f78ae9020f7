//! `kiri-design --target X.obj` (also `kiri-design design --target X.obj`): the cut pattern,
//! prestretch and radius whose released disc takes the target's shape.

use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use kiri_adjoint::target_distance::TargetDistance;
use kiri_mesh::TargetSurface;
use kiri_optimize::design_outputs::{measure_references, remove_stale, write_design_outputs};
use kiri_optimize::search::{parse_count_range, parse_layers, run, Event, Outcome, Request};
use kiri_optimize::summary::{count_rows, no_state_message, not_reached_message, result_block};
use kiri_shell::design::Design;

use super::output::print_stdout;

/// Design a kirigami composite whose released shape matches a target surface.
///
/// Every cut count in --n-c is screened from a laminate-theory start on a coarse mesh
/// (--screen-edge-mm); for --polish of them (the best start of each band of a log-spaced
/// split of the range), the wedge pattern (gap width dθ, inner-radius
/// ratio r̄), the prestretch λ and the disc radius R are optimized by trust-region SQP on a
/// conforming design mesh (--edge-mm), --first-round iterations each (from each of --starts
/// start patterns, the best going on), after which the
/// --finalists best continue to --max-iterations: each step solves the released equilibrium (continuation from
/// flat in λ, warm-started from the previous iterate on the same mesh), requires it to be
/// stable with margin and free of self-intersection, and keeps the cuts manufacturable.
/// The best design and the runner-up are then simulated again on a fresh fine mesh
/// (--verify-edge-mm), whose figures are the ones reported.
///
/// Example:
///   kiri-design --target targets/hemisphere.obj --out out/hemisphere
///
/// Writes into DIR (default out/<target stem>/), each file atomically:
///   design.json   the design (accepted unchanged by `kiri-design simulate --design`) and a
///                 `result` block: distances (mm, % of the target's size L = √(area/2π), the
///                 radius of the hemisphere of the same area) on the design
///                 and the fine mesh, stability margin, mode, self-intersections, binding
///                 constraints, every cut count's outcome, wall time per phase
///   shape.obj     the fine equilibrium placed onto the target (mm)
///   shape.vtk     the same with per-vertex `distance_mm` to the target and per-face coverage
///   cuts.svg      true-scale cut sheet (mm): the top layer with its gaps, the bottom layer's
///                 outline, labelled with n_c, α, r̄, dθ, R, λ and the layers
///   cuts.dxf      the same two outlines as DXF (AutoCAD 2000, mm, exact arcs; no labels)
///   history.csv   every SQP trial
///   report.md     the result table and pictures (shape over the target, distance map,
///                 objective history, best RMS per cut count; PNG)
/// Exit status: 0 when the fine RMS distance is within --tolerance-pct, 3 when the best
/// feasible design is farther than that (reported, with what binds), 1 when no cut count
/// gives a stable, intersection-free state, 2 for bad input (nothing is written).
#[derive(Args, Clone, Debug)]
#[command(verbatim_doc_comment)]
pub struct DesignArgs {
    /// Target surface (OBJ, mm).
    #[arg(long, value_name = "TARGET.obj")]
    pub target: Option<PathBuf>,
    /// Output directory [out/<target file stem>/].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Cut counts to search, A:B inclusive.
    #[arg(long, value_name = "A:B", default_value = "4:24")]
    pub n_c: String,
    /// Largest prestretch λ.
    #[arg(long, value_name = "L", default_value_t = 1.4)]
    pub lambda_max: f64,
    /// Fix the disc radius R (mm); by default R varies within ±30% of the target's
    /// geodesic radius.
    #[arg(long, value_name = "R")]
    pub radius_mm: Option<f64>,
    /// Layers: a preset name (paper-vhb) or a JSON file `{"bottom": {...}, "top": {...}}`
    /// with thickness_mm, youngs_kpa, poisson each.
    #[arg(long, value_name = "PRESET|FILE", default_value = "paper-vhb")]
    pub layers: String,
    /// Narrowest gap r̄·R·dθ a cutter can hold (mm).
    #[arg(long, value_name = "MM", default_value_t = 0.5)]
    pub min_gap_mm: f64,
    /// Narrowest petal r̄·R·(2π/n_c − dθ) a cutter can hold (mm).
    #[arg(long, value_name = "MM", default_value_t = 1.0)]
    pub min_petal_mm: f64,
    /// Edge length of the design mesh (mm).
    #[arg(long, value_name = "H", default_value_t = 1.6)]
    pub edge_mm: f64,
    /// Edge length of the fine verification mesh (mm).
    #[arg(long, value_name = "H", default_value_t = 0.62)]
    pub verify_edge_mm: f64,
    /// Edge length of the screening solves that rank the cut counts (mm).
    #[arg(long, value_name = "H", default_value_t = 3.2)]
    pub screen_edge_mm: f64,
    /// Cut counts optimized after screening: the best start of each of this many log-spaced
    /// bands of the range.
    #[arg(long, value_name = "N", default_value_t = 6)]
    pub polish: usize,
    /// SQP iterations of each polished count before the ranking that keeps the finalists.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub first_round: usize,
    /// Polished counts whose SQP continues to --max-iterations after the first round.
    #[arg(long, value_name = "N", default_value_t = 2)]
    pub finalists: usize,
    /// Start patterns per polished count (1–6: α, r̄ = 0.15, 0.4; 0.25, 0.25; 0.2, 0.55;
    /// 0.1, 0.3; 0.3, 0.4; 0.15, 0.25): each takes the first round, the best goes on.
    /// More starts cost that many first rounds and show whether the optimum is local.
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub starts: usize,
    /// SQP iterations in all of a finalist (accepted and rejected steps).
    #[arg(long, value_name = "N", default_value_t = 30)]
    pub max_iterations: usize,
    /// Self-contact in the design solves: `auto` solves a state that passes through itself
    /// again with the contact barrier (its petals touch instead of crossing), `on` solves
    /// every state with it, `off` rejects intersecting states.
    #[arg(long, value_enum, default_value_t = ContactMode::Auto)]
    pub contact: ContactMode,
    /// Fine RMS distance (% of the target's size L = √(area/2π), which is ρ for a hemisphere of
    /// radius ρ) that counts as reaching the target.
    #[arg(long, value_name = "PCT", default_value_t = 5.0)]
    pub tolerance_pct: f64,
    /// Worker threads (cut counts run in parallel; results are identical for any count).
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// A reference design (JSON, e.g. a hand design) to measure against the target the same
    /// way as the result: on the verification mesh, from flat; repeatable.
    #[arg(long, value_name = "DESIGN.json")]
    pub compare: Vec<PathBuf>,
    /// Prestretches at which each reference design is measured [the design's own λ].
    #[arg(long, value_name = "L,L,...", value_delimiter = ',')]
    pub compare_lambda: Vec<f64>,
}

/// Self-contact in the design solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ContactMode {
    /// Contact for states that would pass through themselves.
    Auto,
    /// Contact in every solve.
    On,
    /// No contact: intersecting states are infeasible.
    Off,
}

/// A bad-input error: exit status 2, nothing written.
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// A design run whose outcome is not a success: the exit status says which.
#[derive(Debug)]
pub struct NotReached(pub i32, pub String);

impl std::fmt::Display for NotReached {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.1)
    }
}

impl std::error::Error for NotReached {}

/// Builds the request from the arguments (bad values → [`BadInput`]).
pub fn request(a: &DesignArgs) -> Result<Request, BadInput> {
    let mut r = Request {
        n_c: parse_count_range(&a.n_c).map_err(BadInput)?,
        lambda_max: a.lambda_max,
        radius_mm: a.radius_mm,
        layers: parse_layers(&a.layers).map_err(BadInput)?,
        min_gap_mm: a.min_gap_mm,
        min_petal_mm: a.min_petal_mm,
        edge_mm: a.edge_mm,
        verify_edge_mm: a.verify_edge_mm,
        screen_edge_mm: a.screen_edge_mm,
        polish: a.polish,
        first_round: a.first_round,
        finalists: a.finalists,
        starts: a.starts,
        ..Request::default()
    };
    r.sqp.max_iterations = a.max_iterations;
    r.sqp.eval.contact.enabled = a.contact == ContactMode::On;
    r.sqp.eval.contact.auto = a.contact == ContactMode::Auto;
    r.validate().map_err(|e| BadInput(e.to_string()))?;
    if !(a.tolerance_pct.is_finite() && a.tolerance_pct > 0.0) {
        return Err(BadInput(format!(
            "--tolerance-pct {} must be > 0",
            a.tolerance_pct
        )));
    }
    if a.threads == 0 {
        return Err(BadInput("--threads must be ≥ 1".into()));
    }
    Ok(r)
}

/// Runs the command.
pub fn run_design(a: DesignArgs) -> Result<()> {
    let start = Instant::now();
    let Some(target_path) = a.target.clone() else {
        return Err(
            BadInput("--target TARGET.obj is required (try `kiri-design --help`)".into()).into(),
        );
    };
    let req = request(&a)?;
    let target =
        TargetSurface::load_obj(&target_path).map_err(|e| BadInput(format!("target {e}")))?;
    let mut references = Vec::new();
    for path in &a.compare {
        let d = Design::load(path).map_err(|e| BadInput(format!("--compare: {e}")))?;
        let lambdas = if a.compare_lambda.is_empty() {
            vec![d.param()]
        } else {
            a.compare_lambda.clone()
        };
        for l in lambdas {
            let mut d = d.clone();
            d.set_param(l);
            d.mesh_mut().edge_mm = req.verify_edge_mm;
            d.validate()
                .map_err(|e| BadInput(format!("--compare {} at λ = {l}: {e}", path.display())))?;
            references.push((path.display().to_string(), l, d));
        }
    }
    let stem = target_path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "target".into());
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&stem));
    std::fs::create_dir_all(&out)
        .map_err(|e| BadInput(format!("--out {}: cannot create: {e}", out.display())))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()
        .context("starting worker threads")?;
    let counts = req.n_c.1 - req.n_c.0 + 1;
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(counts as u64);
        b.set_style(
            ProgressStyle::with_template("{elapsed:>4} [{bar:30}] {pos}/{len} {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b.set_message("screening cut counts");
        b
    };
    let quiet = a.quiet;
    let log = Mutex::new(());
    let say = |line: String| {
        if !quiet {
            let _g = log.lock();
            bar.suspend(|| eprintln!("{line}"));
        }
    };
    let progress = |e: Event| {
        match e {
        Event::Screened(n, r, secs) => {
            bar.inc(1);
            match r {
                Ok(v) => say(format!("[n_c = {n:2}] start point: D = {v:.4e} ({secs:.1} s)")),
                Err(m) => say(format!("[n_c = {n:2}] no start: {m} ({secs:.1} s)")),
            }
        }
        Event::Trial(n, t) => say(format!(
            "[n_c = {n:2}] step {:2}: dθ = {:.4} r̄ = {:.3} λ = {:.4} R = {:.2} mm → RMS {:.3} mm, μ/μ_min {:.2}, Δ {:.3}: {}",
            t.iteration, t.p[0], t.p[1], t.p[2], t.p[3], t.rms_mm, t.margin_ratio, t.trust_radius, t.note
        )),
        Event::Finished(n, why) => say(format!("[n_c = {n:2}] done: {why}")),
        Event::Verifying(n) => say(format!(
            "[n_c = {n:2}] verifying on a fresh {} mm mesh (continuation from flat)",
            req.verify_edge_mm
        )),
    }
    };
    let outcome = pool
        .install(|| run(&req, &target, &progress))
        .map_err(|e| BadInput(e.to_string()))?;
    bar.finish_and_clear();
    let size = kiri_optimize::start::target_size_mm(&target);
    let wall = start.elapsed().as_secs_f64();
    let mut block = result_block(
        &req,
        &target_path.display().to_string(),
        size,
        a.tolerance_pct,
        &outcome,
        wall,
    );
    if let Some(b) = block.as_mut() {
        let distance = TargetDistance::new(target.clone()).map_err(|e| BadInput(e.to_string()))?;
        b.references = pool.install(|| measure_references(&references, &distance, size, &say));
    }
    remove_stale(&out).context("clearing an earlier run's files")?;
    write_design_outputs(&out, &req, &outcome, block.as_ref(), &target)
        .context("writing the design's files")?;
    if !a.quiet {
        print_table(&outcome, block.as_ref(), size);
    }
    if a.json {
        let v = match &block {
            Some(b) => serde_json::to_value(b)?,
            None => serde_json::json!({ "reached": false, "counts": count_rows(&outcome) }),
        };
        print_stdout(&format!("{}\n", serde_json::to_string_pretty(&v)?))?;
    }
    match block {
        None => Err(NotReached(
            1,
            format!(
                "{}; see {}",
                no_state_message(&req),
                out.join("design.json").display()
            ),
        )
        .into()),
        Some(b) if !b.reached => Err(NotReached(3, not_reached_message(&b)).into()),
        Some(_) => Ok(()),
    }
}

fn print_table(outcome: &Outcome, block: Option<&kiri_optimize::summary::ResultBlock>, size: f64) {
    eprintln!("\n n_c  start D     optimized  RMS (mm)  feasible  note");
    for r in count_rows(outcome) {
        eprintln!(
            " {:3}  {:10.4e}  {:9}  {:8}  {:8}  {}",
            r.n_c,
            r.start_objective,
            if r.optimized { "yes" } else { "no" },
            r.rms_mm.map_or("-".into(), |v| format!("{v:.3}")),
            if r.feasible { "yes" } else { "no" },
            r.note.unwrap_or_default()
        );
    }
    if let Some(b) = block {
        eprintln!(
            "\nbest: n_c = {}, dθ = {:.4} rad, r̄ = {:.3}, λ = {:.4}, R = {:.2} mm, α = {:.3}",
            b.n_c, b.gap_rad, b.inner_ratio, b.lambda, b.radius_mm, b.alpha
        );
        eprintln!(
            "design mesh ({} faces): RMS {:.3} mm ({:.1}% of {:.2} mm)",
            b.design_mesh.faces, b.design_mesh.rms_mm, b.design_mesh.rms_pct, size
        );
        if let Some(v) = &b.verified {
            eprintln!(
                "fine mesh ({} faces): RMS {:.3} mm ({:.1}%), max {:.3} mm, stable {}, mode k = {}, self-intersections {}",
                v.distances.faces, v.distances.rms_mm, v.distances.rms_pct, v.distances.max_mm, v.stable, v.mode_k, v.self_intersections
            );
        }
        for (name, s) in &b.phases {
            eprintln!("  {name}: {s:.1} s");
        }
    }
}
