//! The design file (JSON): what composite to simulate. Two scene kinds:
//!
//! - `"bilayer"`: a prestretched layer bonded to an unstretched, possibly cut layer;
//! - `"uniform"`: one layer with isotropic natural curvature κ0 (the closed-form checks).
//!
//! Units: mm, kPa, rad, 1/mm. The schema, with examples, is in docs/formats.md.

/// Largest prestretch λ a bilayer design may ask for: the model's range.
pub const LAMBDA_LIMIT: f64 = 3.0;

pub mod material;
pub mod overrides;
pub mod pattern;
pub mod size;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use material::{paper_vhb, LayerSpec};
pub use overrides::Overrides;
pub use pattern::Pattern;

pub use crate::energy::face_law::MaterialLaw;
use crate::solve::continuation::ContinuationSettings;
use crate::solve::newton::NewtonSettings;

/// A design file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Design {
    /// Prestretched bilayer disc with an optional kirigami pattern.
    Bilayer(BilayerDesign),
    /// One layer with isotropic natural curvature (disc or strip).
    Uniform(UniformDesign),
}

/// How the prestretch enters the stretched layer's rest state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PrestrainLaw {
    /// Rest metric `ā/λ²` (finite strain, default).
    #[default]
    Exact,
    /// The paper's linearised prestrain `S = −(λ − 1) I`.
    Linear,
}

/// Which layer was prestretched in the rig (the other one carries the cuts).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Stretched {
    /// The bottom layer (the paper's set-up).
    #[default]
    Bottom,
    /// The top layer.
    Top,
}

/// The two layers: a named preset or explicit values. Deserialized by hand (not as an
/// untagged enum) so that an unknown or misspelt key in explicit layers is an error naming
/// that key.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum Layers {
    /// A preset name (`"paper-vhb"`).
    Preset(String),
    /// Explicit layers.
    Explicit {
        /// Bottom layer (z < 0 in the reference).
        bottom: LayerSpec,
        /// Top layer (z > 0).
        top: LayerSpec,
        /// Which layer is prestretched [bottom].
        prestretched: Stretched,
    },
}

/// Explicit layers as written in a design file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExplicitLayers {
    bottom: LayerSpec,
    top: LayerSpec,
    #[serde(default)]
    prestretched: Stretched,
}

impl<'de> Deserialize<'de> for Layers {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Layers, D::Error> {
        struct LayersVisitor;
        impl<'de> serde::de::Visitor<'de> for LayersVisitor {
            type Value = Layers;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a layers preset name (\"paper-vhb\") or an object with \"bottom\", \"top\" \
                     and optionally \"prestretched\"",
                )
            }
            fn visit_str<E: serde::de::Error>(self, name: &str) -> Result<Layers, E> {
                Ok(Layers::Preset(name.to_string()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Layers, A::Error> {
                let e =
                    ExplicitLayers::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                        .map_err(|e| serde::de::Error::custom(format!("layers: {e}")))?;
                Ok(Layers::Explicit {
                    bottom: e.bottom,
                    top: e.top,
                    prestretched: e.prestretched,
                })
            }
        }
        deserializer.deserialize_any(LayersVisitor)
    }
}

impl Layers {
    /// `(bottom, top, which is prestretched)`.
    pub fn resolve(&self) -> Result<(LayerSpec, LayerSpec, Stretched), String> {
        let (b, t, s) = match self {
            Layers::Preset(name) => match name.as_str() {
                "paper-vhb" => {
                    let (b, t) = paper_vhb();
                    (b, t, Stretched::Bottom)
                }
                other => {
                    return Err(format!(
                        "unknown layers preset '{other}' (known: {})",
                        material::PRESETS.join(", ")
                    ))
                }
            },
            Layers::Explicit {
                bottom,
                top,
                prestretched,
            } => (*bottom, *top, *prestretched),
        };
        b.validate("layers.bottom")?;
        t.validate("layers.top")?;
        Ok((b, t, s))
    }
}

/// Mesh size control.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Target edge length (mm).
    pub edge_mm: f64,
}

impl Default for MeshSpec {
    fn default() -> Self {
        MeshSpec { edge_mm: 1.0 }
    }
}

/// Solver settings that a design may override.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverSpec {
    /// Newton settings.
    pub newton: NewtonSettings,
    /// Continuation settings.
    pub continuation: ContinuationSettings,
    /// Mesh sequencing (coarse-mesh initial guess).
    pub sequencing: SequencingSettings,
    /// Self-contact (IPC barrier and CCD; off by default).
    pub contact: crate::solve::contact::ContactSettings,
}

