//! Sparse symmetric factorization on faer: the symbolic analysis is done once per
//! pattern, every Newton iteration refactorizes numerically (unpivoted supernodal LDLᵀ),
//! and the signs of D give the inertia (Sylvester's law of inertia).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LdltRef, LltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::{amd, SupernodalThreshold};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use super::sparse_pattern::{NodePattern, SparsePattern};

/// Inertia of a symmetric matrix: counts of negative, zero and positive pivots.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Inertia {
    /// Number of negative eigenvalues.
    pub negative: usize,
    /// Number of (numerically exactly) zero pivots.
    pub zero: usize,
    /// Number of positive eigenvalues.
    pub positive: usize,
}

/// Error from the sparse factorization.
#[derive(Clone, Debug, thiserror::Error)]
pub enum LinearError {
    /// The symbolic analysis failed (out of memory or invalid pattern).
    #[error("symbolic factorization failed: {0}")]
    Symbolic(String),
    /// An exact zero pivot was met.
    #[error("zero pivot in LDLᵀ at index {index}")]
    ZeroPivot {
        /// Pivot index.
        index: usize,
    },
    /// Solve requested before a successful factorization.
    #[error("no numeric factorization available")]
    NotFactorized,
}

/// A reusable LDLᵀ factorization for one sparsity pattern.
///
/// The matrix is handed to faer already in the fill-reducing order (symbolic analysis with
/// the identity ordering): each factorization gathers the caller's values into that order
/// through a map made once ([`PermutedPattern`]), where faer would permute the pattern and
/// values anew every time, and the solves permute their right-hand sides themselves.
pub struct LdltSolver {
    symbolic: SymbolicCholesky<usize>,
    permuted: PermutedPattern,
    /// The matrix (shifted if asked) in the permuted order.
    shifted: Vec<f64>,
    /// A right-hand side in the permuted order.
    work: Vec<f64>,
    l_values: Vec<f64>,
    mem: MemBuffer,
    factorized: Option<FactorKind>,
    /// The held factor rounded to single precision, for preconditioning (made on first use;
    /// its buffers are kept across factorizations).
    single: Option<SingleFactor>,
}

/// The lower triangle of `P A Pᵀ` for a fill-reducing permutation `P`: its CSC pattern
/// (rows sorted within each column) and where each of its entries comes from in the
/// caller's pattern.
struct PermutedPattern {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Entry `k` of the permuted pattern is entry `source[k]` of the caller's (32 bits:
    /// [`LdltSolver::with_ordering`] refuses larger patterns).
    source: Vec<u32>,
    /// Positions of the diagonal entries (permuted order).
    diag_pos: Vec<usize>,
    /// `forward[new] = old` (DOFs).
    forward: Vec<usize>,
}

impl PermutedPattern {
    /// `P A Pᵀ`'s lower triangle for `A`'s (`pattern`) and `P` given by `forward[new] = old`,
    /// `inverse[old] = new`, with its upper triangle's pattern (column pointers and row
    /// indices, unsorted within columns: what faer's symbolic analysis reads). Counting
    /// passes, no sort: entries are bucketed by their permuted row (which makes the upper
    /// triangle's columns), then rows are visited in order and dealt to their permuted
    /// columns, which therefore receive them sorted.
    fn new(
        pattern: &SparsePattern,
        forward: Vec<usize>,
        inverse: &[usize],
    ) -> (PermutedPattern, (Vec<usize>, Vec<usize>)) {
        let n = pattern.n;
        let nnz = pattern.nnz();
        // (new row, new column) of entry `k` in column `c`: the lower triangle stays lower.
        let permuted = |k: usize, c: usize| {
            let (a, b) = (inverse[pattern.row_idx[k]], inverse[c]);
            (a.max(b), a.min(b))
        };
        let mut row_ptr = vec![0usize; n + 1];
        let mut col_ptr = vec![0usize; n + 1];
        for c in 0..n {
            for k in pattern.col_ptr[c]..pattern.col_ptr[c + 1] {
                let (r, cc) = permuted(k, c);
                row_ptr[r + 1] += 1;
                col_ptr[cc + 1] += 1;
            }
        }
        for i in 0..n {
            row_ptr[i + 1] += row_ptr[i];
            col_ptr[i + 1] += col_ptr[i];
        }
        // By permuted row: the column (the upper triangle's row) and the source entry. The
        // permuted position is recomputed rather than kept from the counting pass, which
        // saves a large temporary (12 bytes per entry).
        let mut upper_idx = vec![0usize; nnz];
        let mut by_row_source = vec![0u32; nnz];
        let mut fill = row_ptr.clone();
        for c in 0..n {
            for k in pattern.col_ptr[c]..pattern.col_ptr[c + 1] {
                let (r, cc) = permuted(k, c);
                upper_idx[fill[r]] = cc;
                by_row_source[fill[r]] = k as u32;
                fill[r] += 1;
            }
        }
        let mut fill = col_ptr.clone();
        let mut row_idx = vec![0usize; nnz];
        let mut source = vec![0u32; nnz];
        let mut diag_pos = vec![0usize; n];
        for r in 0..n {
            for i in row_ptr[r]..row_ptr[r + 1] {
                let c = upper_idx[i];
                let at = fill[c];
                row_idx[at] = r;
                source[at] = by_row_source[i];
                if r == c {
                    diag_pos[r] = at;
                }
                fill[c] += 1;
            }
        }
        let lower = PermutedPattern {
            col_ptr,
            row_idx,
            source,
            diag_pos,
            forward,
        };
        (lower, (row_ptr, upper_idx))
    }

