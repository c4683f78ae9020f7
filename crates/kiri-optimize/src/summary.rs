//! What a design search reports: the `result` block of `design.json`, per-count rows, and
//! which constraints bind at the winner.

use serde::Serialize;

use crate::artifacts::{CutPattern, HistoryRow, NcBest, ReportData};
use crate::search::{CountOutcome, Outcome, Request, Verification};
use crate::space::{Space, Vars, N_VARS, VAR_NAMES};

/// Distances of one shape to the target.
#[derive(Clone, Debug, Serialize)]
pub struct Distances {
    /// Mesh edge length (mm).
    pub edge_mm: f64,
    /// Faces of the mesh.
    pub faces: usize,
    /// Two-way RMS distance after optimal rigid alignment (mm).
    pub rms_mm: f64,
    /// RMS over the target's size L = √(area/2π) (%).
    pub rms_pct: f64,
    /// Largest distance either way (Hausdorff, mm).
    pub max_mm: f64,
    /// Max over the target's size (%).
    pub max_pct: f64,
    /// ICP converged.
    pub alignment_converged: bool,
}

/// The fine-mesh figures of a design.
#[derive(Clone, Debug, Serialize)]
pub struct Verified {
    /// Distances on the fine mesh.
    pub distances: Distances,
    /// No negative eigenvalue of the free Hessian (LDLᵀ inertia).
    pub stable: bool,
    /// Lowest non-rigid eigenvalue (Hessian units, kPa·mm).
    pub lowest_eigenvalue: f64,
    /// Dominant rim mode (0 = n_c-fold or axisymmetric).
    pub mode_k: usize,
    /// Intersecting triangle pairs.
    pub self_intersections: usize,
    /// Elastic energy (kPa·mm³).
    pub energy: f64,
    /// Centre height over the rim plane (mm).
    pub height_mm: f64,
    /// Newton iterations of the solve from flat.
    pub newton_iterations: usize,
    /// Wall time (s).
    pub wall_s: f64,
}

/// A reference design measured against the target like the result (fine mesh, from flat).
#[derive(Clone, Debug, Serialize)]
pub struct Reference {
    /// Where the design came from.
    pub design: String,
    /// The prestretch it was simulated at.
    pub lambda: f64,
    /// Its fine figures, or why the simulation failed.
    pub verified: Result<Verified, String>,
}

/// One cut count's line.
#[derive(Clone, Debug, Serialize)]
pub struct CountRow {
    /// Cut count.
    pub n_c: usize,
    /// Objective D at the start point.
    pub start_objective: f64,
    /// Optimized (not only screened).
    pub optimized: bool,
    /// Final variables `[dθ, r̄, λ, R]`.
    pub vars: Option<Vars>,
    /// Final objective D.
    pub objective: Option<f64>,
    /// Final RMS distance on the design mesh (mm).
    pub rms_mm: Option<f64>,
    /// Final state feasible (stable with margin, no self-intersection).
    pub feasible: bool,
    /// Why not feasible, or why there is no result.
    pub note: Option<String>,
    /// What binds at the final state (bounds, manufacturing, stability margin).
    pub binding: Vec<String>,
    /// SQP iterations (trials).
    pub trials: usize,
    /// Why the SQP stopped.
    pub stop: Option<String>,
    /// Index of the start point (into `START_POINTS`) the result came from.
    pub start: usize,
    /// The other starts tried for this count (with `--starts` > 1).
    pub other_starts: Vec<StartRow>,
}

/// One start of a cut count that did not give its result.
#[derive(Clone, Debug, Serialize)]
pub struct StartRow {
    /// Index of the start point (into `START_POINTS`).
    pub start: usize,
    /// Start variables `[dθ, r̄, λ, R]`.
    pub start_vars: Vars,
    /// Variables where it stopped.
    pub vars: Option<Vars>,
    /// RMS distance there on the design mesh (mm).
    pub rms_mm: Option<f64>,
    /// Feasible there (stable with margin, no self-intersection).
    pub feasible: bool,
    /// Why it stopped, or why it failed.
    pub stop: String,
}

