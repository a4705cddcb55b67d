//! Refitting the phenomenological parameters on a sweep or on a user's own table: the stage
//! between the ensemble statistics and the claims report.
//!
//! Fits eq. (11) (η0ρR, β) to μ(Ψ1) and eqs. (4)–(9) (e_α) to e(Ψ1) with [`crate::theory::fit`], under
//! the derived sign of tan α (and, for comparison, the printed one), and writes the theory curves
//! Ψ1 ∈ [0, 10] for Figs. 2 and 4: with the fitted parameters and with the paper's
//! (β = 0.21, η0ρR = 0.18, e_α = 0.95), the μ fed to eqs. (4)–(9) and the e fed to eq. (11) being
//! natural cubic splines through the data.

use crate::theory::curves::{self, CubicSpline, CurveRow, TheoryParams};
use crate::theory::fit::{self, AnglePoint, DiskSample, EFit, FitError, MuFit};
use crate::theory::TanAlphaSign;
use serde::Serialize;
use std::path::Path;

/// How the refit's standard errors are resampled: the whole-disk bootstrap's B and seed (the
/// claims ledger's `[evidence]` table) and the fewest disks at every angle it is run with. With
/// fewer, many resamples repeat one disk and the refit is singular, so the Jacobian's errors,
/// scaled by √χ²_red, are used instead.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Resampling {
    pub resamples: usize,
    pub seed: u64,
    pub min_disks: usize,
}

/// Where the reported standard errors come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StderrSource {
    /// The sd of the refits over whole-disk resamples.
    WholeDiskBootstrap,
    /// (JᵀWJ)⁻¹ of the weighted fit, scaled by √χ²_red where χ²_red > 1 (too few disks for a
    /// bootstrap).
    ScaledJacobian,
}
/// Grid of the theory curves: Ψ1 = 0, 0.1, …, 10.
pub const CURVE_POINTS: usize = 101;

/// Everything one refit produces.
#[derive(Clone, Debug, Serialize)]
pub struct Refit {
    pub eta0_rho_r: fit::Estimate,
    pub beta: fit::Estimate,
    pub e_alpha: fit::Estimate,
    /// Reduced χ² of the eq. (11) fit (the headline figure).
    pub chi2_reduced: f64,
    pub mu_fit: MuFit,
    /// e_α fit with the derived sign of tan α.
    pub e_fit: EFit,
    /// e_α fit with the sign of eq. (5) as printed, for comparison.
    pub e_fit_as_printed: Option<EFit>,
    pub nu: f64,
    pub v0_over_c: f64,
    pub bootstrap_seed: Option<u64>,
    /// What `eta0_rho_r`, `beta` and `e_alpha` carry as `stderr`.
    pub stderr_source: StderrSource,
    pub points: usize,
}

/// The inputs of a refit, taken from a sweep's summary.
#[derive(Clone, Debug)]
pub struct FitInput {
    /// Per-angle means and standard errors (angles with at least two finished impacts).
    pub points: Vec<AnglePoint>,
    /// Per-disk values, for the bootstrap.
    pub samples: Vec<DiskSample>,
    /// |v(0)|/c of the run.
    pub speed: f64,
}

/// A run's finished impacts, summarised ([`crate::ensemble::stored::Run::summary`]), as fit
/// input.
pub fn fit_input(summary: &crate::ensemble::summary::EnsembleSummary) -> FitInput {
    let points = summary
        .rows
        .iter()
        .filter(|r| r.n_ok >= 2)
        .map(|r| AnglePoint {
            psi1: r.psi1,
            e: r.stat.e.mean,
            e_err: r.stat.e.checked_sem(),
            mu: r.stat.mu.mean,
            mu_err: r.stat.mu.checked_sem(),
        })
        .collect();
    let samples = summary
        .samples
        .iter()
        .map(|s| DiskSample {
            seed: s.seed,
            psi1: s.psi1,
            e: s.e,
            mu: s.mu,
        })
        .collect();
    FitInput {
        points,
        samples,
        speed: summary.spec.params.speed,
    }
}

