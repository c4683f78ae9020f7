//! `kiri._native`: the compiled half of the Python package `kiri` (the public API, with its
//! docstrings, is `python/kiri/__init__.py`; the stubs of this module are
//! `python/kiri/_native.pyi`).
//!
//! Every function here calls the same library functions as the `kiri-design` command of the
//! same name, with the same checks and messages, so that a design gives the same numbers bit
//! for bit. Arrays cross the boundary as native-endian bytes (`f64`, `i64`) that the Python
//! side views with `numpy.frombuffer`; JSON documents cross as text that Python's `json`
//! parses (serde_json writes the shortest text that reads back as the same `f64`).
//!
//! Long calls release the GIL and run on a worker thread; the calling thread checks for
//! Python signals (Ctrl-C) every 100 ms and, on one, asks the worker to stop at its next
//! progress step ([`interrupt`]).

mod interrupt;

use std::path::Path;

use kiri_adjoint::target_distance::TargetDistance;
use kiri_mesh::TargetSurface;
use kiri_optimize::artifacts::ArtifactError;
use kiri_optimize::design_outputs::{
    design_file, placed_shape, remove_stale, write_design_outputs,
};
use kiri_optimize::search::{parse_count_range, parse_layers, Outcome, Request};
use kiri_optimize::simulation::{
    failure_hint, failure_json, summary_json, write_simulation, Target,
};
use kiri_optimize::study::kappa0::run_kappa0;
use kiri_optimize::study::kappa0_request::Kappa0Request;
use kiri_optimize::study::request::input_error;
use kiri_optimize::study::{run_alpha_lambda, Shard, StudyRequest};
use kiri_optimize::summary::{no_state_message, not_reached_message, result_block, ResultBlock};
use kiri_shell::design::size::check_size;
use kiri_shell::design::{Design, Layers, Overrides};
use kiri_shell::forward::Simulation;
use kiri_shell::stability::branches::{trace_branches_reporting, BranchSettings, SymmetricModel};
use kiri_shell::stability::critical::{find_critical_reporting, CriticalSettings};
use kiri_shell::stability::wave_states::{wave_states, WaveSettings};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use interrupt::run_interruptible;

pyo3::create_exception!(
    kiri,
    SolveError,
    PyRuntimeError,
    "A solve that gave no result: the message is the command line's; `diagnostics` (a dict) \
     holds what the command would write (summary.json of a failed simulation, the result \
     block of a design without a feasible state)."
);

/// A `ValueError` with `message`: bad input (the command line's exit status 2).
fn value_error(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// Parses JSON text into Python objects with Python's own `json` module.
fn json_to_py<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A [`SolveError`] with `message` and `diagnostics` attached as a dict.
fn solve_error(py: Python<'_>, message: &str, diagnostics: &serde_json::Value) -> PyErr {
    let err = SolveError::new_err(message.to_string());
    if let Ok(d) = json_to_py(py, &diagnostics.to_string()) {
        let _ = err.value(py).setattr("diagnostics", d);
    }
    err
}

/// An artifact error as a Python exception: `OSError` for a file that cannot be written,
/// `RuntimeError` otherwise.
fn artifact_error(e: ArtifactError) -> PyErr {
    match e {
        ArtifactError::Io { .. } => PyOSError::new_err(e.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// Reads a design from a file (`is_path`) or from JSON text (a dict, serialized by the
/// Python side), checked as `kiri-design` checks its `--design`.
fn load_design(design: &str, is_path: bool) -> PyResult<Design> {
    if is_path {
        Design::load(Path::new(design)).map_err(value_error)
    } else {
        Design::parse(design, "<design dict>").map_err(value_error)
    }
}

/// A rayon pool of `threads` workers (≥ 1).
fn pool(threads: usize) -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("starting the thread pool: {e}"))
}

/// Native-endian bytes of 3-vectors.
fn vec3_bytes<'py>(py: Python<'py>, v: &[[f64; 3]]) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = v.iter().flatten().flat_map(|x| x.to_ne_bytes()).collect();
    PyBytes::new(py, &bytes)
}

