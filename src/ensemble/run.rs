//! Running a sweep ([`sweep`]): every pair of the share that `impacts.jsonl` lacks, on a rayon
//! pool ([`pool`]), one writer thread appending the records, a progress bar; then `results.csv`.

use crate::ensemble::lanes::{choose_lanes, LaneChoice};
use crate::ensemble::lock::{RunLock, LOCK_FILE};
use crate::ensemble::records::{read_records, results_table, run_disk, ImpactRecord};
use crate::ensemble::spec::Pair;
use crate::ensemble::spec::{describe_differences, RunSpec};
use crate::ensemble::{io, EnsembleError, RECORDS_FILE, RESULTS_FILE, SPEC_JSON};
use crate::files::write_atomic;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt;
use std::fs::{self, OpenOptions};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Instant;

/// Options of a sweep that do not change its results.
#[derive(Clone, Debug, Default)]
pub struct SweepOptions {
    /// Worker threads; `None` for all cores.
    pub threads: Option<usize>,
    /// No progress bar (it is also hidden when standard error is not a terminal).
    pub quiet: bool,
    /// Impacts of one disk integrated together, one per SIMD lane
    /// ([`crate::model::batch::run_angles`]): 0 for the count this processor runs fastest, measured
    /// ([`crate::ensemble::lanes`]), 1 for one impact at a time. The results are the same bits
    /// either way.
    pub lanes: usize,
    /// Called once the directory is opened and its records read, before any impact runs: what
    /// is done and what will run (the command line prints it on a resume).
    pub on_start: Option<fn(&SweepStart)>,
}

/// A sweep's state as it starts ([`SweepOptions::on_start`]).
#[derive(Clone, Debug, Serialize)]
pub struct SweepStart {
    pub dir: PathBuf,
    /// Pairs of this directory's share.
    pub share: usize,
    /// Pairs recorded before this run (finished or failed).
    pub already_done: usize,
    /// Pairs this run will run.
    pub to_run: usize,
    /// Whether a torn last line of `impacts.jsonl` (a kill mid-write) was dropped.
    pub torn_line_dropped: bool,
    /// The disks per angle of the run before this sweep grew it, if it did.
    pub grown_from: Option<usize>,
    /// The lanes this run takes, and how they were chosen.
    pub lanes: LaneChoice,
}

impl fmt::Display for SweepStart {
    /// `DIR: 2 of 28 pairs already done, 26 to run now`, with what a kill keeps where a run
    /// stopped part way (not where it grew).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} of {} pairs already done, {} to run now",
            self.dir.display(),
            self.already_done,
            self.share,
            self.to_run
        )?;
        if let Some(disks) = self.grown_from {
            write!(f, " (grown from {disks} disks per angle)")?;
        }
        if self.torn_line_dropped {
            write!(
                f,
                " (a torn last line of impacts.jsonl is dropped and rerun)"
            )?;
        }
        if self.already_done > 0 && self.to_run > 0 && self.grown_from.is_none() {
            write!(
                f,
                " (an interrupted sweep keeps only the impacts it had finished: those under way \
                 when it stopped run again from their start)"
            )?;
        }
        Ok(())
    }
}

/// What a sweep did.
#[derive(Clone, Debug, Serialize)]
pub struct SweepReport {
    pub dir: PathBuf,
    /// Pairs of this directory's share.
    pub share: usize,
    /// Pairs already recorded before this run.
    pub already_done: usize,
    /// Pairs run now.
    pub ran: usize,
    pub ok: usize,
    /// Failed impacts of the share, by status.
    pub failed: BTreeMap<String, usize>,
    pub torn_line_dropped: bool,
    pub threads: usize,
    /// Impacts of a disk run together ([`SweepStart::lanes`]).
    pub lanes: usize,
    pub seconds: f64,
}

impl fmt::Display for SweepReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} pairs ({} already done, {} run now on {} threads, lanes {}, in {:.1} s); {} ok",
            self.dir.display(),
            self.share,
            self.already_done,
            self.ran,
            self.threads,
            self.lanes,
            self.seconds,
            self.ok
        )?;
        for (status, n) in &self.failed {
            write!(f, ", {n} {status}")?;
        }
        if self.torn_line_dropped {
            write!(
                f,
                " (a torn last line of impacts.jsonl was dropped and rerun)"
            )?;
        }
        Ok(())
    }
}

