//! Ensembles: every (Ψ1, disk) pair of a sweep, run in parallel, recorded line by line,
//! resumable, shardable and mergeable (MODEL.md §5, "Ensemble"; the paper's Figs. 2 and 4 average
//! 100 disks per angle).
//!
//! A sweep is a [`RunSpec`]: the full [`ModelParams`], the angles Ψ1 = tan γ (dimensionless,
//! increasing), the number of disks per angle and a seed base. Pair p = a·disks + k is angle a and
//! disk k; disk k has the realisation seed `seed_base + k` at *every* angle, so the lattices are
//! common to all angles. These are common random numbers: the difference e(Ψ1) − e(Ψ1') then
//! carries no lattice-to-lattice scatter of its own, and the shape of the mean curve is less
//! noisy than the ±1 sd error bars (up to 0.6 in e, MODEL.md §6) suggest.
//!
//! # The run directory
//! - `run.json` (canonical) and `run.toml` (for people; its `[params]` table is a valid
//!   `--config` file): the spec, the preset, the shard and the program version. A sweep into a
//!   directory that holds a different spec is refused with every difference named.
//! - `impacts.jsonl`: one [`ImpactRecord`] a line, appended and flushed as each impact finishes
//!   (one writer thread; workers send records over a channel). A rerun of the same command reads
//!   it back and runs only the pairs that are missing; a torn last line (a kill mid-write) is
//!   detected, dropped and cut off before appending. Any other malformed line is an error.
//! - `results.csv`: one row per pair, sorted by Ψ1 then disk, written at the end through a
//!   temporary file and a rename. It is built from the records read back from `impacts.jsonl`
//!   (one code path for fresh and resumed runs) and holds no timings, so it is identical, byte for
//!   byte, whatever the thread count or the number of interruptions.
//!
//! Two sweeps must not write into one directory at the same time (there is no lock file: a
//! stale lock after a kill would stand in the way of the resume); run shards into separate
//! directories and merge them instead.
//!
//! # Shards and clusters
//! `--shard i/n` runs the pairs with p mod n = i (every shard gets a share of every angle, so
//! shards take about equally long). [`merge`] joins shard directories (same spec apart from the
//! shard), deduplicates, and writes a complete run directory; a merged directory with missing
//! pairs can be completed by `restitution sweep` with the same options. See `paper/cluster.md`
//! for a Slurm job array and a GNU parallel line.

use crate::impact::{run_impact, ImpactOutcome};
use crate::params::{validate_psi1, ModelParams, ParamsError, UnitsReading};
use crate::presets::{self, UnknownPreset};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::fs::{self, OpenOptions};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Instant;

/// The spec, machine-readable and compared on resume.
pub const SPEC_JSON: &str = "run.json";
/// The spec, for people.
pub const SPEC_TOML: &str = "run.toml";
/// One JSON record per finished impact.
pub const RECORDS_FILE: &str = "impacts.jsonl";
/// The final table.
pub const RESULTS_FILE: &str = "results.csv";

/// Most angles in one sweep: a guard against typos such as `0:10:0.00001`.
pub const MAX_ANGLES: usize = 10_000;
/// Most disks per angle (same guard).
pub const MAX_DISKS: usize = 1_000_000;
/// Grid points a:b:s are a + k s rounded to this many decimals, so that 0:1:0.1 gives 0.3, not
/// 0.30000000000000004; 1e-9 is far below any angle step that makes sense.
pub const GRID_DECIMALS: i32 = 9;
/// Slack when counting the steps of a:b:s: (b − a)/s within this of an integer reaches b
/// (1/0.1 is 9.999999999999998 in floating point).
pub const GRID_SLACK: f64 = 1e-9;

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
    #[error("{dir} holds a run with other settings ({differences}); repeat the original command or use another --out")]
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
    #[error("cannot start {threads} worker threads: {message}")]
    Pool { threads: usize, message: String },
}

impl EnsembleError {
    /// Whether the error is the user's input (exit status 2) rather than a failed run (1).
    pub fn is_input(&self) -> bool {
        !matches!(
            self,
            Self::Io { .. } | Self::Pool { .. } | Self::Corrupt { .. } | Self::Conflict { .. }
        )
    }
}

