//! Where a search starts: the target's size and curvature from a sphere fit, the disc radius
//! that covers it, and the prestretch whose laminate curvature (Timoshenko's bimetal formula)
//! matches it.

use std::f64::consts::PI;

use kiri_mesh::TargetSurface;
use kiri_shell::analysis::prestretched_bilayer_curvature;
use kiri_shell::design::LayerSpec;
use nalgebra::{Matrix4, Vector4};

/// The target's size L = √(area/2π) (mm): the radius of the hemisphere of the same area, so
/// distances in % of L read as % of ρ on a hemispherical target.
pub fn target_size_mm(t: &TargetSurface) -> f64 {
    (t.area() / (2.0 * PI)).sqrt()
}

/// A sphere fitted to a target's vertices and what it says about the disc to cut.
#[derive(Clone, Copy, Debug)]
pub struct TargetShape {
    /// Radius of the least-squares sphere through the vertices (mm); infinite for a plane.
    pub sphere_radius_mm: f64,
    /// Geodesic radius of the target from its apex on that sphere (mm): the radius a disc
    /// needs to cover it without stretching.
    pub geodesic_radius_mm: f64,
    /// Square root of area/π (mm): the radius of a flat disc of the same area.
    pub area_radius_mm: f64,
}

/// Fits a sphere `|p − c|² = ρ²` to the target's vertices (algebraic least squares) and
/// measures the cap it spans from the vertex centroid's direction.
pub fn target_shape(t: &TargetSurface) -> TargetShape {
    let area_radius = (t.area() / PI).sqrt();
    // |p|² = 2c·p + (ρ² − |c|²): linear in (c, k).
    let mut ata = Matrix4::zeros();
    let mut atb = Vector4::zeros();
    for p in &t.vertices {
        let row = Vector4::new(2.0 * p[0], 2.0 * p[1], 2.0 * p[2], 1.0);
        ata += row * row.transpose();
        atb += row * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    }
    let flat = TargetShape {
        sphere_radius_mm: f64::INFINITY,
        geodesic_radius_mm: area_radius,
        area_radius_mm: area_radius,
    };
    let Some(sol) = ata.lu().solve(&atb) else {
        return flat;
    };
    let c = [sol[0], sol[1], sol[2]];
    let rho2 = sol[3] + c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    if !(rho2 > 0.0) || !rho2.is_finite() || rho2.sqrt() > 20.0 * area_radius {
        return flat;
    }
    let rho = rho2.sqrt();
    let n = t.vertices.len() as f64;
    let mean = t.vertices.iter().fold([0.0; 3], |a, p| {
        [a[0] + p[0] / n, a[1] + p[1] / n, a[2] + p[2] / n]
    });
    let axis = [mean[0] - c[0], mean[1] - c[1], mean[2] - c[2]];
    let la = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    if la == 0.0 {
        return flat;
    }
    let theta_max = t
        .vertices
        .iter()
        .map(|p| {
            let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
            let ld = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            ((d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2]) / (ld * la))
                .clamp(-1.0, 1.0)
                .acos()
        })
        .fold(0.0, f64::max);
    TargetShape {
        sphere_radius_mm: rho,
        geodesic_radius_mm: rho * theta_max,
        area_radius_mm: area_radius,
    }
}

/// The prestretch λ ∈ [1, λ_max] whose uncut laminate (bottom layer prestretched, thinned to
/// h_b/λ²) has natural curvature 1/ρ by Timoshenko's formula with mismatch ε = 1 − 1/λ;
/// λ_max if even that is too flat.
pub fn laminate_lambda(bottom: &LayerSpec, top: &LayerSpec, rho_mm: f64, lambda_max: f64) -> f64 {
    let kappa = |lam: f64| prestretched_bilayer_curvature(bottom, top, lam);
    let want = 1.0 / rho_mm;
    if !(want.is_finite() && want > 0.0) {
        return 1.0 + 1e-3;
    }
    let (mut lo, mut hi) = (1.0, lambda_max);
    if kappa(hi) < want {
        return hi;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if kappa(mid) < want {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hemisphere_fit_gives_its_radius_and_quarter_meridian() {
        let t = TargetSurface::hemisphere(12.73, 24);
        let s = target_shape(&t);
        assert!((s.sphere_radius_mm - 12.73).abs() < 0.01 * 12.73, "{s:?}");
        // Quarter meridian π ρ / 2 = 20 mm.
        assert!((s.geodesic_radius_mm - 20.0).abs() < 0.02 * 20.0, "{s:?}");
    }

    #[test]
    fn laminate_lambda_inverts_the_bimetal_curvature() {
        let (b, t) = kiri_shell::design::paper_vhb();
        let lam = laminate_lambda(&b, &t, 12.73, 1.4);
        let k = prestretched_bilayer_curvature(&b, &t, lam);
        assert!((k.abs() * 12.73 - 1.0).abs() < 1e-9, "λ = {lam}, κ = {k}");
        assert!(lam > 1.05 && lam < 1.3, "{lam}");
    }
}
