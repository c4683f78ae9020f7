//! The pipeline file (JSON or TOML; docs/formats.md): a list of targets — OBJ files or
//! generated shapes — each with the options `kiri-design design` takes, read and checked
//! whole before any work. Every error names the entry and the field.
//!
//! ```json
//! { "defaults": { "n_c": "4:24" },
//!   "targets": [ { "obj": "hemisphere.obj" },
//!                { "name": "cap", "shape": { "kind": "cap", "radius_mm": 20, "angle_deg": 45 },
//!                  "options": { "lambda_max": 1.3 } } ] }
//! ```

use std::path::{Path, PathBuf};

use kiri_mesh::TargetSurface;
use kiri_shell::design::{Design, Layers};
use serde::{Deserialize, Deserializer};

use crate::search::Request;
use crate::target_spec::ShapeSpec;

/// A cut-count range `A:B` (inclusive); written `"A:B"`, `"N"` or `N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NcRange(pub usize, pub usize);

impl<'de> Deserialize<'de> for NcRange {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<NcRange, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = NcRange;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a cut count N or a range \"A:B\" (e.g. \"4:24\")")
            }
            fn visit_u64<E: serde::de::Error>(self, n: u64) -> Result<NcRange, E> {
                Ok(NcRange(n as usize, n as usize))
            }
            fn visit_i64<E: serde::de::Error>(self, n: i64) -> Result<NcRange, E> {
                if n < 0 {
                    return Err(E::custom(format!("cut count {n} must be ≥ 2")));
                }
                self.visit_u64(n as u64)
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<NcRange, E> {
                let bad = || E::custom(format!("'{s}' must be A:B (e.g. \"4:24\") or one count N"));
                let num = |t: &str| t.trim().parse::<usize>().map_err(|_| bad());
                match s.split_once(':') {
                    Some((a, b)) => Ok(NcRange(num(a)?, num(b)?)),
                    None => {
                        let n = num(s)?;
                        Ok(NcRange(n, n))
                    }
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// The options of one target (all optional; a missing one is taken from the file's
/// `defaults`, then from `kiri-design design`'s default). Units as the design command's.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Options {
    /// Cut counts to search [4:24].
    pub n_c: Option<NcRange>,
    /// Largest prestretch λ [1.4].
    pub lambda_max: Option<f64>,
    /// Fixed disc radius R (mm) [free within ±30% of the target's geodesic radius].
    pub radius_mm: Option<f64>,
    /// Layers: a preset name, explicit `{bottom, top, prestretched}`, or a JSON layers file
    /// (a string ending in `.json`, relative to the pipeline file) [paper-vhb].
    pub layers: Option<Layers>,
    /// Narrowest gap a cutter can hold (mm) [0.5].
    pub min_gap_mm: Option<f64>,
    /// Narrowest petal a cutter can hold (mm) [1.0].
    pub min_petal_mm: Option<f64>,
    /// Design mesh edge (mm) [1.6].
    pub edge_mm: Option<f64>,
    /// Verification mesh edge (mm) [0.62].
    pub verify_edge_mm: Option<f64>,
    /// Screening mesh edge (mm) [3.2].
    pub screen_edge_mm: Option<f64>,
    /// Cut counts optimized after screening [6].
    pub polish: Option<usize>,
    /// SQP iterations before the finalists are chosen [5].
    pub first_round: Option<usize>,
    /// Counts continuing to `max_iterations` [2].
    pub finalists: Option<usize>,
    /// Start patterns per polished count, 1..=6 [1].
    pub starts: Option<usize>,
    /// SQP iterations of a finalist [30].
    pub max_iterations: Option<usize>,
    /// Fine RMS (% of the target's size L) that counts as reached [5].
    pub tolerance_pct: Option<f64>,
    /// Edge of the refinement check, finer than `verify_edge_mm` (mm) [verify_edge_mm / 2].
    pub refine_edge_mm: Option<f64>,
    /// Reference designs (JSON, relative to the pipeline file) measured like the result.
    pub compare: Option<Vec<PathBuf>>,
    /// Prestretches at which each reference is measured [its own λ].
    pub compare_lambda: Option<Vec<f64>>,
}

impl Options {
    /// `self`'s values, each missing one taken from `base`.
    pub fn or(&self, base: &Options) -> Options {
        macro_rules! pick {
            ($($f:ident),*) => { Options { $($f: self.$f.clone().or_else(|| base.$f.clone()),)* } };
        }
        pick!(
            n_c,
            lambda_max,
            radius_mm,
            layers,
            min_gap_mm,
            min_petal_mm,
            edge_mm,
            verify_edge_mm,
            screen_edge_mm,
            polish,
            first_round,
            finalists,
            starts,
            max_iterations,
            tolerance_pct,
            refine_edge_mm,
            compare,
            compare_lambda
        )
    }
}

/// One entry of `targets` as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetEntry {
    /// Name: the output subfolder and the summary's row [the OBJ's file stem, or the
    /// shape's kind]. Letters, digits, `.`, `_`, `-`.
    pub name: Option<String>,
    /// Target surface OBJ (mm), relative to the pipeline file.
    pub obj: Option<PathBuf>,
    /// A generated target instead of an OBJ.
    pub shape: Option<ShapeSpec>,
    /// The design options of this target.
    #[serde(default)]
    pub options: Options,
}

/// The whole file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRaw {
    #[serde(default)]
    defaults: serde_json::Value,
    targets: Vec<serde_json::Value>,
}