fn io(action: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> EnsembleError {
    let path = path.display().to_string();
    move |source| EnsembleError::Io {
        action,
        path,
        source,
    }
}

/// Parses an angle grid: `a:b:s` (a, a + s, …, up to b), a comma list `0,2,4,6` (increasing),
/// or one value. Every angle must be a valid Ψ1 (finite, in [0, 100]).
///
/// ```
/// use restitution::ensemble::parse_angles;
/// assert_eq!(parse_angles("0:10:0.5").unwrap().len(), 21);
/// assert_eq!(parse_angles("0:1:0.1").unwrap()[3], 0.3);
/// assert!(parse_angles("5:0:1").is_err());
/// ```
pub fn parse_angles(text: &str) -> Result<Vec<f64>, EnsembleError> {
    let bad = |reason: &str| EnsembleError::BadGrid {
        text: text.to_string(),
        reason: reason.to_string(),
    };
    let number = |s: &str| -> Result<f64, EnsembleError> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(&format!("`{}` is not a finite number", s.trim())))
    };
    let angles: Vec<f64> = if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("expected start:stop:step, e.g. 0:10:0.5"));
        }
        let (a, b, s) = (number(parts[0])?, number(parts[1])?, number(parts[2])?);
        if s <= 0.0 {
            return Err(bad("the step must be > 0"));
        }
        if b < a {
            return Err(bad("the stop must not be below the start"));
        }
        let steps = ((b - a) / s + GRID_SLACK).floor();
        if steps + 1.0 > MAX_ANGLES as f64 {
            return Err(bad(&format!("more than {MAX_ANGLES} angles")));
        }
        let scale = 10f64.powi(GRID_DECIMALS);
        (0..=steps as usize)
            .map(|k| ((a + k as f64 * s) * scale).round() / scale)
            .collect()
    } else {
        let v = text
            .split(',')
            .map(number)
            .collect::<Result<Vec<f64>, _>>()?;
        if v.windows(2).any(|w| w[1] <= w[0]) {
            return Err(bad("the angles of a list must increase"));
        }
        if v.len() > MAX_ANGLES {
            return Err(bad(&format!("more than {MAX_ANGLES} angles")));
        }
        v
    };
    for &psi in &angles {
        validate_psi1(psi).map_err(|_| bad(&format!("Ψ1 = {psi} is outside [0, 100]")))?;
    }
    Ok(angles)
}

/// A deterministic share of a sweep: the pairs p with p mod `count` = `index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Whether pair `p` belongs to this shard.
    pub fn contains(&self, p: usize) -> bool {
        p % self.count == self.index
    }
}

impl FromStr for Shard {
    type Err = EnsembleError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || EnsembleError::BadShard(s.to_string());
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Everything that defines a sweep's results; stored as `run.json`/`run.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// "restitution".
    pub program: String,
    /// The program's version (Cargo.toml): part of the identity, since a new version may compute
    /// other numbers.
    pub version: String,
    /// The preset the spec came from, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Ψ1 values, increasing.
    pub angles: Vec<f64>,
    /// Disks per angle; disk k has seed `seed_base + k` at every angle.
    pub disks: usize,
    pub seed_base: u64,
    /// The share this directory runs; `None` for a whole sweep (or a merge).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    pub params: ModelParams,
}

/// One (Ψ1, disk) pair of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// a · disks + k.
    pub index: usize,
    pub psi_index: usize,
    pub psi1: f64,
    pub disk: usize,
    pub seed: u64,
}

impl RunSpec {
    /// A checked spec of this program's version.
    pub fn new(
        params: ModelParams,
        angles: Vec<f64>,
        disks: usize,
        seed_base: u64,
        preset: Option<String>,
        shard: Option<Shard>,
    ) -> Result<Self, EnsembleError> {
        params.validate()?;
        let spec = Self {
            program: env!("CARGO_PKG_NAME").to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            preset,
            angles,
            disks,
            seed_base,
            shard,
            params,
        };
        spec.check()?;
        Ok(spec)
    }

