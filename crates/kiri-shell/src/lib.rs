//! Forward shell solver.