/// Why a pipeline file cannot be run: where (the entry, e.g. `targets[1] (cap)`), which
/// field, and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}: {entry}: {field}: {message}")]
pub struct SpecError {
    /// The pipeline file.
    pub file: String,
    /// The entry: `targets[i] (name)`, `defaults`, or `file`.
    pub entry: String,
    /// The field, with its path inside the entry (`options.layers.top.thickness_mm`).
    pub field: String,
    /// What is wrong.
    pub message: String,
}

/// One target, loaded and checked, ready to run.
#[derive(Clone, Debug)]
pub struct PlannedTarget {
    /// Its name (output subfolder).
    pub name: String,
    /// Where it came from: the OBJ path as written, or the shape's description.
    pub source: String,
    /// The surface (mm).
    pub surface: TargetSurface,
    /// The design request.
    pub request: Request,
    /// Fine RMS (% of L) that counts as reached.
    pub tolerance_pct: f64,
    /// Edge of the refinement check (mm), below the verification edge.
    pub refine_edge_mm: f64,
    /// Reference designs `(name, λ, design at the verification edge)`.
    pub references: Vec<(String, f64, Design)>,
}

/// A pipeline file, read and checked.
#[derive(Clone, Debug)]
pub struct Pipeline {
    /// The file read.
    pub file: PathBuf,
    /// Its targets, in the file's order.
    pub targets: Vec<PlannedTarget>,
}

