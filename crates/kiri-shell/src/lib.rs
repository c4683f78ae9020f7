//! Forward solver for prestrained kirigami bilayer shells.
//!
//! Pipeline: design (data) → mesh + per-face layer fields → energy (geometry · layer law)
//! → equilibrium (Newton with continuation) → analysis (height, rim Fourier modes).

// Index loops mirror the formulas (stencil slots, tensor components) in the kernels.
#![allow(clippy::needless_range_loop)]
// `!(x > 0.0)` deliberately rejects NaN as well as non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
pub mod design;
pub mod energy;
pub mod forward;
pub mod geometry;
pub mod reduced;
pub mod reference_solid;
pub mod scene;
pub mod sequencing;
pub mod solve;
pub mod stability;
pub mod stack;
pub mod warm_start;
