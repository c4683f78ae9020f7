//! `kiri-design paper-comparison`: our model next to the paper's observations
//! (Zavodnik et al., *Soft kirigami composites*), written as Markdown.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use kiri_shell::design::Design;
use kiri_shell::stability::branches::{equilibria_at, trace_branches, BranchSettings};
use kiri_shell::stability::critical::{find_critical, CriticalSettings};

/// Compare with the paper: the uncut paper-vhb disc at the paper's four λ (every stable
/// state multi-start finds, its k, energy), its critical λ; the kirigami disc (n_c = 10,
/// r̄ = 0.4, dθ = 0.1): branches, H/R and ΔE = E_k0 − E_k2 vs λ.
#[derive(Args)]
pub struct PaperArgs {
    /// Report file (the committed copy is regenerated with `--out results/paper_comparison.md`).
    #[arg(long, default_value = "out/paper_comparison.md")]
    pub out: PathBuf,
    /// Mesh edge length (mm).
    #[arg(long, default_value_t = 1.5)]
    pub edge_mm: f64,
}

fn design(edge: f64, cut: bool) -> Design {
    let pattern = if cut {
        r#","pattern":{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4}"#
    } else {
        ""
    };
    serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1{pattern},"mesh":{{"edge_mm":{edge}}}}}"#
    ))
    .expect("built-in design")
}

/// The kirigami disc released from flat at λ = 1.2, 1.25, 1.3 without and with self-contact
/// (contact `auto` off in the first, on from the start in the second): which state it
/// reaches, whether it passes through itself, and what contact did.
fn contact_section(md: &mut String, edge: f64) -> Result<()> {
    writeln!(
        md,
        "\n## Self-contact: the kirigami disc released from flat\n\n\
         Continuation from flat to λ on the same mesh, the contact-free model and the model with \
         the IPC barrier (petals and gap strips cannot pass through each other). The paper's \
         near-hemispherical cap at λ ≈ 1.25 would have H/R ≈ 0.6.\n\n\
         | λ | contact | k | H/R | energy | stable | intersecting pairs | least clearance (mm) | active contact pairs | wall (s) |\n\
         |---|---|---|---|---|---|---|---|---|---|"
    )?;
    for lambda in [1.2, 1.25, 1.3] {
        for contact in [false, true] {
            eprintln!("kirigami disc at λ = {lambda}, contact {contact} ...");
            let mut d = design(edge, true);
            d.set_param(lambda);
            let c = &mut d.solver_mut().contact;
            c.enabled = contact;
            c.auto = false;
            let on = if contact { "on" } else { "off" };
            match kiri_shell::forward::simulate(&d, &mut |_| {}) {
                Ok(sim) => {
                    let s = sim.summary();
                    let opt = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.3}"));
                    writeln!(
                        md,
                        "| {lambda} | {on} | {} | {} | {:.2} | {} | {} | {} | {} | {:.1} |",
                        s.mode_k.map_or("—".to_string(), |k| k.to_string()),
                        s.height_mm
                            .map_or("—".to_string(), |h| format!("{:.4}", h / 20.0)),
                        s.energy,
                        sim.inertia.negative == 0,
                        s.self_intersections,
                        opt(s.min_clearance_mm),
                        sim.contact
                            .as_ref()
                            .map_or("—".to_string(), |r| r.active_pairs.to_string()),
                        sim.wall_s
                    )?;
                }
                Err(e) => writeln!(md, "| {lambda} | {on} | failed: {e} | | | | | | | |")?,
            }
        }
    }
    Ok(())
}

