//! The cut pattern as a true-scale SVG a laser cutter takes as is (`cuts.svg`).
//!
//! One file, two pieces side by side: the **top layer** (left; the disc minus the wedge
//! gaps, one closed outline) and the **bottom layer** (right; a circle of radius R). Sizes
//! are in mm: `width`/`height` carry the `mm` unit and the viewBox is in mm, so one user
//! unit is one millimetre and Inkscape opens it at the right size. Cut lines are red
//! (`#ff0000`) hairlines (0.01 mm), stroke only, no fill; arcs are SVG arc commands (exact
//! circles, not polylines). Each piece is an Inkscape layer (`top-layer`, `bottom-layer`).
//! The text (captions and the label block with n_c, α, r̄, dθ, R, λ, the narrowest gap and
//! petal, and the layer names) sits in the layer `labels`, outside the cut lines, as grey
//! filled text with no stroke: hide or delete that layer before cutting if the laser
//! software would engrave it.
//!
//! The bottom layer is cut from the sheet **while it is prestretched** (equibiaxially, by
//! λ), as a circle of radius R: R is the bonded (reference) radius of both layers.

use std::f64::consts::{PI, TAU};
use std::fmt::Write as _;
use std::path::Path;

use super::cut_outline::top_layer_outline;
use super::error::ArtifactError;

/// File name of the cut pattern in the output directory.
pub const CUTS_SVG: &str = "cuts.svg";

/// Stroke width of the cut lines (mm): a hairline.
pub const HAIRLINE_MM: f64 = 0.01;

/// Margin around and between the pieces (mm).
const MARGIN_MM: f64 = 5.0;
/// Font size of the label block (mm).
const FONT_MM: f64 = 2.5;
/// Line pitch of the label block (mm).
const LINE_MM: f64 = 3.6;

/// A wedge cut pattern and what to print beside it. Lengths in mm, angles in rad.
#[derive(Clone, Debug, PartialEq)]
pub struct CutPattern {
    /// Disc radius R (mm): the radius both layers are bonded at, the bottom layer measured
    /// in its prestretched state.
    pub radius_mm: f64,
    /// Number of wedge gaps n_c in the top layer (0: uncut).
    pub n_c: usize,
    /// Angular width dθ of each gap (rad).
    pub gap_rad: f64,
    /// Inner radius of the gaps as a fraction r̄ of R (dimensionless, in (0, 1)).
    pub inner_ratio: f64,
    /// Angle of the centre of gap 0 (rad, counter-clockwise from +x, as in the design file).
    pub phase_rad: f64,
    /// Equibiaxial prestretch λ of the bottom layer (dimensionless, ≥ 1).
    pub lambda: f64,
    /// Names of the layers' materials (e.g. "paper-vhb: VHB 4905 on VHB 4905").
    pub layers_label: String,
    /// Fraction α of the top layer's area removed (dimensionless; for wedges
    /// `n_c·dθ·(1 − r̄²)/(2π)`).
    pub alpha: f64,
    /// First line of the label block (e.g. the target's name); empty for none.
    pub title: String,
}

impl CutPattern {
    /// Narrowest gap (mm): the arc width `r̄R·dθ` of a gap at its inner end (0 when uncut).
    pub fn narrowest_gap_mm(&self) -> f64 {
        if self.n_c == 0 {
            return 0.0;
        }
        self.inner_ratio * self.radius_mm * self.gap_rad
    }

    /// Narrowest petal (mm): the arc width `r̄R·(2π/n_c − dθ)` of the top layer between two
    /// gaps at the gaps' inner end (the whole inner circumference when uncut).
    pub fn narrowest_petal_mm(&self) -> f64 {
        let r = self.inner_ratio * self.radius_mm;
        if self.n_c == 0 {
            return TAU * self.radius_mm;
        }
        r * (TAU / self.n_c as f64 - self.gap_rad)
    }

