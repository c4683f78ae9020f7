//! Shared meshing core: a planar straight-line graph (PSLG) meshed by spade's constrained
//! Delaunay triangulation plus Delaunay refinement, with size control.
//!
//! Every input segment is a constraint edge and refinement runs with
//! `keep_constraint_edges`, so **no vertex is ever inserted on an input segment**: callers
//! pre-split their boundaries and cut lines into segments of about the target edge length,
//! with vertices placed exactly where they belong (e.g. on the rim circle). The outer boundary
//! must be convex (it is then the convex hull, so there are no outer faces to discard).

use spade::handles::FixedVertexHandle;
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};

use crate::error::MeshError;
use crate::trimesh::TriMesh;

/// Hard limit on the number of faces of a generated mesh.
pub const MAX_FACES: usize = 2_000_000;

/// Minimum-angle target for Delaunay refinement (degrees).
pub const ANGLE_LIMIT_DEG: f64 = 28.0;

/// Largest allowed triangle area, as a multiple of the equilateral area `√3/4·h²`.
///
/// Calibrated so that the mean edge length of the refined mesh is close to `h`
/// (refined triangles have areas spread between roughly a quarter and all of the bound).
pub const MAX_AREA_FACTOR: f64 = 1.46;

/// Faces per mm² observed per `1/h²` (calibration constant used for the face-count estimate).
pub const FACES_PER_AREA_H2: f64 = 2.45;

/// Estimated number of faces for a domain of `area_mm2` meshed at edge length `edge_mm`.
pub fn estimate_faces(area_mm2: f64, edge_mm: f64) -> f64 {
    FACES_PER_AREA_H2 * area_mm2 / (edge_mm * edge_mm)
}

/// Rejects, before any meshing, a domain of `area_mm2` whose estimated face count at
/// `edge_mm` exceeds [`MAX_FACES`].
pub fn check_face_budget(area_mm2: f64, edge_mm: f64) -> Result<(), MeshError> {
    let estimated = estimate_faces(area_mm2, edge_mm);
    if estimated > MAX_FACES as f64 {
        return Err(MeshError::TooManyFaces {
            edge_mm,
            estimated_faces: estimated.min(usize::MAX as f64) as usize,
            limit: MAX_FACES,
        });
    }
    Ok(())
}

/// Number of segments to split a curve of length `len_mm` into for target edge `edge_mm` (≥ 1).
pub fn num_segments(len_mm: f64, edge_mm: f64) -> usize {
    ((len_mm / edge_mm).round() as usize).max(1)
}

/// A planar straight-line graph: points (mm) and segments that must appear as mesh edges.
#[derive(Debug, Clone, Default)]
pub struct Pslg {
    /// Input points (mm); all become mesh vertices, with the same indices.
    pub points: Vec<[f64; 2]>,
    /// Segments as point-index pairs; each becomes exactly one mesh edge (never split).
    pub segments: Vec<[usize; 2]>,
}

impl Pslg {
    /// Adds a point and returns its index.
    pub fn add_point(&mut self, p: [f64; 2]) -> usize {
        self.points.push(p);
        self.points.len() - 1
    }

    /// Adds segments between consecutive points of `chain`.
    pub fn add_chain(&mut self, chain: &[usize]) {
        for w in chain.windows(2) {
            self.segments.push([w[0], w[1]]);
        }
    }
}

/// Meshes the convex region bounded by `pslg` with target edge length `edge_mm` (mm);
/// `domain_area_mm2` (mm²) sizes the refinement vertex budget.
///
/// The first `pslg.points.len()` mesh vertices are the input points in input order.
pub fn triangulate(pslg: &Pslg, edge_mm: f64, domain_area_mm2: f64) -> Result<TriMesh, MeshError> {
    let n_input = pslg.points.len();
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    // Incremental insertion in input order (not `bulk_load_cdt`, which re-inserts points it
    // skips, e.g. points on a common ray from its centre, in hash-set order: with our many
    // co-circular points that could make the output depend on the hash seed).
    for (i, p) in pslg.points.iter().enumerate() {
        let v = cdt.insert(Point2::new(p[0], p[1])).map_err(|e| {
            MeshError::Triangulation(format!(
                "could not insert input point {i} {p:?} ({e:?}): coordinates must be finite \
                 and, if non-zero, between about 2e-43 and 3e60 in magnitude"
            ))
        })?;
        if v.index() != i {
            return Err(MeshError::Triangulation(format!(
                "input point {i} {p:?} duplicates input point {}",
                v.index()
            )));
        }
    }
    for &[a, b] in &pslg.segments {
        if a >= n_input || b >= n_input || a == b {
            return Err(MeshError::Triangulation(format!(
                "input segment ({a}, {b}) is degenerate or refers to a missing point"
            )));
        }
        let added = cdt.try_add_constraint(
            FixedVertexHandle::from_index(a),
            FixedVertexHandle::from_index(b),
        );
        if added.len() != 1 {
            return Err(MeshError::Triangulation(format!(
                "input segment ({a}, {b}) crosses another input segment or passes through a point"
            )));
        }
    }

    let h2 = edge_mm * edge_mm;
    let max_area = MAX_AREA_FACTOR * 3f64.sqrt() / 4.0 * h2;
    // Room for graded refinement near small features; the face limit is checked up front.
    let expected_vertices = 0.5 * estimate_faces(domain_area_mm2, edge_mm);
    // A planar triangulation has about two faces per vertex: past this many vertices the
    // face limit is exceeded anyway.
    let cap = MAX_FACES / 2 + 10_000;
    let budget = ((4.0 * expected_vertices + 10.0 * n_input as f64 + 1000.0) as usize).min(cap);
    let params = RefinementParameters::<f64>::new()
        .with_angle_limit(AngleLimit::from_deg(ANGLE_LIMIT_DEG))
        .with_max_allowed_area(max_area)
        .keep_constraint_edges()
        .with_max_additional_vertices(budget);
    // spade documents an `expect` for precision loss in extreme geometries; turn any such
    // panic into an error instead of unwinding through the caller.
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| cdt.refine(params)))
        .map_err(|_| {
            MeshError::Triangulation(
                "Delaunay refinement failed (loss of floating-point precision)".into(),
            )
        })?;
    if !result.refinement_complete {
        if budget == cap {
            return Err(MeshError::TooManyFaces {
                edge_mm,
                estimated_faces: 2 * cdt.num_vertices(),
                limit: MAX_FACES,
            });
        }
        return Err(MeshError::Triangulation(format!(
            "Delaunay refinement did not finish within {budget} extra vertices \
             (geometry has features much smaller than the edge length {edge_mm} mm)"
        )));
    }

    let vertices: Vec<[f64; 2]> = cdt
        .vertices()
        .map(|v| {
            let p = v.position();
            [p.x, p.y]
        })
        .collect();
    let faces: Vec<[usize; 3]> = cdt
        .inner_faces()
        .map(|f| f.vertices().map(|v| v.fix().index()))
        .collect();
    if faces.len() > MAX_FACES {
        return Err(MeshError::TooManyFaces {
            edge_mm,
            estimated_faces: faces.len(),
            limit: MAX_FACES,
        });
    }
    Ok(crate::ears::split_boundary_ears(TriMesh {
        vertices,
        faces,
    }))
}
