//! `kiri-design make-target`: write a target surface as OBJ (how `targets/` files are made).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{ensure, Result};
use clap::Args;
use kiri_mesh::TargetSurface;

/// Write a target surface (OBJ, mm). Shapes: `hemisphere` (pole at +z, rim in z = 0).
#[derive(Args)]
pub struct MakeTargetArgs {
    /// Shape.
    #[arg(long, default_value = "hemisphere")]
    pub shape: String,
    /// Radius (mm).
    #[arg(long, default_value_t = 12.73)]
    pub radius_mm: f64,
    /// Latitude rings (resolution).
    #[arg(long, default_value_t = 24)]
    pub rings: usize,
    /// Output OBJ file.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the command.
pub fn run(a: MakeTargetArgs) -> Result<()> {
    ensure!(
        a.shape == "hemisphere",
        "unknown shape '{}' (known: hemisphere)",
        a.shape
    );
    ensure!(
        a.radius_mm.is_finite() && a.radius_mm > 0.0,
        "--radius-mm must be > 0"
    );
    ensure!((2..=400).contains(&a.rings), "--rings must lie in 2..=400");
    let t = TargetSurface::hemisphere(a.radius_mm, a.rings);
    let mut obj = format!(
        "# hemisphere target, radius {} mm, {} rings; kiri-design make-target --radius-mm {} --rings {}\n",
        a.radius_mm, a.rings, a.radius_mm, a.rings
    );
    for v in &t.vertices {
        writeln!(obj, "v {:.9} {:.9} {:.9}", v[0], v[1], v[2])?;
    }
    for f in &t.faces {
        writeln!(obj, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1)?;
    }
    kiri_mesh::write_atomic(&a.out, obj.as_bytes())?;
    eprintln!(
        "{} vertices, {} faces → {}",
        t.vertices.len(),
        t.faces.len(),
        a.out.display()
    );
    Ok(())
}
