//! Two sheets pressed together: the two-body scene that shows contact carrying a load.
//!
//! A uniform strip (length L along x, width w, thickness h, no natural curvature) lies on
//! an identical strip, the pair pressed by a uniform pressure p on the upper one. The
//! lower strip is simply supported: its two end lines are held in z. The upper strip has
//! no support but the barrier: only contact can carry its load to the lower one. Each
//! strip's in-plane rigid motions are pinned (frictionless contact does not fix them).
//! One strip alone under the same load is the reference: frictionless sheets of equal
//! stiffness bent to the same curvature carry equal shares of the moment, so in linear
//! beam theory the stack deflects half as far as one sheet (`δ₂ / δ₁ = ½`), and one sheet
//! deflects `5 q L⁴ / (384 E I)` with `q = p w`, `I = w h³ / 12` (the narrow-beam bound;
//! a plate strip in cylindrical bending is stiffer by up to `1/(1 − ν²)`).

use std::time::Instant;

use kiri_mesh::{Topology, TriMesh};
use serde::Serialize;

use nalgebra::Vector3;

use crate::design::Design;
use crate::energy::contact_barrier::{points_distance, PairKind};
use crate::energy::shell::Shell;
use crate::scene::{Scene, SceneError};
use crate::solve::contact::{ContactReport, ContactSettings, ContactState};
use crate::solve::linear::LinearError;
use crate::solve::newton::{NewtonError, NewtonReport, NewtonSettings, NewtonSolver};

/// The scene (lengths in mm, moduli and pressure in kPa).
#[derive(Clone, Debug, Serialize)]
pub struct StackSpec {
    /// Strip length L (mm): the span between the lower strip's supports.
    pub length_mm: f64,
    /// Strip width w (mm).
    pub width_mm: f64,
    /// Sheet thickness h (mm).
    pub thickness_mm: f64,
    /// Young's modulus E (kPa).
    pub youngs_kpa: f64,
    /// Poisson's ratio ν.
    pub poisson: f64,
    /// Mesh edge length (mm).
    pub edge_mm: f64,
    /// Pressure p on the upper strip (kPa), pushing it down (−z).
    pub pressure_kpa: f64,
    /// 1: one strip alone (the reference); 2: the stack.
    pub sheets: usize,
    /// The barrier (only the stack uses it; `enabled` is ignored).
    pub contact: ContactSettings,
}

/// What the pressed scene reached.
#[derive(Clone, Debug, Serialize)]
pub struct StackResult {
    /// The scene.
    pub spec: StackSpec,
    /// Faces of the whole scene.
    pub faces: usize,
    /// Per sheet, bottom first: the deflection of the mid-span centre-line point (mm,
    /// downwards positive).
    pub deflection_mm: Vec<f64>,
    /// One sheet's mid-span deflection from beam theory, `5 q L⁴ / (384 E I)` (mm).
    pub beam_deflection_mm: f64,
    /// Total applied load `p w L` (mN).
    pub load_mn: f64,
    /// Total z reaction at the lower strip's supports (mN).
    pub support_reaction_mn: f64,
    /// Total z force the barrier puts on the upper strip (mN; 0 for one sheet).
    pub contact_force_mn: f64,
    /// Intersecting triangle pairs by the independent check (0 when the sheets stay apart).
    pub intersecting_pairs: usize,
    /// Least clearance between the sheets' facing material surfaces: the least mid-surface
    /// distance from an upper-strip vertex to the lower strip, minus h (mm; `None` for one
    /// sheet).
    pub min_gap_mm: Option<f64>,
    /// What the barrier did (`None` for one sheet).
    pub contact: Option<ContactReport>,
    /// The Newton solve.
    pub newton: NewtonReport,
    /// Wall time of the solve (s).
    pub wall_s: f64,
}