/// Whether `spec` is `old` with more disks per angle and nothing else changed (no shard either):
/// the run in `old`'s directory can grow into it.
fn grows(old: &RunSpec, spec: &RunSpec) -> bool {
    spec.disks > old.disks
        && old.shard.is_none()
        && spec.shard.is_none()
        && RunSpec {
            disks: spec.disks,
            ..old.clone()
        }
        .same_identity(spec)
}

/// What a sweep of `spec` would do with `dir`, read without writing (`sweep --dry-run`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DirPlan {
    /// No run there yet: the sweep starts it.
    New,
    /// The same sweep: `done` of its `pairs` are recorded.
    Same { done: usize, pairs: usize },
    /// The same sweep with fewer disks: it grows from `from` disks per angle.
    Grows { from: usize },
}

impl std::fmt::Display for DirPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DirPlan::New => f.write_str("a new run directory"),
            DirPlan::Same { done, pairs } if done >= pairs => {
                write!(f, "the same sweep, complete ({done} of {pairs} pairs)")
            }
            DirPlan::Same { done, pairs } => {
                write!(
                    f,
                    "the same sweep, {done} of {pairs} pairs done (it resumes)"
                )
            }
            DirPlan::Grows { from } => {
                write!(f, "the same sweep with {from} disks per angle (it grows)")
            }
        }
    }
}

/// [`DirPlan`] of `spec` against `dir`; another sweep there is [`EnsembleError::Mismatch`].
pub fn plan_in(dir: &Path, spec: &RunSpec) -> Result<DirPlan, EnsembleError> {
    if !dir.join(SPEC_JSON).exists() {
        return Ok(DirPlan::New);
    }
    plan_of(&crate::ensemble::stored::Run::read(dir)?, spec)
}

/// [`DirPlan`] of `spec` against a run already read.
pub fn plan_of(
    run: &crate::ensemble::stored::Run,
    spec: &RunSpec,
) -> Result<DirPlan, EnsembleError> {
    let (dir, old) = (run.dir.as_path(), &run.spec);
    if grows(old, spec) {
        return Ok(DirPlan::Grows { from: old.disks });
    }
    let diff = old.differences(spec);
    if !diff.is_empty() {
        return Err(EnsembleError::Mismatch {
            differences: describe_differences(
                &diff,
                &format!("in {}", dir.join(SPEC_JSON).display()),
                "on the command line",
            ),
            dir: dir.display().to_string(),
        });
    }
    let share = spec.share();
    let done = run
        .records
        .records
        .iter()
        .filter(|r| share.contains(&r.pair))
        .count();
    Ok(DirPlan::Same {
        done,
        pairs: share.len(),
    })
}

/// Grows the run in `dir` from `old.disks` to `spec.disks` disks per angle: disk k keeps seed
/// `seed_base + k` at every angle, so every recorded impact stays what it is; only its pair
/// number (`a · disks + k`) is renumbered for the new count. The records are rewritten in one
/// atomic step, then the spec (with the `--set` texts the run was made with); the new disks'
/// pairs are then missing and the sweep runs them.
fn grow_run_dir(dir: &Path, old: &RunSpec, spec: &RunSpec) -> Result<(), EnsembleError> {
    let existing = read_records(dir, old)?;
    let mut text = String::new();
    for r in &existing.records {
        let mut moved = r.clone();
        moved.pair = r.psi_index * spec.disks + r.disk;
        text.push_str(&serde_json::to_string(&moved).expect("a record serialises"));
        text.push('\n');
    }
    write_atomic(&dir.join(RECORDS_FILE), text.as_bytes())?;
    let grown = RunSpec {
        overrides: old.overrides.clone(),
        ..spec.clone()
    };
    grown.save(dir).map_err(|e| EnsembleError::BadOut {
        path: dir.display().to_string(),
        reason: e.to_string(),
    })
}

