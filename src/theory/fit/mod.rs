//! Weighted least-squares fits of the phenomenological theory to per-angle simulation data,
//! Kuninaka & Hayakawa, PRL 93, 154301 (2004).
//!
//! * [`fit_mu`]: eq. (11), μ(Ψ1; η0ρR, β) with e taken from each data point, |v(0)|/c given;
//!   minimises χ² = Σ_i [(μ_model,i − μ_i)/σ_i]².
//! * [`fit_e_alpha`]: eqs. (4)–(9), e(Ψ1; e_α[, |x_c−x_a|/R]) with μ taken from each data point.
//! * [`bootstrap::bootstrap_mu`], [`bootstrap::bootstrap_e_alpha`]: resample whole disks (all their angles together), refit.
//!
//! Solver: argmin's Gauss–Newton with a backtracking (Armijo) line search; Nelder–Mead as the
//! fallback. A fit counts only when argmin reports `SolverConverged` *and* the remaining
//! Gauss–Newton step is a small fraction of a standard error. Covariance: Cov = (JᵀWJ)⁻¹ with
//! W = diag(1/σ_i²); with no errors given, σ_i = 1 and Cov is multiplied by χ²_red (so stderr
//! scales with √χ²_red). argmin 0.11 has no Levenberg–Marquardt, and its Vec backend has no
//! matrix inverse, so the Jacobian is a nalgebra matrix (see [`lsq`]).
//!
//! Files: [`lsq`] holds the least-squares problems and the solvers, [`bootstrap`] the per-angle
//! means of an ensemble and the resampling, [`table`] the CSV and JSON files.

pub mod bootstrap;
pub mod lsq;
pub mod table;

use crate::theory::fit::lsq::{solve, theory_restitution_d_e_alpha, Lsq, Model};
use crate::theory::{self, TanAlphaSign, BETA_PAPER, ETA0_RHO_R_PAPER, XC_XA_PAPER};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use thiserror::Error;

/// Gauss–Newton iteration cap: it converges in a handful of steps near the optimum; this only
/// stops cycling.
pub const GN_MAX_ITERS: u64 = 200;
/// Armijo sufficient-decrease constant of the line search (the usual 1e-4).
pub const ARMIJO_C: f64 = 1e-4;
/// Nelder–Mead iteration cap (two or three parameters need a few hundred).
pub const NM_MAX_ITERS: u64 = 20_000;
/// Nelder–Mead stops when the sd of χ² over the simplex falls below this; Δχ² = 1e-12
/// means a distance of ~1e-6 standard errors from the minimum.
pub const NM_SD_TOL: f64 = 1e-12;
/// Nelder–Mead initial simplex step, relative to each starting parameter.
pub const NM_INITIAL_STEP: f64 = 0.1;
/// The remaining Gauss–Newton step at the answer must be below this many standard errors:
/// a result that far from the minimum is statistically indistinguishable from it.
pub const STATIONARITY_TOL_SE: f64 = 1e-3;
/// Floor of that test, relative to 1 + |parameter|, for noiseless data (stderr → 0).
pub const STATIONARITY_TOL_REL: f64 = 1e-9;
/// Pivot below this times the largest |entry| makes JᵀWJ singular (f64 has ~16 digits).
pub const SINGULAR_PIVOT_REL: f64 = 1e-13;
/// Central-difference step in |x_c−x_a|/R for ∂e/∂x: error O(h²) ~ 1e-12, roundoff ~ 1e-10.
pub const XC_FD_STEP: f64 = 1e-6;
/// Disks whose Ψ1 agree to this (relative to 1 + |Ψ1|) belong to the same angle: the
/// simulation sets Ψ1 exactly, so only round-off separates them.
pub const ANGLE_GROUP_TOL: f64 = 1e-9;
/// A bootstrap that loses more than this fraction of refits is an error: the survivors would
/// be biased towards well-behaved resamples.
pub const MAX_BOOT_FAIL_FRACTION: f64 = 0.1;
/// Lower bootstrap percentile (≈ the Gaussian −1σ point, 15.9 %).
pub const BOOT_LOWER_QUANTILE: f64 = 0.16;
/// Upper bootstrap percentile (≈ the Gaussian +1σ point, 84.1 %).
pub const BOOT_UPPER_QUANTILE: f64 = 0.84;

