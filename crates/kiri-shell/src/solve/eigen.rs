//! Lowest eigenpairs of the (rigid-mode-free) Hessian by shift-invert block subspace
//! iteration with Rayleigh–Ritz, built on the sparse Cholesky factorization of
//! `H − σI` with `σ` below the spectrum: each iteration costs one block of triangular
//! solves, never a dense eigendecomposition of the full matrix. The block is larger than
//! the number of wanted pairs so degenerate pairs (cos kθ / sin kθ modes of a disc) are
//! both kept.

use nalgebra::{DMatrix, SymmetricEigen};

use super::linear::{LdltSolver, LinearError};
use super::sparse_pattern::SparsePattern;

/// Settings of the eigen-solver.
#[derive(Clone, Debug)]
pub struct EigenSettings {
    /// Number of wanted (lowest) eigenpairs.
    pub nev: usize,
    /// Extra block vectors beyond `nev` (guards degenerate and clustered pairs).
    pub guard: usize,
    /// Relative residual tolerance `‖Hv − μv‖ ≤ tol · ‖H‖_est`.
    pub tol: f64,
    /// Iteration cap.
    pub max_iterations: usize,
}

impl Default for EigenSettings {
    fn default() -> Self {
        EigenSettings {
            nev: 4,
            guard: 4,
            tol: 1e-10,
            max_iterations: 300,
        }
    }
}

/// The lowest eigenpairs found.
#[derive(Clone, Debug)]
pub struct EigenPairs {
    /// Eigenvalues, ascending (units of the Hessian).
    pub values: Vec<f64>,
    /// Unit eigenvectors on the free DOFs, one per value.
    pub vectors: Vec<Vec<f64>>,
    /// Relative residuals `‖Hv − μv‖ / ‖H‖_est`.
    pub residuals: Vec<f64>,
    /// Subspace iterations used.
    pub iterations: usize,
    /// The shift σ of the factorization.
    pub shift: f64,
}