/// Creates `dir` for `spec`, or checks that the run it holds has the same spec. A run that
/// differs only in having fewer disks per angle grows into `spec` ([`grow_run_dir`]); its
/// disks per angle before are returned.
pub(super) fn open_run_dir(dir: &Path, spec: &RunSpec) -> Result<Option<usize>, EnsembleError> {
    let shown = dir.display().to_string();
    let bad = |reason: String| EnsembleError::BadOut {
        path: shown.clone(),
        reason,
    };
    if dir.exists() {
        if !dir.is_dir() {
            return Err(bad("it exists and is not a directory".into()));
        }
        if dir.join(SPEC_JSON).exists() {
            let old = RunSpec::load(dir)?;
            if grows(&old, spec) {
                return grow_run_dir(dir, &old, spec).map(|_| Some(old.disks));
            }
            let diff = old.differences(spec);
            if !diff.is_empty() {
                return Err(EnsembleError::Mismatch {
                    differences: describe_differences(
                        &diff,
                        &format!("in {}", dir.join(SPEC_JSON).display()),
                        "on the command line",
                    ),
                    dir: shown,
                });
            }
            return Ok(None);
        }
        let mut entries = fs::read_dir(dir)
            .map_err(|e| bad(e.to_string()))?
            .filter(|e| e.as_ref().map_or(true, |e| e.file_name() != LOCK_FILE));
        if entries.next().is_some() {
            return Err(bad("it is not empty and holds no run.json".into()));
        }
    } else {
        fs::create_dir_all(dir).map_err(|e| bad(e.to_string()))?;
    }
    spec.save(dir).map_err(|e| bad(e.to_string()))?;
    Ok(None)
}

