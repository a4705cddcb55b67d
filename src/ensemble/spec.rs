//! The spec of a sweep ([`RunSpec`]): the model parameters, the angle grid Ψ1 = tan γ
//! (dimensionless, increasing; [`parse_angles`]), the disks per angle, the seed base and the
//! shard ([`Shard`]); stored as `run.json` and `run.toml` and compared on resume.

use crate::ensemble::lanes::LaneChoice;
use crate::ensemble::presets;
use crate::ensemble::{io, EnsembleError, SPEC_JSON, SPEC_TOML};
use crate::files::write_atomic;
use crate::model::overrides::{params_from_table, parse_overrides, recorded};
use crate::model::params::{validate_psi1, ModelParams, ParamsError, UnitsReading};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};
use std::str::FromStr;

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

/// Parses an angle grid: `a:b:s` (a, a + s, …, up to b), a comma list `0,2,4,6` (increasing),
/// or one value. Every angle must be a valid Ψ1 (finite, in [0, 100]).
///
/// ```
/// use restitution::ensemble::spec::parse_angles;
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
    /// The version of the results ([`crate::model::RESULTS_VERSION`]): part of the identity,
    /// since another one computes other bits. Run directories written before the two versions
    /// were told apart hold the crate version here, which was then the same thing.
    pub version: String,
    /// The crate version of the program that last wrote the directory: "same code", recorded
    /// but not part of the identity (a release that keeps the bits resumes a run of the one
    /// before). Absent in run directories written before 0.3.2.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub program_version: String,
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
    /// The `--set key=value` overrides the parameters were made with, in order, as typed
    /// (already applied to `params`). Recorded, not compared: `params` holds the values they
    /// gave, and a resume is refused only where those differ, so `roughness=0.020` resumes a run
    /// made with `roughness=0.02`, and so does a `--config` of its `run.toml`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<String>,
    /// The lanes the last sweep into the directory ran and how they were chosen (`--lanes`,
    /// [`crate::ensemble::lanes`]). Recorded, not part of the identity: lanes never change the
    /// bits. Absent before 0.4.0 and in a merge.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lanes: Option<LaneChoice>,
    pub params: ModelParams,
}

/// The top-level keys of `run.toml` beside its `[params]` table: the sweep's own settings, the
/// fields of [`RunSpec`] but `params`.
pub const RUN_FILE_KEYS: [&str; 10] = [
    "program",
    "version",
    "program_version",
    "preset",
    "angles",
    "disks",
    "seed_base",
    "shard",
    "overrides",
    "lanes",
];

/// The seed base of a sweep that names none: disk k has seed 1 + k.
pub const DEFAULT_SEED_BASE: u64 = 1;

