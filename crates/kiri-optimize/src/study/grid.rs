//! The machinery every grid study shares: a study directory claimed by its settings
//! (`study.json`), points solved in parallel (longest first) and appended to
//! `points.jsonl` as they finish, a rerun that skips finished points, `--shard i/N`, the
//! points file rewritten in the study's order at the end, the map written from the file as
//! read back, and [`merge_grid`] of shard directories. A study says what its points, its
//! records, its order and its map are ([`GridStudy`]).

use std::cmp::Ordering;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::store::{self, load_records, LoadedPoints, PointWriter, StoredPoint};
use super::{io_err, Event, InvalidStudy, Shard, StudyError, StudyModel, StudyOutcome};
use super::{POINTS_FILE, SETTINGS_FILE};

/// A study over a grid of points, each solved on its own.
pub trait GridStudy: Sync {
    /// One point's parameters.
    type Point: Send + Sync;
    /// One finished point, as a line of `points.jsonl`.
    type Record: StoredPoint + Send + Sync;

    /// Checks every setting; the error names the one at fault.
    fn validate(&self) -> Result<(), InvalidStudy>;
    /// Every point, in the study's order.
    fn points(&self) -> Vec<Self::Point>;
    /// The key of point `p` (what its record's [`StoredPoint::key`] is).
    fn key(&self, p: &Self::Point) -> String;
    /// Relative cost of point `p` (the longest run first).
    fn cost(&self, p: &Self::Point) -> f64;
    /// Solves point `p`; a failure is a record that says why, not an error.
    fn solve(&self, p: &Self::Point) -> Self::Record;
    /// `study.json`'s text: the settings every point shares.
    fn settings_text(&self) -> String;
    /// The study's order of records (that of [`Self::points`]).
    fn order(a: &Self::Record, b: &Self::Record) -> Ordering;
    /// Writes the map files of `records` (in order) into `dir`, each atomically.
    fn write_map(dir: &Path, records: &[Self::Record]) -> Result<(), StudyError>;
}

/// Writes `study.json` into `dir`, or checks that the one there holds the same settings.
pub(crate) fn claim_dir(dir: &Path, settings: &str) -> Result<(), StudyError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let path = dir.join(SETTINGS_FILE);
    match std::fs::read_to_string(&path) {
        Ok(old) => {
            let parse = |s: &str| parse_settings(s).ok();
            if parse(&old).is_none() || parse(&old) != parse(settings) {
                return Err(StudyError::Mismatch(format!(
                    "{} holds a study with other settings (its {SETTINGS_FILE} differs from \
                     this run's); use another output directory",
                    dir.display()
                )));
            }
            Ok(())
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            kiri_mesh::write_atomic(&path, settings.as_bytes()).map_err(io_err(&path))
        }
        Err(e) => Err(io_err(&path)(e)),
    }
}

/// A `study.json` as JSON, compared as such; one written before studies had a model (no
/// `model` field) ran the full disc, and is read as `"model": "full"`. The base design is
/// read as a design and written again, so a setting added since (with its default) does
/// not make an older study directory look like another study.
pub(crate) fn parse_settings(text: &str) -> Result<serde_json::Value, serde_json::Error> {
    let mut v: serde_json::Value = serde_json::from_str(text)?;
    if let Some(o) = v.as_object_mut() {
        o.entry("model")
            .or_insert_with(|| StudyModel::legacy().name().into());
        if let Some(base) = o.get_mut("base") {
            let design: kiri_shell::design::Design = serde_json::from_value(base.clone())?;
            *base = serde_json::to_value(&design)?;
        }
    }
    Ok(v)
}

/// The study a directory holds: the `study` field of its `study.json` (`alpha-lambda`,
/// `kappa0`).
pub fn study_kind(dir: &Path) -> Result<String, StudyError> {
    let sp = dir.join(SETTINGS_FILE);
    let text = match std::fs::read_to_string(&sp) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(StudyError::Mismatch(format!(
                "{} is not a study directory (no {SETTINGS_FILE})",
                dir.display()
            )))
        }
        Err(e) => return Err(io_err(&sp)(e)),
    };
    let v = parse_settings(&text).map_err(|e| {
        StudyError::Mismatch(format!("{} is not a study's settings: {e}", sp.display()))
    })?;
    v.get("study")
        .and_then(|s| s.as_str())
        .map(str::to_string)
        .ok_or_else(|| {
            StudyError::Mismatch(format!(
                "{} names no study (no `study` field)",
                sp.display()
            ))
        })
}

