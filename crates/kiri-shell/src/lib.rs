//! Forward solver for prestrained kirigami bilayer shells.
//!
//! Pipeline: design (data) → mesh + per-face layer fields → energy (geometry · layer law)
//! → equilibrium (Newton with continuation) → analysis (height, rim Fourier modes).

pub mod analysis;
pub mod design;
pub mod energy;
pub mod forward;
pub mod geometry;
pub mod scene;
pub mod solve;
