//! The records of a run directory: one [`ImpactRecord`] a line of `impacts.jsonl` (read back
//! with [`read_records`], which drops a torn last line), and the table `results.csv`
//! ([`results_table`]), one row per pair, no timings.

use crate::ensemble::spec::{Pair, RunSpec};
use crate::ensemble::{io, EnsembleError, RECORDS_FILE};
use crate::model::batch::run_angles;
use crate::model::impact::{run_impact, ImpactError, ImpactOutcome};
use crate::model::tilt::ContactEnd;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::time::Instant;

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
    /// Signed x_c − x_a at maximum compression (R). Absent (None) in records written before
    /// it was measured, as are the fields below.
    #[serde(default)]
    pub xc_minus_xa: Option<f64>,
    /// Which end A (at x_a) is along the sliding direction: trailing or leading; none at
    /// normal incidence.
    #[serde(default)]
    pub a_end: Option<ContactEnd>,
    /// Measured tan α along t at maximum compression: chord of the wall surface over [x_a, x_b]
    /// and least-squares slope of its points there ([`crate::model::tilt`]).
    #[serde(default)]
    pub tan_alpha_chord: Option<f64>,
    #[serde(default)]
    pub tan_alpha_fit: Option<f64>,
    /// Wall surface points in [x_a, x_b] behind `tan_alpha_fit`.
    #[serde(default)]
    pub fit_points: Option<usize>,
    /// tan α of the wall surface's displacement y − y₀ over [x_a, x_b] at maximum compression:
    /// chord and least-squares slope ([`crate::model::impact::MaxCompression`]); absent in
    /// records written before it was measured.
    #[serde(default)]
    pub tan_alpha_deform_chord: Option<f64>,
    #[serde(default)]
    pub tan_alpha_deform_fit: Option<f64>,
    /// The slip of the contact point at release, v_t + ωR (c; R = 1): the final velocity along t
    /// plus the spin, positive while the disk's bottom still slides forward along the motion
    /// (MODEL.md §9.2). Derived from `vt_final` and `omega`; records written before it was stored
    /// get it when read ([`Observables::with_derived`]).
    #[serde(default)]
    pub slip: Option<f64>,
    /// slip / v_t(0): 1 for a contact that slid freely, below [`GRIP_RATIO`] for one that
    /// stopped sliding forward (gripped), below −[`GRIP_RATIO`] for one that reversed; none at
    /// normal incidence (v_t(0) = 0).
    #[serde(default)]
    pub slip_ratio: Option<f64>,
}

/// A contact whose slip ratio at release is below this gripped (issue 22: the contact stopped
/// sliding forward, reversal included); below its negative it reversed.
pub const GRIP_RATIO: f64 = 0.25;

impl Observables {
    /// The slip v_t + ωR at release and its ratio to v_t(0), from `vt_final`, `omega` and
    /// `vt_initial` (R = 1 in the units of the model).
    pub fn slip_of(vt_final: f64, omega: f64, vt_initial: f64) -> (Option<f64>, Option<f64>) {
        let slip = vt_final + omega;
        let ratio = slip / vt_initial;
        (
            slip.is_finite().then_some(slip),
            (vt_initial != 0.0 && ratio.is_finite()).then_some(ratio),
        )
    }

    /// The observables with the derived columns (`slip`, `slip_ratio`) filled in where a record
    /// written before they were stored lacks them.
    pub fn with_derived(mut self) -> Observables {
        if self.slip.is_none() {
            (self.slip, self.slip_ratio) =
                Self::slip_of(self.vt_final, self.omega, self.vt_initial);
        }
        self
    }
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
            xc_minus_xa: mc.map(|m| m.xc_minus_xa).filter(|v| v.is_finite()),
            a_end: mc.and_then(|m| m.a_end),
            tan_alpha_chord: mc.and_then(|m| m.tan_alpha_chord).filter(|v| v.is_finite()),
            tan_alpha_fit: mc.and_then(|m| m.tan_alpha_fit).filter(|v| v.is_finite()),
            fit_points: mc.map(|m| m.fit_points),
            tan_alpha_deform_chord: mc
                .and_then(|m| m.tan_alpha_deform_chord)
                .filter(|v| v.is_finite()),
            tan_alpha_deform_fit: mc
                .and_then(|m| m.tan_alpha_deform_fit)
                .filter(|v| v.is_finite()),
            slip: None,
            slip_ratio: None,
        }
        .with_derived()
    }
}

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

/// Header of `results.csv`.
pub const RESULTS_HEADER: [&str; 45] = [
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
    "xc_minus_xa",
    "a_end",
    "tan_alpha_chord",
    "tan_alpha_fit",
    "fit_points",
    "tan_alpha_deform_chord",
    "tan_alpha_deform_fit",
    "slip",
    "slip_ratio",
    "failure_step",
    "failure_message",
];

/// A CSV cell of a number: Rust's shortest round-trip form (the same bits always give the same
/// text), empty for a non-finite value.
pub(crate) fn num(v: f64) -> String {
    // Rust's shortest round-trip form: the same bits always give the same text.
    if v.is_finite() {
        format!("{v:?}")
    } else {
        String::new()
    }
}

/// An absent measurement is an empty cell.
pub(crate) fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), num)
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
                    opt(o.xc_minus_xa),
                    o.a_end.map_or(String::new(), |a| a.as_str().to_string()),
                    opt(o.tan_alpha_chord),
                    opt(o.tan_alpha_fit),
                    o.fit_points.map_or(String::new(), |n| n.to_string()),
                    opt(o.tan_alpha_deform_chord),
                    opt(o.tan_alpha_deform_fit),
                    opt(o.slip),
                    opt(o.slip_ratio),
                ]);
            }
            None => row.extend((0..RESULTS_HEADER.len() - 6).map(|_| String::new())),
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