/// Errors of the fitting stage.
#[derive(Debug, Error)]
pub enum FitError {
    /// The file could not be opened or read.
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// An output file (or its folder) could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The CSV reader failed outside a specific data row (e.g. the header).
    #[error("{path}: the header cannot be read: {reason}")]
    Csv { path: PathBuf, reason: String },
    /// The CSV reader (or writer) failed on a data row (e.g. text that is not UTF-8).
    #[error("{path}: {at} cannot be read: {reason}")]
    CsvRow {
        path: PathBuf,
        at: table::RowRef,
        reason: String,
    },
    /// A data row has more or fewer cells than the header has columns.
    #[error("{path}: {at} has {found} cells where the header names {expected} columns")]
    RowLength {
        path: PathBuf,
        at: table::RowRef,
        found: usize,
        expected: usize,
    },
    /// A required column is absent from the header.
    #[error("{path}: the header names no column `{column}`; its first line that is not a `#` comment must name psi1, e and mu, separated by commas or tabs")]
    MissingColumn { path: PathBuf, column: &'static str },
    /// A row without its angle.
    #[error("{path}: {at} has no psi1; every row needs its angle")]
    MissingAngle { path: PathBuf, at: table::RowRef },
    /// A negative Ψ1.
    #[error("{path}: {at} has psi1 = {psi1}, below 0; Ψ1 = tan γ lies in [0, ∞)")]
    NegativeAngle {
        path: PathBuf,
        at: table::RowRef,
        psi1: f64,
    },
    /// Two rows of one angle.
    #[error("{path}: {first} and {second} both have psi1 = {psi1}; give each angle once")]
    DuplicateAngle {
        path: PathBuf,
        first: table::RowRef,
        second: table::RowRef,
        psi1: f64,
    },
    /// A standard error of zero or below in a table.
    #[error("{path}: {at}, column `{column}`: {value} is no standard error (it must be above 0)")]
    BadUncertaintyCell {
        path: PathBuf,
        at: table::RowRef,
        column: &'static str,
        value: f64,
    },
    /// A standard error column empty in some rows of a table and given in others.
    #[error("{path}: column `{column}` is empty in {at} but given in other rows; give it in every row or in none (a fit is weighted throughout or not at all)")]
    MixedUncertaintyRows {
        path: PathBuf,
        at: table::RowRef,
        column: &'static str,
    },
    /// A cell is not a number (or a required cell is empty).
    #[error("{path}: row {row} (line {line}), column `{column}`: {value:?} is not a number")]
    BadCell {
        path: PathBuf,
        row: usize,
        line: u64,
        column: &'static str,
        value: String,
    },
    /// A cell is NaN or infinite.
    #[error("{path}: row {row} (line {line}), column `{column}`: {value:?} is not finite")]
    NonFiniteCell {
        path: PathBuf,
        row: usize,
        line: u64,
        column: &'static str,
        value: String,
    },
    /// An input value (not from a file) is NaN or infinite; `index` counts from 0, the message
    /// from 1.
    #[error("point {} of the fit's input: `{field}` is not finite", .index + 1)]
    NonFiniteInput { index: usize, field: &'static str },
    /// An uncertainty is zero, negative or not finite; `index` counts from 0, the message
    /// from 1.
    #[error("point {} of the fit's input: `{field}` = {value} must be a positive, finite uncertainty", .index + 1)]
    InvalidUncertainty {
        index: usize,
        field: &'static str,
        value: f64,
    },
    /// Some points carry an uncertainty and others do not.
    #[error("`{field}` is given for some points but not all: weight all or none")]
    MixedUncertainties { field: &'static str },
    /// Not enough data for the parameters (χ²_red needs at least one degree of freedom).
    #[error("{points} data points for {parameters} parameters: need more points than parameters")]
    TooFewPoints { points: usize, parameters: usize },
    /// A fixed argument is out of range.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// The optimiser did not report convergence.
    #[error("{solver} did not converge: {reason}")]
    NotConverged { solver: String, reason: String },
    /// JᵀWJ cannot be inverted: the parameters are not identifiable from these data.
    #[error("normal matrix J^T W J is singular: parameters not identifiable from these data")]
    Singular,
    /// A fit output is NaN or infinite.
    #[error("fit produced a non-finite {what}")]
    NonFiniteResult { what: &'static str },
    /// Too many bootstrap refits failed.
    #[error("{failed} of {total} bootstrap refits failed (last: {last})")]
    BootstrapFailed {
        failed: usize,
        total: usize,
        last: String,
    },
    /// JSON serialisation failed.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
}

/// Per-angle ensemble statistics: means, and standard errors of the means where known.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AnglePoint {
    /// Ψ1 = tan γ.
    pub psi1: f64,
    /// Mean e.
    pub e: f64,
    /// Standard error of the mean e.
    pub e_err: Option<f64>,
    /// Mean μ.
    pub mu: f64,
    /// Standard error of the mean μ.
    pub mu_err: Option<f64>,
}

/// One disk's result at one angle (input of the bootstrap).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiskSample {
    /// The disk's seed: the unit the bootstrap resamples (a disk keeps all its angles).
    pub seed: u64,
    /// Ψ1 = tan γ.
    pub psi1: f64,
    /// e of this disk.
    pub e: f64,
    /// μ of this disk.
    pub mu: f64,
}

/// A fitted value and its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Best-fit value.
    pub value: f64,
    /// Standard error from (JᵀWJ)⁻¹ (× χ²_red when unweighted).
    pub stderr: f64,
}

/// Distribution of one parameter over bootstrap refits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BootstrapSummary {
    /// Mean over refits.
    pub mean: f64,
    /// Standard deviation over refits (n − 1).
    pub sd: f64,
    /// 16th percentile.
    pub p16: f64,
    /// 84th percentile.
    pub p84: f64,
}

