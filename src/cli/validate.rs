//! `restitution validate`: runs the validation suite, writes the report and prints a summary.

use restitution::validation::validate::{
    case_label, headline, json_summary, run_validation, write_report, Plan, ValidateError,
};
use std::path::PathBuf;

/// Options of the `validate` command.
#[derive(Clone, Debug)]
pub struct ValidateOptions {
    pub full: bool,
    pub json: bool,
    pub out_dir: PathBuf,
    /// Progress lines on stderr.
    pub progress: bool,
}

/// The `validate` command: runs the plan, writes the report under `opts.out_dir`, prints the
/// JSON summary (`--json`) or a short text summary.
pub fn run(opts: &ValidateOptions) -> Result<(), ValidateError> {
    let plan = if opts.full {
        Plan::full()
    } else {
        Plan::default_run()
    };
    let report = run_validation(&plan, opts.progress)?;
    write_report(&report, &opts.out_dir)?;
    if opts.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json_summary(&report)).expect("serialisable")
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
        for (k, v) in &report.verdicts {
            println!("  {k}: {}", v.verdict);
        }
    }
    Ok(())
}
