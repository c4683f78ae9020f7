//! The cut pattern as a DXF drawing (`cuts.dxf`), for laser software that prefers DXF to SVG.
//!
//! AutoCAD 2000 format (`$INSUNITS` = millimetres), coordinates in mm, seen from +z: the top
//! layer centred at the origin (layer `top-layer`: one closed LWPOLYLINE whose arcs are exact
//! bulges, not polylines; a CIRCLE when uncut) and the bottom layer, a CIRCLE of radius R,
//! centred at (2R + 5 mm, 0) (layer `bottom-layer`, cut while the sheet is prestretched by λ,
//! as in `cuts.svg`). Cut lines only: the labels are in `cuts.svg` and `design.json`.
//!
//! The header's dates are fixed at 2000-01-01 00:00 and its GUIDs are nil, so the same design
//! gives the same bytes (the writer's defaults are the current time and random GUIDs).

use std::path::Path;

use chrono::{Local, TimeZone, Utc};
use dxf::entities::{Circle, Entity, EntityType, LwPolyline};
use dxf::enums::{AcadVersion, Units};
use dxf::tables::Layer;
use dxf::{Drawing, LwPolylineVertex, Point};

use super::cut_outline::top_layer_outline;
use super::cuts_svg::CutPattern;
use super::error::ArtifactError;

/// File name of the DXF cut pattern in the output directory.
pub const CUTS_DXF: &str = "cuts.dxf";

/// Gap between the two pieces (mm).
const SPACING_MM: f64 = 5.0;

/// DXF layer of the top layer's outline.
pub const TOP_LAYER: &str = "top-layer";
/// DXF layer of the bottom layer's outline.
pub const BOTTOM_LAYER: &str = "bottom-layer";

/// The cut pattern as a DXF drawing (see the module docs for the layout).
pub fn cuts_dxf(p: &CutPattern) -> Drawing {
    let mut drawing = Drawing::new();
    drawing.header.version = AcadVersion::R2000;
    drawing.header.default_drawing_units = Units::Millimeters;
    if let Some(local) = Local.with_ymd_and_hms(2000, 1, 1, 0, 0, 0).earliest() {
        drawing.header.creation_date = local;
        drawing.header.update_date = local;
    }
    if let Some(utc) = Utc.with_ymd_and_hms(2000, 1, 1, 0, 0, 0).single() {
        drawing.header.creation_date_universal = utc;
        drawing.header.update_date_universal = utc;
    }
    drawing.header.fingerprint_guid = uuid::Uuid::nil();
    drawing.header.version_guid = uuid::Uuid::nil();
    for name in [TOP_LAYER, BOTTOM_LAYER] {
        drawing.add_layer(Layer {
            name: name.to_string(),
            ..Default::default()
        });
    }
    let on_layer = |specific: EntityType, layer: &str| {
        let mut e = Entity::new(specific);
        e.common.layer = layer.to_string();
        e
    };
    let r = p.radius_mm;
    let corners = top_layer_outline(p);
    let top = if corners.is_empty() {
        EntityType::Circle(Circle::new(Point::origin(), r))
    } else {
        let mut outline = LwPolyline::default();
        outline.set_is_closed(true);
        outline.vertices = corners
            .iter()
            .map(|c| LwPolylineVertex {
                x: c.radius_mm * c.angle_rad.cos(),
                y: c.radius_mm * c.angle_rad.sin(),
                // The bulge of an arc of sweep φ is tan(φ/4), positive counter-clockwise.
                bulge: (0.25 * c.arc_to_next_rad).tan(),
                ..Default::default()
            })
            .collect();
        EntityType::LwPolyline(outline)
    };
    drawing.add_entity(on_layer(top, TOP_LAYER));
    let bottom = Circle::new(Point::new(2.0 * r + SPACING_MM, 0.0, 0.0), r);
    drawing.add_entity(on_layer(EntityType::Circle(bottom), BOTTOM_LAYER));
    drawing
}

/// Checks `p` and writes its DXF atomically to `path` (usually `<out>/cuts.dxf`).
pub fn write_cuts_dxf(path: &Path, p: &CutPattern) -> Result<(), ArtifactError> {
    p.check()?;
    let mut bytes = Vec::new();
    cuts_dxf(p)
        .save(&mut bytes)
        .map_err(|e| ArtifactError::InvalidData(format!("cannot encode {CUTS_DXF}: {e}")))?;
    kiri_mesh::write_atomic(path, &bytes).map_err(|e| ArtifactError::io(path, e))
}

#[cfg(test)]
mod tests {
    use std::f64::consts::{PI, TAU};

    use super::*;