/// The `result` block of `design.json`.
#[derive(Clone, Debug, Serialize)]
pub struct ResultBlock {
    /// Target file.
    pub target: String,
    /// Target size L = √(area/2π) (mm).
    pub target_size_mm: f64,
    /// Radius of the sphere fitted to the target (mm).
    pub target_sphere_radius_mm: f64,
    /// The fine RMS is within the requested tolerance.
    pub reached: bool,
    /// Requested tolerance on the fine RMS (% of the target's size).
    pub tolerance_pct: f64,
    /// The model that ran (design and verification).
    pub model: String,
    /// Cut count n_c.
    pub n_c: usize,
    /// Gap width dθ (rad).
    pub gap_rad: f64,
    /// Inner-radius ratio r̄.
    pub inner_ratio: f64,
    /// Prestretch λ.
    pub lambda: f64,
    /// Disc radius R (mm).
    pub radius_mm: f64,
    /// Removed area fraction α.
    pub alpha: f64,
    /// Narrowest gap r̄·R·dθ (mm).
    pub narrowest_gap_mm: f64,
    /// Narrowest petal r̄·R·(2π/n_c − dθ) (mm).
    pub narrowest_petal_mm: f64,
    /// Distances on the design mesh.
    pub design_mesh: Distances,
    /// Stability margin on the design mesh: μ / μ_min (≥ 1 required).
    pub margin_ratio: f64,
    /// Contact pairs within the barrier's activation distance at the design-mesh state, when
    /// it was solved with self-contact (`None`: solved without).
    pub contact_pairs: Option<usize>,
    /// Fine-mesh figures (the ones to trust), if the verification ran.
    pub verified: Option<Verified>,
    /// Why the verification failed, if it did.
    pub verification_error: Option<String>,
    /// Fine RMS minus design-mesh RMS (mm): the design mesh's discretization error.
    pub discretization_error_mm: Option<f64>,
    /// Constraints and bounds active at the result.
    pub binding: Vec<String>,
    /// The physics around the design on the design mesh: every state found at its λ with
    /// its energy (is the design the lowest one?), where its symmetric state loses stability.
    pub physics: Option<crate::diagnose::Diagnosis>,
    /// Why the target is out of this pattern's reach, when the physics says so.
    pub physics_note: Option<String>,
    /// The runner-up's cut count and fine figures.
    pub runner_up: Option<(usize, Option<Verified>)>,
    /// Every cut count searched.
    pub counts: Vec<CountRow>,
    /// Reference designs measured the same way (e.g. a hand design), filled by the caller.
    pub references: Vec<Reference>,
    /// Wall time per phase (s).
    pub phases: Vec<(String, f64)>,
    /// Total wall time (s).
    pub wall_s: f64,
}

fn distances(
    size: f64,
    edge: f64,
    faces: usize,
    a: &kiri_adjoint::target_distance::Alignment,
) -> Distances {
    Distances {
        edge_mm: edge,
        faces,
        rms_mm: a.rms_mm,
        rms_pct: 100.0 * a.rms_mm / size,
        max_mm: a.max_mm,
        max_pct: 100.0 * a.max_mm / size,
        alignment_converged: a.converged,
    }
}

/// The fine figures of a verification.
pub fn verified(size: f64, v: &Verification) -> Verified {
    let s = &v.simulation;
    Verified {
        distances: distances(
            size,
            v.design.mesh().edge_mm,
            s.scene.mesh.faces.len(),
            &v.alignment,
        ),
        stable: s.inertia.negative == 0 && s.inertia.zero == 0,
        lowest_eigenvalue: v.lowest_eigenvalue,
        mode_k: s.metrics.as_ref().map_or(0, |m| m.mode_k),
        self_intersections: v.self_intersections,
        energy: s.continuation.last.energy,
        height_mm: s.metrics.as_ref().map_or(f64::NAN, |m| m.height_mm),
        newton_iterations: s.continuation.total_iterations,
        wall_s: s.wall_s,
    }
}

