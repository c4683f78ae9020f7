//! Disc meshes with exact n-fold cyclic symmetry: one sector (angle 2π/n, with the gap of
//! its cut centred on it) is meshed, then rotated n times with the vertices of each radial
//! side merged with the matching ones of the next copy.
//!
//! The two radial sides of the sector carry vertices at the same radii, and refinement never
//! splits them, so the copy rotated by 2π/n lands on its neighbour vertex for vertex. The
//! reduced (one-sector) model and the full disc then work on the same mesh.

use std::f64::consts::{PI, TAU};

use crate::coverage::point_in_polygon;
use crate::cuts::WedgeCuts;
use crate::disc::DiscMesh;
use crate::error::MeshError;
use crate::grading::graded_radii;
use crate::refine::{check_face_budget, num_segments, triangulate, Pslg};
use crate::topology::Topology;
use crate::trimesh::TriMesh;
use crate::validate::{check_edge, check_positive};

/// A disc mesh made of `sectors` rotated copies of one meshed sector, with the map from
/// every vertex to its orbit under the rotation by `pitch_rad`.
#[derive(Debug, Clone, PartialEq)]
pub struct CyclicDiscMesh {
    /// The whole disc (vertex 0 is the centre; faces counter-clockwise).
    pub disc: DiscMesh,
    /// Number of sectors n (≥ 3).
    pub sectors: usize,
    /// Angle of one sector, 2π/n (rad).
    pub pitch_rad: f64,
    /// Angle of the first radial side of copy 0 (rad, counter-clockwise from +x).
    pub start_rad: f64,
    /// Faces per sector: face `f` of the disc is copy `f / faces_per_sector` of sector face
    /// `f % faces_per_sector`.
    pub faces_per_sector: usize,
    /// Vertices of one sector with the second radial side removed (its vertices are the
    /// first side's of the next copy), the centre first.
    pub sector_vertices: usize,
    /// Per disc vertex: `(sector vertex, copy)`; the disc vertex is the sector vertex rotated
    /// by `copy · pitch_rad` (the centre is `(0, 0)`).
    pub vertex_orbit: Vec<(usize, usize)>,
    /// Sector vertex on the first radial side at the rim (its copy-0 disc index).
    pub side_rim_vertex: usize,
}

impl CyclicDiscMesh {
    /// Disc vertex index of sector vertex `v` in copy `copy` (mod `sectors`).
    pub fn disc_vertex(&self, v: usize, copy: usize) -> usize {
        if v == 0 {
            0
        } else {
            1 + (copy % self.sectors) * (self.sector_vertices - 1) + (v - 1)
        }
    }
}

/// Meshes a disc of radius `radius_mm` at target edge `edge_mm` (mm) as `sectors` identical
/// rotated sectors, conforming to `cuts` if given (then `sectors` must equal the cut count;
/// the sector is centred on a gap). Errors on fewer than 3 sectors and on the same invalid
/// inputs as [`crate::disc_mesh`]. Deterministic.
pub fn cyclic_disc_mesh(
    radius_mm: f64,
    edge_mm: f64,
    cuts: Option<&WedgeCuts>,
    sectors: usize,
) -> Result<CyclicDiscMesh, MeshError> {
    check_positive("radius_mm", radius_mm)?;
    check_edge(edge_mm, radius_mm, "the disc radius")?;
    let cuts = cuts.filter(|c| c.count > 0);
    if let Some(c) = cuts {
        c.validate(radius_mm, edge_mm)?;
        if c.count != sectors {
            return Err(MeshError::InvalidCuts(format!(
                "a cyclic mesh of {sectors} sectors cannot carry {} cuts",
                c.count
            )));
        }
    }
    if sectors < 3 {
        return Err(MeshError::InvalidParameter {
            name: "sectors",
            value: sectors as f64,
            reason: "a cyclic disc mesh needs at least 3 sectors".into(),
        });
    }
    check_face_budget(PI * radius_mm * radius_mm, edge_mm)?;
    let pitch = TAU / sectors as f64;
    let centre_angle = cuts.map_or(0.0, |c| c.phase_rad.rem_euclid(TAU));
    let start = centre_angle - 0.5 * pitch;
    // Meshed in the sector's own frame (first side on +x), rotated into place after.
    let layout = sector_layout(radius_mm, edge_mm, cuts, pitch);
    let sector = triangulate(&layout.pslg, edge_mm, 0.5 * pitch * radius_mm * radius_mm)?;
    replicate(&sector, &layout, cuts.is_some(), sectors, start, pitch)
}