    fn pattern(n_c: usize, gap_rad: f64, inner_ratio: f64) -> CutPattern {
        CutPattern {
            radius_mm: 20.0,
            n_c,
            gap_rad,
            inner_ratio,
            phase_rad: 0.3,
            lambda: 1.25,
            layers_label: "paper-vhb".into(),
            alpha: n_c as f64 * gap_rad * (1.0 - inner_ratio * inner_ratio) / TAU,
            title: String::new(),
        }
    }

    /// Round trip through the DXF text: the entities read back, per layer.
    fn reread(p: &CutPattern) -> Vec<Entity> {
        let mut bytes = Vec::new();
        cuts_dxf(p).save(&mut bytes).unwrap();
        let d = Drawing::load(&mut bytes.as_slice()).unwrap();
        assert_eq!(d.header.default_drawing_units, Units::Millimeters);
        d.entities().cloned().collect()
    }

    /// Area enclosed by a closed bulged polyline: the polygon's shoelace area plus, per arc,
    /// the circular segment between chord and arc (r²(φ − sin φ)/2, φ = 4·atan(bulge)).
    fn enclosed_area(v: &[LwPolylineVertex]) -> f64 {
        let mut area = 0.0;
        for (k, a) in v.iter().enumerate() {
            let b = &v[(k + 1) % v.len()];
            area += 0.5 * (a.x * b.y - b.x * a.y);
            let phi = 4.0 * a.bulge.atan();
            if phi != 0.0 {
                let chord = (b.x - a.x).hypot(b.y - a.y);
                let r = chord / (2.0 * (0.5 * phi).sin());
                area += 0.5 * r * r * (phi - phi.sin());
            }
        }
        area
    }

    #[test]
    fn top_layer_area_is_the_disc_less_the_removed_fraction() {
        // The outline's area must be πR²(1 − α), α = n_c·dθ·(1 − r̄²)/(2π), for narrow and
        // wide gaps alike (this checks every corner, arc sweep and bulge sign at once).
        for (n_c, dt, rb) in [(10, 0.1, 0.4), (6, 0.2849, 0.251), (40, 0.05, 0.7)] {
            let p = pattern(n_c, dt, rb);
            let entities = reread(&p);
            assert_eq!(entities.len(), 2);
            let top = &entities[0];
            assert_eq!(top.common.layer, TOP_LAYER);
            let EntityType::LwPolyline(ref outline) = top.specific else {
                panic!("top layer is a polyline")
            };
            assert!(outline.is_closed());
            assert_eq!(outline.vertices.len(), 4 * n_c);
            let exact = PI * 400.0 * (1.0 - p.alpha);
            let area = enclosed_area(&outline.vertices);
            assert!(
                (area - exact).abs() < 1e-9 * exact,
                "n_c = {n_c}: area {area} mm² vs πR²(1 − α) = {exact} mm²"
            );
        }
    }

    #[test]
    fn bottom_layer_is_a_circle_of_radius_r_beside_the_top_layer() {
        for n_c in [0, 10] {
            let entities = reread(&pattern(n_c, 0.1, 0.4));
            let bottom = &entities[1];
            assert_eq!(bottom.common.layer, BOTTOM_LAYER);
            let EntityType::Circle(ref c) = bottom.specific else {
                panic!("bottom layer is a circle")
            };
            assert_eq!(c.radius, 20.0);
            // The pieces do not overlap: centres 2R + spacing apart.
            assert_eq!(c.center.x, 40.0 + SPACING_MM);
            if n_c == 0 {
                let EntityType::Circle(ref t) = entities[0].specific else {
                    panic!("an uncut top layer is a circle")
                };
                assert_eq!((t.radius, t.center.x), (20.0, 0.0));
            }
        }
    }

    #[test]
    fn the_same_pattern_gives_the_same_bytes() {
        // The writer's defaults (current time, random GUIDs) would differ between the two.
        let encode = || {
            let mut bytes = Vec::new();
            cuts_dxf(&pattern(10, 0.1, 0.4)).save(&mut bytes).unwrap();
            bytes
        };
        let first = encode();
        std::thread::sleep(std::time::Duration::from_millis(1100));
        assert!(first == encode(), "cuts.dxf differs between two encodings");
    }

    #[test]
    fn invalid_patterns_are_rejected_before_writing() {
        let dir = std::env::temp_dir().join(format!("kiri-dxf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(CUTS_DXF);
        let overlapping = pattern(10, 0.7, 0.4);
        assert!(write_cuts_dxf(&path, &overlapping).is_err());
        assert!(!path.exists(), "nothing written for a bad pattern");
        write_cuts_dxf(&path, &pattern(10, 0.1, 0.4)).unwrap();
        assert!(std::fs::read_to_string(&path)
            .unwrap()
            .contains("LWPOLYLINE"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
