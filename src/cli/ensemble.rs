//! `restitution sweep`, `merge` and `summarize`: options as typed on the command line.

use super::{ensemble_failure, Failure};
use restitution::ensemble::scan::OMEGA_SEEDS;
use restitution::ensemble::spec::SweepRequest;
use restitution::ensemble::{self, summary};
use std::path::PathBuf;

/// `restitution sweep`: options as typed on the command line.
#[derive(clap::Args, Clone, Debug)]
pub struct SweepArgs {
    /// Angle grid Ψ1 = tan γ: start:stop:step (e.g. 0:10:0.5), a list (0,2,4,6) or one value.
    /// Overrides the preset's grid.
    #[arg(long)]
    pub psi: Option<String>,
    /// Disks (lattice realisations) per angle; overrides the preset's.
    #[arg(long)]
    pub disks: Option<usize>,
    /// Run directory: created if new, resumed if it holds the same sweep. Without --preset,
    /// --psi, --seed, --config, --reading and --set, it continues the sweep that DIR/run.json
    /// describes (and --disks N grows it).
    #[arg(long)]
    pub out: PathBuf,
    /// Named sweep: main, hard-wall, fixed-vn, slow, small, smooth, quick.
    #[arg(long)]
    pub preset: Option<String>,
    /// Run only pairs p with p mod n = i (i/n, e.g. 0/4); join shards with `restitution merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Worker threads (default: all cores). Does not change the results.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Impacts of one disk integrated together, one per SIMD lane: auto (the count this CPU
    /// runs fastest, measured at the start: about a second), or 1 (one at a time), 2, 4 or 8.
    /// Does not change the results.
    #[arg(long, default_value = "auto", value_parser = super::bench::parse_lanes)]
    pub lanes: usize,
    /// Seed base: disk k uses realisation seed BASE + k at every angle (default 1).
    #[arg(long)]
    pub seed: Option<u64>,
    /// The model's parameters: --config (a preset's changes are applied on top of it), then
    /// --reading and each --set, applied last and recorded in run.toml.
    #[command(flatten)]
    pub model: super::ModelArgs,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Print the sweep these options describe and what it would do with --out (start, resume,
    /// grow, or refuse another sweep there), and run nothing.
    #[arg(long)]
    pub dry_run: bool,
}

impl SweepArgs {
    /// The library's request for these options (`--out` and `--quiet` do not enter the spec).
    pub fn request(&self) -> SweepRequest {
        SweepRequest {
            psi: self.psi.clone(),
            disks: self.disks,
            preset: self.preset.clone(),
            shard: self.shard.clone(),
            threads: self.threads,
            seed: self.seed,
            config: self.model.config.clone(),
            reading: self.model.reading.clone(),
            set: self.model.set.clone(),
        }
    }
}

/// `restitution merge`: options as typed on the command line.
#[derive(clap::Args, Clone, Debug)]
pub struct MergeArgs {
    /// Run directories of one sweep (e.g. its shards).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The merged run directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// `restitution summarize`: options as typed on the command line.
#[derive(clap::Args, Clone, Debug)]
pub struct SummarizeArgs {
    /// The run directory.
    pub dir: PathBuf,
    /// Print a JSON array of per-angle objects instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// The `sweep` command: the spec of the options, or the one `--out` holds when they name none;
/// its time step checked ([`super::check_time_step`]); then the sweep, saying on a resume what
/// is done and what will run.
pub fn run_sweep(args: SweepArgs) -> Result<(), Failure> {
    let spec = args
        .request()
        .spec_in(&args.out)
        .map_err(ensemble_failure)?;
    if args.dry_run {
        let plan = ensemble::run::plan_in(&args.out, &spec).map_err(ensemble_failure)?;
        println!(
            "{}: {plan}\n{}",
            args.out.display(),
            serde_json::to_string(&spec).expect("serialisable")
        );
        return Ok(());
    }
    let seeds = spec.seed_base..spec.seed_base + spec.disks.min(OMEGA_SEEDS) as u64;
    super::check_time_step(&spec.params, seeds)?;
    let options = ensemble::run::SweepOptions {
        threads: args.threads,
        quiet: args.quiet,
        lanes: args.lanes,
        on_start: Some(|start| {
            if start.to_run > 0 {
                eprintln!("{}", start.lanes);
            }
            if start.grown_from.is_some() {
                eprintln!("growing {start}");
            } else if start.already_done > 0 || start.torn_line_dropped {
                eprintln!("resuming {start}");
            }
        }),
    };
    let report = ensemble::run::sweep(&spec, &args.out, &options).map_err(ensemble_failure)?;
    println!("{report}");
    Ok(())
}

/// The `merge` command.
pub fn run_merge(args: MergeArgs) -> Result<(), Failure> {
    let report = ensemble::merge::merge(&args.inputs, &args.out).map_err(ensemble_failure)?;
    println!("{report}");
    Ok(())
}

/// The `summarize` command.
pub fn run_summarize(args: SummarizeArgs) -> Result<(), Failure> {
    print!(
        "{}",
        summary::summarize_dir(&args.dir, args.json).map_err(ensemble_failure)?
    );
    Ok(())
}