impl SolverSpec {
    /// Checks every setting is finite and in its range; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        let open_unit = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 && v < 1.0 {
                Ok(())
            } else {
                Err(format!("solver.{name} must lie in (0, 1) (got {v})"))
            }
        };
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("solver.{name} must be > 0 (got {v})"))
            }
        };
        let at_least_one = |name: &str, v: usize| {
            if v >= 1 {
                Ok(())
            } else {
                Err(format!("solver.{name} must be ≥ 1 (got {v})"))
            }
        };
        self.contact.validate()?;
        let n = &self.newton;
        open_unit("newton.rel_tol", n.rel_tol)?;
        open_unit("newton.armijo", n.armijo)?;
        at_least_one("newton.max_iterations", n.max_iterations)?;
        let c = &self.continuation;
        if let Some(s) = c.max_step {
            positive("continuation.max_step", s)?;
        }
        positive("continuation.min_step", c.min_step)?;
        if !(c.growth.is_finite() && c.growth >= 1.0) {
            return Err(format!(
                "solver.continuation.growth must be ≥ 1 (got {})",
                c.growth
            ));
        }
        at_least_one("continuation.step_iterations", c.step_iterations)?;
        at_least_one("continuation.jump_after_failures", c.jump_after_failures)?;
        at_least_one("continuation.jump_iterations", c.jump_iterations)?;
        let q = &self.sequencing;
        if !(q.ratio.is_finite() && q.ratio > 1.0) {
            return Err(format!(
                "solver.sequencing.ratio must be > 1 (got {})",
                q.ratio
            ));
        }
        positive("sequencing.wide_ratio", q.wide_ratio)?;
        open_unit("sequencing.coarse_rel_tol", q.coarse_rel_tol)?;
        positive("sequencing.max_edge_per_gap", q.max_edge_per_gap)?;
        Ok(())
    }
}

/// Mesh sequencing: solve on a mesh `wide_ratio` or `ratio` times coarser first
/// (recursively) and start the fine Newton solve from its interpolated equilibrium; if the
/// coarse solve or the fine solve from it fails, the next level in that order, then
/// continuation from the flat state.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SequencingSettings {
    /// On or off [true].
    pub enabled: bool,
    /// Only meshes with at least this many faces are sequenced [1500]: with `ratio` 2 the
    /// coarsest level then has at least about 375 faces.
    pub min_faces: usize,
    /// Edge-length ratio between levels [2].
    pub ratio: f64,
    /// Edge-length ratio tried before `ratio` [4]: it skips a level, and is used when the
    /// coarser mesh keeps at least `min_coarse_faces` faces (estimated as this mesh's faces
    /// over the ratio squared) and still resolves the gaps: one coarse level then gives the
    /// fine solve as good a start as two. No wide step when it is not above `ratio`.
    pub wide_ratio: f64,
    /// Least faces (estimated) of a coarser mesh reached by a `wide_ratio` step [400]: a
    /// coarser start costs the fine mesh more Newton iterations than it saves.
    pub min_coarse_faces: usize,
    /// Relax the fine mesh's director angles (positions held) before its first full Newton
    /// iteration [true].
    pub relax_directors: bool,
    /// Relative gradient tolerance of the coarser levels' solves [1e-5]: they only supply a
    /// starting point; the finest level is always solved to the Newton tolerance.
    pub coarse_rel_tol: f64,
    /// A cut design's coarser level is solved only if its edge length is at most this many
    /// times the narrowest gap width r̄·R·dθ [2]: coarser, the soft bare strips along the
    /// gaps are under-resolved and the coarse equilibrium can lie on another branch.
    pub max_edge_per_gap: f64,
}

