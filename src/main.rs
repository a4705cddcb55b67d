//! The `restitution` command line. Units: lengths in R (disk radius), times in R/c, speeds in c
//! (the paper's "one-dimensional velocity of sound"), energies in m c², spring constants in
//! m c²/R². Errors print one sentence and exit with status 2 (bad input) or 1 (a run failed).

use clap::{Parser, Subcommand};
use restitution::ensemble::{self, summary};
use restitution::model::impact::RunOptions;
use restitution::model::overrides::parse_overrides;
use restitution::model::params::{ModelParams, UnitsReading};
use restitution::plot;
use restitution::record::{run_recorded, Recording};
use std::path::PathBuf;
use std::process::ExitCode;

mod cli;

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
    /// Set any model parameter, KEY=VALUE (repeatable; e.g. --set roughness=0.01 --set
    /// contact_form=gradient), checked as in a config file and applied last.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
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
        let set = parse_overrides(&self.set).map_err(|e| e.to_string())?;
        let p = p.with_overrides(&set).map_err(|e| e.to_string())?;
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
        /// Draw the deformed lattice at maximum compression into this file (PNG, or SVG if it
        /// ends in .svg), springs coloured by strain.
        #[arg(long)]
        picture: Option<PathBuf>,
        /// Write the trajectory into this file as extended XYZ (OVITO, ASE, VMD): every point's
        /// body, position, velocity and surface flag, a frame every --every steps and at the end.
        #[arg(long)]
        trajectory: Option<PathBuf>,
        /// Steps between trajectory frames and between trace rows.
        #[arg(
            long,
            default_value_t = restitution::record::trajectory::DEFAULT_EVERY,
            value_parser = clap::value_parser!(u64).range(1..)
        )]
        every: u64,
        /// Animate the collision into this GIF file: springs coloured by strain, near the contact.
        #[arg(long)]
        movie: Option<PathBuf>,
        /// Write the contact's time series into this CSV file, a row every --every steps:
        /// time, f_t, f_n (total contact force on the disk, m c²/R), slip (v_t + ωR, c) and
        /// contact_points.
        #[arg(long)]
        trace: Option<PathBuf>,
    },
    /// Run every (Ψ1, disk) pair of a sweep in parallel; resumes an interrupted run.
    Sweep(cli::ensemble::SweepArgs),
    /// Join run directories of one sweep (e.g. shards) into one.
    Merge(cli::ensemble::MergeArgs),
    /// Per-angle mean, sd, standard error and count of e, μ, ω, τc, slide, energy error.
    Summarize(cli::ensemble::SummarizeArgs),
    /// Draw Fig. 2 (e vs Ψ1) and Fig. 4 (μ vs Ψ1) as SVG and PNG.
    Plot(cli::plot::PlotArgs),
    /// Refit eq. (11) (η0ρR, β) and eqs. (4)-(9) (e_α) to a sweep or to your own CSV, and write
    /// the theory curves for Figs. 2 and 4.
    Fit(FitArgs),
    /// Run a grid of sweeps over model parameters (paper/scan.toml): the sensitivity scan.
    Scan(cli::scan::ScanArgs),
    /// ν and E under each stretching protocol at five aspect ratios, on the full validation's
    /// lattices (paper/elastic-protocols.csv).
    ElasticProtocols {
        /// The CSV file to write.
        #[arg(long, default_value = "paper/elastic-protocols.csv")]
        out: PathBuf,
        /// The full validation whose k_a converts E into m c²/R² (default reading).
        #[arg(long, default_value = "paper/validation.json")]
        validation: PathBuf,
    },
    /// Draw F_t/F_n and the slip against time from trace files of `impact --trace`.
    TraceFigure {
        /// Each curve as LABEL=FILE.csv (a trace of `restitution impact … --trace`).
        #[arg(required = true)]
        traces: Vec<String>,
        /// Base path of the figure: BASE.svg and BASE.png are written.
        #[arg(long)]
        out: PathBuf,
        /// The figure's title.
        #[arg(long, default_value = "contact force ratio")]
        title: String,
    },
    /// Judge every cell of a scan and write SENSITIVITY.md, sensitivity.json and the figures.
    Sensitivity(cli::scan::SensitivityArgs),
    /// Run the validation suite (elastic constants, energy conservation and integrator order, the
    /// audit of the units reading) and write paper/VALIDATION.md and paper/validation.json.
    Validate {
        /// The report's run: more lattices, 10⁶ steps, paper-size impacts (tens of minutes).
        #[arg(long)]
        full: bool,
        /// Print one JSON object (moduli, order slopes, verdicts) instead of a summary.
        #[arg(long)]
        json: bool,
        /// With --full: re-run only the referee's checks and keep the rest of OUT/validation.json.
        #[arg(long, requires = "full")]
        referee_only: bool,
        /// Folder of the report.
        #[arg(long, default_value = "paper")]
        out: PathBuf,
    },
    /// Run (or reuse) every stage and write the claims report: --quick (minutes, paper/quick/)
    /// or --full (paper-size sweeps in paper/results/, report in paper/).
    Reproduce {
        /// The reduced run (the default).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// The paper-size run of every preset (hours; resumable).
        #[arg(long)]
        full: bool,
        /// With --full: judge the run directories as they are, run nothing new.
        #[arg(long, requires = "full")]
        reuse: bool,
        /// Folder of the report (default paper/quick or paper).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bars.
        #[arg(long)]
        quiet: bool,
    },
    /// Write the spring network of one impact for LAMMPS: DIR/network.data and DIR/in.verlet
    /// (run it as `cd DIR && lmp -in in.verlet -var nsteps 20000`).
    ExportLammps(cli::bench::ExportLammpsArgs),
    /// Time the spring network that export-lammps writes (springs only, no contact): whole
    /// steps and bare force evaluations, one thread.
    Bench(cli::bench::BenchArgs),
}

