//! Test helpers shared by the geometry tests: a small deterministic PRNG, random rigid
//! motions, point packing, generic 3-vector algebra over dual numbers, and error measures.

use nalgebra::{Rotation3, SVector, Vector3};
use num_dual::DualNum;

/// Points stacked into one coordinate vector `[p₀, p₁, …]` (`N` = 3 × the number of points).
pub fn pack<const N: usize>(p: &[Vector3<f64>]) -> SVector<f64, N> {
    assert_eq!(3 * p.len(), N, "{} points into {N} coordinates", p.len());
    SVector::from_fn(|i, _| p[i / 3][i % 3])
}

/// SplitMix64: deterministic, dependency-free random numbers for tests.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }

    pub fn vector(&mut self, lo: f64, hi: f64) -> Vector3<f64> {
        Vector3::new(
            self.uniform(lo, hi),
            self.uniform(lo, hi),
            self.uniform(lo, hi),
        )
    }

    /// A random rotation (random axis, angle in `[0, π)`).
    pub fn rotation(&mut self) -> Rotation3<f64> {
        loop {
            let v = self.vector(-1.0, 1.0);
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return Rotation3::new(v / n * self.uniform(0.0, std::f64::consts::PI));
            }
        }
    }
}

/// A random triangle `[c, a, b]`: edge `ab` of length 0.3–3 mm, the foot of `c` anywhere from
/// −0.7 to 1.7 edge lengths along it (also outside the edge), altitude 1e-3 to 10 edge
/// lengths, then a random rigid motion. Returns the triangle and the exact altitude of `c`.
pub fn random_triangle(rng: &mut Rng) -> ([Vector3<f64>; 3], f64) {
    let l = rng.uniform(0.3, 3.0);
    let s = rng.uniform(-0.7, 1.7) * l;
    let h = l * 10f64.powf(rng.uniform(-3.0, 1.0));
    let p = [
        Vector3::new(s, h, 0.0),
        Vector3::zeros(),
        Vector3::new(l, 0.0, 0.0),
    ];
    let rot = rng.rotation();
    let t = rng.vector(-10.0, 10.0);
    (p.map(|v| rot * v + t), h)
}

/// Generic 3-vector over a dual number type.
pub type V3<D> = [D; 3];

pub fn sub<D: DualNum<Primitive = f64>>(p: &V3<D>, q: &V3<D>) -> V3<D> {
    [
        p[0].clone() - q[0].clone(),
        p[1].clone() - q[1].clone(),
        p[2].clone() - q[2].clone(),
    ]
}

pub fn cross<D: DualNum<Primitive = f64>>(p: &V3<D>, q: &V3<D>) -> V3<D> {
    [
        p[1].clone() * q[2].clone() - p[2].clone() * q[1].clone(),
        p[2].clone() * q[0].clone() - p[0].clone() * q[2].clone(),
        p[0].clone() * q[1].clone() - p[1].clone() * q[0].clone(),
    ]
}

pub fn dot<D: DualNum<Primitive = f64>>(p: &V3<D>, q: &V3<D>) -> D {
    p[0].clone() * q[0].clone() + p[1].clone() * q[1].clone() + p[2].clone() * q[2].clone()
}

/// Point `k` (coordinates `3k..3k+3`) of a flat coordinate slice.
pub fn point<D: Clone>(x: &[D], k: usize) -> V3<D> {
    [x[3 * k].clone(), x[3 * k + 1].clone(), x[3 * k + 2].clone()]
}

/// `atan2` that differentiates through the well-conditioned quotient (num-dual's own
/// `atan2` differentiates `atan(y/x)`, which breaks down at `x = 0`).
pub fn atan2<D: DualNum<Primitive = f64>>(y: D, x: D) -> D {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (yr, xr) = (y.re(), x.re());
    let mut r = if yr.abs() <= xr.abs() {
        let t = (y / x).atan();
        if xr >= 0.0 {
            t
        } else if yr >= 0.0 {
            t + PI
        } else {
            t - PI
        }
    } else {
        let t = (x / y).atan();
        if yr >= 0.0 {
            -t + FRAC_PI_2
        } else {
            -t - FRAC_PI_2
        }
    };
    // Value from the primitive atan2 for a correctly rounded reference value.
    let re = yr.atan2(xr);
    r = r.clone() - (r.re() - re);
    r
}

/// `max |a − b| / max(max |b|, floor)` over all entries (error relative to the max-norm of
/// the reference, a stricter scale than the Frobenius norm).
pub fn rel_err(a: &[f64], b: &[f64], floor: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(floor, |m, v| m.max(v.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    err / scale
}
