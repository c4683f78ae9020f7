//! Writing a simulation's files (all atomically: temp file + rename).

use std::path::Path;

use anyhow::{Context, Result};
use kiri_mesh::write_atomic;
use kiri_shell::forward::Simulation;

/// Writes `shape.obj`, `shape.vtk` and `summary.json` of `sim` into `dir`
/// ([`kiri_optimize::simulation::write_simulation`]).
pub fn write_simulation<T: serde::Serialize>(
    dir: &Path,
    sim: &Simulation,
    summary: &T,
) -> Result<()> {
    kiri_optimize::simulation::write_simulation(dir, sim, summary)?;
    Ok(())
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

/// Removes the shape files a previous run left in `dir`
/// ([`kiri_optimize::simulation::remove_stale_shapes`]).
pub fn remove_stale_shapes(dir: &Path) -> Result<()> {
    kiri_optimize::simulation::remove_stale_shapes(dir)?;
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
