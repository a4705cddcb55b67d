//! Ensemble statistics per angle: the points and error bars of the paper's Figs. 2 and 4.
//!
//! For each Ψ1 = tan γ and each observable X ∈ {e (eq. 1), μ = |J·t|/|J·n|, ω (c/R), τc (R/c),
//! slide length (R), relative energy error, the measured tan α (chord, fit) and x_c − x_a at
//! maximum compression (C17)}, over the n successful impacts at that angle:
//! mean X̄ = Σ X_k / n, sample standard deviation s = √(Σ (X_k − X̄)² / (n − 1)) (none for n < 2),
//! and standard error s/√n ([`crate::stats::Stat`]; an undefined value is an empty CSV cell
//! and a JSON `null`). The paper's error bars are s over 100
//! disks. Failed impacts (energy bound, slid off, captured, …) are counted per status and listed
//! with seed and message, never silently dropped; pairs not yet run are counted as missing.
//!
//! [`load`] returns the rows and the per-disk samples (Ψ1, e, μ) that the fitter uses;
//! `restitution summarize` prints the rows and writes `summary.csv` and `summary.json`.

use crate::ensemble::observables::{Summarised, SUMMARISED_NAMES};
use crate::ensemble::records::{num, opt as num_opt, read_records, ImpactRecord, GRIP_RATIO};
use crate::ensemble::spec::RunSpec;
use crate::ensemble::EnsembleError;
use crate::stats::Stat;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Per-angle statistics, one file each.
pub const SUMMARY_CSV: &str = "summary.csv";
pub const SUMMARY_JSON: &str = "summary.json";

/// One failed impact, for the list under the table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FailedImpact {
    pub disk: usize,
    pub seed: u64,
    pub status: String,
    pub step: Option<u64>,
    pub message: String,
}

/// The statistics of one angle.
#[derive(Clone, Debug, PartialEq)]
pub struct AngleSummary {
    pub psi1: f64,
    /// Pairs of this angle that the run directory's share holds.
    pub n_expected: usize,
    pub n_ok: usize,
    pub n_failed: usize,
    /// Pairs not run yet (expected − ok − failed).
    pub n_missing: usize,
    /// Failed impacts per status word.
    pub failures: BTreeMap<String, usize>,
    pub failed: Vec<FailedImpact>,
    /// Mean, sd and SE of every averaged observable ([`crate::ensemble::observables`]); n = 0
    /// for one that records made before it was measured lack.
    pub stat: Summarised,
    /// Finished impacts whose slip ratio is below [`GRIP_RATIO`] (gripped: the contact stopped
    /// sliding forward, reversal included) and below −[`GRIP_RATIO`] (reversed).
    pub gripped: usize,
    pub reversed: usize,
}

impl AngleSummary {
    /// The share of the impacts with a slip ratio that gripped (and that reversed), if any has
    /// one (none at normal incidence).
    pub fn grip_shares(&self) -> Option<(f64, f64)> {
        let n = self.stat.slip_ratio.n as f64;
        (self.stat.slip_ratio.n > 0).then(|| (self.gripped as f64 / n, self.reversed as f64 / n))
    }

    /// A flat JSON object: psi1, n_ok, n_failed, n_missing, then `<x>_mean`, `<x>_sd`,
    /// `<x>_sem`, `<x>_n` for every observable, `failures` (counts per status) and `failed`
    /// (each failed impact). An undefined value (n < 2 for sd and sem, n = 0 for the mean)
    /// is `null`.
    pub fn to_json(&self) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        let f = |v: f64| serde_json::to_value(v).expect("a number");
        let opt = |v: Option<f64>| serde_json::to_value(v).expect("a number or null");
        m.insert("psi1".into(), f(self.psi1));
        m.insert("n_expected".into(), self.n_expected.into());
        m.insert("n_ok".into(), self.n_ok.into());
        m.insert("n_failed".into(), self.n_failed.into());
        m.insert("n_missing".into(), self.n_missing.into());
        for (name, s) in self.stat.named() {
            m.insert(format!("{name}_mean"), opt(s.checked_mean()));
            m.insert(format!("{name}_sd"), opt(s.checked_sd()));
            m.insert(format!("{name}_sem"), opt(s.checked_sem()));
            m.insert(format!("{name}_n"), s.n.into());
        }
        let shares = self.grip_shares();
        m.insert("grip_share".into(), opt(shares.map(|s| s.0)));
        m.insert("reversed_share".into(), opt(shares.map(|s| s.1)));
        m.insert(
            "failures".into(),
            serde_json::to_value(&self.failures).expect("a map"),
        );
        m.insert(
            "failed".into(),
            serde_json::to_value(&self.failed).expect("a list"),
        );
        serde_json::Value::Object(m)
    }
}

/// One successful impact, for fits: Ψ1, the disk, and its e and μ.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sample {
    pub psi1: f64,
    pub disk: usize,
    pub seed: u64,
    pub e: f64,
    pub mu: f64,
}