/// Constraints within 1% of binding at `p` (bounds, manufacturability).
pub fn binding(space: &Space, p: &Vars, margin_ratio: f64) -> Vec<String> {
    let mut out = Vec::new();
    for i in 0..N_VARS {
        let span = space.upper[i] - space.lower[i];
        if span > 0.0 && p[i] - space.lower[i] <= 0.01 * span {
            out.push(format!(
                "{} at its lower bound {}",
                VAR_NAMES[i], space.lower[i]
            ));
        }
        if span > 0.0 && space.upper[i] - p[i] <= 0.01 * span {
            out.push(format!(
                "{} at its upper bound {}",
                VAR_NAMES[i], space.upper[i]
            ));
        }
    }
    for c in space.manufacturing(p) {
        if c.value <= 0.01 * (c.value.abs() + 1.0) && c.value < 0.02 {
            out.push(c.name);
        }
    }
    if margin_ratio < 1.05 {
        out.push(format!(
            "stability margin μ/μ_min = {margin_ratio:.3} (the next state is a buckled one)"
        ));
    }
    out
}

fn count_row(c: &CountOutcome) -> CountRow {
    let st = c.state();
    CountRow {
        n_c: c.n_c,
        start_objective: c.start_objective,
        optimized: c.sqp.is_some(),
        vars: st.map(|s| s.p),
        objective: st.map(|s| s.fit.value()),
        rms_mm: st.map(|s| s.fit.alignment.rms_mm),
        feasible: st.is_some_and(|s| s.feasible()),
        note: c.failure.clone().or_else(|| match st {
            Some(s) => s.infeasibility(),
            None if c.start_objective.is_finite() => {
                Some("screened only (not the best start of its --polish band)".into())
            }
            None => None,
        }),
        binding: c.sqp.as_ref().map_or(Vec::new(), |s| s.binding.clone()),
        trials: c.sqp.as_ref().map_or(0, |s| s.trials.len()),
        stop: c.sqp.as_ref().map(|s| s.stop.clone()),
        start: c.start_index,
        other_starts: c
            .other_starts
            .iter()
            .map(|o| match &o.sqp {
                Ok(r) => StartRow {
                    start: o.index,
                    start_vars: o.start,
                    vars: Some(r.state.p),
                    rms_mm: Some(r.state.fit.alignment.rms_mm),
                    feasible: r.state.feasible(),
                    stop: r.stop.clone(),
                },
                Err(e) => StartRow {
                    start: o.index,
                    start_vars: o.start,
                    vars: None,
                    rms_mm: None,
                    feasible: false,
                    stop: e.clone(),
                },
            })
            .collect(),
    }
}