/// Native-endian bytes of floats.
fn f64_bytes<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_ne_bytes()).collect();
    PyBytes::new(py, &bytes)
}

/// Native-endian `i64` bytes of triangles.
fn faces_bytes<'py>(py: Python<'py>, faces: &[[usize; 3]]) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = faces
        .iter()
        .flatten()
        .flat_map(|&i| (i as i64).to_ne_bytes())
        .collect();
    PyBytes::new(py, &bytes)
}

/// A converged simulation: the equilibrium, its summary and its canonical shape.
#[pyclass(module = "kiri._native", frozen)]
struct Simulated {
    sim: Simulation,
    summary: serde_json::Value,
    positions: Vec<[f64; 3]>,
    displacements: Vec<[f64; 3]>,
    invalid: Option<String>,
}

#[pymethods]
impl Simulated {
    /// `summary.json` as the command line writes it (JSON text).
    fn summary_json(&self) -> String {
        self.summary.to_string()
    }

    /// Why the converged state is not physical (the command line's message), or `None`.
    fn invalid(&self) -> Option<String> {
        self.invalid.clone()
    }

    /// Vertex positions in the canonical frame (`shape.obj`), `f64` bytes, 3 per vertex.
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        vec3_bytes(py, &self.positions)
    }

    /// Rigid-motion-free displacements (`shape.vtk`'s `displacement_mm`), `f64` bytes.
    fn displacements<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        vec3_bytes(py, &self.displacements)
    }

    /// Flat reference positions of the vertices (mm), `f64` bytes, 2 per vertex.
    fn reference_vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        let v = &self.sim.scene.mesh.vertices;
        let bytes: Vec<u8> = v.iter().flatten().flat_map(|x| x.to_ne_bytes()).collect();
        PyBytes::new(py, &bytes)
    }

    /// Triangles (vertex indices, 0-based), `i64` bytes, 3 per face.
    fn faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        faces_bytes(py, &self.sim.scene.mesh.faces)
    }

    /// Per-face coverage of the cut (top) layer: 1 on the layer, 0 in a gap; `f64` bytes.
    fn coverage<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        f64_bytes(py, &self.sim.scene.coverage)
    }

    /// Writes `shape.obj`, `shape.vtk` and `summary.json` into `dir` as `kiri-design
    /// simulate` does.
    fn save(&self, py: Python<'_>, dir: &str) -> PyResult<()> {
        py.detach(|| write_simulation(Path::new(dir), &self.sim, &self.summary))
            .map_err(artifact_error)
    }
}

