//! The cases of the speed-vs-error benchmark: which designs, with which model options, on
//! which meshes. Every case is solved on a list of mesh edges, coarse to fine; the finest is
//! its reference.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use kiri_shell::analysis::prestretched_bilayer_curvature;
use kiri_shell::design::{paper_vhb, Design, Domain, MaterialLaw, PrestrainLaw};

/// The uniform disc of the closed-form checks (R = 20 mm, h = 2.1 mm, κ0 = 0.025/mm).
pub const UNIFORM_DISC: &str = "targets/designs/uniform-disc.json";
/// The paper's kirigami disc (paper-vhb, n_c = 10, r̄ = 0.4, dθ = 0.1).
pub const PAPER_KIRIGAMI: &str = "targets/designs/paper-kirigami.json";
/// The shipped hemisphere design (`results/hemisphere/design.json`) and its target.
pub const HEMISPHERE_DESIGN: &str = "results/hemisphere/design.json";
/// The target the hemisphere design was made for.
pub const HEMISPHERE_TARGET: &str = "targets/hemisphere.obj";

/// Which model a series runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesModel {
    /// The full discrete shell on the whole disc (`--model full`).
    Full,
    /// One sector of an n_c-fold disc with Bloch-wave stability (`--model sector`).
    Sector,
    /// The axisymmetric 1D shell of an uncut disc (`--model axisym`), with ⌈R / edge⌉
    /// meridian elements for a mesh edge.
    Axisym,
}

impl SeriesModel {
    /// The model's name, as `--model` spells it.
    pub fn name(self) -> &'static str {
        match self {
            SeriesModel::Full => "full",
            SeriesModel::Sector => "sector",
            SeriesModel::Axisym => "axisym",
        }
    }
}

/// One line of a case: a design with its model options.
#[derive(Clone)]
pub struct SeriesSpec {
    /// Short name of the options (table rows, legend).
    pub label: String,
    /// The design (its mesh edge is overridden per run).
    pub design: Design,
    /// The model that solves it.
    pub model: SeriesModel,
}

impl SeriesSpec {
    /// Disc radius of the design (mm; half the length of a strip), the scale of its shape
    /// errors.
    pub fn design_radius_mm(&self) -> f64 {
        design_radius_mm(&self.design)
    }
}

/// Disc radius of `design` (mm; half the length of a strip).
pub fn design_radius_mm(design: &Design) -> f64 {
    match design {
        Design::Bilayer(b) => b.radius_mm,
        Design::Uniform(u) => match u.domain {
            Domain::Disc { radius_mm } => radius_mm,
            Domain::Strip { length_mm, .. } => 0.5 * length_mm,
        },
    }
}

/// A case: the same object under several model options, over mesh edges.
#[derive(Clone)]
pub struct Case {
    /// Section title.
    pub title: String,
    /// Name in the summary table.
    pub short: String,
    /// The cup height is far enough from zero for its relative error to mean something.
    pub height_meaningful: bool,
    /// Why the case is there or what to watch, printed under the title.
    pub note: String,
    /// The options compared; the first is the default.
    pub series: Vec<SeriesSpec>,
    /// Mesh edges (mm), coarse to fine; the last is the reference mesh.
    pub edges_mm: Vec<f64>,
    /// Target surface whose two-way RMS distance each run reports (a design's figure of
    /// merit), if any.
    pub target: Option<PathBuf>,
    /// A closed-form cup height (mm) and its name, if the case has one.
    pub closed_form_height_mm: Option<(f64, String)>,
    /// Draw the case dashed in the picture (figures not to be trusted as they stand).
    pub dashed: bool,
}

fn load(root: &Path, rel: &str) -> Result<Design> {
    let path = root.join(rel);
    Design::load(&path).with_context(|| {
        format!("the speed-vs-error set reads {rel}; run it from the repository root")
    })
}

fn with_law(d: &Design, law: MaterialLaw) -> Design {
    let mut d = d.clone();
    d.set_material_law(law);
    d
}

fn with_prestrain(d: &Design, law: PrestrainLaw) -> Design {
    let mut d = d.clone();
    if let Design::Bilayer(b) = &mut d {
        b.prestrain_law = law;
    }
    d
}

fn with_lambda(d: &Design, lambda: f64) -> Design {
    let mut d = d.clone();
    d.set_param(lambda);
    d
}

