//! Helpers shared by the end-to-end tests (locating the `kiri-design` binary).
