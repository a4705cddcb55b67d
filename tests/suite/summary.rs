//! Per-angle statistics on hand-made records: mean, sample standard deviation (n − 1), standard
//! error sd/√n and counts; failed impacts are counted per status and listed, missing pairs
//! counted, nothing silently dropped.

use restitution::ensemble::records::{FailureInfo, ImpactRecord, Observables};
use restitution::ensemble::spec::RunSpec;
use restitution::ensemble::summary::{summarize_records, summary_csv, summary_json};
use restitution::model::params::ModelParams;

/// Statistics of a handful of exact decimal values agree to a few ulps of the values.
const STAT_TOLERANCE: f64 = 1e-14;

fn record(spec: &RunSpec, psi_index: usize, disk: usize, e: Option<f64>) -> ImpactRecord {
    let pair = spec.pair(psi_index * spec.disks + disk);
    ImpactRecord {
        pair: pair.index,
        psi_index,
        psi1: pair.psi1,
        disk,
        seed: pair.seed,
        status: if e.is_some() { "ok" } else { "slid-off" }.into(),
        failure: e.is_none().then(|| FailureInfo {
            step: Some(1234),
            message: "the disk slid off".into(),
        }),
        observables: e.map(|e| Observables {
            e,
            mu: e / 10.0,
            omega: -e,
            tau_c: 10.0 * e,
            slide_length: e,
            energy_error: 1e-6,
            ..Observables::default()
        }),
        wall_seconds: 1.0,
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= STAT_TOLERANCE * b.abs().max(1.0)
}

#[test]
fn mean_sd_sem_and_counts_per_angle() {
    let spec = RunSpec::new(ModelParams::default(), vec![0.0, 1.5], 4, 7, None, None).unwrap();
    let mut recs: Vec<ImpactRecord> = [1.0, 2.0, 3.0, 4.0]
        .iter()
        .enumerate()
        .map(|(k, &e)| record(&spec, 0, k, Some(e)))
        .collect();
    recs.push(record(&spec, 1, 0, Some(0.5)));
    recs.push(record(&spec, 1, 1, None));
    recs.push(record(&spec, 1, 3, Some(1.5)));
    let s = summarize_records(&spec, &recs);
    assert_eq!(s.rows.len(), 2);

    let a = &s.rows[0];
    assert_eq!((a.n_ok, a.n_failed, a.n_missing), (4, 0, 0));
    // e = 1, 2, 3, 4: mean 2.5, sd = √(5/3), sem = sd/2.
    assert!(close(a.stat.e.mean, 2.5));
    assert!(close(a.stat.e.sd, (5.0f64 / 3.0).sqrt()));
    assert!(close(a.stat.e.sem(), (5.0f64 / 3.0).sqrt() / 2.0));
    assert_eq!(a.stat.e.n, 4);
    assert!(
        close(a.stat.mu.mean, 0.25)
            && close(a.stat.omega.mean, -2.5)
            && close(a.stat.tau_c.mean, 25.0)
    );

    let b = &s.rows[1];
    assert_eq!((b.n_ok, b.n_failed, b.n_missing), (2, 1, 1));
    assert_eq!(b.failures.get("slid-off"), Some(&1));
    assert_eq!(b.failed.len(), 1);
    assert_eq!((b.failed[0].disk, b.failed[0].seed), (1, 8));
    assert_eq!(b.failed[0].step, Some(1234));
    assert!(close(b.stat.e.mean, 1.0) && close(b.stat.e.sd, 0.5f64.sqrt()));

    assert_eq!(s.samples.len(), 6, "every successful impact is a sample");
    assert!(s.samples.iter().all(|x| close(x.mu, x.e / 10.0)));

    let json = summary_json(&s.rows);
    let row = &json[1];
    for key in [
        "psi1",
        "e_mean",
        "e_sd",
        "mu_mean",
        "mu_sd",
        "omega_mean",
        "n_ok",
        "n_failed",
    ] {
        assert!(!row[key].is_null(), "{key} missing");
    }
    assert_eq!(row["psi1"], 1.5);
    assert_eq!(row["n_failed"], 1);
    assert_eq!(row["failures"]["slid-off"], 1);

    let csv = String::from_utf8(summary_csv(&s.rows)).unwrap();
    let last = csv.lines().nth(2).unwrap();
    assert!(
        last.starts_with("1.5,4,2,1,1,") && last.ends_with("slid-off:1"),
        "{last}"
    );
}

#[test]
fn one_sample_has_a_mean_but_no_spread_and_none_has_nothing() {
    let spec = RunSpec::new(ModelParams::default(), vec![0.0, 1.0], 2, 1, None, None).unwrap();
    let recs = vec![
        record(&spec, 0, 0, Some(0.9)),
        record(&spec, 1, 0, None),
        record(&spec, 1, 1, None),
    ];
    let s = summarize_records(&spec, &recs);
    assert_eq!(s.rows[0].stat.e.mean, 0.9);
    assert!(s.rows[0].stat.e.checked_sd().is_none() && s.rows[0].stat.e.checked_sem().is_none());
    assert_eq!(s.rows[0].n_missing, 1);
    assert_eq!((s.rows[1].n_ok, s.rows[1].n_failed), (0, 2));
    assert!(s.rows[1].stat.e.checked_mean().is_none());
    assert!(
        summary_json(&s.rows)[1]["e_mean"].is_null(),
        "NaN is written as null"
    );
}

/// The slip at release is v_t + ωR (R = 1) and its ratio to v_t(0); a record written before it
/// was stored gets it when read back; the summary counts a contact that stopped sliding forward
/// (ratio below 0.25) as gripped and one that reversed (below −0.25) as both; the transition
/// table puts the full-stick μ beside the measured one.
#[test]
fn slip_grip_and_reversal_follow_from_the_final_velocities() {
    use restitution::ensemble::transition;
    let spec = RunSpec::new(ModelParams::default(), vec![1.0], 4, 7, None, None).unwrap();
    // v_t(0) = 0.1; final v_t + ω: 0.08 (slid), 0.01 (gripped), −0.05 (reversed), 0.1 (free).
    let finals = [(0.09, -0.01), (0.03, -0.02), (0.02, -0.07), (0.1, 0.0)];
    let recs: Vec<ImpactRecord> = finals
        .iter()
        .enumerate()
        .map(|(k, &(vt, omega))| {
            let mut r = record(&spec, 0, k, Some(1.0));
            let o = r.observables.as_mut().unwrap();
            (o.vt_initial, o.vt_final, o.omega) = (0.1, vt, omega);
            r.observables = r.observables.map(Observables::with_derived);
            r
        })
        .collect();
    let o = recs[2].observables.as_ref().unwrap();
    assert!(close(o.slip.unwrap(), -0.05) && close(o.slip_ratio.unwrap(), -0.5));
    // Stored and read back without the derived fields: the same values come back.
    let mut bare = o.clone();
    (bare.slip, bare.slip_ratio) = (None, None);
    assert_eq!(&bare.with_derived(), o);
    let s = summarize_records(&spec, &recs);
    assert_eq!((s.rows[0].gripped, s.rows[0].reversed), (2, 1));
    assert_eq!(s.rows[0].grip_shares(), Some((0.5, 0.25)));
    let json = summary_json(&s.rows);
    assert_eq!(json[0]["grip_share"], 0.5);
    let t = transition::rows(&spec, &recs);
    assert_eq!(t[0].grip_share, 0.5);
    // e = 1 at Ψ1 = 1: a contact ending at rest takes μ = 1/(3 · 2).
    assert!(close(t[0].mu_full_stick, 1.0 / 6.0));
    // At normal incidence there is no ratio, so no grip share.
    let normal = RunSpec::new(ModelParams::default(), vec![0.0], 1, 7, None, None).unwrap();
    let r = record(&normal, 0, 0, Some(0.9));
    let s = summarize_records(&normal, &[r]);
    assert_eq!(s.rows[0].grip_shares(), None);
}
