//! `kiri-design bench`: the forward-solver benchmark (placeholder until filled).

use anyhow::Result;
use clap::Args;

/// Benchmark arguments.
#[derive(Args)]
pub struct BenchArgs {}

/// Runs the benchmark.
pub fn run(_a: BenchArgs) -> Result<()> {
    anyhow::bail!("not implemented yet")
}