/// `kiri-design simulate`: the equilibrium of a design (a file or JSON text) with the
/// command's overrides; see `kiri.simulate`.
#[pyfunction]
#[pyo3(signature = (design, is_path, lambda_=None, kappa0=None, edge_mm=None, material_law=None, tol=None, contact=false, no_contact=false, target=None, threads=1, allow_large_mesh=false))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    design: &str,
    is_path: bool,
    lambda_: Option<f64>,
    kappa0: Option<f64>,
    edge_mm: Option<f64>,
    material_law: Option<String>,
    tol: Option<f64>,
    contact: bool,
    no_contact: bool,
    target: Option<String>,
    threads: usize,
    allow_large_mesh: bool,
) -> PyResult<Simulated> {
    let mut design = load_design(design, is_path)?;
    Overrides {
        lambda: lambda_,
        kappa0,
        edge_mm,
        material_law,
        tol,
        contact,
        no_contact,
    }
    .apply(&mut design)
    .map_err(value_error)?;
    design.validate().map_err(value_error)?;
    check_size(&design, allow_large_mesh).map_err(value_error)?;
    if threads == 0 {
        return Err(value_error("--threads must be ≥ 1 (got 0)"));
    }
    let distance = match &target {
        Some(p) => Some(
            TargetDistance::new(
                TargetSurface::load_obj(Path::new(p))
                    .map_err(|e| value_error(format!("target {e}")))?,
            )
            .map_err(|e| value_error(format!("target {p}: {e}")))?,
        ),
        None => None,
    };
    let outcome = run_interruptible(py, |cancel| {
        let pool = pool(threads)?;
        let sim = pool.install(|| kiri_shell::forward::simulate(&design, &mut |_| cancel.check()));
        let sim = match sim {
            Ok(sim) => sim,
            Err(e) => return Ok(Err(e.to_string())),
        };
        let t = distance.as_ref().map(|distance| Target {
            distance,
            label: target.clone(),
        });
        let (mut summary, _) = summary_json(&sim, t.as_ref()).map_err(|e| e.to_string())?;
        // What `kiri-design simulate` (its default `--model full`) reports beside the run.
        use kiri_shell::reduced::select::{select, ModelRequest, Outcome, DEFAULT_ACCURACY};
        if let Ok(Outcome::Full(selection, _)) =
            select(&design, ModelRequest::Full, DEFAULT_ACCURACY)
        {
            summary["model_selection"] =
                serde_json::to_value(&selection).map_err(|e| e.to_string())?;
        }
        let shape = sim
            .canonical_shape()
            .map_err(|e| format!("placing the shape in the canonical frame: {e}"))?;
        Ok::<_, String>(Ok((sim, summary, shape)))
    })?;
    let (sim, summary, shape) = match outcome {
        Err(internal) => return Err(PyRuntimeError::new_err(internal)),
        Ok(Err(e)) => {
            let message = format!("simulation failed: {e}{}", failure_hint(&design));
            return Err(solve_error(py, &message, &failure_json(&design, &e)));
        }
        Ok(Ok(v)) => v,
    };
    let invalid = summary["diagnosis"].as_str().map(|why| {
        format!(
            "the equilibrium at {} = {} is {why}; it is not a result (its summary says \
             \"valid\": false; the result is attached to this error for inspection)",
            design.param_name(),
            design.param()
        )
    });
    Ok(Simulated {
        sim,
        summary,
        positions: shape.positions,
        displacements: shape.displacements,
        invalid,
    })
}

/// A finished design search: the request, its outcome and the result block.
#[pyclass(module = "kiri._native", frozen)]
struct Designed {
    req: Request,
    outcome: Outcome,
    block: Option<ResultBlock>,
    target: TargetSurface,
    design: serde_json::Value,
}

#[pymethods]
impl Designed {
    /// `design.json` as the command line writes it (JSON text).
    fn design_json(&self) -> String {
        self.design.to_string()
    }

    /// Why the search is not a success, as the command line says it (`None` on success):
    /// `(1, message)` when no cut count gave a feasible state, `(3, message)` when the best
    /// design is farther than the tolerance; the number is the command's exit status.
    fn verdict(&self) -> Option<(i32, String)> {
        match &self.block {
            None => Some((1, no_state_message(&self.req))),
            Some(b) if !b.reached => Some((3, not_reached_message(b))),
            Some(_) => None,
        }
    }

    /// The fine equilibrium placed onto the target (`shape.obj`): `f64` bytes, 3 per
    /// vertex; `None` when the fine verification did not run or failed.
    fn shape_vertices<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyBytes>> {
        let v = self.outcome.verified.as_ref()?.as_ref().ok()?;
        Some(vec3_bytes(py, &placed_shape(v)))
    }

    /// Its triangles, `i64` bytes, 3 per face.
    fn shape_faces<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyBytes>> {
        let v = self.outcome.verified.as_ref()?.as_ref().ok()?;
        Some(faces_bytes(py, &v.simulation.scene.mesh.faces))
    }