/// The sector's input geometry and where its special vertices are.
struct SectorLayout {
    pslg: Pslg,
    /// Vertices of the first radial side, outward, excluding the centre.
    side_a: Vec<usize>,
    /// Vertices of the second radial side at the same radii.
    side_b: Vec<usize>,
    /// The gap polygon (empty without cuts).
    gap: Vec<[f64; 2]>,
}

fn at(rad: f64, t: f64) -> [f64; 2] {
    [rad * t.cos(), rad * t.sin()]
}

/// Points at the radii `radii` (mm, to 1e-6 mm) on the ray at angle `t` (rad) that are
/// exactly collinear with each other and the origin in floating point: integer multiples of
/// one direction with 26-bit components scaled by 2⁻²⁰ mm, so every product is exact. The
/// sector's radial sides are its outer boundary, which the triangulation takes for the
/// convex hull: rounded `r·(cos t, sin t)` points lie a hair off the line and leave
/// zero-area faces there.
fn ray_points(radii: &[f64], t: f64) -> Vec<[f64; 2]> {
    let bits = (1u64 << 26) as f64;
    let unit = 1.0 / (1u64 << 20) as f64;
    let (dx, dy) = (
        (t.cos() * bits).round() / bits,
        (t.sin() * bits).round() / bits,
    );
    let norm = dx.hypot(dy);
    radii
        .iter()
        .map(|&rad| {
            let m = (rad / (norm * unit)).round();
            [m * dx * unit, m * dy * unit]
        })
        .collect()
}

