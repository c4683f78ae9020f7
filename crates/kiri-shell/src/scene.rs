//! A design turned into something to solve: the mesh, its topology, the per-face layer
//! fields (top-layer coverage), the rigid pins, and the shell's rest state at any value
//! of the load parameter (λ for a bilayer, κ0 for a uniform layer).
//!
//! Thickness convention (docs/model.md): thicknesses in a design are natural (unstretched).
//! The reference surface is the bonded interface; the prestretched layer occupies its
//! natural thickness over λ² (incompressible, stretched equibiaxially by λ) on its side,
//! the unstretched layer its natural thickness on the other. Energy is per unit reference
//! volume. For a uniform layer the reference surface is its mid-plane.

use kiri_mesh::{cyclic_disc_mesh, disc_mesh, strip_mesh, Topology, TriMesh, WedgeCuts};

use crate::design::{Design, Domain, PrestrainLaw, Stretched};
use crate::energy::face_law::{FaceLaw, MaterialLaw};
use crate::energy::layer_law::LayerLaw;
use crate::energy::shell::Shell;
use crate::solve::rigid::rigid_pins;

/// Everything about a design that does not change with the load parameter.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The design.
    pub design: Design,
    /// The reference mesh (mm).
    pub mesh: TriMesh,
    /// Its topology.
    pub topology: Topology,
    /// Per-face coverage of the cut layer (1 = present, 0 = removed).
    pub coverage: Vec<f64>,
    /// The vertex used as the anchor (disc centre; strip mid-point of the centre line).
    pub center_vertex: usize,
    /// Outer boundary vertices in order (the rim for a disc).
    pub rim: Vec<usize>,
    /// The six pinned DOFs removing rigid motions.
    pub pins: [usize; 6],
    /// Characteristic size: disc radius or strip length (mm).
    pub size_mm: f64,
    /// The domain is a disc (centre and rim metrics apply), not a strip.
    pub is_disc: bool,
}

/// Why a scene could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// Mesh generation failed.
    #[error("mesh: {0}")]
    Mesh(#[from] kiri_mesh::MeshError),
    /// The design is inconsistent.
    #[error("{0}")]
    Design(String),
    /// A face of the reference mesh is degenerate.
    #[error("reference face {0} is degenerate")]
    DegenerateFace(usize),
}

impl Scene {
    /// Meshes the design's domain and prepares the layer fields.
    pub fn new(design: &Design) -> Result<Scene, SceneError> {
        design
            .validate()
            .map_err(|e| SceneError::Design(e.to_string()))?;
        let edge = design.mesh().edge_mm;
        let is_disc = !matches!(
            design,
            Design::Uniform(crate::design::UniformDesign {
                domain: Domain::Strip { .. },
                ..
            })
        );
        let (mesh, coverage, center_vertex, rim, size) = match design {
            Design::Bilayer(b) => {
                let cuts = b
                    .pattern
                    .gap()
                    .map_err(SceneError::Design)?
                    .map(|gap| WedgeCuts {
                        count: b.pattern.n_c,
                        gap_rad: gap,
                        inner_ratio: b.pattern.inner_ratio,
                        phase_rad: b.pattern.phase_rad,
                    });
                let d = disc_mesh(b.radius_mm, edge, cuts.as_ref())?;
                (d.mesh, d.top_coverage, d.center_vertex, d.rim, b.radius_mm)
            }
            Design::Uniform(u) => match u.domain {
                Domain::Disc { radius_mm } => {
                    let d = disc_mesh(radius_mm, edge, None)?;
                    let cov = vec![1.0; d.mesh.faces.len()];
                    (d.mesh, cov, d.center_vertex, d.rim, radius_mm)
                }
                Domain::Strip {
                    length_mm,
                    width_mm,
                } => {
                    let m = strip_mesh(length_mm, width_mm, edge)?;
                    let target = [0.5 * length_mm, 0.0];
                    let center = nearest(&m.vertices, target);
                    let cov = vec![1.0; m.faces.len()];
                    (m, cov, center, Vec::new(), length_mm)
                }
            },
        };
        Self::assemble(design, mesh, coverage, center_vertex, rim, size, is_disc)
    }