    /// The permuted matrix's symbolic structure.
    fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        let n = self.diag_pos.len();
        SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx)
    }

    /// `out = values` in the permuted order.
    fn gather(&self, values: &[f64], out: &mut [f64]) {
        for (o, &k) in out.iter_mut().zip(&self.source) {
            *o = values[k as usize];
        }
    }
}

/// A factor's values in `f32` with the scratch its solves need.
struct SingleFactor {
    values: Vec<f32>,
    rhs: Vec<f32>,
    mem: MemBuffer,
    /// Whether `values` holds the current factorization.
    current: bool,
}

/// Which factorization the value buffer currently holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FactorKind {
    Ldlt,
    Llt,
}

impl LdltSolver {
    /// Symbolic analysis (fill-reducing ordering of the node graph, supernodal) of
    /// `pattern`: nested dissection above 3000 nodes, AMD below ([`NodeOrdering::Auto`]).
    ///
    /// The numeric factorizations run sequentially whatever the thread pool: faer's parallel
    /// supernodal kernels split the dense updates by thread count, which changes the
    /// rounding (results would depend on `--threads`), and gain little at these sizes.
    pub fn new(pattern: &SparsePattern) -> Result<LdltSolver, LinearError> {
        Self::with_ordering(pattern, NodeOrdering::Auto)
    }