/// Bootstrap of [`fit_mu`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MuBootstrap {
    /// Requested refits.
    pub n_boot: usize,
    /// ChaCha8 seed.
    pub seed: u64,
    /// Refits that failed (excluded).
    pub n_failed: usize,
    /// η0ρR over refits.
    pub eta0_rho_r: BootstrapSummary,
    /// β over refits.
    pub beta: BootstrapSummary,
}

/// Bootstrap of [`fit_e_alpha`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EBootstrap {
    /// Requested refits.
    pub n_boot: usize,
    /// ChaCha8 seed.
    pub seed: u64,
    /// Refits that failed (excluded).
    pub n_failed: usize,
    /// e_α over refits.
    pub e_alpha: BootstrapSummary,
    /// |x_c−x_a|/R over refits, when fitted.
    pub xc_xa: Option<BootstrapSummary>,
}

/// Result of the eq. (11) fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MuFit {
    /// η0ρR.
    pub eta0_rho_r: Estimate,
    /// β.
    pub beta: Estimate,
    /// χ²/dof (with unit weights: the residual variance).
    pub chi2_reduced: f64,
    /// Degrees of freedom, points − 2.
    pub dof: usize,
    /// Number of angles fitted.
    pub n_points: usize,
    /// Whether mu_err weighted the fit.
    pub weighted: bool,
    /// |v(0)|/c used in eq. (11).
    pub v0_over_c: f64,
    /// Solver that produced the answer.
    pub solver: String,
    /// argmin's termination reason.
    pub termination: String,
    /// Iterations of that solver.
    pub iterations: u64,
    /// Bootstrap, if run.
    pub bootstrap: Option<MuBootstrap>,
}

/// Result of the eqs. (4)–(9) fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EFit {
    /// e_α.
    pub e_alpha: Estimate,
    /// |x_c−x_a|/R, when fitted.
    pub xc_xa: Option<Estimate>,
    /// |x_c−x_a|/R used (fitted value, or the paper's 0.55 when fixed).
    pub xc_xa_used: f64,
    /// Poisson ratio used in eq. (4).
    pub nu: f64,
    /// Sign of eq. (5).
    pub sign: TanAlphaSign,
    /// χ²/dof (with unit weights: the residual variance).
    pub chi2_reduced: f64,
    /// Degrees of freedom.
    pub dof: usize,
    /// Number of angles fitted.
    pub n_points: usize,
    /// Whether e_err weighted the fit.
    pub weighted: bool,
    /// Solver that produced the answer.
    pub solver: String,
    /// argmin's termination reason.
    pub termination: String,
    /// Iterations of that solver.
    pub iterations: u64,
    /// Bootstrap, if run.
    pub bootstrap: Option<EBootstrap>,
}

