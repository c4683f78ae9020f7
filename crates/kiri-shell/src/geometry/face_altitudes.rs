//! The three altitudes of one triangle together, with their gradients and a weighted sum
//! of their Hessians, sharing the work that [`altitude()`](super::altitude()) would repeat
//! for each vertex.
//!
//! # Definition
//!
//! Triangle `[q₀, q₁, q₂]` (mm). Edge `j` is opposite `qⱼ`: `eⱼ = qⱼ₊₂ − qⱼ₊₁` (indices
//! mod 3), `ℓⱼ = |eⱼ|`, `êⱼ = eⱼ/ℓⱼ`. With `N = (q₁ − q₀) × (q₂ − q₀)`, `r = |N|` (twice the
//! area) and `n = N/r`, the altitude of `qⱼ` over edge `j` is `hⱼ = r/ℓⱼ` (mm).
//!
//! # Derivatives
//!
//! Ordering `[q₀(3), q₁(3), q₂(3)]`. `∂N/∂qₖ = [eₖ]×`, so `∂r/∂qₖ = n × eₖ`, and
//! `∇²r = Jᵀ (I − n nᵀ)/r J + T` exactly as in [`altitude`](mod@super::altitude) (there with
//! the ordering `[c, a, b]` of one vertex): block `(k, m)` is
//! `−([eₖ]× [eₘ]× + ∇ₖr ∇ₘrᵀ)/r + Tₖₘ`, `Tₖ,ₖ₊₁ = −[n]×`, `Tₖ₊₁,ₖ = [n]×`, `Tₖₖ = 0`.
//! `∇ℓⱼ` is `−êⱼ` on `qⱼ₊₁`, `êⱼ` on `qⱼ₊₂`; `∇²ℓⱼ = (I − êⱼêⱼᵀ)/ℓⱼ` on those two diagonal
//! blocks and its negative off the diagonal. Then
//!
//! ```text
//! ∇hⱼ = ∇r/ℓⱼ − (hⱼ/ℓⱼ) ∇ℓⱼ,
//! Σⱼ wⱼ ∇²hⱼ = (Σⱼ wⱼ/ℓⱼ) ∇²r + Σⱼ (∇ℓⱼ uⱼᵀ + uⱼ ∇ℓⱼᵀ − wⱼ (hⱼ/ℓⱼ) ∇²ℓⱼ),
//! uⱼ = (wⱼ/ℓⱼ²)(hⱼ ∇ℓⱼ − ∇r),
//! ```
//!
//! the product rule on `hⱼ = r/ℓⱼ`. One `∇²r` serves all three altitudes, so the face
//! energy's Hessian needs one 9×9 evaluation instead of three.
//!
//! # Degenerate input
//!
//! [`FaceAltitudes::new`] returns `None` when an edge has zero length, when the sine of any
//! angle is below [`DEGENERACY_TOLERANCE`](super::DEGENERACY_TOLERANCE), or for non-finite
//! coordinates: the cases in which [`altitude()`](super::altitude()) of some vertex is `None`.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::{edge_ok, skew, triangle_ok};

/// The altitudes of a triangle's three vertices with their gradients; see the
/// [module docs](self).
#[derive(Clone, Debug)]
pub struct FaceAltitudes {
    /// `hⱼ` (mm): the altitude of `qⱼ` over the opposite edge.
    pub value: [f64; 3],
    /// `∂hⱼ/∂[q₀, q₁, q₂]` (mm/mm).
    pub grad: [SVector<f64, 9>; 3],
    /// Twice the area `r` (mm²).
    r: f64,
    /// Unit normal `n`.
    n: Vector3<f64>,
    /// Edge vectors `eⱼ` (mm).
    e: [Vector3<f64>; 3],
    /// Unit edge vectors `êⱼ`.
    eh: [Vector3<f64>; 3],
    /// Edge lengths `ℓⱼ` (mm).
    len: [f64; 3],
    /// `∂r/∂qₖ = n × eₖ` (mm).
    dr: [Vector3<f64>; 3],
}