    /// [`Self::new`] with the fill-reducing ordering of the node graph chosen.
    pub fn with_ordering(
        pattern: &SparsePattern,
        ordering: NodeOrdering,
    ) -> Result<LdltSolver, LinearError> {
        let n = pattern.n;
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let t_order = std::time::Instant::now();
        let (forward, inverse) = node_ordering(&pattern.nodes, ordering)?;
        let order_s = t_order.elapsed().as_secs_f64();
        if pattern.nnz() > u32::MAX as usize {
            return Err(LinearError::Symbolic(format!(
                "{} stored entries: more than the 32-bit entry map holds",
                pattern.nnz()
            )));
        }
        let (permuted, (upper_ptr, upper_idx)) = PermutedPattern::new(pattern, forward, &inverse);
        // With the identity ordering faer's symbolic analysis reads the upper triangle
        // whatever the side named (the numeric factorization reads the lower one).
        let symbolic = factorize_symbolic_cholesky(
            SymbolicSparseColMatRef::new_unsorted_checked(n, n, &upper_ptr, None, &upper_idx),
            Side::Upper,
            SymmetricOrdering::Identity,
            params,
        )
        .map_err(|e| LinearError::Symbolic(format!("{e:?}")))?;
        let req = symbolic
            .factorize_numeric_ldlt_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()))
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        let mem =
            MemBuffer::try_new(req).map_err(|_| LinearError::Symbolic("out of memory".into()))?;
        let l_values = vec![0.0; symbolic.len_val()];
        if std::env::var_os("KIRI_DEBUG").is_some() {
            eprintln!(
                "LDLT: n = {n}, nnz(A) = {}, factor values = {}, node ordering {order_s:.3} s",
                pattern.nnz(),
                symbolic.len_val()
            );
        }
        Ok(LdltSolver {
            symbolic,
            permuted,
            shifted: vec![0.0; pattern.nnz()],
            work: vec![0.0; n],
            l_values,
            mem,
            factorized: None,
            single: None,
        })
    }

    /// Dimension.
    pub fn n(&self) -> usize {
        self.permuted.diag_pos.len()
    }

    /// Factorizes `A + shift·I` (lower-triangle values in pattern order) and returns the
    /// inertia of the shifted matrix.
    pub fn factorize(&mut self, values: &[f64], shift: f64) -> Result<Inertia, LinearError> {
        self.permuted.gather(values, &mut self.shifted);
        if shift != 0.0 {
            for &p in &self.permuted.diag_pos {
                self.shifted[p] += shift;
            }
        }
        self.factorize_shifted()
    }

    /// `shifted ← P (A + rel·diag(|A|)) Pᵀ` (`floor` the smallest diagonal magnitude used).
    fn gather_relative(&mut self, values: &[f64], rel: f64, floor: f64) {
        self.permuted.gather(values, &mut self.shifted);
        if rel != 0.0 {
            for &p in &self.permuted.diag_pos {
                self.shifted[p] += rel * self.shifted[p].abs().max(floor);
            }
        }
    }

    /// Factorizes `A + rel·diag(|A|)` (a unit-consistent shift, `floor` the smallest
    /// diagonal magnitude used) and returns the inertia of the shifted matrix.
    pub fn factorize_relative(
        &mut self,
        values: &[f64],
        rel: f64,
        floor: f64,
    ) -> Result<Inertia, LinearError> {
        self.gather_relative(values, rel, floor);
        self.factorize_shifted()
    }

    /// Cholesky `LLᵀ` of `A + rel·diag(|A|)` (cheaper than LDLᵀ). `Ok(true)` proves the
    /// shifted matrix positive definite (inertia: all positive); `Ok(false)`: it is not,
    /// and no factorization is held.
    pub fn try_llt_relative(
        &mut self,
        values: &[f64],
        rel: f64,
        floor: f64,
    ) -> Result<bool, LinearError> {
        self.drop_factors();
        self.gather_relative(values, rel, floor);
        let a = SparseColMatRef::new(self.permuted.symbolic(), &self.shifted);
        let stack = MemStack::new(&mut self.mem);
        let res = self.symbolic.factorize_numeric_llt(
            &mut self.l_values,
            a,
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            stack,
            Default::default(),
        );
        match res {
            Ok(_) => {
                self.factorized = Some(FactorKind::Llt);
                Ok(true)
            }
            // The only failure of the numeric factorization is a non-positive pivot.
            Err(_) => Ok(false),
        }
    }

    /// Forgets the held factorizations (both precisions) before a new one is made.
    fn drop_factors(&mut self) {
        self.factorized = None;
        if let Some(single) = self.single.as_mut() {
            single.current = false;
        }
    }

    fn factorize_shifted(&mut self) -> Result<Inertia, LinearError> {
        self.drop_factors();
        let a = SparseColMatRef::new(self.permuted.symbolic(), &self.shifted);
        let stack = MemStack::new(&mut self.mem);
        let res = self.symbolic.factorize_numeric_ldlt(
            &mut self.l_values,
            a,
            Side::Lower,
            LdltRegularization::default(),
            Par::Seq,
            stack,
            Default::default(),
        );
        match res {
            Ok(_) => {}
            Err(e) => {
                let index = match e {
                    faer::linalg::cholesky::ldlt::factor::LdltError::ZeroPivot { index } => index,
                };
                return Err(LinearError::ZeroPivot { index });
            }
        }
        self.factorized = Some(FactorKind::Ldlt);
        Ok(self.inertia())
    }

    fn inertia(&self) -> Inertia {
        let mut out = Inertia::default();
        if let SymbolicCholeskyRaw::Supernodal(sn) = self.symbolic.raw() {
            let sref = faer::sparse::linalg::cholesky::supernodal::SupernodalLdltRef::new(
                sn,
                &self.l_values,
            );
            for s in 0..sn.n_supernodes() {
                let node = sref.supernode(s);
                let val = node.val();
                let size = val.ncols();
                for i in 0..size {
                    let d = val[(i, i)];
                    if d < 0.0 {
                        out.negative += 1;
                    } else if d > 0.0 {
                        out.positive += 1;
                    } else {
                        out.zero += 1;
                    }
                }
            }
        }
        out
    }

    /// Multiply-adds of one numeric factorization (Σ over columns of the squared column
    /// length, diagonal included) and the widest supernode (columns), from the symbolic
    /// structure: a machine-independent measure of the factorization's cost.
    pub fn multiply_adds(&self) -> (f64, usize) {
        let mut flops = 0.0;
        let mut widest = 0;
        if let SymbolicCholeskyRaw::Supernodal(sn) = self.symbolic.raw() {
            for s in 0..sn.n_supernodes() {
                let cols = sn.supernode_end()[s] - sn.supernode_begin()[s];
                let rows = cols + sn.col_ptr_for_row_idx()[s + 1] - sn.col_ptr_for_row_idx()[s];
                widest = widest.max(cols);
                flops += (0..cols).map(|k| ((rows - k) as f64).powi(2)).sum::<f64>();
            }
        }
        (flops, widest)
    }

    /// Solves `(A + shift·I) x = rhs` in place with the last factorization.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), LinearError> {
        let kind = self.factorized.ok_or(LinearError::NotFactorized)?;
        let forward = &self.permuted.forward;
        for (w, &old) in self.work.iter_mut().zip(forward) {
            *w = rhs[old];
        }
        let n = rhs.len();
        let stack = MemStack::new(&mut self.mem);
        let mat = MatMut::from_column_major_slice_mut(&mut self.work, n, 1);
        match kind {
            FactorKind::Ldlt => LdltRef::new(&self.symbolic, &self.l_values)
                .solve_in_place_with_conj(Conj::No, mat, Par::Seq, stack),
            FactorKind::Llt => LltRef::new(&self.symbolic, &self.l_values)
                .solve_in_place_with_conj(Conj::No, mat, Par::Seq, stack),
        }
        for (&w, &old) in self.work.iter().zip(forward) {
            rhs[old] = w;
        }
        Ok(())
    }
}