/// Which optimiser to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Method {
    /// Gauss–Newton with line search, Nelder–Mead if that fails.
    #[default]
    Auto,
    /// Gauss–Newton with line search only.
    GaussNewton,
    /// Nelder–Mead only.
    NelderMead,
}

/// Fit options.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FitOptions {
    /// Optimiser.
    pub method: Method,
}

// ---------------------------------------------------------------------------------------------
// Input checks
// ---------------------------------------------------------------------------------------------

fn check_points(points: &[AnglePoint], parameters: usize) -> Result<(), FitError> {
    if points.len() <= parameters {
        return Err(FitError::TooFewPoints {
            points: points.len(),
            parameters,
        });
    }
    for (index, p) in points.iter().enumerate() {
        for (field, v) in [("psi1", p.psi1), ("e", p.e), ("mu", p.mu)] {
            if !v.is_finite() {
                return Err(FitError::NonFiniteInput { index, field });
            }
        }
    }
    Ok(())
}

/// σ_i from one error column: all given → (σ, true); none → (1, false); mixed → error.
fn sigmas(
    points: &[AnglePoint],
    field: &'static str,
    get: impl Fn(&AnglePoint) -> Option<f64>,
) -> Result<(Vec<f64>, bool), FitError> {
    let given = points.iter().filter(|p| get(p).is_some()).count();
    if given == 0 {
        return Ok((vec![1.0; points.len()], false));
    }
    if given != points.len() {
        return Err(FitError::MixedUncertainties { field });
    }
    let mut s = Vec::with_capacity(points.len());
    for (index, p) in points.iter().enumerate() {
        let v = get(p).unwrap_or(f64::NAN);
        if !(v.is_finite() && v > 0.0) {
            return Err(FitError::InvalidUncertainty {
                index,
                field,
                value: v,
            });
        }
        s.push(v);
    }
    Ok((s, true))
}

fn check_v0(v0_over_c: f64) -> Result<(), FitError> {
    if v0_over_c.is_finite() && v0_over_c > 0.0 && v0_over_c < theory::CONTACT_TIME_LOG_FACTOR {
        Ok(())
    } else {
        Err(FitError::InvalidArgument(format!(
            "|v(0)|/c = {v0_over_c} must lie in (0, 4) for ln(4c/v) > 0"
        )))
    }
}

// ---------------------------------------------------------------------------------------------
// Fits
// ---------------------------------------------------------------------------------------------

/// Weighted least squares of eq. (11) to μ(Ψ1), e at each angle from the data point.
/// Weights 1/mu_err² if every point has mu_err, unit weights (stderr × √χ²_red) if none has.
///
/// Errors: fewer than 3 points, non-finite input, mixed or non-positive mu_err, |v(0)|/c outside
/// (0, 4), no convergence, singular normal matrix, non-finite output.
pub fn fit_mu(points: &[AnglePoint], v0_over_c: f64) -> Result<MuFit, FitError> {
    fit_mu_with(points, v0_over_c, &FitOptions::default())
}

/// [`fit_mu`] with a chosen optimiser.
pub fn fit_mu_with(
    points: &[AnglePoint],
    v0_over_c: f64,
    opts: &FitOptions,
) -> Result<MuFit, FitError> {
    check_points(points, 2)?;
    check_v0(v0_over_c)?;
    let (sigma, weighted) = sigmas(points, "mu_err", |p| p.mu_err)?;
    let lsq = Lsq {
        model: Model::Mu {
            psi1: points.iter().map(|p| p.psi1).collect(),
            e: points.iter().map(|p| p.e).collect(),
            v0: v0_over_c,
        },
        y: points.iter().map(|p| p.mu).collect(),
        sigma,
    };
    // Start: β from the paper, η0ρR by linear least squares at that β (μ is linear in η0ρR).
    let (mut sgy, mut sgg) = (0.0, 0.0);
    for (i, p) in points.iter().enumerate() {
        let g = theory::asperity_friction(p.psi1, p.e, 1.0, BETA_PAPER, v0_over_c) / lsq.sigma[i];
        sgy += g * p.mu / lsq.sigma[i];
        sgg += g * g;
    }
    let eta0 = sgy / sgg;
    let eta0 = if eta0.is_finite() && eta0 > 0.0 {
        eta0
    } else {
        ETA0_RHO_R_PAPER
    };
    let s = solve(&lsq, &[eta0, BETA_PAPER], weighted, opts)?;
    Ok(MuFit {
        eta0_rho_r: Estimate {
            value: s.param[0],
            stderr: s.stderr[0],
        },
        beta: Estimate {
            value: s.param[1],
            stderr: s.stderr[1],
        },
        chi2_reduced: s.chi2_reduced,
        dof: s.dof,
        n_points: points.len(),
        weighted,
        v0_over_c,
        solver: s.solver,
        termination: s.termination,
        iterations: s.iterations,
        bootstrap: None,
    })
}

