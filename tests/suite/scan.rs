//! The sensitivity scan end to end on a tiny grid (2 × 2 cells, 3 angles, 2 disks, 40/200
//! points), `--set`, one writer per run directory, and messages that name the failed write.

use restitution::ensemble::lock::RunLock;
use restitution::ensemble::scan::{self, ScanGrid, ScanOptions};
use restitution::ensemble::RESULTS_FILE;
use restitution::report::sensitivity;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The tiny lattice of tests/suite/ensemble.rs, as a `[params]` table.
const TINY_PARAMS: &str =
    "disk_points = 40\nwall_points = 200\nwall_width = 4.0\nwall_height = 1.0\n";

fn tempdir() -> PathBuf {
    tempfile::tempdir().unwrap().keep()
}

fn cli(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_restitution"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn tiny_grid(root: &Path) -> PathBuf {
    let path = root.join("tiny.toml");
    std::fs::write(
        &path,
        format!(
            "[cell]\npsi = \"0,0.5,1\"\ndisks = 2\nseed = 11\n\n[params]\n{TINY_PARAMS}\n\
             [[grid]]\nreading = [\"wall-sound\", \"scale:300\"]\nroughness = [0.01, 0.03]\n\n\
             [[grid]]\nreading = [\"wall-sound\"]\nroughness = [0.03]\ncontact_form = [\"gradient\"]\n"
        ),
    )
    .unwrap();
    path
}

#[test]
fn a_tiny_scan_runs_resumes_and_is_judged_cell_by_cell() {
    let root = tempdir();
    let grid = ScanGrid::load(&tiny_grid(&root)).unwrap();
    let cells = scan::cells(&grid, &[], None).unwrap();
    let names: Vec<&str> = cells.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "wall-sound-r0.01-segment-sum",
            "wall-sound-r0.03-segment-sum",
            "s300-r0.01-segment-sum",
            "s300-r0.03-segment-sum",
            "wall-sound-r0.03-gradient",
        ]
    );
    for c in &cells {
        let t = c.time_step;
        assert!(
            t.automatic && t.omega_dt <= t.max_omega_dt,
            "{}: {t:?}",
            c.name
        );
        assert!(t.omega_max.estimate <= t.omega_max.bound * (1.0 + 1e-12));
        assert_eq!(c.spec.params.time_step, t.time_step);
        assert!(c.spec.overrides.iter().any(|o| o.starts_with("time_step=")));
    }
    // Four cells are enough for the report's matrix; the fifth (gradient law) is only listed.
    let cells = &cells[..4];
    let out = root.join("scan");
    let options = ScanOptions {
        threads: Some(2),
        quiet: true,
    };
    let mut seen = Vec::new();
    let report = scan::run_scan(cells, &out, &options, |r| seen.push(r.clone())).unwrap();
    assert_eq!(report.cells.len(), 4);
    assert!(seen.iter().all(|r| r.pairs == 6 && r.wall_seconds > 0.0));
    let cell_json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join(&cells[0].name).join(scan::CELL_FILE)).unwrap(),
    )
    .unwrap();
    assert!(cell_json["wall_seconds"].as_f64().unwrap() > 0.0);
    let run_toml = std::fs::read_to_string(out.join(&cells[2].name).join("run.toml")).unwrap();
    assert!(run_toml.contains("\"reading=scale:300\""), "{run_toml}");

    // A second run resumes: nothing is run again; one thread gives the same bytes.
    let again = scan::run_scan(cells, &out, &options, |_| {}).unwrap();
    assert!(again
        .cells
        .iter()
        .all(|(_, r)| r.ran == 0 && r.already_done == 6));
    let one = root.join("one-thread");
    let single = ScanOptions {
        threads: Some(1),
        quiet: true,
    };
    scan::run_scan(&cells[..1], &one, &single, |_| {}).unwrap();
    let table = |d: &Path| std::fs::read(d.join(&cells[0].name).join(RESULTS_FILE)).unwrap();
    assert_eq!(table(&out), table(&one));

    // The report: every cell, every angle, a verdict for every claim a sweep decides.
    let paper = root.join("paper");
    // The quick validation's moduli convert each cell's k_a into E.
    let validation =
        restitution::report::reproduce::read_validation(Path::new("paper/quick/validation.json"))
            .unwrap();
    let written = sensitivity::write_report(&out, &paper, Some(&validation)).unwrap();
    for f in &written.files {
        assert!(f.is_file(), "{} missing", f.display());
    }
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(paper.join(sensitivity::REPORT_JSON)).unwrap(),
    )
    .unwrap();
    let cells_json = json["cells"].as_array().unwrap();
    assert_eq!(cells_json.len(), 4);
    for c in cells_json {
        for k in ["reading", "roughness", "contact_form", "time_step"] {
            assert!(!c["params"][k].is_null(), "params.{k}");
        }
        assert_eq!(c["disks"], 2);
        let per_angle = c["per_angle"].as_array().unwrap();
        assert_eq!(per_angle.len(), 3);
        for key in [
            "psi1",
            "e_mean",
            "e_se",
            "mu_mean",
            "mu_se",
            "tau_c_mean",
            "tau_c_se",
            "n_ok",
            "n_failed",
        ] {
            assert!(per_angle[0].get(key).is_some(), "per_angle.{key}");
        }
        for id in ["C3", "C4", "C5", "C6", "C7", "C13", "C15", "C16"] {
            let v = c["verdicts"][id].as_str().unwrap_or_default();
            assert!(
                ["reproduced", "not reproduced", "inconclusive"].contains(&v),
                "{id}: {v}"
            );
        }
    }
    let md = std::fs::read_to_string(paper.join(sensitivity::REPORT_MD)).unwrap();
    for needle in [
        "## The answer",
        "## Verdicts, claims × cells",
        "## Distance from the paper",
        "s300-r0.03-segment-sum",
        "Nearest cell",
        sensitivity::FIG_E,
        sensitivity::FIG_HEAT,
    ] {
        assert!(md.contains(needle), "SENSITIVITY.md lacks {needle}");
    }
    assert!(!json["answer"].as_str().unwrap().is_empty());
    // Every cell ran its whole design, so one of them is the best-matching cell.
    assert!(cells_json.iter().all(|c| c["complete"] == true));
    let best = json["best"].as_str().unwrap();
    // One line for each of E, τc(0), e(0) and μ's peak, naming a cell of the scan.
    let tensions = json["tensions"].as_array().unwrap();
    assert_eq!(tensions.len(), 4, "{tensions:?}");
    assert!(tensions[0].as_str().unwrap().starts_with("E = 9540"));
    assert!(cells_json.iter().any(|c| c["name"] == best), "{best}");
}

