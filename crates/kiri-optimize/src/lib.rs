//! Inverse design of soft kirigami composites: from a target surface to the wedge pattern
//! (n_c, dθ, r̄), prestretch λ and radius R whose released disc takes that shape.
//!
//! Pipeline: design space → evaluation (forward solve on a morphed conforming mesh,
//! stability, self-intersection, two-way distance) → trust-region SQP step (one QP by
//! clarabel) → result and its artifacts (design file, shapes, cut pattern, report).

// Index loops mirror the formulas (variables, stencil offsets).
#![allow(clippy::needless_range_loop)]
// `!(x > 0.0)` deliberately rejects NaN as well as non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod artifacts;
pub mod design_outputs;
pub mod diagnose;
pub mod distance;
pub mod evaluate;
pub mod morph;
pub mod pipeline;
pub mod pipeline_spec;
pub mod pipeline_summary;
pub mod qp;
pub mod schedule;
pub mod search;
pub mod simulation;
pub mod space;
pub mod sqp;
pub mod start;
pub mod study;
pub mod summary;
pub mod target_spec;
