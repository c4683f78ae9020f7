//! Forward solver for prestrained kirigami bilayer shells.
//!
//! Pipeline: design (data) → mesh + per-face layer fields → energy (geometry · layer law)
//! → equilibrium (Newton with continuation) → analysis (height, rim Fourier modes).

pub mod analysis;
pub mod geometry;
pub mod energy;
pub mod solve;
pub mod design;
pub mod scene;
pub mod forward;
