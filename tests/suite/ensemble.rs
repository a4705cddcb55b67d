//! Sweeps are resumable, shardable and deterministic: the final table `results.csv` is the same,
//! byte for byte, after a kill and a rerun, for any thread count, and for shards merged.
//!
//! All runs use a tiny system (40 + 200 points on a 4R × 1R wall, wall-sound reading, about 0.3 s
//! an impact) at Ψ1 ∈ {0, 1, 2} with 3 disks: the table mixes successful impacts and typed
//! failures (slid-off at Ψ1 = 2), so both kinds of record go through every path.

use crate::common;
use restitution::ensemble::merge::merge;
use restitution::ensemble::records::read_records;
use restitution::ensemble::run::{sweep, SweepOptions};
use restitution::ensemble::spec::{RunSpec, Shard};
use restitution::ensemble::{EnsembleError, RECORDS_FILE, RESULTS_FILE, SPEC_JSON, SPEC_TOML};

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// Seed base of every test sweep (recorded in run.json and in each record).
const SEED_BASE: u64 = 11;

fn spec(shard: Option<Shard>) -> RunSpec {
    RunSpec::new(
        common::tiny(),
        vec![0.0, 1.0, 2.0],
        3,
        SEED_BASE,
        None,
        shard,
    )
    .unwrap()
}

fn quiet(threads: usize) -> SweepOptions {
    SweepOptions {
        threads: Some(threads),
        quiet: true,
        ..Default::default()
    }
}

fn tempdir() -> PathBuf {
    tempfile::tempdir().unwrap().keep()
}

/// The uninterrupted two-thread reference run, shared by the tests.
fn reference() -> &'static Path {
    static REF: OnceLock<PathBuf> = OnceLock::new();
    REF.get_or_init(|| {
        let dir = tempdir().join("reference");
        let report = sweep(&spec(None), &dir, &quiet(2)).unwrap();
        assert_eq!((report.share, report.ran), (9, 9));
        dir
    })
}

fn results(dir: &Path) -> Vec<u8> {
    std::fs::read(dir.join(RESULTS_FILE)).unwrap()
}

#[test]
fn reference_run_records_every_pair_with_its_status() {
    let dir = reference();
    for f in [SPEC_JSON, SPEC_TOML, RECORDS_FILE, RESULTS_FILE] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let recs = read_records(dir, &spec(None)).unwrap();
    assert_eq!(recs.records.len(), 9);
    assert!(recs.records.iter().any(|r| r.is_ok()));
    assert!(
        recs.records.iter().any(|r| r.status == "slid-off"),
        "the test grid is meant to include a typed failure"
    );
    for r in &recs.records {
        assert_eq!(r.seed, SEED_BASE + r.disk as u64, "common random numbers");
        assert_eq!(r.is_ok(), r.observables.is_some());
        assert_eq!(r.is_ok(), r.failure.is_none());
    }
    let table = String::from_utf8(results(dir)).unwrap();
    assert_eq!(table.lines().count(), 10, "header and one row per pair");
    assert!(
        !table.contains("wall_seconds"),
        "timings stay out of the table"
    );
}

#[test]
fn resume_after_a_kill_gives_the_identical_table() {
    let reference = reference();
    let dir = tempdir().join("killed");
    std::fs::create_dir_all(&dir).unwrap();
    for f in [SPEC_JSON, SPEC_TOML] {
        std::fs::copy(reference.join(f), dir.join(f)).unwrap();
    }
    // A kill after four records, in the middle of writing the fifth.
    let full = std::fs::read_to_string(reference.join(RECORDS_FILE)).unwrap();
    let lines: Vec<&str> = full.lines().collect();
    let mut torn: String = lines[..4].iter().map(|l| format!("{l}\n")).collect();
    torn.push_str(&lines[4][..lines[4].len() / 2]);
    std::fs::write(dir.join(RECORDS_FILE), torn).unwrap();

    let report = sweep(&spec(None), &dir, &quiet(2)).unwrap();
    assert_eq!((report.already_done, report.ran), (4, 5));
    assert!(report.torn_line_dropped);
    assert_eq!(
        results(&dir),
        results(reference),
        "results.csv differs after resume"
    );
    let recs = read_records(&dir, &spec(None)).unwrap();
    assert_eq!(
        (recs.records.len(), recs.duplicates),
        (9, 0),
        "nothing lost, nothing twice"
    );
    assert!(
        !recs.torn_last_line,
        "the torn line was cut off before appending"
    );

    // A second rerun runs nothing and rewrites the same table.
    let again = sweep(&spec(None), &dir, &quiet(1)).unwrap();
    assert_eq!(again.ran, 0);
    assert_eq!(results(&dir), results(reference));
}

