//! The contact energy: IPC's log barrier (Li et al. 2020, "Incremental Potential Contact")
//! on the clearance of point–triangle and edge–edge pairs between non-neighbouring
//! primitives, summed over a pair list. One energy term, added to the shell energy by the
//! solver (see [`crate::solve::contact`]).
//!
//! For a pair with distance `d` between its mid-surface primitives (mm,
//! [`crate::geometry::contact_distance`]) the clearance is `c = d − ξ`, `ξ` the pair's
//! offset ([`ContactPair::offset`]), and the energy
//!
//! `E = κ · m(x) · b(c)`, `b(c) = −(c − d̂)² ln(c / d̂)` for `0 < c < d̂`, 0 beyond,
//!
//! with `d̂` the activation distance (mm), `κ` the stiffness (kPa·mm³/mm² = kPa·mm), and `m`
//! IPC's edge–edge mollifier (1 for point–triangle pairs): with `e = |u × v|²` of the two
//! edges and `ε = 10⁻³ |u₀|² |v₀|²` (rest lengths), `m = (2 − e/ε) e/ε` for `e < ε`, else 1,
//! which removes the jump of the line–line distance as the edges turn parallel. `b` is
//! C² at `c = d̂` and → ∞ as `c → 0⁺`: no state of finite energy has a pair at zero
//! clearance.
//!
//! **The offset ξ.** The layers extend below and above the reference surface (the bonded
//! interface): `h_b/λ²` below and `h_t` above where both layers are present, only the bare
//! layer in a kirigami gap. Which side of a sheet faces the other changes with the state;
//! the offset is the mean over the four facing combinations, `ξ = (t_A + t_B)/2` with `t`
//! the laminate thickness of each primitive (the mean of its vertices' largest incident-face
//! thickness, [`crate::energy::shell::Shell::thickness`]): exact for a top surface facing a
//! bottom one of equal laminates (stacked sheets, coil turns, overlapping petals), a
//! thickness-mean for top–top or bottom–bottom contact. It is capped at
//! [`ContactPair::offset`]'s `cap · d_ref` (`d_ref` the pair's distance in the flat
//! reference), so that no pair starts inside its own offset: primitives near each other on
//! the sheet (gap sides, a point and the triangles around its one-ring) keep clearances of
//! the order of their sheet distance and only touch if the sheet folds onto itself.
//!
//! Derivatives are exact (second-order dual numbers through the feature-pair closed form);
//! each pair's 12×12 Hessian can be projected to positive semi-definite (eigenvalues
//! clamped at 0), which keeps Newton's matrix from losing definiteness to the barrier.

use nalgebra::{SMatrix, SVector, Vector3};
use num_dual::{hessian, DualNum};

use crate::geometry::contact_distance::{
    edge_cross_squared, edge_edge_kind, point_triangle_kind, squared_distance, to_generic,
    DistanceKind,
};

/// A pair's local Hessian over its four vertices' coordinates.
pub type PairHess = SMatrix<f64, 12, 12>;

/// What kind of primitive pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PairKind {
    /// Vertex `v[0]` against triangle `v[1] v[2] v[3]`.
    PointTriangle,
    /// Edge `v[0] v[1]` against edge `v[2] v[3]`.
    EdgeEdge,
}

/// One contact pair: four distinct vertices (no shared vertex), its offset, and (edge–edge)
/// the mollifier threshold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPair {
    /// Kind of pair.
    pub kind: PairKind,
    /// Mesh vertices, ordered as [`PairKind`] says.
    pub vertices: [usize; 4],
    /// Offset ξ subtracted from the mid-surface distance (mm): see the module docs.
    pub offset: f64,
    /// Mollifier threshold ε (mm⁴; 0 for point–triangle pairs: no mollifier).
    pub mollifier_eps: f64,
}

/// The barrier's value `b(c)` (mm²) for clearance `c` and activation distance `dhat` (mm):
/// 0 for `c ≥ d̂`, +∞ for `c ≤ 0`.
pub fn barrier(c: f64, dhat: f64) -> f64 {
    if c >= dhat {
        0.0
    } else if c <= 0.0 {
        f64::INFINITY
    } else {
        -(c - dhat) * (c - dhat) * (c / dhat).ln()
    }
}

