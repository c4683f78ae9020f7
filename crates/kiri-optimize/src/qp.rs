//! The trust-region QP of one SQP step, solved by clarabel:
//!
//! `min ½ sᵀB s + gᵀs + ρ Σⱼ tⱼ` subject to `cⱼ + aⱼᵀs + tⱼ ≥ 0`, `tⱼ ≥ 0`,
//! `lᵢ ≤ sᵢ ≤ uᵢ` (the box is the trust region intersected with the variable bounds).
//!
//! The elastic slacks `t` keep the QP feasible when the linearized constraints cannot all be
//! met inside the region (ℓ1 penalty ρ); a feasible linearization gives `t = 0` for ρ above
//! the multipliers.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// One linear inequality `value + gradᵀs ≥ 0` of the step s.
#[derive(Clone, Debug)]
pub struct Row {
    /// Value at s = 0.
    pub value: f64,
    /// Gradient with respect to s.
    pub grad: Vec<f64>,
}

/// A QP in the step s (n variables).
#[derive(Clone, Debug)]
pub struct StepQp {
    /// Model Hessian B (dense, symmetric, n × n, row-major), positive semi-definite.
    pub hessian: Vec<Vec<f64>>,
    /// Model gradient g.
    pub gradient: Vec<f64>,
    /// Inequalities.
    pub rows: Vec<Row>,
    /// Lower bounds of s.
    pub lower: Vec<f64>,
    /// Upper bounds of s.
    pub upper: Vec<f64>,
    /// ℓ1 penalty on the slacks.
    pub penalty: f64,
}

/// Solution of a step QP.
#[derive(Clone, Debug)]
pub struct StepSolution {
    /// The step.
    pub step: Vec<f64>,
    /// Slack of each inequality (0 where the linearization is met).
    pub slacks: Vec<f64>,
    /// Model decrease `−(½ sᵀBs + gᵀs)` (≥ 0).
    pub predicted_decrease: f64,
    /// Interior-point iterations.
    pub iterations: u32,
}

/// Why a step QP failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum QpError {
    /// Bad dimensions or non-finite data.
    #[error("step QP data invalid: {0}")]
    Invalid(String),
    /// clarabel did not solve it.
    #[error("step QP not solved: {0:?}")]
    NotSolved(SolverStatus),
}

impl StepQp {
    /// The model value `½ sᵀBs + gᵀs`.
    pub fn model(&self, s: &[f64]) -> f64 {
        let n = self.gradient.len();
        let mut m = 0.0;
        for i in 0..n {
            m += self.gradient[i] * s[i];
            for j in 0..n {
                m += 0.5 * s[i] * self.hessian[i][j] * s[j];
            }
        }
        m
    }