fn sector_layout(r: f64, h: f64, cuts: Option<&WedgeCuts>, pitch: f64) -> SectorLayout {
    let mut pslg = Pslg::default();
    pslg.add_point([0.0, 0.0]);
    let (start, end) = (0.0, pitch);
    // The sides are graded by the narrowest angle they face: half a petal (to the gap side)
    // or the whole sector (to each other, near the centre); the gap sides also by the gap.
    let (side_angle, gap_angle) = match cuts {
        Some(c) => {
            let half_petal = 0.5 * (pitch - c.gap_rad);
            (half_petal.min(pitch), c.gap_rad.min(half_petal))
        }
        None => (pitch, pitch),
    };
    let slope_of = |angle: f64| 2.0 * (0.5 * angle.min(PI)).sin();
    let slope = slope_of(gap_angle);
    let first = h.min(0.5 * r);
    let side_radii = graded_radii(first, r, h, slope_of(side_angle));
    let side_a: Vec<usize> = ray_points(&side_radii, start)
        .into_iter()
        .map(|p| pslg.add_point(p))
        .collect();
    // Rim from side A's rim vertex to side B's, counter-clockwise, through the gap.
    let mut rim = vec![*side_a.last().expect("radii are non-empty")];
    let mut gap = Vec::new();
    let arc = |pslg: &mut Pslg, rim: &mut Vec<usize>, a: f64, b: f64| {
        let m = num_segments((b - a) * r, h);
        for k in 1..m {
            rim.push(pslg.add_point(at(r, a + (b - a) * k as f64 / m as f64)));
        }
    };
    let mut gap_sides = None;
    match cuts {
        None => arc(&mut pslg, &mut rim, start, end),
        Some(c) => {
            let (ga, gb) = (
                start + 0.5 * pitch - 0.5 * c.gap_rad,
                start + 0.5 * pitch + 0.5 * c.gap_rad,
            );
            arc(&mut pslg, &mut rim, start, ga);
            let rim_ga = pslg.add_point(at(r, ga));
            rim.push(rim_ga);
            let gap_from = rim.len();
            arc(&mut pslg, &mut rim, ga, gb);
            let gap_rim: Vec<usize> = rim[gap_from..].to_vec();
            let rim_gb = pslg.add_point(at(r, gb));
            rim.push(rim_gb);
            arc(&mut pslg, &mut rim, gb, end);
            gap_sides = Some((c, ga, gb, rim_ga, rim_gb, gap_rim));
        }
    }
    let side_b: Vec<usize> = ray_points(&side_radii, end)
        .into_iter()
        .map(|p| pslg.add_point(p))
        .collect();
    rim.push(*side_b.last().expect("radii are non-empty"));
    // Boundary: centre → side A → rim → side B → centre.
    let mut chain = vec![0];
    chain.extend(&side_a);
    pslg.add_chain(&chain);
    pslg.add_chain(&rim);
    let mut back: Vec<usize> = side_b.iter().rev().copied().collect();
    back.push(0);
    pslg.add_chain(&back);
    if let Some((c, ga, gb, rim_ga, rim_gb, gap_rim)) = gap_sides {
        let rho_r = c.inner_ratio * r;
        let radii = graded_radii(rho_r, r, h, slope);
        let arc_step = h.min(slope * rho_r);
        let m_arc =
            num_segments(c.gap_rad * rho_r, arc_step).max((c.gap_rad / 0.6).ceil() as usize);
        let mut inner = Vec::with_capacity(m_arc + 1);
        inner.push(pslg.add_point(at(rho_r, ga)));
        for k in 1..m_arc {
            inner.push(pslg.add_point(at(rho_r, ga + c.gap_rad * k as f64 / m_arc as f64)));
        }
        inner.push(pslg.add_point(at(rho_r, gb)));
        pslg.add_chain(&inner);
        let mut side = |t: f64, first: usize, outer: usize| {
            let mut ch = vec![first];
            for &rad in &radii[1..radii.len() - 1] {
                ch.push(pslg.add_point(at(rad, t)));
            }
            ch.push(outer);
            pslg.add_chain(&ch);
            ch
        };
        let sa = side(ga, inner[0], rim_ga);
        let sb = side(gb, inner[m_arc], rim_gb);
        // Gap polygon: inner arc, side b outward, rim b → a, side a inward.
        let mut poly: Vec<usize> = inner;
        poly.extend(&sb[1..]);
        poly.extend(gap_rim.iter().rev());
        poly.extend(sa[1..].iter().rev());
        gap = poly.iter().map(|&v| pslg.points[v]).collect();
    }
    SectorLayout {
        pslg,
        side_a,
        side_b,
        gap,
    }
}