/// Fits both models to `points`; with per-disk `samples` (at least `plan.min_disks` at every
/// angle), the standard errors are the sd of the refits over whole-disk resamples; otherwise the
/// Jacobian's, scaled by √χ²_red where the fit is worse than its error bars.
pub fn refit(
    points: &[AnglePoint],
    samples: Option<&[DiskSample]>,
    nu: f64,
    v0_over_c: f64,
    plan: &Resampling,
) -> Result<Refit, FitError> {
    let enough = |s: &[DiskSample]| {
        points
            .iter()
            .all(|p| s.iter().filter(|d| d.psi1 == p.psi1).count() >= plan.min_disks)
    };
    let (mu_fit, e_fit, seed) = match samples {
        Some(s) if !s.is_empty() && enough(s) => (
            fit::bootstrap::bootstrap_mu(s, v0_over_c, plan.resamples, plan.seed)?,
            fit::bootstrap::bootstrap_e_alpha(
                s,
                nu,
                TanAlphaSign::Derived,
                false,
                plan.resamples,
                plan.seed,
            )?,
            Some(plan.seed),
        ),
        _ => (
            fit::fit_mu(points, v0_over_c)?,
            fit::fit_e_alpha(points, nu, TanAlphaSign::Derived, false)?,
            None,
        ),
    };
    let e_fit_as_printed = fit::fit_e_alpha(points, nu, TanAlphaSign::AsPrinted, false).ok();
    // An unweighted fit's Jacobian errors already carry χ²_red (`Estimate`).
    let scale = |chi2: f64, weighted: bool| if weighted { chi2.max(1.0).sqrt() } else { 1.0 };
    let with = |e: fit::Estimate, boot: Option<f64>, chi2: f64, weighted: bool| fit::Estimate {
        value: e.value,
        stderr: boot.unwrap_or(e.stderr * scale(chi2, weighted)),
    };
    let mb = mu_fit.bootstrap.as_ref();
    let eb = e_fit.bootstrap.as_ref();
    Ok(Refit {
        eta0_rho_r: with(
            mu_fit.eta0_rho_r,
            mb.map(|b| b.eta0_rho_r.sd),
            mu_fit.chi2_reduced,
            mu_fit.weighted,
        ),
        beta: with(
            mu_fit.beta,
            mb.map(|b| b.beta.sd),
            mu_fit.chi2_reduced,
            mu_fit.weighted,
        ),
        e_alpha: with(
            e_fit.e_alpha,
            eb.map(|b| b.e_alpha.sd),
            e_fit.chi2_reduced,
            e_fit.weighted,
        ),
        chi2_reduced: mu_fit.chi2_reduced,
        stderr_source: if seed.is_some() {
            StderrSource::WholeDiskBootstrap
        } else {
            StderrSource::ScaledJacobian
        },
        mu_fit,
        e_fit,
        e_fit_as_printed,
        nu,
        v0_over_c,
        bootstrap_seed: seed,
        points: points.len(),
    })
}

/// One row of the curves file: the theory with the fitted and with the paper's parameters.
#[derive(Clone, Debug, Serialize)]
pub struct CurvesRow {
    pub psi1: f64,
    /// e of eqs. (4)–(9), fitted e_α, derived sign.
    pub e_theory: f64,
    /// μ of eq. (11), fitted η0ρR and β.
    pub mu_theory: f64,
    /// The same with the paper's e_α = 0.95, β = 0.21, η0ρR = 0.18.
    pub e_paper: f64,
    pub mu_paper: f64,
    /// e with the paper's e_α and the sign of eq. (5) as printed.
    pub e_paper_as_printed: f64,
}

fn spline(
    points: &[AnglePoint],
    get: impl Fn(&AnglePoint) -> f64,
) -> Result<CubicSpline, FitError> {
    let xs: Vec<f64> = points.iter().map(|p| p.psi1).collect();
    let ys: Vec<f64> = points.iter().map(get).collect();
    CubicSpline::natural(&xs, &ys).map_err(|e| FitError::InvalidArgument(e.to_string()))
}

fn curve(points: &[AnglePoint], params: &TheoryParams) -> Result<Vec<CurveRow>, FitError> {
    let (mu, e) = (spline(points, |p| p.mu)?, spline(points, |p| p.e)?);
    let grid = curves::psi1_grid(CURVE_POINTS);
    curves::paper_curves(&grid, |x| mu.eval(x), |x| e.eval(x), params)
        .map_err(|e| FitError::InvalidArgument(e.to_string()))
}

/// Theory curves over Ψ1 ∈ [0, 10] for the fitted and for the paper's parameters.
pub fn curves(points: &[AnglePoint], r: &Refit) -> Result<Vec<CurvesRow>, FitError> {
    let fitted = TheoryParams {
        e_alpha: r.e_alpha.value,
        nu: r.nu,
        eta0_rho_r: r.eta0_rho_r.value,
        beta: r.beta.value,
        v0_over_c: r.v0_over_c,
        ..TheoryParams::paper(TanAlphaSign::Derived)
    };
    let paper = TheoryParams {
        v0_over_c: r.v0_over_c,
        ..TheoryParams::paper(TanAlphaSign::Derived)
    };
    let printed = TheoryParams {
        v0_over_c: r.v0_over_c,
        ..TheoryParams::paper(TanAlphaSign::AsPrinted)
    };
    let (a, b, c) = (
        curve(points, &fitted)?,
        curve(points, &paper)?,
        curve(points, &printed)?,
    );
    Ok(a.iter()
        .zip(&b)
        .zip(&c)
        .map(|((f, p), q)| CurvesRow {
            psi1: f.psi1,
            e_theory: f.e_theory,
            mu_theory: f.mu_theory,
            e_paper: p.e_theory,
            mu_paper: p.mu_theory,
            e_paper_as_printed: q.e_theory,
        })
        .collect())
}

/// Writes `fit.json` and `curves.csv` into `dir` (each atomically).
pub fn write(dir: &Path, r: &Refit, rows: &[CurvesRow]) -> Result<(), FitError> {
    let io = |path: &Path, source: std::io::Error| FitError::Write {
        path: path.to_path_buf(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let json = serde_json::to_string_pretty(r).expect("serialisable");
    crate::files::write_atomic(&dir.join("fit.json"), json.as_bytes())
        .map_err(|e| io(&e.path, e.source))?;
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in rows {
        w.serialize(row).expect("in-memory CSV");
    }
    let bytes = w.into_inner().expect("in-memory CSV");
    crate::files::write_atomic(&dir.join("curves.csv"), &bytes).map_err(|e| io(&e.path, e.source))
}