/// Weighted least squares of eqs. (4)–(9) (printed eq. (9)) to e(Ψ1), μ at each angle from the
/// data point. Fits e_α, and |x_c−x_a|/R too when `fit_xc` (else it is fixed at the paper's
/// 0.55). Weights from e_err as in [`fit_mu`].
pub fn fit_e_alpha(
    points: &[AnglePoint],
    nu: f64,
    sign: TanAlphaSign,
    fit_xc: bool,
) -> Result<EFit, FitError> {
    fit_e_alpha_with(points, nu, sign, fit_xc, &FitOptions::default())
}

/// [`fit_e_alpha`] with a chosen optimiser.
pub fn fit_e_alpha_with(
    points: &[AnglePoint],
    nu: f64,
    sign: TanAlphaSign,
    fit_xc: bool,
    opts: &FitOptions,
) -> Result<EFit, FitError> {
    let n_par = if fit_xc { 2 } else { 1 };
    check_points(points, n_par)?;
    if !(nu.is_finite() && (0.0..0.5).contains(&nu)) {
        return Err(FitError::InvalidArgument(format!(
            "Poisson ratio {nu} must lie in [0, 1/2)"
        )));
    }
    let (sigma, weighted) = sigmas(points, "e_err", |p| p.e_err)?;
    let psi1: Vec<f64> = points.iter().map(|p| p.psi1).collect();
    let mu: Vec<f64> = points.iter().map(|p| p.mu).collect();
    let lsq = Lsq {
        model: Model::E {
            psi1,
            mu,
            nu,
            sign,
            xc_fixed: if fit_xc { None } else { Some(XC_XA_PAPER) },
        },
        y: points.iter().map(|p| p.e).collect(),
        sigma,
    };
    // Start: e is linear in e_α, e = a + b e_α; solve it at the paper's x.
    let (mut sby, mut sbb) = (0.0, 0.0);
    for (i, p) in points.iter().enumerate() {
        let a = theory::theory_restitution(p.psi1, p.mu, nu, 0.0, XC_XA_PAPER, sign);
        let b = theory_restitution_d_e_alpha(p.psi1, p.mu, nu, XC_XA_PAPER, sign);
        let w = 1.0 / (lsq.sigma[i] * lsq.sigma[i]);
        sby += w * b * (p.e - a);
        sbb += w * b * b;
    }
    let ea0 = sby / sbb;
    let ea0 = if ea0.is_finite() {
        ea0
    } else {
        theory::E_ALPHA_PAPER
    };
    let x0 = if fit_xc {
        vec![ea0, XC_XA_PAPER]
    } else {
        vec![ea0]
    };
    let s = solve(&lsq, &x0, weighted, opts)?;
    let xc_xa = fit_xc.then(|| Estimate {
        value: s.param[1],
        stderr: s.stderr[1],
    });
    Ok(EFit {
        e_alpha: Estimate {
            value: s.param[0],
            stderr: s.stderr[0],
        },
        xc_xa,
        xc_xa_used: xc_xa.map_or(XC_XA_PAPER, |x| x.value),
        nu,
        sign,
        chi2_reduced: s.chi2_reduced,
        dof: s.dof,
        n_points: points.len(),
        weighted,
        solver: s.solver,
        termination: s.termination,
        iterations: s.iterations,
        bootstrap: None,
    })
}