/// Rows and samples of a run.
#[derive(Clone, Debug)]
pub struct EnsembleSummary {
    pub spec: RunSpec,
    /// One row per angle of the grid, increasing Ψ1.
    pub rows: Vec<AngleSummary>,
    /// Every successful impact, sorted by Ψ1 then disk.
    pub samples: Vec<Sample>,
}

/// The statistics of `records` under `spec` (pure: no files). Records of pairs outside the grid
/// are ignored; pairs of the share with no record count as missing.
pub fn summarize_records(spec: &RunSpec, records: &[ImpactRecord]) -> EnsembleSummary {
    let mut by_angle: Vec<Vec<&ImpactRecord>> = vec![Vec::new(); spec.angles.len()];
    for r in records {
        if let Some(v) = by_angle.get_mut(r.psi_index) {
            v.push(r);
        }
    }
    let mut expected = vec![0usize; spec.angles.len()];
    for p in spec.share() {
        expected[spec.pair(p).psi_index] += 1;
    }
    let mut samples = Vec::new();
    let rows = by_angle
        .iter_mut()
        .enumerate()
        .map(|(a, recs)| {
            recs.sort_by_key(|r| r.disk);
            let ok: Vec<_> = recs
                .iter()
                .filter_map(|r| r.observables.as_ref().filter(|_| r.is_ok()).map(|o| (r, o)))
                .collect();
            let mut failures = BTreeMap::new();
            let failed: Vec<FailedImpact> = recs
                .iter()
                .filter(|r| !r.is_ok() || r.observables.is_none())
                .map(|r| {
                    *failures.entry(r.status.clone()).or_insert(0) += 1;
                    FailedImpact {
                        disk: r.disk,
                        seed: r.seed,
                        status: r.status.clone(),
                        step: r.failure.as_ref().and_then(|f| f.step),
                        message: r.failure.as_ref().map_or_else(
                            || "no observables recorded".into(),
                            |f| f.message.clone(),
                        ),
                    }
                })
                .collect();
            for (r, o) in &ok {
                samples.push(Sample {
                    psi1: r.psi1,
                    disk: r.disk,
                    seed: r.seed,
                    e: o.e,
                    mu: o.mu,
                });
            }
            let (n_ok, n_failed) = (ok.len(), failed.len());
            AngleSummary {
                psi1: spec.angles[a],
                n_expected: expected[a],
                n_ok,
                n_failed,
                n_missing: expected[a].saturating_sub(n_ok + n_failed),
                failures,
                failed,
                stat: Summarised::of(ok.iter().map(|(_, o)| *o)),
                gripped: ok
                    .iter()
                    .filter(|(_, o)| o.slip_ratio.is_some_and(|r| r < GRIP_RATIO))
                    .count(),
                reversed: ok
                    .iter()
                    .filter(|(_, o)| o.slip_ratio.is_some_and(|r| r < -GRIP_RATIO))
                    .count(),
            }
        })
        .collect();
    EnsembleSummary {
        spec: spec.clone(),
        rows,
        samples,
    }
}

/// Reads a run directory (its spec and `impacts.jsonl`, so a run still in progress can be
/// summarised) and computes the per-angle rows and the per-disk samples.
pub fn load(dir: &Path) -> Result<EnsembleSummary, EnsembleError> {
    let spec = RunSpec::load(dir)?;
    let records = read_records(dir, &spec)?;
    Ok(summarize_records(&spec, &records.records))
}

/// The rows as CSV: psi1, counts, then mean/sd/sem/n of each observable, then the failures as
/// `status:count` separated by `;`.
pub fn summary_csv(rows: &[AngleSummary]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![
        "psi1".to_string(),
        "n_expected".into(),
        "n_ok".into(),
        "n_failed".into(),
        "n_missing".into(),
    ];
    for name in SUMMARISED_NAMES {
        for s in ["mean", "sd", "sem", "n"] {
            header.push(format!("{name}_{s}"));
        }
    }
    header.push("grip_share".into());
    header.push("reversed_share".into());
    header.push("failures".into());
    w.write_record(&header).expect("writing to memory");
    for r in rows {
        let mut row = vec![
            num(r.psi1),
            r.n_expected.to_string(),
            r.n_ok.to_string(),
            r.n_failed.to_string(),
            r.n_missing.to_string(),
        ];
        for (_, s) in r.stat.named() {
            row.extend([
                num_opt(s.checked_mean()),
                num_opt(s.checked_sd()),
                num_opt(s.checked_sem()),
                s.n.to_string(),
            ]);
        }
        let shares = r.grip_shares();
        row.push(num_opt(shares.map(|s| s.0)));
        row.push(num_opt(shares.map(|s| s.1)));
        let failures: Vec<String> = r.failures.iter().map(|(k, v)| format!("{k}:{v}")).collect();
        row.push(failures.join(";"));
        w.write_record(&row).expect("writing to memory");
    }
    w.into_inner().expect("writing to memory")
}

/// The rows as a JSON array (see [`AngleSummary::to_json`]).
pub fn summary_json(rows: &[AngleSummary]) -> serde_json::Value {
    serde_json::Value::Array(rows.iter().map(AngleSummary::to_json).collect())
}