    /// Distance of each vertex of that shape to the target (mm; `shape.vtk`'s
    /// `distance_mm`), `f64` bytes.
    fn distances<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyBytes>> {
        let v = self.outcome.verified.as_ref()?.as_ref().ok()?;
        Some(f64_bytes(py, &v.vertex_distances_mm))
    }

    /// Writes the files `kiri-design design` writes into `dir` (created if needed; the
    /// files of an earlier run there are removed first).
    fn save(&self, py: Python<'_>, dir: &str) -> PyResult<()> {
        py.detach(|| {
            let dir = Path::new(dir);
            std::fs::create_dir_all(dir).map_err(|e| {
                PyOSError::new_err(format!("--out {}: cannot create: {e}", dir.display()))
            })?;
            remove_stale(dir).map_err(artifact_error)?;
            write_design_outputs(
                dir,
                &self.req,
                &self.outcome,
                self.block.as_ref(),
                &self.target,
            )
            .map_err(artifact_error)
        })
    }
}

/// Builds a design request from keyword options over [`Request::default`] (the command
/// line's defaults); returns it with the tolerance and thread count.
fn design_request(options: &Bound<'_, PyDict>) -> PyResult<(Request, f64, usize)> {
    let mut r = Request::default();
    let mut tolerance_pct: f64 = 5.0;
    let mut threads = 2;
    for (key, value) in options.iter() {
        let key: String = key.extract()?;
        let bad_type = |what: &str| PyTypeError::new_err(format!("design(): {key} must be {what}"));
        match key.as_str() {
            "n_c" => {
                r.n_c = if let Ok(s) = value.extract::<String>() {
                    parse_count_range(&s).map_err(value_error)?
                } else if let Ok(n) = value.extract::<usize>() {
                    (n, n)
                } else if let Ok((a, b)) = value.extract::<(usize, usize)>() {
                    (a, b)
                } else {
                    return Err(bad_type("an int, a pair (first, last) or 'A:B'"));
                }
            }
            "layers" => {
                r.layers = if let Ok(s) = value.extract::<String>() {
                    parse_layers(&s).map_err(value_error)?
                } else {
                    let text: String = value
                        .py()
                        .import("json")?
                        .call_method1("dumps", (&value,))?
                        .extract()?;
                    serde_json::from_str::<Layers>(&text)
                        .map_err(|e| value_error(format!("--layers: {e}")))?
                };
            }
            "radius_mm" => r.radius_mm = value.extract()?,
            "lambda_max" => r.lambda_max = value.extract()?,
            "min_gap_mm" => r.min_gap_mm = value.extract()?,
            "min_petal_mm" => r.min_petal_mm = value.extract()?,
            "edge_mm" => r.edge_mm = value.extract()?,
            "verify_edge_mm" => r.verify_edge_mm = value.extract()?,
            "screen_edge_mm" => r.screen_edge_mm = value.extract()?,
            "polish" => r.polish = value.extract()?,
            "first_round" => r.first_round = value.extract()?,
            "finalists" => r.finalists = value.extract()?,
            "starts" => r.starts = value.extract()?,
            "max_iterations" => r.sqp.max_iterations = value.extract()?,
            "contact" => {
                let mode: String = value.extract()?;
                let (enabled, auto) = match mode.as_str() {
                    "auto" => (false, true),
                    "on" => (true, false),
                    "off" => (false, false),
                    _ => {
                        return Err(value_error(format!(
                            "--contact: `{mode}` is not one of auto, on, off"
                        )))
                    }
                };
                r.sqp.eval.contact.enabled = enabled;
                r.sqp.eval.contact.auto = auto;
            }
            "tolerance_pct" => tolerance_pct = value.extract()?,
            "threads" => threads = value.extract()?,
            _ => {
                return Err(PyTypeError::new_err(format!(
                    "design() got an unexpected keyword argument '{key}'"
                )))
            }
        }
    }
    r.validate().map_err(value_error)?;
    if !(tolerance_pct.is_finite() && tolerance_pct > 0.0) {
        return Err(value_error(format!(
            "--tolerance-pct {tolerance_pct} must be > 0"
        )));
    }
    if threads == 0 {
        return Err(value_error("--threads must be ≥ 1"));
    }
    Ok((r, tolerance_pct, threads))
}