impl LdltSolver {
    /// Applies the inverse of the held factorization rounded to single precision to `rhs`
    /// (in place): a preconditioner for conjugate gradients, whose iterations it makes
    /// cheaper (half the factor's bytes to stream). The rounding perturbs the preconditioner by
    /// ~1e-7 relative, far below how much the Hessian moves between the factorization and
    /// the iterations it preconditions; Newton directions that are used as they are still
    /// come from [`Self::solve_in_place`]. The `f32` copy is made on first use after each
    /// factorization.
    pub fn solve_single_in_place(&mut self, rhs: &mut [f64]) -> Result<(), LinearError> {
        let kind = self.factorized.ok_or(LinearError::NotFactorized)?;
        let n = rhs.len();
        debug_assert_eq!(n, self.n(), "right-hand side of the factorized dimension");
        if self.single.is_none() {
            let req = self.symbolic.solve_in_place_scratch::<f32>(1, Par::Seq);
            let mem = MemBuffer::try_new(req)
                .map_err(|_| LinearError::Symbolic("out of memory".into()))?;
            self.single = Some(SingleFactor {
                values: vec![0.0; self.l_values.len()],
                rhs: vec![0.0; n],
                mem,
                current: false,
            });
        }
        let single = self.single.as_mut().expect("made above");
        if !single.current {
            for (s, &v) in single.values.iter_mut().zip(&self.l_values) {
                *s = v as f32;
            }
            single.current = true;
        }
        let forward = &self.permuted.forward;
        for (w, &old) in single.rhs.iter_mut().zip(forward) {
            *w = rhs[old] as f32;
        }
        let mat = MatMut::from_column_major_slice_mut(&mut single.rhs, n, 1);
        let stack = MemStack::new(&mut single.mem);
        match kind {
            FactorKind::Ldlt => LdltRef::new(&self.symbolic, &single.values)
                .solve_in_place_with_conj(Conj::No, mat, Par::Seq, stack),
            FactorKind::Llt => LltRef::new(&self.symbolic, &single.values)
                .solve_in_place_with_conj(Conj::No, mat, Par::Seq, stack),
        }
        for (&w, &old) in single.rhs.iter().zip(forward) {
            rhs[old] = f64::from(w);
        }
        Ok(())
    }
}

/// Fill-reducing ordering of the free DOFs: approximate minimum degree on the node graph
/// (vertices and edges; about a sixth of the DOF graph's entries, so the ordering costs a
/// fraction of AMD on the DOFs, for the same fill), each node's DOFs kept together.
/// Returns the permutation and its inverse (`forward[new] = old`).
/// Node graphs above this size are ordered by nested dissection, smaller ones by AMD: on
/// small meshes nested dissection leaves more fill than AMD, on large ones less.
const DISSECTION_NODES: usize = 3000;

/// Sets of at most this many nodes end the dissection.
const DISSECTION_LEAF: usize = 16;

/// Which fill-reducing ordering of the node graph the symbolic analysis uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeOrdering {
    /// Nested dissection above 3000 nodes, AMD below (what [`LdltSolver::new`] uses).
    Auto,
    /// Approximate minimum degree (faer's AMD).
    Amd,
    /// Nested dissection with minimum-cut separators ([`super::dissection`]).
    Dissection,
}