/// A table for people: one line per angle, then every failed impact.
pub fn summary_text(summary: &EnsembleSummary) -> String {
    let spec = &summary.spec;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} angles × {} disks (seeds {}..{}), {} + {} points, reading {}, |v| = {} c{}{}",
        spec.angles.len(),
        spec.disks,
        spec.seed_base,
        spec.seed_base + spec.disks as u64 - 1,
        spec.params.disk_points,
        spec.params.wall_points,
        spec.params.reading,
        spec.params.speed,
        spec.preset
            .as_ref()
            .map_or(String::new(), |p| format!(", preset {p}")),
        spec.shard.map_or(String::new(), |s| format!(", shard {s}")),
    );
    let _ = writeln!(
        s,
        "{:>6} {:>4} {:>4} {:>4}  {:>6} {:>6} {:>6}  {:>6} {:>6} {:>6}  {:>17}  {:>13}  {:>7}  {:>5}",
        "Ψ1",
        "ok",
        "fail",
        "miss",
        "e",
        "sd",
        "SE",
        "μ",
        "sd",
        "SE",
        "ω (c/R) ± sd",
        "τc (R/c) ± sd",
        "slide R",
        "grip"
    );
    // A value or `-` where it is undefined (the mean below n = 1, sd and SE below n = 2).
    let cell = |v: Option<f64>, w: usize, p: usize| match v {
        Some(v) => format!("{v:>w$.p$}"),
        None => format!("{:>w$}", "-"),
    };
    let pm = |st: &Stat, w: usize, p: usize| match (st.checked_mean(), st.checked_sd()) {
        (None, _) => format!("{:>w$}", "-"),
        (Some(mean), Some(sd)) => format!("{:>w$}", format!("{mean:.p$} ± {sd:.p$}")),
        (Some(mean), None) => format!("{:>w$}", format!("{mean:.p$}")),
    };
    let three = |st: &Stat| {
        [st.checked_mean(), st.checked_sd(), st.checked_sem()]
            .map(|v| cell(v, 6, 3))
            .join(" ")
    };
    for r in &summary.rows {
        let _ = writeln!(
            s,
            "{:>6} {:>4} {:>4} {:>4}  {}  {}  {}  {}  {}  {}",
            r.psi1,
            r.n_ok,
            r.n_failed,
            r.n_missing,
            three(&r.stat.e),
            three(&r.stat.mu),
            pm(&r.stat.omega, 17, 4),
            pm(&r.stat.tau_c, 13, 1),
            cell(r.stat.slide_length.checked_mean(), 7, 2),
            cell(r.grip_shares().map(|g| g.0), 5, 2),
        );
    }
    let _ = writeln!(
        s,
        "(mean, sample sd and standard error sd/√n of e and μ over the finished impacts; grip: the \
         share of oblique impacts with slip ratio below {GRIP_RATIO})"
    );
    let failed: Vec<(f64, &FailedImpact)> = summary
        .rows
        .iter()
        .flat_map(|r| r.failed.iter().map(move |f| (r.psi1, f)))
        .collect();
    if failed.is_empty() {
        let _ = writeln!(s, "no failed impacts");
    } else {
        let _ = writeln!(s, "{} failed impacts:", failed.len());
        for (psi, f) in failed {
            let _ = writeln!(
                s,
                "  Ψ1 = {psi}, disk {} (seed {}): {}: {}",
                f.disk, f.seed, f.status, f.message
            );
        }
    }
    s
}

/// `restitution summarize`: writes `summary.csv` and `summary.json` into the run directory `dir`
/// and returns what to print (the JSON array with `json`, the table otherwise).
pub fn summarize_dir(dir: &Path, json: bool) -> Result<String, EnsembleError> {
    let spec = RunSpec::load(dir)?;
    let records = read_records(dir, &spec)?;
    // The per-pair table is derived from the records too: rewritten with the summaries, so a
    // column added since the sweep ran (slip, slip_ratio) reaches it without rerunning anything.
    crate::files::write_atomic(
        &dir.join(crate::ensemble::RESULTS_FILE),
        &crate::ensemble::records::results_table(&records.records),
    )?;
    let summary = write_summaries(dir, &spec, &records.records)?;
    Ok(if json {
        summary_json_text(&summary.rows)
    } else {
        summary_text(&summary)
    })
}

fn summary_json_text(rows: &[AngleSummary]) -> String {
    serde_json::to_string_pretty(&summary_json(rows)).expect("serialisable") + "\n"
}

/// Writes `summary.csv` and `summary.json` of `records` (the run directory `dir` of `spec`)
/// and returns the summary: every sweep ends with it, so a finished run directory (a scan cell
/// included) carries its summaries, and `restitution summarize` rewrites them.
pub fn write_summaries(
    dir: &Path,
    spec: &RunSpec,
    records: &[ImpactRecord],
) -> Result<EnsembleSummary, EnsembleError> {
    let summary = summarize_records(spec, records);
    crate::files::write_atomic(&dir.join(SUMMARY_CSV), &summary_csv(&summary.rows))?;
    crate::files::write_atomic(
        &dir.join(SUMMARY_JSON),
        summary_json_text(&summary.rows).as_bytes(),
    )?;
    Ok(summary)
}