/// The result block of a search's winner, or `None` when no cut count gave a feasible state.
pub fn result_block(
    request: &Request,
    target_name: &str,
    target_size_mm: f64,
    tolerance_pct: f64,
    outcome: &Outcome,
    wall_s: f64,
) -> Option<ResultBlock> {
    let best = &outcome.counts[outcome.best?];
    let state = best.state()?;
    let (space, _) = request.space(best.n_c, &outcome.shape).ok()?;
    let p = state.p;
    let margin_ratio = state.eigenvalues.first().copied().unwrap_or(f64::NAN) / state.mu_min;
    let v = outcome.verified.as_ref().and_then(|r| r.as_ref().ok());
    let fine = v.map(|v| verified(target_size_mm, v));
    let reached = fine.as_ref().is_some_and(|f| {
        f.distances.rms_pct <= tolerance_pct && f.stable && f.self_intersections == 0
    });
    let manufacturing = space.manufacturing(&p);
    Some(ResultBlock {
        target: target_name.to_string(),
        target_size_mm,
        target_sphere_radius_mm: outcome.shape.sphere_radius_mm,
        reached,
        tolerance_pct,
        model: kiri_shell::forward::model(space.material_law).to_string(),
        n_c: best.n_c,
        gap_rad: p[0],
        inner_ratio: p[1],
        lambda: p[2],
        radius_mm: p[3],
        alpha: space.alpha(&p),
        narrowest_gap_mm: manufacturing[0].value + space.min_gap_mm,
        narrowest_petal_mm: manufacturing[1].value + space.min_petal_mm,
        design_mesh: distances(
            target_size_mm,
            request.edge_mm,
            best.sqp.as_ref().map_or(0, |s| s.faces),
            &state.fit.alignment,
        ),
        margin_ratio,
        contact_pairs: state.contact.as_ref().map(|c| c.report.active_pairs),
        discretization_error_mm: fine
            .as_ref()
            .map(|f| f.distances.rms_mm - state.fit.alignment.rms_mm),
        verified: fine,
        verification_error: outcome
            .verified
            .as_ref()
            .and_then(|r| r.as_ref().err().cloned()),
        binding: binding(&space, &p, margin_ratio),
        physics_note: outcome
            .diagnosis
            .as_ref()
            .and_then(|d| d.physics_sentence(p[2])),
        physics: outcome.diagnosis.clone(),
        runner_up: outcome.runner_up.map(|i| {
            (
                outcome.counts[i].n_c,
                outcome
                    .verified_runner_up
                    .as_ref()
                    .and_then(|r| r.as_ref().ok())
                    .map(|v| verified(target_size_mm, v)),
            )
        }),
        counts: outcome.counts.iter().map(count_row).collect(),
        references: Vec::new(),
        phases: outcome
            .phases
            .iter()
            .map(|(n, s)| (n.to_string(), *s))
            .collect(),
        wall_s,
    })
}

/// Per-count rows of every search (also when nothing was feasible).
pub fn count_rows(outcome: &Outcome) -> Vec<CountRow> {
    outcome.counts.iter().map(count_row).collect()
}

/// The table of every start of every count optimized from more than one start: where each
/// SQP stopped and how close it came (design mesh). `None` for single-start runs.
fn starts_section(outcome: &Outcome) -> Option<(String, String)> {
    use std::fmt::Write as _;
    let multi: Vec<&CountOutcome> = outcome
        .counts
        .iter()
        .filter(|c| !c.other_starts.is_empty())
        .collect();
    if multi.is_empty() {
        return None;
    }
    let mut body = String::from(
        "Each optimized count was started from several patterns (α, r̄ nominal; dθ from α); \
         the best after the first round went on.\n\n\
         | n_c | start | pattern (α, r̄) | stopped at (dθ, r̄, λ, R) | RMS, design mesh (mm) | feasible | stop |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for c in multi {
        let kept = c.sqp.as_ref().map(|r| {
            (
                c.start_index,
                Some(r.state.p),
                Some(r.state.fit.alignment.rms_mm),
                r.state.feasible(),
                format!("**kept**: {}", r.stop),
            )
        });
        let others = c.other_starts.iter().map(|o| match &o.sqp {
            Ok(r) => (
                o.index,
                Some(r.state.p),
                Some(r.state.fit.alignment.rms_mm),
                r.state.feasible(),
                r.stop.clone(),
            ),
            Err(e) => (o.index, None, None, false, e.clone()),
        });
        let mut rows: Vec<_> = kept.into_iter().chain(others).collect();
        rows.sort_by_key(|r| r.0);
        for (k, p, rms, feasible, stop) in rows {
            let (a0, r0) = crate::search::START_POINTS[k];
            let at = p.map_or("—".to_string(), |p| {
                format!("{:.4}, {:.3}, {:.4}, {:.2}", p[0], p[1], p[2], p[3])
            });
            let rms = rms.map_or("—".to_string(), |v| format!("{v:.4}"));
            let _ = writeln!(
                body,
                "| {} | {k} | {a0}, {r0} | {at} | {rms} | {feasible} | {} |",
                c.n_c,
                stop.replace('|', "\\|")
            );
        }
    }
    Some(("Starts".to_string(), body))
}

