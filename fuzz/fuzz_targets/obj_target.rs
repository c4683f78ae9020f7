//! Fuzzes the OBJ reader and target check that `kiri-design design --target X.obj` (and
//! `simulate --target`, and a pipeline's `obj` entries) go through:
//! [`TargetSurface::parse_obj`] — UTF-8 check, the line scan (vertex numbers, face index
//! ranges), tobj's parse, fan triangulation, then `from_triangles` (finite coordinates,
//! vertex welding, zero-area, non-manifold and disconnected checks). Any bytes must give a
//! surface or a `TargetError`, never a panic. No design mesh is built and nothing is solved.
#![no_main]

use kiri_mesh::TargetSurface;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(t) = TargetSurface::parse_obj(data, "fuzz.obj") {
        // An accepted surface is one the design command goes on to measure: its area and
        // vertices must be finite.
        assert!(t.area().is_finite());
        assert!(t.vertices.iter().flatten().all(|c| c.is_finite()));
    }
});
