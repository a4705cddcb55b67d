//! `restitution judge DIR`: the verdicts of one's own run directory.

use super::Failure;
use restitution::report::own_run::{self, Against};
use std::path::PathBuf;

/// `restitution judge`: options as typed on the command line.
#[derive(clap::Args)]
pub struct JudgeArgs {
    /// The run directory to judge (it stands as the main run).
    pub dir: PathBuf,
    /// Another input by its role, ROLE=DIR (repeatable): hard-wall, fixed-vn, slow, small,
    /// smooth or speed (a run directory of the same disks), validation (a validation.json).
    #[arg(long, value_name = "ROLE=DIR")]
    pub against: Vec<String>,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    pub json: bool,
}

/// The `judge` command: reads, judges and prints; runs nothing.
pub fn run(args: JudgeArgs) -> Result<(), Failure> {
    let against: Vec<Against> = args
        .against
        .iter()
        .map(|a| {
            a.parse()
                .map_err(|e: own_run::OwnRunError| Failure::Input(e.to_string()))
        })
        .collect::<Result<_, _>>()?;
    if !args.dir.join(restitution::ensemble::SPEC_JSON).is_file() {
        return Err(Failure::Input(format!(
            "{} holds no run.json: name a run directory made by `restitution sweep`",
            args.dir.display()
        )));
    }
    let r = own_run::judge_run(&args.dir, &against).map_err(|e| Failure::Run(e.to_string()))?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&r).expect("serialisable")
        );
    } else {
        print!("{}", own_run::text(&r));
    }
    Ok(())
}
