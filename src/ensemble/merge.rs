//! Merging run directories of one sweep (shards, or partial copies) into one ([`merge`]).

use crate::ensemble::records::{read_records, results_table, ImpactRecord};
use crate::ensemble::run::{lock_run_dir, open_run_dir};
use crate::ensemble::spec::{describe_differences, RunSpec};
use crate::ensemble::{EnsembleError, RECORDS_FILE, RESULTS_FILE, SPEC_JSON};
use crate::files::write_atomic;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// What a merge did.
#[derive(Clone, Debug, Serialize)]
pub struct MergeReport {
    pub out: PathBuf,
    pub inputs: usize,
    /// Pairs present in the merged run, of `total`.
    pub present: usize,
    pub total: usize,
    /// Records that repeated a pair with the same result (kept once).
    pub duplicates: usize,
}

impl fmt::Display for MergeReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: merged {} runs, {} of {} pairs present ({} duplicates dropped)",
            self.out.display(),
            self.inputs,
            self.present,
            self.total,
            self.duplicates
        )?;
        if self.present < self.total {
            write!(
                f,
                "; {} pairs missing: rerun the sweep with --out {} to complete it",
                self.total - self.present,
                self.out.display()
            )?;
        }
        Ok(())
    }
}

/// Joins run directories of one sweep (shards, or partial copies) into `out`: their specs must
/// agree apart from the shard; each pair is kept once (repeats must agree). `out` may be new,
/// empty, or a run of the same sweep whose records are kept. The inputs are only read.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<MergeReport, EnsembleError> {
    let first = inputs.first().ok_or(EnsembleError::NotRun {
        path: "(no input directories)".into(),
    })?;
    let out_canon = out.canonicalize().ok();
    // A merge runs nothing: it records no lanes.
    let base = RunSpec {
        lanes: None,
        ..RunSpec::load(first)?.whole()
    };
    let mut sources: Vec<(PathBuf, RunSpec)> = Vec::new();
    for dir in inputs {
        if out_canon.is_some() && dir.canonicalize().ok() == out_canon {
            return Err(EnsembleError::BadOut {
                path: out.display().to_string(),
                reason: "it is also one of the inputs".into(),
            });
        }
        let spec = RunSpec::load(dir)?;
        let diff = base.differences(&spec.whole());
        if !diff.is_empty() {
            return Err(EnsembleError::MergeMismatch {
                differences: describe_differences(
                    &diff,
                    &format!("in {}", first.display()),
                    &format!("in {}", dir.display()),
                ),
                a: first.display().to_string(),
                b: dir.display().to_string(),
            });
        }
        sources.push((dir.clone(), spec));
    }
    // The lock before reading `out`: a sweep still appending there would be read half-done.
    let _lock = lock_run_dir(out)?;
    if out.join(SPEC_JSON).exists() {
        let spec = RunSpec::load(out)?;
        let diff = base.differences(&spec);
        if !diff.is_empty() {
            return Err(EnsembleError::MergeMismatch {
                differences: describe_differences(
                    &diff,
                    &format!("in {}", first.display()),
                    &format!("in {}", out.display()),
                ),
                a: first.display().to_string(),
                b: out.display().to_string(),
            });
        }
        sources.push((out.to_path_buf(), spec));
    }
    let mut merged: BTreeMap<usize, ImpactRecord> = BTreeMap::new();
    let mut duplicates = 0;
    for (dir, spec) in &sources {
        let recs = read_records(dir, spec)?;
        duplicates += recs.duplicates;
        for r in recs.records {
            match merged.get(&r.pair) {
                Some(old) if old.same_result(&r) => duplicates += 1,
                Some(_) => {
                    return Err(EnsembleError::Conflict {
                        path: dir.join(RECORDS_FILE).display().to_string(),
                        psi1: r.psi1,
                        disk: r.disk,
                    })
                }
                None => {
                    merged.insert(r.pair, r);
                }
            }
        }
    }
    open_run_dir(out, &base)?;
    let records: Vec<ImpactRecord> = merged.into_values().collect();
    let mut lines = String::new();
    for r in &records {
        lines.push_str(&serde_json::to_string(r).expect("a record serialises"));
        lines.push('\n');
    }
    write_atomic(&out.join(RECORDS_FILE), lines.as_bytes())?;
    write_atomic(&out.join(RESULTS_FILE), &results_table(&records))?;
    Ok(MergeReport {
        out: out.to_path_buf(),
        inputs: inputs.len(),
        present: records.len(),
        total: base.pairs(),
        duplicates,
    })
}
