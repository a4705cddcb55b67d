//! The `quick` preset (200 + 1000 points, Ψ1 ∈ {0, 2, 4, 6}, 3 disks, seed base 1, the default
//! units reading) runs end to end: sweep, summary, Figs. 2 and 4. Its rounded summary is a
//! regression snapshot, not validation: three disks are far too few for the paper's claims.

use restitution::ensemble::presets::preset;
use restitution::ensemble::run::{sweep, SweepOptions};
use restitution::ensemble::spec::RunSpec;
use restitution::ensemble::summary;

/// e and μ are rounded to 3 decimals: far above the last-bit differences a compiler or libm
/// change can make, far below the changes in e(Ψ1) a physics change makes.
const DECIMALS: f64 = 1e3;

fn round(v: f64) -> Option<f64> {
    v.is_finite().then(|| (v * DECIMALS).round() / DECIMALS)
}

#[test]
fn quick_preset_summary_and_figures() {
    let p = preset("quick").unwrap();
    let spec = RunSpec::new(
        p.params(),
        p.angles.clone(),
        p.disks,
        1,
        Some("quick".into()),
        None,
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("quick");
    let options = SweepOptions {
        threads: None,
        quiet: true,
        ..Default::default()
    };
    let report = sweep(&spec, &run, &options).unwrap();
    assert_eq!(report.share, 12);

    let s = summary::load(&run).unwrap();
    let rows: Vec<serde_json::Value> = s
        .rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "psi1": r.psi1,
                "n_ok": r.n_ok,
                "n_failed": r.n_failed,
                "failures": r.failures,
                "e_mean": round(r.stat.e.mean),
                "e_sd": round(r.stat.e.sd),
                "mu_mean": round(r.stat.mu.mean),
                "mu_sd": round(r.stat.mu.sd),
            })
        })
        .collect();
    let snapshot = serde_json::json!({
        "preset": "quick",
        "seed_base": spec.seed_base,
        "reading": spec.params.reading.to_string(),
        "points": [spec.params.disk_points, spec.params.wall_points],
        "rows": rows,
    });
    insta::with_settings!({snapshot_path => "../../snapshots", prepend_module_to_snapshot => false}, {
        insta::assert_json_snapshot!("quick__quick_summary", snapshot);
    });

    // The fits and the verdicts on the quick run (no validation inputs: C1, C2, C14 are
    // inconclusive here). Fitted values to 3 decimals, as e and μ.
    let input = restitution::theory::refit::fit_input(&summary::load(&run).unwrap());
    let fit = restitution::theory::refit::refit(
        &input.points,
        None,
        restitution::theory::NU_PAPER,
        input.speed,
        &restitution::claims::ledger::evidence_plan().resampling(),
    )
    .unwrap();
    assert!(
        fit.mu_fit.termination.contains("converged"),
        "{}",
        fit.mu_fit.termination
    );
    let (_, stats, _) = restitution::claims::evidence::run_evidence(
        &restitution::ensemble::stored::Run::read(&run).unwrap(),
    )
    .unwrap();
    let verdicts = restitution::claims::judge::judge(&restitution::claims::evidence::ClaimInputs {
        main: Some(stats),
        speed: spec.params.speed,
        ..Default::default()
    })
    .expect("the ledger's numbers are valid");
    // C17 is judged on the run directory's tilt columns (tests/suite/mechanism.rs); these inputs have
    // none, so it is inconclusive, and the snapshot holds the table of C1–C16.
    let c17 = verdicts.iter().find(|v| v.id == "C17").unwrap();
    assert_eq!(
        c17.verdict,
        restitution::claims::ledger::Verdict::Inconclusive
    );
    let table: Vec<String> = verdicts
        .iter()
        .filter(|v| v.id != "C17")
        .map(|v| format!("{}: {}", v.id, v.verdict))
        .collect();
    let fitted = serde_json::json!({
        "eta0_rho_r": [round(fit.eta0_rho_r.value), round(fit.eta0_rho_r.stderr)],
        "beta": [round(fit.beta.value), round(fit.beta.stderr)],
        "e_alpha": [round(fit.e_alpha.value), round(fit.e_alpha.stderr)],
        "chi2_reduced": round(fit.chi2_reduced),
        "verdicts": table,
    });
    insta::with_settings!({snapshot_path => "../../snapshots", prepend_module_to_snapshot => false}, {
        insta::assert_json_snapshot!("quick__quick_fit_and_verdicts", fitted);
    });

    let files =
        restitution::plot::figures(&summary::load(&run).unwrap(), None, &run, None).unwrap();
    assert_eq!(files.len(), 4);
    for f in files {
        let len = std::fs::metadata(&f).unwrap().len();
        assert!(len > 1000, "{} is only {len} bytes", f.display());
    }
}
