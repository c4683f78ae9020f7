//! Target surfaces of revolution about z (mm) with roughly uniform triangles: the spherical
//! cap and the paraboloid `make-target` writes.
//!
//! The meridian is split into `rings` equal arc lengths Δs; ring `i` (radius `r_i`) carries
//! `max(6, round(2π r_i / Δs))` evenly spaced vertices, so hoop and meridian spacings are
//! both ≈ Δs, and neighbouring rings are stitched by walking both by angle.

use std::f64::consts::{PI, TAU};

use crate::error::MeshError;
use crate::target::TargetSurface;
use crate::validate::check_positive;

/// Stitches rings `(r_i, z_i)` (ring 0 is the apex, `r_0 = 0`) into a triangulated surface
/// whose faces are counter-clockwise seen from outside (+z side at the apex).
fn revolution(profile: &[(f64, f64)], spacing_mm: f64) -> TargetSurface {
    let mut vertices = vec![[0.0, 0.0, profile[0].1]];
    let mut faces = Vec::new();
    let (mut prev_start, mut prev_len) = (0usize, 1usize);
    for &(r, z) in &profile[1..] {
        let n = ((TAU * r / spacing_mm).round() as usize).max(6);
        let start = vertices.len();
        for j in 0..n {
            let th = TAU * j as f64 / n as f64;
            vertices.push([r * th.cos(), r * th.sin(), z]);
        }
        let (mut a, mut b) = (0usize, 0usize);
        while a < n || b < prev_len {
            let ta = (a as f64 + 0.5) / n as f64;
            let tb = (b as f64 + 0.5) / prev_len as f64;
            if b >= prev_len || (a < n && ta <= tb) {
                faces.push([
                    start + a % n,
                    start + (a + 1) % n,
                    prev_start + b % prev_len,
                ]);
                a += 1;
            } else if prev_len == 1 {
                // The apex: one vertex, no edge of its own to walk.
                b += 1;
            } else {
                faces.push([
                    prev_start + b % prev_len,
                    start + a % n,
                    prev_start + (b + 1) % prev_len,
                ]);
                b += 1;
            }
        }
        (prev_start, prev_len) = (start, n);
    }
    TargetSurface { vertices, faces }
}

fn check_rings(rings: usize) -> Result<(), MeshError> {
    if !(2..=400).contains(&rings) {
        return Err(MeshError::InvalidParameter {
            name: "rings",
            value: rings as f64,
            reason: "must lie in 2..=400".into(),
        });
    }
    Ok(())
}

/// Arc length (mm) of the meridian of `z = H(1 − r²/R²)` from the apex to radius `r` (mm),
/// with `a = 2H/R²` (1/mm): `½ [r √(1 + a²r²) + asinh(a r)/a]`.
fn parabola_arc(a: f64, r: f64) -> f64 {
    if a * r < 1e-8 {
        return r; // asinh(ar)/a → r; the relative error of this branch is below 1e-16.
    }
    0.5 * (r * (1.0 + a * a * r * r).sqrt() + (a * r).asinh() / a)
}

impl TargetSurface {
    /// A spherical cap: sphere radius `radius_mm` ρ (mm), half-angle `half_angle_rad` θ ∈ (0, π)
    /// seen from the sphere's centre, pole at +z on the axis, rim (radius ρ sin θ) in z = 0,
    /// `rings` rings along the meridian (2..=400). Area `2πρ²(1 − cos θ)`.
    pub fn spherical_cap(
        radius_mm: f64,
        half_angle_rad: f64,
        rings: usize,
    ) -> Result<TargetSurface, MeshError> {
        check_positive("radius_mm", radius_mm)?;
        check_rings(rings)?;
        if !(half_angle_rad.is_finite() && half_angle_rad > 0.0 && half_angle_rad < PI) {
            return Err(MeshError::InvalidParameter {
                name: "half_angle_rad",
                value: half_angle_rad,
                reason: "must lie strictly between 0 and π (rad)".into(),
            });
        }
        let z0 = radius_mm * half_angle_rad.cos();
        let profile: Vec<(f64, f64)> = (0..=rings)
            .map(|i| {
                let phi = half_angle_rad * i as f64 / rings as f64;
                (radius_mm * phi.sin(), radius_mm * phi.cos() - z0)
            })
            .collect();
        Ok(revolution(
            &profile,
            radius_mm * half_angle_rad / rings as f64,
        ))
    }