    /// The scene of a bilayer or uniform disc `design` on an n-fold cyclically symmetric
    /// mesh ([`kiri_mesh::cyclic_disc_mesh`], `sectors` copies of one sector; a cut design
    /// needs `sectors` = its cut count), with the mesh's sector map. The same physics as
    /// [`Scene::new`] on a different (symmetric) mesh of the same domain.
    pub fn cyclic(
        design: &Design,
        sectors: usize,
    ) -> Result<(Scene, kiri_mesh::CyclicDiscMesh), SceneError> {
        design
            .validate()
            .map_err(|e| SceneError::Design(e.to_string()))?;
        let edge = design.mesh().edge_mm;
        let (radius, cuts) = match design {
            Design::Bilayer(b) => (
                b.radius_mm,
                b.pattern
                    .gap()
                    .map_err(SceneError::Design)?
                    .map(|gap| WedgeCuts {
                        count: b.pattern.n_c,
                        gap_rad: gap,
                        inner_ratio: b.pattern.inner_ratio,
                        phase_rad: b.pattern.phase_rad,
                    }),
            ),
            Design::Uniform(u) => match u.domain {
                Domain::Disc { radius_mm } => (radius_mm, None),
                Domain::Strip { .. } => {
                    return Err(SceneError::Design(
                        "a strip has no cyclic symmetry (disc designs only)".into(),
                    ))
                }
            },
        };
        let cyclic = cyclic_disc_mesh(radius, edge, cuts.as_ref(), sectors)?;
        let d = cyclic.disc.clone();
        let scene = Self::assemble(
            design,
            d.mesh,
            d.top_coverage,
            d.center_vertex,
            d.rim,
            radius,
            true,
        )?;
        Ok((scene, cyclic))
    }

    fn assemble(
        design: &Design,
        mesh: TriMesh,
        coverage: Vec<f64>,
        center_vertex: usize,
        rim: Vec<usize>,
        size: f64,
        is_disc: bool,
    ) -> Result<Scene, SceneError> {
        let topology = Topology::new(&mesh)?;
        let rim = if rim.is_empty() {
            topology.boundary_loop.clone()
        } else {
            rim
        };
        let pins = rigid_pins(&mesh.vertices, center_vertex)
            .ok_or_else(|| SceneError::Design("mesh too degenerate to pin rigid motions".into()))?;
        Ok(Scene {
            design: design.clone(),
            mesh,
            topology,
            coverage,
            center_vertex,
            rim,
            pins,
            size_mm: size,
            is_disc,
        })
    }

    /// The layer laws of the scene at load parameter `param`: `(law, is_cut_layer)`.
    pub fn layer_laws(&self, param: f64) -> Vec<(LayerLaw, bool)> {
        layer_laws(&self.design, param)
    }

