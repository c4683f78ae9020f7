//! Bloch-wave stability of a cyclically symmetric state: the disc's Hessian restricted to
//! the fields `u_j = e^{i k j 2π/n} R^j u_0` (copy `j`, harmonic `k`) is a Hermitian matrix of
//! sector size, assembled from the sector's Hessian entries by weighting the coupling of
//! copies `c` and `c + d` with `e^{i k d 2π/n}`. The harmonics `k = 0..n−1` split the disc's
//! DOF space orthogonally, so the union of their spectra is the disc Hessian's; `k` and
//! `n − k` are complex conjugates with one spectrum, and the real form
//! `[[A, −B], [B, A]]` of `H_k = A + iB` holds both. Harmonics `0` and `n/2` are real.
//!
//! The centre is its own image: in harmonic `k` it may move only along the eigenvector of
//! `e^{ikφ} R(φ)` with eigenvalue 1 (`e_z` for `k ≡ 0`, `(1, ±i, 0)/√2` for `k ≡ ±1`,
//! nothing otherwise). Rigid motions live in `k = 0` (axial rotation, axial translation)
//! and `k = ±1` (in-plane translations, tilts); the stability test pins them as the full
//! solver does (the centre, and one rim vertex on the sector side: its tangential
//! position for `k = 0`, its height for `k = ±1`), so a pinned Hessian's lowest eigenvalue
//! crosses zero where the free disc's lowest non-rigid one does.

use faer::{Mat, Side};

use super::assembly::HessEntry;
use super::orbit::SectorMap;
use super::pattern::SectorPattern;
use crate::energy::shell::Shell;
use crate::solve::eigen::{lowest_eigenpairs, EigenSettings};
use crate::solve::linear::{Inertia, LdltSolver, LinearError};

/// One Bloch harmonic of an n-sector disc.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Harmonic {
    /// Harmonic number `k` (`0 ≤ k ≤ n/2`; `k` stands for `k` and `n − k`).
    pub k: usize,
    /// Number of sectors n.
    pub n: usize,
}

impl Harmonic {
    /// Whether the harmonic's matrix is real (`k = 0`, or `k = n/2` for even n).
    pub fn is_real(&self) -> bool {
        (2 * self.k).is_multiple_of(self.n)
    }

    /// Number of parts (real, imaginary) of each sector DOF in the real form.
    pub fn parts(&self) -> usize {
        if self.is_real() {
            1
        } else {
            2
        }
    }

    /// `e^{i k d 2π/n}` as `(cos, sin)`, exact (±1, 0) for the real harmonics.
    pub fn phase(&self, offset: i32) -> (f64, f64) {
        let m = (self.k as i64 * offset as i64).rem_euclid(self.n as i64);
        if m == 0 {
            return (1.0, 0.0);
        }
        if 2 * m == self.n as i64 {
            return (-1.0, 0.0);
        }
        let t = std::f64::consts::TAU * m as f64 / self.n as f64;
        (t.cos(), t.sin())
    }

    /// Where centre component `p` (0, 1, 2: sector-frame x, y, z) goes: the centre's one
    /// Bloch DOF (stored at component 0 or 2) with its coefficient, or nowhere.
    fn centre_target(&self, p: usize) -> Option<(usize, (f64, f64))> {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let k = self.k % self.n;
        match p {
            2 if k == 0 => Some((2, (1.0, 0.0))),
            0 if k == 1 => Some((0, (s, 0.0))),
            1 if k == 1 => Some((0, (0.0, s))),
            _ => None,
        }
    }

    /// Components without a DOF in this harmonic (the centre's, outside its allowed
    /// direction), per part.
    fn absent(&self, p: usize) -> bool {
        let k = self.k % self.n;
        p < 3 && !(k == 0 && p == 2) && !(k == 1 && p == 0)
    }
}

/// Whether the stability test pins the rigid modes, or the free spectrum is wanted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rigid {
    /// Pin the rigid modes of the harmonic (stability; eigenvalues of the pinned matrix).
    Pinned,
    /// Keep them, and weight the centre so that the eigenvalues are the disc Hessian's.
    Free,
}