    fn check(&self) -> Result<(), EnsembleError> {
        if self.disks == 0 || self.disks > MAX_DISKS {
            return Err(EnsembleError::BadDisks(self.disks));
        }
        if self.angles.is_empty() {
            return Err(EnsembleError::NoAngles);
        }
        let text = format!("{:?}", self.angles);
        if self.angles.windows(2).any(|w| w[1] <= w[0]) {
            return Err(EnsembleError::BadGrid {
                text,
                reason: "the angles must increase".into(),
            });
        }
        for &psi in &self.angles {
            validate_psi1(psi)?;
        }
        if self
            .seed_base
            .checked_add(self.disks as u64)
            .is_none_or(|s| s > i64::MAX as u64)
        {
            return Err(EnsembleError::BadSeed {
                base: self.seed_base,
                disks: self.disks,
            });
        }
        if let Some(s) = self.shard {
            if s.count == 0 || s.index >= s.count {
                return Err(EnsembleError::BadShard(s.to_string()));
            }
        }
        Ok(())
    }

    /// Number of pairs of the whole sweep (all shards).
    pub fn pairs(&self) -> usize {
        self.angles.len() * self.disks
    }

    /// Pair number `index`.
    pub fn pair(&self, index: usize) -> Pair {
        let (psi_index, disk) = (index / self.disks, index % self.disks);
        Pair {
            index,
            psi_index,
            psi1: self.angles[psi_index],
            disk,
            seed: self.seed(disk),
        }
    }

    /// The realisation seed of disk `k`, the same at every angle (common random numbers).
    pub fn seed(&self, disk: usize) -> u64 {
        self.seed_base + disk as u64
    }

    /// Whether this directory's share includes pair `index`.
    pub fn owns(&self, index: usize) -> bool {
        self.shard.is_none_or(|s| s.contains(index))
    }

    /// The pairs of this directory's share, in order.
    pub fn share(&self) -> Vec<usize> {
        (0..self.pairs()).filter(|&p| self.owns(p)).collect()
    }

    /// Every difference from `other`, as `field: ours vs theirs`, field by field.
    pub fn differences(&self, other: &RunSpec) -> Vec<String> {
        let a = serde_json::to_value(self).expect("a spec serialises");
        let b = serde_json::to_value(other).expect("a spec serialises");
        let mut out = Vec::new();
        diff_values("", &a, &b, &mut out);
        out
    }

    fn whole(&self) -> RunSpec {
        RunSpec {
            shard: None,
            ..self.clone()
        }
    }

    /// Reads `run.json` of a run directory.
    pub fn load(dir: &Path) -> Result<RunSpec, EnsembleError> {
        let path = dir.join(SPEC_JSON);
        if !path.is_file() {
            return Err(EnsembleError::NotRun {
                path: dir.display().to_string(),
            });
        }
        let text = fs::read_to_string(&path).map_err(io("cannot read", &path))?;
        let spec: RunSpec = serde_json::from_str(&text).map_err(|e| EnsembleError::Corrupt {
            path: path.display().to_string(),
            line: e.line(),
            message: e.to_string(),
        })?;
        spec.check()?;
        Ok(spec)
    }

    fn save(&self, dir: &Path) -> Result<(), EnsembleError> {
        let json = serde_json::to_string_pretty(self).expect("a spec serialises") + "\n";
        write_atomic(&dir.join(SPEC_JSON), json.as_bytes())?;
        let toml = format!(
            "# restitution sweep: written by `restitution {}`; run.json is the canonical copy.\n\
             # The [params] table is a valid --config file.\n{}",
            self.version,
            toml::to_string(self).map_err(|e| EnsembleError::Io {
                action: "cannot write",
                path: dir.join(SPEC_TOML).display().to_string(),
                source: std::io::Error::other(e.to_string()),
            })?
        );
        write_atomic(&dir.join(SPEC_TOML), toml.as_bytes())
    }
}