/// Rewrites the design command's flag names in a message (`--lambda-max 2.5 must …`) as the
/// pipeline file's field names (`lambda_max 2.5 must …`).
fn flags_as_fields(message: &str) -> String {
    message
        .split(' ')
        .map(|w| match w.strip_prefix("--") {
            Some(flag) if !flag.is_empty() => flag.replace('-', "_"),
            _ => w.to_string(),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The first word of a message naming a field, if it is one of the option names.
fn field_of(message: &str) -> String {
    let word = message.split([' ', ':']).next().unwrap_or_default();
    const FIELDS: [&str; 18] = [
        "n_c",
        "lambda_max",
        "radius_mm",
        "layers",
        "min_gap_mm",
        "min_petal_mm",
        "edge_mm",
        "verify_edge_mm",
        "screen_edge_mm",
        "polish",
        "first_round",
        "finalists",
        "starts",
        "max_iterations",
        "tolerance_pct",
        "refine_edge_mm",
        "compare",
        "compare_lambda",
    ];
    if FIELDS.contains(&word) {
        word.to_string()
    } else {
        "-".into()
    }
}

fn is_toml(path: &Path, text: &str) -> bool {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("toml") => true,
        Some(e) if e.eq_ignore_ascii_case("json") => false,
        _ => !text.trim_start().starts_with('{'),
    }
}

impl Pipeline {
    /// Reads `path` (JSON, or TOML when it ends in `.toml` or does not start with `{`),
    /// checks the whole file against the schema, then loads every target and checks every
    /// option; the first problem is returned.
    pub fn load(path: &Path) -> Result<Pipeline, SpecError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SpecError {
            file: file.clone(),
            entry: "file".into(),
            field: "-".into(),
            message: format!("cannot read: {e}"),
        })?;
        let (defaults, entries) = Pipeline::parse(&text, &file, is_toml(path, &text))?;
        let err = |entry: &str, field: &str, message: String| SpecError {
            file: file.clone(),
            entry: entry.to_string(),
            field: field.to_string(),
            message,
        };
        let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
        // The defaults alone must be valid (so that their errors are reported as theirs).
        plan_options(&defaults, &base).map_err(|(f, m)| err("defaults", &f, m))?;
        let mut targets: Vec<PlannedTarget> = Vec::new();
        for (i, entry) in entries.iter().enumerate() {
            let here = format!("targets[{i}]");
            let t = plan_target(entry, &defaults, &base).map_err(|(name, f, m)| {
                let at = match name {
                    Some(n) => format!("{here} ({n})"),
                    None => here.clone(),
                };
                err(&at, &f, m)
            })?;
            if let Some(j) = targets.iter().position(|o| o.name == t.name) {
                return Err(err(
                    &format!("{here} ({})", t.name),
                    "name",
                    format!(
                        "the name is also targets[{j}]'s (names are output folders: give each target its own `name`)"
                    ),
                ));
            }
            targets.push(t);
        }
        Ok(Pipeline {
            file: path.to_path_buf(),
            targets,
        })
    }

    /// Parses the text of a pipeline file (TOML if `toml`, else JSON) and checks it against
    /// the schema — unknown keys, wrong types, an empty `targets` — without reading any file
    /// it names or building any surface: `(defaults, targets as written)`. `file` labels the
    /// errors. Never panics, whatever the text.
    pub fn parse(
        text: &str,
        file: &str,
        toml: bool,
    ) -> Result<(Options, Vec<TargetEntry>), SpecError> {
        let err = |entry: &str, field: &str, message: String| SpecError {
            file: file.to_string(),
            entry: entry.to_string(),
            field: field.to_string(),
            message,
        };
        let value: serde_json::Value = if toml {
            let t: toml::Table =
                toml::from_str(text).map_err(|e| err("file", "-", format!("TOML: {e}")))?;
            serde_json::to_value(t).map_err(|e| err("file", "-", format!("TOML: {e}")))?
        } else {
            serde_json::from_str(text).map_err(|e| err("file", "-", format!("JSON: {e}")))?
        };
        let raw: FileRaw = serde_path_to_error::deserialize(value).map_err(|e| {
            let p = e.path().to_string();
            err(
                "file",
                if p == "." { "-" } else { &p },
                e.inner().to_string(),
            )
        })?;
        if raw.targets.is_empty() {
            return Err(err(
                "file",
                "targets",
                "the list of targets is empty".into(),
            ));
        }
        let defaults: Options = if raw.defaults.is_null() {
            Options::default()
        } else {
            serde_path_to_error::deserialize(raw.defaults)
                .map_err(|e| err("defaults", &e.path().to_string(), e.inner().to_string()))?
        };
        let mut entries = Vec::with_capacity(raw.targets.len());
        for (i, v) in raw.targets.into_iter().enumerate() {
            let entry: TargetEntry = serde_path_to_error::deserialize(v).map_err(|e| {
                err(
                    &format!("targets[{i}]"),
                    &e.path().to_string(),
                    e.inner().to_string(),
                )
            })?;
            entries.push(entry);
        }
        Ok((defaults, entries))
    }
}

/// A checked request and the pipeline's own options: `(request, tolerance %, refine edge,
/// references)`.
type Planned = (Request, f64, f64, Vec<(String, f64, Design)>);

