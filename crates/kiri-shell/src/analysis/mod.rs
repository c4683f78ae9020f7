//! Post-processing of equilibrium shapes: the canonical frame shapes are written in, best-fit planes, dome height, rim Fourier
//! modes, how hard the layers are compressed, whether a state is physical, and closed-form laminate references used to validate the solver.
//!
//! Units throughout: lengths in mm, moduli in kPa, angles in rad, curvatures in 1/mm.

mod canonical_frame;
pub mod compression;
mod error;
mod fourier;
mod laminate;
mod plane;
mod shape_metrics;
pub mod validity;

pub use canonical_frame::{canonical_shape, CanonicalShape};
pub use error::AnalysisError;
pub use fourier::RimFourier;
pub use laminate::{
    bilayer_curvature, mooney_rivlin_small_strain, prestretched_bilayer_curvature,
    uniform_disc_cap_height,
};
pub use plane::Plane;
pub use shape_metrics::{
    height_mm, mode_k, rim_fourier, rim_plane, shape_metrics, shape_metrics_with_kmax,
    ShapeMetrics, DEFAULT_KMAX, MODE_THRESHOLD_FRACTION,
};
