//! Unstructured meshes of a rectangular strip.

use crate::error::MeshError;
use crate::refine::{check_face_budget, num_segments, triangulate, Pslg};
use crate::trimesh::TriMesh;
use crate::validate::{check_edge, check_positive};

/// Meshes the rectangle `[0, length] × [−width/2, width/2]` (mm) with target edge length
/// `edge_mm` (mm): unstructured quality triangles, counter-clockwise, deterministic.
///
/// The boundary is pre-split into segments of about `edge_mm` with vertices at the four
/// corners; refinement adds no vertices on the boundary. Errors if a dimension is not finite
/// and positive, if `edge_mm` exceeds the smaller side, or if the mesh would exceed the face limit.
pub fn strip_mesh(length_mm: f64, width_mm: f64, edge_mm: f64) -> Result<TriMesh, MeshError> {
    check_positive("length_mm", length_mm)?;
    check_positive("width_mm", width_mm)?;
    check_edge(
        edge_mm,
        length_mm.min(width_mm),
        "the smaller side of the strip",
    )?;
    let area = length_mm * width_mm;
    check_face_budget(area, edge_mm)?;

    let (l, hw) = (length_mm, 0.5 * width_mm);
    let corners = [[0.0, -hw], [l, -hw], [l, hw], [0.0, hw]];
    let mut pslg = Pslg::default();
    let mut boundary = Vec::new();
    for c in 0..4 {
        let (p, q) = (corners[c], corners[(c + 1) % 4]);
        let len = (q[0] - p[0]).hypot(q[1] - p[1]);
        let m = num_segments(len, edge_mm);
        for k in 0..m {
            let s = k as f64 / m as f64;
            // Keep exact coordinates on the straight sides.
            let point = if p[0] == q[0] {
                [p[0], p[1] + s * (q[1] - p[1])]
            } else {
                [p[0] + s * (q[0] - p[0]), p[1]]
            };
            boundary.push(pslg.add_point(point));
        }
    }
    pslg.add_chain(&boundary);
    pslg.segments
        .push([boundary[boundary.len() - 1], boundary[0]]);

    let mesh = triangulate(&pslg, edge_mm, area)?;
    mesh.validate()?;
    Ok(mesh)
}