/// Fill-reducing DOF permutation (forward, inverse) from an ordering of the node graph.
fn node_ordering(
    nodes: &NodePattern,
    ordering: NodeOrdering,
) -> Result<(Vec<usize>, Vec<usize>), LinearError> {
    let dissect = match ordering {
        NodeOrdering::Auto => nodes.n() > DISSECTION_NODES,
        NodeOrdering::Amd => false,
        NodeOrdering::Dissection => true,
    };
    if !dissect {
        return node_amd_ordering(nodes);
    }
    let perm = super::dissection::nested_dissection(nodes, DISSECTION_LEAF);
    Ok(expand_node_permutation(nodes, &perm))
}

/// The DOF permutation (forward, inverse) that numbers the nodes in the order `perm`
/// (`perm[new] = old`), each node's DOFs together.
fn expand_node_permutation(nodes: &NodePattern, perm: &[usize]) -> (Vec<usize>, Vec<usize>) {
    let n = nodes.dof_ptr[nodes.n()];
    let mut forward = Vec::with_capacity(n);
    for &k in perm {
        forward.extend(nodes.dof_ptr[k]..nodes.dof_ptr[k + 1]);
    }
    let mut inverse = vec![0usize; n];
    for (new, &old) in forward.iter().enumerate() {
        inverse[old] = new;
    }
    (forward, inverse)
}

