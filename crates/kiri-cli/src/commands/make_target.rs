//! `kiri-design make-target`: write a target surface as OBJ (how `targets/` files are made).
//! The shapes, their parameters and checks are kiri-optimize's [`ShapeSpec`], the same
//! definition a pipeline file's generated targets use.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use kiri_optimize::target_spec::{ShapeKind, ShapeSpec, DEFAULT_RADIUS_MM, DEFAULT_RINGS};

/// The surfaces `make-target` can write (all surfaces of revolution about z, apex at +z,
/// rim in z = 0): the command-line names of [`ShapeKind`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Shape {
    /// Hemisphere of radius `--radius-mm`.
    Hemisphere,
    /// Spherical cap: sphere radius `--radius-mm`, half-angle `--angle-deg`.
    Cap,
    /// Paraboloid z = H(1 − r²/R²): rim radius `--radius-mm` R, height `--height-mm` H.
    Paraboloid,
}

impl From<Shape> for ShapeKind {
    fn from(s: Shape) -> ShapeKind {
        match s {
            Shape::Hemisphere => ShapeKind::Hemisphere,
            Shape::Cap => ShapeKind::Cap,
            Shape::Paraboloid => ShapeKind::Paraboloid,
        }
    }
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
    #[arg(long, default_value_t = DEFAULT_RADIUS_MM)]
    pub radius_mm: f64,
    /// Half-angle of a `cap` seen from the sphere's centre (degrees, 0 < θ < 180).
    #[arg(long)]
    pub angle_deg: Option<f64>,
    /// Apex height of a `paraboloid` above its rim (mm, > 0).
    #[arg(long)]
    pub height_mm: Option<f64>,
    /// Rings along the meridian, 2..=400 (resolution; the triangles' size is about the
    /// meridian length divided by this).
    #[arg(long, default_value_t = DEFAULT_RINGS)]
    pub rings: usize,
    /// Output OBJ file.
    #[arg(long)]
    pub out: PathBuf,
}

impl MakeTargetArgs {
    /// The shape the options describe.
    fn spec(&self) -> ShapeSpec {
        ShapeSpec {
            kind: self.shape.into(),
            radius_mm: self.radius_mm,
            angle_deg: self.angle_deg,
            height_mm: self.height_mm,
            rings: self.rings,
        }
    }
}

/// Builds the surface `a` asks for and the OBJ header line; a bad option is named by its
/// flag (`--angle-deg: …`).
fn surface(a: &MakeTargetArgs) -> Result<(kiri_mesh::TargetSurface, String)> {
    let spec = a.spec();
    let t = spec.surface().map_err(|e| {
        super::design::BadInput(format!("--{}: {}", e.field.replace('_', "-"), e.message))
    })?;
    Ok((t, spec.obj_header()))
}

/// Runs the command.
pub fn run(a: MakeTargetArgs) -> Result<()> {
    let (t, header) = surface(&a)?;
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
    use kiri_mesh::TargetSurface;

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
        let mut a = args(Shape::Hemisphere, None, None);
        a.rings = 1;
        let e = surface(&a).unwrap_err().to_string();
        assert!(e.starts_with("--rings: "), "{e}");
        let e = surface(&args(Shape::Cap, Some(180.0), None))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("--angle-deg: "), "{e}");
    }

    #[test]
    fn the_shipped_targets_are_what_make_target_writes() {
        // Each shipped target, regenerated by the command in its first line, byte for byte.
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        for (file, mut a) in [
            (
                "targets/cap-20mm-45deg.obj",
                args(Shape::Cap, Some(45.0), None),
            ),
            (
                "targets/paraboloid.obj",
                args(Shape::Paraboloid, None, Some(8.0)),
            ),
            (
                "targets/hemisphere.obj",
                MakeTargetArgs {
                    radius_mm: DEFAULT_RADIUS_MM,
                    ..args(Shape::Hemisphere, None, None)
                },
            ),
        ] {
            a.out = std::env::temp_dir().join(format!(
                "kiri-make-target-shipped-{}-{}",
                std::process::id(),
                file.replace('/', "-")
            ));
            let out = a.out.clone();
            run(a).unwrap();
            let made = std::fs::read(&out).unwrap();
            std::fs::remove_file(&out).unwrap();
            let shipped = std::fs::read(root.join(file)).unwrap();
            assert!(
                made == shipped,
                "{file} differs from what make-target writes"
            );
        }
    }
}
