//! What a design search reports: the `result` block of `design.json`, per-count rows, and
//! which constraints bind at the winner.

use serde::Serialize;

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
    /// RMS over the target's size √area (%).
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
    /// SQP iterations (trials).
    pub trials: usize,
    /// Why the SQP stopped.
    pub stop: Option<String>,
}

/// The `result` block of `design.json`.
#[derive(Clone, Debug, Serialize)]
pub struct ResultBlock {
    /// Target file.
    pub target: String,
    /// Target size √area (mm).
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
    /// Fine-mesh figures (the ones to trust), if the verification ran.
    pub verified: Option<Verified>,
    /// Why the verification failed, if it did.
    pub verification_error: Option<String>,
    /// Fine RMS minus design-mesh RMS (mm): the design mesh's discretization error.
    pub discretization_error_mm: Option<f64>,
    /// Constraints and bounds active at the result.
    pub binding: Vec<String>,
    /// The runner-up's cut count and fine figures.
    pub runner_up: Option<(usize, Option<Verified>)>,
    /// Every cut count searched.
    pub counts: Vec<CountRow>,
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
        note: c
            .failure
            .clone()
            .or_else(|| st.and_then(|s| s.infeasibility())),
        trials: c.sqp.as_ref().map_or(0, |s| s.trials.len()),
        stop: c.sqp.as_ref().map(|s| s.stop.clone()),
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
        discretization_error_mm: fine
            .as_ref()
            .map(|f| f.distances.rms_mm - state.fit.alignment.rms_mm),
        verified: fine,
        verification_error: outcome
            .verified
            .as_ref()
            .and_then(|r| r.as_ref().err().cloned()),
        binding: binding(&space, &p, margin_ratio),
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

/// Every SQP trial of every cut count, as CSV with a header naming each column's unit.
pub fn history_csv(outcome: &Outcome) -> String {
    let mut s = String::from(
        "n_c,iteration,gap_rad,inner_ratio,lambda,radius_mm,objective,rms_mm,trust_radius,margin_ratio,violation_mm,accepted,wall_s,note\n",
    );
    for c in &outcome.counts {
        let Some(sqp) = &c.sqp else { continue };
        for t in &sqp.trials {
            s.push_str(&format!(
                "{},{},{:.6},{:.6},{:.6},{:.4},{:.6e},{:.5},{:.4},{:.4},{:.4},{},{:.2},\"{}\"\n",
                c.n_c,
                t.iteration,
                t.p[0],
                t.p[1],
                t.p[2],
                t.p[3],
                t.objective,
                t.rms_mm,
                t.trust_radius,
                t.margin_ratio,
                t.violation_mm,
                t.accepted,
                t.wall_s,
                t.note.replace('"', "'")
            ));
        }
    }
    s
}
