//! Inverse design of soft kirigami composites: from a target surface to the wedge pattern
//! (n_c, dθ, r̄), prestretch λ and radius R whose released disc takes that shape.
//!
//! Pipeline: design space → evaluation (forward solve on a morphed conforming mesh,
//! stability, self-intersection, two-way distance) → trust-region SQP step (one QP by
//! clarabel) → result and its artifacts (design file, shapes, cut pattern, report).

pub mod artifacts;
pub mod distance;
pub mod evaluate;
pub mod morph;
pub mod qp;
pub mod search;
pub mod space;
pub mod sqp;
pub mod start;
pub mod summary;