/// Why the scene could not be solved.
#[derive(Debug, thiserror::Error)]
pub enum StackError {
    /// The scene is invalid.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// The linear solver could not be set up.
    #[error("linear solver: {0}")]
    Linear(#[from] LinearError),
    /// Newton failed.
    #[error("{0}")]
    Newton(#[from] NewtonError),
    /// A parameter is out of range.
    #[error("{0}")]
    Invalid(String),
}

/// Presses the scene of `spec` and returns its equilibrium.
pub fn press_stack(spec: &StackSpec) -> Result<StackResult, StackError> {
    if !(spec.sheets == 1 || spec.sheets == 2) {
        return Err(StackError::Invalid(format!(
            "sheets must be 1 or 2 (got {})",
            spec.sheets
        )));
    }
    if !(spec.pressure_kpa.is_finite() && spec.pressure_kpa >= 0.0) {
        return Err(StackError::Invalid(format!(
            "pressure_kpa must be finite and ≥ 0 (got {})",
            spec.pressure_kpa
        )));
    }
    spec.contact.validate().map_err(StackError::Invalid)?;
    let design: Design = serde_json::from_value(serde_json::json!({
        "kind": "uniform",
        "domain": {"strip": {"length_mm": spec.length_mm, "width_mm": spec.width_mm}},
        "layer": {"thickness_mm": spec.thickness_mm, "youngs_kpa": spec.youngs_kpa,
                  "poisson": spec.poisson},
        "kappa0_per_mm": 0.0,
        "mesh": {"edge_mm": spec.edge_mm},
    }))
    .map_err(|e| StackError::Invalid(format!("strip design: {e}")))?;
    let scene = Scene::new(&design)?;
    let one = scene.shell_at(0.0)?;
    let nv = scene.mesh.vertices.len();
    let n = spec.sheets;
    let h = spec.thickness_mm;

    // The sheets' references are set apart in y so that no pair between them counts as
    // near in the flat reference (the barrier's offset cap): the rest state of a sheet does
    // not depend on where its reference lies.
    let apart = 2.0 * spec.width_mm + 10.0 * h;
    let mut mesh = TriMesh {
        vertices: Vec::with_capacity(n * nv),
        faces: Vec::with_capacity(n * scene.mesh.faces.len()),
    };
    for s in 0..n {
        mesh.vertices.extend(
            scene
                .mesh
                .vertices
                .iter()
                .map(|p| [p[0], p[1] + s as f64 * apart]),
        );
        mesh.faces
            .extend(scene.mesh.faces.iter().map(|f| f.map(|v| v + s * nv)));
    }
    let topology = repeated(&scene.topology, nv, scene.mesh.faces.len(), n);
    let quads = (0..n).flat_map(|_| one.quads.iter().cloned()).collect();
    let mut shell = Shell::new(&mesh, &topology, quads);
    shell.thickness = (0..n).flat_map(|_| one.thickness.iter().copied()).collect();

    // The state: sheet s lies at height s·(h + d̂/2), its x and y those of the strip.
    let contact = ContactState::new(&shell, spec.contact.clone());
    let dhat = contact.report.dhat_mm;
    let lift = h + 0.5 * dhat;
    let mut x = shell.flat_state();
    for s in 0..n {
        for v in 0..nv {
            let g = s * nv + v;
            x[3 * g + 1] = scene.mesh.vertices[v][1];
            x[3 * g + 2] = s as f64 * lift;
        }
    }
    let start_z: Vec<f64> = (0..n).map(|s| s as f64 * lift).collect();

    // The load: p times a third of each incident face's area, on the upper sheet.
    let mut load = vec![0.0; 3 * mesh.vertices.len()];
    let top = (n - 1) * nv;
    for f in &scene.mesh.faces {
        let p = f.map(|v| scene.mesh.vertices[v]);
        let area = 0.5
            * ((p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]))
                .abs();
        for &v in f {
            load[3 * (top + v) + 2] -= spec.pressure_kpa * area / 3.0;
        }
    }
    let load_mn = -load.iter().sum::<f64>();
    shell.load = load;

    // Pins: per sheet x and y of the mid-span centre vertex and y of the centre-line end
    // vertex (its in-plane rigid motions); z of the lower sheet's end lines (the supports).
    let (x0, x1) = scene
        .mesh
        .vertices
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p[0]), b.max(p[0]))
        });
    let tol = 1e-9 * (x1 - x0);
    let end_centre = (0..nv)
        .filter(|&v| (scene.mesh.vertices[v][0] - x1).abs() < tol)
        .min_by(|&a, &b| {
            scene.mesh.vertices[a][1]
                .abs()
                .total_cmp(&scene.mesh.vertices[b][1].abs())
        })
        .ok_or_else(|| StackError::Invalid("the strip mesh has no end vertex".into()))?;
    let c = scene.center_vertex;
    let mut pinned = Vec::new();
    for s in 0..n {
        let o = s * nv;
        pinned.extend([3 * (o + c), 3 * (o + c) + 1, 3 * (o + end_centre) + 1]);
    }
    let supports: Vec<usize> = (0..nv)
        .filter(|&v| {
            let px = scene.mesh.vertices[v][0];
            (px - x0).abs() < tol || (px - x1).abs() < tol
        })
        .map(|v| 3 * v + 2)
        .collect();
    pinned.extend(&supports);
    pinned.sort_unstable();

    let settings = NewtonSettings {
        max_iterations: 200,
        ..NewtonSettings::default()
    };
    let mut newton = NewtonSolver::new(&shell, &pinned, settings)?;
    if n == 2 {
        newton.set_contact(Some(contact));
    }
    let t0 = Instant::now();
    let g_ref = Some(load_mn.max(f64::MIN_POSITIVE));
    let report = newton.solve(&shell, &mut x, g_ref)?;
    let wall_s = t0.elapsed().as_secs_f64();

    let deflection_mm = (0..n)
        .map(|s| start_z[s] - x[3 * (s * nv + c) + 2])
        .collect();
    // Reactions: the gradient of the energy at the support DOFs, the barrier's included
    // (it acts on the lower sheet too), and the load's (a support vertex carries its share).
    let mut grad = vec![0.0; shell.n_dofs()];
    shell
        .evaluate(&x, &mut grad, None)
        .map_err(NewtonError::Shell)?;
    let mut contact_grad = vec![0.0; shell.n_dofs()];
    let contact = match newton.contact_state() {
        Some(state) => {
            let mut state = state.clone();
            state
                .update_active(&x, false)
                .map_err(|p| NewtonError::Penetration {
                    iteration: report.iterations,
                    clearance: p.clearance,
                })?;
            for (pair, d) in state.derivatives(&x, false) {
                for l in 0..12 {
                    contact_grad[3 * pair.vertices[l / 3] + l % 3] += d.grad[l];
                }
            }
            Some(state.report.clone())
        }
        None => None,
    };
    let support_reaction_mn = supports
        .iter()
        .map(|&g| grad[g] + contact_grad[g])
        .sum::<f64>();
    let contact_force_mn = if n == 2 {
        -(0..nv)
            .map(|v| contact_grad[3 * (top + v) + 2])
            .sum::<f64>()
    } else {
        0.0
    };

    let positions: Vec<[f64; 3]> = (0..mesh.vertices.len())
        .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
        .collect();
    let intersecting_pairs =
        kiri_mesh::self_intersections(&positions, &shell.faces, &shell.reference)
            .intersecting_pairs;
    let min_gap_mm = (n == 2).then(|| {
        let lower = &positions[..nv];
        let lower_faces = &scene.mesh.faces;
        positions[nv..]
            .iter()
            .map(|p| {
                lower_faces
                    .iter()
                    .map(|f| {
                        points_distance(
                            PairKind::PointTriangle,
                            &[p, &lower[f[0]], &lower[f[1]], &lower[f[2]]]
                                .map(|q| Vector3::new(q[0], q[1], q[2])),
                        )
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(f64::INFINITY, f64::min)
            - h
    });
    let inertia = spec.youngs_kpa * spec.width_mm * h.powi(3) / 12.0;
    let beam_deflection_mm =
        5.0 * spec.pressure_kpa * spec.width_mm * spec.length_mm.powi(4) / (384.0 * inertia);
    Ok(StackResult {
        spec: spec.clone(),
        faces: shell.faces.len(),
        deflection_mm,
        beam_deflection_mm,
        load_mn,
        support_reaction_mn,
        contact_force_mn,
        intersecting_pairs,
        min_gap_mm,
        contact,
        newton: report,
        wall_s,
    })
}

/// The topology of `n` copies of a mesh (`nv` vertices, `nf` faces each), copy `s`'s
/// vertices, faces and edges numbered after those of copies `0..s`. Its boundary loop is
/// the first copy's.
fn repeated(topo: &Topology, nv: usize, nf: usize, n: usize) -> Topology {
    let ne = topo.edges.len();
    let shift = |o: Option<usize>, by: usize| o.map(|i| i + by);
    let mut t = Topology {
        edges: Vec::with_capacity(n * ne),
        edge_faces: Vec::with_capacity(n * ne),
        face_edges: Vec::with_capacity(n * nf),
        face_edge_sign: Vec::with_capacity(n * nf),
        face_neighbors: Vec::with_capacity(n * nf),
        face_opposite: Vec::with_capacity(n * nf),
        boundary_loop: topo.boundary_loop.clone(),
    };
    for s in 0..n {
        let (v, f, e) = (s * nv, s * nf, s * ne);
        t.edges.extend(topo.edges.iter().map(|x| x.map(|i| i + v)));
        t.edge_faces
            .extend(topo.edge_faces.iter().map(|x| x.map(|o| shift(o, f))));
        t.face_edges
            .extend(topo.face_edges.iter().map(|x| x.map(|i| i + e)));
        t.face_edge_sign.extend(topo.face_edge_sign.iter().copied());
        t.face_neighbors
            .extend(topo.face_neighbors.iter().map(|x| x.map(|o| shift(o, f))));
        t.face_opposite
            .extend(topo.face_opposite.iter().map(|x| x.map(|o| shift(o, v))));
    }
    t
}
