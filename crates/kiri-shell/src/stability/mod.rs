//! Stability of equilibria: where a branch loses stability.

pub mod branches;
pub mod critical;
pub mod root_bracket;
pub mod wave_states;
