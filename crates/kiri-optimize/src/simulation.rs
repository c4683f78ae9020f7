//! What a forward simulation of one design hands back: its `summary.json` (with the
//! distance to a target surface when one is given), the summary of a failed solve, and its
//! shape files. Shared by `kiri-design simulate` and the Python package, so that both give
//! the same numbers and files for the same design.

use std::path::Path;

use kiri_adjoint::target_distance::{Alignment, TargetDistance};
use kiri_mesh::{write_obj, write_vtk};
use kiri_shell::design::Design;
use kiri_shell::forward::Simulation;

use crate::artifacts::ArtifactError;
use crate::design_outputs::write_json;

/// File name of the summary.
pub const SUMMARY_JSON: &str = "summary.json";
/// File name of the shape (OBJ, canonical frame).
pub const SHAPE_OBJ: &str = "shape.obj";
/// File name of the shape with its fields (legacy VTK, canonical frame).
pub const SHAPE_VTK: &str = "shape.vtk";

/// The target a simulation is measured against, with the label `summary.json` gives it
/// (the path as the user wrote it).
pub struct Target<'a> {
    /// The two-way distance to the target surface.
    pub distance: &'a TargetDistance,
    /// Its label (`target_distance.target`).
    pub label: Option<String>,
}

/// `summary.json` of a converged simulation: [`Simulation::summary`], and when `target` is
/// given a `target_distance` block (two-way RMS and max distance after optimal rigid
/// alignment, mm; the objective; ICP iterations) whose alignment is also returned.
pub fn summary_json(
    sim: &Simulation,
    target: Option<&Target>,
) -> Result<(serde_json::Value, Option<Alignment>), serde_json::Error> {
    let mut summary = serde_json::to_value(sim.summary())?;
    let Some(t) = target else {
        return Ok((summary, None));
    };
    let al = t
        .distance
        .align(&sim.x, &sim.scene.mesh.faces, sim.scene.mesh.vertices.len());
    summary["target_distance"] = serde_json::json!({
        "target": t.label,
        "rms_mm": al.rms_mm,
        "max_mm": al.max_mm,
        "objective": al.value,
        "icp_iterations": al.iterations,
        "icp_converged": al.converged,
    });
    Ok((summary, Some(al)))
}

/// `summary.json` of a failed solve of `design`: `converged: false`, the error (where the
/// solve failed: parameter value, step, residual), and the load asked for.
pub fn failure_json(design: &Design, error: &str) -> serde_json::Value {
    serde_json::json!({
        "converged": false,
        "error": error,
        "param_name": design.param_name(),
        "param": design.param(),
    })
}

/// Writes `shape.obj` and `shape.vtk` of `sim` (in the canonical frame, with per-face
/// `top_layer_coverage` and the rigid-motion-free `displacement_mm`; docs/formats.md) and
/// `summary` as `summary.json` into `dir` (created if needed), each atomically.
pub fn write_simulation<T: serde::Serialize>(
    dir: &Path,
    sim: &Simulation,
    summary: &T,
) -> Result<(), ArtifactError> {
    std::fs::create_dir_all(dir).map_err(|e| ArtifactError::io(dir, e))?;
    let shape = sim.canonical_shape().map_err(|e| {
        ArtifactError::InvalidData(format!("placing the shape in the canonical frame: {e}"))
    })?;
    let (pos, disp) = (&shape.positions, &shape.displacements);
    let faces = &sim.scene.mesh.faces;
    let obj = dir.join(SHAPE_OBJ);
    write_obj(&obj, pos, faces).map_err(|e| ArtifactError::io(&obj, e))?;
    let vtk = dir.join(SHAPE_VTK);
    write_vtk(
        &vtk,
        "kiri-design equilibrium shape (mm)",
        pos,
        faces,
        &[("top_layer_coverage", &sim.scene.coverage)],
        &[("displacement_mm", disp)],
    )
    .map_err(|e| ArtifactError::io(&vtk, e))?;
    write_json(&dir.join(SUMMARY_JSON), summary)
}

/// Removes the shape files a previous run left in `dir`, so that a failed run's
/// `summary.json` never sits beside another run's shapes.
pub fn remove_stale_shapes(dir: &Path) -> Result<(), ArtifactError> {
    for name in [SHAPE_OBJ, SHAPE_VTK] {
        let path = dir.join(name);
        match std::fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(ArtifactError::io(path, e)),
        }
    }
    Ok(())
}

/// A hint to add to the message of a failed solve of `design`: St Venant–Kirchhoff
/// bilayers fail in strongly compressed regions, where neo-Hookean layers do not (empty for
/// other designs).
pub fn failure_hint(design: &Design) -> &'static str {
    if matches!(design, Design::Bilayer(_))
        && design.material_law() == kiri_shell::design::MaterialLaw::Stvk
    {
        "\nhint: strongly compressed regions (e.g. bare gap strips at large λ on fine \
         meshes) defeat St Venant–Kirchhoff layers; try --material-law neo_hookean"
    } else {
        ""
    }
}