impl Default for SequencingSettings {
    fn default() -> Self {
        SequencingSettings {
            enabled: true,
            min_faces: 1500,
            ratio: 2.0,
            wide_ratio: 4.0,
            min_coarse_faces: 400,
            relax_directors: true,
            coarse_rel_tol: 1e-5,
            max_edge_per_gap: 2.0,
        }
    }
}

/// A prestretched bilayer disc.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BilayerDesign {
    /// Disc radius R (mm).
    pub radius_mm: f64,
    /// The layers.
    pub layers: Layers,
    /// Kirigami pattern of the unstretched layer [uncut].
    #[serde(default = "Pattern::uncut")]
    pub pattern: Pattern,
    /// Equibiaxial prestretch λ ≥ 1.
    pub lambda: f64,
    /// Prestrain law [exact].
    #[serde(default)]
    pub prestrain_law: PrestrainLaw,
    /// Layer material law [neo_hookean]: `neo_hookean` or `stvk` (St Venant–Kirchhoff).
    #[serde(default)]
    pub material_law: MaterialLaw,
    /// Mesh size.
    #[serde(default)]
    pub mesh: MeshSpec,
    /// Solver overrides.
    #[serde(default)]
    pub solver: SolverSpec,
    /// What `kiri-design design` found for this design (target, distances, stability);
    /// carried along and ignored by the solver.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub result: Option<serde_json::Value>,
}

/// The domain of a uniform scene.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Domain {
    /// A disc of radius R (mm).
    Disc {
        /// Radius (mm).
        radius_mm: f64,
    },
    /// A strip `[0, L] × [−w/2, w/2]` (mm).
    Strip {
        /// Length L (mm).
        length_mm: f64,
        /// Width w (mm).
        width_mm: f64,
    },
}

/// One layer with isotropic natural curvature κ0 (rest second fundamental form κ0·ā).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UniformDesign {
    /// Disc or strip.
    pub domain: Domain,
    /// The layer (its mid-plane is the reference surface).
    pub layer: LayerSpec,
    /// Natural curvature κ0 (1/mm).
    pub kappa0_per_mm: f64,
    /// Layer material law [neo_hookean].
    #[serde(default)]
    pub material_law: MaterialLaw,
    /// Mesh size.
    #[serde(default)]
    pub mesh: MeshSpec,
    /// Solver overrides.
    #[serde(default)]
    pub solver: SolverSpec,
}

/// Errors in a design.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// The file could not be read.
    #[error("cannot read design file {path}: {source}")]
    Read {
        /// Path.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The JSON does not match the schema.
    #[error("design file {path} is not a valid design: {message}")]
    Parse {
        /// Path.
        path: String,
        /// Cause.
        message: String,
    },
    /// A value is out of range.
    #[error("invalid design: {0}")]
    Invalid(String),
}