    /// Checks that the numbers describe a drawable pattern: R > 0, λ ≥ 1, finite phase and
    /// α, and for n_c > 0: dθ > 0, 0 < r̄ < 1 and non-overlapping gaps (n_c·dθ < 2π).
    pub fn check(&self) -> Result<(), ArtifactError> {
        let bad = |what: String| Err(ArtifactError::InvalidData(format!("cut pattern: {what}")));
        if !(self.radius_mm.is_finite() && self.radius_mm > 0.0) {
            return bad(format!("radius {} mm must be > 0", self.radius_mm));
        }
        if !(self.lambda.is_finite() && self.lambda >= 1.0) {
            return bad(format!("prestretch λ = {} must be ≥ 1", self.lambda));
        }
        if !(self.phase_rad.is_finite() && self.alpha.is_finite()) {
            return bad(format!(
                "phase {} rad and α = {} must be finite",
                self.phase_rad, self.alpha
            ));
        }
        if self.n_c == 0 {
            return Ok(());
        }
        if !(self.gap_rad.is_finite() && self.gap_rad > 0.0) {
            return bad(format!("gap width dθ = {} rad must be > 0", self.gap_rad));
        }
        if !(self.inner_ratio > 0.0 && self.inner_ratio < 1.0) {
            return bad(format!(
                "inner ratio r̄ = {} must lie in (0, 1)",
                self.inner_ratio
            ));
        }
        if self.n_c as f64 * self.gap_rad >= TAU {
            return bad(format!(
                "{} gaps of {} rad overlap (n_c·dθ ≥ 2π)",
                self.n_c, self.gap_rad
            ));
        }
        Ok(())
    }
}

