//! The files a design run writes into its output folder (`design.json`, `history.csv`,
//! `cuts.svg`, `cuts.dxf`, `shape.obj`, `shape.vtk`, `report.md` and its pictures), each atomically, and
//! the reference designs measured beside the result. Shared by `kiri-design design` and the
//! pipeline, so that both hand back the same artifacts.

use std::path::Path;

use kiri_adjoint::target_distance::TargetDistance;
use kiri_mesh::TargetSurface;
use kiri_shell::design::Design;
use rayon::prelude::*;

use crate::artifacts::{ArtifactError, BEST_PER_NC_PNG, DISTANCE_MAP_PNG, HISTORY_PNG};
use crate::artifacts::{CUTS_DXF, CUTS_SVG, HISTORY_CSV, REPORT_MD, SHAPE_VIEWS_PNG};
use crate::search::{verify_design, Outcome, Request};
use crate::summary::{count_rows, verified, Reference, ResultBlock};

/// File name of the design file (the design and its `result` block).
pub const DESIGN_JSON: &str = "design.json";
/// File name of the fine equilibrium placed on the target (OBJ, mm).
pub const SHAPE_OBJ: &str = "shape.obj";
/// File name of the same shape with per-vertex distances (legacy VTK, mm).
pub const SHAPE_VTK: &str = "shape.vtk";

/// Every file a design run may write into its folder: removed before a new run writes, so
/// that a run's files are never mixed with an earlier run's.
pub const ALL_FILES: [&str; 11] = [
    DESIGN_JSON,
    HISTORY_CSV,
    CUTS_SVG,
    CUTS_DXF,
    SHAPE_OBJ,
    SHAPE_VTK,
    REPORT_MD,
    SHAPE_VIEWS_PNG,
    DISTANCE_MAP_PNG,
    HISTORY_PNG,
    BEST_PER_NC_PNG,
];

/// Serializes `value` as pretty JSON (with a final newline) to `path`, atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), ArtifactError> {
    let mut text = serde_json::to_string_pretty(value)
        .map_err(|e| ArtifactError::InvalidData(format!("{}: {e}", path.display())))?;
    text.push('\n');
    kiri_mesh::write_atomic(path, text.as_bytes()).map_err(|e| ArtifactError::io(path, e))
}

/// Removes the files of [`ALL_FILES`] that an earlier run left in `dir` (missing ones are
/// fine).
pub fn remove_stale(dir: &Path) -> Result<(), ArtifactError> {
    for name in ALL_FILES {
        let path = dir.join(name);
        match std::fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(ArtifactError::io(path, e)),
        }
    }
    Ok(())
}

/// Measures each reference design `(name, λ, design)` against `target` the same way as the
/// result (on its own mesh, from flat), in parallel on the current rayon pool; results in
/// input order. `say` is told which one starts.
pub fn measure_references(
    references: &[(String, f64, Design)],
    distance: &TargetDistance,
    target_size_mm: f64,
    say: &(dyn Fn(String) + Sync),
) -> Vec<Reference> {
    references
        .par_iter()
        .map(|(name, l, d)| {
            say(format!("measuring reference {name} at λ = {l}"));
            Reference {
                design: name.clone(),
                lambda: *l,
                verified: verify_design(d.clone(), distance).map(|v| verified(target_size_mm, &v)),
            }
        })
        .collect()
}

/// The content of `design.json`: with a winner (`block`), the winner's design at the
/// verification edge (a design file `simulate` accepts) with `result` = `block`; without
/// one, only `result: {reached: false, counts}`.
pub fn design_file(
    req: &Request,
    outcome: &Outcome,
    block: Option<&ResultBlock>,
) -> Result<serde_json::Value, ArtifactError> {
    let (Some(b), Some(best)) = (block, outcome.best) else {
        return Ok(
            serde_json::json!({ "result": { "reached": false, "counts": count_rows(outcome) } }),
        );
    };
    let design = winner_design(req, outcome, best)?;
    let mut value = serde_json::to_value(&design)
        .map_err(|e| ArtifactError::InvalidData(format!("design: {e}")))?;
    value["result"] = serde_json::to_value(b)
        .map_err(|e| ArtifactError::InvalidData(format!("result block: {e}")))?;
    Ok(value)
}

/// The design of the cut count `best` (an index into `outcome.counts`) at the verification
/// edge, with self-contact on when its state was solved with it (as the verification ran).
fn winner_design(req: &Request, outcome: &Outcome, best: usize) -> Result<Design, ArtifactError> {
    let best = &outcome.counts[best];
    let (space, _) = req
        .space(best.n_c, &outcome.shape)
        .map_err(ArtifactError::InvalidData)?;
    let state = best
        .state()
        .ok_or_else(|| ArtifactError::InvalidData("the winner has no state".into()))?;
    let mut design = space.design(&state.p, req.verify_edge_mm);
    if state.contact.is_some() {
        design.solver_mut().contact.enabled = true;
    }
    Ok(design)
}

/// The fine equilibrium of a verification placed onto its target (mm): what `shape.obj`
/// holds.
pub fn placed_shape(v: &crate::search::Verification) -> Vec<[f64; 3]> {
    let sim = &v.simulation;
    v.alignment.apply(&sim.x, sim.scene.mesh.vertices.len())
}

/// Writes a search's files into `out` (which must exist): `history.csv` always; with a
/// winner (`block`), `cuts.svg`, `cuts.dxf`, `design.json` (the winner at the verification edge, with
/// `result` = `block`), `shape.obj`/`shape.vtk` when the fine verification ran, and
/// `report.md` with its pictures; without one, a `design.json` holding only
/// `result: {reached: false, counts}`.
pub fn write_design_outputs(
    out: &Path,
    req: &Request,
    outcome: &Outcome,
    block: Option<&ResultBlock>,
    target: &TargetSurface,
) -> Result<(), ArtifactError> {
    let history = crate::summary::history_rows(outcome);
    crate::artifacts::write_history_csv(&out.join(HISTORY_CSV), &history)?;
    let value = design_file(req, outcome, block)?;
    let (Some(b), Some(_)) = (block, outcome.best) else {
        return write_json(&out.join(DESIGN_JSON), &value);
    };
    let pattern = crate::summary::cut_pattern(b, &req.layers);
    crate::artifacts::write_cuts_svg(&out.join(CUTS_SVG), &pattern)?;
    crate::artifacts::write_cuts_dxf(&out.join(CUTS_DXF), &pattern)?;
    write_json(&out.join(DESIGN_JSON), &value)?;
    if let Some(Ok(v)) = &outcome.verified {
        let sim = &v.simulation;
        let placed = placed_shape(v);
        let faces = &sim.scene.mesh.faces;
        let obj = out.join(SHAPE_OBJ);
        kiri_mesh::write_obj(&obj, &placed, faces).map_err(|e| ArtifactError::io(obj, e))?;
        let vtk = out.join(SHAPE_VTK);
        kiri_mesh::write_vtk_fields(
            &vtk,
            "kiri-design design placed on its target (mm)",
            &placed,
            faces,
            &[("top_layer_coverage", &sim.scene.coverage)],
            &[("distance_mm", &v.vertex_distances_mm)],
            &[],
        )
        .map_err(|e| ArtifactError::io(vtk, e))?;
    }
    if let Some(data) = crate::summary::report_data(b, outcome, target) {
        crate::artifacts::write_report(out, &data)?;
    }
    Ok(())
}