impl Design {
    /// Reads and validates a design file.
    pub fn load(path: &Path) -> Result<Design, DesignError> {
        let text = std::fs::read_to_string(path).map_err(|source| DesignError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Design::parse(&text, &path.display().to_string())
    }

    /// Parses and validates the JSON text of a design file, as [`Design::load`] does after
    /// reading it; `path` labels the errors. Never panics, whatever the text.
    pub fn parse(text: &str, path: &str) -> Result<Design, DesignError> {
        let design: Design = serde_json::from_str(text).map_err(|e| DesignError::Parse {
            path: path.to_string(),
            message: e.to_string(),
        })?;
        design.validate()?;
        Ok(design)
    }

    /// Checks every value is finite and physically possible.
    pub fn validate(&self) -> Result<(), DesignError> {
        let inv = DesignError::Invalid;
        let edge = self.mesh().edge_mm;
        if !(edge.is_finite() && edge > 0.0) {
            return Err(inv(format!("mesh.edge_mm must be > 0 (got {edge})")));
        }
        self.solver().validate().map_err(inv)?;
        match self {
            Design::Bilayer(b) => {
                if !(b.radius_mm.is_finite() && b.radius_mm > 0.0) {
                    return Err(inv(format!("radius_mm must be > 0 (got {})", b.radius_mm)));
                }
                if !(b.lambda.is_finite() && b.lambda >= 1.0) {
                    return Err(inv(format!(
                        "lambda must be a finite prestretch ≥ 1 (got {})",
                        b.lambda
                    )));
                }
                if b.lambda > LAMBDA_LIMIT {
                    return Err(inv(format!(
                        "lambda = {} is beyond the model's range (≤ {LAMBDA_LIMIT})",
                        b.lambda
                    )));
                }
                b.layers.resolve().map_err(inv)?;
                b.pattern.gap().map_err(inv)?;
            }
            Design::Uniform(u) => {
                u.layer.validate("layer").map_err(inv)?;
                if !u.kappa0_per_mm.is_finite() {
                    return Err(inv("kappa0_per_mm must be finite".into()));
                }
                match u.domain {
                    Domain::Disc { radius_mm } => {
                        if !(radius_mm.is_finite() && radius_mm > 0.0) {
                            return Err(inv(format!(
                                "domain.disc.radius_mm must be > 0 (got {radius_mm})"
                            )));
                        }
                    }
                    Domain::Strip {
                        length_mm,
                        width_mm,
                    } => {
                        if !(length_mm.is_finite()
                            && length_mm > 0.0
                            && width_mm.is_finite()
                            && width_mm > 0.0)
                        {
                            return Err(inv(
                                "domain.strip: length_mm and width_mm must be > 0".into()
                            ));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// The layers' material law.
    pub fn material_law(&self) -> MaterialLaw {
        match self {
            Design::Bilayer(b) => b.material_law,
            Design::Uniform(u) => u.material_law,
        }
    }

    /// Sets the layers' material law.
    pub fn set_material_law(&mut self, law: MaterialLaw) {
        match self {
            Design::Bilayer(b) => b.material_law = law,
            Design::Uniform(u) => u.material_law = law,
        }
    }

    /// Narrowest gap width of the kirigami pattern, r̄·R·dθ (mm, at the gaps' inner ends);
    /// `None` for uncut and uniform designs.
    pub fn narrowest_gap_mm(&self) -> Option<f64> {
        match self {
            Design::Bilayer(b) => {
                let dtheta = b.pattern.gap().ok()??;
                Some(b.pattern.inner_ratio * b.radius_mm * dtheta)
            }
            Design::Uniform(_) => None,
        }
    }

    /// Mesh settings.
    pub fn mesh(&self) -> MeshSpec {
        match self {
            Design::Bilayer(b) => b.mesh,
            Design::Uniform(u) => u.mesh,
        }
    }

    /// Mutable mesh settings.
    pub fn mesh_mut(&mut self) -> &mut MeshSpec {
        match self {
            Design::Bilayer(b) => &mut b.mesh,
            Design::Uniform(u) => &mut u.mesh,
        }
    }

    /// Solver settings.
    pub fn solver(&self) -> &SolverSpec {
        match self {
            Design::Bilayer(b) => &b.solver,
            Design::Uniform(u) => &u.solver,
        }
    }

    /// Mutable solver settings.
    pub fn solver_mut(&mut self) -> &mut SolverSpec {
        match self {
            Design::Bilayer(b) => &mut b.solver,
            Design::Uniform(u) => &mut u.solver,
        }
    }

    /// The load parameter's name: `"lambda"` or `"kappa0"`.
    pub fn param_name(&self) -> &'static str {
        match self {
            Design::Bilayer(_) => "lambda",
            Design::Uniform(_) => "kappa0",
        }
    }

    /// The load parameter's value (λ or κ0).
    pub fn param(&self) -> f64 {
        match self {
            Design::Bilayer(b) => b.lambda,
            Design::Uniform(u) => u.kappa0_per_mm,
        }
    }

    /// Sets the load parameter.
    pub fn set_param(&mut self, value: f64) {
        match self {
            Design::Bilayer(b) => b.lambda = value,
            Design::Uniform(u) => u.kappa0_per_mm = value,
        }
    }

    /// The value of the load parameter at which the flat disc is stress-free (1 or 0).
    pub fn param_rest(&self) -> f64 {
        match self {
            Design::Bilayer(_) => 1.0,
            Design::Uniform(_) => 0.0,
        }
    }

    /// Checks that the design is valid at every load value in `values` (λ in [1, 3] for a
    /// bilayer, any finite κ0 for a uniform layer: the rule [`Design::validate`] applies to
    /// the design's own load); the message names `option` (a command-line option such as
    /// `--to`) and the value.
    pub fn validate_loads(&self, option: &str, values: &[f64]) -> Result<(), String> {
        for &v in values {
            let mut d = self.clone();
            d.set_param(v);
            d.validate()
                .map_err(|e| format!("{option} {} = {v}: {e}", self.param_name()))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// r̄·R·dθ for a cut disc, from dθ or from α; none for uncut or uniform designs.
    #[test]
    fn narrowest_gap_is_the_inner_arc_of_a_gap() {
        let cut = |pattern: &str| -> Design {
            serde_json::from_str(&format!(
                r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1,
                    "pattern":{pattern}}}"#
            ))
            .unwrap()
        };
        let d = cut(r#"{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4}"#);
        assert!((d.narrowest_gap_mm().unwrap() - 0.8).abs() < 1e-12);
        let alpha = pattern::removed_fraction(10, 0.1, 0.4);
        let d = cut(&format!(
            r#"{{"n_c":10,"alpha":{alpha},"inner_ratio":0.4}}"#
        ));
        assert!((d.narrowest_gap_mm().unwrap() - 0.8).abs() < 1e-12);
        assert!(cut(r#"{"n_c":0}"#).narrowest_gap_mm().is_none());
        let u: Design = serde_json::from_str(
            r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
                "layer":{"thickness_mm":2.1,"youngs_kpa":300,"poisson":0.45},"kappa0_per_mm":0.025}"#,
        )
        .unwrap();
        assert!(u.narrowest_gap_mm().is_none());
    }

    /// Explicit layers: parsed with `prestretched` defaulting to the bottom layer; an unknown
    /// or misspelt key beside `bottom`/`top` or inside a layer is an error naming it.
    #[test]
    fn explicit_layers_reject_unknown_keys_by_name() {
        let parse = |layers: &str| -> Result<Design, String> {
            serde_json::from_str(&format!(
                r#"{{"kind":"bilayer","radius_mm":20,"lambda":1.1,"layers":{layers}}}"#
            ))
            .map_err(|e| e.to_string())
        };
        let layer = r#"{"thickness_mm":1.0,"youngs_kpa":100,"poisson":0.45}"#;
        let d = parse(&format!(r#"{{"bottom":{layer},"top":{layer}}}"#)).unwrap();
        let Design::Bilayer(b) = &d else { panic!() };
        let (_, _, s) = b.layers.resolve().unwrap();
        assert_eq!(s, Stretched::Bottom);
        let d = parse(&format!(
            r#"{{"bottom":{layer},"top":{layer},"prestretched":"top"}}"#
        ))
        .unwrap();
        let Design::Bilayer(b) = &d else { panic!() };
        assert_eq!(b.layers.resolve().unwrap().2, Stretched::Top);
        let e = parse(&format!(
            r#"{{"bottom":{layer},"top":{layer},"prestreched":"top"}}"#
        ))
        .unwrap_err();
        assert!(e.contains("layers") && e.contains("prestreched"), "{e}");
        let e = parse(&format!(
            r#"{{"bottom":{{"thickness_mm":1.0,"youngs_kpa":100,"poison":0.45}},"top":{layer}}}"#
        ))
        .unwrap_err();
        assert!(e.contains("poison"), "{e}");
        let e = parse(&format!(r#"{{"top":{layer}}}"#)).unwrap_err();
        assert!(e.contains("bottom"), "{e}");
        let e = parse("3").unwrap_err();
        assert!(e.contains("preset"), "{e}");
        // The preset still parses, and round-trips through serialization.
        let d = parse(r#""paper-vhb""#).unwrap();
        let again: Design = serde_json::from_str(&serde_json::to_string(&d).unwrap()).unwrap();
        let Design::Bilayer(b) = &again else { panic!() };
        assert!(matches!(&b.layers, Layers::Preset(n) if n == "paper-vhb"));
    }

    /// Solver settings out of range are rejected with the field's name.
    #[test]
    fn solver_settings_are_validated() {
        let with = |solver: &str| -> Result<(), String> {
            let d: Design = serde_json::from_str(&format!(
                r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1,
                    "solver":{solver}}}"#
            ))
            .map_err(|e| e.to_string())?;
            d.validate().map_err(|e| e.to_string())
        };
        with(r#"{"newton":{"rel_tol":1e-6},"continuation":{"max_step":0.05}}"#).unwrap();
        for (solver, field) in [
            (r#"{"newton":{"rel_tol":-1}}"#, "newton.rel_tol"),
            (r#"{"newton":{"rel_tol":1.5}}"#, "newton.rel_tol"),
            (r#"{"newton":{"armijo":0}}"#, "newton.armijo"),
            (
                r#"{"newton":{"max_iterations":0}}"#,
                "newton.max_iterations",
            ),
            (
                r#"{"continuation":{"max_step":0}}"#,
                "continuation.max_step",
            ),
            (
                r#"{"continuation":{"min_step":-1e-4}}"#,
                "continuation.min_step",
            ),
            (r#"{"continuation":{"growth":0.5}}"#, "continuation.growth"),
            (r#"{"sequencing":{"ratio":1}}"#, "sequencing.ratio"),
            (
                r#"{"sequencing":{"coarse_rel_tol":0}}"#,
                "sequencing.coarse_rel_tol",
            ),
            (r#"{"newton":{"rel_tl":1e-6}}"#, "rel_tl"),
        ] {
            let e = with(solver).unwrap_err();
            assert!(e.contains(field), "{solver}: {e}");
        }
    }

    /// Without `material_law`, both kinds get neo-Hookean layers (issue 21, defect 8:
    /// St Venant–Kirchhoff cups are too high at finite strain); `stvk` stays selectable.
    #[test]
    fn neo_hookean_is_the_default_law() {
        let bilayer = r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1}"#;
        let uniform = r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
            "layer":{"thickness_mm":2.1,"youngs_kpa":300,"poisson":0.45},"kappa0_per_mm":0.025}"#;
        for json in [bilayer, uniform] {
            let d: Design = serde_json::from_str(json).unwrap();
            assert_eq!(d.material_law(), MaterialLaw::NeoHookean);
            let explicit = json.replacen('{', r#"{"material_law":"stvk","#, 1);
            let d: Design = serde_json::from_str(&explicit).unwrap();
            assert_eq!(d.material_law(), MaterialLaw::Stvk);
        }
    }

    #[test]
    fn parses_both_kinds_and_rejects_bad_values() {
        let d: Design = serde_json::from_str(
            r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb",
                "pattern":{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4},"lambda":1.25}"#,
        )
        .unwrap();
        d.validate().unwrap();
        let u: Design = serde_json::from_str(
            r#"{"kind":"uniform","domain":{"disc":{"radius_mm":20}},
                "layer":{"thickness_mm":2.1,"youngs_kpa":300,"poisson":0.45},"kappa0_per_mm":0.025}"#,
        )
        .unwrap();
        u.validate().unwrap();
        let mut bad = d.clone();
        bad.set_param(0.9);
        assert!(bad.validate().unwrap_err().to_string().contains("lambda"));
        let mut bad = d.clone();
        bad.set_param(f64::NAN);
        assert!(bad.validate().is_err());
        let r: Result<Design, _> = serde_json::from_str(
            r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1,"typo":1}"#,
        );
        assert!(r.is_err());
        let r: Design = serde_json::from_str(
            r#"{"kind":"bilayer","radius_mm":20,"layers":"nope","lambda":1.1}"#,
        )
        .unwrap();
        assert!(r
            .validate()
            .unwrap_err()
            .to_string()
            .contains("unknown layers preset"));
    }
}