/// Every SQP trial of every cut count and start, in order, as history rows.
pub fn history_rows(outcome: &Outcome) -> Vec<HistoryRow> {
    let mut rows = Vec::new();
    for c in &outcome.counts {
        let others = c
            .other_starts
            .iter()
            .filter_map(|o| o.sqp.as_ref().ok().map(|r| (o.index, r)));
        let mut runs: Vec<(usize, &crate::sqp::SqpResult)> = c
            .sqp
            .as_ref()
            .map(|r| (c.start_index, r))
            .into_iter()
            .chain(others)
            .collect();
        runs.sort_by_key(|r| r.0);
        for (start, sqp) in runs {
            for t in &sqp.trials {
                rows.push(HistoryRow {
                    iteration: t.iteration,
                    n_c: c.n_c,
                    start,
                    dtheta_rad: t.p[0],
                    inner_ratio: t.p[1],
                    lambda: t.p[2],
                    radius_mm: t.p[3],
                    objective: t.objective,
                    rms_mm: t.rms_mm,
                    max_mm: t.max_mm,
                    trust_radius: t.trust_radius,
                    min_eigenvalue: t.min_eigenvalue,
                    constraint_violation: t.violation_mm,
                    ratio: t.ratio,
                    accepted: t.accepted,
                    wall_s: t.wall_s,
                    note: t.note.clone(),
                });
            }
        }
    }
    rows
}

/// A words-and-numbers label of the layers, for the cut sheet.
pub fn layers_label(layers: &kiri_shell::design::Layers) -> String {
    match layers.resolve() {
        Ok((b, t, _)) => {
            let name = match layers {
                kiri_shell::design::Layers::Preset(n) => format!("{n}: "),
                _ => String::new(),
            };
            format!(
                "{name}bottom {} mm, E {:.1} kPa (prestretched); top {} mm, E {:.1} kPa (cut)",
                b.thickness_mm, b.youngs_kpa, t.thickness_mm, t.youngs_kpa
            )
        }
        Err(e) => e,
    }
}

/// The cut pattern of a result, for `cuts.svg`.
pub fn cut_pattern(b: &ResultBlock, layers: &kiri_shell::design::Layers) -> CutPattern {
    CutPattern {
        radius_mm: b.radius_mm,
        n_c: b.n_c,
        gap_rad: b.gap_rad,
        inner_ratio: b.inner_ratio,
        phase_rad: 0.0,
        lambda: b.lambda,
        layers_label: layers_label(layers),
        alpha: b.alpha,
        title: format!("kiri-design for {}", b.target),
    }
}

