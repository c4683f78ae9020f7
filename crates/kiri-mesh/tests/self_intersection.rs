//! Self-intersection detection on whole meshes: a clean curved disc, a strip folded back on
//! itself at a known gap (clean, clearance = the gap), and the same strip folded through
//! itself (intersecting), each against an independent brute-force count.

use kiri_mesh::{disc_mesh, self_intersections, strip_mesh, triangles_intersect, TriMesh};

/// Intersecting pairs by brute force over all vertex-disjoint pairs.
fn brute_force_pairs(positions: &[[f64; 3]], faces: &[[usize; 3]]) -> usize {
    let mut n = 0;
    for a in 0..faces.len() {
        for b in a + 1..faces.len() {
            if faces[a].iter().any(|v| faces[b].contains(v)) {
                continue;
            }
            let (ta, tb) = (
                faces[a].map(|v| positions[v]),
                faces[b].map(|v| positions[v]),
            );
            n += triangles_intersect(ta, tb) as usize;
        }
    }
    n
}

#[test]
fn a_spherical_cap_is_clean_with_a_clearance_of_its_curvature() {
    let d = disc_mesh(10.0, 1.0, None).unwrap();
    // Cap of a sphere of radius 12 mm (isometric-ish map of the flat disc by arc length).
    let rho = 12.0;
    let positions: Vec<[f64; 3]> = d
        .mesh
        .vertices
        .iter()
        .map(|p| {
            let r = p[0].hypot(p[1]);
            let phi = r / rho;
            let s = if r > 0.0 { rho * phi.sin() / r } else { 1.0 };
            [p[0] * s, p[1] * s, rho * (1.0 - phi.cos())]
        })
        .collect();
    let r = self_intersections(&positions, &d.mesh.faces, &d.mesh.vertices);
    assert_eq!(r.intersecting_pairs, 0);
    assert_eq!(brute_force_pairs(&positions, &d.mesh.faces), 0);
    // A gently curved sheet: the nearest far part is about 3 edges away along the surface.
    let c = r.min_clearance_mm.unwrap();
    assert!(c > 2.0 && c < 4.0, "clearance {c} mm");
}

/// A strip of length 40 folded at x = 20 around a half-circle of radius `gap / 2` in the
/// xz-plane: the two arms are parallel planes `gap` apart; `tilt` (rad) turns the upper arm
/// down about the fold line, so it passes through the lower one when large enough.
fn folded_strip(gap: f64, tilt: f64) -> (TriMesh, Vec<[f64; 3]>) {
    let m = strip_mesh(40.0, 6.0, 0.8).unwrap();
    let (l, r) = (15.0, 0.5 * gap);
    let arc = std::f64::consts::PI * r;
    let positions = m
        .vertices
        .iter()
        .map(|p| {
            let (s, y) = (p[0], p[1]);
            if s <= l {
                [s, y, 0.0]
            } else if s <= l + arc {
                let a = (s - l) / r;
                [l + r * a.sin(), y, r * (1.0 - a.cos())]
            } else {
                // Upper arm, running back from the fold, turned down by `tilt`.
                let u = s - l - arc;
                [l - u * tilt.cos(), y, gap - u * tilt.sin()]
            }
        })
        .collect();
    (m, positions)
}

#[test]
fn a_strip_folded_onto_itself_is_clean_until_it_passes_through() {
    let (m, x) = folded_strip(1.0, 0.0);
    let r = self_intersections(&x, &m.faces, &m.vertices);
    assert_eq!(r.intersecting_pairs, 0);
    assert_eq!(brute_force_pairs(&x, &m.faces), 0);
    // The arms are 1 mm apart (vertices of one arm over the faces of the other).
    let c = r.min_clearance_mm.unwrap();
    assert!((c - 1.0).abs() < 1e-9, "clearance {c} mm");

    // Turned down by 0.1 rad, the upper arm reaches z = 1 − 24.3 · 0.1 < 0 at its end: it
    // cuts through the lower arm along a line across the strip.
    let (m, x) = folded_strip(1.0, 0.1);
    let r = self_intersections(&x, &m.faces, &m.vertices);
    let brute = brute_force_pairs(&x, &m.faces);
    assert!(r.intersecting_pairs > 0, "crossing not found");
    assert_eq!(r.intersecting_pairs, brute);
    assert_eq!(r.min_clearance_mm, Some(0.0));
    // The crossing line runs across the 6 mm width: at least one pair per element on it.
    assert!(r.intersecting_pairs >= 6, "{} pairs", r.intersecting_pairs);
}