fn diff_values(path: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            for k in keys {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                let null = Value::Null;
                diff_values(
                    &p,
                    x.get(k).unwrap_or(&null),
                    y.get(k).unwrap_or(&null),
                    out,
                );
            }
        }
        _ if a != b => {
            let show = |v: &Value| {
                let s = v.to_string();
                if s.len() > 60 {
                    format!("{}…", &s[..s.floor_char_boundary(57)])
                } else {
                    s
                }
            };
            out.push(format!("{path}: {} vs {}", show(a), show(b)));
        }
        _ => {}
    }
}

/// Serialises f64 as a JSON number, or `null` when not finite; reads `null` back as NaN.
mod nullable {
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_none()
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

/// Every observable of one successful impact (see [`ImpactOutcome`]), flat. Non-finite values
/// are stored as `null` and read back as NaN. (`Default` is all zeros, for hand-made records.)
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Observables {
    /// Normal restitution, eq. (1).
    #[serde(with = "nullable")]
    pub e: f64,
    /// |J·t|/|J·n|.
    #[serde(with = "nullable")]
    pub mu: f64,
    /// Spin after the impact (c/R), counter-clockwise positive.
    #[serde(with = "nullable")]
    pub omega: f64,
    /// Contact time τc (R/c).
    #[serde(with = "nullable")]
    pub tau_c: f64,
    /// Travel along t during contact (R).
    #[serde(with = "nullable")]
    pub slide_length: f64,
    /// Largest relative energy error of the run.
    #[serde(with = "nullable")]
    pub energy_error: f64,
    pub steps: u64,
    pub force_evaluations: u64,
    pub springs: usize,
    pub points: usize,
    /// Initial and final centre-of-mass velocity, components along t and n (c).
    #[serde(with = "nullable")]
    pub vt_initial: f64,
    #[serde(with = "nullable")]
    pub vn_initial: f64,
    #[serde(with = "nullable")]
    pub vt_final: f64,
    #[serde(with = "nullable")]
    pub vn_final: f64,
    /// Energy budget at the end (m c²).
    #[serde(with = "nullable")]
    pub energy_initial: f64,
    #[serde(with = "nullable")]
    pub energy_translation: f64,
    #[serde(with = "nullable")]
    pub energy_rotation: f64,
    #[serde(with = "nullable")]
    pub energy_vibration: f64,
    #[serde(with = "nullable")]
    pub energy_wall: f64,
    #[serde(with = "nullable")]
    pub energy_contact: f64,
    /// Closest approach of the disk's centre to a fixed end of the wall (R).
    #[serde(with = "nullable")]
    pub end_margin: f64,
    /// Maximum compression: time (R/c), contact extent x_a, x_b, lowest point x_c (R), points in
    /// contact; NaN / 0 when the run never reached it.
    #[serde(with = "nullable")]
    pub compression_time: f64,
    #[serde(with = "nullable")]
    pub x_a: f64,
    #[serde(with = "nullable")]
    pub x_b: f64,
    #[serde(with = "nullable")]
    pub x_c: f64,
    pub contact_points: usize,
    /// Mean rest lengths (R) and spring constants (m c²/R²) of disk and wall.
    #[serde(with = "nullable")]
    pub disk_mean_rest: f64,
    #[serde(with = "nullable")]
    pub wall_mean_rest: f64,
    #[serde(with = "nullable")]
    pub disk_ka: f64,
    #[serde(with = "nullable")]
    pub wall_ka: f64,
}

impl From<&ImpactOutcome> for Observables {
    fn from(o: &ImpactOutcome) -> Self {
        let mc = o.max_compression.as_ref();
        Self {
            e: o.e,
            mu: o.mu,
            omega: o.omega,
            tau_c: o.tau_c,
            slide_length: o.slide_length,
            energy_error: o.energy_error,
            steps: o.steps,
            force_evaluations: o.force_evaluations,
            springs: o.springs,
            points: o.points,
            vt_initial: o.v_initial[0],
            vn_initial: o.v_initial[1],
            vt_final: o.v_final[0],
            vn_final: o.v_final[1],
            energy_initial: o.budget.initial,
            energy_translation: o.budget.disk_translation,
            energy_rotation: o.budget.disk_rotation,
            energy_vibration: o.budget.disk_vibration,
            energy_wall: o.budget.wall,
            energy_contact: o.budget.contact,
            end_margin: o.end_margin,
            compression_time: mc.map_or(f64::NAN, |m| m.time),
            x_a: mc.map_or(f64::NAN, |m| m.x_a),
            x_b: mc.map_or(f64::NAN, |m| m.x_b),
            x_c: mc.map_or(f64::NAN, |m| m.x_c),
            contact_points: mc.map_or(0, |m| m.points),
            disk_mean_rest: o.disk_mean_rest,
            wall_mean_rest: o.wall_mean_rest,
            disk_ka: o.disk_ka,
            wall_ka: o.wall_ka,
        }
    }
}

/// Why an impact gave no observables: the step it stopped at and the full message.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailureInfo {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<u64>,
    pub message: String,
}

