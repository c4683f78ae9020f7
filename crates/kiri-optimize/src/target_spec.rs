//! A generated target surface named by its parameters (the shapes `kiri-design make-target`
//! writes): a hemisphere, a spherical cap or a paraboloid, apex at +z, rim in z = 0 (mm).

use kiri_mesh::TargetSurface;
use serde::{Deserialize, Serialize};

/// Which surface of revolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeKind {
    /// Hemisphere of radius `radius_mm`.
    Hemisphere,
    /// Spherical cap: sphere radius `radius_mm`, half-angle `angle_deg`.
    Cap,
    /// Paraboloid z = H(1 − r²/R²): rim radius `radius_mm` R, apex height `height_mm` H.
    Paraboloid,
}

/// Radius (mm) when none is given: the paper's hemisphere, 40/π mm rounded as in
/// `targets/hemisphere.obj`.
pub const DEFAULT_RADIUS_MM: f64 = 12.73;
/// Rings along the meridian when none are given (as `make-target`).
pub const DEFAULT_RINGS: usize = 24;

fn default_radius() -> f64 {
    DEFAULT_RADIUS_MM
}

fn default_rings() -> usize {
    DEFAULT_RINGS
}

/// A generated target: kind and parameters, as written in a pipeline file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeSpec {
    /// Which surface.
    pub kind: ShapeKind,
    /// Radius (mm): the sphere's for `hemisphere` and `cap`, the rim's for `paraboloid`
    /// [12.73].
    #[serde(default = "default_radius")]
    pub radius_mm: f64,
    /// Half-angle of a `cap` seen from the sphere's centre (degrees, 0 < θ < 180).
    #[serde(default)]
    pub angle_deg: Option<f64>,
    /// Apex height of a `paraboloid` above its rim (mm, > 0).
    #[serde(default)]
    pub height_mm: Option<f64>,
    /// Rings along the meridian, 2..=400 [24].
    #[serde(default = "default_rings")]
    pub rings: usize,
}

/// A shape parameter that is missing, out of range or does not apply: the field and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ShapeError {
    /// The field at fault (`radius_mm`, `angle_deg`, `height_mm`, `rings`).
    pub field: &'static str,
    /// What is wrong with it.
    pub message: String,
}

fn fail(field: &'static str, message: impl Into<String>) -> ShapeError {
    ShapeError {
        field,
        message: message.into(),
    }
}

impl ShapeSpec {
    /// Checks the parameters (each error names its field).
    pub fn check(&self) -> Result<(), ShapeError> {
        if !(self.radius_mm.is_finite() && self.radius_mm > 0.0) {
            return Err(fail(
                "radius_mm",
                format!("{} must be > 0 (mm)", self.radius_mm),
            ));
        }
        if !(2..=400).contains(&self.rings) {
            return Err(fail("rings", format!("{} must lie in 2..=400", self.rings)));
        }
        match (self.kind, self.angle_deg) {
            (ShapeKind::Cap, None) => {
                return Err(fail("angle_deg", "a cap needs its half-angle (degrees)"))
            }
            (ShapeKind::Cap, Some(a)) if !(a.is_finite() && a > 0.0 && a < 180.0) => {
                return Err(fail(
                    "angle_deg",
                    format!("{a} must lie strictly between 0 and 180 (degrees)"),
                ))
            }
            (ShapeKind::Cap, _) | (_, None) => {}
            (_, Some(_)) => return Err(fail("angle_deg", "applies to kind \"cap\" only")),
        }
        match (self.kind, self.height_mm) {
            (ShapeKind::Paraboloid, None) => {
                return Err(fail("height_mm", "a paraboloid needs its apex height (mm)"))
            }
            (ShapeKind::Paraboloid, Some(h)) if !(h.is_finite() && h > 0.0) => {
                return Err(fail("height_mm", format!("{h} must be > 0 (mm)")))
            }
            (ShapeKind::Paraboloid, _) | (_, None) => {}
            (_, Some(_)) => return Err(fail("height_mm", "applies to kind \"paraboloid\" only")),
        }
        Ok(())
    }

