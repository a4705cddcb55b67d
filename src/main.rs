//! The `restitution` command line. Units: lengths in R (disk radius), times in R/c, speeds in c
//! (the paper's "one-dimensional velocity of sound"), energies in m c², spring constants in
//! m c²/R². Errors print one sentence and exit with status 2 (bad input) or 1 (a run failed).

use clap::{Parser, Subcommand};
use restitution::impact::{run_impact_with, ImpactError, RunOptions};
use restitution::params::{ModelParams, UnitsReading};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "restitution",
    version,
    about = "Re-runs Kuninaka & Hayakawa, PRL 93, 154301 (2004): an elastic lattice disk hitting an elastic wall.",
    long_about = "Re-runs Kuninaka & Hayakawa, PRL 93, 154301 (2004): an elastic random-lattice disk \
hitting an elastic random-lattice wall, with no dissipation.\n\nUnits: lengths in R (mean disk radius), \
times in R/c, speeds in c (the paper's one-dimensional sound speed), energies in m c², spring \
constants in m c²/R². Ψ1 = tan γ, γ the angle of incidence from the wall normal."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Options shared by every command that runs the model.
#[derive(clap::Args, Clone)]
struct ModelArgs {
    /// TOML file of model parameters; omitted fields keep the paper's values.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Units reading: literal, lattice-sound, wall-sound or scale:<s> (see README).
    #[arg(long)]
    reading: Option<String>,
}

impl ModelArgs {
    fn params(&self) -> Result<ModelParams, String> {
        let mut p = match &self.config {
            Some(path) => ModelParams::from_toml_file(path).map_err(|e| e.to_string())?,
            None => ModelParams::default(),
        };
        if let Some(r) = &self.reading {
            p.reading = r.parse::<UnitsReading>().map_err(|e| e.to_string())?;
        }
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }
}

#[derive(Subcommand)]
enum Command {
    /// Run one impact and print e, μ, spin, contact time and the energy budget.
    Impact {
        /// Ψ1 = tan γ, the tangent of the angle of incidence (0 = normal impact).
        #[arg(long, allow_hyphen_values = true)]
        psi: f64,
        /// Realisation seed: the disk's and the wall's random lattices.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[command(flatten)]
        model: ModelArgs,
        /// Print one JSON object instead of a summary.
        #[arg(long)]
        json: bool,
    },
    /// Run the validation suite (elastic constants, energy conservation, units-reading audit)
    /// and write VALIDATION.md and validation.json.
    Validate {
        /// The report's run: more lattices, 10⁶ steps, paper-size impacts (tens of minutes).
        #[arg(long)]
        full: bool,
        /// Print one JSON object (moduli, order slopes, verdicts) instead of a summary.
        #[arg(long)]
        json: bool,
        /// Folder of the report.
        #[arg(long, default_value = "paper")]
        out: PathBuf,
    },
}

enum Failure {
    Input(String),
    Run(String),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
        Err(Failure::Run(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Impact {
            psi,
            seed,
            model,
            json,
        } => {
            let params = model.params().map_err(Failure::Input)?;
            let (outcome, _) = run_impact_with(&params, psi, seed, RunOptions::default()).map_err(
                |e| match e {
                    ImpactError::Params(_) | ImpactError::Lattice(_) => {
                        Failure::Input(e.to_string())
                    }
                    other => Failure::Run(other.to_string()),
                },
            )?;
            if json {
                let obj = serde_json::json!({
                    "e": outcome.e,
                    "mu": outcome.mu,
                    "omega": outcome.omega,
                    "tau_c": outcome.tau_c,
                    "energy_error": outcome.energy_error,
                    "steps": outcome.steps,
                    "force_evaluations": outcome.force_evaluations,
                    "springs": outcome.springs,
                    "wall_seconds": outcome.wall_seconds,
                    "outcome": outcome,
                    "seed": seed,
                    "params": params,
                    "version": env!("CARGO_PKG_VERSION"),
                });
                println!(
                    "{}",
                    serde_json::to_string_pretty(&obj).expect("serialisable")
                );
            } else {
                let o = &outcome;
                println!(
                    "impact at Ψ1 = {} (seed {}, reading {})",
                    o.psi1, o.seed, params.reading
                );
                println!("  e      = {:.4}   (normal restitution, eq. 1)", o.e);
                println!("  μ      = {:.4}   (|J·t|/|J·n|)", o.mu);
                println!(
                    "  ω      = {:.5} c/R (spin, counter-clockwise positive)",
                    o.omega
                );
                println!(
                    "  τc     = {:.3} R/c, slide {:.3} R",
                    o.tau_c, o.slide_length
                );
                let b = &o.budget;
                println!(
                    "  energy (m c²): initial {:.4} → translation {:.4}, rotation {:.5}, disk vibration {:.4}, wall {:.4}",
                    b.initial, b.disk_translation, b.disk_rotation, b.disk_vibration, b.wall
                );
                println!("  largest relative energy error {:.2e}", o.energy_error);
                println!(
                    "  {} steps, {} force evaluations, {} points, {} springs, {:.2} s ({:.0} M springs/s)",
                    o.steps,
                    o.force_evaluations,
                    o.points,
                    o.springs,
                    o.wall_seconds,
                    o.force_evaluations as f64 * o.springs as f64 / o.wall_seconds / 1e6
                );
            }
            Ok(())
        }
        Command::Validate { full, json, out } => {
            restitution::validate::run_command(&restitution::validate::ValidateOptions {
                full,
                json,
                out_dir: out,
                progress: true,
            })
            .map_err(|e| Failure::Run(e.to_string()))
        }
    }
}