/// A rayon pool of `threads` workers (all cores for `None`).
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, EnsembleError> {
    let n = match threads {
        Some(0) => return Err(EnsembleError::BadThreads),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .thread_name(|i| format!("impact-{i}"))
        .build()
        .map_err(|e| EnsembleError::Pool {
            threads: n,
            message: e.to_string(),
        })
}

/// Creates `dir` if it is missing and takes its writer's lock ([`RunLock`]).
pub(super) fn lock_run_dir(dir: &Path) -> Result<RunLock, EnsembleError> {
    if !dir.exists() {
        fs::create_dir_all(dir).map_err(|e| EnsembleError::BadOut {
            path: dir.display().to_string(),
            reason: e.to_string(),
        })?;
    }
    if !dir.is_dir() {
        return Err(EnsembleError::BadOut {
            path: dir.display().to_string(),
            reason: "it exists and is not a directory".into(),
        });
    }
    RunLock::acquire(dir)
}

/// Runs (or resumes) the sweep `spec` in `dir`: every pair of its share that `impacts.jsonl`
/// lacks, in parallel, then writes `results.csv`. A second sweep into the same directory while
/// this one runs is refused ([`EnsembleError::Locked`]).
pub fn sweep(
    spec: &RunSpec,
    dir: &Path,
    options: &SweepOptions,
) -> Result<SweepReport, EnsembleError> {
    run_sweep(spec, dir, options, None)
}

/// [`sweep`], advancing `bar` (by the pairs already done, then by each impact) instead of a bar
/// of its own: for a scan that shows one bar over many sweeps.
pub fn sweep_with_progress(
    spec: &RunSpec,
    dir: &Path,
    options: &SweepOptions,
    bar: &ProgressBar,
) -> Result<SweepReport, EnsembleError> {
    run_sweep(spec, dir, options, Some(bar))
}

fn run_sweep(
    spec: &RunSpec,
    dir: &Path,
    options: &SweepOptions,
    external: Option<&ProgressBar>,
) -> Result<SweepReport, EnsembleError> {
    spec.check()?;
    let started = Instant::now();
    let pool = pool(options.threads)?;
    let _lock = lock_run_dir(dir)?;
    let grown_from = open_run_dir(dir, spec)?;
    let records_path = dir.join(RECORDS_FILE);
    let existing = read_records(dir, spec)?;
    let share = spec.share();
    let done: std::collections::HashSet<usize> = existing.records.iter().map(|r| r.pair).collect();
    let mut pending: Vec<usize> = share
        .iter()
        .copied()
        .filter(|p| !done.contains(p))
        .collect();
    // Disk-major order: an interrupted run has the first disks at every angle. The workers
    // take pairs one at a time in this order (`par_bridge`); splitting the list instead
    // (`par_iter`) would hand each thread a block, so a partial run would hold disks 0, 1, …
    // and 50, 51, … rather than the first ones.
    pending.sort_by_key(|&p| {
        let pair = spec.pair(p);
        (pair.disk, pair.psi_index)
    });
    // One disk's pending angles a work item: they share a lattice and run as one batch.
    let mut disks: Vec<Vec<Pair>> = Vec::new();
    for &p in &pending {
        let pair = spec.pair(p);
        match disks.last_mut() {
            Some(d) if d[0].disk == pair.disk => d.push(pair),
            _ => disks.push(vec![pair]),
        }
    }
    let angles: Vec<_> = disks
        .iter()
        .map(|d| (d[0].seed, d.iter().map(|p| p.psi1).collect()))
        .collect();
    let lanes = choose_lanes(&spec.params, &angles, options.lanes, &pool);
    if !pending.is_empty() {
        record_lanes(dir, &lanes)?;
    }

    let mut file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&records_path)
        .map_err(io("cannot open", &records_path))?;
    if file
        .metadata()
        .map_err(io("cannot stat", &records_path))?
        .len()
        != existing.good_len
    {
        // Cut a torn last line so the next record starts on a fresh line.
        file.set_len(existing.good_len)
            .map_err(io("cannot truncate", &records_path))?;
    }

    if let Some(announce) = options.on_start {
        announce(&SweepStart {
            dir: dir.to_path_buf(),
            share: share.len(),
            already_done: existing.records.len(),
            to_run: pending.len(),
            torn_line_dropped: existing.torn_last_line,
            grown_from,
            lanes: lanes.clone(),
        });
    }
    let bar = match external {
        Some(bar) => {
            bar.inc(existing.records.len() as u64);
            bar.clone()
        }
        None => progress_bar(pending.len(), existing.records.len(), options.quiet),
    };
    let abort = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<ImpactRecord>();
    let written: Result<(), EnsembleError> = std::thread::scope(|scope| {
        let writer = scope.spawn(|| -> Result<(), EnsembleError> {
            for record in rx {
                let mut line = serde_json::to_string(&record).expect("a record serialises");
                line.push('\n');
                // One unbuffered write per line: a kill leaves at most one torn last line.
                let result = file
                    .write_all(line.as_bytes())
                    .and_then(|_| file.flush())
                    .map_err(io("cannot append to", &records_path));
                if let Err(e) = result {
                    abort.store(true, Ordering::Relaxed);
                    return Err(e);
                }
                bar.set_message(format!(
                    "last: Ψ1 = {}, disk {}: {}",
                    record.psi1, record.disk, record.status
                ));
                bar.inc(1);
            }
            Ok(())
        });
        pool.install(|| {
            disks.iter().par_bridge().for_each_with(tx, |tx, pairs| {
                if abort.load(Ordering::Relaxed) {
                    return;
                }
                run_disk(spec, pairs, lanes.lanes, |record| {
                    if tx.send(record).is_err() {
                        abort.store(true, Ordering::Relaxed);
                    }
                });
            });
        });
        writer.join().expect("the writer thread does not panic")
    });
    if external.is_none() {
        bar.finish_and_clear();
    }
    written?;
    drop(file);

    let records = read_records(dir, spec)?;
    write_atomic(&dir.join(RESULTS_FILE), &results_table(&records.records))?;
    crate::ensemble::summary::write_summaries(dir, spec, &records.records)?;
    let mut failed = BTreeMap::new();
    for r in records.records.iter().filter(|r| !r.is_ok()) {
        *failed.entry(r.status.clone()).or_insert(0) += 1;
    }
    Ok(SweepReport {
        dir: dir.to_path_buf(),
        share: share.len(),
        already_done: existing.records.len(),
        ran: pending.len(),
        ok: records.records.iter().filter(|r| r.is_ok()).count(),
        failed,
        torn_line_dropped: existing.torn_last_line,
        threads: pool.current_num_threads(),
        lanes: lanes.lanes,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// Writes `lanes` into the `run.json` (and `run.toml`) that `dir` holds: recorded, not part of
/// the identity, so the stored spec is otherwise kept as it is.
fn record_lanes(dir: &Path, lanes: &LaneChoice) -> Result<(), EnsembleError> {
    let stored = RunSpec::load(dir)?;
    RunSpec {
        lanes: Some(lanes.clone()),
        ..stored
    }
    .save(dir)
}

fn progress_bar(pending: usize, done: usize, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let style = ProgressStyle::with_template(
        "{prefix}[{elapsed_precise}] {wide_bar} {pos}/{len} impacts, {eta} left  {msg}",
    )
    .expect("a valid template");
    let bar = ProgressBar::new(pending as u64).with_style(style);
    if done > 0 {
        bar.set_prefix(format!("resumed after {done} ... "));
    }
    bar
}
