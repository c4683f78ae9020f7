//! The reference-mesh morph that carries a conforming kirigami mesh from the wedge pattern
//! it was made for, `(R₀, r̄₀, dθ₀)`, to nearby `(R, r̄, dθ)` with the same topology.
//!
//! In polar coordinates `(r, φ)` of the flat disc:
//! - a **radial warp**, piecewise linear in r, carries the gaps' inner radius `r̄₀R₀ → r̄R` and
//!   the rim `R₀ → R`;
//! - an **angular warp per sector**, piecewise linear in the angle `δ` from the sector's gap
//!   centre, carries each gap's edges `±dθ₀/2 → ±dθ/2` and keeps the mid-petal lines
//!   `±π/n_c` fixed; inside the gaps' inner radius it is faded out as `(r/r̄₀R₀)²`, so the
//!   centre of the disc is not sheared.
//!
//! Faces keep their vertices and their layers (a gap face stays a gap face), so every face's
//! rest state — and through it the equilibrium — is a smooth function of `(R, r̄, dθ)`: the
//! shape derivatives flow through the rest metrics, with no re-meshing. The map is
//! differentiable in the parameters for every fixed reference point.

use std::f64::consts::PI;

use kiri_mesh::TriMesh;

/// Continuous wedge-pattern geometry: disc radius R (mm), inner-radius ratio r̄, gap width
/// dθ (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// Disc radius R (mm).
    pub radius_mm: f64,
    /// Inner radius of the gaps over R (dimensionless, in (0, 1)).
    pub inner_ratio: f64,
    /// Angular width of each gap (rad).
    pub gap_rad: f64,
}

/// A base mesh and the pattern it conforms to; maps it to nearby geometries.
#[derive(Clone, Debug)]
pub struct Morph {
    /// Reference vertices of the base mesh (mm).
    base: Vec<[f64; 2]>,
    /// The geometry the base mesh conforms to.
    pub from: Geometry,
    /// Number of gaps n_c (≥ 1).
    pub n_c: usize,
    /// Angle of gap 0's centre (rad).
    pub phase_rad: f64,
}

impl Morph {
    /// The morph of `mesh`, made for `from` with `n_c` gaps centred at `phase_rad + 2πi/n_c`.
    pub fn new(mesh: &TriMesh, from: Geometry, n_c: usize, phase_rad: f64) -> Morph {
        Morph {
            base: mesh.vertices.clone(),
            from,
            n_c: n_c.max(1),
            phase_rad,
        }
    }

    /// Reference vertex positions (mm) of the base mesh carried to `to`.
    pub fn vertices(&self, to: &Geometry) -> Vec<[f64; 2]> {
        self.base.iter().map(|p| self.map(*p, to)).collect()
    }

    /// One reference point carried to `to`.
    pub fn map(&self, p: [f64; 2], to: &Geometry) -> [f64; 2] {
        let r = p[0].hypot(p[1]);
        if r == 0.0 {
            return [0.0, 0.0];
        }
        let (r0_in, r0_out) = (
            self.from.inner_ratio * self.from.radius_mm,
            self.from.radius_mm,
        );
        let (r_in, r_out) = (to.inner_ratio * to.radius_mm, to.radius_mm);
        let r_new = if r <= r0_in {
            r * r_in / r0_in
        } else {
            r_in + (r - r0_in) * (r_out - r_in) / (r0_out - r0_in)
        };
        let sector = 2.0 * PI / self.n_c as f64;
        let phi = p[1].atan2(p[0]);
        // Nearest gap centre and the angle from it, δ ∈ [−π/n_c, π/n_c].
        let k = ((phi - self.phase_rad) / sector).round();
        let centre = self.phase_rad + k * sector;
        let delta = phi - centre;
        let warped = warp_angle(
            delta,
            0.5 * self.from.gap_rad,
            0.5 * to.gap_rad,
            0.5 * sector,
        );
        let w = if r >= r0_in { 1.0 } else { (r / r0_in).powi(2) };
        let phi_new = centre + delta + w * (warped - delta);
        [r_new * phi_new.cos(), r_new * phi_new.sin()]
    }
}