/// Runs the command.
pub fn run(a: PaperArgs) -> Result<()> {
    if let Some(dir) = a.out.parent() {
        super::output::prepare_out_dir(dir)?;
    }
    let start = std::time::Instant::now();
    let mut md = String::new();
    writeln!(
        md,
        "# Comparison with the paper (Zavodnik et al., soft kirigami composites)\n"
    )?;
    writeln!(
        md,
        "Regenerate: `kiri-design paper-comparison --edge-mm {edge} --out {out}`.\n\
         Model: discrete mid-edge shell, neo-Hookean layers, exact prestrain law, \
         paper-vhb preset, R = 20 mm, mesh edge {edge} mm. Energies in kPa·mm³.\n",
        out = a.out.display(),
        edge = a.edge_mm,
    )?;
    // Uncut disc.
    let uncut = design(a.edge_mm, false);
    writeln!(md, "## Uncut disc\n")?;
    eprintln!("uncut disc: critical λ ...");
    match find_critical(&uncut, &CriticalSettings::default()) {
        Ok(c) => {
            let precision = if c.last_change.is_finite() {
                format!("precision {:.1e}", c.last_change)
            } else {
                // One extrapolation only: the last sample was already close to critical.
                let mu = |s: Option<&kiri_shell::stability::critical::BranchSample>| {
                    s.map_or(f64::NAN, |s| s.lowest_eigenvalue)
                };
                format!(
                    "one extrapolation: the lowest eigenvalue fell from {:.1e} to {:.1e} over the samples",
                    mu(c.samples.first()),
                    mu(c.samples.last())
                )
            };
            writeln!(
                md,
                "The axisymmetric cup loses stability at **λ_c = {:.4}** to a k = {} mode \
                 (lowest eigenvalue extrapolated to zero from the stable side, {precision}).\n",
                c.critical, c.mode_k
            )?
        }
        Err(e) => writeln!(md, "Critical λ: not found ({e}).\n")?,
    }
    writeln!(
        md,
        "Stable states found at the paper's λ (continuation from flat, then k-fold rim-wave \
         perturbations k = 2…5 of amplitude 5% R, minimized), lowest energy first:\n"
    )?;
    writeln!(md, "| λ | paper's observed k | found: k (energy, H/R) |")?;
    writeln!(md, "|---|---|---|")?;
    for (lam, k_paper) in [(1.015, 0), (1.064, 2), (1.108, 3), (1.167, 4)] {
        eprintln!("uncut disc at λ = {lam} ...");
        let found = match equilibria_at(&uncut, lam, &[2, 3, 4, 5], 0.05) {
            Ok(f) => f
                .iter()
                .map(|p| {
                    format!(
                        "k = {} ({:.1}, {:.3})",
                        p.mode_k,
                        p.energy,
                        p.height_mm / 20.0
                    )
                })
                .collect::<Vec<_>>()
                .join("; "),
            Err(e) => format!("failed: {e}"),
        };
        writeln!(md, "| {lam} | {k_paper} | {found} |")?;
    }
    // Kirigami disc.
    writeln!(
        md,
        "\n## Kirigami disc (n_c = 10, r̄ = 0.4, dθ = 0.1, α = 0.134)\n"
    )?;
    eprintln!("kirigami disc: branches 1.0 → 1.3 ...");
    let settings = BranchSettings {
        from: 1.0,
        to: 1.3,
        intervals: 12,
        starts_at: vec![1.15, 1.25],
        modes: vec![2, 3],
        amplitude: 0.05,
        ..Default::default()
    };
    match trace_branches(&design(a.edge_mm, true), &settings) {
        Ok(r) => {
            writeln!(md, "Branches ({:.0} s, {} faces):\n", r.wall_s, r.faces)?;
            for (i, o) in r.origins.iter().enumerate() {
                writeln!(md, "- branch {i}: {o}")?;
            }
            writeln!(
                md,
                "\n| branch | λ | k | stable | H/R | energy | intersecting pairs |"
            )?;
            writeln!(md, "|---|---|---|---|---|---|---|")?;
            for p in &r.points {
                writeln!(
                    md,
                    "| {} | {:.3} | {} | {} | {:.4} | {:.2} | {} |",
                    p.branch,
                    p.param,
                    p.mode_k,
                    p.stable,
                    p.height_mm / 20.0,
                    p.energy,
                    p.self_intersections
                )?;
            }
            // ΔE = E_k0 − E_k2 at common λ.
            writeln!(md, "\nΔE = E(k = 0) − E(k = 2) where both exist:\n")?;
            writeln!(md, "| λ | E_k0 | E_k2 | ΔE | favoured |")?;
            writeln!(md, "|---|---|---|---|---|")?;
            let mut lams: Vec<f64> = r.points.iter().map(|p| p.param).collect();
            lams.sort_by(f64::total_cmp);
            lams.dedup();
            let mut window: Vec<f64> = Vec::new();
            for lam in lams {
                let at = |k: usize| {
                    r.points
                        .iter()
                        .filter(|p| p.param == lam && p.mode_k == k)
                        .map(|p| p.energy)
                        .fold(f64::INFINITY, f64::min)
                };
                let (e0, e2) = (at(0), at(2));
                if e0.is_finite() && e2.is_finite() {
                    let d = e0 - e2;
                    if d > 0.0 {
                        window.push(lam);
                    }
                    writeln!(
                        md,
                        "| {lam:.3} | {e0:.2} | {e2:.2} | {d:.3} | {} |",
                        if d > 0.0 { "k = 2" } else { "k = 0" }
                    )?;
                }
            }
            match (window.first(), window.last()) {
                (Some(a0), Some(a1)) => writeln!(
                    md,
                    "\nk = 2 has the lower energy for sampled λ in [{a0:.3}, {a1:.3}] (paper: about 1.15–1.30)."
                )?,
                _ => writeln!(md, "\nNo sampled λ where both branches exist with k = 2 lower.")?,
            }
            for b in &r.bifurcations {
                writeln!(
                    md,
                    "\nBifurcation of the n_c-fold branch: λ = {:.4} (k = {}).",
                    b.param, b.mode_k
                )?;
            }
            for c in &r.crossings {
                writeln!(
                    md,
                    "Energy crossing: λ = {:.4} between branches {} (k = {}) and {} (k = {}).",
                    c.param, c.branches[0], c.modes[0], c.branches[1], c.modes[1]
                )?;
            }
        }
        Err(e) => writeln!(md, "Branch study failed: {e}")?,
    }
    contact_section(&mut md, a.edge_mm)?;
    md.push_str(&format!(
        "\n## Where this differs from the paper, and why it may\n\n\
         - **Model.** The paper's theory is Föppl–von Kármán with the linear prestrain S = −(λ−1)I; \
         ours is a finite-rotation shell with the exact rest metric ā/λ², the stretched layer thinned \
         by λ², neo-Hookean layers from the Mooney–Rivlin small-strain moduli (D1 read in MPa⁻¹). \
         Nothing is fitted to the paper.\n\
         - **Mode sequence of the uncut disc.** Multi-start from k = 2…5 rim waves of 5% R relaxes to the \
         states listed; the paper's k = 3 (λ = 1.108) and k = 4 (λ = 1.167) shapes are not found as separate \
         minima here (larger perturbations, a finer mesh or the experiment's imperfections may be needed).\n\
         - **Kirigami disc.** Our n_c-fold branch loses stability to k = 2 (bifurcation above) earlier than \
         the paper's window; the symmetric branch past it is followed with the critical pair held fixed \
         until another mode goes critical (the bordered Newton stalls there; where it is not found, no ΔE \
         is listed), so ΔE is sampled only where both branches were computed. Past λ ≈ 1.2 the minimizer reaches nearly flat k = 3 saddles \
         (H/R < 0.01), not the paper's near-hemispherical cap. The bare gap strips are strongly \
         compressed there (on meshes that resolve the gaps St Venant–Kirchhoff elements collapse, one \
         reason neo-Hookean layers are the default). The branches above are of the contact-free \
         model; the section on self-contact gives the states released with the barrier on.\n\
         - **Mesh.** Edge {} mm (coarse, to keep the study to a few minutes); which local minimum is reached \
         depends on the path, as the paper notes for its FE.\n",
        a.edge_mm
    ));
    writeln!(
        md,
        "\nTotal wall time: {:.0} s.",
        start.elapsed().as_secs_f64()
    )?;
    kiri_mesh::write_atomic(&a.out, md.as_bytes())
        .with_context(|| format!("writing {}", a.out.display()))?;
    super::output::print_stdout(&md)
}
