//! "Model error against a 3D solid": the uncut paper disc on its axisymmetric cup branch,
//! the cup height of the axisymmetric finite-strain solid (`kiri_shell::reference_solid`,
//! Mooney–Rivlin and neo-Hookean layers) beside the axisymmetric shell's with each layer
//! law, over λ. A section of the speed-vs-error report and a set of its own
//! (`bench --set model-error`).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use kiri_mesh::write_atomic;
use kiri_shell::design::{Design, MaterialLaw};
use kiri_shell::reduced::axisym::{Axisym, AxisymState};
use kiri_shell::reference_solid::{paper_disc, richardson_ratio2, SolidLaw};

use super::cpu::process_cpu_s;

/// The prestretches of the comparison.
pub const LAMBDAS: [f64; 7] = [1.001, 1.03, 1.05, 1.1, 1.2, 1.25, 1.3];
/// The solid's meshes, `(radial, per layer)` Q2 elements, each twice as fine as the last;
/// the last is the reference, the three together give the Richardson estimate.
pub const SOLID_MESHES: [(usize, usize); 3] = [(20, 1), (40, 2), (80, 4)];
/// Meridian elements of the axisymmetric shell (cubic Hermite; converged to ~1e-6).
pub const SHELL_ELEMENTS: usize = 64;

/// One λ of the comparison (heights in mm).
#[derive(Clone, Debug)]
pub struct Row {
    /// Prestretch.
    pub lambda: f64,
    /// Mooney–Rivlin solid on each of [`SOLID_MESHES`].
    pub mooney_rivlin: [f64; 3],
    /// Neo-Hookean solid on the finest mesh.
    pub neo_hookean_solid: f64,
    /// Axisymmetric shell, neo-Hookean layers.
    pub shell_neo_hookean: f64,
    /// Axisymmetric shell, St Venant–Kirchhoff layers.
    pub shell_stvk: f64,
}

impl Row {
    /// The reference height: the Mooney–Rivlin solid on the finest mesh (mm).
    pub fn reference(&self) -> f64 {
        self.mooney_rivlin[2]
    }

    /// Richardson `(H∞, order)` over the three solid meshes, if monotone.
    pub fn extrapolation(&self) -> Option<(f64, f64)> {
        richardson_ratio2(self.mooney_rivlin)
    }
}

/// The comparison with its CPU time (s).
#[derive(Clone, Debug)]
pub struct ModelError {
    /// One row per λ of [`LAMBDAS`].
    pub rows: Vec<Row>,
    /// CPU time of all the solves (s).
    pub cpu_s: f64,
}

fn solid_path(law: SolidLaw, mesh: (usize, usize)) -> Result<Vec<f64>> {
    eprintln!(
        "model error: solid ({law:?}), {} × {} Q2 elements ...",
        mesh.0, mesh.1
    );
    Ok(paper_disc(law, mesh.0, mesh.1)
        .solve_path(&LAMBDAS)?
        .iter()
        .map(|s| s.height_mm)
        .collect())
}

fn shell_path(law: MaterialLaw) -> Result<Vec<f64>> {
    eprintln!("model error: axisymmetric shell ({law:?}) ...");
    let mut d: Design = serde_json::from_str(
        r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.001}"#,
    )
    .context("built-in design")?;
    d.set_material_law(law);
    let model = Axisym::new(&d, SHELL_ELEMENTS, 1.0)?;
    let mut prev: Option<AxisymState> = None;
    let mut out = Vec::new();
    for &l in &LAMBDAS {
        let s = model.solve_to(l, prev.as_ref())?;
        out.push(s.height_mm());
        prev = Some(s);
    }
    Ok(out)
}

/// Solves everything (single thread; a few minutes of CPU).
pub fn measure() -> Result<ModelError> {
    let cpu0 = process_cpu_s();
    let mr: Vec<Vec<f64>> = SOLID_MESHES
        .iter()
        .map(|&m| solid_path(SolidLaw::MooneyRivlin, m))
        .collect::<Result<_>>()?;
    let nh = solid_path(SolidLaw::NeoHookean, SOLID_MESHES[2])?;
    let shell_nh = shell_path(MaterialLaw::NeoHookean)?;
    let shell_stvk = shell_path(MaterialLaw::Stvk)?;
    let rows = (0..LAMBDAS.len())
        .map(|i| Row {
            lambda: LAMBDAS[i],
            mooney_rivlin: [mr[0][i], mr[1][i], mr[2][i]],
            neo_hookean_solid: nh[i],
            shell_neo_hookean: shell_nh[i],
            shell_stvk: shell_stvk[i],
        })
        .collect();
    Ok(ModelError {
        rows,
        cpu_s: process_cpu_s() - cpu0,
    })
}

fn rel(a: f64, b: f64) -> String {
    format!("{:+.2}", 100.0 * (a - b) / b)
}