#[test]
fn one_thread_and_two_threads_give_the_identical_table() {
    let dir = tempdir().join("one-thread");
    sweep(&spec(None), &dir, &quiet(1)).unwrap();
    assert_eq!(results(&dir), results(reference()));
}

#[test]
fn merged_shards_equal_the_unsharded_run() {
    let root = tempdir();
    let shards: Vec<PathBuf> = (0..2)
        .map(|i| {
            let dir = root.join(format!("shard-{i}"));
            let shard = Shard { index: i, count: 2 };
            let report = sweep(&spec(Some(shard)), &dir, &quiet(1)).unwrap();
            assert_eq!(report.share, if i == 0 { 5 } else { 4 }, "p mod 2 = {i}");
            dir
        })
        .collect();
    let out = root.join("merged");
    let report = merge(&shards, &out).unwrap();
    assert_eq!((report.present, report.total, report.duplicates), (9, 9, 0));
    assert_eq!(results(&out), results(reference()));
    assert_eq!(
        RunSpec::load(&out).unwrap(),
        spec(None),
        "a merge is a whole run"
    );

    // Merging overlapping inputs again deduplicates and changes nothing.
    let again = root.join("merged-again");
    let inputs = vec![
        shards[0].clone(),
        reference().to_path_buf(),
        shards[1].clone(),
    ];
    let report = merge(&inputs, &again).unwrap();
    assert_eq!((report.present, report.duplicates), (9, 9));
    assert_eq!(results(&again), results(reference()));
}

/// A run directory grows: the 3-disk sweep run at 2 disks first, then asked for 3, runs only the
/// third disk's pairs and ends with the reference's table byte for byte (disk k keeps seed
/// base + k at every angle). Asking a grown run for fewer disks is refused.
#[test]
fn a_run_grows_to_more_disks_without_running_an_impact_twice() {
    let dir = tempdir().join("grown");
    let mut small = spec(None);
    small.disks = 2;
    let first = sweep(&small, &dir, &quiet(2)).unwrap();
    assert_eq!((first.share, first.ran), (6, 6));
    let before = read_records(&dir, &small).unwrap().records;
    let grown = sweep(&spec(None), &dir, &quiet(2)).unwrap();
    assert_eq!((grown.share, grown.already_done, grown.ran), (9, 6, 3));
    assert_eq!(results(&dir), results(reference()));
    // The first two disks' records are the very ones recorded before the growth.
    let after = read_records(&dir, &spec(None)).unwrap().records;
    for old in &before {
        let kept = after
            .iter()
            .find(|r| r.psi_index == old.psi_index && r.disk == old.disk)
            .unwrap();
        assert_eq!(kept.observables, old.observables);
        assert_eq!(
            kept.wall_seconds.to_bits(),
            old.wall_seconds.to_bits(),
            "not rerun"
        );
    }
    assert!(matches!(
        sweep(&small, &dir, &quiet(1)),
        Err(EnsembleError::Mismatch { .. })
    ));
}

