//! `restitution fit`: the theory refitted to a sweep or to a table of one's own.

use super::Failure;
use std::path::PathBuf;

/// Arguments of `restitution fit`.
#[derive(clap::Args)]
pub struct FitArgs {
    /// A sweep's run directory (its per-disk results feed a bootstrap).
    pub run: Option<PathBuf>,
    /// A CSV of your own with columns psi1, e, mu and optional e_err, mu_err.
    #[arg(long, conflicts_with = "run")]
    pub input: Option<PathBuf>,
    /// Where fit.json and curves.csv go (default: the run directory, or the input's folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Poisson's ratio in eq. (4) (default: the paper's 0.075).
    #[arg(long, default_value_t = restitution::theory::NU_PAPER)]
    pub nu: f64,
    /// |v(0)|/c in eq. (11) (default: the paper's 0.1; a run directory supplies its own).
    #[arg(long)]
    pub speed: Option<f64>,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// The `fit` command: eq. (11) and eqs. (4)–(9) refitted to a run directory or a CSV file.
pub fn run(args: FitArgs) -> Result<(), Failure> {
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
        println!(
            "  paper: η0ρR = {}, β = {}, e_α = {}",
            restitution::theory::ETA0_RHO_R_PAPER,
            restitution::theory::BETA_PAPER,
            restitution::theory::E_ALPHA_PAPER
        );
        println!(
            "  wrote {} and {}",
            out.join("fit.json").display(),
            out.join("curves.csv").display()
        );
    }
    Ok(())
}