/// Reads `f64` triples from native-endian bytes.
fn read_vec3(bytes: &[u8]) -> Vec<[f64; 3]> {
    bytes
        .chunks_exact(24)
        .map(|c| {
            let f = |i: usize| f64::from_ne_bytes(c[8 * i..8 * i + 8].try_into().unwrap());
            [f(0), f(1), f(2)]
        })
        .collect()
}

/// Reads `i64` triples from native-endian bytes (negative indices refused).
fn read_faces(bytes: &[u8]) -> PyResult<Vec<[usize; 3]>> {
    bytes
        .chunks_exact(24)
        .enumerate()
        .map(|(n, c)| {
            let mut face = [0usize; 3];
            for (i, slot) in face.iter_mut().enumerate() {
                let v = i64::from_ne_bytes(c[8 * i..8 * i + 8].try_into().unwrap());
                *slot = usize::try_from(v).map_err(|_| {
                    value_error(format!("target: face {n} refers to vertex {v} (negative)"))
                })?;
            }
            Ok(face)
        })
        .collect()
}

/// `kiri-design design`: the wedge pattern, prestretch and radius whose released disc takes
/// a target's shape; see `kiri.design`.
#[pyfunction]
#[pyo3(signature = (target_path, vertices, faces, options))]
fn design(
    py: Python<'_>,
    target_path: Option<String>,
    vertices: Option<Vec<u8>>,
    faces: Option<Vec<u8>>,
    options: &Bound<'_, PyDict>,
) -> PyResult<Designed> {
    let start = std::time::Instant::now();
    let (req, tolerance_pct, threads) = design_request(options)?;
    let (target, name) = match (&target_path, vertices, faces) {
        (Some(p), _, _) => (
            TargetSurface::load_obj(Path::new(p))
                .map_err(|e| value_error(format!("target {e}")))?,
            p.clone(),
        ),
        (None, Some(v), Some(f)) => {
            let name = "(vertices, faces)";
            (
                TargetSurface::from_triangles(read_vec3(&v), read_faces(&f)?, name)
                    .map_err(|e| value_error(format!("target {e}")))?,
                name.to_string(),
            )
        }
        _ => {
            return Err(value_error(
                "a target path or (vertices, faces) is required",
            ))
        }
    };
    let outcome = run_interruptible(py, |cancel| {
        let pool = pool(threads)?;
        Ok::<_, String>(
            pool.install(|| kiri_optimize::search::run(&req, &target, &|_| cancel.check())),
        )
    })?;
    let outcome = match outcome {
        Err(internal) => return Err(PyRuntimeError::new_err(internal)),
        Ok(Err(e)) => return Err(value_error(e)),
        Ok(Ok(o)) => o,
    };
    let size = kiri_optimize::start::target_size_mm(&target);
    let wall = start.elapsed().as_secs_f64();
    let block = result_block(&req, &name, size, tolerance_pct, &outcome, wall);
    let design = design_file(&req, &outcome, block.as_ref()).map_err(artifact_error)?;
    Ok(Designed {
        req,
        outcome,
        block,
        target,
        design,
    })
}

