//! Disc meshes conforming to kirigami cuts.