    /// Solves the QP.
    pub fn solve(&self) -> Result<StepSolution, QpError> {
        let n = self.gradient.len();
        let m = self.rows.len();
        let finite = self.gradient.iter().all(|v| v.is_finite())
            && self.hessian.iter().flatten().all(|v| v.is_finite())
            && self
                .rows
                .iter()
                .all(|r| r.value.is_finite() && r.grad.iter().all(|v| v.is_finite()));
        if !finite
            || self.hessian.len() != n
            || self.lower.len() != n
            || self.upper.len() != n
            || self.rows.iter().any(|r| r.grad.len() != n)
        {
            return Err(QpError::Invalid(
                "non-finite or mis-sized model, bounds or constraints".into(),
            ));
        }
        if (0..n).any(|i| !(self.lower[i] <= self.upper[i])) {
            return Err(QpError::Invalid("empty box".into()));
        }
        // Variables z = (s, t); P upper triangle.
        let nz = n + m;
        let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..n {
            for j in i..n {
                let v = 0.5 * (self.hessian[i][j] + self.hessian[j][i]);
                if v != 0.0 {
                    pi.push(i);
                    pj.push(j);
                    pv.push(v);
                }
            }
        }
        let p = CscMatrix::new_from_triplets(nz, nz, pi, pj, pv);
        let mut q = self.gradient.clone();
        q.extend(std::iter::repeat_n(self.penalty, m));
        // A z ≤ b rows: −aⱼᵀs − tⱼ ≤ cⱼ; −tⱼ ≤ 0; sᵢ ≤ uᵢ; −sᵢ ≤ −lᵢ.
        let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
        let mut b = Vec::new();
        let mut row = 0;
        for (j, r) in self.rows.iter().enumerate() {
            for (i, g) in r.grad.iter().enumerate() {
                if *g != 0.0 {
                    ai.push(row);
                    aj.push(i);
                    av.push(-g);
                }
            }
            ai.push(row);
            aj.push(n + j);
            av.push(-1.0);
            b.push(r.value);
            row += 1;
        }
        for j in 0..m {
            ai.push(row);
            aj.push(n + j);
            av.push(-1.0);
            b.push(0.0);
            row += 1;
        }
        for i in 0..n {
            ai.push(row);
            aj.push(i);
            av.push(1.0);
            b.push(self.upper[i]);
            row += 1;
            ai.push(row);
            aj.push(i);
            av.push(-1.0);
            b.push(-self.lower[i]);
            row += 1;
        }
        let a = CscMatrix::new_from_triplets(row, nz, ai, aj, av);
        let cones = [SupportedConeT::NonnegativeConeT(row)];
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(1e-12)
            .tol_gap_rel(1e-10)
            .tol_feas(1e-10)
            .build()
            .map_err(|e| QpError::Invalid(format!("{e:?}")))?;
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
            .map_err(|e| QpError::Invalid(format!("{e:?}")))?;
        solver.solve();
        let sol = &solver.solution;
        if !matches!(
            sol.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return Err(QpError::NotSolved(sol.status));
        }
        let step: Vec<f64> = (0..n)
            .map(|i| sol.x[i].clamp(self.lower[i], self.upper[i]))
            .collect();
        let slacks = (0..m).map(|j| sol.x[n + j].max(0.0)).collect();
        Ok(StepSolution {
            predicted_decrease: -self.model(&step),
            step,
            slacks,
            iterations: sol.iterations,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `min ½(s₁² + s₂²) − s₁ − s₂` with `s₁ + s₂ ≤ 1` (as `1 − s₁ − s₂ ≥ 0`), box ±2:
    /// by symmetry and the KKT conditions `s = (½, ½)`, multiplier ½, decrease ¾.
    #[test]
    fn hand_solved_constrained_qp() {
        let qp = StepQp {
            hessian: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
            gradient: vec![-1.0, -1.0],
            rows: vec![Row {
                value: 1.0,
                grad: vec![-1.0, -1.0],
            }],
            lower: vec![-2.0; 2],
            upper: vec![2.0; 2],
            penalty: 100.0,
        };
        let s = qp.solve().unwrap();
        assert!(
            (s.step[0] - 0.5).abs() < 1e-7 && (s.step[1] - 0.5).abs() < 1e-7,
            "{s:?}"
        );
        assert!(s.slacks[0] < 1e-7);
        assert!((s.predicted_decrease - 0.75).abs() < 1e-7);
    }

    /// The trust-region box binds: `min −s₁ + ½·0·s²` with `|s| ≤ 0.3` gives `s₁ = 0.3`.
    #[test]
    fn box_binds_for_a_linear_model() {
        let qp = StepQp {
            hessian: vec![vec![0.0, 0.0], vec![0.0, 0.0]],
            gradient: vec![-1.0, 0.0],
            rows: vec![],
            lower: vec![-0.3; 2],
            upper: vec![0.3; 2],
            penalty: 10.0,
        };
        let s = qp.solve().unwrap();
        assert!(
            (s.step[0] - 0.3).abs() < 1e-7 && s.step[1].abs() < 1e-7,
            "{s:?}"
        );
    }

    /// A linearization no step in the box can meet (`s₁ ≥ 5` with `|s₁| ≤ 1`): the slack
    /// takes the rest, `s₁ = 1`, `t = 4`, with the penalty above the objective's pull.
    #[test]
    fn infeasible_linearization_uses_the_elastic_slack() {
        let qp = StepQp {
            hessian: vec![vec![1.0]],
            gradient: vec![0.0],
            rows: vec![Row {
                value: -5.0,
                grad: vec![1.0],
            }],
            lower: vec![-1.0],
            upper: vec![1.0],
            penalty: 10.0,
        };
        let s = qp.solve().unwrap();
        assert!((s.step[0] - 1.0).abs() < 1e-6, "{s:?}");
        assert!((s.slacks[0] - 4.0).abs() < 1e-6, "{s:?}");
    }
}