/// The pinned components of harmonic `h` (length `parts · n_dofs`).
pub fn pinned_components(map: &SectorMap, h: Harmonic, rigid: Rigid) -> Vec<bool> {
    let nd = map.n_dofs();
    let mut pinned = vec![false; h.parts() * nd];
    let rim = map.side_rim_vertex;
    for part in 0..h.parts() {
        let o = part * nd;
        for p in 0..3 {
            pinned[o + p] = h.absent(p);
        }
        if rigid == Rigid::Pinned {
            match h.k % h.n {
                0 => {
                    pinned[o + 2] = true;
                    pinned[o + 3 * rim + 1] = true;
                }
                1 => {
                    pinned[o] = true;
                    pinned[o + 3 * rim + 2] = true;
                }
                _ => {}
            }
        }
    }
    pinned
}

/// Calls `sink(a, b, value)` for every entry of harmonic `h`'s real-form matrix (both
/// triangles; components as in [`SectorPattern`]) given the sector Hessian `entries`.
/// With `centre_weight`, the centre's DOF is scaled by it (√n makes the eigenvalues the
/// disc Hessian's: the centre is one vertex, every other sector DOF stands for n).
pub fn for_each_entry(
    map: &SectorMap,
    entries: &[HessEntry],
    h: Harmonic,
    centre_weight: f64,
    mut sink: impl FnMut(usize, usize, f64),
) {
    for_each_coefficient(map, entries, h, centre_weight, |i, a, b, c| {
        sink(a, b, c * entries[i].value)
    });
}

/// As [`for_each_entry`], handing `sink(entry, a, b, coefficient)`: the contribution of
/// entry `entry` to component pair `(a, b)` is `coefficient · entries[entry].value`. The
/// coefficients depend on the harmonic and the entries' structure only.
pub fn for_each_coefficient(
    map: &SectorMap,
    entries: &[HessEntry],
    h: Harmonic,
    centre_weight: f64,
    mut sink: impl FnMut(usize, usize, usize, f64),
) {
    let nd = map.n_dofs();
    let target = |p: usize| -> Option<(usize, (f64, f64))> {
        if p < 3 {
            h.centre_target(p)
                .map(|(t, (re, im))| (t, (re * centre_weight, im * centre_weight)))
        } else {
            Some((p, (1.0, 0.0)))
        }
    };
    let real = h.is_real();
    for (i, e) in entries.iter().enumerate() {
        let (c, s) = h.phase(e.offset);
        let (a, b) = (e.row as usize, e.col as usize);
        let mut emit = |a: usize, b: usize, re: f64, im: f64| {
            let (Some((ta, ca)), Some((tb, cb))) = (target(a), target(b)) else {
                return;
            };
            // conj(ca) · (re + i im) · cb.
            let (xr, xi) = (ca.0 * re + ca.1 * im, ca.0 * im - ca.1 * re);
            let (vr, vi) = (xr * cb.0 - xi * cb.1, xr * cb.1 + xi * cb.0);
            sink(i, ta, tb, vr);
            if !real {
                sink(i, ta + nd, tb + nd, vr);
                sink(i, ta, tb + nd, -vi);
                sink(i, ta + nd, tb, vi);
            }
        };
        emit(a, b, c, s);
        if a != b {
            emit(b, a, c, -s);
        }
    }
}

/// Where every sector Hessian entry lands in one pattern's value array, with its
/// coefficient: made once per mesh (the entries' structure does not change with the
/// state), so filling the values is one pass.
#[derive(Clone, Debug, Default)]
pub struct ScatterMap {
    entries: usize,
    items: Vec<(u32, u32, f64)>,
}

impl ScatterMap {
    /// The map of harmonic `h` onto `pattern` for entries shaped as `entries`.
    pub fn new(
        map: &SectorMap,
        entries: &[HessEntry],
        h: Harmonic,
        pattern: &SectorPattern,
    ) -> ScatterMap {
        let mut items = Vec::new();
        for_each_coefficient(map, entries, h, 1.0, |i, a, b, c| {
            if c == 0.0 {
                return;
            }
            let (r, col) = (pattern.free_of[a], pattern.free_of[b]);
            if r == crate::energy::shell::NO_DOF || col == crate::energy::shell::NO_DOF || r < col {
                return;
            }
            if let Some(pos) = pattern.position(r, col) {
                items.push((i as u32, pos as u32, c));
            }
        });
        ScatterMap {
            entries: entries.len(),
            items,
        }
    }