/// Reads a `--config` file: the fields of [`ModelParams`] at its top level (those it omits keep
/// the paper's values), or a run directory's `run.toml`, of which only the `[params]` table is
/// read: its other keys ([`RUN_FILE_KEYS`]) describe the sweep, not the model, and any other
/// key beside `[params]` is refused. The parameters are validated. (`--set` texts recorded under
/// `overrides` are already applied to `[params]`.)
pub fn read_config(path: &Path) -> Result<ModelParams, ParamsError> {
    let shown = path.display().to_string();
    let text = fs::read_to_string(path).map_err(|source| ParamsError::Read {
        path: shown.clone(),
        source,
    })?;
    let malformed = |message: String| ParamsError::Malformed {
        path: shown.clone(),
        message,
    };
    let mut table: toml::Table =
        toml::from_str(&text).map_err(|e| malformed(e.message().to_string()))?;
    let params = match table.remove("params") {
        Some(toml::Value::Table(inner)) => {
            if let Some(key) = table.keys().find(|k| !RUN_FILE_KEYS.contains(&k.as_str())) {
                return Err(malformed(format!(
                    "`{key}` lies outside the [params] table; in a file with a [params] table \
                     (a run.toml) every model parameter goes in it"
                )));
            }
            params_from_table(inner, &shown)?
        }
        Some(_) => return Err(malformed("`params` must be a table, [params]".into())),
        None => params_from_table(table, &shown)?,
    };
    params.validate()?;
    Ok(params)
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
            version: crate::model::RESULTS_VERSION.to_string(),
            program_version: env!("CARGO_PKG_VERSION").to_string(),
            preset,
            angles,
            disks,
            seed_base,
            shard,
            overrides: Vec::new(),
            lanes: None,
            params,
        };
        spec.check()?;
        Ok(spec)
    }

    pub(super) fn check(&self) -> Result<(), EnsembleError> {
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

    /// The spec as an identity: what decides the results, without the program version that
    /// wrote it, the `--set` texts that gave its parameters and the lanes it ran.
    pub fn identity(&self) -> RunSpec {
        RunSpec {
            program_version: String::new(),
            overrides: Vec::new(),
            lanes: None,
            ..self.clone()
        }
    }

    /// Every difference of identity between `self` (the left side) and `other` (the right),
    /// field by field, comparing values ([`RunSpec::identity`]): `--set roughness=0.020` and
    /// `--set roughness=0.02` give the same `params`, and so no difference.
    pub fn differences(&self, other: &RunSpec) -> Vec<Difference> {
        let a = serde_json::to_value(self.identity()).expect("a spec serialises");
        let b = serde_json::to_value(other.identity()).expect("a spec serialises");
        let mut out = Vec::new();
        diff_values("", &a, &b, &mut out);
        out
    }

    /// Whether `self` and `other` have the same identity ([`RunSpec::differences`] is empty).
    pub fn same_identity(&self, other: &RunSpec) -> bool {
        self.differences(other).is_empty()
    }

    pub(super) fn whole(&self) -> RunSpec {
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

    pub(super) fn save(&self, dir: &Path) -> Result<(), EnsembleError> {
        let json = serde_json::to_string_pretty(self).expect("a spec serialises") + "\n";
        write_atomic(&dir.join(SPEC_JSON), json.as_bytes())?;
        let toml = format!(
            "# restitution sweep: written by `restitution {}` (results version {}); run.json is the \
             canonical copy.\n# The [params] table is a valid --config file.\n{}",
            if self.program_version.is_empty() {
                &self.version
            } else {
                &self.program_version
            },
            self.version,
            toml::to_string(self).map_err(|e| EnsembleError::Io {
                action: "cannot write",
                path: dir.join(SPEC_TOML).display().to_string(),
                source: std::io::Error::other(e.to_string()),
            })?
        );
        write_atomic(&dir.join(SPEC_TOML), toml.as_bytes())?;
        Ok(())
    }
}

/// One field in which two specs differ: its path in `run.json` (`params.roughness`) and the
/// value on each side, as JSON text (shortened past 60 characters).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Difference {
    pub field: String,
    pub left: String,
    pub right: String,
}

/// The differences in words, field by field: `params.roughness: 0.02 in run.json, 0.03 on the
/// command line; …`, with `left` and `right` naming the two sides.
///
/// ```
/// use restitution::ensemble::spec::{describe_differences, Difference};
/// let d = Difference { field: "disks".into(), left: "3".into(), right: "5".into() };
/// assert_eq!(
///     describe_differences(&[d], "in run.json", "on the command line"),
///     "disks: 3 in run.json, 5 on the command line"
/// );
/// ```
pub fn describe_differences(diffs: &[Difference], left: &str, right: &str) -> String {
    diffs
        .iter()
        .map(|d| format!("{}: {} {left}, {} {right}", d.field, d.left, d.right))
        .collect::<Vec<_>>()
        .join("; ")
}

fn diff_values(
    path: &str,
    a: &serde_json::Value,
    b: &serde_json::Value,
    out: &mut Vec<Difference>,
) {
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
                let s = match v {
                    Value::Null => "none".to_string(),
                    other => other.to_string(),
                };
                if s.len() > 60 {
                    format!("{}…", &s[..s.floor_char_boundary(57)])
                } else {
                    s
                }
            };
            out.push(Difference {
                field: path.to_string(),
                left: show(a),
                right: show(b),
            });
        }
        _ => {}
    }
}

