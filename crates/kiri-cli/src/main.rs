//! `kiri-design`: inverse design of soft kirigami composites. This binary exposes the
//! forward simulation and its benchmark; see `kiri-design --help`.

mod commands;

use clap::{Parser, Subcommand};

/// Inverse design of soft kirigami composites (prestretched bilayer discs with cut top
/// layers). Units everywhere: mm, kPa, rad; energies in kPa·mm³ (µJ).
#[derive(Parser)]
#[command(name = "kiri-design", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve for the equilibrium shape a design takes with no external load.
    Simulate(commands::simulate::SimulateArgs),
    /// Equilibrium branches in a parameter range: CSV, SVG diagram, critical points.
    Branches(commands::branches::BranchesArgs),
    /// Where the symmetric branch first loses stability (JSON on stdout).
    Critical(commands::critical::CriticalArgs),
    /// Write a target surface (OBJ) such as targets/hemisphere.obj.
    MakeTarget(commands::make_target::MakeTargetArgs),
    /// Smooth-coverage design gradient vs finite differences of the conforming model.
    GradientStudy(commands::gradient_study::GradientStudyArgs),
    /// Our results next to the paper's observations (Markdown report).
    PaperComparison(commands::paper::PaperArgs),
    /// Forward-solver benchmark; writes a Markdown report.
    Bench(commands::bench::BenchArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate(a) => commands::simulate::run(a),
        Command::Branches(a) => commands::branches::run(a),
        Command::Critical(a) => commands::critical::run(a),
        Command::PaperComparison(a) => commands::paper::run(a),
        Command::GradientStudy(a) => commands::gradient_study::run(a),
        Command::MakeTarget(a) => commands::make_target::run(a),
        Command::Bench(a) => commands::bench::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