/// Contact off altogether (`solver.contact.auto` false): a state that passes through itself
/// is kept and reported.
fn without_contact(d: &Design) -> Design {
    let mut d = d.clone();
    d.solver_mut().contact.enabled = false;
    d.solver_mut().contact.auto = false;
    d
}

fn series(label: &str, design: Design) -> SeriesSpec {
    reduced(label, design, SeriesModel::Full)
}

fn reduced(label: &str, design: Design, model: SeriesModel) -> SeriesSpec {
    SeriesSpec {
        label: label.into(),
        design,
        model,
    }
}

/// Timoshenko's cup height κR²/2 (mm) of the uncut paper-vhb disc of radius `radius` (mm)
/// at prestretch `lambda` (the closed form of docs/verification.md: mismatch 1 − 1/λ, the
/// stretched bottom layer thinned by λ²).
pub fn timoshenko_height_mm(lambda: f64, radius: f64) -> f64 {
    let (b, t) = paper_vhb();
    let kappa = prestretched_bilayer_curvature(&b, &t, lambda);
    0.5 * kappa * radius * radius
}

/// The uncut paper-vhb disc (R = 20 mm) at prestretch `lambda`.
fn uncut_disc(lambda: f64) -> Design {
    serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":{lambda}}}"#
    ))
    .expect("built-in design")
}