/// The status of a successful impact; failures use [`crate::impact::ImpactError::status`].
pub const STATUS_OK: &str = "ok";

/// One line of `impacts.jsonl`: the pair, its status and, when ok, every observable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImpactRecord {
    pub pair: usize,
    pub psi_index: usize,
    pub psi1: f64,
    pub disk: usize,
    pub seed: u64,
    /// `ok`, or the failure's status word (energy-bound, non-finite, slid-off, captured, …).
    pub status: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<FailureInfo>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observables: Option<Observables>,
    /// Wall-clock seconds of this impact (kept out of `results.csv`).
    #[serde(with = "nullable")]
    pub wall_seconds: f64,
}

impl ImpactRecord {
    /// Whether the impact was measured.
    pub fn is_ok(&self) -> bool {
        self.status == STATUS_OK
    }

    /// Equal apart from timing: what two runs of the same pair must agree on.
    pub fn same_result(&self, other: &ImpactRecord) -> bool {
        self.pair == other.pair
            && self.status == other.status
            && self.failure == other.failure
            && self.observables.as_ref().map(ObsBits::from)
                == other.observables.as_ref().map(ObsBits::from)
    }
}

/// Bitwise view of the observables (NaN equals NaN), for [`ImpactRecord::same_result`].
#[derive(PartialEq)]
struct ObsBits(String);

impl From<&Observables> for ObsBits {
    fn from(o: &Observables) -> Self {
        ObsBits(serde_json::to_string(o).expect("serialisable"))
    }
}

/// Runs one pair and turns the outcome or the typed failure into a record.
pub fn run_pair(spec: &RunSpec, pair: Pair) -> ImpactRecord {
    let started = Instant::now();
    let result = run_impact(&spec.params, pair.psi1, pair.seed);
    let seconds = started.elapsed().as_secs_f64();
    let base = ImpactRecord {
        pair: pair.index,
        psi_index: pair.psi_index,
        psi1: pair.psi1,
        disk: pair.disk,
        seed: pair.seed,
        status: STATUS_OK.to_string(),
        failure: None,
        observables: None,
        wall_seconds: seconds,
    };
    match result {
        Ok(o) => ImpactRecord {
            observables: Some(Observables::from(&o)),
            ..base
        },
        Err(e) => ImpactRecord {
            status: e.status().to_string(),
            failure: Some(FailureInfo {
                step: e.step(),
                message: e.to_string(),
            }),
            ..base
        },
    }
}

/// Records read back from a run directory.
#[derive(Clone, Debug, Default)]
pub struct Records {
    /// At most one record per pair, sorted by pair.
    pub records: Vec<ImpactRecord>,
    /// Byte length of the well-formed part of the file (where appending may continue).
    pub good_len: u64,
    /// Whether a torn (or malformed) last line was found and left out.
    pub torn_last_line: bool,
    /// Lines that repeated a pair with the same result.
    pub duplicates: usize,
}