/// Piecewise-linear map of the angle `δ` from a gap centre: `±half0 → ±half`, `±edge` fixed.
fn warp_angle(delta: f64, half0: f64, half: f64, edge: f64) -> f64 {
    let a = delta.abs();
    let m = if a <= half0 {
        a * half / half0
    } else {
        half + (a - half0) * (edge - half) / (edge - half0)
    };
    m.copysign(delta)
}

/// Smallest interior angle (degrees) of `faces` over `vertices`: the element quality the
/// morph is allowed to degrade down to a bound before the mesh is remade.
pub fn min_angle_deg(vertices: &[[f64; 2]], faces: &[[usize; 3]]) -> f64 {
    let mut least = 180.0f64;
    for f in faces {
        let p = f.map(|v| vertices[v]);
        for j in 0..3 {
            let (a, b, c) = (p[j], p[(j + 1) % 3], p[(j + 2) % 3]);
            let u = [b[0] - a[0], b[1] - a[1]];
            let v = [c[0] - a[0], c[1] - a[1]];
            let cos = (u[0] * v[0] + u[1] * v[1]) / (u[0].hypot(u[1]) * v[0].hypot(v[1]));
            least = least.min(cos.clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    least
}

#[cfg(test)]
mod tests {
    use super::*;
    use kiri_mesh::{disc_mesh, WedgeCuts};

    fn base() -> (kiri_mesh::DiscMesh, Geometry) {
        let g = Geometry {
            radius_mm: 20.0,
            inner_ratio: 0.4,
            gap_rad: 0.1,
        };
        let cuts = WedgeCuts {
            count: 10,
            gap_rad: g.gap_rad,
            inner_ratio: g.inner_ratio,
            phase_rad: 0.0,
        };
        (disc_mesh(g.radius_mm, 2.0, Some(&cuts)).unwrap(), g)
    }

    #[test]
    fn identity_at_the_base_geometry() {
        let (d, g) = base();
        let m = Morph::new(&d.mesh, g, 10, 0.0);
        for (p, q) in d.mesh.vertices.iter().zip(m.vertices(&g)) {
            assert!((p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12);
        }
    }

    /// The morphed mesh conforms to the new pattern: every face the base mesh put in a gap
    /// lies in a gap of the new geometry, every other face outside, and the rim is at R.
    #[test]
    fn morphed_mesh_conforms_to_the_new_pattern() {
        let (d, g) = base();
        let m = Morph::new(&d.mesh, g, 10, 0.0);
        let to = Geometry {
            radius_mm: 23.0,
            inner_ratio: 0.3,
            gap_rad: 0.16,
        };
        let v = m.vertices(&to);
        let cuts = WedgeCuts {
            count: 10,
            gap_rad: to.gap_rad,
            inner_ratio: to.inner_ratio,
            phase_rad: 0.0,
        };
        for (f, face) in d.mesh.faces.iter().enumerate() {
            let c = face.iter().fold([0.0, 0.0], |a, &i| {
                [a[0] + v[i][0] / 3.0, a[1] + v[i][1] / 3.0]
            });
            let r = c[0].hypot(c[1]);
            let phi = c[1].atan2(c[0]);
            let sector = 2.0 * PI / 10.0;
            let delta = phi - (phi / sector).round() * sector;
            let in_gap = r > cuts.inner_ratio * to.radius_mm && delta.abs() < 0.5 * to.gap_rad;
            assert_eq!(
                in_gap,
                d.top_coverage[f] == 0.0,
                "face {f} at r = {r}, δ = {delta}"
            );
        }
        for &i in &d.rim {
            let r = v[i][0].hypot(v[i][1]);
            assert!((r - 23.0).abs() < 1e-9, "rim vertex {i} at r = {r}");
        }
        assert!(min_angle_deg(&v, &d.mesh.faces) > 5.0);
    }
}
