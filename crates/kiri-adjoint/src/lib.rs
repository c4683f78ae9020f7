//! Adjoint design sensitivities of a shell equilibrium `g(x*, p) = 0`.
//!
//! For a scalar objective `J(x, p)`: solve `H a = ∂J/∂x` once with the forward solver's
//! factorization (no new factorization), then for every parameter
//! `dJ/dp = ∂J/∂p − aᵀ ∂g/∂p`. The cost is one triangular solve plus one pass over the
//! faces, whatever the number of parameters.
//!
//! Parameters so far:
//! - the **load** (λ for a bilayer, κ0 for a uniform layer);
//! - the **per-face coverage field** ρ_f ∈ [0, 1] of the cut layer (thousands of
//!   parameters): the energy is `Σ_f E_bottom,f(x) + ρ_f E_top,f(x)`, so `∂g/∂ρ_f = ∇E_top,f`
//!   exactly;
//! - the **cut geometry** (r̄ and every gap's width dθᵢ) through a smooth coverage field on a
//!   fixed mesh ([`smooth_pattern`], where the choice is justified), by the chain rule from the
//!   coverage gradient. The disc radius R is not a parameter yet.
//!
//! `∂g/∂λ` (and `∂J/∂λ` of the energy) at fixed `x` come from 4th-order central
//! differences of the *closed-form* face energy in λ (the face coefficients are analytic in
//! λ; step 1e-3·λ, truncation ~1e-12 relative, round-off ~1e-13): exact to well below the
//! Newton tolerance, and no re-solve is involved. See `tests/` for the checks against finite
//! differences of the full re-solved equilibrium and the Taylor tests.
//!
//! Objectives ([`objective`]): energy, centre height over the rim's best-fit plane (with the
//! plane's own derivative), the amplitude of a rim Fourier mode k, the two-way distance to
//! a target surface after optimal rigid alignment ([`target_distance`]), and weighted sums.

pub mod margin;
pub mod objective;
pub mod sensitivity;
pub mod smooth_pattern;
pub mod target_distance;

pub use margin::{margin_sensitivity, MarginSensitivity};
pub use objective::{Energy, Height, Objective, RimMode, Weighted};
pub use sensitivity::{sensitivities, AdjointError, Sensitivity};
pub use smooth_pattern::{FaceCoverage, SmoothPattern};
pub use target_distance::{Alignment, Correspondences, IcpSettings, TargetDistance, TargetError};
