//! Disc meshes that conform to wedge-shaped gaps cut in the top layer.

use std::f64::consts::{PI, TAU};

use crate::error::MeshError;
use crate::grading::graded_radii;
use crate::refine::{estimate_faces, num_segments, triangulate, Pslg, MAX_FACES};
use crate::topology::Topology;
use crate::trimesh::TriMesh;
use crate::validate::{check_edge, check_positive};

/// Wedge gaps cut in the top layer of a disc of radius R.
///
/// Gap `i` (for `i` in `0..count`) is centred at angle `θ_i = phase_rad + 2π i / count`,
/// spans `|θ − θ_i| ≤ gap_rad / 2` and `inner_ratio·R ≤ r ≤ R`. `count == 0` means no gaps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WedgeCuts {
    /// Number of gaps (evenly spaced in angle).
    pub count: usize,
    /// Angular width of each gap (rad).
    pub gap_rad: f64,
    /// Inner radius of the gaps as a fraction r̄ of the disc radius (dimensionless, in (0, 1)).
    pub inner_ratio: f64,
    /// Angle of the centre of gap 0 (rad, counter-clockwise from +x).
    pub phase_rad: f64,
}

impl WedgeCuts {
    /// Centre angle `θ_i` of gap `i` (rad).
    pub fn gap_center(&self, i: usize) -> f64 {
        self.phase_rad + TAU * i as f64 / self.count.max(1) as f64
    }

    /// Fraction α of the disc area removed from the top layer:
    /// `α = count·gap_rad·(1 − r̄²)/(2π)` (dimensionless).
    pub fn cut_fraction(&self) -> f64 {
        self.count as f64 * self.gap_rad * (1.0 - self.inner_ratio * self.inner_ratio) / TAU
    }

