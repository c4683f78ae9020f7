//! `kiri-design gradient-study`: the smooth-coverage design gradient against finite
//! differences of the actual cut-conforming model, as the mesh is refined.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context as _, Result};
use clap::Args;
use kiri_adjoint::{sensitivities, Height, SmoothPattern};
use kiri_shell::design::Design;
use kiri_shell::forward::simulate;
use kiri_shell::scene::Scene;
use kiri_shell::solve::newton::NewtonSolver;

/// Compare dH/dr̄ of the paper's kirigami disc (λ = 1.05, n_c = 10, dθ = 0.1, r̄ = 0.4) from
/// the adjoint on a fixed mesh with smooth coverage (smoothing width = edge length) with
/// central differences (r̄ ± 0.02) of the cut-conforming model, remeshed each time.
#[derive(Args)]
pub struct GradientStudyArgs {
    /// Report file (the committed copy is regenerated with `--out results/pattern_gradient.md`).
    #[arg(long, default_value = "out/pattern_gradient.md")]
    pub out: PathBuf,
    /// Mesh edge lengths (mm).
    #[arg(long, value_delimiter = ',', default_value = "1.0,0.7,0.5,0.35,0.25")]
    pub edges: Vec<f64>,
}

fn design(edge: f64, inner: f64, cut: bool) -> Design {
    let pattern = if cut {
        format!(r#","pattern":{{"n_c":10,"gap_rad":0.1,"inner_ratio":{inner}}}"#)
    } else {
        String::new()
    };
    serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.05{pattern},"mesh":{{"edge_mm":{edge}}}}}"#
    ))
    .expect("built-in design")
}

/// Runs the study.
pub fn run(a: GradientStudyArgs) -> Result<()> {
    if let Some(dir) = a.out.parent() {
        super::output::prepare_out_dir(dir)?;
    }
    let mut md = String::new();
    writeln!(
        md,
        "# Cut-geometry gradient: smooth coverage vs the conforming model\n"
    )?;
    writeln!(
        md,
        "Regenerate: `kiri-design gradient-study --edges {} --out {}`.\n\n\
         Paper kirigami disc (paper-vhb, R = 20 mm, n_c = 10, dθ = 0.1, r̄ = 0.4) at λ = 1.05, \
         objective: centre height H (mm). *Adjoint*: fixed uncut mesh, smooth top-layer coverage \
         (ramp half-width ε = edge), dH/dr̄ by one adjoint solve and the chain rule. *Conforming FD*: \
         cut-conforming meshes at r̄ = 0.38 and 0.42, each solved, (H₊ − H₋)/0.04.\n",
        a.edges
            .iter()
            .map(|e| e.to_string())
            .collect::<Vec<_>>()
            .join(","),
        a.out.display()
    )?;
    writeln!(md, "| edge (mm) | faces | H smooth (mm) | H conforming (mm) | dH/dr̄ adjoint | dH/dr̄ conforming FD | relative difference |")?;
    writeln!(md, "|---|---|---|---|---|---|---|")?;
    for &edge in &a.edges {
        eprintln!("edge {edge} mm ...");
        // Smooth model.
        let mut scene = Scene::new(&design(edge, 0.4, false))?;
        let pattern = SmoothPattern {
            radius_mm: 20.0,
            inner_ratio: 0.4,
            gaps: vec![0.1; 10],
            phase_rad: 0.0,
            width_mm: edge,
        };
        let cover = pattern.faces(&scene.mesh.vertices, &scene.mesh.faces);
        scene.coverage = cover.iter().map(|c| c.value).collect();
        let shell0 = scene.shell_at(1.0)?;
        let mut newton = NewtonSolver::new(&shell0, &scene.pins, Default::default())?;
        let flat = shell0.flat_state();
        let mut x = flat.clone();
        let scene_ref = &scene;
        kiri_shell::solve::continuation::continue_to(
            &mut newton,
            &Default::default(),
            "lambda",
            1.0,
            1.05,
            &mut x,
            &|t| scene_ref.shell_at(t).expect("reference faces checked"),
            &|sh, nw| nw.residual(sh, &flat).ok().filter(|g| *g > 0.0),
            &mut |_| {},
        )?;
        let s = sensitivities(&scene, &mut newton, &x, 1.05, &Height)?;
        let (d_r, _) = pattern.chain(&cover, &s.d_coverage);
        // Conforming FD.
        let h_at = |inner: f64| -> Result<f64> {
            let sim = simulate(&design(edge, inner, true), &mut |_| {})?;
            Ok(sim.metrics.map(|m| m.height_mm).unwrap_or(f64::NAN))
        };
        let (hp, hm, h0) = (h_at(0.42)?, h_at(0.38)?, h_at(0.4)?);
        let fd = (hp - hm) / 0.04;
        writeln!(
            md,
            "| {edge} | {} | {:.5} | {h0:.5} | {d_r:.4} | {fd:.4} | {:.3} |",
            scene.mesh.faces.len(),
            s.value,
            (d_r - fd).abs() / fd.abs()
        )?;
    }
    kiri_mesh::write_atomic(&a.out, md.as_bytes())
        .with_context(|| format!("writing {}", a.out.display()))?;
    super::output::print_stdout(&md)
}