/// Reads `impacts.jsonl` of a run directory without changing it. Every record must belong to
/// `spec` (and to its shard); a torn last line is left out, any other malformed line is an error,
/// and a pair recorded twice must have the same result both times.
pub fn read_records(dir: &Path, spec: &RunSpec) -> Result<Records, EnsembleError> {
    let path = dir.join(RECORDS_FILE);
    let bytes = match fs::read(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Records::default()),
        Err(e) => return Err(io("cannot read", &path)(e)),
    };
    let shown = path.display().to_string();
    let mut by_pair: BTreeMap<usize, ImpactRecord> = BTreeMap::new();
    let mut out = Records::default();
    let mut start = 0usize;
    let mut line_no = 0usize;
    while start < bytes.len() {
        line_no += 1;
        let end = bytes[start..].iter().position(|&b| b == b'\n');
        let (line, next, complete) = match end {
            Some(k) => (&bytes[start..start + k], start + k + 1, true),
            None => (&bytes[start..], bytes.len(), false),
        };
        let last = next >= bytes.len();
        if line.iter().all(|b| b.is_ascii_whitespace()) && complete {
            start = next;
            out.good_len = next as u64;
            continue;
        }
        let parsed = std::str::from_utf8(line)
            .map_err(|e| e.to_string())
            .and_then(|s| serde_json::from_str::<ImpactRecord>(s).map_err(|e| e.to_string()));
        let record = match (parsed, complete, last) {
            (Ok(r), true, _) => r,
            // A kill can cut the last write anywhere: drop it, even if it happens to parse.
            (_, false, _) | (Err(_), true, true) => {
                out.torn_last_line = true;
                break;
            }
            (Err(message), true, false) => {
                return Err(EnsembleError::Corrupt {
                    path: shown,
                    line: line_no,
                    message,
                })
            }
        };
        check_record(spec, &record).map_err(|reason| EnsembleError::Foreign {
            path: shown.clone(),
            line: line_no,
            reason,
        })?;
        match by_pair.get(&record.pair) {
            Some(old) if old.same_result(&record) => out.duplicates += 1,
            Some(_) => {
                return Err(EnsembleError::Conflict {
                    path: shown,
                    psi1: record.psi1,
                    disk: record.disk,
                })
            }
            None => {
                by_pair.insert(record.pair, record);
            }
        }
        start = next;
        out.good_len = next as u64;
    }
    out.records = by_pair.into_values().collect();
    Ok(out)
}

fn check_record(spec: &RunSpec, r: &ImpactRecord) -> Result<(), String> {
    if r.pair >= spec.pairs() {
        return Err(format!(
            "pair {} is beyond the sweep's {}",
            r.pair,
            spec.pairs()
        ));
    }
    let p = spec.pair(r.pair);
    if p.psi_index != r.psi_index || p.disk != r.disk {
        return Err(format!(
            "pair {} is not angle {}, disk {}",
            r.pair, r.psi_index, r.disk
        ));
    }
    if p.psi1.to_bits() != r.psi1.to_bits() {
        return Err(format!("Ψ1 = {} where the grid has {}", r.psi1, p.psi1));
    }
    if p.seed != r.seed {
        return Err(format!(
            "seed {} where disk {} has {}",
            r.seed, r.disk, p.seed
        ));
    }
    if !spec.owns(r.pair) {
        return Err(format!(
            "pair {} is outside shard {}",
            r.pair,
            spec.shard.expect("owns() is true without a shard")
        ));
    }
    Ok(())
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so a
/// reader sees either the old file or the whole new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), EnsembleError> {
    crate::files::write_atomic(path, bytes).map_err(io("cannot write", path))
}

/// Header of `results.csv`.
pub const RESULTS_HEADER: [&str; 36] = [
    "psi1",
    "disk",
    "seed",
    "status",
    "e",
    "mu",
    "omega",
    "tau_c",
    "slide_length",
    "energy_error",
    "steps",
    "force_evaluations",
    "springs",
    "points",
    "vt_initial",
    "vn_initial",
    "vt_final",
    "vn_final",
    "energy_initial",
    "energy_translation",
    "energy_rotation",
    "energy_vibration",
    "energy_wall",
    "energy_contact",
    "end_margin",
    "compression_time",
    "x_a",
    "x_b",
    "x_c",
    "contact_points",
    "disk_mean_rest",
    "wall_mean_rest",
    "disk_ka",
    "wall_ka",
    "failure_step",
    "failure_message",
];

fn num(v: f64) -> String {
    // Rust's shortest round-trip form: the same bits always give the same text.
    if v.is_finite() {
        format!("{v:?}")
    } else {
        String::new()
    }
}

