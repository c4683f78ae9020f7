//! A symmetric banded matrix with its Cholesky factorization: the Hessians of the 1D
//! (meridian) models couple only the DOFs of neighbouring nodes.

/// A symmetric `n × n` matrix with half-bandwidth `bw`, lower band stored by rows.
#[derive(Clone, Debug)]
pub struct Band {
    n: usize,
    bw: usize,
    /// `data[i * (bw + 1) + (bw − (i − j))] = A[i][j]` for `i − bw ≤ j ≤ i`.
    data: Vec<f64>,
}

impl Band {
    /// The zero matrix.
    pub fn zeros(n: usize, bw: usize) -> Band {
        Band {
            n,
            bw,
            data: vec![0.0; n * (bw + 1)],
        }
    }

    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }

    fn at(&self, i: usize, j: usize) -> usize {
        debug_assert!(j <= i && i - j <= self.bw);
        i * (self.bw + 1) + self.bw - (i - j)
    }

    /// `A[i][j]` (zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if i - j > self.bw {
            0.0
        } else {
            self.data[self.at(i, j)]
        }
    }

    /// Adds `v` to `A[i][j]` (and so to `A[j][i]`); `|i − j|` must be within the band.
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        assert!(
            i - j <= self.bw,
            "entry ({i}, {j}) outside the band {}",
            self.bw
        );
        let k = self.at(i, j);
        self.data[k] += v;
    }

    /// Adds `shift` to every diagonal entry.
    pub fn shift_diagonal(&mut self, shift: f64) {
        for i in 0..self.n {
            let k = self.at(i, i);
            self.data[k] += shift;
        }
    }

    /// Largest |diagonal entry|.
    pub fn max_diagonal(&self) -> f64 {
        (0..self.n)
            .map(|i| self.data[self.at(i, i)].abs())
            .fold(0.0, f64::max)
    }

    /// The Cholesky factor `L` (`A = L Lᵀ`), or `None` when `A` is not positive definite
    /// (a pivot ≤ 0 or not finite): by Sylvester's law, success is exactly positive
    /// definiteness.
    pub fn cholesky(&self) -> Option<Band> {
        let mut l = self.clone();
        let bw = self.bw;
        for i in 0..self.n {
            let j0 = i.saturating_sub(bw);
            for j in j0..=i {
                let mut s = l.data[l.at(i, j)];
                let k0 = j0.max(j.saturating_sub(bw));
                for k in k0..j {
                    s -= l.data[l.at(i, k)] * l.data[l.at(j, k)];
                }
                if i == j {
                    if !(s > 0.0 && s.is_finite()) {
                        return None;
                    }
                    let k = l.at(i, i);
                    l.data[k] = s.sqrt();
                } else {
                    let k = l.at(i, j);
                    l.data[k] = s / l.data[l.at(j, j)];
                }
            }
        }
        Some(l)
    }

    /// The Cholesky factor of `A + σI` for the smallest σ = 1e-8·max|A_ii|·10^m (m = 0,
    /// 1, …) that makes it positive definite: the shifted Newton matrix of a solve that is
    /// away from a minimum. `None` when no finite shift does.
    pub fn shifted_cholesky(&self) -> Option<Band> {
        let mut shift = 1e-8 * self.max_diagonal().max(1e-300);
        while shift.is_finite() {
            let mut s = self.clone();
            s.shift_diagonal(shift);
            if let Some(c) = s.cholesky() {
                return Some(c);
            }
            shift *= 10.0;
        }
        None
    }

    /// Solves `L Lᵀ x = b` with `self` a Cholesky factor from [`Band::cholesky`].
    pub fn cholesky_solve(&self, b: &[f64]) -> Vec<f64> {
        let (n, bw) = (self.n, self.bw);
        let mut y = b.to_vec();
        for i in 0..n {
            let mut s = y[i];
            for k in i.saturating_sub(bw)..i {
                s -= self.data[self.at(i, k)] * y[k];
            }
            y[i] = s / self.data[self.at(i, i)];
        }
        for i in (0..n).rev() {
            let mut s = y[i];
            for k in i + 1..(i + bw + 1).min(n) {
                s -= self.data[self.at(k, i)] * y[k];
            }
            y[i] = s / self.data[self.at(i, i)];
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A positive definite band solves to the vector it was built from; an indefinite one
    /// is refused.
    #[test]
    fn solves_and_detects_indefiniteness() {
        let (n, bw) = (9, 3);
        let mut a = Band::zeros(n, bw);
        for i in 0..n {
            a.add(i, i, 4.0 + i as f64 * 0.1);
            for d in 1..=bw.min(i) {
                a.add(i, i - d, 0.5 / d as f64 - 0.05 * i as f64 / 9.0);
            }
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
        let b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a.get(i, j) * x[j]).sum())
            .collect();
        let y = a.cholesky().unwrap().cholesky_solve(&b);
        for i in 0..n {
            assert!((y[i] - x[i]).abs() < 1e-13);
        }
        a.shift_diagonal(-5.0);
        assert!(a.cholesky().is_none());
    }
}