impl FaceAltitudes {
    /// Altitudes and gradients of the triangle `q`; `None` for degenerate input.
    pub fn new(q: &[Vector3<f64>; 3]) -> Option<FaceAltitudes> {
        let e = [q[2] - q[1], q[0] - q[2], q[1] - q[0]];
        let nn = e[2].cross(&(-e[1]));
        let r2 = nn.norm_squared();
        let l2 = e.map(|v| v.norm_squared());
        // The sine of the angle at qⱼ, between the edges to qⱼ₊₁ and qⱼ₊₂.
        let ok =
            (0..3).all(|j| edge_ok(l2[j]) && triangle_ok(&e[(j + 2) % 3], &e[(j + 1) % 3], r2));
        if !ok {
            return None;
        }
        let r = r2.sqrt();
        let n = nn * (1.0 / r);
        let len = l2.map(f64::sqrt);
        let eh = [0, 1, 2].map(|j| e[j] * (1.0 / len[j]));
        let dr = e.map(|v| n.cross(&v));
        let value = len.map(|l| r / l);
        let grad = [0, 1, 2].map(|j| {
            let mut g = SVector::<f64, 9>::zeros();
            for k in 0..3 {
                g.fixed_rows_mut::<3>(3 * k).copy_from(&(dr[k] / len[j]));
            }
            let s = value[j] / len[j];
            let (a, b) = ((j + 1) % 3, (j + 2) % 3);
            for i in 0..3 {
                g[3 * a + i] += s * eh[j][i];
                g[3 * b + i] -= s * eh[j][i];
            }
            g
        });
        Some(FaceAltitudes {
            value,
            grad,
            r,
            n,
            e,
            eh,
            len,
            dr,
        })
    }