fn node_amd_ordering(nodes: &NodePattern) -> Result<(Vec<usize>, Vec<usize>), LinearError> {
    let nn = nodes.n();
    let graph = SymbolicSparseColMatRef::new_checked(nn, nn, &nodes.col_ptr, None, &nodes.row_idx);
    let mut perm = vec![0usize; nn];
    let mut perm_inv = vec![0usize; nn];
    let mut mem = MemBuffer::try_new(amd::order_scratch::<usize>(nn, nodes.row_idx.len()))
        .map_err(|_| LinearError::Symbolic("out of memory".into()))?;
    amd::order(
        &mut perm,
        &mut perm_inv,
        graph,
        amd::Control::default(),
        MemStack::new(&mut mem),
    )
    .map_err(|e| LinearError::Symbolic(format!("{e:?}")))?;
    Ok(expand_node_permutation(nodes, &perm))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `max |a − b|` over two equal-length vectors.
    fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    /// A small symmetric matrix with known inertia: tridiagonal with diagonal d_i and
    /// off-diagonal 0.1 (eigenvalues close to d_i).
    #[test]
    fn inertia_counts_negative_eigenvalues() {
        let n = 400;
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        let mut vals = Vec::new();
        let mut diag_pos = Vec::new();
        for c in 0..n {
            diag_pos.push(row_idx.len());
            row_idx.push(c);
            vals.push(if c % 7 == 3 { -2.0 } else { 3.0 });
            if c + 1 < n {
                row_idx.push(c + 1);
                vals.push(0.1);
            }
            col_ptr.push(row_idx.len());
        }
        // One node per DOF: the ordering is AMD on the matrix itself.
        let nodes = NodePattern {
            dof_ptr: (0..=n).collect(),
            col_ptr: col_ptr.clone(),
            row_idx: row_idx.clone(),
            position: (0..n).map(|i| [i as f64, 0.0]).collect(),
            vertex: vec![true; n],
        };
        let pattern = SparsePattern {
            n,
            col_ptr,
            row_idx,
            diag_pos,
            scatter_offsets: vec![0],
            scatter: vec![],
            nodes,
        };
        let expected_neg = (0..n).filter(|c| c % 7 == 3).count();
        let mut solver = LdltSolver::new(&pattern).unwrap();
        let inertia = solver.factorize(&vals, 0.0).unwrap();
        assert_eq!(inertia.negative, expected_neg);
        assert_eq!(inertia.positive, n - expected_neg);
        // Shift past the negative eigenvalues: all positive.
        let inertia = solver.factorize(&vals, 2.5).unwrap();
        assert_eq!(inertia.negative, 0);
        // Solve accuracy: A x = b for b = A·1.
        solver.factorize(&vals, 0.0).unwrap();
        let mut b = vec![0.0; n];
        for c in 0..n {
            b[c] += vals[pattern.diag_pos[c]];
            if c + 1 < n {
                b[c] += 0.1;
                b[c + 1] += 0.1;
            }
        }
        let mut b2 = b.clone();
        solver.solve_in_place(&mut b).unwrap();
        assert!(b.iter().all(|v| (v - 1.0).abs() < 1e-12));
        // Cholesky refuses the indefinite matrix and accepts it shifted past its negative
        // eigenvalues; its solve agrees with LDLᵀ.
        assert!(!solver.try_llt_relative(&vals, 0.0, 1e-12).unwrap());
        let shifted: Vec<f64> = (0..vals.len())
            .map(|k| {
                if pattern.diag_pos.contains(&k) {
                    vals[k].abs()
                } else {
                    vals[k]
                }
            })
            .collect();
        assert!(solver.try_llt_relative(&shifted, 0.0, 1e-12).unwrap());
        let mut r = b2.clone();
        solver.solve_in_place(&mut r).unwrap();
        solver.factorize(&shifted, 0.0).unwrap();
        solver.solve_in_place(&mut b2).unwrap();
        assert!(r.iter().zip(&b2).all(|(x, y)| (x - y).abs() < 1e-12));
        // The single-precision solve of the same factorization: the matrix's condition
        // number is below 3.3/1.8 ≈ 2 (Gershgorin), so its solution is within a few f32
        // roundings (6e-8) of the exact one; it is not the f64 solve (so it is the f32 path),
        // and a new factorization replaces the f32 copy.
        let mut s = b.clone();
        for (c, v) in s.iter_mut().enumerate() {
            *v = if c % 3 == 0 { 1.0 } else { -0.5 };
        }
        let mut exact = s.clone();
        solver.solve_in_place(&mut exact).unwrap();
        let mut single = s.clone();
        solver.solve_single_in_place(&mut single).unwrap();
        let err = max_abs_diff(&exact, &single);
        assert!(err > 0.0 && err < 1e-6, "f32 solve error {err:e}");
        solver.factorize(&vals, 0.0).unwrap();
        let mut again = s.clone();
        solver.solve_single_in_place(&mut again).unwrap();
        let mut exact = s;
        solver.solve_in_place(&mut exact).unwrap();
        let err = exact
            .iter()
            .zip(&again)
            .map(|(x, y)| (x - y).abs() / x.abs().max(1.0))
            .fold(0.0, f64::max);
        assert!(
            err < 1e-6,
            "f32 solve of the new factorization: error {err:e}"
        );
    }

    /// The node ordering is a permutation of the free DOFs that keeps each node's DOFs
    /// consecutive and in order, on both shell patterns (the Hessian's and the one-ring
    /// Newton matrix's) with rigid pins.
    #[test]
    fn node_ordering_is_a_blockwise_permutation() {
        let (scene, shell) = crate::solve::sparse_pattern::tests::small_cut_scene();
        let mut newton =
            crate::solve::newton::NewtonSolver::new(&shell, &scene.pins, Default::default())
                .unwrap();
        check_node_ordering(newton.newton_pattern());
        check_node_ordering(newton.hessian_pattern(&shell).unwrap());
    }

    fn check_node_ordering(pattern: &SparsePattern) {
        let nodes = &pattern.nodes;
        let (forward, inverse) = node_amd_ordering(nodes).unwrap();
        let n = pattern.n;
        let mut seen = vec![false; n];
        for (new, &old) in forward.iter().enumerate() {
            assert!(!seen[old]);
            seen[old] = true;
            assert_eq!(inverse[old], new);
        }
        assert_eq!(forward.len(), n);
        for k in 0..nodes.n() {
            let first = inverse[nodes.dof_ptr[k]];
            for (i, d) in (nodes.dof_ptr[k]..nodes.dof_ptr[k + 1]).enumerate() {
                assert_eq!(inverse[d], first + i);
            }
        }
    }

    /// `P A Pᵀ`'s lower triangle as the solver hands it to faer, on the small cut disc's
    /// Newton pattern under its dissection order: every entry of `A`'s lower triangle
    /// appears exactly once, at the permuted (row, column) turned lower; the rows of each
    /// column are strictly increasing with the diagonal first (at `diag_pos`); the upper
    /// triangle given to the symbolic analysis holds the same entries transposed. And the
    /// factorization through this pattern solves `A x = b` (residual near round-off).
    #[test]
    fn permuted_pattern_is_the_permuted_lower_triangle() {
        let (scene, shell) = crate::solve::sparse_pattern::tests::small_cut_scene();
        let pattern = crate::solve::sparse_pattern::tests::one_ring_pattern(&scene, &shell);
        let n = pattern.n;
        let (forward, inverse) = node_ordering(&pattern.nodes, NodeOrdering::Dissection).unwrap();
        let (permuted, (upper_ptr, upper_idx)) = PermutedPattern::new(&pattern, forward, &inverse);
        let mut used = vec![false; pattern.nnz()];
        let mut upper: Vec<(usize, usize)> = Vec::new();
        for c in 0..n {
            let rows = &permuted.row_idx[permuted.col_ptr[c]..permuted.col_ptr[c + 1]];
            assert_eq!(rows[0], c, "diagonal first in column {c}");
            assert_eq!(permuted.diag_pos[c], permuted.col_ptr[c]);
            assert!(rows.windows(2).all(|w| w[0] < w[1]), "column {c} sorted");
            for at in permuted.col_ptr[c]..permuted.col_ptr[c + 1] {
                let r = permuted.row_idx[at];
                let k = permuted.source[at] as usize;
                assert!(!used[k], "entry {k} used twice");
                used[k] = true;
                // The source entry's own (row, column) in A.
                let oc = pattern.col_ptr.partition_point(|&p| p <= k) - 1;
                let or = pattern.row_idx[k];
                let (a, b) = (inverse[or], inverse[oc]);
                assert_eq!((a.max(b), a.min(b)), (r, c));
                upper.push((c, r));
            }
        }
        assert!(used.iter().all(|&u| u), "every entry of A placed");
        let mut from_upper: Vec<(usize, usize)> = (0..n)
            .flat_map(|c| {
                upper_idx[upper_ptr[c]..upper_ptr[c + 1]]
                    .iter()
                    .map(move |&r| (r, c))
            })
            .collect();
        upper.sort_unstable();
        from_upper.sort_unstable();
        assert_eq!(upper, from_upper, "upper triangle = lower transposed");
        // A x = b through the solver: an SPD matrix on this pattern (diagonally dominant).
        let mut values = vec![0.0; pattern.nnz()];
        for c in 0..n {
            for k in pattern.col_ptr[c]..pattern.col_ptr[c + 1] {
                values[k] = if pattern.row_idx[k] == c {
                    60.0
                } else {
                    -0.3 - 0.01 * (k % 7) as f64
                };
            }
        }
        let mut solver = LdltSolver::with_ordering(&pattern, NodeOrdering::Dissection).unwrap();
        assert!(solver.try_llt_relative(&values, 0.0, 0.0).unwrap());
        let x: Vec<f64> = (0..n).map(|i| (i % 5) as f64 - 2.0).collect();
        let mut b = vec![0.0; n];
        crate::solve::eigen::sym_matvec(&pattern, &values, &x, &mut b);
        solver.solve_in_place(&mut b).unwrap();
        let err = max_abs_diff(&b, &x);
        assert!(err < 1e-12, "solve error {err:e}");
    }

    /// Time of one numeric factorization (fastest of 5, LDLᵀ and LLᵀ) of the uniform
    /// disc's Newton matrix (the one-ring chart's `M`) at ~8k faces (edge 0.62 mm) on a bowl
    /// near its equilibrium, one thread, with its multiply-add count, and the size and one
    /// factorization of the Hessian in the state's own chart for comparison: `cargo test
    /// --release -p kiri-shell --lib bench_factorization -- --ignored --nocapture`.
    #[test]
    #[ignore = "micro-benchmark; run in release with --ignored --nocapture"]
    fn bench_factorization() {
        use std::time::Instant;
        let (scene, shell) =
            crate::solve::sparse_pattern::tests::design_scene("uniform-disc", 0.62, 0.025);
        let mut newton =
            crate::solve::newton::NewtonSolver::new(&shell, &scene.pins, Default::default())
                .unwrap();
        let mut x = shell.flat_state();
        for v in 0..shell.n_vertices() {
            let (px, py) = (x[3 * v], x[3 * v + 1]);
            x[3 * v + 2] = 0.008 * (px * px + py * py);
        }
        // The matrix the Newton steps factorize (the one-ring chart's); the Hessian in the
        // state's own chart for comparison.
        let values = newton.newton_values(&shell, &x).unwrap().to_vec();
        {
            let hessian = newton.hessian_values(&shell, &x).unwrap().to_vec();
            let hp = newton.hessian_pattern(&shell).unwrap().clone();
            for ordering in [NodeOrdering::Dissection, NodeOrdering::Amd] {
                let t = Instant::now();
                let s = LdltSolver::with_ordering(&hp, ordering).unwrap();
                println!(
                    "Hessian pattern, {ordering:?}: analysis {:.1} ms, {:.3} G multiply-adds",
                    t.elapsed().as_secs_f64() * 1e3,
                    s.multiply_adds().0 * 1e-9
                );
            }
            let mut solver = LdltSolver::new(&hp).unwrap();
            let llt = (0..5)
                .map(|_| {
                    let t = Instant::now();
                    solver.try_llt_relative(&hessian, 0.0, 0.0).unwrap();
                    t.elapsed().as_secs_f64()
                })
                .fold(f64::INFINITY, f64::min);
            let (flops, _) = solver.multiply_adds();
            println!(
                "Hessian in the state's chart (21-DOF stencils): {} stored entries, {} factor \
                 values, {:.3} G multiply-adds, LLT {:.1} ms (fastest of 5)",
                hessian.len(),
                solver.symbolic.len_val(),
                flops * 1e-9,
                llt * 1e3
            );
        }
        let assembly = (0..10)
            .map(|_| {
                let t = Instant::now();
                newton.newton_values(&shell, &x).unwrap();
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "assembly (energy, gradient, Newton matrix into the pattern): {:.1} ms, {:.2} µs/face",
            assembly * 1e3,
            assembly * 1e6 / shell.faces.len() as f64
        );
        if std::env::var_os("KIRI_BENCH_ASSEMBLY_ONLY").is_some() {
            return;
        }
        let t = Instant::now();
        let mut solver = LdltSolver::new(newton.newton_pattern()).unwrap();
        let analysis = t.elapsed().as_secs_f64();
        let time = |f: &mut dyn FnMut()| {
            (0..5)
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64()
                })
                .fold(f64::INFINITY, f64::min)
        };
        let ldlt = time(&mut || {
            solver.factorize(&values, 0.0).unwrap();
        });
        let inertia = solver.factorize(&values, 0.0).unwrap();
        let llt = time(&mut || {
            solver.try_llt_relative(&values, 0.0, 0.0).unwrap();
        });
        // Single precision, same symbolic structure.
        let mut permuted = vec![0.0; values.len()];
        solver.permuted.gather(&values, &mut permuted);
        let values32: Vec<f32> = permuted.iter().map(|&v| v as f32).collect();
        let mut l32 = vec![0f32; solver.symbolic.len_val()];
        let req = solver
            .symbolic
            .factorize_numeric_llt_scratch::<f32>(Par::Seq, Default::default());
        let mut mem32 = MemBuffer::new(req);
        let n = solver.n();
        let sym = solver.permuted.symbolic();
        let llt32 = time(&mut || {
            solver
                .symbolic
                .factorize_numeric_llt(
                    &mut l32,
                    SparseColMatRef::new(sym, &values32),
                    Side::Lower,
                    LltRegularization::default(),
                    Par::Seq,
                    MemStack::new(&mut mem32),
                    Default::default(),
                )
                .unwrap();
        });
        println!("LLT in f32: {:.1} ms", llt32 * 1e3);
        // One triangular solve pair (what a PCG iteration applies) in f64 and f32, and the
        // sparse Hessian product of a PCG iteration.
        solver.factorize(&values, 0.0).unwrap();
        let rhs: Vec<f64> = (0..n).map(|i| ((i % 7) as f64 - 3.0) * 0.1).collect();
        let mut work = rhs.clone();
        let solve64 = time(&mut || {
            work.copy_from_slice(&rhs);
            solver.solve_in_place(&mut work).unwrap();
        });
        // The path PCG uses: the held factor rounded to f32 (rounded on the first call, so
        // the fastest of 5 is the solve alone).
        let solve32 = time(&mut || {
            work.copy_from_slice(&rhs);
            solver.solve_single_in_place(&mut work).unwrap();
        });
        let mut out = vec![0.0; n];
        let matvec = time(&mut || {
            crate::solve::eigen::sym_matvec(newton.newton_pattern(), &values, &rhs, &mut out);
        });
        println!(
            "solve f64 {:.2} ms, solve f32 {:.2} ms, Hessian product {:.2} ms",
            solve64 * 1e3,
            solve32 * 1e3,
            matvec * 1e3
        );
        // The same matrix under each ordering of the node graph: ordering time (fastest of
        // 5), multiply-adds, factor values, LLᵀ time (fastest of 5).
        for ordering in [NodeOrdering::Dissection, NodeOrdering::Amd] {
            let pattern = newton.newton_pattern();
            let order = time(&mut || {
                node_ordering(&pattern.nodes, ordering).unwrap();
            });
            let mut other = LdltSolver::with_ordering(pattern, ordering).unwrap();
            let llt = time(&mut || {
                other.try_llt_relative(&values, 0.0, 0.0).unwrap();
            });
            println!(
                "{ordering:?}: ordering {:.1} ms, {:.3} G multiply-adds, {} factor values, \
                 LLT {:.1} ms",
                order * 1e3,
                other.multiply_adds().0 * 1e-9,
                other.symbolic.len_val(),
                llt * 1e3
            );
        }
        let (flops, widest) = solver.multiply_adds();
        println!(
            "n = {}, factor values = {}, {:.3} G multiply-adds, widest supernode {widest}, \
             analysis {:.1} ms: LDLT {:.1} ms, LLT {:.1} ms ({:.1} G multiply-adds/s), \
             inertia {inertia:?}",
            solver.n(),
            solver.symbolic.len_val(),
            flops * 1e-9,
            analysis * 1e3,
            ldlt * 1e3,
            llt * 1e3,
            flops * 1e-9 / llt
        );
    }
}