/// Everything `report.md` shows for a search with a winner.
pub fn report_data(
    b: &ResultBlock,
    outcome: &Outcome,
    target: &kiri_mesh::TargetSurface,
) -> Option<ReportData> {
    let v = outcome.verified.as_ref()?.as_ref().ok()?;
    let sim = &v.simulation;
    let nv = sim.scene.mesh.vertices.len();
    let fine = b.verified.as_ref()?;
    let pct = |mm: f64| {
        format!(
            "{mm:.3} mm ({:.1}% of L = {:.2} mm)",
            100.0 * mm / b.target_size_mm,
            b.target_size_mm
        )
    };
    let mut table = vec![
        ("cut count n_c".to_string(), b.n_c.to_string()),
        (
            "gap width dθ".into(),
            format!("{:.4} rad ({:.2}°)", b.gap_rad, b.gap_rad.to_degrees()),
        ),
        (
            "inner-radius ratio r̄".into(),
            format!("{:.3}", b.inner_ratio),
        ),
        ("prestretch λ".into(), format!("{:.4}", b.lambda)),
        ("disc radius R".into(), format!("{:.2} mm", b.radius_mm)),
        ("removed fraction α".into(), format!("{:.3}", b.alpha)),
        (
            "narrowest gap / petal".into(),
            format!("{:.2} / {:.2} mm", b.narrowest_gap_mm, b.narrowest_petal_mm),
        ),
        (
            format!("RMS, design mesh ({} faces)", b.design_mesh.faces),
            pct(b.design_mesh.rms_mm),
        ),
        (
            format!("RMS, fine mesh ({} faces)", fine.distances.faces),
            pct(fine.distances.rms_mm),
        ),
        (
            "max (Hausdorff), fine mesh".into(),
            pct(fine.distances.max_mm),
        ),
        (
            "stable (fine mesh)".into(),
            format!(
                "{} (lowest eigenvalue {:.3e} kPa·mm)",
                fine.stable, fine.lowest_eigenvalue
            ),
        ),
        (
            "stability margin μ/μ_min (design mesh)".into(),
            format!("{:.2}", b.margin_ratio),
        ),
        (
            "self-contact (design mesh)".into(),
            match b.contact_pairs {
                None => "off: the state does not pass through itself".to_string(),
                Some(n) => format!("on: {n} pairs within the activation distance"),
            },
        ),
        ("rim mode k".into(), fine.mode_k.to_string()),
        (
            "self-intersecting triangle pairs".into(),
            fine.self_intersections.to_string(),
        ),
        ("energy".into(), format!("{:.3} kPa·mm³", fine.energy)),
        (
            "reached (RMS ≤ tolerance)".into(),
            format!("{} (tolerance {}% of L)", b.reached, b.tolerance_pct),
        ),
    ];
    for r in &b.references {
        let value = match &r.verified {
            Ok(v) => format!(
                "{}, stable {}, mode k = {}, self-intersecting pairs {}",
                pct(v.distances.rms_mm),
                v.stable,
                v.mode_k,
                v.self_intersections
            ),
            Err(e) => format!("failed: {e}"),
        };
        table.push((
            format!("reference {} at λ = {}: RMS", r.design, r.lambda),
            value,
        ));
    }
    for (name, s) in &b.phases {
        table.push((format!("wall time, {name}"), format!("{s:.1} s")));
    }
    table.push(("wall time, total".into(), format!("{:.1} s", b.wall_s)));
    if let Some(d) = &b.physics {
        if !d.states.is_empty() {
            let lowest = d.states[0].energy;
            let list: Vec<String> = d
                .states
                .iter()
                .map(|o| {
                    format!(
                        "k = {}: E = {:.2} kPa·mm³ ({:+.2}%), H = {:.2} mm{}{}",
                        o.mode_k,
                        o.energy,
                        100.0 * (o.energy - lowest) / lowest.abs(),
                        o.height_mm,
                        if o.stable { "" } else { ", unstable" },
                        if o.released {
                            ", the released state"
                        } else {
                            ""
                        }
                    )
                })
                .collect();
            table.push((
                format!(
                    "states at λ = {:.4} ({} mm mesh; energies relative to the lowest)",
                    b.lambda, d.edge_mm
                ),
                list.join("; "),
            ));
        }
        if let Some(e) = &d.states_error {
            table.push(("states at λ".into(), format!("search failed: {e}")));
        }
        table.push((
            format!(
                "on the way from flat, the {}-fold symmetric state first loses stability at",
                b.n_c
            ),
            match (&d.symmetric_limit, &d.symmetric_limit_error) {
                (Some(l), _) => {
                    format!("λ = {:.3} (to a k = {} mode)", l.lambda_critical, l.mode_k)
                }
                (None, Some(e)) => format!("search failed: {e}"),
                (None, None) => format!("stable up to the design's λ = {:.4}", b.lambda),
            },
        ));
        table.push((
            "λ at which the laminate curls to the target's sphere (Timoshenko)".into(),
            format!(
                "{:.3} (ρ = {:.2} mm)",
                d.lambda_laminate, b.target_sphere_radius_mm
            ),
        ));
    }
    let mut notes = vec![format!("Model: {}.", b.model)];
    if !b.reached {
        notes.push(format!(
            "The target is not reached within {}% of its size. What binds at the best design: {}.{}",
            b.tolerance_pct,
            if b.binding.is_empty() {
                "no constraint or bound".to_string()
            } else {
                b.binding.join("; ")
            },
            match &b.physics_note {
                Some(n) => format!(" The physics: {n}."),
                None => String::new(),
            }
        ));
    }
    let per_nc = outcome
        .counts
        .iter()
        .map(|c| NcBest {
            n_c: c.n_c,
            rms_mm: c.state().map_or(f64::NAN, |s| s.fit.alignment.rms_mm),
            feasible: c.state().is_some_and(|s| s.feasible()),
            optimized: c.sqp.is_some(),
            start_objective: c.start_objective,
            stop: c.sqp.as_ref().map(|s| s.stop.clone()),
            binding_constraint: c
                .failure
                .clone()
                .or_else(|| c.state().and_then(|s| s.infeasibility()))
                .or_else(|| {
                    let b = &c.sqp.as_ref()?.binding;
                    (!b.is_empty()).then(|| format!("binds: {}", b.join("; ")))
                }),
        })
        .collect();
    Some(ReportData {
        title: format!("Design for {}", b.target),
        target_vertices: target.vertices.clone(),
        target_faces: target.faces.clone(),
        shape_vertices: v.alignment.apply(&sim.x, nv),
        shape_faces: sim.scene.mesh.faces.clone(),
        distances_mm: v.vertex_distances_mm.clone(),
        history: history_rows(outcome),
        per_nc,
        table,
        notes,
        sections: starts_section(outcome).into_iter().collect(),
        files: vec![
            (
                "design.json".into(),
                "the design (for `kiri-design simulate --design`) and its result block".into(),
            ),
            (
                "cuts.svg".into(),
                "true-scale cut sheet (mm): top layer with its gaps, bottom layer outline".into(),
            ),
            (
                "cuts.dxf".into(),
                "the same outlines as DXF (mm, exact arcs, no labels)".into(),
            ),
            (
                "shape.obj".into(),
                "fine equilibrium placed on the target (mm)".into(),
            ),
            (
                "shape.vtk".into(),
                "the same with per-vertex distance_mm (ParaView)".into(),
            ),
            ("history.csv".into(), "every SQP trial".into()),
        ],
        rms_reference_mm: Some((
            format!("{}% of L", b.tolerance_pct),
            0.01 * b.tolerance_pct * b.target_size_mm,
        )),
    })
}

