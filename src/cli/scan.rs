//! `restitution scan`: the sensitivity scan's grid of sweeps (see
//! [`restitution::ensemble::scan`]), and `restitution sensitivity`, its report.

use super::Failure;
use restitution::ensemble::scan::{self, ScanError, ScanGrid, ScanOptions};
use restitution::ensemble::spec::Shard;
use restitution::model::overrides::parse_overrides;
use std::path::PathBuf;

/// `restitution scan`: options as typed on the command line.
#[derive(clap::Args, Clone, Debug)]
pub struct ScanArgs {
    /// The grid file (axes, values, the sweep of every cell, the Δτ rule).
    #[arg(long, default_value = "paper/scan.toml")]
    pub grid: PathBuf,
    /// Folder of the cells: each cell is a run directory <out>/<cell>/.
    #[arg(long, default_value = "paper/results/scan")]
    pub out: PathBuf,
    /// Worker threads (default: all cores). Does not change the results.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run only pairs p with p mod n = i in every cell (i/n); use one --out per shard and join
    /// each cell's shards with `restitution merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Set a model parameter in every cell, KEY=VALUE (repeatable; not an axis of the grid).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Print the cells, their Δτ and the estimated cost, and run nothing.
    #[arg(long)]
    pub dry_run: bool,
}

/// `restitution sensitivity`: options as typed on the command line.
#[derive(clap::Args, Clone, Debug)]
pub struct SensitivityArgs {
    /// Folder of the scan's cells.
    #[arg(long, default_value = "paper/results/scan")]
    pub scan_dir: PathBuf,
    /// Folder of SENSITIVITY.md, sensitivity.json and the figures.
    #[arg(long, default_value = "paper")]
    pub out: PathBuf,
    /// A validation report (`restitution validate --full`) whose moduli convert each cell's k_a
    /// into E, for the cells nearest each of the paper's numbers; skipped if the file is missing.
    #[arg(long, default_value = "paper/validation.json")]
    pub validation: PathBuf,
}

/// Runs `scan`.
pub fn run(args: &ScanArgs) -> Result<(), ScanError> {
    let grid = ScanGrid::load(&args.grid)?;
    let set = parse_overrides(&args.set)?;
    let shard = args.shard.as_deref().map(str::parse::<Shard>).transpose()?;
    let cells = scan::cells(&grid, &set, shard)?;
    if args.dry_run {
        let threads = args
            .threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        println!(
            "{} cells of {} angles × {} disks ({}); Δτ rule: {} / 2^k with ω_max Δτ ≤ {}",
            cells.len(),
            cells[0].spec.angles.len(),
            cells[0].spec.disks,
            args.grid.display(),
            grid.time_step.base,
            grid.time_step.max_omega_dt
        );
        println!(
            "{:<34} {:>10} {:>9} {:>9} {:>8} {:>8} {:>10} {:>10}",
            "cell", "Δτ (R/c)", "ω_max", "bound", "ω_maxΔτ", "impacts", "ms/eval", "core-h"
        );
        let mut total = 0.0;
        for c in &cells {
            let cost = scan::estimate_cost(c)?;
            total += cost.core_seconds;
            println!(
                "{:<34} {:>10} {:>9.1} {:>9.1} {:>8.3} {:>8} {:>10.3} {:>10.2}",
                c.name,
                c.time_step.time_step,
                c.time_step.omega_max.estimate,
                c.time_step.omega_max.bound,
                c.time_step.omega_dt,
                cost.impacts,
                cost.seconds_per_evaluation * 1e3,
                cost.core_seconds / 3600.0
            );
        }
        println!(
            "estimated total: {:.1} core-hours, {:.1} h on {threads} threads (force evaluations timed on this machine; {} + {} Ψ1 R/c simulated per impact)",
            total / 3600.0,
            total / 3600.0 / threads as f64,
            scan::SIM_TIME_PER_IMPACT.0,
            scan::SIM_TIME_PER_IMPACT.1
        );
        return Ok(());
    }
    let options = ScanOptions {
        threads: args.threads,
        quiet: args.quiet,
    };
    let report = scan::run_scan(&cells, &args.out, &options, |r| {
        println!(
            "{}: Δτ = {} (ω_max Δτ = {:.3}), {} of {} pairs ok{}, {:.1} s ({:.1} s in all)",
            r.name,
            r.time_step.time_step,
            r.time_step.omega_dt,
            r.ok,
            r.pairs,
            r.failed
                .iter()
                .map(|(k, v)| format!(", {v} {k}"))
                .collect::<String>(),
            r.wall_seconds,
            r.wall_seconds_total
        );
    })?;
    println!(
        "{}: {} cells in {:.1} s",
        report.out.display(),
        report.cells.len(),
        report.seconds
    );
    Ok(())
}

/// The `sensitivity` command: judges every cell of a scan folder.
/// The `scan` command, its error as the binary reports it.
pub fn run_scan(args: &ScanArgs) -> Result<(), Failure> {
    run(args).map_err(|e| {
        if e.is_input() {
            Failure::Input(e.to_string())
        } else {
            Failure::Run(e.to_string())
        }
    })
}

pub fn run_sensitivity(args: SensitivityArgs) -> Result<(), Failure> {
    // A scan folder that is not there is the user's input: one sentence, exit 2.
    if !args.scan_dir.is_dir() {
        return Err(Failure::Input(format!(
            "the scan folder {} does not exist; run `restitution scan` first or give --scan-dir",
            args.scan_dir.display()
        )));
    }
    let validation = if args.validation.is_file() {
        Some(
            restitution::report::reproduce::read_validation(&args.validation)
                .map_err(|e| Failure::Run(e.to_string()))?,
        )
    } else {
        eprintln!(
            "{} not found: the cells nearest each of the paper's numbers are left out",
            args.validation.display()
        );
        None
    };
    let rep = restitution::report::sensitivity::write_report(
        &args.scan_dir,
        &args.out,
        validation.as_ref(),
    )
    .map_err(|e| Failure::Run(e.to_string()))?;
    println!("{}", rep.summary);
    Ok(())
}
