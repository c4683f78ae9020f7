//! One sector with cyclic symmetry for n-fold kirigami states: the disc's shell on a
//! cyclically symmetric mesh ([`kiri_mesh::cyclic_disc_mesh`]) reduced to the DOFs of one
//! sector (1/n of them), with the periodic identification `x(copy j) = R(2πj/n) x(sector)`
//! built into the faces' stencils, and Bloch-wave stability (the sector Hessian with
//! phase-shifted periodicity for every harmonic) that finds symmetry-breaking instabilities
//! without the full disc.
//!
//! - [`orbit`]: every disc vertex and edge as a rotated sector DOF;
//! - [`assembly`]: the sector's energy, gradient and Hessian (per copy offset);
//! - [`pattern`]: its sparse pattern over the free DOFs;
//! - [`newton`]: sector equilibria (Newton, continuation in the load);
//! - [`bloch`]: harmonic matrices, their spectra and pinned lowest eigenvalues;
//! - [`critical`]: the critical load of the symmetric branch;
//! - [`crossing`]: where the symmetric and the broken branch have equal energy;
//! - [`simulate`]: a design's symmetric equilibrium as a whole-disc [`crate::forward::Simulation`].

pub mod assembly;
pub mod bloch;
pub mod critical;
pub mod crossing;
pub mod newton;
pub mod orbit;
pub mod pattern;
pub mod simulate;