/// The full set, files read relative to `root` (the repository).
pub fn full(root: &Path) -> Result<Vec<Case>> {
    let forward = vec![2.0, 1.4, 1.0, 0.7, 0.5];
    let uniform = load(root, UNIFORM_DISC)?;
    let kirigami = load(root, PAPER_KIRIGAMI)?;
    let k105 = with_lambda(&kirigami, 1.05);
    let k115 = with_lambda(&kirigami, 1.15);
    let k125 = with_lambda(&kirigami, 1.25);
    let small = uncut_disc(1.001);
    let hemisphere = load(root, HEMISPHERE_DESIGN)?;
    Ok(vec![
        Case {
            short: "uncut disc λ 1.001".into(),
            height_meaningful: true,
            title: "Uncut paper-vhb disc, λ = 1.001 (closed form)".into(),
            note: "Small strain: Timoshenko's bimetal curvature gives the cup height to within \
                   the membrane correction (~0.1% at κR²/h ≈ 0.12). The H error against it \
                   is the model error plus the discretization error. The axisymmetric model \
                   (what `--model auto` runs on a stable uncut disc) has ⌈R / edge⌉ cubic \
                   Hermite elements on the meridian for each mesh edge (\"el.\" in the faces \
                   column)."
                .into(),
            series: vec![
                series("neo-Hookean", small.clone()),
                series("St Venant–Kirchhoff", with_law(&small, MaterialLaw::Stvk)),
                reduced(
                    "axisymmetric, neo-Hookean",
                    small.clone(),
                    SeriesModel::Axisym,
                ),
            ],
            edges_mm: vec![2.0, 1.4, 1.0, 0.7, 0.5],
            target: None,
            closed_form_height_mm: Some((timoshenko_height_mm(1.001, 20.0), "κR²/2".into())),
            dashed: false,
        },
        Case {
            short: "uniform disc".into(),
            height_meaningful: true,
            title: format!("Uniform disc ({UNIFORM_DISC}: R = 20 mm, h = 2.1 mm, κ0 = 0.025/mm)"),
            note: "κ0R²/h = 4.8: membrane stretching matters, so the shallow closed form κ0R²/2 = \
                   5 mm does not apply; the reference is the finest mesh."
                .into(),
            series: vec![
                series("neo-Hookean", uniform.clone()),
                series("St Venant–Kirchhoff", with_law(&uniform, MaterialLaw::Stvk)),
                reduced(
                    "axisymmetric, neo-Hookean",
                    uniform.clone(),
                    SeriesModel::Axisym,
                ),
            ],
            edges_mm: vec![2.0, 1.4, 1.0, 0.7, 0.5, 0.35],
            target: None,
            closed_form_height_mm: None,
            dashed: false,
        },
        Case {
            short: "kirigami λ 1.05 (symmetric)".into(),
            height_meaningful: true,
            title: format!(
                "Paper kirigami disc ({PAPER_KIRIGAMI}), λ = 1.05 — ten-fold symmetric state"
            ),
            note: "Below the loss of symmetry (λ_c ≈ 1.078) the released state is ten-fold \
                   symmetric, so the sector model (one sector on a cyclic mesh, Bloch-wave \
                   stability over every harmonic) represents it: the same state as the full \
                   disc at a fraction of the cost. (Past λ_c it follows the unstable symmetric \
                   branch, which is why it is not run at λ = 1.15.)"
                .into(),
            series: vec![
                series("full disc, neo-Hookean", k105.clone()),
                reduced("sector, neo-Hookean", k105, SeriesModel::Sector),
            ],
            edges_mm: vec![2.0, 1.4, 1.0, 0.7, 0.5],
            target: None,
            closed_form_height_mm: None,
            dashed: false,
        },
        Case {
            short: "kirigami λ 1.15".into(),
            height_meaningful: true,
            title: format!("Paper kirigami disc ({PAPER_KIRIGAMI}), λ = 1.15"),
            note: "A two-fold (k = 2) cup, no contact.".into(),
            series: vec![
                series("neo-Hookean, exact prestrain", k115.clone()),
                series(
                    "St Venant–Kirchhoff, exact prestrain",
                    with_law(&k115, MaterialLaw::Stvk),
                ),
                series(
                    "neo-Hookean, linear prestrain",
                    with_prestrain(&k115, PrestrainLaw::Linear),
                ),
            ],
            edges_mm: forward,
            target: None,
            closed_form_height_mm: None,
            dashed: false,
        },
        Case {
            short: "kirigami λ 1.25 (contact)".into(),
            height_meaningful: false,
            title: format!(
                "Paper kirigami disc ({PAPER_KIRIGAMI}), λ = 1.25 — self-contact regime"
            ),
            note: "The released state is a nearly flat three-fold saddle (H/R ≈ 0.001) whose \
                   petals touch: without contact it passes through itself on some meshes, and \
                   with contact (`auto`, the default) the barrier decides the shape. The cup \
                   height is near zero, so its relative error means little; read the RMS \
                   shape distance. Which state a mesh lands on can change between meshes. \
                   Contact makes fine meshes slow (many active pairs), so this case stops at \
                   0.7 mm."
                .into(),
            series: vec![
                series("neo-Hookean, contact auto", k125.clone()),
                series("neo-Hookean, contact off", without_contact(&k125)),
            ],
            edges_mm: vec![2.0, 1.4, 1.0, 0.7],
            target: None,
            closed_form_height_mm: None,
            dashed: true,
        },
        Case {
            short: "hemisphere design".into(),
            height_meaningful: true,
            title: format!(
                "Hemisphere design ({HEMISPHERE_DESIGN}) verified on meshes of several sizes"
            ),
            note: "The design the default `kiri-design --target targets/hemisphere.obj` finds \
                   (n_c = 6), simulated from flat on a fresh mesh as its verification is; \
                   \"RMS to target\" is the design's figure of merit (two-way, after rigid \
                   alignment). The reference is the default verification mesh, 0.62 mm."
                .into(),
            series: vec![series("neo-Hookean, contact auto", hemisphere)],
            edges_mm: vec![2.0, 1.4, 1.0, 0.62],
            target: Some(root.join(HEMISPHERE_TARGET)),
            closed_form_height_mm: None,
            dashed: false,
        },
    ])
}

/// A few seconds' worth: the uniform disc on three coarse meshes (for testing the set).
pub fn quick(root: &Path) -> Result<Vec<Case>> {
    let uniform = load(root, UNIFORM_DISC)?;
    Ok(vec![Case {
        short: "uniform disc (quick)".into(),
        height_meaningful: true,
        title: format!("Uniform disc ({UNIFORM_DISC}), coarse meshes only"),
        note: "The quick set: three coarse meshes, to check the machinery.".into(),
        series: vec![
            series("neo-Hookean", uniform.clone()),
            series("St Venant–Kirchhoff", with_law(&uniform, MaterialLaw::Stvk)),
            reduced("axisymmetric, neo-Hookean", uniform, SeriesModel::Axisym),
        ],
        edges_mm: vec![4.0, 3.0, 2.0],
        target: None,
        closed_form_height_mm: None,
        dashed: false,
    }])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timoshenko_height_is_the_verification_figure() {
        // docs/verification.md: κR²/2 = 0.127499 mm at λ = 1.001, R = 20 mm.
        let h = timoshenko_height_mm(1.001, 20.0);
        assert!((h - 0.127499).abs() < 5e-7, "{h}");
    }
}