/// The report's section (Markdown) from a measured comparison; `command` regenerates it.
pub fn section(md: &mut String, m: &ModelError, command: &str) -> std::fmt::Result {
    let [coarse, mid, fine] = SOLID_MESHES;
    writeln!(md, "\n## Model error against a 3D solid\n")?;
    writeln!(
        md,
        "Regenerate alone: `{command}` ({:.0} s CPU). The uncut paper-vhb disc (R = 20 mm) on \
         its axisymmetric cup branch, reached by continuation in λ from flat (past λ ≈ 1.033 \
         that branch is unstable to the k = 2 mode in the full disc; the comparison follows it \
         all the same, as a test of the layer laws at finite strain). **Reference:** \
         the axisymmetric finite-strain solid of `kiri_shell::reference_solid` — the (R, Z) \
         meridian section of both layers, 9-node quadratic (Q2) elements, compressible \
         Mooney–Rivlin layers with the paper's constants (C1, C2, D1 of VHB 4910 and 4950; \
         the preset's small-strain E and ν are their tangent), the bottom layer prestretched \
         by λ through a multiplicative prestretch diag(λ, 1, λ), the layers bonded, hoop \
         stretch r/R. It is solved on {}×{}, {}×{} and {}×{} elements (radial × through each \
         layer); the finest is the reference, and Richardson extrapolation over the three \
         gives its discretization error. The neo-Hookean solid has C1 + C2 on Ī₁, C2 = 0 and \
         the same D1 (the same small-strain moduli), on the finest mesh. The shells are the \
         axisymmetric shell model (`--model axisym`, {SHELL_ELEMENTS} cubic Hermite \
         elements; the full shell agrees with it to its discretization error) with each \
         layer law. H: centre height over the rim of the bonded interface (mm); errors are \
         relative to the Mooney–Rivlin solid on the finest mesh.\n",
        m.cpu_s, coarse.0, coarse.1, mid.0, mid.1, fine.0, fine.1
    )?;
    writeln!(
        md,
        "| λ | solid MR H (mm) | its discretization error (%) | Richardson order | solid NH H (mm) | NH solid vs MR (%) | shell NH H (mm) | shell NH vs MR (%) | shell StVK H (mm) | shell StVK vs MR (%) |\n\
         |---|---|---|---|---|---|---|---|---|---|"
    )?;
    for r in &m.rows {
        let h = r.reference();
        let (disc, order) = match r.extrapolation() {
            Some((limit, p)) => (
                format!("{:.1e}", 100.0 * (h - limit).abs() / limit),
                format!("{p:.2}"),
            ),
            None => (
                format!(
                    "≲ {:.1e} (not monotone)",
                    100.0 * (r.mooney_rivlin[1] - h).abs() / h
                ),
                "–".into(),
            ),
        };
        writeln!(
            md,
            "| {} | {h:.5} | {disc} | {order} | {:.5} | {} | {:.5} | {} | {:.5} | {} |",
            r.lambda,
            r.neo_hookean_solid,
            rel(r.neo_hookean_solid, h),
            r.shell_neo_hookean,
            rel(r.shell_neo_hookean, h),
            r.shell_stvk,
            rel(r.shell_stvk, h)
        )?;
    }
    let worst = |f: &dyn Fn(&Row) -> f64| {
        m.rows
            .iter()
            .map(|r| (100.0 * (f(r) - r.reference()) / r.reference()).abs())
            .fold(0.0_f64, f64::max)
    };
    writeln!(
        md,
        "\nLargest |error| over λ: shell neo-Hookean {:.2}%, shell St Venant–Kirchhoff {:.2}%, \
         neo-Hookean solid {:.2}%.",
        worst(&|r| r.shell_neo_hookean),
        worst(&|r| r.shell_stvk),
        worst(&|r| r.neo_hookean_solid)
    )
}

/// `bench --set model-error`: measures and writes the section alone to `out`.
pub fn run(out: &Path, command: &str) -> Result<()> {
    let m = measure()?;
    let mut md = String::from(
        "# Shell layer laws against a 3D solid\n\nThe last section of the speed-vs-error report \
         (`kiri-design bench --set speed-vs-error`), written alone.\n",
    );
    section(&mut md, &m, command)?;
    write_atomic(out, md.as_bytes()).with_context(|| format!("writing {}", out.display()))?;
    super::super::output::print_stdout(&md)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The section renders one row per λ with the errors against the reference, and falls
    /// back to the last change where the solid's heights are not monotone.
    #[test]
    fn section_lists_every_lambda() {
        let rows = LAMBDAS
            .iter()
            .map(|&l| Row {
                lambda: l,
                mooney_rivlin: [1.02, 1.005, 1.0],
                neo_hookean_solid: 0.99,
                shell_neo_hookean: 1.01,
                shell_stvk: 1.1,
            })
            .chain(std::iter::once(Row {
                lambda: 1.4,
                mooney_rivlin: [1.0, 1.02, 1.01],
                neo_hookean_solid: 1.0,
                shell_neo_hookean: 1.0,
                shell_stvk: 1.0,
            }))
            .collect();
        let mut md = String::new();
        section(&mut md, &ModelError { rows, cpu_s: 1.0 }, "cmd").unwrap();
        assert!(md.contains("| 1.3 | 1.00000 |"), "{md}");
        assert!(md.contains("+10.00"), "{md}");
        assert!(md.contains("not monotone"), "{md}");
        assert!(md.contains("shell St Venant–Kirchhoff 10.00%"), "{md}");
    }
}