    /// The surface (checked as a loaded target would be).
    pub fn surface(&self) -> Result<TargetSurface, ShapeError> {
        self.check()?;
        let (r, n) = (self.radius_mm, self.rings);
        let t = match self.kind {
            ShapeKind::Hemisphere => TargetSurface::hemisphere(r, n),
            ShapeKind::Cap => {
                let deg = self.angle_deg.unwrap_or(f64::NAN);
                TargetSurface::spherical_cap(r, deg.to_radians(), n)
                    .map_err(|e| fail("angle_deg", e.to_string()))?
            }
            ShapeKind::Paraboloid => {
                TargetSurface::paraboloid(r, self.height_mm.unwrap_or(f64::NAN), n)
                    .map_err(|e| fail("height_mm", e.to_string()))?
            }
        };
        TargetSurface::from_triangles(t.vertices, t.faces, &self.describe())
            .map_err(|e| fail("kind", e.to_string()))
    }

    /// A one-line description, e.g. `cap R 20 mm, 45°`.
    pub fn describe(&self) -> String {
        match self.kind {
            ShapeKind::Hemisphere => format!("hemisphere ρ {} mm", self.radius_mm),
            ShapeKind::Cap => format!(
                "cap ρ {} mm, {}°",
                self.radius_mm,
                self.angle_deg.unwrap_or(f64::NAN)
            ),
            ShapeKind::Paraboloid => format!(
                "paraboloid R {} mm, H {} mm",
                self.radius_mm,
                self.height_mm.unwrap_or(f64::NAN)
            ),
        }
    }

    /// The first line of the OBJ file `make-target` writes: what the surface is and the
    /// command that makes it (without `#`).
    pub fn obj_header(&self) -> String {
        let (r, n) = (self.radius_mm, self.rings);
        match self.kind {
            ShapeKind::Hemisphere => format!(
                "hemisphere target, radius {r} mm, {n} rings; \
                 kiri-design make-target --radius-mm {r} --rings {n}"
            ),
            ShapeKind::Cap => {
                let deg = self.angle_deg.unwrap_or(f64::NAN);
                format!(
                    "spherical cap target, sphere radius {r} mm, half-angle {deg} deg, {n} rings; \
                     kiri-design make-target --shape cap --radius-mm {r} --angle-deg {deg} --rings {n}"
                )
            }
            ShapeKind::Paraboloid => {
                let h = self.height_mm.unwrap_or(f64::NAN);
                format!(
                    "paraboloid target z = H(1 - r^2/R^2), R {r} mm, H {h} mm, {n} rings; \
                     kiri-design make-target --shape paraboloid --radius-mm {r} --height-mm {h} --rings {n}"
                )
            }
        }
    }

    /// The default name of a target of this shape (`hemisphere`, `cap`, `paraboloid`).
    pub fn default_name(&self) -> &'static str {
        match self.kind {
            ShapeKind::Hemisphere => "hemisphere",
            ShapeKind::Cap => "cap",
            ShapeKind::Paraboloid => "paraboloid",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(kind: ShapeKind, angle_deg: Option<f64>, height_mm: Option<f64>) -> ShapeSpec {
        ShapeSpec {
            kind,
            radius_mm: 20.0,
            angle_deg,
            height_mm,
            rings: 12,
        }
    }

    #[test]
    fn surfaces_have_their_closed_form_areas() {
        let cap = spec(ShapeKind::Cap, Some(45.0), None).surface().unwrap();
        let exact = std::f64::consts::TAU * 400.0 * (1.0 - 45f64.to_radians().cos());
        assert!((cap.area() - exact).abs() < 0.01 * exact, "{}", cap.area());
        let hemi = spec(ShapeKind::Hemisphere, None, None).surface().unwrap();
        let exact = std::f64::consts::TAU * 400.0;
        assert!(
            (hemi.area() - exact).abs() < 0.01 * exact,
            "{}",
            hemi.area()
        );
    }

    #[test]
    fn each_bad_parameter_is_named() {
        let field = |s: ShapeSpec| s.surface().unwrap_err().field;
        assert_eq!(field(spec(ShapeKind::Cap, None, None)), "angle_deg");
        assert_eq!(field(spec(ShapeKind::Cap, Some(180.0), None)), "angle_deg");
        assert_eq!(field(spec(ShapeKind::Paraboloid, None, None)), "height_mm");
        assert_eq!(
            field(spec(ShapeKind::Paraboloid, None, Some(-1.0))),
            "height_mm"
        );
        assert_eq!(
            field(spec(ShapeKind::Hemisphere, Some(45.0), None)),
            "angle_deg"
        );
        let mut s = spec(ShapeKind::Hemisphere, None, None);
        s.radius_mm = f64::NAN;
        assert_eq!(field(s.clone()), "radius_mm");
        s.radius_mm = 5.0;
        s.rings = 1;
        assert_eq!(field(s), "rings");
    }
}
