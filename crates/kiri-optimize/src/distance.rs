//! The objective of a design: the two-way distance of the released shell to the target after
//! optimal rigid alignment, as least-squares residuals for the Gauss–Newton model.

use kiri_adjoint::target_distance::{Alignment, Correspondences, TargetDistance};

/// The distance of one shell state to the target, with what the step model needs.
#[derive(Clone, Debug)]
pub struct Fit {
    /// Optimal rigid alignment of the shell onto the target and the distances it gives.
    pub alignment: Alignment,
    /// Residuals `r` with `D = ½|r|²` (dimensionless, over the target's size).
    pub residuals: Vec<f64>,
}

impl Fit {
    /// Objective value `D = ½|r|²`.
    pub fn value(&self) -> f64 {
        0.5 * self.residuals.iter().map(|r| r * r).sum::<f64>()
    }
}

/// Aligns the shell state `x` (positions first, 3 per vertex) to the target, from `start`
/// when given (warm start), and returns the fit and the correspondences that linearize it.
pub fn fit(
    target: &TargetDistance,
    x: &[f64],
    faces: &[[usize; 3]],
    n_vertices: usize,
    start: Option<&Alignment>,
) -> (Fit, Correspondences) {
    let alignment = target.align_from(x, faces, n_vertices, start);
    let corr = target.correspondences(x, faces, n_vertices, &alignment);
    let residuals = corr.residuals();
    (
        Fit {
            alignment,
            residuals,
        },
        corr,
    )
}