/// The identity is the results version, not the program's: a run directory written by an
/// older release with the same results (here: no `program_version`, as before 0.3.2, and another
/// crate version) resumes and grows, while one of another results version is refused.
#[test]
fn a_run_of_an_older_release_with_the_same_results_resumes_and_grows() {
    let dir = tempdir().join("older-release");
    let mut small = spec(None);
    small.disks = 2;
    sweep(&small, &dir, &quiet(2)).unwrap();
    let mut older = RunSpec::load(&dir).unwrap();
    assert_eq!(older.version, restitution::model::RESULTS_VERSION);
    older.program_version = String::new();
    let json = serde_json::to_string_pretty(&older).unwrap();
    assert!(!json.contains("program_version"), "{json}");
    std::fs::write(dir.join(SPEC_JSON), json).unwrap();
    let grown = sweep(&spec(None), &dir, &quiet(2)).unwrap();
    assert_eq!((grown.already_done, grown.ran), (6, 3));
    assert_eq!(results(&dir), results(reference()));

    let mut other = RunSpec::load(&dir).unwrap();
    other.version = "0.0.1".into();
    std::fs::write(
        dir.join(SPEC_JSON),
        serde_json::to_string_pretty(&other).unwrap(),
    )
    .unwrap();
    match sweep(&spec(None), &dir, &quiet(1)) {
        Err(EnsembleError::Mismatch { differences, .. }) => {
            assert!(differences.contains("version"), "{differences}");
            assert!(!differences.contains("program_version"), "{differences}");
        }
        r => panic!("expected a mismatch, got {:?}", r.map(|r| r.ran)),
    }
}

#[test]
fn resuming_with_other_parameters_is_refused() {
    let mut other = spec(None);
    other.params.speed = 0.05;
    other.seed_base = SEED_BASE + 1;
    let before = std::fs::read(reference().join(RECORDS_FILE)).unwrap();
    let err = sweep(&other, reference(), &quiet(1)).unwrap_err();
    match &err {
        EnsembleError::Mismatch { differences, .. } => {
            // Which value is stored and which is given (issue 33).
            assert!(
                differences.contains("params.speed: 0.1 in ")
                    && differences.contains("run.json, 0.05 on the command line"),
                "{differences}"
            );
            assert!(differences.contains("seed_base"), "{differences}");
        }
        e => panic!("expected a mismatch, got {e}"),
    }
    assert!(err.is_input());
    let after = std::fs::read(reference().join(RECORDS_FILE)).unwrap();
    assert_eq!(before, after, "a refused resume writes nothing");

    let sharded = spec(Some(Shard { index: 0, count: 3 }));
    assert!(matches!(
        sweep(&sharded, reference(), &quiet(1)),
        Err(EnsembleError::Mismatch { .. })
    ));
}

#[test]
fn merging_runs_of_different_sweeps_is_refused() {
    let root = tempdir();
    let other_dir = root.join("other");
    let mut other = RunSpec::new(common::tiny(), vec![0.0], 1, SEED_BASE, None, None).unwrap();
    other.params.roughness = 0.0;
    // Only the spec matters for the refusal: write it without running anything.
    std::fs::create_dir_all(&other_dir).unwrap();
    std::fs::write(
        other_dir.join(SPEC_JSON),
        serde_json::to_string(&other).unwrap(),
    )
    .unwrap();
    let err = merge(&[reference().to_path_buf(), other_dir], &root.join("m")).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, EnsembleError::MergeMismatch { .. }), "{msg}");
    assert!(
        msg.contains("params.roughness") && msg.contains("angles"),
        "{msg}"
    );
    assert!(!root.join("m").exists(), "a refused merge writes nothing");
}

#[test]
fn a_malformed_line_before_the_last_is_an_error_not_dropped() {
    let dir = tempdir().join("corrupt");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(reference().join(SPEC_JSON), dir.join(SPEC_JSON)).unwrap();
    let full = std::fs::read_to_string(reference().join(RECORDS_FILE)).unwrap();
    let lines: Vec<&str> = full.lines().collect();
    let text = format!("{}\n{{\"pair\": 1, garbage\n{}\n", lines[0], lines[1]);
    std::fs::write(dir.join(RECORDS_FILE), text).unwrap();
    match read_records(&dir, &spec(None)) {
        Err(EnsembleError::Corrupt { line, .. }) => assert_eq!(line, 2),
        other => panic!("expected a corrupt-line error, got {other:?}"),
    }
}