/// Rewrites the points file (atomically) with its lines in the study's order, so that its
/// content does not depend on the order points finished in.
fn rewrite_sorted<S: GridStudy>(
    path: &Path,
    loaded: &LoadedPoints<S::Record>,
) -> Result<(), StudyError> {
    let mut lines: Vec<&(S::Record, String)> = loaded.records.iter().collect();
    lines.sort_by(|(a, _), (b, _)| S::order(a, b));
    let text: Vec<&str> = lines.iter().map(|(_, l)| l.as_str()).collect();
    store::rewrite_points(path, &text).map_err(io_err(path))
}

/// Runs the points of `study` that `shard` holds into `dir`, skipping points already in its
/// points file, then writes the map of the shard's points. The current rayon pool runs
/// the points, longest first.
pub fn run_grid<S: GridStudy>(
    study: &S,
    dir: &Path,
    shard: Shard,
    progress: &(dyn Fn(Event<'_, S::Record>) + Sync),
) -> Result<StudyOutcome<S::Record>, StudyError> {
    let start = Instant::now();
    study.validate()?;
    claim_dir(dir, &study.settings_text())?;
    let points_path = dir.join(POINTS_FILE);
    let loaded: LoadedPoints<S::Record> =
        load_records(&points_path).map_err(io_err(&points_path))?;
    let mine: Vec<S::Point> = study
        .points()
        .into_iter()
        .enumerate()
        .filter(|(i, _)| shard.holds(*i))
        .map(|(_, p)| p)
        .collect();
    let keys: std::collections::BTreeSet<String> = mine.iter().map(|p| study.key(p)).collect();
    let total = mine.len();
    let (todo, finished): (Vec<S::Point>, Vec<S::Point>) = {
        let done = loaded.by_key();
        mine.into_iter()
            .partition(|p| !done.contains_key(study.key(p).as_str()))
    };
    progress(Event::Started {
        total,
        finished: finished.len(),
        dropped: loaded.dropped,
    });
    let writer = PointWriter::open(&points_path, &loaded).map_err(io_err(&points_path))?;
    let done = std::sync::atomic::AtomicUsize::new(finished.len());
    let write_failure: std::sync::Mutex<Option<std::io::Error>> = std::sync::Mutex::new(None);
    let solved = todo.len();
    crate::schedule::map_longest_first(
        todo,
        |p| study.cost(p),
        |p| {
            let rec = study.solve(&p);
            if let Err(e) = writer.append(&rec) {
                if let Ok(mut g) = write_failure.lock() {
                    g.get_or_insert(e);
                }
                return;
            }
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(Event::Point {
                done: n,
                total,
                record: &rec,
                elapsed_s: start.elapsed().as_secs_f64(),
            });
        },
    );
    drop(writer);
    if let Some(e) = write_failure.into_inner().ok().flatten() {
        return Err(io_err(&points_path)(e));
    }
    // The map is built from the file as written, so a resumed run and an uninterrupted one
    // print the same numbers.
    let loaded: LoadedPoints<S::Record> =
        load_records(&points_path).map_err(io_err(&points_path))?;
    let mut records: Vec<S::Record> = loaded
        .records
        .iter()
        .filter(|(r, _)| keys.contains(r.key()))
        .map(|(r, _)| r.clone())
        .collect();
    records.sort_by(S::order);
    rewrite_sorted::<S>(&points_path, &loaded)?;
    S::write_map(dir, &records)?;
    Ok(StudyOutcome {
        records,
        solved,
        skipped: finished.len(),
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// What [`merge_grid`] joined.
#[derive(Clone, Debug)]
pub struct MergeOutcome<R = super::PointRecord> {
    /// The joined points in the study's order.
    pub records: Vec<R>,
    /// Points found in more than one directory (the first directory's record is kept).
    pub repeated: usize,
    /// Points-file lines dropped as torn or unreadable.
    pub dropped: usize,
}

/// Joins study directories (shards) of study `S` into `out`: their `study.json` must agree
/// (and be `S`'s kind, `kind`); `out` gets that `study.json`, every point once (the first
/// directory's if repeated) in the study's order, and the map of them all.
pub fn merge_grid<S: GridStudy>(
    kind: &str,
    dirs: &[PathBuf],
    out: &Path,
) -> Result<MergeOutcome<S::Record>, StudyError> {
    if dirs.is_empty() {
        return Err(StudyError::Mismatch("no study directories to merge".into()));
    }
    let mut settings: Option<(String, serde_json::Value, &Path)> = None;
    let mut lines: Vec<(S::Record, String)> = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    let (mut repeated, mut dropped) = (0, 0);
    for d in dirs {
        let found = study_kind(d)?;
        if found != kind {
            return Err(StudyError::Mismatch(format!(
                "{} holds a study of kind `{found}`, not `{kind}`",
                d.display()
            )));
        }
        let sp = d.join(SETTINGS_FILE);
        let text = std::fs::read_to_string(&sp).map_err(io_err(&sp))?;
        let value = parse_settings(&text).map_err(|e| {
            StudyError::Mismatch(format!("{} is not a study's settings: {e}", sp.display()))
        })?;
        match &settings {
            None => settings = Some((text, value, d)),
            Some((_, v, first)) if *v != value => {
                return Err(StudyError::Mismatch(format!(
                    "{} and {} hold studies with different settings ({SETTINGS_FILE} differs)",
                    first.display(),
                    d.display()
                )))
            }
            Some(_) => {}
        }
        let pp = d.join(POINTS_FILE);
        let loaded: LoadedPoints<S::Record> = load_records(&pp).map_err(io_err(&pp))?;
        dropped += loaded.dropped;
        for (r, l) in loaded.records {
            if seen.insert(r.key().to_string()) {
                lines.push((r, l));
            } else {
                repeated += 1;
            }
        }
    }
    let text = settings.map(|s| s.0).unwrap_or_default();
    claim_dir(out, &text)?;
    let pp = out.join(POINTS_FILE);
    // Points already in `out` (a merge into one of the shards, or a rerun) are kept.
    let existing: LoadedPoints<S::Record> = load_records(&pp).map_err(io_err(&pp))?;
    for (r, l) in existing.records {
        if seen.insert(r.key().to_string()) {
            lines.push((r, l));
        }
    }
    rewrite_sorted::<S>(
        &pp,
        &LoadedPoints {
            records: lines,
            dropped: 0,
        },
    )?;
    // Read back, as a run does, so that the map prints what the file holds.
    let loaded: LoadedPoints<S::Record> = load_records(&pp).map_err(io_err(&pp))?;
    let mut records: Vec<S::Record> = loaded.records.into_iter().map(|(r, _)| r).collect();
    records.sort_by(S::order);
    S::write_map(out, &records)?;
    Ok(MergeOutcome {
        records,
        repeated,
        dropped,
    })
}

#[cfg(test)]
mod tests {
    use super::parse_settings;

    /// A study.json written before `solver.continuation.branch_switch` existed reads as the
    /// same settings as one written with its default.
    #[test]
    fn a_setting_added_with_its_default_keeps_the_study() {
        let design: kiri_shell::design::Design = serde_json::from_str(
            r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1,
                "pattern":{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4}}"#,
        )
        .unwrap();
        let now = serde_json::json!({"study": "alpha-lambda", "model": "sector", "base": design});
        let mut old = now.clone();
        let removed = old["base"]["solver"]["continuation"]
            .as_object_mut()
            .unwrap()
            .remove("branch_switch");
        assert!(removed.is_some());
        assert_ne!(old, now);
        assert_eq!(
            parse_settings(&old.to_string()).unwrap(),
            parse_settings(&now.to_string()).unwrap()
        );
    }
}