/// `y = A x` for a symmetric matrix stored as its lower triangle in `pattern` order.
pub fn sym_matvec(pattern: &SparsePattern, values: &[f64], x: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
    for c in 0..pattern.n {
        for k in pattern.col_ptr[c]..pattern.col_ptr[c + 1] {
            let r = pattern.row_idx[k];
            let a = values[k];
            y[r] += a * x[c];
            if r != c {
                y[c] += a * x[r];
            }
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Modified Gram–Schmidt, twice; drops (re-seeds) vectors that become dependent.
fn orthonormalize(block: &mut [Vec<f64>], seed: &mut u64) {
    for i in 0..block.len() {
        for _pass in 0..2 {
            for j in 0..i {
                let (left, right) = block.split_at_mut(i);
                let d = dot(&left[j], &right[0]);
                for (v, q) in right[0].iter_mut().zip(&left[j]) {
                    *v -= d * q;
                }
            }
        }
        let n = dot(&block[i], &block[i]).sqrt();
        if n > 1e-300 {
            block[i].iter_mut().for_each(|v| *v /= n);
        } else {
            for v in block[i].iter_mut() {
                *v = next_uniform(seed);
            }
            // Re-run for this vector.
            let (left, right) = block.split_at_mut(i);
            for q in left.iter() {
                let d = dot(q, &right[0]);
                for (v, qq) in right[0].iter_mut().zip(q) {
                    *v -= d * qq;
                }
            }
            let n = dot(&right[0], &right[0]).sqrt();
            right[0].iter_mut().for_each(|v| *v /= n);
        }
    }
}

fn next_uniform(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// Lowest `settings.nev` eigenpairs of the symmetric matrix `values` (lower triangle in
/// `pattern` order). `solver` must have been built for `pattern`; it is refactorized here.
pub fn lowest_eigenpairs(
    pattern: &SparsePattern,
    values: &[f64],
    solver: &mut LdltSolver,
    settings: &EigenSettings,
) -> Result<EigenPairs, LinearError> {
    let n = pattern.n;
    let p = (settings.nev + settings.guard).min(n);
    // ‖H‖ estimate (max absolute row sum bound via the diagonal scale).
    let mut row_abs = vec![0.0; n];
    for c in 0..n {
        for k in pattern.col_ptr[c]..pattern.col_ptr[c + 1] {
            let r = pattern.row_idx[k];
            row_abs[r] += values[k].abs();
            if r != c {
                row_abs[c] += values[k].abs();
            }
        }
    }
    let norm = row_abs.iter().cloned().fold(0.0, f64::max).max(1e-300);
    // Shift below the spectrum: the first σ = −δ·‖H‖ (δ = 0, 1e-8, 1e-6, …) at which the
    // Cholesky factorization of H − σI succeeds.
    let mut shift = 0.0;
    let mut delta = 1e-8;
    loop {
        let shifted_ok = {
            let mut v = values.to_vec();
            for c in 0..n {
                v[pattern.diag_pos[c]] -= shift;
            }
            solver.try_llt_relative(&v, 0.0, 0.0)?
        };
        if shifted_ok {
            break;
        }
        shift = -delta * norm;
        delta *= 10.0;
        if delta > 10.0 {
            return Err(LinearError::Symbolic(
                "no positive-definite shift found".into(),
            ));
        }
    }
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut block: Vec<Vec<f64>> = (0..p)
        .map(|_| (0..n).map(|_| next_uniform(&mut seed)).collect())
        .collect();
    orthonormalize(&mut block, &mut seed);
    let mut hv = vec![vec![0.0; n]; p];
    let mut result = EigenPairs {
        values: vec![],
        vectors: vec![],
        residuals: vec![],
        iterations: 0,
        shift,
    };
    for it in 1..=settings.max_iterations {
        for v in block.iter_mut() {
            solver.solve_in_place(v)?;
        }
        orthonormalize(&mut block, &mut seed);
        for (v, h) in block.iter().zip(hv.iter_mut()) {
            sym_matvec(pattern, values, v, h);
        }
        let t = DMatrix::from_fn(p, p, |i, j| {
            0.5 * (dot(&block[i], &hv[j]) + dot(&block[j], &hv[i]))
        });
        let eig = SymmetricEigen::new(t);
        let mut order: Vec<usize> = (0..p).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        // Ritz vectors and their H-images.
        let mut new_block = vec![vec![0.0; n]; p];
        let mut new_hv = vec![vec![0.0; n]; p];
        for (out, &col) in order.iter().enumerate() {
            for i in 0..p {
                let y = eig.eigenvectors[(i, col)];
                if y == 0.0 {
                    continue;
                }
                for k in 0..n {
                    new_block[out][k] += y * block[i][k];
                    new_hv[out][k] += y * hv[i][k];
                }
            }
        }
        block = new_block;
        hv = new_hv;
        let values_ritz: Vec<f64> = order.iter().map(|&c| eig.eigenvalues[c]).collect();
        let residuals: Vec<f64> = (0..p)
            .map(|i| {
                let r: f64 = block[i]
                    .iter()
                    .zip(&hv[i])
                    .map(|(v, h)| (h - values_ritz[i] * v).powi(2))
                    .sum();
                r.sqrt() / norm
            })
            .collect();
        let nev = settings.nev.min(p);
        result = EigenPairs {
            values: values_ritz[..nev].to_vec(),
            vectors: block[..nev].to_vec(),
            residuals: residuals[..nev].to_vec(),
            iterations: it,
            shift,
        };
        if residuals[..nev].iter().all(|&r| r <= settings.tol) {
            break;
        }
    }
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::Design;
    use crate::scene::Scene;
    use crate::solve::newton::{NewtonSettings, NewtonSolver};

    fn dense_lowest(pattern: &SparsePattern, values: &[f64]) -> Vec<f64> {
        let n = pattern.n;
        let mut m = DMatrix::zeros(n, n);
        for c in 0..n {
            for k in pattern.col_ptr[c]..pattern.col_ptr[c + 1] {
                let r = pattern.row_idx[k];
                m[(r, c)] = values[k];
                m[(c, r)] = values[k];
            }
        }
        let mut ev: Vec<f64> = SymmetricEigen::new(m).eigenvalues.iter().cloned().collect();
        ev.sort_by(f64::total_cmp);
        ev
    }

    /// At an equilibrium (positive definite) and at a perturbed, indefinite state: the lowest
    /// six eigenvalues match a dense eigendecomposition to 1e-8 relative, including the
    /// degenerate k-fold pairs of the disc.
    #[test]
    fn lowest_eigenvalues_match_dense_reference() {
        let d: Design = serde_json::from_str(
            r#"{"kind":"uniform","domain":{"disc":{"radius_mm":8}},
                "layer":{"thickness_mm":0.3,"youngs_kpa":300,"poisson":0.4},"kappa0_per_mm":0.02,
                "mesh":{"edge_mm":1.6}}"#,
        )
        .unwrap();
        let scene = Scene::new(&d).unwrap();
        let shell = scene.shell_at(0.02).unwrap();
        let mut newton = NewtonSolver::new(&shell, &scene.pins, NewtonSettings::default()).unwrap();
        let mut x = shell.flat_state();
        newton.solve(&shell, &mut x, None).unwrap();
        // An indefinite state: the equilibrium compressed in-plane by 2% (compression far
        // beyond the plate's buckling strain ~ (h/R)² gives negative eigenvalues).
        let mut y = x.clone();
        for v in 0..shell.n_vertices() {
            y[3 * v] *= 0.98;
            y[3 * v + 1] *= 0.98;
        }
        let settings = EigenSettings {
            nev: 6,
            guard: 6,
            tol: 1e-11,
            max_iterations: 2000,
        };
        for (indefinite, state) in [(false, &x), (true, &y)] {
            let pairs = newton.lowest_eigenpairs(&shell, state, &settings).unwrap();
            let values = newton.hessian_values(&shell, state).unwrap().to_vec();
            let dense = dense_lowest(newton.hessian_pattern(&shell).unwrap(), &values);
            let scale = dense.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert_eq!(
                dense[0] < 0.0,
                indefinite,
                "test state has the intended inertia"
            );
            for (i, (a, b)) in pairs.values.iter().zip(&dense).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-8 * b.abs().max(1e-6 * scale),
                    "eigenvalue {i}: {a:.12e} vs dense {b:.12e} ({} iterations)",
                    pairs.iterations
                );
            }
        }
    }
}

#[cfg(test)]
mod cost {
    use super::*;
    use crate::design::Design;
    use crate::scene::Scene;
    use crate::solve::newton::{NewtonSettings, NewtonSolver};

    /// Cost of the eigen-solve in factorizations (run with --ignored --nocapture, release).
    #[test]
    #[ignore]
    fn eigen_cost_in_factorizations() {
        let d: Design = serde_json::from_str(
            r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
                "layer":{"thickness_mm":0.4,"youngs_kpa":300,"poisson":0.5},"kappa0_per_mm":0.004,
                "mesh":{"edge_mm":0.62}}"#,
        )
        .unwrap();
        let scene = Scene::new(&d).unwrap();
        let shell = scene.shell_at(0.004).unwrap();
        let mut newton = NewtonSolver::new(&shell, &scene.pins, NewtonSettings::default()).unwrap();
        let mut x = shell.flat_state();
        newton.solve(&shell, &mut x, None).unwrap();
        let t = std::time::Instant::now();
        newton.inertia_at(&shell, &x).unwrap();
        let fact = t.elapsed().as_secs_f64();
        for (nev, guard) in [(1, 5), (2, 6), (4, 4)] {
            let t = std::time::Instant::now();
            let p = newton
                .lowest_eigenpairs(
                    &shell,
                    &x,
                    &EigenSettings {
                        nev,
                        guard,
                        tol: 1e-9,
                        max_iterations: 500,
                    },
                )
                .unwrap();
            let e = t.elapsed().as_secs_f64();
            eprintln!(
                "nev {nev} guard {guard}: {} iterations, {:.3} s = {:.1} factorizations (one: {fact:.3} s), values {:?}",
                p.iterations,
                e,
                e / fact,
                p.values
            );
        }
    }
}