/// Arguments of `restitution fit`.
#[derive(clap::Args)]
struct FitArgs {
    /// A sweep's run directory (its per-disk results feed a bootstrap).
    run: Option<PathBuf>,
    /// A CSV of your own with columns psi1, e, mu and optional e_err, mu_err.
    #[arg(long, conflicts_with = "run")]
    input: Option<PathBuf>,
    /// Where fit.json and curves.csv go (default: the run directory, or the input's folder).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Poisson's ratio in eq. (4) (default: the paper's 0.075).
    #[arg(long, default_value_t = restitution::theory::NU_PAPER)]
    nu: f64,
    /// |v(0)|/c in eq. (11) (default: the paper's 0.1; a run directory supplies its own).
    #[arg(long)]
    speed: Option<f64>,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    json: bool,
}

fn ensemble_failure(e: ensemble::EnsembleError) -> Failure {
    if e.is_input() {
        Failure::Input(e.to_string())
    } else {
        Failure::Run(e.to_string())
    }
}

fn plot_failure(e: plot::PlotError) -> Failure {
    if e.is_input() {
        Failure::Input(e.to_string())
    } else {
        Failure::Run(e.to_string())
    }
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

fn run_fit(args: FitArgs) -> Result<(), Failure> {
    use restitution::theory::refit;
    let (points, samples, speed, default_out) = match (&args.run, &args.input) {
        (_, Some(csv)) => {
            let points = restitution::theory::fit::table::read_points_csv(csv)
                .map_err(|e| Failure::Input(e.to_string()))?;
            let dir = csv
                .parent()
                .map(PathBuf::from)
                .unwrap_or_else(|| PathBuf::from("."));
            (
                points,
                None,
                args.speed.unwrap_or(restitution::theory::V0_PAPER),
                dir,
            )
        }
        (Some(run), None) => {
            let data = refit::fit_input(run).map_err(|e| Failure::Input(e.to_string()))?;
            (
                data.points,
                Some(data.samples),
                args.speed.unwrap_or(data.speed),
                run.clone(),
            )
        }
        (None, None) => {
            return Err(Failure::Input(
                "give a run directory or --input file.csv".into(),
            ))
        }
    };
    if !(args.nu.is_finite() && args.nu > -1.0 && args.nu < 0.5) {
        return Err(Failure::Input(format!(
            "--nu {} is not a 2D Poisson ratio in (-1, 0.5)",
            args.nu
        )));
    }
    if !(speed.is_finite() && speed > 0.0 && speed < 1.0) {
        return Err(Failure::Input(format!(
            "--speed {speed} must be in (0, 1) c"
        )));
    }
    let resampling = restitution::claims::ledger::evidence_plan().resampling();
    let fitted = refit::refit(&points, samples.as_deref(), args.nu, speed, &resampling)
        .map_err(|e| Failure::Input(e.to_string()))?;
    let rows = refit::curves(&points, &fitted).map_err(|e| Failure::Run(e.to_string()))?;
    let out = args.out.unwrap_or(default_out);
    refit::write(&out, &fitted, &rows).map_err(|e| Failure::Run(e.to_string()))?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&fitted).expect("serialisable")
        );
    } else {
        let (m, e) = (&fitted.mu_fit, &fitted.e_fit);
        println!(
            "fit of {} angles (|v(0)| = {speed} c, ν = {})",
            fitted.points, args.nu
        );
        // The errors shown are the refit's own (whole-disk bootstrap, or the Jacobian scaled by
        // √χ²_red with too few disks), as fit.json's top-level estimates carry them.
        println!(
            "  eq. (11):  η0ρR = {:.4} ± {:.4}   β = {:.4} ± {:.4}   χ²_red = {:.3}   ({}, {})",
            fitted.eta0_rho_r.value,
            fitted.eta0_rho_r.stderr,
            fitted.beta.value,
            fitted.beta.stderr,
            m.chi2_reduced,
            m.solver,
            m.termination
        );
        println!(
            "  eqs. (4)-(9), derived sign:  e_α = {:.4} ± {:.4}   χ²_red = {:.3}",
            fitted.e_alpha.value, fitted.e_alpha.stderr, e.chi2_reduced
        );
        println!(
            "  standard errors: {}",
            match fitted.stderr_source {
                refit::StderrSource::WholeDiskBootstrap => "refits of whole-disk resamples",
                refit::StderrSource::ScaledJacobian =>
                    "the Jacobian × √χ²_red (too few disks to resample)",
            }
        );
        if let Some(p) = &fitted.e_fit_as_printed {
            println!(
                "  eqs. (4)-(9), sign as printed:  e_α = {:.4} ± {:.4}   χ²_red = {:.3}",
                p.e_alpha.value, p.e_alpha.stderr, p.chi2_reduced
            );
        }
        println!("  paper: η0ρR = 0.18, β = 0.21, e_α = 0.95");
        println!(
            "  wrote {} and {}",
            out.join("fit.json").display(),
            out.join("curves.csv").display()
        );
    }
    Ok(())
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::ExportLammps(args) => cli::bench::run_export_lammps(args),
        Command::Bench(args) => cli::bench::run_bench(args),
        Command::Fit(args) => run_fit(args),
        Command::ElasticProtocols { out, validation } => {
            let v = restitution::claims::reproduce::read_validation(&validation)
                .map_err(|e| Failure::Input(e.to_string()))?;
            let params = restitution::model::params::ModelParams::default();
            let rows =
                restitution::validation::protocols::protocol_table(&params, &v, params.reading)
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
        Command::TraceFigure { traces, out, title } => {
            let mut curves = Vec::new();
            for t in &traces {
                let Some((label, file)) = t.split_once('=') else {
                    return Err(Failure::Input(format!(
                        "{t}: give each trace as LABEL=FILE.csv"
                    )));
                };
                let rows = plot::trace::read_trace(std::path::Path::new(file))
                    .map_err(|e| Failure::Input(e.to_string()))?;
                curves.push(plot::trace::TraceCurve {
                    label: label.to_string(),
                    rows,
                });
            }
            let files = plot::trace::fig_trace(&curves, &title, &out).map_err(plot_failure)?;
            for f in files {
                eprintln!("wrote {}", f.display());
            }
            Ok(())
        }
        Command::Scan(args) => cli::scan::run(&args).map_err(|e| {
            if e.is_input() {
                Failure::Input(e.to_string())
            } else {
                Failure::Run(e.to_string())
            }
        }),
        Command::Sensitivity(args) => {
            // A scan folder that is not there is the user's input: one sentence, exit 2.
            if !args.scan_dir.is_dir() {
                return Err(Failure::Input(format!(
                    "the scan folder {} does not exist; run `restitution scan` first or give --scan-dir",
                    args.scan_dir.display()
                )));
            }
            let validation = if args.validation.is_file() {
                Some(
                    restitution::claims::reproduce::read_validation(&args.validation)
                        .map_err(|e| Failure::Run(e.to_string()))?,
                )
            } else {
                eprintln!(
                    "{} not found: the cells nearest each of the paper's numbers are left out",
                    args.validation.display()
                );
                None
            };
            let rep = restitution::claims::sensitivity::write_report(
                &args.scan_dir,
                &args.out,
                validation.as_ref(),
            )
            .map_err(|e| Failure::Run(e.to_string()))?;
            println!("{}", rep.summary);
            Ok(())
        }
        Command::Validate {
            full,
            json,
            referee_only,
            out,
        } => cli::validate::run(&cli::validate::ValidateOptions {
            full,
            json,
            referee_only,
            out_dir: out,
            progress: true,
        })
        .map_err(|e| Failure::Run(e.to_string())),
        Command::Reproduce {
            quick: _,
            full,
            reuse,
            out,
            threads,
            quiet,
        } => {
            use restitution::claims::reproduce::{self, ReproduceOptions};
            let opts = ReproduceOptions {
                full,
                reuse,
                out: out
                    .unwrap_or_else(|| PathBuf::from(if full { "paper" } else { "paper/quick" })),
                threads,
                quiet,
            };
            let rep = reproduce::reproduce(&opts).map_err(|e| Failure::Run(e.to_string()))?;
            print!(
                "{}",
                restitution::claims::report::markdown_table(
                    &rep.claims,
                    rep.best.as_ref().map(|b| b.column()).as_ref()
                )
            );
            println!("report: {}", opts.out.join("REPRODUCTION.md").display());
            Ok(())
        }
        Command::Impact {
            psi,
            seed,
            model,
            json,
            picture,
            trajectory,
            every,
            movie,
            trace,
        } => {
            let params = model.params().map_err(Failure::Input)?;
            let options = RunOptions {
                keep_snapshot: picture.is_some(),
            };
            let recording = Recording {
                trajectory,
                every,
                movie,
                trace,
            };
            let (outcome, snapshot, recorded) =
                run_recorded(&params, psi, seed, options, &recording).map_err(|e| {
                    if e.is_input() {
                        Failure::Input(e.to_string())
                    } else {
                        Failure::Run(e.to_string())
                    }
                })?;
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
            if let Some(path) = picture {
                plot::collision_picture(&params, psi, seed, &outcome, snapshot.as_ref(), &path)
                    .map_err(plot_failure)?;
                eprintln!("picture written to {}", path.display());
            }
            for (path, frames) in [
                (&recording.trajectory, recorded.trajectory_frames),
                (&recording.movie, recorded.movie_frames),
            ] {
                if let (Some(path), Some(frames)) = (path, frames) {
                    eprintln!("{frames} frames written to {}", path.display());
                }
            }
            if let (Some(path), Some(rows)) = (&recording.trace, recorded.trace_rows) {
                eprintln!("{rows} trace rows written to {}", path.display());
            }
            Ok(())
        }
        Command::Sweep(args) => {
            let spec = args.request().spec().map_err(ensemble_failure)?;
            let options = ensemble::run::SweepOptions {
                threads: args.threads,
                quiet: args.quiet,
            };
            let report =
                ensemble::run::sweep(&spec, &args.out, &options).map_err(ensemble_failure)?;
            println!("{report}");
            Ok(())
        }
        Command::Merge(args) => {
            let report =
                ensemble::merge::merge(&args.inputs, &args.out).map_err(ensemble_failure)?;
            println!("{report}");
            Ok(())
        }
        Command::Summarize(args) => {
            print!(
                "{}",
                summary::summarize_dir(&args.dir, args.json).map_err(ensemble_failure)?
            );
            Ok(())
        }
        Command::Plot(args) => {
            let files = plot::figures(&args.dir, args.theory.as_deref(), args.out.as_deref())
                .map_err(plot_failure)?;
            for file in files {
                println!("{}", file.display());
            }
            Ok(())
        }
    }
}