/// A length (mm) with up to 9 decimals (1 pm), trailing zeros dropped.
fn num(x: f64) -> String {
    let s = format!("{x:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Escapes text for XML content and attributes.
fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Point at radius `r` (mm) and angle `t` (rad, counter-clockwise) about `(cx, cy)` in SVG
/// coordinates (y down, so the drawing is seen from +z as in the design's frame).
fn pt(cx: f64, cy: f64, r: f64, t: f64) -> String {
    format!("{},{}", num(cx + r * t.cos()), num(cy - r * t.sin()))
}

/// An arc command of radius `r` from the current point counter-clockwise (as seen) through
/// the angle `sweep` (rad) to the point at angle `to`.
fn arc(cx: f64, cy: f64, r: f64, sweep: f64, to: f64) -> String {
    // y is flipped, so counter-clockwise on the page is SVG's negative-angle direction.
    let large = if sweep > PI { 1 } else { 0 };
    format!("A {} {} 0 {large} 0 {}", num(r), num(r), pt(cx, cy, r, to))
}

/// Closed path of a circle of radius `r` about `(cx, cy)` (two half arcs).
fn circle_path(cx: f64, cy: f64, r: f64) -> String {
    format!(
        "M {} {} {} Z",
        pt(cx, cy, r, 0.0),
        arc(cx, cy, r, PI, PI),
        arc(cx, cy, r, PI, TAU)
    )
}

/// Closed outline of the top layer about `(cx, cy)` (see [`top_layer_outline`]); a circle
/// when uncut.
fn top_layer_path(p: &CutPattern, cx: f64, cy: f64) -> String {
    let corners = top_layer_outline(p);
    let Some(first) = corners.first() else {
        return circle_path(cx, cy, p.radius_mm);
    };
    let mut d = format!("M {}", pt(cx, cy, first.radius_mm, first.angle_rad));
    for (k, c) in corners.iter().enumerate() {
        let next = &corners[(k + 1) % corners.len()];
        if c.arc_to_next_rad > 0.0 {
            let _ = write!(
                d,
                " {}",
                arc(cx, cy, c.radius_mm, c.arc_to_next_rad, next.angle_rad)
            );
        } else if k + 1 < corners.len() {
            let _ = write!(d, " L {}", pt(cx, cy, next.radius_mm, next.angle_rad));
        }
    }
    // The last gap's outer edge closes the path back to the start.
    d.push_str(" Z");
    d
}

/// The label block's lines (each short enough that the block is not much wider than the
/// two discs of the paper's size).
fn label_lines(p: &CutPattern) -> Vec<String> {
    let r = p.radius_mm;
    let mut lines = Vec::new();
    if !p.title.is_empty() {
        lines.push(p.title.clone());
    }
    lines.push(format!("Layers: {}", p.layers_label));
    if p.n_c == 0 {
        lines.push("Top layer (left): unstretched sheet, uncut circle of radius R.".to_string());
    } else {
        lines.push(format!(
            "Top layer (left): unstretched sheet, {} wedge gaps from r̄R = {:.3} mm to R.",
            p.n_c,
            p.inner_ratio * r
        ));
    }
    lines.push("Bottom layer (right): circle of radius R, cut while the sheet is".to_string());
    lines.push(format!(
        "prestretched (equibiaxially) by λ = {:.4}: R is the bonded radius in the",
        p.lambda
    ));
    lines.push(format!(
        "stretched state (R/λ = {:.3} mm unstretched).",
        r / p.lambda
    ));
    lines.push(format!(
        "n_c = {}, α = {:.4}, r̄ = {:.4}, gap 0 centred at {:.3}°",
        p.n_c,
        p.alpha,
        p.inner_ratio,
        p.phase_rad.to_degrees()
    ));
    lines.push(format!(
        "dθ = {:.5} rad = {:.3}°, R = {r:.3} mm, λ = {:.4}",
        p.gap_rad,
        p.gap_rad.to_degrees(),
        p.lambda
    ));
    if p.n_c > 0 {
        lines.push(format!(
            "Narrowest gap r̄R·dθ = {:.3} mm; narrowest petal",
            p.narrowest_gap_mm()
        ));
        lines.push(format!(
            "r̄R·(2π/n_c − dθ) = {:.3} mm (arc widths at r̄R).",
            p.narrowest_petal_mm()
        ));
    }
    lines.push(format!(
        "True scale, 1 unit = 1 mm. Cut: red {HAIRLINE_MM} mm hairlines (layers"
    ));
    lines
        .push("top-layer, bottom-layer). This text (layer labels) is not for cutting.".to_string());
    lines
}

/// The cut pattern as SVG text (true scale, mm; see the module docs for the layout).
///
/// `p` should pass [`CutPattern::check`]; other numbers are drawn as given (no panic).
pub fn cuts_svg(p: &CutPattern) -> String {
    let r = p.radius_mm;
    let m = MARGIN_MM;
    let lines = label_lines(p);
    let caption_y = m + FONT_MM;
    let cy = caption_y + 0.5 * m + r;
    let (cx_top, cx_bottom) = (m + r, 2.0 * m + 3.0 * r);
    let text_y = cy + r + m + FONT_MM;
    // DejaVu-like sans: about 0.55 em per character.
    let text_w = lines.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64 * 0.55 * FONT_MM;
    let width = (4.0 * r + 3.0 * m).max(text_w + 2.0 * m);
    let height = text_y + LINE_MM * (lines.len() - 1) as f64 + m;
    let (w, h) = (num(width), num(height));

    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<?xml version="1.0" encoding="UTF-8" standalone="no"?>"#
    );
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" width="{w}mm" height="{h}mm" viewBox="0 0 {w} {h}">"#
    );
    let _ = writeln!(
        s,
        "  <title>kiri-design cut pattern: n_c = {}, R = {} mm (units: mm)</title>",
        p.n_c,
        num(r)
    );
    let style = format!(
        r##"fill="none" stroke="#ff0000" stroke-width="{}""##,
        num(HAIRLINE_MM)
    );
    let _ = writeln!(
        s,
        r#"  <g id="top-layer" inkscape:groupmode="layer" inkscape:label="top layer (cut)" {style}>"#
    );
    let _ = writeln!(
        s,
        r#"    <path id="top-outline" d="{}"/>"#,
        top_layer_path(p, cx_top, cy)
    );
    let _ = writeln!(s, "  </g>");
    let _ = writeln!(
        s,
        r#"  <g id="bottom-layer" inkscape:groupmode="layer" inkscape:label="bottom layer (cut, prestretched)" {style}>"#
    );
    let _ = writeln!(
        s,
        r#"    <path id="bottom-outline" d="{}"/>"#,
        circle_path(cx_bottom, cy, r)
    );
    let _ = writeln!(s, "  </g>");
    let _ = writeln!(
        s,
        r##"  <g id="labels" inkscape:groupmode="layer" inkscape:label="labels (do not cut)" fill="#808080" stroke="none" font-family="DejaVu Sans, sans-serif" font-size="{}">"##,
        num(FONT_MM)
    );
    for (x, text) in [
        (cx_top, "top layer (unstretched, cut)"),
        (cx_bottom, "bottom layer (prestretched)"),
    ] {
        let _ = writeln!(
            s,
            r#"    <text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            num(x),
            num(caption_y),
            xml(text)
        );
    }
    for (i, line) in lines.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"    <text x="{}" y="{}">{}</text>"#,
            num(m),
            num(text_y + LINE_MM * i as f64),
            xml(line)
        );
    }
    let _ = writeln!(s, "  </g>");
    let _ = writeln!(s, "</svg>");
    s
}

