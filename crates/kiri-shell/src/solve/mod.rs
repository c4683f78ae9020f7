//! Equilibrium solvers: sparse factorization with inertia, Newton with line search and
//! inertia-aware shifts, continuation in the load parameter.

pub mod arclength;
pub mod backtracking;
pub mod branch_switch;
pub mod ccd;
pub mod contact;
pub mod continuation;
pub mod dissection;
pub mod eigen;
pub mod linear;
pub mod newton;
pub mod pcg;
pub mod rigid;
pub mod sparse_pattern;