fn barrier_dual<D: DualNum<Primitive = f64>>(c: D, dhat: f64) -> D {
    let r = c.clone() - dhat;
    -(r.clone() * r) * (c / dhat).ln()
}

fn mollifier_dual<D: DualNum<Primitive = f64>>(e: D, eps: f64) -> D {
    let r = e / eps;
    (-r.clone() + 2.0) * r
}

/// The four vertex positions of `pair` in state `x` (positions first, `x[3v..3v+3]`).
pub fn pair_points(pair: &ContactPair, x: &[f64]) -> [Vector3<f64>; 4] {
    pair.vertices
        .map(|v| Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]))
}

/// The closest-feature pair of four points of a pair of this kind.
pub fn kind_of(kind: PairKind, p: &[Vector3<f64>; 4]) -> DistanceKind {
    match kind {
        PairKind::PointTriangle => point_triangle_kind(p),
        PairKind::EdgeEdge => edge_edge_kind(p),
    }
}

/// Mid-surface distance (mm) of the pair's four points.
pub fn points_distance(kind: PairKind, p: &[Vector3<f64>; 4]) -> f64 {
    squared_distance::<f64>(kind_of(kind, p), &to_generic(p)).sqrt()
}

/// The pair's clearance `d − ξ` (mm) in state `x`.
pub fn clearance(pair: &ContactPair, x: &[f64]) -> f64 {
    points_distance(pair.kind, &pair_points(pair, x)) - pair.offset
}

/// The contact energy's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Barrier {
    /// Activation distance d̂ (mm): pairs with clearance ≥ d̂ contribute nothing.
    pub dhat: f64,
    /// Stiffness κ (kPa·mm: the energy is κ times a length²).
    pub kappa: f64,
}

/// One pair's energy with its gradient and Hessian over the pair's 12 coordinates.
#[derive(Clone, Debug)]
pub struct PairDerivatives {
    /// Energy (kPa·mm³).
    pub energy: f64,
    /// Gradient (kPa·mm³/mm), vertex-major `[x0, y0, z0, x1, …]`.
    pub grad: SVector<f64, 12>,
    /// Hessian (kPa·mm³/mm²), projected to positive semi-definite if asked.
    pub hess: PairHess,
}

impl Barrier {
    /// The pair's energy in state `x` (kPa·mm³): 0 when inactive, +∞ at or below zero
    /// clearance.
    pub fn pair_energy(&self, pair: &ContactPair, x: &[f64]) -> f64 {
        let p = pair_points(pair, x);
        let c = points_distance(pair.kind, &p) - pair.offset;
        if c >= self.dhat {
            return 0.0;
        }
        let m = self.mollifier(pair, &p);
        self.kappa * m * barrier(c, self.dhat)
    }

    fn mollifier(&self, pair: &ContactPair, p: &[Vector3<f64>; 4]) -> f64 {
        if pair.kind == PairKind::EdgeEdge {
            let e: f64 = edge_cross_squared(&to_generic::<f64>(p));
            if e < pair.mollifier_eps {
                return mollifier_dual(e, pair.mollifier_eps);
            }
        }
        1.0
    }

