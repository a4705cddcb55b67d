//! `restitution export-lammps` and `restitution bench`: options as typed on the command line, and
//! their runs (the library side is [`restitution::bench`]).

use super::{Failure, ModelArgs};
use restitution::model::params::IntegratorKind;
use std::path::PathBuf;

/// Arguments of `restitution export-lammps`.
#[derive(clap::Args)]
pub struct ExportLammpsArgs {
    /// Realisation seed: the disk's and the wall's random lattices.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Ψ1 = tan γ of the impact whose start is exported (sets the disk's velocity).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub psi: f64,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Folder of network.data and in.verlet (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

/// Arguments of `restitution bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Steps to time (and as many bare force evaluations), at least 1.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: u64,
    /// Realisation seed, as for export-lammps.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Ψ1, as for export-lammps.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub psi: f64,
    /// verlet, forest-ruth or pefrl.
    #[arg(long, default_value = "verlet", value_parser = parse_integrator)]
    pub integrator: IntegratorKind,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Networks stepped together, one per SIMD lane, as a sweep runs a disk's angles: auto (the
    /// count a calibration of this network finds fastest, as a sweep's auto), or 1 (the
    /// single-impact path), 2, 4 or 8. Rates count network steps summed over the lanes.
    #[arg(long, default_value = "auto", value_parser = parse_lanes)]
    pub lanes: usize,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    pub json: bool,
}

pub fn run_export_lammps(args: ExportLammpsArgs) -> Result<(), Failure> {
    use restitution::bench::lammps::{export_network, LammpsError};
    let params = args.model.params().map_err(Failure::Input)?;
    let s = export_network(&params, args.psi, args.seed, &args.out).map_err(|e| match e {
        LammpsError::Model(_) => Failure::Input(e.to_string()),
        other => Failure::Run(other.to_string()),
    })?;
    println!(
        "wrote {} and {} ({} points, {} fixed, {} bonds)",
        s.data.display(),
        s.input.display(),
        s.points,
        s.fixed_points,
        s.bonds
    );
    Ok(())
}

pub fn run_bench(args: BenchArgs) -> Result<(), Failure> {
    let params = args.model.params().map_err(Failure::Input)?;
    let opts = restitution::bench::BenchOptions {
        steps: args.steps,
        seed: args.seed,
        psi1: args.psi,
        integrator: args.integrator,
        params,
        lanes: args.lanes,
    };
    let r = restitution::bench::run(&opts).map_err(|e| Failure::Input(e.to_string()))?;
    if args.json {
        println!("{}", serde_json::to_string(&r).expect("serialisable"));
    } else {
        println!(
            "{:?}: {} steps in {:.3} s, {:.0} steps/s ({:.2} µs a step); {:.0} force evaluations/s ({:.2} µs each); {} points, {} springs, {} kernel, {} lanes",
            r.integrator,
            r.steps,
            r.seconds,
            r.steps_per_second,
            1e6 / r.steps_per_second,
            r.evaluations_per_second,
            1e6 / r.evaluations_per_second,
            r.points,
            r.springs,
            r.kernel,
            r.lanes
        );
        if let Some(c) = &r.calibration {
            println!(
                "auto chose {} lanes (per network step: {})",
                r.lanes,
                c.describe()
            );
        }
        println!("CPU: {}", r.cpu);
    }
    Ok(())
}

/// Parses `auto` (0) or a lane count the batch is compiled for.
pub fn parse_lanes(s: &str) -> Result<usize, String> {
    use restitution::model::batch::LANE_CHOICES;
    match s {
        "auto" => Ok(0),
        _ => s
            .parse::<usize>()
            .ok()
            .filter(|l| LANE_CHOICES.contains(l))
            .ok_or_else(|| format!("lanes must be auto or one of {LANE_CHOICES:?}, not {s:?}")),
    }
}

/// Parses an integrator's name ([`IntegratorKind`]'s `FromStr`: the names of the config file).
fn parse_integrator(s: &str) -> Result<IntegratorKind, String> {
    s.parse()
}