#[test]
fn the_dry_run_lists_cells_with_their_time_step_and_cost() {
    let root = tempdir();
    let grid = tiny_grid(&root);
    let out = root.join("never");
    let (code, stdout, stderr) = cli(&[
        "scan",
        "--grid",
        grid.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--dry-run",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("5 cells"), "{stdout}");
    assert!(stdout.contains("wall-sound-r0.03-gradient"), "{stdout}");
    assert!(stdout.contains("core-hours"), "{stdout}");
    assert!(!out.exists(), "a dry run wrote {}", out.display());
    // An axis may not also be --set.
    let (code, _, stderr) = cli(&[
        "scan",
        "--grid",
        grid.to_str().unwrap(),
        "--set",
        "roughness=0.02",
        "--dry-run",
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("an axis of the grid"), "{stderr}");
}

fn tiny_sweep(out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "sweep",
        "--psi",
        "0,1",
        "--disks",
        "2",
        "--seed",
        "11",
        "--threads",
        "1",
        "--quiet",
        "--out",
    ];
    args.push(out.to_str().unwrap());
    for kv in TINY_PARAMS.lines() {
        args.push("--set");
        args.push(Box::leak(kv.replace(" = ", "=").into_boxed_str()));
    }
    args.extend_from_slice(extra);
    cli(&args)
}

#[test]
fn set_is_checked_as_a_config_file_is_and_recorded_in_the_run() {
    let root = tempdir();
    // The same message as from a config file.
    let cfg = root.join("bad.toml");
    std::fs::write(&cfg, "roughness = \"abc\"\n").unwrap();
    let (code, _, from_file) = cli(&["impact", "--psi", "0", "--config", cfg.to_str().unwrap()]);
    assert_eq!(code, 2);
    let (code, _, from_set) = cli(&["impact", "--psi", "0", "--set", "roughness=\"abc\""]);
    assert_eq!(code, 2);
    let inner = |s: &str| s.rsplit(": ").next().unwrap().trim().to_string();
    assert_eq!(
        inner(&from_file),
        inner(&from_set),
        "{from_file} / {from_set}"
    );
    for (set, needle) in [
        ("no_such_field=1", "unknown field `no_such_field`"),
        ("roughness=0.5", "parameter `roughness` = 0.5 is invalid"),
        ("contact_form=sideways", "unknown variant `sideways`"),
        ("roughness", "expected key=value"),
    ] {
        let (code, stdout, stderr) = cli(&["impact", "--psi", "0", "--set", set]);
        assert_eq!(code, 2, "{set}: {stderr}");
        assert!(stderr.contains(needle), "{set}: {stderr}");
        assert!(stdout.is_empty());
    }
    // A sweep records its overrides; a resume with other overrides is refused.
    let out = root.join("run");
    let (code, _, stderr) = tiny_sweep(&out, &["--set", "contact_form=gradient"]);
    assert_eq!(code, 0, "{stderr}");
    let run_toml = std::fs::read_to_string(out.join("run.toml")).unwrap();
    assert!(run_toml.contains("\"contact_form=gradient\""), "{run_toml}");
    assert!(
        run_toml.contains("contact_form = \"gradient\""),
        "{run_toml}"
    );
    let (code, _, stderr) = tiny_sweep(&out, &["--set", "contact_form=segment-sum"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("holds a run with other settings"),
        "{stderr}"
    );
    let (code, _, stderr) = tiny_sweep(&out, &["--set", "contact-form=gradient"]);
    assert_eq!(code, 0, "the same overrides resume: {stderr}");
}

#[test]
fn a_second_writer_is_refused_while_the_first_holds_the_directory() {
    let root = tempdir();
    let out = root.join("run");
    std::fs::create_dir_all(&out).unwrap();
    {
        let _held = RunLock::acquire(&out).unwrap();
        let (code, stdout, stderr) = tiny_sweep(&out, &[]);
        assert_eq!(code, 2, "{stderr}");
        assert!(
            stderr.contains("is being written by another sweep"),
            "{stderr}"
        );
        assert!(stdout.is_empty());
        assert!(!out.join("impacts.jsonl").exists());
    }
    // Released (as by the end of a process, killed or not): the sweep runs. A child that another
    // test thread forked while the lock was held shares the locked file until it execs (a few
    // milliseconds, longer on a loaded machine), so a refusal here is retried briefly.
    let mut attempt = 0;
    let (code, stderr) = loop {
        let (code, _, stderr) = tiny_sweep(&out, &[]);
        attempt += 1;
        if code == 0 || attempt == 10 || !stderr.contains("is being written by another sweep") {
            break (code, stderr);
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
    };
    assert_eq!(code, 0, "{stderr}");

    // Two writers started together into a fresh directory: one runs, the other is refused.
    let both = root.join("both");
    let spawn = || {
        let mut args: Vec<String> = [
            "sweep",
            "--psi",
            "0:3:1",
            "--disks",
            "2",
            "--seed",
            "11",
            "--threads",
            "1",
            "--quiet",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        args.push(both.display().to_string());
        for kv in TINY_PARAMS.lines() {
            args.push("--set".into());
            args.push(kv.replace(" = ", "="));
        }
        Command::new(env!("CARGO_BIN_EXE_restitution"))
            .args(&args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let outs = [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()];
    let refused: Vec<&std::process::Output> = outs
        .iter()
        .filter(|o| String::from_utf8_lossy(&o.stderr).contains("is being written by another"))
        .collect();
    assert_eq!(refused.len(), 1, "exactly one writer refused");
    assert!(outs.iter().any(|o| o.status.success()));
    let lines = std::fs::read_to_string(both.join("impacts.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 8, "each pair recorded once");
}

#[test]
fn a_failed_write_says_write_not_read() {
    let root = tempdir();
    let csv = root.join("data.csv");
    std::fs::write(
        &csv,
        "psi1,e,mu\n0,0.9,0.01\n1,0.95,0.1\n2,1.0,0.2\n3,1.1,0.3\n4,1.1,0.3\n",
    )
    .unwrap();
    let (code, _, stderr) = cli(&["fit", "--input", csv.to_str().unwrap(), "--out", "/proc/x"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("cannot write /proc/x"), "{stderr}");
    assert!(!stderr.contains("cannot read"), "{stderr}");
    let mut args = vec!["impact", "--psi", "0", "--picture", "/proc/x/picture.png"];
    let sets: Vec<String> = TINY_PARAMS
        .lines()
        .map(|kv| kv.replace(" = ", "="))
        .collect();
    for kv in &sets {
        args.push("--set");
        args.push(kv);
    }
    let (code, _, stderr) = cli(&args);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("cannot write /proc/x/picture.png"),
        "{stderr}"
    );
    assert!(!stderr.contains("cannot draw"), "{stderr}");
}