    /// The pair's energy, gradient and Hessian (projected to PSD when `project`) in state
    /// `x`; `None` when the pair is inactive (clearance ≥ d̂) or at or below zero clearance.
    pub fn pair_derivatives(
        &self,
        pair: &ContactPair,
        x: &[f64],
        project: bool,
    ) -> Option<PairDerivatives> {
        let p = pair_points(pair, x);
        let kind = kind_of(pair.kind, &p);
        let c = squared_distance::<f64>(kind, &to_generic(&p)).sqrt() - pair.offset;
        if !(c > 0.0 && c < self.dhat) {
            return None;
        }
        let mollify = pair.kind == PairKind::EdgeEdge
            && edge_cross_squared(&to_generic::<f64>(&p)) < pair.mollifier_eps;
        let (offset, dhat, eps) = (pair.offset, self.dhat, pair.mollifier_eps);
        let y = SVector::<f64, 12>::from_fn(|i, _| p[i / 3][i % 3]);
        let (e, g, h) = hessian(
            |y| {
                let q: [[_; 3]; 4] = std::array::from_fn(|v| std::array::from_fn(|k| y[3 * v + k]));
                let d = squared_distance(kind, &q).sqrt() - offset;
                let b = barrier_dual(d, dhat);
                if mollify {
                    b * mollifier_dual(edge_cross_squared(&q), eps)
                } else {
                    b
                }
            },
            &y,
        );
        let mut hess = h * self.kappa;
        if project {
            hess = project_psd(&hess);
        }
        Some(PairDerivatives {
            energy: self.kappa * e,
            grad: g * self.kappa,
            hess,
        })
    }
}