    /// `Σⱼ wⱼ ∂²hⱼ/∂[q₀, q₁, q₂]²` (1/mm times the unit of `w`), exactly symmetric.
    ///
    /// Evaluated block by block (3×3 blocks `(k, m)`, `k ≥ m`) from the expanded form
    /// `(s/r)((eₖ·eₘ) I − eₘeₖᵀ − ∇ₖr ∇ₘrᵀ) + s Tₖₘ − (Lₖ ∇ₘrᵀ + ∇ₖr Lₘᵀ) + Σⱼ ±Mⱼ` with
    /// `s = Σⱼ wⱼ/ℓⱼ`, `cⱼ = wⱼ/ℓⱼ²`, `L = Σⱼ cⱼ ∇ℓⱼ` and `Mⱼ = cⱼhⱼ(3êⱼêⱼᵀ − I)` on the
    /// blocks of edge `j`'s two vertices (+ on the diagonal blocks, − off it): the
    /// `2 cⱼhⱼ ∇ℓⱼ∇ℓⱼᵀ` of the `uⱼ` terms and the `∇²ℓⱼ` term together. The lower
    /// triangle is mirrored onto the upper.
    pub fn weighted_hessian(&self, w: [f64; 3]) -> SMatrix<f64, 9, 9> {
        let (r, len, eh, e, h, dr) = (self.r, &self.len, &self.eh, &self.e, &self.value, &self.dr);
        let s: f64 = (0..3).map(|j| w[j] / len[j]).sum();
        let sr = s / r;
        let c = [0, 1, 2].map(|j| w[j] / (len[j] * len[j]));
        // L on each vertex: ∇ℓⱼ is −êⱼ on qⱼ₊₁ and êⱼ on qⱼ₊₂.
        let mut l = [Vector3::zeros(); 3];
        for j in 0..3 {
            l[(j + 1) % 3] -= eh[j] * c[j];
            l[(j + 2) % 3] += eh[j] * c[j];
        }
        let sn = skew(&self.n) * s;
        let mut blocks = [[Matrix3::zeros(); 3]; 3];
        for k in 0..3 {
            for m in 0..=k {
                let mut b = -(e[m] * e[k].transpose() + dr[k] * dr[m].transpose()) * sr
                    - (l[k] * dr[m].transpose() + dr[k] * l[m].transpose());
                let d = sr * e[k].dot(&e[m]);
                for i in 0..3 {
                    b[(i, i)] += d;
                }
                // Lower blocks of T: (1, 0), (2, 1) are +[n]×, (2, 0) is −[n]×.
                match (k, m) {
                    (1, 0) | (2, 1) => b += sn,
                    (2, 0) => b -= sn,
                    _ => {}
                }
                blocks[k][m] = b;
            }
        }
        for j in 0..3 {
            let (a, b) = ((j + 1) % 3, (j + 2) % 3);
            let mj = (eh[j] * eh[j].transpose() * 3.0 - Matrix3::identity()) * (c[j] * h[j]);
            blocks[a][a] += mj;
            blocks[b][b] += mj;
            let (hi, lo) = if a > b { (a, b) } else { (b, a) };
            blocks[hi][lo] -= mj;
        }
        let mut out = SMatrix::<f64, 9, 9>::zeros();
        for k in 0..3 {
            for m in 0..=k {
                out.fixed_view_mut::<3, 3>(3 * k, 3 * m)
                    .copy_from(&blocks[k][m]);
            }
        }
        for col in 0..9 {
            for row in col + 1..9 {
                out[(col, row)] = out[(row, col)];
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::altitude;
    use crate::geometry::test_util::{random_triangle, rel_err, Rng};

    /// Against three separate [`altitude()`] calls (themselves checked against num-dual
    /// and finite differences), permuted from their `[c, a, b]` ordering: values,
    /// gradients and the weighted Hessian sum agree to round-off (1e-10 relative; thin
    /// triangles lose digits in both to the cancellation in the cross product), and the sum
    /// is exactly symmetric.
    #[test]
    fn agrees_with_three_single_altitudes() {
        let mut rng = Rng::new(0xfa3);
        let mut worst = 0.0f64;
        for _ in 0..200 {
            let q = random_triangle(&mut rng).0;
            let fa = FaceAltitudes::new(&q).unwrap();
            let w = [
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
            ];
            let sum = fa.weighted_hessian(w);
            let mut reference = SMatrix::<f64, 9, 9>::zeros();
            for j in 0..3 {
                let order = [j, (j + 1) % 3, (j + 2) % 3];
                let single = altitude(&q[j], &q[order[1]], &q[order[2]]).unwrap();
                worst = worst.max((fa.value[j] - single.value).abs() / single.value);
                let mut g = SVector::<f64, 9>::zeros();
                for (blk, &k) in order.iter().enumerate() {
                    for i in 0..3 {
                        g[3 * k + i] = single.grad[3 * blk + i];
                        for (bm, &m) in order.iter().enumerate() {
                            for l in 0..3 {
                                reference[(3 * k + i, 3 * m + l)] +=
                                    w[j] * single.hess[(3 * blk + i, 3 * bm + l)];
                            }
                        }
                    }
                }
                worst = worst.max(rel_err(fa.grad[j].as_slice(), g.as_slice(), 0.0));
            }
            worst = worst.max(rel_err(sum.as_slice(), reference.as_slice(), 0.0));
            assert_eq!(sum, sum.transpose());
        }
        assert!(worst <= 1e-10, "relative difference {worst:e}");
    }

    /// Degenerate triangles (a repeated vertex, collinear vertices, NaN) give `None`, as
    /// [`altitude()`] does.
    #[test]
    fn degenerate_triangles_are_rejected() {
        let a = Vector3::new(0.0, 0.0, 0.0);
        let b = Vector3::new(1.5, 0.0, 0.0);
        let c = Vector3::new(0.3, 2.0, 0.0);
        assert!(FaceAltitudes::new(&[a, b, c]).is_some());
        assert!(FaceAltitudes::new(&[a, a, c]).is_none());
        assert!(FaceAltitudes::new(&[a, b, Vector3::new(4.0, 0.0, 0.0)]).is_none());
        assert!(FaceAltitudes::new(&[a, b, Vector3::new(0.5, 1e-18, 0.0)]).is_none());
        assert!(FaceAltitudes::new(&[a, b, Vector3::new(f64::NAN, 1.0, 0.0)]).is_none());
    }
}