/// Rotates the meshed sector into the whole disc.
fn replicate(
    sector: &TriMesh,
    layout: &SectorLayout,
    cut: bool,
    sectors: usize,
    start: f64,
    pitch: f64,
) -> Result<CyclicDiscMesh, MeshError> {
    let ns = sector.vertices.len();
    // Sector vertex → reduced index (centre 0; side B → NONE, mapped through side A).
    const NONE: usize = usize::MAX;
    let mut reduced = vec![NONE; ns];
    let mut is_b = vec![false; ns];
    for &b in &layout.side_b {
        is_b[b] = true;
    }
    let mut order = vec![0usize];
    reduced[0] = 0;
    for v in 1..ns {
        if !is_b[v] {
            reduced[v] = order.len();
            order.push(v);
        }
    }
    let nr = order.len();
    // Side-B vertex i is side-A vertex i of the next copy.
    let mut b_to_a = vec![NONE; ns];
    for (&a, &b) in layout.side_a.iter().zip(&layout.side_b) {
        b_to_a[b] = reduced[a];
    }
    let disc_vertex = |v: usize, copy: usize| {
        if v == 0 {
            0
        } else {
            1 + (copy % sectors) * (nr - 1) + (v - 1)
        }
    };
    let mut vertices = Vec::with_capacity(1 + sectors * (nr - 1));
    let mut vertex_orbit = Vec::with_capacity(vertices.capacity());
    vertices.push([0.0, 0.0]);
    vertex_orbit.push((0, 0));
    for j in 0..sectors {
        let (s, c) = (start + j as f64 * pitch).sin_cos();
        for &v in order.iter().skip(1) {
            let p = sector.vertices[v];
            vertices.push([c * p[0] - s * p[1], s * p[0] + c * p[1]]);
            vertex_orbit.push((reduced[v], j));
        }
    }
    let mut faces = Vec::with_capacity(sectors * sector.faces.len());
    for j in 0..sectors {
        for f in &sector.faces {
            faces.push(f.map(|v| {
                if is_b[v] {
                    disc_vertex(b_to_a[v], j + 1)
                } else {
                    disc_vertex(reduced[v], j)
                }
            }));
        }
    }
    let mesh = TriMesh { vertices, faces };
    mesh.validate()?;
    let rim = Topology::new(&mesh)?.boundary_loop;
    let top_coverage = if cut {
        let per_sector: Vec<f64> = (0..sector.faces.len())
            .map(|f| {
                if point_in_polygon(sector.centroid(f), &layout.gap) {
                    0.0
                } else {
                    1.0
                }
            })
            .collect();
        (0..sectors)
            .flat_map(|_| per_sector.iter().copied())
            .collect()
    } else {
        vec![1.0; mesh.faces.len()]
    };
    let side_rim_vertex = reduced[*layout.side_a.last().expect("radii are non-empty")];
    Ok(CyclicDiscMesh {
        disc: DiscMesh {
            mesh,
            top_coverage,
            center_vertex: 0,
            rim,
        },
        sectors,
        pitch_rad: pitch,
        start_rad: start,
        faces_per_sector: sector.faces.len(),
        sector_vertices: nr,
        vertex_orbit,
        side_rim_vertex,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_cuts(n: usize) -> WedgeCuts {
        WedgeCuts {
            count: n,
            gap_rad: 0.1,
            inner_ratio: 0.4,
            phase_rad: 0.3,
        }
    }

    /// Every copy is the rotation of copy 0, face for face, and the removed area is the
    /// cut fraction of the disc.
    #[test]
    fn copies_are_rotations_and_the_gaps_have_the_cut_area() {
        let cuts = paper_cuts(10);
        let m = cyclic_disc_mesh(20.0, 1.5, Some(&cuts), 10).unwrap();
        let mesh = &m.disc.mesh;
        assert_eq!(mesh.faces.len(), 10 * m.faces_per_sector);
        for (v, &(r, j)) in m.vertex_orbit.iter().enumerate() {
            let p = mesh.vertices[m.disc_vertex(r, 0)];
            let (s, c) = (j as f64 * m.pitch_rad).sin_cos();
            let q = mesh.vertices[v];
            assert!((c * p[0] - s * p[1] - q[0]).abs() < 1e-12);
            assert!((s * p[0] + c * p[1] - q[1]).abs() < 1e-12);
        }
        for f in 0..mesh.faces.len() {
            assert!(mesh.signed_area(f) > 0.0);
        }
        let removed: f64 = (0..mesh.faces.len())
            .map(|f| (1.0 - m.disc.top_coverage[f]) * mesh.signed_area(f))
            .sum();
        let alpha = removed / mesh.area();
        // The gap's rim side is a polygon inscribed in the circle: O((h/R)²) short.
        assert!(
            (alpha / cuts.cut_fraction() - 1.0).abs() < 3e-3,
            "α = {alpha} vs {}",
            cuts.cut_fraction()
        );
        assert!(m.disc.rim.len() > 80);
    }

    #[test]
    fn too_few_sectors_or_a_mismatched_cut_count_are_errors() {
        assert!(cyclic_disc_mesh(20.0, 2.0, None, 2).is_err());
        assert!(cyclic_disc_mesh(20.0, 2.0, Some(&paper_cuts(10)), 8).is_err());
        assert!(cyclic_disc_mesh(20.0, 2.0, None, 6).is_ok());
    }
}
