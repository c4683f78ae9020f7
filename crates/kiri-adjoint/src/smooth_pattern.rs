//! Cut-pattern parameters through a smooth coverage field on a fixed mesh.
//!
//! Choice: the design derivative in the cut geometry (r̄, per-petal gap widths dθᵢ) is taken
//! on a **fixed** mesh carrying a **smooth** top-layer coverage ρ_f(p), not by moving the
//! vertices of a cut-conforming mesh. Reasons: the fixed mesh's pattern, symbolic
//! factorization and face data stay valid for every design (a conforming mesh changes its
//! topology as gaps move — no derivative exists across a remesh); the same coverage field is
//! the free-form design space of later optimizers (thousands of per-face values) whose
//! gradient [`crate::sensitivities`] already gives at the cost of one solve; and as the mesh
//! and the smoothing width shrink together the smooth model converges to the conforming one
//! (checked in `kiri-design gradient-study`, `results/pattern_gradient.md`).
//!
//! Coverage of gap i at a point (r, θ): `χᵢ = S((r − r̄R)/ε) · S(r (dθᵢ/2 − |θ − θᵢ|)/ε)` with
//! the C² ramp `S(t) = ½ + (15t − 10t³ + 3t⁵)/16` on [−1, 1]; `ρ = 1 − Σᵢ χᵢ`, averaged over the face's
//! three edge midpoints. ε (mm) is the smoothing half-width.

/// The wedge pattern as smooth, differentiable coverage.
#[derive(Clone, Debug)]
pub struct SmoothPattern {
    /// Disc radius R (mm).
    pub radius_mm: f64,
    /// Inner radius ratio r̄.
    pub inner_ratio: f64,
    /// Gap width dθᵢ of each gap (rad); the gap count is `gaps.len()`.
    pub gaps: Vec<f64>,
    /// Angle of gap 0's centre line (rad); gap i at `phase + 2π i / n`.
    pub phase_rad: f64,
    /// Smoothing half-width ε (mm).
    pub width_mm: f64,
}

fn ramp(t: f64) -> (f64, f64) {
    if t <= -1.0 {
        (0.0, 0.0)
    } else if t >= 1.0 {
        (1.0, 0.0)
    } else {
        let t2 = t * t;
        (
            0.5 + (15.0 * t - 10.0 * t * t2 + 3.0 * t * t2 * t2) / 16.0,
            15.0 * (1.0 - t2) * (1.0 - t2) / 16.0,
        )
    }
}

/// Coverage of one face and its derivatives in (r̄, dθ₀ … dθₙ₋₁).
#[derive(Clone, Debug)]
pub struct FaceCoverage {
    /// ρ_f.
    pub value: f64,
    /// ∂ρ_f/∂r̄.
    pub d_inner_ratio: f64,
    /// ∂ρ_f/∂dθᵢ.
    pub d_gaps: Vec<f64>,
}

impl SmoothPattern {
    /// Coverage at a point and its derivatives.
    pub fn at(&self, p: [f64; 2]) -> FaceCoverage {
        let n = self.gaps.len();
        let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
        let th = p[1].atan2(p[0]);
        let eps = self.width_mm;
        let (sa, dsa) = ramp((r - self.inner_ratio * self.radius_mm) / eps);
        let mut out = FaceCoverage {
            value: 1.0,
            d_inner_ratio: 0.0,
            d_gaps: vec![0.0; n],
        };
        for (i, &g) in self.gaps.iter().enumerate() {
            let centre = self.phase_rad + std::f64::consts::TAU * i as f64 / n as f64;
            let d = (th - centre + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            let (sb, dsb) = ramp(r * (0.5 * g - d.abs()) / eps);
            out.value -= sa * sb;
            out.d_inner_ratio -= dsa * (-self.radius_mm / eps) * sb;
            out.d_gaps[i] -= sa * dsb * (0.5 * r / eps);
        }
        out
    }

    /// Coverage of every face of a mesh (mean over the three edge midpoints) with derivatives.
    pub fn faces(&self, vertices: &[[f64; 2]], faces: &[[usize; 3]]) -> Vec<FaceCoverage> {
        faces
            .iter()
            .map(|f| {
                let mut acc = FaceCoverage {
                    value: 0.0,
                    d_inner_ratio: 0.0,
                    d_gaps: vec![0.0; self.gaps.len()],
                };
                for j in 0..3 {
                    let (a, b) = (vertices[f[(j + 1) % 3]], vertices[f[(j + 2) % 3]]);
                    let c = self.at([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]);
                    acc.value += c.value / 3.0;
                    acc.d_inner_ratio += c.d_inner_ratio / 3.0;
                    for (x, y) in acc.d_gaps.iter_mut().zip(&c.d_gaps) {
                        *x += y / 3.0;
                    }
                }
                acc
            })
            .collect()
    }

    /// Chain rule: derivatives in (r̄, dθᵢ) from the per-face coverage gradient `dj_drho`.
    /// Returns `(dJ/dr̄, [dJ/dθᵢ])`.
    pub fn chain(&self, cover: &[FaceCoverage], dj_drho: &[f64]) -> (f64, Vec<f64>) {
        let mut d_r = 0.0;
        let mut d_g = vec![0.0; self.gaps.len()];
        for (c, g) in cover.iter().zip(dj_drho) {
            d_r += g * c.d_inner_ratio;
            for (x, y) in d_g.iter_mut().zip(&c.d_gaps) {
                *x += g * y;
            }
        }
        (d_r, d_g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_derivatives_match_differences() {
        let p = SmoothPattern {
            radius_mm: 10.0,
            inner_ratio: 0.4,
            gaps: vec![0.3, 0.25, 0.35],
            phase_rad: 0.1,
            width_mm: 1.0,
        };
        for pt in [[6.0, 1.2], [5.0, 0.6], [4.3, 0.4], [-3.0, 5.4]] {
            let c = p.at(pt);
            let h = 1e-6;
            let mut q = p.clone();
            q.inner_ratio += h;
            let up = q.at(pt).value;
            q.inner_ratio -= 2.0 * h;
            let dn = q.at(pt).value;
            assert!((c.d_inner_ratio - (up - dn) / (2.0 * h)).abs() < 1e-6);
            for i in 0..3 {
                let mut q = p.clone();
                q.gaps[i] += h;
                let up = q.at(pt).value;
                q.gaps[i] -= 2.0 * h;
                let dn = q.at(pt).value;
                assert!((c.d_gaps[i] - (up - dn) / (2.0 * h)).abs() < 1e-6);
            }
        }
    }
}
