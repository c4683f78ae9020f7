//! Writing the files of a reduced-model run (`simulate --model axisym|clt|auto`).

use std::path::Path;

use anyhow::{Context, Result};
use kiri_mesh::{write_atomic, write_obj, write_vtk};
use kiri_shell::reduced::select::AxisymRun;

use super::output::write_json;

/// Angular segments of the surface of revolution written for an axisymmetric state.
const SEGMENTS: usize = 96;

/// Writes `shape.obj` and `shape.vtk` (the surface of revolution, in the canonical frame:
/// centre of mass on the axis at height 0, apex up; per-vertex `displacement_mm` from the
/// flat reference), `profile.csv` (the meridian: R, r, z in mm) and `summary.json`.
pub fn write_axisym<T: serde::Serialize>(dir: &Path, run: &AxisymRun, summary: &T) -> Result<()> {
    let (pos, faces) = run.model.revolve_canonical(&run.state, SEGMENTS, 1);
    let prof = run.state.profile();
    let nodes = &run.model.nodes;
    // Reference positions of the same vertices (centre, then rings at the node radii).
    let mut disp = Vec::with_capacity(pos.len());
    disp.push([pos[0][0], pos[0][1], pos[0][2]]);
    for &r0 in &nodes[1..] {
        for k in 0..SEGMENTS {
            let t = 2.0 * std::f64::consts::PI * k as f64 / SEGMENTS as f64;
            let p = pos[disp.len()];
            disp.push([p[0] - r0 * t.cos(), p[1] - r0 * t.sin(), p[2]]);
        }
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_obj(&dir.join("shape.obj"), &pos, &faces).context("writing shape.obj")?;
    write_vtk(
        &dir.join("shape.vtk"),
        "kiri-design axisymmetric equilibrium shape (mm)",
        &pos,
        &faces,
        &[("top_layer_coverage", &vec![1.0; faces.len()])],
        &[("displacement_mm", &disp)],
    )
    .context("writing shape.vtk")?;
    let mut csv = String::from("R_mm,r_mm,z_mm\n");
    for (r0, (r, z)) in nodes.iter().zip(&prof) {
        csv.push_str(&format!("{r0:.9},{r:.9},{z:.9}\n"));
    }
    write_atomic(&dir.join("profile.csv"), csv.as_bytes()).context("writing profile.csv")?;
    write_json(&dir.join("summary.json"), summary)
}