    /// A paraboloid `z = H (1 − r²/R²)`: rim radius `radius_mm` R and apex height `height_mm`
    /// H ≥ 0 (mm; 0 is the flat disc), apex at +z, rim in z = 0, `rings` rings (2..=400) at
    /// equal arc length. Area `πR⁴/(6H²) [(1 + 4H²/R²)^{3/2} − 1]`.
    pub fn paraboloid(
        radius_mm: f64,
        height_mm: f64,
        rings: usize,
    ) -> Result<TargetSurface, MeshError> {
        check_positive("radius_mm", radius_mm)?;
        check_rings(rings)?;
        if !(height_mm.is_finite() && height_mm >= 0.0) {
            return Err(MeshError::InvalidParameter {
                name: "height_mm",
                value: height_mm,
                reason: "must be finite and ≥ 0 (mm)".into(),
            });
        }
        let a = 2.0 * height_mm / (radius_mm * radius_mm);
        let total = parabola_arc(a, radius_mm);
        let profile: Vec<(f64, f64)> = (0..=rings)
            .map(|i| {
                // The radius at arc length s_i, by bisection (the arc length is increasing).
                let s = total * i as f64 / rings as f64;
                let (mut lo, mut hi) = (0.0, radius_mm);
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if parabola_arc(a, mid) < s {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let r = if i == rings {
                    radius_mm
                } else {
                    0.5 * (lo + hi)
                };
                let q = r / radius_mm;
                (r, height_mm * (1.0 - q * q))
            })
            .collect();
        Ok(revolution(&profile, total / rings as f64))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The surface passes the target check unchanged and every face is counter-clockwise seen
    /// from outside (its normal points away from `centre`, mm).
    fn check_disc(t: &TargetSurface, centre: [f64; 3]) {
        let checked = TargetSurface::from_triangles(t.vertices.clone(), t.faces.clone(), "t")
            .expect("a valid target");
        assert_eq!(checked.faces.len(), t.faces.len());
        for f in &t.faces {
            let [a, b, c] = f.map(|i| t.vertices[i]);
            let (u, v) = (
                [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
                [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
            );
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            let out: f64 = (0..3).map(|k| n[k] * (a[k] - centre[k])).sum();
            assert!(out > 0.0, "face {f:?} faces inwards");
        }
    }

    /// Ratio of the longest to the shortest edge over the mesh.
    fn edge_spread(t: &TargetSurface) -> f64 {
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for f in &t.faces {
            for j in 0..3 {
                let (p, q) = (t.vertices[f[j]], t.vertices[f[(j + 1) % 3]]);
                let l =
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
                lo = lo.min(l);
                hi = hi.max(l);
            }
        }
        hi / lo
    }

    #[test]
    fn cap_area_matches_closed_form() {
        for (rho, deg, rings) in [(20.0, 45.0, 24), (20.0, 90.0, 24), (5.0, 150.0, 30)] {
            let th = f64::to_radians(deg);
            let t = TargetSurface::spherical_cap(rho, th, rings).unwrap();
            let exact = TAU * rho * rho * (1.0 - th.cos());
            let rel = (t.area() - exact).abs() / exact;
            assert!(
                rel < 0.01,
                "cap ρ {rho} θ {deg}°: area {} vs {exact}",
                t.area()
            );
            check_disc(&t, [0.0, 0.0, -rho * th.cos()]);
            // Rim in z = 0 at radius ρ sin θ, pole at ρ(1 − cos θ).
            let top = t.vertices.iter().map(|v| v[2]).fold(f64::MIN, f64::max);
            assert!((top - rho * (1.0 - th.cos())).abs() < 1e-12);
            let rim = t.vertices.last().unwrap();
            assert!(rim[2].abs() < 1e-12 && (rim[0].hypot(rim[1]) - rho * th.sin()).abs() < 1e-12);
            assert!(edge_spread(&t) < 3.0, "{}", edge_spread(&t));
        }
    }

    #[test]
    fn paraboloid_area_matches_closed_form() {
        for (r, h, rings) in [(20.0, 8.0, 24), (20.0, 20.0, 30), (10.0, 0.0, 10)] {
            let t = TargetSurface::paraboloid(r, h, rings).unwrap();
            let exact = if h == 0.0 {
                PI * r * r
            } else {
                PI * r.powi(4) / (6.0 * h * h) * ((1.0 + 4.0 * h * h / (r * r)).powf(1.5) - 1.0)
            };
            let rel = (t.area() - exact).abs() / exact;
            assert!(
                rel < 0.01,
                "paraboloid R {r} H {h}: area {} vs {exact}",
                t.area()
            );
            check_disc(&t, [0.0, 0.0, -1e6]);
            for v in &t.vertices {
                let q = v[0].hypot(v[1]) / r;
                assert!((v[2] - h * (1.0 - q * q)).abs() < 1e-9 * r.max(h));
            }
            assert!(edge_spread(&t) < 3.0, "{}", edge_spread(&t));
        }
    }

    #[test]
    fn arc_length_agrees_with_quadrature() {
        let (a, r) = (0.04, 20.0);
        // Simpson's rule on √(1 + a²x²).
        let n = 2000;
        let f = |x: f64| (1.0 + a * a * x * x).sqrt();
        let hstep = r / n as f64;
        let mut s = f(0.0) + f(r);
        for k in 1..n {
            s += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k as f64 * hstep);
        }
        s *= hstep / 3.0;
        assert!(
            (parabola_arc(a, r) - s).abs() < 1e-10,
            "{} {s}",
            parabola_arc(a, r)
        );
    }

    #[test]
    fn bad_parameters_are_errors() {
        assert!(TargetSurface::spherical_cap(20.0, 0.0, 24).is_err());
        assert!(TargetSurface::spherical_cap(20.0, PI, 24).is_err());
        assert!(TargetSurface::spherical_cap(-1.0, 1.0, 24).is_err());
        assert!(TargetSurface::spherical_cap(20.0, 1.0, 1).is_err());
        assert!(TargetSurface::paraboloid(20.0, f64::NAN, 24).is_err());
        assert!(TargetSurface::paraboloid(0.0, 1.0, 24).is_err());
    }
}
