//! `bench --set contact-stack`: two strips pressed together (kiri-shell's
//! [`kiri_shell::stack`]) against one strip alone, over meshes and loads, one thread. Reports
//! how the stack shares the load (the lower strip's deflection over one strip's, ½ for
//! frictionless sheets of equal stiffness), whether the load goes through the barrier, the
//! least gap, and what the contact work costs.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use kiri_mesh::write_atomic;
use kiri_shell::solve::contact::ContactSettings;
use kiri_shell::stack::{press_stack, StackSpec};

/// The rows: mesh edge (mm) and pressure (kPa).
const ROWS: &[(f64, f64)] = &[
    (0.75, 6e-5),
    (0.5, 6e-5),
    (0.375, 6e-5),
    (0.5, 3e-4),
    (0.5, 1.5e-3),
];

/// Runs the set and writes the Markdown report to `out`; `command` regenerates it.
pub fn run(out: &Path, command: &str) -> Result<()> {
    let spec = |edge_mm: f64, pressure_kpa: f64, sheets: usize| StackSpec {
        length_mm: 30.0,
        width_mm: 3.0,
        thickness_mm: 0.5,
        youngs_kpa: 300.0,
        poisson: 0.3,
        edge_mm,
        pressure_kpa,
        sheets,
        contact: ContactSettings::default(),
    };
    let mut md = String::new();
    writeln!(md, "# Two sheets pressed together\n")?;
    writeln!(
        md,
        "Regenerate: `{command}` (one thread; wall times depend on the machine's load).\n\n\
         A strip (30 × 3 × 0.5 mm, E = 300 kPa, ν = 0.3, neo-Hookean, no natural curvature) \
         lies on an identical strip that is simply supported (its end lines held in z); a \
         uniform pressure p pushes the upper strip down. Only the contact barrier can carry \
         the upper strip's load (its in-plane rigid motions are pinned, nothing holds it in \
         z), and the two sheets start d̂/2 apart. \"One strip\" is the lower strip alone under \
         the same load; the beam value is 5 q L⁴ / (384 E I) with q = p w, I = w h³ / 12 \
         (a plate strip is stiffer by up to 1/(1 − ν²) = 1.099). Frictionless sheets of equal \
         stiffness bent to the same curvature carry equal shares of the moment, so the \
         stack's deflection over one strip's is ½ in linear theory. Deflections are those \
         of the mid-span centre-line point; the gap is the least distance from an upper-strip \
         vertex to the lower strip minus h (the facing surfaces' clearance); crossings are \
         counted by the independent triangle–triangle check.\n"
    )?;
    writeln!(
        md,
        "| edge (mm) | faces (stack) | p (kPa) | one strip δ₁ (mm) | beam value (mm) | lower strip δ (mm) | upper strip δ (mm) | δ / δ₁ | load (mN) | barrier force on upper strip (mN) | support reaction (mN) | least gap (mm) | d̂ (mm) | active pairs | crossing pairs | Newton it. (stack) | wall (s) | in contact work |"
    )?;
    writeln!(md, "|{}", "---|".repeat(18))?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    for &(edge, p) in ROWS {
        let (one, two) = pool.install(|| -> Result<_> {
            let one = press_stack(&spec(edge, p, 1)).context("one strip")?;
            let two = press_stack(&spec(edge, p, 2)).context("the stack")?;
            Ok((one, two))
        })?;
        let c = two.contact.as_ref().context("the stack's contact report")?;
        eprintln!(
            "contact-stack: edge {edge} mm, p {p:e} kPa: {:.1} s",
            two.wall_s
        );
        writeln!(
            md,
            "| {edge} | {} | {p:e} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4e} | {:.4e} | {:.4e} | {:.4} | {:.4} | {} | {} | {} | {:.2} | {:.0}% |",
            two.faces,
            one.deflection_mm[0],
            one.beam_deflection_mm,
            two.deflection_mm[0],
            two.deflection_mm[1],
            two.deflection_mm[0] / one.deflection_mm[0],
            two.load_mn,
            two.contact_force_mn,
            two.support_reaction_mn,
            two.min_gap_mm.unwrap_or(f64::NAN),
            c.dhat_mm,
            c.active_pairs,
            two.intersecting_pairs,
            two.newton.iterations,
            two.wall_s,
            100.0 * c.time_s / two.wall_s.max(1e-12),
        )?;
    }
    writeln!(
        md,
        "\nThe last row (δ₁ / L = 0.15) is outside the linear range, where the ½ of \
         linear theory no longer applies; the sheets still do not cross."
    )?;
    write_atomic(out, md.as_bytes()).with_context(|| format!("writing {}", out.display()))?;
    super::output::print_stdout(&md)
}
