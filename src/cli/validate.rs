//! `restitution validate`: runs the validation suite, has the claims judge rule on C1, C2 and
//! C14, writes the report and prints a summary.

use super::Failure;
use restitution::claims::evidence::ClaimInputs;
use restitution::claims::judge::judge;
use restitution::claims::ledger::LedgerError;
use restitution::claims::suite::VALIDATION_CLAIMS;
use restitution::report::tables::validation_verdicts_md;
use restitution::validation::markdown::write_report;
use restitution::validation::validate::{
    case_label, headline, json_summary, rerun_referee, run_validation, Plan, ValidateError,
};
use std::path::PathBuf;

/// Why the `validate` command failed.
#[derive(Debug, thiserror::Error)]
pub enum ValidateCommandError {
    #[error(transparent)]
    Validate(#[from] ValidateError),
    #[error(transparent)]
    Ledger(#[from] LedgerError),
    #[error("--referee-only needs the full report {path}: {reason}")]
    NoFullReport { path: String, reason: String },
}

/// Options of the `validate` command.
#[derive(Clone, Debug)]
pub struct ValidateOptions {
    pub full: bool,
    pub json: bool,
    pub out_dir: PathBuf,
    /// Re-run only the referee's checks of the full report in `out_dir`.
    pub referee_only: bool,
    /// Progress lines on stderr.
    pub progress: bool,
}

/// The `validate` command: runs the plan, writes the report under `opts.out_dir`, prints the
/// JSON summary (`--json`) or a short text summary.
/// The binary's progress lines of a validation run: to standard error, or none.
pub fn progress(show: bool) -> restitution::validation::Progress {
    fn to_stderr(line: &str) {
        eprintln!("validate: {line}");
    }
    if show {
        to_stderr
    } else {
        restitution::validation::quiet
    }
}

pub fn run(opts: &ValidateOptions) -> Result<(), ValidateCommandError> {
    let plan = if opts.full {
        Plan::full()
    } else {
        Plan::default_run()
    };
    let report = if opts.referee_only {
        let path = opts.out_dir.join("validation.json");
        let bad = |reason: String| ValidateCommandError::NoFullReport {
            path: path.display().to_string(),
            reason,
        };
        let mut report = restitution::report::reproduce::read_validation(&path)
            .map_err(|e| bad(e.to_string()))?;
        if report.mode != "full" {
            return Err(bad(format!("it is a {} run", report.mode)));
        }
        rerun_referee(&mut report, progress(opts.progress))?;
        report
    } else {
        run_validation(&plan, progress(opts.progress))?
    };
    // The judge rules on the validation alone here: C14 waits for the main sweep
    // (`restitution reproduce` judges it with the sweep and rewrites the report).
    let inputs = ClaimInputs {
        validation: Some(Box::new(report)),
        ..ClaimInputs::default()
    };
    let judged = judge(&inputs)?;
    let report = inputs.validation.expect("set above");
    let verdicts: Vec<_> = judged
        .iter()
        .filter(|r| VALIDATION_CLAIMS.contains(&r.id.as_str()))
        .collect();
    write_report(&report, &opts.out_dir, &validation_verdicts_md(&judged))?;
    if opts.json {
        let mut summary = json_summary(&report);
        summary["verdicts"] = verdicts
            .iter()
            .map(|r| {
                (
                    r.id.clone(),
                    serde_json::json!({"verdict": r.verdict.to_string(), "reason": r.reason}),
                )
            })
            .collect::<serde_json::Map<_, _>>()
            .into();
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).expect("serialisable")
        );
    } else {
        let head = headline(&report.moduli.cases);
        println!(
            "validation ({}) in {:.0} s; report in {}",
            report.mode,
            report.seconds,
            opts.out_dir.display()
        );
        println!(
            "  E = {:.4} ± {:.4} k_a, ν = {:.4} ± {:.4} ({})",
            head.youngs.mean,
            head.youngs.sd,
            head.poisson.mean,
            head.poisson.sd,
            case_label(head)
        );
        println!("  recommended reading: {}", report.audit.choice.reading);
        for r in &verdicts {
            println!("  {}: {}", r.id, r.verdict);
        }
    }
    Ok(())
}

/// `restitution validate`: options as typed on the command line.
#[derive(clap::Args)]
pub struct ValidateArgs {
    /// The report's run: more lattices, 10⁶ steps, paper-size impacts (tens of minutes).
    #[arg(long)]
    pub full: bool,
    /// Print one JSON object (moduli, order slopes, verdicts) instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// With --full: re-run only the referee's checks and keep the rest of OUT/validation.json.
    #[arg(long, requires = "full")]
    pub referee_only: bool,
    /// Folder of the report.
    #[arg(long, default_value = "paper")]
    pub out: PathBuf,
}

/// `restitution elastic-protocols`: options as typed on the command line.
#[derive(clap::Args)]
pub struct ElasticProtocolsArgs {
    /// The CSV file to write.
    #[arg(long, default_value = "paper/elastic-protocols.csv")]
    pub out: PathBuf,
    /// The full validation whose k_a converts E into m c²/R² (default reading).
    #[arg(long, default_value = "paper/validation.json")]
    pub validation: PathBuf,
}

/// The `elastic-protocols` command: ν and E under each protocol and aspect, as a CSV file.
/// The `validate` command as the binary reports it: progress lines on standard error.
pub fn run_validate(args: ValidateArgs) -> Result<(), Failure> {
    let ValidateArgs {
        full,
        json,
        referee_only,
        out,
    } = args;
    run(&ValidateOptions {
        full,
        json,
        referee_only,
        out_dir: out,
        progress: true,
    })
    .map_err(|e| Failure::Run(e.to_string()))
}

pub fn run_elastic_protocols(args: ElasticProtocolsArgs) -> Result<(), Failure> {
    let ElasticProtocolsArgs { out, validation } = args;
    let v = restitution::report::reproduce::read_validation(&validation)
        .map_err(|e| Failure::Input(e.to_string()))?;
    let params = restitution::model::params::ModelParams::default();
    let rows = restitution::validation::protocols::protocol_table(&params, &v, params.reading)
        .map_err(|e| Failure::Run(e.to_string()))?;
    restitution::files::write_atomic(&out, &restitution::validation::protocols::csv(&rows))
        .map_err(|e| Failure::Run(e.to_string()))?;
    for r in &rows {
        println!(
            "{:<14} aspect {:<5} ν = {:.4} ± {:.4}   E = {:.0} ± {:.0} m c²/R² (n = {})",
            r.protocol.to_string(),
            r.aspect,
            r.nu_mean,
            r.nu_sd,
            r.e_mean,
            r.e_sd,
            r.n
        );
    }
    eprintln!("wrote {}", out.display());
    Ok(())
}