/// Builds and checks the request of options `o` (paths relative to `base`). Errors:
/// `(field, message)`.
fn plan_options(o: &Options, base: &Path) -> Result<Planned, (String, String)> {
    let d = Request::default();
    let layers = match &o.layers {
        Some(Layers::Preset(s)) if s.ends_with(".json") => {
            let p = base.join(s);
            let text = std::fs::read_to_string(&p).map_err(|e| {
                (
                    "layers".to_string(),
                    format!("{}: cannot read: {e}", p.display()),
                )
            })?;
            serde_json::from_str(&text)
                .map_err(|e| ("layers".to_string(), format!("{}: {e}", p.display())))?
        }
        Some(l) => l.clone(),
        None => d.layers.clone(),
    };
    let mut r = Request {
        n_c: o.n_c.map_or(d.n_c, |n| (n.0, n.1)),
        lambda_max: o.lambda_max.unwrap_or(d.lambda_max),
        radius_mm: o.radius_mm.or(d.radius_mm),
        layers,
        min_gap_mm: o.min_gap_mm.unwrap_or(d.min_gap_mm),
        min_petal_mm: o.min_petal_mm.unwrap_or(d.min_petal_mm),
        edge_mm: o.edge_mm.unwrap_or(d.edge_mm),
        verify_edge_mm: o.verify_edge_mm.unwrap_or(d.verify_edge_mm),
        screen_edge_mm: o.screen_edge_mm.unwrap_or(d.screen_edge_mm),
        polish: o.polish.unwrap_or(d.polish),
        first_round: o.first_round.unwrap_or(d.first_round),
        finalists: o.finalists.unwrap_or(d.finalists),
        starts: o.starts.unwrap_or(d.starts),
        ..d.clone()
    };
    r.sqp.max_iterations = o.max_iterations.unwrap_or(d.sqp.max_iterations);
    r.validate().map_err(|e| {
        let m = flags_as_fields(&e.to_string());
        (field_of(&m), m)
    })?;
    if r.sqp.max_iterations == 0 {
        return Err(("max_iterations".into(), "max_iterations must be ≥ 1".into()));
    }
    let tol = o.tolerance_pct.unwrap_or(5.0);
    if !(tol.is_finite() && tol > 0.0) {
        return Err((
            "tolerance_pct".into(),
            format!("tolerance_pct {tol} must be > 0"),
        ));
    }
    let refine = o.refine_edge_mm.unwrap_or(0.5 * r.verify_edge_mm);
    if !(refine.is_finite() && refine > 0.0 && refine < r.verify_edge_mm) {
        return Err((
            "refine_edge_mm".into(),
            format!(
                "refine_edge_mm {refine} must be > 0 and finer than verify_edge_mm {}",
                r.verify_edge_mm
            ),
        ));
    }
    let mut references = Vec::new();
    if o.compare_lambda.is_some() && o.compare.as_ref().is_none_or(|c| c.is_empty()) {
        return Err((
            "compare_lambda".into(),
            "compare_lambda needs reference designs in `compare`".into(),
        ));
    }
    for (k, p) in o.compare.iter().flatten().enumerate() {
        let path = base.join(p);
        let field = format!("compare[{k}]");
        let design = Design::load(&path).map_err(|e| (field.clone(), e.to_string()))?;
        let lambdas = match &o.compare_lambda {
            Some(l) if !l.is_empty() => l.clone(),
            _ => vec![design.param()],
        };
        for l in lambdas {
            let mut d = design.clone();
            d.set_param(l);
            d.mesh_mut().edge_mm = r.verify_edge_mm;
            d.validate()
                .map_err(|e| (field.clone(), format!("{} at λ = {l}: {e}", p.display())))?;
            references.push((p.display().to_string(), l, d));
        }
    }
    Ok((r, tol, refine, references))
}

/// Loads and checks one entry. Errors: `(name if known, field, message)`.
fn plan_target(
    e: &TargetEntry,
    defaults: &Options,
    base: &Path,
) -> Result<PlannedTarget, (Option<String>, String, String)> {
    let name = match (&e.name, &e.obj, &e.shape) {
        (Some(n), _, _) => n.clone(),
        (None, Some(p), _) => p
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default(),
        (None, None, Some(s)) => s.default_name().to_string(),
        (None, None, None) => String::new(),
    };
    let fail = |field: &str, m: String| {
        (
            Some(name.clone()).filter(|n| !n.is_empty()),
            field.to_string(),
            m,
        )
    };
    let ok_char = |c: char| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-');
    if name.is_empty() || name == "." || name == ".." || !name.chars().all(ok_char) {
        return Err(fail(
            "name",
            format!(
                "'{name}' is not a usable folder name (letters, digits, '.', '_', '-'; not '.' or '..')"
            ),
        ));
    }
    let (surface, source) = match (&e.obj, &e.shape) {
        (Some(_), Some(_)) => {
            return Err(fail("obj", "give either `obj` or `shape`, not both".into()))
        }
        (None, None) => {
            return Err(fail(
                "obj",
                "a target needs `obj` (an OBJ file) or `shape` (a generated surface)".into(),
            ))
        }
        (Some(p), None) => {
            let path = base.join(p);
            let t = TargetSurface::load_obj(&path).map_err(|e| fail("obj", e.to_string()))?;
            (t, p.display().to_string())
        }
        (None, Some(s)) => {
            let t = s
                .surface()
                .map_err(|e| fail(&format!("shape.{}", e.field), e.message))?;
            (t, s.describe())
        }
    };
    let o = e.options.or(defaults);
    let (request, tolerance_pct, refine_edge_mm, references) =
        plan_options(&o, base).map_err(|(f, m)| {
            let field = if f == "-" {
                "options".to_string()
            } else {
                format!("options.{f}")
            };
            fail(&field, m)
        })?;
    Ok(PlannedTarget {
        name,
        source,
        surface,
        request,
        tolerance_pct,
        refine_edge_mm,
        references,
    })
}
