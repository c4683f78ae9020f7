//! Writing a simulation's files (all atomically: temp file + rename).

use std::path::Path;

use anyhow::{Context, Result};
use kiri_mesh::{write_atomic, write_obj, write_vtk};
use kiri_shell::forward::Simulation;

/// Writes `shape.obj` and `shape.vtk` of `sim` (in the canonical frame, with the
/// rigid-motion-free displacement; docs/formats.md) and `summary` as `summary.json` into
/// `dir` (created if needed).
pub fn write_simulation<T: serde::Serialize>(
    dir: &Path,
    sim: &Simulation,
    summary: &T,
) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating output directory {}", dir.display()))?;
    let shape = sim
        .canonical_shape()
        .context("placing the shape in the canonical frame")?;
    let (pos, disp) = (&shape.positions, &shape.displacements);
    let faces = &sim.scene.mesh.faces;
    write_obj(&dir.join("shape.obj"), pos, faces).context("writing shape.obj")?;
    write_vtk(
        &dir.join("shape.vtk"),
        "kiri-design equilibrium shape (mm)",
        pos,
        faces,
        &[("top_layer_coverage", &sim.scene.coverage)],
        &[("displacement_mm", disp)],
    )
    .context("writing shape.vtk")?;
    write_json(&dir.join("summary.json"), summary)
}

/// Creates `dir` if needed and checks that a file can be written in it: run before any
/// work, so that a bad output path is reported at once, not after a long solve.
pub fn prepare_out_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating output directory {}", dir.display()))?;
    let probe = dir.join(".kiri-design-write-check.tmp");
    std::fs::write(&probe, b"")
        .with_context(|| format!("output directory {} is not writable", dir.display()))?;
    std::fs::remove_file(&probe).ok();
    Ok(())
}

/// Removes the shape files a previous run left in `dir`, so that a failed run's
/// `summary.json` never sits beside another run's shapes.
pub fn remove_stale_shapes(dir: &Path) -> Result<()> {
    for name in ["shape.obj", "shape.vtk"] {
        let path = dir.join(name);
        match std::fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e).with_context(|| format!("removing stale {}", path.display())),
        }
    }
    Ok(())
}

/// Serializes `value` as pretty JSON to `path` atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    write_atomic(path, text.as_bytes()).with_context(|| format!("writing {}", path.display()))
}

/// Writes `text` to stdout; a closed pipe (e.g. `| head`) ends the output quietly instead
/// of panicking.
pub fn print_stdout(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(e.into()),
    }
}