/// The table `results.csv`: one row per record, in the order given (sorted by pair), no timings.
pub fn results_table(records: &[ImpactRecord]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(RESULTS_HEADER).expect("writing to memory");
    for r in records {
        let mut row = vec![
            num(r.psi1),
            r.disk.to_string(),
            r.seed.to_string(),
            r.status.clone(),
        ];
        match &r.observables {
            Some(o) => {
                let ints = |v: u64| v.to_string();
                row.extend([
                    num(o.e),
                    num(o.mu),
                    num(o.omega),
                    num(o.tau_c),
                    num(o.slide_length),
                    num(o.energy_error),
                    ints(o.steps),
                    ints(o.force_evaluations),
                    ints(o.springs as u64),
                    ints(o.points as u64),
                    num(o.vt_initial),
                    num(o.vn_initial),
                    num(o.vt_final),
                    num(o.vn_final),
                    num(o.energy_initial),
                    num(o.energy_translation),
                    num(o.energy_rotation),
                    num(o.energy_vibration),
                    num(o.energy_wall),
                    num(o.energy_contact),
                    num(o.end_margin),
                    num(o.compression_time),
                    num(o.x_a),
                    num(o.x_b),
                    num(o.x_c),
                    ints(o.contact_points as u64),
                    num(o.disk_mean_rest),
                    num(o.wall_mean_rest),
                    num(o.disk_ka),
                    num(o.wall_ka),
                ]);
            }
            None => row.extend((0..30).map(|_| String::new())),
        }
        let f = r.failure.as_ref();
        row.push(
            f.and_then(|f| f.step)
                .map_or(String::new(), |s| s.to_string()),
        );
        row.push(f.map_or(String::new(), |f| f.message.clone()));
        w.write_record(&row).expect("writing to memory");
    }
    w.into_inner().expect("writing to memory")
}

/// Options of a sweep that do not change its results.
#[derive(Clone, Debug, Default)]
pub struct SweepOptions {
    /// Worker threads; `None` for all cores.
    pub threads: Option<usize>,
    /// No progress bar (it is also hidden when standard error is not a terminal).
    pub quiet: bool,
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
    pub seconds: f64,
}

impl fmt::Display for SweepReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} pairs ({} already done, {} run now on {} threads in {:.1} s); {} ok",
            self.dir.display(),
            self.share,
            self.already_done,
            self.ran,
            self.threads,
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

/// Creates `dir` for `spec`, or checks that the run it holds has the same spec.
fn open_run_dir(dir: &Path, spec: &RunSpec) -> Result<(), EnsembleError> {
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
            let diff = old.differences(spec);
            if !diff.is_empty() {
                return Err(EnsembleError::Mismatch {
                    dir: shown,
                    differences: diff.join("; "),
                });
            }
            return Ok(());
        }
        let mut entries = fs::read_dir(dir).map_err(|e| bad(e.to_string()))?;
        if entries.next().is_some() {
            return Err(bad("it is not empty and holds no run.json".into()));
        }
    } else {
        fs::create_dir_all(dir).map_err(|e| bad(e.to_string()))?;
    }
    spec.save(dir).map_err(|e| bad(e.to_string()))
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