/// Runs the binary; returns (exit status, stderr).
fn cli(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_restitution"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_sweep_input_exits_2_with_one_sentence_and_no_output() {
    let root = tempdir();
    let file = root.join("a-file");
    std::fs::write(&file, "").unwrap();
    let unwritable = file.join("run");
    let out = root.join("run");
    let out_s = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--psi", "5:0:1", "--disks", "2"],
            "stop must not be below",
        ),
        (vec!["--psi", "0:1:0", "--disks", "2"], "step must be > 0"),
        (vec!["--psi", "0,2,1", "--disks", "2"], "must increase"),
        (
            vec!["--psi", "0:200:50", "--disks", "2"],
            "outside [0, 100]",
        ),
        (vec!["--psi", "0:1:1", "--disks", "0"], "--disks must be"),
        (vec!["--psi", "0:1:1"], "--disks"),
        (vec!["--disks", "2"], "--psi"),
        (
            vec!["--psi", "0:1:1", "--disks", "2", "--shard", "2/2"],
            "bad shard",
        ),
        (
            vec!["--psi", "0:1:1", "--disks", "2", "--shard", "x"],
            "bad shard",
        ),
        (vec!["--preset", "nope"], "unknown preset"),
        (
            vec!["--psi", "0", "--disks", "1", "--reading", "odd"],
            "units reading",
        ),
        (
            vec!["--psi", "0", "--disks", "1", "--threads", "0"],
            "--threads",
        ),
    ];
    for (args, expect) in cases {
        let mut all = vec!["sweep", "--out", out_s, "--quiet"];
        all.extend(&args);
        let (code, err) = cli(&all);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert_eq!(
            err.trim().lines().count(),
            1,
            "{args:?}: one sentence: {err}"
        );
        assert!(!out.exists(), "{args:?} left output behind");
    }
    let (code, err) = cli(&[
        "sweep",
        "--out",
        unwritable.to_str().unwrap(),
        "--psi",
        "0",
        "--disks",
        "1",
        "--quiet",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot use"), "{err}");
    assert!(!unwritable.exists());
}

#[test]
fn a_real_kill_of_the_binary_resumes_to_the_identical_table() {
    let root = tempdir();
    let config = root.join("tiny.toml");
    std::fs::write(&config, toml::to_string(&common::tiny()).unwrap()).unwrap();
    let out = root.join("run");
    let args = [
        "sweep",
        "--psi",
        "0:2:1",
        "--disks",
        "3",
        "--seed",
        "11",
        "--threads",
        "1",
        "--quiet",
        "--config",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    assert_eq!(SEED_BASE, 11);
    let mut child = Command::new(env!("CARGO_BIN_EXE_restitution"))
        .args(args)
        .spawn()
        .unwrap();
    let records = out.join(RECORDS_FILE);
    let started = std::time::Instant::now();
    loop {
        let lines = std::fs::read_to_string(&records).map_or(0, |t| t.lines().count());
        if lines >= 2 || started.elapsed().as_secs() > 120 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL: no chance to clean up
    child.wait().unwrap();
    let (code, err) = cli(&args);
    assert_eq!(code, 0, "{err}");
    assert_eq!(results(&out), results(reference()));
    let recs = read_records(&out, &spec(None)).unwrap();
    assert_eq!((recs.records.len(), recs.duplicates), (9, 0));
}

#[test]
fn workers_take_disks_in_order_so_a_partial_run_holds_the_first_disks() {
    let disks = 12;
    let spec = RunSpec::new(common::tiny(), vec![0.0], disks, SEED_BASE, None, None).unwrap();
    let dir = tempdir().join("order");
    let threads = 2;
    sweep(&spec, &dir, &quiet(threads)).unwrap();
    let text = std::fs::read_to_string(dir.join(RECORDS_FILE)).unwrap();
    let order: Vec<usize> = text
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["disk"]
                .as_u64()
                .unwrap() as usize
        })
        .collect();
    assert_eq!(order.len(), disks);
    // The k-th record written is one of the first k + threads disks: a kill after k records
    // leaves disks 0, 1, … done, not two separate blocks.
    for (k, &disk) in order.iter().enumerate() {
        assert!(disk < k + threads, "record {k} is disk {disk}: {order:?}");
    }
}

/// `--lanes auto` (lanes 0) on a sweep big enough to measure: it calibrates 1, 2, 4 and 8
/// lanes, runs the fastest, and records the choice in run.json (and run.toml) outside the
/// identity: the table is the one-at-a-time table byte for byte, a run.json that says other
/// lanes resumes, and the run.toml with its `[lanes]` table is still a valid --config.
#[test]
fn auto_lanes_are_measured_recorded_and_outside_the_identity() {
    use restitution::ensemble::lanes::{ChosenBy, CALIBRATE_MIN_PAIRS};
    let angles: Vec<f64> = (0..8).map(|k| 0.25 * k as f64).collect();
    let spec = RunSpec::new(common::tiny(), angles, 2, SEED_BASE, None, None).unwrap();
    assert!(spec.pairs() >= CALIBRATE_MIN_PAIRS);
    let root = tempdir();
    let (auto_dir, one_dir) = (root.join("auto"), root.join("one"));
    let report = sweep(&spec, &auto_dir, &quiet(2)).unwrap();
    let one = SweepOptions {
        lanes: 1,
        ..quiet(2)
    };
    sweep(&spec, &one_dir, &one).unwrap();
    assert_eq!(results(&auto_dir), results(&one_dir));

    let stored = RunSpec::load(&auto_dir).unwrap();
    let lanes = stored.lanes.clone().expect("run.json records the lanes");
    assert_eq!(lanes.chosen_by, ChosenBy::Measured);
    let tried: Vec<usize> = lanes.timings.iter().map(|t| t.lanes).collect();
    assert_eq!(tried, [1, 2, 4, 8]);
    assert!(lanes
        .timings
        .iter()
        .all(|t| t.us_per_network_step > 0.0 && t.us_per_network_step.is_finite()));
    let fastest = lanes
        .timings
        .iter()
        .min_by(|a, b| a.us_per_network_step.total_cmp(&b.us_per_network_step))
        .unwrap();
    assert_eq!((lanes.lanes, report.lanes), (fastest.lanes, fastest.lanes));
    assert_eq!(lanes.threads, Some(2));
    assert!(
        stored.same_identity(&spec),
        "the lanes are not the identity"
    );
    let given = RunSpec::load(&one_dir).unwrap().lanes.unwrap();
    assert_eq!((given.lanes, given.chosen_by), (1, ChosenBy::Given));

    // A run directory that says 8 lanes resumes at 2 (here: complete, so it runs nothing and
    // keeps its record).
    let mut eight = stored.clone();
    eight.lanes = Some(restitution::ensemble::lanes::LaneChoice {
        lanes: 8,
        chosen_by: ChosenBy::Given,
        ..lanes.clone()
    });
    std::fs::write(
        auto_dir.join(SPEC_JSON),
        serde_json::to_string_pretty(&eight).unwrap(),
    )
    .unwrap();
    let two = SweepOptions {
        lanes: 2,
        ..quiet(1)
    };
    assert_eq!(sweep(&spec, &auto_dir, &two).unwrap().ran, 0);
    assert_eq!(RunSpec::load(&auto_dir).unwrap().lanes.unwrap().lanes, 8);

    let params = restitution::ensemble::spec::read_config(&one_dir.join(SPEC_TOML)).unwrap();
    assert_eq!(params, spec.params);
}

/// A sweep too small to be worth a calibration takes the default lanes, capped by the angles a
/// disk has, and says so.
#[test]
fn auto_lanes_of_a_tiny_sweep_are_the_default_not_measured() {
    use restitution::ensemble::lanes::ChosenBy;
    let dir = tempdir().join("tiny-auto");
    let small = RunSpec::new(common::tiny(), vec![0.0, 1.0], 2, SEED_BASE, None, None).unwrap();
    let report = sweep(&small, &dir, &quiet(2)).unwrap();
    let lanes = RunSpec::load(&dir).unwrap().lanes.unwrap();
    assert_eq!((lanes.lanes, lanes.chosen_by), (2, ChosenBy::Default));
    assert!(lanes.timings.is_empty());
    assert_eq!(report.lanes, 2);
}
