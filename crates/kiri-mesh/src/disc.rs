//! Disc meshes that conform to wedge-shaped gaps cut in the top layer.

use std::f64::consts::PI;

use crate::coverage::top_coverage;
use crate::cuts::WedgeCuts;
use crate::disc_layout::disc_layout;
use crate::error::MeshError;
use crate::refine::{check_face_budget, triangulate};
use crate::topology::Topology;
use crate::trimesh::TriMesh;
use crate::validate::{check_edge, check_positive};

/// A meshed disc of radius R (mm) centred at the origin.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscMesh {
    /// The triangle mesh (mm), counter-clockwise faces.
    pub mesh: TriMesh,
    /// Per-face top-layer coverage: 1.0 outside the gaps, 0.0 inside (dimensionless).
    pub top_coverage: Vec<f64>,
    /// Index of the mesh vertex at the centre (0, 0).
    pub center_vertex: usize,
    /// Rim vertices (all exactly on the circle of radius R), counter-clockwise; equal to the
    /// topology's boundary loop.
    pub rim: Vec<usize>,
}

impl DiscMesh {
    /// Area covered by the top layer, `Σ coverage·area` (mm²).
    pub fn top_area(&self) -> f64 {
        (0..self.mesh.faces.len())
            .map(|f| self.top_coverage[f] * self.mesh.signed_area(f))
            .sum()
    }
}

/// Meshes a disc of radius `radius_mm` with target edge length `edge_mm` (both mm), conforming
/// to the wedge `cuts` if given.
///
/// The rim is a polygon with vertices exactly on the circle (including the gap-side angles),
/// pre-split into arcs of about `edge_mm`; the radial sides and the inner arc of every gap are
/// chains of mesh edges, likewise pre-split. Refinement never splits these chains, so every
/// rim vertex lies on the circle and every face lies entirely inside or outside a gap. The
/// centre (0, 0) is always a vertex. The output is deterministic.
pub fn disc_mesh(
    radius_mm: f64,
    edge_mm: f64,
    cuts: Option<&WedgeCuts>,
) -> Result<DiscMesh, MeshError> {
    check_positive("radius_mm", radius_mm)?;
    check_edge(edge_mm, radius_mm, "the disc radius")?;
    let cuts = cuts.filter(|c| c.count > 0);
    if let Some(c) = cuts {
        c.validate(radius_mm, edge_mm)?;
    }
    let area = PI * radius_mm * radius_mm;
    check_face_budget(area, edge_mm)?;

    let layout = disc_layout(radius_mm, edge_mm, cuts);
    let mesh = triangulate(&layout.pslg, edge_mm, area)?;
    mesh.validate()?;
    let rim = Topology::new(&mesh)?.boundary_loop;
    if rim.len() != layout.n_rim {
        return Err(MeshError::Triangulation(format!(
            "internal error: rim has {} vertices after meshing, expected {}",
            rim.len(),
            layout.n_rim
        )));
    }
    let top_coverage = match cuts {
        None => vec![1.0; mesh.faces.len()],
        Some(c) => top_coverage(&mesh, c, &layout.gaps),
    };
    Ok(DiscMesh {
        mesh,
        top_coverage,
        // Input points keep their indices and the layout puts the centre first.
        center_vertex: 0,
        rim,
    })
}