    /// Checks the cuts on a disc of radius `radius_mm` meshed at edge length `edge_mm` (mm).
    ///
    /// Rejects non-finite values, `gap_rad ≤ 0`, `inner_ratio` outside (0, 1), overlapping
    /// gaps (`count·gap_rad ≥ 2π`), and gaps, petals (the top layer between two gaps) or gap
    /// depths `(1 − r̄)R` narrower than half an edge at the rim.
    pub fn validate(&self, radius_mm: f64, edge_mm: f64) -> Result<(), MeshError> {
        if self.count == 0 {
            return Ok(());
        }
        let n = self.count as f64;
        if !self.phase_rad.is_finite() {
            return Err(MeshError::InvalidCuts(format!(
                "phase_rad = {} is not finite",
                self.phase_rad
            )));
        }
        if !(self.gap_rad.is_finite() && self.gap_rad > 0.0) {
            return Err(MeshError::InvalidCuts(format!(
                "gap_rad = {} must be finite and > 0",
                self.gap_rad
            )));
        }
        if !(self.inner_ratio.is_finite() && self.inner_ratio > 0.0 && self.inner_ratio < 1.0) {
            return Err(MeshError::InvalidCuts(format!(
                "inner_ratio = {} must lie strictly between 0 and 1",
                self.inner_ratio
            )));
        }
        if n * self.gap_rad >= TAU {
            return Err(MeshError::InvalidCuts(format!(
                "gaps overlap: count·gap_rad = {}·{} = {} rad ≥ 2π",
                self.count,
                self.gap_rad,
                n * self.gap_rad
            )));
        }
        let half = 0.5 * edge_mm;
        let gap_width = self.gap_rad * radius_mm;
        if gap_width < half {
            return Err(MeshError::FeatureTooSmall {
                edge_mm,
                what: format!(
                    "each gap is {gap_width:.4} mm wide at the rim, under 0.5·edge = {half:.4} mm \
                     (widen the gaps or use a smaller edge length)"
                ),
            });
        }
        let petal_width = (TAU / n - self.gap_rad) * radius_mm;
        if petal_width < half {
            return Err(MeshError::FeatureTooSmall {
                edge_mm,
                what: format!(
                    "the petal between two gaps is {petal_width:.4} mm wide at the rim, under \
                     0.5·edge = {half:.4} mm (use fewer or narrower gaps, or a smaller edge length)"
                ),
            });
        }
        let depth = (1.0 - self.inner_ratio) * radius_mm;
        if depth < half {
            return Err(MeshError::FeatureTooSmall {
                edge_mm,
                what: format!(
                    "the gaps are only {depth:.4} mm deep ((1 − inner_ratio)·R), under \
                     0.5·edge = {half:.4} mm (lower inner_ratio or use a smaller edge length)"
                ),
            });
        }
        Ok(())
    }
}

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
    let estimated = estimate_faces(area, edge_mm);
    if estimated > MAX_FACES as f64 {
        return Err(MeshError::TooManyFaces {
            edge_mm,
            estimated_faces: estimated.min(usize::MAX as f64) as usize,
            limit: MAX_FACES,
        });
    }

    let r = radius_mm;
    let h = edge_mm;
    let at = |rad: f64, t: f64| [rad * t.cos(), rad * t.sin()];
    let mut pslg = Pslg::default();
    let center_vertex = pslg.add_point([0.0, 0.0]);

    let mut gaps = Vec::new();
    let n_rim = match cuts {
        None => {
            let m = num_segments(TAU * r, h).max(3);
            let rim: Vec<usize> = (0..m)
                .map(|k| pslg.add_point(at(r, TAU * k as f64 / m as f64)))
                .collect();
            close_chain(&mut pslg, &rim);
            rim.len()
        }
        Some(c) => {
            let n = c.count;
            let g = c.gap_rad;
            let phase0 = c.phase_rad.rem_euclid(TAU);
            let center = |i: usize| phase0 + TAU * i as f64 / n as f64;
            let m_gap = num_segments(g * r, h);
            let m_petal = num_segments((TAU / n as f64 - g) * r, h);
            // Rim, counter-clockwise from the start side of gap 0.
            let mut rim = Vec::new();
            let mut rim_sides = Vec::with_capacity(n);
            for i in 0..n {
                let a = center(i) - 0.5 * g;
                let b = center(i) + 0.5 * g;
                let a_next = center(i + 1) - 0.5 * g;
                let start = rim.len();
                for k in 0..m_gap {
                    rim.push(pslg.add_point(at(r, a + g * k as f64 / m_gap as f64)));
                }
                let end = rim.len();
                for k in 0..m_petal {
                    let t = b + (a_next - b) * k as f64 / m_petal as f64;
                    rim.push(pslg.add_point(at(r, t)));
                }
                rim_sides.push((start, end));
            }
            close_chain(&mut pslg, &rim);

            let rho_r = c.inner_ratio * r;
            // Narrowest angle between two neighbouring sides (across a gap or a petal);
            // side chains are graded so segments stay under the local channel width.
            let narrowest = g.min(TAU / n as f64 - g).min(PI);
            let slope = 2.0 * (0.5 * narrowest).sin();
            let radii = graded_radii(rho_r, r, h, slope);
            // Inner arc: segments no longer than the narrowest channel at r̄R (which meets
            // the arc ends) nor h, and at most ~0.6 rad each (fan to the centre).
            let arc_step = h.min(slope * rho_r);
            let m_arc = num_segments(g * rho_r, arc_step).max((g / 0.6).ceil() as usize);
            for (i, &(start, end)) in rim_sides.iter().enumerate() {
                let a = center(i) - 0.5 * g;
                let b = center(i) + 0.5 * g;
                let rim_a = rim[start];
                let rim_b = rim[end % rim.len()];
                // Inner arc a → b at radius r̄R.
                let mut arc = Vec::with_capacity(m_arc + 1);
                arc.push(pslg.add_point(at(rho_r, a)));
                for k in 1..m_arc {
                    arc.push(pslg.add_point(at(rho_r, a + g * k as f64 / m_arc as f64)));
                }
                arc.push(pslg.add_point(at(rho_r, b)));
                pslg.add_chain(&arc);
                // Radial sides, inner → rim.
                let side = |pslg: &mut Pslg, t: f64, inner: usize, outer: usize| {
                    let mut chain = vec![inner];
                    for &rad in &radii[1..radii.len() - 1] {
                        chain.push(pslg.add_point(at(rad, t)));
                    }
                    chain.push(outer);
                    pslg.add_chain(&chain);
                    chain
                };
                let side_a = side(&mut pslg, a, arc[0], rim_a);
                let side_b = side(&mut pslg, b, arc[m_arc], rim_b);
                // Gap polygon: inner arc a→b, side b outwards, rim b→a, side a inwards.
                let mut poly: Vec<usize> = arc.clone();
                poly.extend(&side_b[1..]);
                poly.extend(rim[start..end].iter().rev());
                poly.extend(side_a[1..side_a.len() - 1].iter().rev());
                gaps.push(poly.iter().map(|&v| pslg.points[v]).collect::<Vec<_>>());
            }
            rim.len()
        }
    };

    let mesh = triangulate(&pslg, h, area)?;
    mesh.validate()?;
    let topo = Topology::new(&mesh)?;
    let rim = topo.boundary_loop;
    if rim.len() != n_rim {
        return Err(MeshError::Triangulation(format!(
            "internal error: rim has {} vertices after meshing, expected {n_rim}",
            rim.len()
        )));
    }

    let top_coverage = match cuts {
        None => vec![1.0; mesh.faces.len()],
        Some(c) => {
            let phase0 = c.phase_rad.rem_euclid(TAU);
            let pitch = TAU / c.count as f64;
            (0..mesh.faces.len())
                .map(|f| {
                    let p = mesh.centroid(f);
                    // Only the gap whose centre angle is nearest can contain p.
                    let t = p[1].atan2(p[0]) - phase0;
                    let i = (t / pitch).round().rem_euclid(c.count as f64) as usize % c.count;
                    if point_in_polygon(p, &gaps[i]) {
                        0.0
                    } else {
                        1.0
                    }
                })
                .collect()
        }
    };

    Ok(DiscMesh {
        mesh,
        top_coverage,
        center_vertex,
        rim,
    })
}

/// Adds the segments of the closed polygon `chain`.
fn close_chain(pslg: &mut Pslg, chain: &[usize]) {
    pslg.add_chain(chain);
    if let (Some(&last), Some(&first)) = (chain.last(), chain.first()) {
        pslg.segments.push([last, first]);
    }
}

/// Crossing-number point-in-polygon test (polygon given by its vertices, either orientation).
fn point_in_polygon(p: [f64; 2], poly: &[[f64; 2]]) -> bool {
    let mut inside = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}
