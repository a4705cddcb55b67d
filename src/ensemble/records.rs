//! The records of a run directory: one [`ImpactRecord`] a line of `impacts.jsonl` (read back
//! with [`read_records`], which drops a torn last line), and the table `results.csv`
//! ([`results_table`]), one row per pair, no timings.

use crate::ensemble::spec::{Pair, RunSpec};
use crate::ensemble::{io, EnsembleError, RECORDS_FILE};
use crate::model::batch::run_angles;
use crate::model::impact::{run_impact, ImpactError, ImpactOutcome};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::time::Instant;

use crate::ensemble::observables::nullable;
pub use crate::ensemble::observables::{num, opt, Observables, GRIP_RATIO};

/// Why an impact gave no observables: the step it stopped at and the full message.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailureInfo {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<u64>,
    pub message: String,
}

/// The status of a successful impact; failures use [`crate::model::impact::ImpactError::status`].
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
    record(pair, result, started.elapsed().as_secs_f64())
}

/// Runs the pairs of one disk (one seed) together, `lanes` impacts at a time, one per SIMD lane
/// ([`run_angles`]; 0 for the processor's width), and hands each record to `send` as its
/// impact ends. Each record is the one [`run_pair`] gives, its timing apart.
pub fn run_disk(spec: &RunSpec, pairs: &[Pair], lanes: usize, mut send: impl FnMut(ImpactRecord)) {
    let Some(first) = pairs.first() else { return };
    assert!(
        pairs.iter().all(|p| p.seed == first.seed),
        "one disk's pairs share its seed"
    );
    let psis: Vec<f64> = pairs.iter().map(|p| p.psi1).collect();
    run_angles(&spec.params, first.seed, &psis, lanes, |i, end, seconds| {
        send(record(pairs[i], end.map(|(o, _)| o), seconds))
    });
}

/// The record of `pair`'s outcome or typed failure, which took `seconds`.
fn record(pair: Pair, result: Result<ImpactOutcome, ImpactError>, seconds: f64) -> ImpactRecord {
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
        let mut record = match (parsed, complete, last) {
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
        record.observables = record.observables.map(Observables::with_derived);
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

/// Header of `results.csv`: the pair, every observable in the record's order
/// ([`crate::ensemble::observables`]), then the failure.
pub fn results_header() -> Vec<&'static str> {
    let mut h = vec!["psi1", "disk", "seed", "status"];
    h.extend_from_slice(crate::ensemble::observables::OBSERVABLE_NAMES);
    h.extend(["failure_step", "failure_message"]);
    h
}

/// The table `results.csv`: one row per record, in the order given (sorted by pair), no timings.
pub fn results_table(records: &[ImpactRecord]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(results_header()).expect("writing to memory");
    for r in records {
        let mut row = vec![
            num(r.psi1),
            r.disk.to_string(),
            r.seed.to_string(),
            r.status.clone(),
        ];
        match &r.observables {
            Some(o) => row.extend(o.cells()),
            None => row.extend(
                (0..crate::ensemble::observables::OBSERVABLE_NAMES.len()).map(|_| String::new()),
            ),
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
