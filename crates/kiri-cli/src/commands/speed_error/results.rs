//! The measured series of the speed-vs-error benchmark: each option's runs over the meshes,
//! its reference run and every run's errors against it.

use anyhow::Result;

use super::cases::{Case, SeriesSpec};
use super::measure::{Comparer, Errors, MeshRun, Solved};

/// One option of a case over its meshes.
pub struct SeriesResult {
    /// What was run.
    pub spec: SeriesSpec,
    /// The runs, coarse to fine.
    pub runs: Vec<MeshRun>,
    /// Index into `runs` of the reference: the finest mesh that converged.
    pub reference: Option<usize>,
    /// Each run's errors against the reference (`None` for a failed run).
    pub errors: Vec<Option<Errors>>,
}

/// A case and its series.
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// Its options, in the case's order (the default first).
    pub series: Vec<SeriesResult>,
}

impl SeriesResult {
    /// Compares `runs` with the finest converged one.
    pub fn new(spec: SeriesSpec, runs: Vec<MeshRun>) -> Result<SeriesResult> {
        let reference = runs.iter().rposition(|r| r.outcome.is_ok());
        let errors = match reference {
            Some(i) => {
                let cmp = Comparer::new(solved(&runs[i]).expect("reference converged"))?;
                runs.iter()
                    .map(|r| r.outcome.as_ref().ok().map(|s| cmp.errors(s)))
                    .collect()
            }
            None => vec![None; runs.len()],
        };
        Ok(SeriesResult {
            spec,
            runs,
            reference,
            errors,
        })
    }

    /// The reference run's solution.
    pub fn reference_run(&self) -> Option<&Solved> {
        self.reference.and_then(|i| solved(&self.runs[i]))
    }

    /// CPU time of the coarsest converged run (s), the unit of the CPU ratios.
    pub fn coarsest_cpu_s(&self) -> Option<f64> {
        self.runs.iter().find_map(|r| solved(r).map(|s| s.cpu_s))
    }
}

/// The solution of a run, if it converged.
pub fn solved(r: &MeshRun) -> Option<&Solved> {
    r.outcome.as_ref().ok()
}