    /// Whether the map was made for entries of this length.
    pub fn fits(&self, entries: &[HessEntry]) -> bool {
        self.entries == entries.len() && !self.items.is_empty()
    }

    /// Fills `values` (zeroed first) from `entries`.
    pub fn fill(&self, entries: &[HessEntry], values: &mut [f64]) {
        values.iter_mut().for_each(|v| *v = 0.0);
        for &(i, pos, c) in &self.items {
            values[pos as usize] += c * entries[i as usize].value;
        }
    }
}

/// Harmonic `h`'s matrix as a dense real-form matrix over the free components of
/// `pattern` (for small meshes and tests).
pub fn dense_matrix(
    map: &SectorMap,
    entries: &[HessEntry],
    h: Harmonic,
    rigid: Rigid,
    pattern: &SectorPattern,
) -> Mat<f64> {
    let n = pattern.pattern.n;
    let weight = match rigid {
        Rigid::Free => (map.sectors as f64).sqrt(),
        Rigid::Pinned => 1.0,
    };
    let mut m = Mat::<f64>::zeros(n, n);
    for_each_entry(map, entries, h, weight, |a, b, v| {
        let (r, c) = (pattern.free_of[a], pattern.free_of[b]);
        if r != crate::energy::shell::NO_DOF && c != crate::energy::shell::NO_DOF {
            m[(r, c)] += v;
        }
    });
    m
}

/// All eigenvalues of a dense symmetric matrix, ascending.
pub fn dense_eigenvalues(m: &Mat<f64>) -> Result<Vec<f64>, String> {
    let eig = m
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| format!("dense eigen-decomposition failed: {e:?}"))?;
    let s = eig.S();
    let mut v: Vec<f64> = (0..m.nrows()).map(|i| s[i]).collect();
    v.sort_by(f64::total_cmp);
    Ok(v)
}

/// A harmonic's sparse pinned system: pattern, factorization and value buffer, built once
/// per mesh and refilled per state.
pub struct BlochSystem {
    /// The harmonic.
    pub harmonic: Harmonic,
    /// The pattern over the free components.
    pub pattern: SectorPattern,
    solver: LdltSolver,
    values: Vec<f64>,
    scatter: ScatterMap,
}

impl BlochSystem {
    /// The pinned system of harmonic `h` on `shell` through `map`.
    pub fn new(shell: &Shell, map: &SectorMap, h: Harmonic) -> Result<BlochSystem, LinearError> {
        let pinned = pinned_components(map, h, Rigid::Pinned);
        let pattern = SectorPattern::new(shell, map, h.parts(), &pinned);
        let solver = LdltSolver::new(&pattern.pattern)?;
        let values = vec![0.0; pattern.pattern.nnz()];
        Ok(BlochSystem {
            harmonic: h,
            pattern,
            solver,
            values,
            scatter: ScatterMap::default(),
        })
    }

    fn fill(&mut self, map: &SectorMap, entries: &[HessEntry]) {
        if !self.scatter.fits(entries) {
            self.scatter = ScatterMap::new(map, entries, self.harmonic, &self.pattern);
        }
        self.scatter.fill(entries, &mut self.values);
    }

    /// The lowest eigenvalue of the pinned harmonic matrix at the sector Hessian `entries`
    /// (kPa·mm³ per unit DOF², each real-form eigenvalue counted once).
    pub fn lowest_eigenvalue(
        &mut self,
        map: &SectorMap,
        entries: &[HessEntry],
        settings: &EigenSettings,
    ) -> Result<f64, LinearError> {
        self.fill(map, entries);
        let pairs = lowest_eigenpairs(
            &self.pattern.pattern,
            &self.values,
            &mut self.solver,
            settings,
        )?;
        pairs
            .values
            .first()
            .copied()
            .ok_or(LinearError::NotFactorized)
    }

    /// Inertia of the pinned harmonic matrix at `entries` (the real form's: for
    /// `0 < k < n/2` the counts of harmonics `k` and `n − k` together, which is what they
    /// contribute to the full disc's pinned Hessian).
    pub fn inertia(
        &mut self,
        map: &SectorMap,
        entries: &[HessEntry],
    ) -> Result<Inertia, LinearError> {
        self.fill(map, entries);
        self.solver.factorize(&self.values, 0.0)
    }
}