/// Checks `p` and writes its SVG atomically to `path` (usually `<out>/cuts.svg`).
pub fn write_cuts_svg(path: &Path, p: &CutPattern) -> Result<(), ArtifactError> {
    p.check()?;
    kiri_mesh::write_atomic(path, cuts_svg(p).as_bytes()).map_err(|e| ArtifactError::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper(n_c: usize) -> CutPattern {
        CutPattern {
            radius_mm: 20.0,
            n_c,
            gap_rad: 0.1,
            inner_ratio: 0.4,
            phase_rad: 0.3,
            lambda: 1.25,
            layers_label: "paper-vhb <top & bottom>".into(),
            alpha: n_c as f64 * 0.1 * (1.0 - 0.16) / TAU,
            title: "test".into(),
        }
    }

    /// The value of attribute `name` of the first element carrying it.
    fn attr<'a>(svg: &'a str, name: &str) -> &'a str {
        let key = format!(" {name}=\"");
        let start = svg.find(&key).unwrap() + key.len();
        &svg[start..start + svg[start..].find('"').unwrap()]
    }

    /// The `d` attribute of the path with `id`.
    fn path_d<'a>(svg: &'a str, id: &str) -> &'a str {
        let start = svg.find(&format!("id=\"{id}\"")).unwrap();
        attr(&svg[start..], "d")
    }

    /// A parsed path: its segments as (command, numbers), absolute coordinates.
    fn commands(d: &str) -> Vec<(char, Vec<f64>)> {
        let mut out: Vec<(char, Vec<f64>)> = Vec::new();
        for tok in d.split([' ', ',']).filter(|t| !t.is_empty()) {
            match tok.parse::<f64>() {
                Ok(x) => out.last_mut().unwrap().1.push(x),
                Err(_) => {
                    assert_eq!(tok.len(), 1, "token {tok}");
                    out.push((tok.chars().next().unwrap(), Vec::new()));
                }
            }
        }
        out
    }

    /// Walks the path: checks every arc's radius, that arc end points lie on their circle
    /// about (cx, cy), and returns (arc radii, straight segment lengths, closing length).
    fn walk(d: &str, cx: f64, cy: f64) -> (Vec<f64>, Vec<f64>, f64) {
        let cmds = commands(d);
        assert_eq!(cmds[0].0, 'M');
        let start = (cmds[0].1[0], cmds[0].1[1]);
        let mut cur = start;
        let (mut radii, mut lines, mut close) = (Vec::new(), Vec::new(), f64::NAN);
        for (c, v) in &cmds[1..] {
            match c {
                'A' => {
                    assert_eq!(v.len(), 7);
                    assert_eq!(v[0], v[1], "circular arcs");
                    assert_eq!((v[2], v[4]), (0.0, 0.0), "no rotation, counter-clockwise");
                    let r_from = (cur.0 - cx).hypot(cur.1 - cy);
                    let r_to = (v[5] - cx).hypot(v[6] - cy);
                    assert!((r_from - v[0]).abs() < 1e-8 && (r_to - v[0]).abs() < 1e-8);
                    radii.push(v[0]);
                    cur = (v[5], v[6]);
                }
                'L' => {
                    lines.push((v[0] - cur.0).hypot(v[1] - cur.1));
                    cur = (v[0], v[1]);
                }
                'Z' => close = (start.0 - cur.0).hypot(start.1 - cur.1),
                _ => panic!("unexpected command {c}"),
            }
        }
        assert_eq!(cmds.last().unwrap().0, 'Z', "closed path");
        (radii, lines, close)
    }

    #[test]
    fn top_layer_outline_has_the_gaps() {
        for n_c in [1, 2, 10, 24] {
            let p = paper(n_c);
            let svg = cuts_svg(&p);
            let (cx, cy) = (
                MARGIN_MM + 20.0,
                MARGIN_MM + FONT_MM + 0.5 * MARGIN_MM + 20.0,
            );
            let (radii, lines, close) = walk(path_d(&svg, "top-outline"), cx, cy);
            // n_c outer arcs of radius R and n_c inner arcs of radius r̄R, alternating.
            assert_eq!(radii.len(), 2 * n_c);
            for (k, r) in radii.iter().enumerate() {
                let want = if k % 2 == 0 { 20.0 } else { 8.0 };
                assert!((r - want).abs() < 1e-9, "arc {k}: {r}");
            }
            // 2 n_c gap edges, each (1 − r̄)R = 12 mm long; the last one is the closing Z.
            assert_eq!(lines.len() + 1, 2 * n_c);
            for l in lines.iter().chain([&close]) {
                assert!((l - 12.0).abs() < 1e-8, "gap edge of {l} mm");
            }
            // The bottom layer: one circle of radius R.
            let (radii, lines, close) = walk(
                path_d(&svg, "bottom-outline"),
                cx + 2.0 * 20.0 + MARGIN_MM,
                cy,
            );
            assert!(lines.is_empty() && close.abs() < 1e-9);
            assert!(radii.iter().all(|r| (r - 20.0).abs() < 1e-9) && radii.len() == 2);
        }
    }

    #[test]
    fn gaps_sit_where_the_design_puts_them() {
        // Gap 0 of the paper pattern is centred at phase 0.3 rad: the middle of the first inner
        // arc's chord is on that ray (y flipped).
        let p = paper(10);
        let svg = cuts_svg(&p);
        let (cx, cy) = (
            MARGIN_MM + 20.0,
            MARGIN_MM + FONT_MM + 0.5 * MARGIN_MM + 20.0,
        );
        let cmds = commands(path_d(&svg, "top-outline"));
        // The last inner arc ends gap n_c ≡ gap 0: its two ends straddle phase 0.3.
        let inner: Vec<_> = cmds
            .iter()
            .filter(|(c, v)| *c == 'A' && v[0] < 10.0)
            .collect();
        let last = inner.last().unwrap();
        let end_angle = (-(last.1[6] - cy)).atan2(last.1[5] - cx);
        assert!((end_angle - (0.3 + 0.05)).abs() < 1e-9, "{end_angle}");
    }

    #[test]
    fn true_scale_in_mm() {
        let p = paper(10);
        let svg = cuts_svg(&p);
        let (w, h) = (attr(&svg, "width"), attr(&svg, "height"));
        assert!(w.ends_with("mm") && h.ends_with("mm"), "{w} {h}");
        let (w, h): (f64, f64) = (
            w.trim_end_matches("mm").parse().unwrap(),
            h.trim_end_matches("mm").parse().unwrap(),
        );
        let vb: Vec<f64> = attr(&svg, "viewBox")
            .split(' ')
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(vb, vec![0.0, 0.0, w, h], "one user unit is one mm");
        // Both discs and their margins fit.
        assert!(w >= 4.0 * 20.0 + 3.0 * MARGIN_MM && h > 2.0 * 20.0);
        // The label block does not make the sheet much wider than the two discs.
        assert!(w < 1.25 * (4.0 * 20.0 + 3.0 * MARGIN_MM), "{w} mm wide");
        assert_eq!(attr(&svg, "stroke-width"), "0.01");
        assert!(svg.contains(r##"fill="none" stroke="#ff0000""##));
    }

    #[test]
    fn labels_are_separate_escaped_and_below_the_cuts() {
        let p = paper(10);
        let svg = cuts_svg(&p);
        let labels = &svg[svg.find(r#"<g id="labels""#).unwrap()..];
        assert!(labels.contains(r##"fill="#808080" stroke="none""##));
        assert!(labels.contains("paper-vhb &lt;top &amp; bottom&gt;"));
        assert!(!svg.contains("<top &"));
        for needle in [
            "n_c = 10",
            "α = 0.1337",
            "r̄ = 0.4000",
            "dθ = 0.10000 rad = 5.730°",
            "R = 20.000 mm",
            "λ = 1.2500",
            "r̄R·dθ = 0.800 mm",
            "= 4.227 mm",
            "prestretched",
        ] {
            assert!(labels.contains(needle), "missing {needle}");
        }
        // Every label line is below the discs' lowest point (cy + R).
        let cy = MARGIN_MM + FONT_MM + 0.5 * MARGIN_MM + 20.0;
        let mut n = 0;
        for part in labels.split("<text ").skip(1) {
            let y: f64 = attr(&format!(" {part}"), "y").parse().unwrap();
            assert!(y < cy - 20.0 || y > cy + 20.0 + FONT_MM, "text at y = {y}");
            n += 1;
        }
        assert!(n >= 8);
        // The cut groups hold no text.
        let cuts = &svg[..svg.find(r#"<g id="labels""#).unwrap()];
        assert!(!cuts.contains("<text"));
    }

    #[test]
    fn uncut_top_layer_is_a_plain_circle() {
        let mut p = paper(0);
        p.alpha = 0.0;
        p.check().unwrap();
        let svg = cuts_svg(&p);
        let d = path_d(&svg, "top-outline");
        let (cx, cy) = (
            MARGIN_MM + 20.0,
            MARGIN_MM + FONT_MM + 0.5 * MARGIN_MM + 20.0,
        );
        let (radii, lines, close) = walk(d, cx, cy);
        assert_eq!(radii, vec![20.0, 20.0]);
        assert!(lines.is_empty() && close.abs() < 1e-9);
        assert!(svg.contains("uncut circle"));
        assert!(!svg.contains("Narrowest gap"));
    }

    #[test]
    fn invalid_patterns_are_rejected_before_writing() {
        let dir = std::env::temp_dir().join(format!("kiri-cuts-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(CUTS_SVG);
        for bad in [
            CutPattern {
                gap_rad: 0.7,
                ..paper(10)
            },
            CutPattern {
                inner_ratio: 1.0,
                ..paper(10)
            },
            CutPattern {
                radius_mm: f64::NAN,
                ..paper(10)
            },
            CutPattern {
                lambda: 0.9,
                ..paper(10)
            },
        ] {
            assert!(matches!(
                write_cuts_svg(&path, &bad),
                Err(ArtifactError::InvalidData(_))
            ));
            assert!(!path.exists());
        }
        write_cuts_svg(&path, &paper(10)).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            cuts_svg(&paper(10))
        );
        if let Some(keep) = std::env::var_os("KIRI_KEEP_REPORT") {
            // For looking at it: KIRI_KEEP_REPORT=/some/dir cargo test ...
            write_cuts_svg(&Path::new(&keep).join(CUTS_SVG), &paper(10)).unwrap();
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn widths() {
        let p = paper(10);
        assert!((p.narrowest_gap_mm() - 0.8).abs() < 1e-12);
        assert!((p.narrowest_petal_mm() - 8.0 * (TAU / 10.0 - 0.1)).abs() < 1e-12);
        assert_eq!(num(8.000000000000002), "8");
        assert_eq!(num(-1e-12), "0");
        assert_eq!(num(0.0100), "0.01");
    }
}