/// What a search without a feasible state says: no cut count of the request's range gave a
/// stable, intersection-free state.
pub fn no_state_message(request: &Request) -> String {
    format!(
        "no cut count in {}:{} gave a stable, intersection-free state",
        request.n_c.0, request.n_c.1
    )
}

/// What a search whose best design is farther from the target than the tolerance says:
/// its distance, the tolerance, what binds, why its SQP stopped and the physics around it.
pub fn not_reached_message(b: &ResultBlock) -> String {
    format!(
        "the best design (n_c = {}) is {} from the target, above the {}% tolerance{}; binding: {} (SQP: {}){}",
        b.n_c,
        b.verified.as_ref().map_or("unverified".to_string(), |v| format!(
            "{:.3} mm RMS ({:.1}%)",
            v.distances.rms_mm, v.distances.rms_pct
        )),
        b.tolerance_pct,
        match &b.verified {
            Some(v) if !v.stable => format!(
                ", and not stable on the fine mesh (lowest eigenvalue {:.3e} kPa·mm)",
                v.lowest_eigenvalue
            ),
            _ => String::new(),
        },
        if b.binding.is_empty() {
            "no constraint or bound".to_string()
        } else {
            b.binding.join("; ")
        },
        b.counts
            .iter()
            .find(|c| c.n_c == b.n_c)
            .and_then(|c| c.stop.clone())
            .unwrap_or_default(),
        b.physics_note
            .as_ref()
            .map_or(String::new(), |n| format!("; physics: {n}"))
    )
}