/// A sweep as asked for (by `restitution sweep`'s options): each field that is `None` falls back
/// to the preset's, and a missing grid or disk count without a preset is an error.
#[derive(Clone, Debug, Default)]
pub struct SweepRequest {
    /// Angle grid text for [`parse_angles`]; overrides the preset's grid.
    pub psi: Option<String>,
    /// Disks per angle; overrides the preset's.
    pub disks: Option<usize>,
    /// Named sweep (see [`presets::preset`]).
    pub preset: Option<String>,
    /// Shard text `i/n` (see [`Shard`]).
    pub shard: Option<String>,
    /// Worker threads; only checked here (it does not change the results).
    pub threads: Option<usize>,
    /// Seed base: disk k uses realisation seed `seed + k` at every angle; `None` for
    /// [`DEFAULT_SEED_BASE`].
    pub seed: Option<u64>,
    /// TOML file of model parameters; a preset's changes are applied on top.
    pub config: Option<PathBuf>,
    /// Units reading text; overrides config and preset.
    pub reading: Option<String>,
    /// `--set key=value` texts, applied last (over config, preset and reading), in order.
    pub set: Vec<String>,
}

impl SweepRequest {
    /// Whether the request names none of a sweep's settings but perhaps its disk count (no
    /// preset, grid, seed, config, reading or `--set`): it asks to continue the run its
    /// directory holds, or, with `disks`, to grow it.
    pub fn continues_stored(&self) -> bool {
        self.psi.is_none()
            && self.preset.is_none()
            && self.seed.is_none()
            && self.config.is_none()
            && self.reading.is_none()
            && self.set.is_empty()
    }

    /// The spec to run in `dir`. When the request continues the stored run
    /// ([`SweepRequest::continues_stored`]), it is the one `dir/run.json` holds, with the disk
    /// count and the shard of the request where they are given (so `--disks` grows it, and a
    /// different shard is refused as a mismatch); a stored run of another results version is
    /// refused, since this program would not continue it with the same bits. Otherwise it is
    /// [`SweepRequest::spec`].
    pub fn spec_in(&self, dir: &Path) -> Result<RunSpec, EnsembleError> {
        if !self.continues_stored() || (self.disks.is_some() && !dir.join(SPEC_JSON).is_file()) {
            return self.spec();
        }
        if !dir.join(SPEC_JSON).is_file() {
            return Err(EnsembleError::NothingToResume {
                path: dir.display().to_string(),
            });
        }
        let stored = RunSpec::load(dir)?;
        if stored.version != crate::model::RESULTS_VERSION {
            return Err(EnsembleError::OtherVersion {
                dir: dir.display().to_string(),
                stored: stored.version,
                current: crate::model::RESULTS_VERSION.to_string(),
            });
        }
        if self.threads == Some(0) {
            return Err(EnsembleError::BadThreads);
        }
        stored.params.validate()?;
        let shard = match self.shard.as_deref() {
            Some(text) => Some(text.parse::<Shard>()?),
            None => stored.shard,
        };
        let spec = RunSpec {
            program_version: env!("CARGO_PKG_VERSION").to_string(),
            disks: self.disks.unwrap_or(stored.disks),
            shard,
            ..stored
        };
        spec.check()?;
        Ok(spec)
    }

    /// The spec these options describe (checks everything; touches no file but the config).
    pub fn spec(&self) -> Result<RunSpec, EnsembleError> {
        let mut params = match &self.config {
            Some(path) => read_config(path)?,
            None => ModelParams::default(),
        };
        let preset = self.preset.as_deref().map(presets::preset).transpose()?;
        if let Some(p) = &preset {
            p.apply(&mut params);
        }
        if let Some(r) = &self.reading {
            params.reading = r.parse::<UnitsReading>()?;
        }
        let overrides = parse_overrides(&self.set)?;
        let params = params.with_overrides(&overrides)?;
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
        let mut spec = RunSpec::new(
            params,
            angles,
            disks,
            self.seed.unwrap_or(DEFAULT_SEED_BASE),
            preset.map(|p| p.name.to_string()),
            shard,
        )?;
        spec.overrides = recorded(&overrides);
        Ok(spec)
    }
}