/// `kiri-design critical`: where the symmetric branch first loses stability; the
/// command's JSON as text. See `kiri.critical`.
#[pyfunction]
#[pyo3(signature = (design, is_path, param=None, edge_mm=None, step=None, max=None, allow_large_mesh=false))]
#[allow(clippy::too_many_arguments)]
fn critical(
    py: Python<'_>,
    design: &str,
    is_path: bool,
    param: Option<&str>,
    edge_mm: Option<f64>,
    step: Option<f64>,
    max: Option<f64>,
    allow_large_mesh: bool,
) -> PyResult<String> {
    let mut design = load_design(design, is_path)?;
    match (param, &design) {
        (None, _) | (Some("lambda"), Design::Bilayer(_)) | (Some("kappa0"), Design::Uniform(_)) => {
        }
        (Some("lambda"), _) => return Err(value_error("--param lambda needs a bilayer design")),
        (Some("kappa0"), _) => return Err(value_error("--param kappa0 needs a uniform design")),
        (Some(p), _) => {
            return Err(value_error(format!(
                "--param must be lambda or kappa0 (got {p:?})"
            )))
        }
    }
    if let Some(h) = edge_mm {
        design.mesh_mut().edge_mm = h;
    }
    design.validate().map_err(value_error)?;
    check_size(&design, allow_large_mesh).map_err(value_error)?;
    let settings: CriticalSettings =
        CriticalSettings::for_design(&design, step, max).map_err(value_error)?;
    let found = run_interruptible(py, |cancel| {
        find_critical_reporting(&design, &settings, &mut |_| cancel.check())
    })?;
    let c = found.map_err(|e| {
        solve_error(
            py,
            &e.to_string(),
            &serde_json::json!({ "error": e.to_string(), "param": design.param_name() }),
        )
    })?;
    // As `kiri-design critical --model full` prints it.
    let mut c = serde_json::to_value(&c).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    if let Some(o) = c.as_object_mut() {
        o.insert("model".into(), "full".into());
    }
    serde_json::to_string(&c).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// `kiri-design branches`: every equilibrium branch between two loads; the report (points,
/// bifurcations, energy crossings, branch origins) as JSON text. See `kiri.branches`.
#[pyfunction]
#[pyo3(signature = (design, is_path, from_, to, intervals=12, at=Vec::new(), modes=vec![2, 3, 4, 5], edge_mm=None, allow_large_mesh=false, model="full", contact=false))]
#[allow(clippy::too_many_arguments)]
fn branches(
    py: Python<'_>,
    design: &str,
    is_path: bool,
    from_: f64,
    to: f64,
    intervals: usize,
    at: Vec<f64>,
    modes: Vec<usize>,
    edge_mm: Option<f64>,
    allow_large_mesh: bool,
    model: &str,
    contact: bool,
) -> PyResult<String> {
    let mut design = load_design(design, is_path)?;
    if let Some(h) = edge_mm {
        design.mesh_mut().edge_mm = h;
    }
    if contact {
        design.solver_mut().contact.enabled = true;
    }
    design.validate().map_err(value_error)?;
    check_size(&design, allow_large_mesh).map_err(value_error)?;
    let mut settings = BranchSettings::for_design(&design, from_, to, intervals, &at, &modes)
        .map_err(value_error)?;
    settings.symmetric = SymmetricModel::for_design(model, &design).map_err(value_error)?;
    let report = run_interruptible(py, |cancel| {
        trace_branches_reporting(&design, &settings, &mut |_| cancel.check())
    })?;
    let report = report.map_err(|e| {
        solve_error(
            py,
            &e.to_string(),
            &serde_json::json!({ "error": e.to_string() }),
        )
    })?;
    let mut value = report.critical_json(settings.symmetric);
    value["points"] = serde_json::json!(report.points);
    Ok(value.to_string())
}

/// `kiri-design study alpha-lambda`: λ_bif over a grid of patterns, resumable in `out`; the
/// records (map.csv's rows) and counts as JSON text. See `kiri.study`.
#[pyfunction]
#[pyo3(signature = (out, n_c, rbar, alpha, design=None, is_path=true, edge_mm=None, lambda_max=kiri_optimize::study::DEFAULT_LAMBDA_MAX, stop_fraction=kiri_optimize::study::DEFAULT_STOP_FRACTION, threads=None, shard=None, allow_large_mesh=false, model="auto"))]
#[allow(clippy::too_many_arguments)]
fn study(
    py: Python<'_>,
    out: &str,
    n_c: String,
    rbar: String,
    alpha: String,
    design: Option<&str>,
    is_path: bool,
    edge_mm: Option<f64>,
    lambda_max: f64,
    stop_fraction: f64,
    threads: Option<usize>,
    shard: Option<&str>,
    allow_large_mesh: bool,
    model: &str,
) -> PyResult<String> {
    let (shard, design) = study_args(shard, threads, design, is_path)?;
    let study = StudyRequest {
        n_c,
        rbar,
        alpha,
        design,
        edge_mm,
        lambda_max,
        stop_fraction,
        model: model
            .parse()
            .map_err(|e| value_error(format!("--model: {e}")))?,
    }
    .study()
    .map_err(value_error)?;
    if let Some(finest) = study.largest_mesh_design() {
        check_size(&finest, allow_large_mesh).map_err(value_error)?;
    }
    let dir = Path::new(out);
    run_grid_study(py, threads, |progress| {
        run_alpha_lambda(&study, dir, shard, progress)
    })
}

/// The shard, the thread count check and the base design shared by the grid studies.
fn study_args(
    shard: Option<&str>,
    threads: Option<usize>,
    design: Option<&str>,
    is_path: bool,
) -> PyResult<(Shard, Option<Design>)> {
    let shard = match shard {
        Some(s) => Shard::parse(s).map_err(|e| value_error(format!("--shard: {e}")))?,
        None => Shard::ALL,
    };
    if threads == Some(0) {
        return Err(value_error("--threads must be ≥ 1 (got 0)"));
    }
    let design = design.map(|d| load_design(d, is_path)).transpose()?;
    Ok((shard, design))
}

/// Runs a grid study (`run`, given its progress callback) in a pool of `threads` with the
/// GIL released and Ctrl-C between points; the outcome (records, solved, skipped, wall_s)
/// as JSON text, settings and store errors as `ValueError` / `OSError`.
fn run_grid_study<R, F>(py: Python<'_>, threads: Option<usize>, run: F) -> PyResult<String>
where
    R: serde::Serialize + Send,
    F: FnOnce(
            &(dyn Fn(kiri_optimize::study::Event<'_, R>) + Sync),
        )
            -> Result<kiri_optimize::study::StudyOutcome<R>, kiri_optimize::study::StudyError>
        + Send,
{
    let outcome = run_interruptible(py, |cancel| {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = threads {
            b = b.num_threads(n);
        }
        let pool = b.build().map_err(|e| e.to_string())?;
        Ok::<_, String>(pool.install(|| run(&|_| cancel.check())))
    })?;
    let outcome = match outcome {
        Err(internal) => return Err(PyRuntimeError::new_err(internal)),
        Ok(Err(e)) => {
            return Err(match input_error(&e) {
                Some(m) => value_error(m),
                None => PyOSError::new_err(e.to_string()),
            })
        }
        Ok(Ok(o)) => o,
    };
    let value = serde_json::json!({
        "records": outcome.records,
        "solved": outcome.solved,
        "skipped": outcome.skipped,
        "wall_s": outcome.wall_s,
    });
    Ok(value.to_string())
}

/// `kiri-design study kappa0`: κ0_crit over a grid of uniform discs, resumable in `out`;
/// the records (map.csv's rows) and counts as JSON text. See `kiri.study_kappa0`.
#[pyfunction]
#[pyo3(signature = (out, thickness_mm=None, poisson=None, radius_mm=None, design=None, is_path=true, edge_mm=None, model="auto", elements=kiri_shell::reduced::select::AXISYM_ELEMENTS, max_dimensionless=kiri_shell::reduced::axisym_critical::KAPPA0_MAX_DIMENSIONLESS, threads=None, shard=None, allow_large_mesh=false))]
#[allow(clippy::too_many_arguments)]
fn study_kappa0(
    py: Python<'_>,
    out: &str,
    thickness_mm: Option<String>,
    poisson: Option<String>,
    radius_mm: Option<String>,
    design: Option<&str>,
    is_path: bool,
    edge_mm: Option<f64>,
    model: &str,
    elements: usize,
    max_dimensionless: f64,
    threads: Option<usize>,
    shard: Option<&str>,
    allow_large_mesh: bool,
) -> PyResult<String> {
    let (shard, design) = study_args(shard, threads, design, is_path)?;
    let study = Kappa0Request {
        radius_mm,
        thickness_mm,
        poisson,
        design,
        edge_mm,
        model: model
            .parse()
            .map_err(|e| value_error(format!("--model: {e}")))?,
        elements,
        max_dimensionless,
    }
    .study()
    .map_err(value_error)?;
    if let Some(largest) = study.largest_mesh_design() {
        check_size(&largest, allow_large_mesh).map_err(value_error)?;
    }
    let dir = Path::new(out);
    run_grid_study(py, threads, |progress| {
        run_kappa0(&study, dir, shard, progress)
    })
}

/// `kiri-design modes`: the rim-wave states of an uncut disc and the lowest stable one per
/// load; `modes.json`'s content as JSON text. See `kiri.modes`.
#[pyfunction]
#[pyo3(signature = (design, is_path, from_, to, intervals=30, waves=vec![3, 4, 5], amplitude=0.05, edge_mm=None, threads=None, allow_large_mesh=false))]
#[allow(clippy::too_many_arguments)]
fn modes(
    py: Python<'_>,
    design: &str,
    is_path: bool,
    from_: f64,
    to: f64,
    intervals: usize,
    waves: Vec<usize>,
    amplitude: f64,
    edge_mm: Option<f64>,
    threads: Option<usize>,
    allow_large_mesh: bool,
) -> PyResult<String> {
    let mut design = load_design(design, is_path)?;
    if let Some(h) = edge_mm {
        design.mesh_mut().edge_mm = h;
    }
    design.validate().map_err(value_error)?;
    kiri_shell::reduced::select::uncut_disc(&design)
        .map_err(|e| value_error(format!("modes needs an uncut disc: {e}")))?;
    if !(from_.is_finite() && to.is_finite()) {
        return Err(value_error("from_ and to must be finite"));
    }
    design
        .validate_loads("from_", &[from_])
        .and_then(|_| design.validate_loads("to", &[to]))
        .map_err(value_error)?;
    let settings = WaveSettings {
        from: from_,
        to,
        intervals,
        waves,
        amplitude,
    };
    settings
        .validate(design.param_rest())
        .map_err(value_error)?;
    if threads == Some(0) {
        return Err(value_error("--threads must be ≥ 1 (got 0)"));
    }
    check_size(&design, allow_large_mesh).map_err(value_error)?;
    let report = run_interruptible(py, |cancel| {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = threads {
            b = b.num_threads(n);
        }
        let pool = b.build().map_err(|e| e.to_string())?;
        Ok::<_, String>(pool.install(|| wave_states(&design, &settings, &|_| cancel.check())))
    })?;
    let report = match report {
        Err(internal) => return Err(PyRuntimeError::new_err(internal)),
        Ok(r) => r.map_err(|e| {
            solve_error(
                py,
                &e.to_string(),
                &serde_json::json!({ "error": e.to_string() }),
            )
        })?,
    };
    serde_json::to_string(&report).map_err(value_error)
}

/// The module `kiri._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SolveError", m.py().get_type::<SolveError>())?;
    m.add_class::<Simulated>()?;
    m.add_class::<Designed>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(critical, m)?)?;
    m.add_function(wrap_pyfunction!(branches, m)?)?;
    m.add_function(wrap_pyfunction!(study, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(study_kappa0, m)?)?;
    Ok(())
}