/// Runs (or resumes) the sweep `spec` in `dir`: every pair of its share that `impacts.jsonl`
/// lacks, in parallel, then writes `results.csv`.
pub fn sweep(
    spec: &RunSpec,
    dir: &Path,
    options: &SweepOptions,
) -> Result<SweepReport, EnsembleError> {
    spec.check()?;
    let started = Instant::now();
    let pool = pool(options.threads)?;
    open_run_dir(dir, spec)?;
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

    let bar = progress_bar(pending.len(), existing.records.len(), options.quiet);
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
            pending.iter().par_bridge().for_each_with(tx, |tx, &p| {
                if abort.load(Ordering::Relaxed) {
                    return;
                }
                let record = run_pair(spec, spec.pair(p));
                if tx.send(record).is_err() {
                    abort.store(true, Ordering::Relaxed);
                }
            });
        });
        writer.join().expect("the writer thread does not panic")
    });
    bar.finish_and_clear();
    written?;
    drop(file);

    let records = read_records(dir, spec)?;
    write_atomic(&dir.join(RESULTS_FILE), &results_table(&records.records))?;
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
        seconds: started.elapsed().as_secs_f64(),
    })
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
    let base = RunSpec::load(first)?.whole();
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
                a: first.display().to_string(),
                b: dir.display().to_string(),
                differences: diff.join("; "),
            });
        }
        sources.push((dir.clone(), spec));
    }
    if out.join(SPEC_JSON).exists() {
        let spec = RunSpec::load(out)?;
        let diff = base.differences(&spec);
        if !diff.is_empty() {
            return Err(EnsembleError::Mismatch {
                dir: out.display().to_string(),
                differences: diff.join("; "),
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

/// `restitution sweep`: options as typed on the command line.
#[derive(clap::Args, Clone, Debug)]
pub struct SweepArgs {
    /// Angle grid Ψ1 = tan γ: start:stop:step (e.g. 0:10:0.5), a list (0,2,4,6) or one value.
    /// Overrides the preset's grid.
    #[arg(long)]
    pub psi: Option<String>,
    /// Disks (lattice realisations) per angle; overrides the preset's.
    #[arg(long)]
    pub disks: Option<usize>,
    /// Run directory: created if new, resumed if it holds the same sweep.
    #[arg(long)]
    pub out: PathBuf,
    /// Named sweep: main, hard-wall, fixed-vn, slow, small, smooth, quick.
    #[arg(long)]
    pub preset: Option<String>,
    /// Run only pairs p with p mod n = i (i/n, e.g. 0/4); join shards with `restitution merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Worker threads (default: all cores). Does not change the results.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Seed base: disk k uses realisation seed BASE + k at every angle.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// TOML file of model parameters; omitted fields keep the paper's values. A preset's
    /// changes are applied on top.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Units reading: literal, lattice-sound, wall-sound or scale:<s>; overrides config and
    /// preset.
    #[arg(long)]
    pub reading: Option<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl SweepArgs {
    /// The spec these options describe (checks everything; touches no file but the config).
    pub fn spec(&self) -> Result<RunSpec, EnsembleError> {
        let mut params = match &self.config {
            Some(path) => ModelParams::from_toml_file(path)?,
            None => ModelParams::default(),
        };
        let preset = self.preset.as_deref().map(presets::preset).transpose()?;
        if let Some(p) = &preset {
            p.apply(&mut params);
        }
        if let Some(r) = &self.reading {
            params.reading = r.parse::<UnitsReading>()?;
        }
        let angles = match (&self.psi, &preset) {
            (Some(text), _) => parse_angles(text)?,
            (None, Some(p)) => p.angles.clone(),
            (None, None) => return Err(EnsembleError::NoAngles),
        };
        let disks = match (self.disks, &preset) {
            (Some(d), _) => d,
            (None, Some(p)) => p.disks,
            (None, None) => return Err(EnsembleError::NoDisks),
        };
        if disks == 0 || disks > MAX_DISKS {
            return Err(EnsembleError::BadDisks(disks));
        }
        let shard = self.shard.as_deref().map(str::parse::<Shard>).transpose()?;
        if self.threads == Some(0) {
            return Err(EnsembleError::BadThreads);
        }
        RunSpec::new(
            params,
            angles,
            disks,
            self.seed,
            preset.map(|p| p.name.to_string()),
            shard,
        )
    }
}

/// `restitution sweep`: resolves the options and runs the sweep.
pub fn sweep_command(args: &SweepArgs) -> Result<SweepReport, EnsembleError> {
    let spec = args.spec()?;
    sweep(
        &spec,
        &args.out,
        &SweepOptions {
            threads: args.threads,
            quiet: args.quiet,
        },
    )
}

/// `restitution merge`: options as typed on the command line.
#[derive(clap::Args, Clone, Debug)]
pub struct MergeArgs {
    /// Run directories of one sweep (e.g. its shards).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The merged run directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// `restitution merge`.
pub fn merge_command(args: &MergeArgs) -> Result<MergeReport, EnsembleError> {
    merge(&args.inputs, &args.out)
}