/// The nearest positive semi-definite matrix to a symmetric `h` (Frobenius norm): its
/// eigen-decomposition with negative eigenvalues set to 0.
pub fn project_psd(h: &PairHess) -> PairHess {
    let sym = (h + h.transpose()) * 0.5;
    let eig = sym.symmetric_eigen();
    if eig.eigenvalues.iter().all(|&l| l >= 0.0) {
        return sym;
    }
    let lam = eig.eigenvalues.map(|l| l.max(0.0));
    eig.eigenvectors * SMatrix::<f64, 12, 12>::from_diagonal(&lam) * eig.eigenvectors.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_util::Rng;

    /// A pair near contact: clearance uniform in (0.05, 0.95) d̂ for offset 0.3 mm, in a
    /// random feature configuration of the given kind.
    fn near_pair(rng: &mut Rng, kind: PairKind, dhat: f64) -> (ContactPair, Vec<f64>) {
        loop {
            let mut x: Vec<f64> = (0..12).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let pair = ContactPair {
                kind,
                vertices: [0, 1, 2, 3],
                offset: 0.3,
                mollifier_eps: if kind == PairKind::EdgeEdge {
                    0.05
                } else {
                    0.0
                },
            };
            // Move vertex 0 (and 1 for edges) along the separation to the wanted clearance.
            let p = pair_points(&pair, &x);
            let dk = kind_of(kind, &p);
            let d = points_distance(kind, &p);
            let target = 0.3 + dhat * rng.uniform(0.05, 0.95);
            if d < 1e-3 || matches!(dk, DistanceKind::PointPoint(..)) && rng.uniform(0.0, 1.0) < 0.5
            {
                continue;
            }
            // Scale the configuration about the far primitive's centroid: distances scale.
            let s = target / d;
            let movers: &[usize] = if kind == PairKind::PointTriangle {
                &[0]
            } else {
                &[0, 1]
            };
            let fixed: Vec<usize> = (0..4).filter(|v| !movers.contains(v)).collect();
            let mut centre = Vector3::zeros();
            for &v in &fixed {
                centre += Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
            }
            centre /= fixed.len() as f64;
            for v in 0..4 {
                for k in 0..3 {
                    x[3 * v + k] = centre[k] + s * (x[3 * v + k] - centre[k]);
                }
            }
            let c = clearance(&pair, &x);
            if c > 0.02 * dhat && c < 0.98 * dhat && kind_of(kind, &pair_points(&pair, &x)) == dk {
                return (pair, x);
            }
        }
    }

    fn rel(a: &[f64], b: &[f64]) -> f64 {
        let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
            / scale
    }

    /// Gradient against central differences of the energy, Hessian (unprojected) against
    /// central differences of the gradient, for point–triangle and edge–edge pairs in every
    /// feature configuration, mollified or not. Step 1e-7 mm against clearances ≥ 2e-3 mm
    /// (d̂ = 0.1 mm): the truncation error `h² f'''` relative to `f'` is below 1e-6, the
    /// round-off `ε f / h` below 1e-7; the tolerance 1e-5 covers both with margin.
    #[test]
    fn gradient_and_hessian_match_finite_differences() {
        let mut rng = Rng::new(1919);
        let b = Barrier {
            dhat: 0.1,
            kappa: 7.0,
        };
        let (mut worst_g, mut worst_h) = (0.0f64, 0.0f64);
        let mut mollified = 0;
        for case in 0..200 {
            let kind = if case % 2 == 0 {
                PairKind::PointTriangle
            } else {
                PairKind::EdgeEdge
            };
            let (pair, x) = near_pair(&mut rng, kind, b.dhat);
            let p = pair_points(&pair, &x);
            if kind == PairKind::EdgeEdge
                && edge_cross_squared(&to_generic::<f64>(&p)) < pair.mollifier_eps
            {
                mollified += 1;
            }
            let d = b.pair_derivatives(&pair, &x, false).expect("active");
            assert!((d.energy - b.pair_energy(&pair, &x)).abs() <= 1e-12 * d.energy.abs());
            let h = 1e-7;
            let mut g_fd = vec![0.0; 12];
            let mut h_fd = vec![0.0; 144];
            for i in 0..12 {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[i] += h;
                xm[i] -= h;
                g_fd[i] = (b.pair_energy(&pair, &xp) - b.pair_energy(&pair, &xm)) / (2.0 * h);
                let gp = b.pair_derivatives(&pair, &xp, false).unwrap().grad;
                let gm = b.pair_derivatives(&pair, &xm, false).unwrap().grad;
                for j in 0..12 {
                    h_fd[12 * i + j] = (gp[j] - gm[j]) / (2.0 * h);
                }
            }
            let eg = rel(d.grad.as_slice(), &g_fd);
            let eh = rel(d.hess.as_slice(), &h_fd);
            assert!(
                eg < 1e-5 && eh < 1e-5,
                "case {case} {kind:?}: grad {eg:e}, hess {eh:e}"
            );
            worst_g = worst_g.max(eg);
            worst_h = worst_h.max(eh);
        }
        assert!(mollified > 0, "no mollified edge pair was tested");
        println!("barrier vs FD: grad rel ≤ {worst_g:.2e}, hess rel ≤ {worst_h:.2e} ({mollified} mollified)");
    }

    /// The barrier's facts: 0 at and beyond d̂ with zero slope there, positive and
    /// decreasing inside, unbounded at zero clearance; the projected Hessian is PSD and
    /// equals the Hessian when that already is.
    #[test]
    fn barrier_shape_and_projection() {
        let dhat = 0.2;
        assert_eq!(barrier(dhat, dhat), 0.0);
        assert_eq!(barrier(1.5 * dhat, dhat), 0.0);
        assert_eq!(barrier(0.0, dhat), f64::INFINITY);
        let mut prev = f64::INFINITY;
        for i in 1..100 {
            let c = dhat * i as f64 / 100.0;
            let v = barrier(c, dhat);
            assert!(v > 0.0 && v < prev, "c = {c}: {v} vs {prev}");
            prev = v;
        }
        assert!(barrier(1e-12, dhat) > 1.0);
        let slope = (barrier(dhat - 1e-6, dhat) - barrier(dhat - 2e-6, dhat)) / 1e-6;
        assert!(slope.abs() < 1e-5, "slope at d̂: {slope:e}");
        let mut rng = Rng::new(7);
        let b = Barrier { dhat, kappa: 3.0 };
        for case in 0..40 {
            let kind = if case % 2 == 0 {
                PairKind::PointTriangle
            } else {
                PairKind::EdgeEdge
            };
            let (pair, x) = near_pair(&mut rng, kind, dhat);
            let raw = b.pair_derivatives(&pair, &x, false).unwrap().hess;
            let psd = b.pair_derivatives(&pair, &x, true).unwrap().hess;
            let lmin = psd.symmetric_eigen().eigenvalues.min();
            let scale = raw.norm();
            assert!(lmin >= -1e-12 * scale, "projected λ_min {lmin:e}");
            if raw.symmetric_eigen().eigenvalues.min() >= 0.0 {
                assert!((raw - psd).norm() <= 1e-12 * scale);
            }
        }
    }
}
