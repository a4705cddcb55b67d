//! Ensembles: every (Ψ1, disk) pair of a sweep, run in parallel, recorded line by line,
//! resumable, shardable and mergeable (MODEL.md §5, "Ensemble"; the paper's Figs. 2 and 4 average
//! 100 disks per angle).
//!
//! A sweep is a [`RunSpec`](spec::RunSpec): the full
//! [`ModelParams`](crate::model::params::ModelParams), the angles Ψ1 = tan γ (dimensionless,
//! increasing), the number of disks per angle and a seed base. Pair p = a·disks + k is angle a and
//! disk k; disk k has the realisation seed `seed_base + k` at *every* angle, so the lattices are
//! common to all angles. These are common random numbers: the difference e(Ψ1) − e(Ψ1') then
//! carries no lattice-to-lattice scatter of its own, and the shape of the mean curve is less
//! noisy than the ±1 sd error bars (up to 0.6 in e, MODEL.md §6) suggest.
//!
//! # The run directory
//! - `run.json` (canonical) and `run.toml` (for people; it is a valid `--config` file, of which
//!   the `[params]` table is read, [`spec::read_config`]): the spec, the preset, the shard and
//!   the program version. A sweep into a directory that holds a different spec (its values
//!   compared, [`spec::RunSpec::differences`]) is refused with every difference named, stored
//!   and given; a sweep given no settings continues the stored one
//!   ([`spec::SweepRequest::spec_in`]).
//! - `impacts.jsonl`: one [`ImpactRecord`](records::ImpactRecord) a line, appended and flushed
//!   as each impact finishes (one writer thread; workers send records over a channel). A rerun of
//!   the same command reads it back and runs only the pairs that are missing; a torn last line (a kill mid-write) is
//!   detected, dropped and cut off before appending. Any other malformed line is an error.
//! - `results.csv`: one row per pair, sorted by Ψ1 then disk, written at the end through a
//!   temporary file and a rename. It is built from the records read back from `impacts.jsonl`
//!   (one code path for fresh and resumed runs) and holds no timings, so it is identical, byte for
//!   byte, whatever the thread count or the number of interruptions.
//!
//! - `.lock`: one writer per run directory ([`lock`]): a sweep or a merge holds an exclusive
//!   advisory lock on it while it writes; a second writer is refused at once with a message
//!   naming the directory. The operating system drops the lock with the process, so a killed
//!   run never blocks its resume. Run shards into separate directories and merge them.
//!
//! # Shards and clusters
//! `--shard i/n` runs the pairs with p mod n = i (every shard gets a share of every angle, so
//! shards take about equally long). [`merge::merge`] joins shard directories (same spec apart from the
//! shard), deduplicates, and writes a complete run directory; a merged directory with missing
//! pairs can be completed by `restitution sweep` with the same options. See `paper/cluster.md`
//! for a Slurm job array and a GNU parallel line.
//!
//! # Files
//! [`spec`] (the spec, the angle grid, shards), [`run`] (the pool, the progress bar, the sweep),
//! [`lanes`] (how many impacts of a disk run together, `--lanes auto` measured),
//! [`records`] (`impacts.jsonl` and `results.csv`), [`merge`], [`summary`] (per-angle
//! statistics, `summary.csv`), [`stored`] (a run directory read once, for the reports),
//! [`presets`] (the paper's sweeps), [`lock`] (one writer per run directory) and [`scan`] (a
//! grid of sweeps over model parameters).

pub mod lanes;
pub mod lock;
pub mod merge;
pub mod observables;
pub mod presets;
pub mod records;
pub mod run;
pub mod scan;
pub mod spec;
pub mod stored;
pub mod summary;
pub mod transition;

use crate::ensemble::presets::UnknownPreset;
use crate::ensemble::spec::MAX_DISKS;
use crate::files::WriteError;
use crate::model::params::ParamsError;
use std::path::Path;

/// The spec, machine-readable and compared on resume.
pub const SPEC_JSON: &str = "run.json";
/// The spec, for people.
pub const SPEC_TOML: &str = "run.toml";
/// One JSON record per finished impact.
pub const RECORDS_FILE: &str = "impacts.jsonl";
/// The final table.
pub const RESULTS_FILE: &str = "results.csv";

/// What can go wrong with a sweep, a merge or the records of a run.
#[derive(Debug, thiserror::Error)]
pub enum EnsembleError {
    #[error("bad angle grid `{text}`: {reason}")]
    BadGrid { text: String, reason: String },
    #[error("--disks must be between 1 and {MAX_DISKS}, not {0}")]
    BadDisks(usize),
    #[error("bad shard `{0}`: expected i/n with 0 <= i < n, e.g. 0/4")]
    BadShard(String),
    #[error("seed base {base} with {disks} disks passes 2^63 - 1, the largest seed a TOML record can hold")]
    BadSeed { base: u64, disks: usize },
    #[error("--threads must be at least 1")]
    BadThreads,
    #[error("no angles given: use --psi (e.g. 0:10:0.5) or --preset")]
    NoAngles,
    #[error("{path} holds no run.json to continue, and no sweep is given: name one with --preset (e.g. --preset quick) or --psi and --disks")]
    NothingToResume { path: String },
    #[error("{dir} holds a run of results version {stored}, which this program (results version {current}) cannot continue with the same bits; start a new --out")]
    OtherVersion {
        dir: String,
        stored: String,
        current: String,
    },
    #[error("no number of disks given: use --disks (e.g. 100) or --preset")]
    NoDisks,
    #[error(transparent)]
    Params(#[from] ParamsError),
    #[error(transparent)]
    Preset(#[from] UnknownPreset),
    #[error("cannot use {path} as a run directory: {reason}")]
    BadOut { path: String, reason: String },
    #[error("{path} is not a run directory (no run.json)")]
    NotRun { path: String },
    #[error("{dir} holds a run with other settings ({differences}); run `restitution sweep --out {dir}` alone to continue it, or use another --out")]
    Mismatch { dir: String, differences: String },
    #[error("cannot merge {a} with {b}: their settings differ ({differences})")]
    MergeMismatch {
        a: String,
        b: String,
        differences: String,
    },
    #[error("{path}, line {line}, is malformed ({message}); only a torn last line is dropped")]
    Corrupt {
        path: String,
        line: usize,
        message: String,
    },
    #[error("{path}, line {line}: the record does not belong to this run ({reason})")]
    Foreign {
        path: String,
        line: usize,
        reason: String,
    },
    #[error("Ψ1 = {psi1}, disk {disk} was recorded twice with different results ({path}); the runs were not made by the same program")]
    Conflict {
        path: String,
        psi1: f64,
        disk: usize,
    },
    #[error("{action} {path}: {source}")]
    Io {
        action: &'static str,
        path: String,
        source: std::io::Error,
    },
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error("cannot start {threads} worker threads: {message}")]
    Pool { threads: usize, message: String },
    #[error("{dir} is being written by another sweep or merge (it holds the lock {dir}/.lock); wait for it to finish, or write into another --out")]
    Locked { dir: String },
}

impl EnsembleError {
    /// Whether the error is the user's input (exit status 2) rather than a failed run (1).
    pub fn is_input(&self) -> bool {
        !matches!(
            self,
            Self::Io { .. }
                | Self::Write(_)
                | Self::Pool { .. }
                | Self::Corrupt { .. }
                | Self::Conflict { .. }
        )
    }
}

pub(crate) fn io(
    action: &'static str,
    path: &Path,
) -> impl FnOnce(std::io::Error) -> EnsembleError {
    let path = path.display().to_string();
    move |source| EnsembleError::Io {
        action,
        path,
        source,
    }
}
