//! `kiri-design make-target`: write a target surface as OBJ (how `targets/` files are made).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{bail, ensure, Context, Result};
use clap::{Args, ValueEnum};
use kiri_mesh::TargetSurface;

/// The surfaces `make-target` can write (all surfaces of revolution about z, apex at +z,
/// rim in z = 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Shape {
    /// Hemisphere of radius `--radius-mm`.
    Hemisphere,
    /// Spherical cap: sphere radius `--radius-mm`, half-angle `--angle-deg`.
    Cap,
    /// Paraboloid z = H(1 − r²/R²): rim radius `--radius-mm` R, height `--height-mm` H.
    Paraboloid,
}

/// Write a target surface (OBJ, mm): a hemisphere, a spherical cap or a paraboloid, apex at
/// +z, rim in z = 0, with roughly uniform triangles.
///
/// Example: `kiri-design make-target --shape cap --radius-mm 20 --angle-deg 45
/// --out targets/cap-20mm-45deg.obj`
#[derive(Args)]
pub struct MakeTargetArgs {
    /// Shape.
    #[arg(long, value_enum, default_value_t = Shape::Hemisphere)]
    pub shape: Shape,
    /// Radius (mm): the sphere's for `hemisphere` and `cap`, the rim's for `paraboloid`.
    #[arg(long, default_value_t = 12.73)]
    pub radius_mm: f64,
    /// Half-angle of a `cap` seen from the sphere's centre (degrees, 0 < θ < 180).
    #[arg(long)]
    pub angle_deg: Option<f64>,
    /// Apex height of a `paraboloid` above its rim (mm, > 0).
    #[arg(long)]
    pub height_mm: Option<f64>,
    /// Rings along the meridian (resolution; the triangles' size is about the meridian
    /// length divided by this).
    #[arg(long, default_value_t = 24)]
    pub rings: usize,
    /// Output OBJ file.
    #[arg(long)]
    pub out: PathBuf,
}

/// Builds the surface `a` asks for, with a one-line description and the command that makes it.
fn surface(a: &MakeTargetArgs) -> Result<(TargetSurface, String)> {
    ensure!(
        a.radius_mm.is_finite() && a.radius_mm > 0.0,
        "--radius-mm must be > 0"
    );
    ensure!((2..=400).contains(&a.rings), "--rings must lie in 2..=400");
    if a.shape != Shape::Cap && a.angle_deg.is_some() {
        bail!("--angle-deg applies to --shape cap only");
    }
    if a.shape != Shape::Paraboloid && a.height_mm.is_some() {
        bail!("--height-mm applies to --shape paraboloid only");
    }
    let (r, n) = (a.radius_mm, a.rings);
    Ok(match a.shape {
        Shape::Hemisphere => (
            TargetSurface::hemisphere(r, n),
            format!(
                "hemisphere target, radius {r} mm, {n} rings; \
                 kiri-design make-target --radius-mm {r} --rings {n}"
            ),
        ),
        Shape::Cap => {
            let deg = a
                .angle_deg
                .context("--shape cap needs --angle-deg (half-angle, degrees)")?;
            ensure!(
                deg.is_finite() && deg > 0.0 && deg < 180.0,
                "--angle-deg must lie strictly between 0 and 180"
            );
            (
                TargetSurface::spherical_cap(r, deg.to_radians(), n)?,
                format!(
                    "spherical cap target, sphere radius {r} mm, half-angle {deg} deg, {n} rings; \
                     kiri-design make-target --shape cap --radius-mm {r} --angle-deg {deg} --rings {n}"
                ),
            )
        }
        Shape::Paraboloid => {
            let h = a
                .height_mm
                .context("--shape paraboloid needs --height-mm (apex height, mm)")?;
            ensure!(h.is_finite() && h > 0.0, "--height-mm must be > 0");
            (
                TargetSurface::paraboloid(r, h, n)?,
                format!(
                    "paraboloid target z = H(1 - r^2/R^2), R {r} mm, H {h} mm, {n} rings; \
                     kiri-design make-target --shape paraboloid --radius-mm {r} --height-mm {h} --rings {n}"
                ),
            )
        }
    })
}

/// Runs the command.
pub fn run(a: MakeTargetArgs) -> Result<()> {
    let (t, header) = surface(&a)?;
    // What is written must be a target `--target` accepts.
    let t = TargetSurface::from_triangles(t.vertices, t.faces, "generated surface")?;
    let mut obj = format!("# {header}\n");
    for v in &t.vertices {
        writeln!(obj, "v {:.9} {:.9} {:.9}", v[0], v[1], v[2])?;
    }
    for f in &t.faces {
        writeln!(obj, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1)?;
    }
    kiri_mesh::write_atomic(&a.out, obj.as_bytes())
        .with_context(|| format!("cannot write {}", a.out.display()))?;
    eprintln!(
        "{} vertices, {} faces, area {:.3} mm² → {}",
        t.vertices.len(),
        t.faces.len(),
        t.area(),
        a.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(shape: Shape, angle_deg: Option<f64>, height_mm: Option<f64>) -> MakeTargetArgs {
        MakeTargetArgs {
            shape,
            radius_mm: 20.0,
            angle_deg,
            height_mm,
            rings: 24,
            out: std::env::temp_dir().join(format!("kiri-make-target-{}.obj", std::process::id())),
        }
    }

    #[test]
    fn written_cap_loads_back_with_its_area() {
        let a = args(Shape::Cap, Some(45.0), None);
        let out = a.out.clone();
        run(a).unwrap();
        let t = TargetSurface::load_obj(&out).unwrap();
        let exact = std::f64::consts::TAU * 400.0 * (1.0 - 45f64.to_radians().cos());
        assert!((t.area() - exact).abs() < 0.01 * exact);
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(
            text.starts_with("# spherical cap target"),
            "{}",
            &text[..80]
        );
        std::fs::remove_file(out).unwrap();
    }

    #[test]
    fn options_are_checked() {
        assert!(surface(&args(Shape::Cap, None, None)).is_err());
        assert!(surface(&args(Shape::Cap, Some(180.0), None)).is_err());
        assert!(surface(&args(Shape::Paraboloid, None, None)).is_err());
        assert!(surface(&args(Shape::Paraboloid, None, Some(-1.0))).is_err());
        assert!(surface(&args(Shape::Hemisphere, Some(45.0), None)).is_err());
        assert!(surface(&args(Shape::Cap, Some(45.0), Some(8.0))).is_err());
        assert!(surface(&args(Shape::Paraboloid, None, Some(8.0))).is_ok());
    }
}