    /// Squared reference edge lengths of face `f`, edge `j` opposite local vertex `j` (mm²).
    pub fn reference_l2(&self, f: usize) -> [f64; 3] {
        let p = self.mesh.faces[f].map(|v| self.mesh.vertices[v]);
        [0, 1, 2].map(|j| {
            let (a, b) = (p[(j + 1) % 3], p[(j + 2) % 3]);
            (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
        })
    }

    /// The shell with its rest state at load parameter `param` (λ or κ0).
    pub fn shell_at(&self, param: f64) -> Result<Shell, SceneError> {
        self.shell_with_law(param, self.design.material_law())
    }

    /// The shell at `param` with the layers following `law` instead of the design's.
    pub fn shell_with_law(&self, param: f64, law: MaterialLaw) -> Result<Shell, SceneError> {
        let laws = self.layer_laws(param);
        let mut quads = Vec::with_capacity(self.mesh.faces.len());
        for f in 0..self.mesh.faces.len() {
            let l2 = self.reference_l2(f);
            let layers: Vec<(LayerLaw, f64)> = laws
                .iter()
                .map(|(law, cut)| (*law, if *cut { self.coverage[f] } else { 1.0 }))
                .collect();
            quads.push(FaceLaw::new(law, l2, &layers).ok_or(SceneError::DegenerateFace(f))?);
        }
        let mut shell = Shell::new(&self.mesh, &self.topology, quads);
        shell.thickness = self.face_thickness(param);
        Ok(shell)
    }

    /// Per face: the laminate thickness (mm) at load parameter `param`, each layer's extent
    /// through the reference surface weighted by its coverage of the face (the prestretched
    /// layer at its natural thickness over λ², the cut layer only where present).
    pub fn face_thickness(&self, param: f64) -> Vec<f64> {
        let laws = self.layer_laws(param);
        (0..self.mesh.faces.len())
            .map(|f| {
                laws.iter()
                    .map(|(law, cut)| (law.z1 - law.z0) * if *cut { self.coverage[f] } else { 1.0 })
                    .sum()
            })
            .collect()
    }
}

/// The layer laws of `design` at load parameter `param` (λ or κ0): `(law, is_cut_layer)`,
/// thicknesses through the reference surface in mm (the prestretched layer at its natural
/// thickness over λ²). No mesh is needed: the reduced models use the same laws.
pub fn layer_laws(design: &Design, param: f64) -> Vec<(LayerLaw, bool)> {
    match design {
        Design::Bilayer(b) => {
            let (bottom, top, stretched) = b.layers.resolve().expect("validated");
            let lam = param;
            let (p, q) = match b.prestrain_law {
                PrestrainLaw::Exact => (lam * lam, 0.5 * (lam * lam - 1.0)),
                PrestrainLaw::Linear => (1.0, lam - 1.0),
            };
            let thin = lam * lam;
            match stretched {
                Stretched::Bottom => vec![
                    (
                        LayerLaw::new(
                            bottom.youngs_kpa,
                            bottom.poisson,
                            -bottom.thickness_mm / thin,
                            0.0,
                            p,
                            q,
                            0.0,
                        ),
                        false,
                    ),
                    (
                        LayerLaw::new(
                            top.youngs_kpa,
                            top.poisson,
                            0.0,
                            top.thickness_mm,
                            1.0,
                            0.0,
                            0.0,
                        ),
                        true,
                    ),
                ],
                Stretched::Top => vec![
                    (
                        LayerLaw::new(
                            bottom.youngs_kpa,
                            bottom.poisson,
                            -bottom.thickness_mm,
                            0.0,
                            1.0,
                            0.0,
                            0.0,
                        ),
                        true,
                    ),
                    (
                        LayerLaw::new(
                            top.youngs_kpa,
                            top.poisson,
                            0.0,
                            top.thickness_mm / thin,
                            p,
                            q,
                            0.0,
                        ),
                        false,
                    ),
                ],
            }
        }
        Design::Uniform(u) => {
            let h = u.layer.thickness_mm;
            vec![(
                LayerLaw::new(
                    u.layer.youngs_kpa,
                    u.layer.poisson,
                    -0.5 * h,
                    0.5 * h,
                    1.0,
                    0.0,
                    -param,
                ),
                false,
            )]
        }
    }
}

fn nearest(points: &[[f64; 2]], target: [f64; 2]) -> usize {
    let d = |p: &[f64; 2]| (p[0] - target[0]).powi(2) + (p[1] - target[1]).powi(2);
    (0..points.len())
        .min_by(|&a, &b| d(&points[a]).total_cmp(&d(&points[b])).then(a.cmp(&b)))
        .unwrap_or(0)
}
