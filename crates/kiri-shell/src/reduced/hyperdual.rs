//! Second-order forward-mode dual numbers over `N` variables, stored inline (value,
//! gradient, full symmetric Hessian): the exact derivatives of the reduced models' strains
//! in their local unknowns, at a few hundred flops per operation for N ≤ 12.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// The arithmetic the reduced models' kinematics needs: `f64` and [`HyperDual`].
pub trait Real:
    Clone
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + AddAssign
    + From<f64>
{
    /// Square root.
    fn sqrt(self) -> Self;
    /// `self^p` for a real exponent `p` (the value must be positive unless `p` is a
    /// non-negative integer).
    fn powf(self, p: f64) -> Self;
    /// The value (the real part).
    fn value(&self) -> f64;
}

impl Real for f64 {
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    fn powf(self, p: f64) -> f64 {
        f64::powf(self, p)
    }
    fn value(&self) -> f64 {
        *self
    }
}

/// A number `v + gᵀε + ½ εᵀHε` in `N` infinitesimals (second order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HyperDual<const N: usize> {
    /// Value.
    pub v: f64,
    /// Gradient.
    pub g: [f64; N],
    /// Hessian.
    pub h: [[f64; N]; N],
}

impl<const N: usize> HyperDual<N> {
    /// The `i`-th variable at value `v`.
    pub fn variable(v: f64, i: usize) -> Self {
        let mut g = [0.0; N];
        g[i] = 1.0;
        HyperDual {
            v,
            g,
            h: [[0.0; N]; N],
        }
    }

    /// `f(self)` from `f`, `f'`, `f''` at the value.
    fn chain(self, f: f64, d1: f64, d2: f64) -> Self {
        let mut out = HyperDual {
            v: f,
            g: [0.0; N],
            h: [[0.0; N]; N],
        };
        for i in 0..N {
            out.g[i] = d1 * self.g[i];
            for j in 0..N {
                out.h[i][j] = d1 * self.h[i][j] + d2 * self.g[i] * self.g[j];
            }
        }
        out
    }

    /// `1/self`.
    pub fn recip(self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }
}

impl<const N: usize> From<f64> for HyperDual<N> {
    fn from(v: f64) -> Self {
        HyperDual {
            v,
            g: [0.0; N],
            h: [[0.0; N]; N],
        }
    }
}

impl<const N: usize> Add for HyperDual<N> {
    type Output = Self;
    fn add(mut self, o: Self) -> Self {
        self += o;
        self
    }
}

impl<const N: usize> AddAssign for HyperDual<N> {
    fn add_assign(&mut self, o: Self) {
        self.v += o.v;
        for i in 0..N {
            self.g[i] += o.g[i];
            for j in 0..N {
                self.h[i][j] += o.h[i][j];
            }
        }
    }
}

impl<const N: usize> Neg for HyperDual<N> {
    type Output = Self;
    fn neg(self) -> Self {
        self * -1.0
    }
}

impl<const N: usize> Sub for HyperDual<N> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self + (-o)
    }
}

impl<const N: usize> Mul for HyperDual<N> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let mut out = HyperDual {
            v: self.v * o.v,
            g: [0.0; N],
            h: [[0.0; N]; N],
        };
        for i in 0..N {
            out.g[i] = self.v * o.g[i] + o.v * self.g[i];
            for j in 0..N {
                out.h[i][j] = self.v * o.h[i][j]
                    + o.v * self.h[i][j]
                    + self.g[i] * o.g[j]
                    + o.g[i] * self.g[j];
            }
        }
        out
    }
}

impl<const N: usize> Div for HyperDual<N> {
    type Output = Self;
    // Division is multiplication by the reciprocal (which carries its own derivatives).
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn div(self, o: Self) -> Self {
        self * o.recip()
    }
}

impl<const N: usize> Add<f64> for HyperDual<N> {
    type Output = Self;
    fn add(mut self, c: f64) -> Self {
        self.v += c;
        self
    }
}

impl<const N: usize> Sub<f64> for HyperDual<N> {
    type Output = Self;
    fn sub(mut self, c: f64) -> Self {
        self.v -= c;
        self
    }
}

impl<const N: usize> Mul<f64> for HyperDual<N> {
    type Output = Self;
    fn mul(mut self, c: f64) -> Self {
        self.v *= c;
        for i in 0..N {
            self.g[i] *= c;
            for j in 0..N {
                self.h[i][j] *= c;
            }
        }
        self
    }
}

impl<const N: usize> Real for HyperDual<N> {
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * s * s))
    }
    fn powf(self, p: f64) -> Self {
        let v = self.v;
        self.chain(
            v.powf(p),
            p * v.powf(p - 1.0),
            p * (p - 1.0) * v.powf(p - 2.0),
        )
    }
    fn value(&self) -> f64 {
        self.v
    }
}

/// Value, gradient and Hessian of `f` at `x`.
pub fn hessian_of<const N: usize>(
    f: impl Fn(&[HyperDual<N>; N]) -> HyperDual<N>,
    x: &[f64; N],
) -> HyperDual<N> {
    let vars: [HyperDual<N>; N] = std::array::from_fn(|i| HyperDual::variable(x[i], i));
    f(&vars)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;
    use num_dual::DualNum;

    /// A rational, square-root expression against num-dual's second-order duals.
    #[test]
    fn matches_num_dual() {
        fn f<
            T: Clone
                + std::ops::Mul<Output = T>
                + std::ops::Add<Output = T>
                + std::ops::Div<Output = T>
                + std::ops::Sub<Output = T>,
        >(
            x: &[T; 3],
            sqrt: impl Fn(T) -> T,
        ) -> T {
            let a = x[0].clone() * x[1].clone() - x[2].clone();
            let b = sqrt(x[0].clone() * x[0].clone() + x[2].clone() * x[2].clone());
            a / b + x[1].clone() * x[1].clone() * x[2].clone()
        }
        let x = [0.7, -1.3, 2.1];
        let hd = hessian_of(|v| f(v, |t| t.sqrt()), &x);
        let (v, g, h) = num_dual::hessian(
            |y| {
                let a: [_; 3] = std::array::from_fn(|i| y[i]);
                f(&a, |t| t.sqrt())
            },
            &SVector::<f64, 3>::from_column_slice(&x),
        );
        assert!((hd.v - v).abs() < 1e-14);
        for i in 0..3 {
            assert!((hd.g[i] - g[i]).abs() < 1e-13);
            for j in 0..3 {
                assert!((hd.h[i][j] - h[(i, j)]).abs() < 1e-12);
            }
        }
    }
}
