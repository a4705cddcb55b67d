//! Weighted least-squares fits of the phenomenological theory to per-angle simulation data,
//! Kuninaka & Hayakawa, PRL 93, 154301 (2004).
//!
//! * [`fit_mu`]: eq. (11), μ(Ψ1; η0ρR, β) with e taken from each data point, |v(0)|/c given;
//!   minimises χ² = Σ_i [(μ_model,i − μ_i)/σ_i]².
//! * [`fit_e_alpha`]: eqs. (4)–(9), e(Ψ1; e_α[, |x_c−x_a|/R]) with μ taken from each data point.
//! * [`bootstrap_mu`], [`bootstrap_e_alpha`]: resample disks within each angle, refit.
//!
//! Solver: argmin's Gauss–Newton with a backtracking (Armijo) line search; Nelder–Mead as the
//! fallback. A fit counts only when argmin reports `SolverConverged` *and* the remaining
//! Gauss–Newton step is a small fraction of a standard error. Covariance: Cov = (JᵀWJ)⁻¹ with
//! W = diag(1/σ_i²); with no errors given, σ_i = 1 and Cov is multiplied by χ²_red (so stderr
//! scales with √χ²_red). argmin 0.11 has no Levenberg–Marquardt, and its Vec backend has no
//! matrix inverse, so the Jacobian is a small private dense matrix type here.

use crate::theory::{self, CurveRow, TanAlphaSign, BETA_PAPER, ETA0_RHO_R_PAPER, XC_XA_PAPER};
use argmin::core::{CostFunction, Executor, Jacobian, Operator, State, TerminationReason};
use argmin::solver::gaussnewton::GaussNewtonLS;
use argmin::solver::linesearch::condition::ArmijoCondition;
use argmin::solver::linesearch::BacktrackingLineSearch;
use argmin::solver::neldermead::NelderMead;
use argmin_math::{ArgminDot, ArgminInv, ArgminTranspose};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use statrs::statistics::{Data, OrderStatistics};
use std::path::{Path, PathBuf};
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
    /// The CSV reader failed outside a specific data row (e.g. the header).
    #[error("{path}: CSV error: {source}")]
    Csv { path: PathBuf, source: csv::Error },
    /// The CSV reader failed on a data row (e.g. wrong number of fields).
    #[error("{path}: row {row}: CSV error: {source}")]
    CsvRow {
        path: PathBuf,
        row: usize,
        source: csv::Error,
    },
    /// A required column is absent from the header.
    #[error("{path}: missing column `{column}` in the header")]
    MissingColumn { path: PathBuf, column: &'static str },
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
    /// An input value (not from a file) is NaN or infinite.
    #[error("point {index}: `{field}` is not finite")]
    NonFiniteInput { index: usize, field: &'static str },
    /// An uncertainty is zero, negative or not finite.
    #[error("point {index}: `{field}` = {value} must be a positive, finite uncertainty")]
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
// Analytic derivatives
// ---------------------------------------------------------------------------------------------

/// ∂μ/∂(η0ρR) and ∂μ/∂β of eq. (11): μ = η0ρR·g(Ψ1; β), so ∂μ/∂η0ρR = g and
/// ∂μ/∂β = −μ Ψ1²/(1 + βΨ1²).
pub fn toy_friction_gradient(
    psi1: f64,
    e: f64,
    eta0_rho_r: f64,
    beta: f64,
    v0_over_c: f64,
) -> [f64; 2] {
    let g = theory::toy_friction(psi1, e, 1.0, beta, v0_over_c);
    let p2 = psi1 * psi1;
    [g, -eta0_rho_r * g * p2 / (1.0 + beta * p2)]
}

/// ∂e/∂e_α of eqs. (4)–(9) (printed eq. (9)); e is linear in e_α:
/// ∂e/∂e_α = (1 − 3 μ_α tan α)/(1 − Ψ1^α tan α).
pub fn theory_restitution_d_e_alpha(
    psi1: f64,
    mu: f64,
    nu: f64,
    xc_xa_over_r: f64,
    sign: TanAlphaSign,
) -> f64 {
    let ta = theory::tan_alpha(theory::theta(nu, mu), xc_xa_over_r, sign);
    let p1a = theory::psi1_alpha(psi1, ta);
    let mua = theory::mu_alpha(mu, ta);
    (1.0 - theory::WALTON_FACTOR_DISK * mua * ta) / (1.0 - p1a * ta)
}

// ---------------------------------------------------------------------------------------------
// Dense matrix for argmin's Gauss–Newton (the Vec backend has no inverse)
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq)]
struct Matrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl Matrix {
    fn zeros(rows: usize, cols: usize) -> Matrix {
        Matrix {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }
    fn at(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.cols + j]
    }
    fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data[i * self.cols + j] = v;
    }
}

impl ArgminTranspose<Matrix> for Matrix {
    fn t(self) -> Matrix {
        let mut out = Matrix::zeros(self.cols, self.rows);
        for i in 0..self.rows {
            for j in 0..self.cols {
                out.set(j, i, self.at(i, j));
            }
        }
        out
    }
}

impl ArgminDot<Matrix, Matrix> for Matrix {
    fn dot(&self, other: &Matrix) -> Matrix {
        assert_eq!(self.cols, other.rows, "matrix product: shapes do not match");
        let mut out = Matrix::zeros(self.rows, other.cols);
        for i in 0..self.rows {
            for j in 0..other.cols {
                let s: f64 = (0..self.cols).map(|k| self.at(i, k) * other.at(k, j)).sum();
                out.set(i, j, s);
            }
        }
        out
    }
}

impl ArgminDot<Vec<f64>, Vec<f64>> for Matrix {
    fn dot(&self, v: &Vec<f64>) -> Vec<f64> {
        assert_eq!(
            self.cols,
            v.len(),
            "matrix-vector product: shapes do not match"
        );
        (0..self.rows)
            .map(|i| (0..self.cols).map(|k| self.at(i, k) * v[k]).sum())
            .collect()
    }
}

impl ArgminInv<Matrix> for Matrix {
    /// Gauss–Jordan elimination with partial pivoting.
    fn inv(&self) -> Result<Matrix, argmin_math::Error> {
        let n = self.rows;
        assert_eq!(n, self.cols, "inverse of a non-square matrix");
        let scale = self.data.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if scale == 0.0 || !scale.is_finite() {
            return Err(argmin_math::Error::msg("singular matrix"));
        }
        let mut a = self.clone();
        let mut inv = Matrix::zeros(n, n);
        for i in 0..n {
            inv.set(i, i, 1.0);
        }
        for col in 0..n {
            let piv = (col..n)
                .max_by(|&x, &y| a.at(x, col).abs().total_cmp(&a.at(y, col).abs()))
                .unwrap_or(col);
            if a.at(piv, col).abs() <= SINGULAR_PIVOT_REL * scale {
                return Err(argmin_math::Error::msg("singular matrix"));
            }
            for j in 0..n {
                a.data.swap(col * n + j, piv * n + j);
                inv.data.swap(col * n + j, piv * n + j);
            }
            let d = a.at(col, col);
            for j in 0..n {
                a.set(col, j, a.at(col, j) / d);
                inv.set(col, j, inv.at(col, j) / d);
            }
            for r in 0..n {
                if r != col {
                    let f = a.at(r, col);
                    if f != 0.0 {
                        for j in 0..n {
                            a.set(r, j, a.at(r, j) - f * a.at(col, j));
                            inv.set(r, j, inv.at(r, j) - f * inv.at(col, j));
                        }
                    }
                }
            }
        }
        Ok(inv)
    }
}

// ---------------------------------------------------------------------------------------------
// Least-squares problems
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Clone)]
enum Model {
    /// Eq. (11); parameters [η0ρR, β].
    Mu {
        psi1: Vec<f64>,
        e: Vec<f64>,
        v0: f64,
    },
    /// Eqs. (4)–(9); parameters [e_α] (x fixed) or [e_α, x].
    E {
        psi1: Vec<f64>,
        mu: Vec<f64>,
        nu: f64,
        sign: TanAlphaSign,
        xc_fixed: Option<f64>,
    },
}

impl Model {
    fn n_params(&self) -> usize {
        match self {
            Model::Mu { .. } => 2,
            Model::E { xc_fixed, .. } => {
                if xc_fixed.is_some() {
                    1
                } else {
                    2
                }
            }
        }
    }

    fn predict(&self, p: &[f64]) -> Vec<f64> {
        match self {
            Model::Mu { psi1, e, v0 } => psi1
                .iter()
                .zip(e)
                .map(|(&x, &e)| theory::toy_friction(x, e, p[0], p[1], *v0))
                .collect(),
            Model::E {
                psi1,
                mu,
                nu,
                sign,
                xc_fixed,
            } => {
                let xc = xc_fixed.unwrap_or_else(|| p[1]);
                psi1.iter()
                    .zip(mu)
                    .map(|(&x, &m)| theory::theory_restitution(x, m, *nu, p[0], xc, *sign))
                    .collect()
            }
        }
    }

    /// Model derivatives, rows = points, columns = parameters.
    fn jacobian(&self, p: &[f64]) -> Matrix {
        let n = match self {
            Model::Mu { psi1, .. } | Model::E { psi1, .. } => psi1.len(),
        };
        let mut j = Matrix::zeros(n, self.n_params());
        match self {
            Model::Mu { psi1, e, v0 } => {
                for i in 0..n {
                    let g = toy_friction_gradient(psi1[i], e[i], p[0], p[1], *v0);
                    j.set(i, 0, g[0]);
                    j.set(i, 1, g[1]);
                }
            }
            Model::E {
                psi1,
                mu,
                nu,
                sign,
                xc_fixed,
            } => {
                let xc = xc_fixed.unwrap_or_else(|| p[1]);
                for i in 0..n {
                    j.set(
                        i,
                        0,
                        theory_restitution_d_e_alpha(psi1[i], mu[i], *nu, xc, *sign),
                    );
                    if xc_fixed.is_none() {
                        let f = |x: f64| {
                            theory::theory_restitution(psi1[i], mu[i], *nu, p[0], x, *sign)
                        };
                        j.set(
                            i,
                            1,
                            (f(xc + XC_FD_STEP) - f(xc - XC_FD_STEP)) / (2.0 * XC_FD_STEP),
                        );
                    }
                }
            }
        }
        j
    }
}

/// Weighted residuals r_i = (model_i − y_i)/σ_i.
#[derive(Debug, Clone)]
struct Lsq {
    model: Model,
    y: Vec<f64>,
    sigma: Vec<f64>,
}

impl Lsq {
    fn residuals(&self, p: &[f64]) -> Vec<f64> {
        self.model
            .predict(p)
            .iter()
            .zip(&self.y)
            .zip(&self.sigma)
            .map(|((m, y), s)| (m - y) / s)
            .collect()
    }
    fn weighted_jacobian(&self, p: &[f64]) -> Matrix {
        let mut j = self.model.jacobian(p);
        for i in 0..j.rows {
            for k in 0..j.cols {
                j.set(i, k, j.at(i, k) / self.sigma[i]);
            }
        }
        j
    }
}

impl Operator for Lsq {
    type Param = Vec<f64>;
    type Output = Vec<f64>;
    fn apply(&self, p: &Vec<f64>) -> Result<Vec<f64>, argmin::core::Error> {
        let r = self.residuals(p);
        if r.iter().all(|v| v.is_finite()) {
            Ok(r)
        } else {
            Err(argmin::core::Error::msg("non-finite residual"))
        }
    }
}

impl Jacobian for Lsq {
    type Param = Vec<f64>;
    type Jacobian = Matrix;
    fn jacobian(&self, p: &Vec<f64>) -> Result<Matrix, argmin::core::Error> {
        let j = self.weighted_jacobian(p);
        if j.data.iter().all(|v| v.is_finite()) {
            Ok(j)
        } else {
            Err(argmin::core::Error::msg("non-finite Jacobian"))
        }
    }
}

impl CostFunction for Lsq {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let c: f64 = self.residuals(p).iter().map(|r| r * r).sum();
        // Nelder–Mead walks away from an infinite cost; NaN would break its ordering.
        Ok(if c.is_finite() { c } else { f64::INFINITY })
    }
}

struct Solution {
    param: Vec<f64>,
    stderr: Vec<f64>,
    chi2_reduced: f64,
    dof: usize,
    solver: String,
    termination: String,
    iterations: u64,
}

fn argmin_failure(solver: &str, e: impl std::fmt::Display) -> FitError {
    FitError::NotConverged {
        solver: solver.to_string(),
        reason: e.to_string(),
    }
}

const GN_NAME: &str = "Gauss-Newton with line search";
const NM_NAME: &str = "Nelder-Mead";

fn run_gauss_newton(lsq: &Lsq, x0: &[f64]) -> Result<(Vec<f64>, String, u64), FitError> {
    let cond = ArmijoCondition::new(ARMIJO_C).map_err(|e| argmin_failure(GN_NAME, e))?;
    let solver = GaussNewtonLS::new(BacktrackingLineSearch::new(cond));
    let res = Executor::new(lsq.clone(), solver)
        .configure(|s| s.param(x0.to_vec()).max_iters(GN_MAX_ITERS))
        .run()
        .map_err(|e| argmin_failure(GN_NAME, e))?;
    let state = res.state();
    finish_run(
        GN_NAME,
        state.get_termination_reason(),
        state.get_best_param().or(state.get_param()),
        state.get_iter(),
    )
}

fn run_nelder_mead(lsq: &Lsq, x0: &[f64]) -> Result<(Vec<f64>, String, u64), FitError> {
    let mut simplex = vec![x0.to_vec()];
    for k in 0..x0.len() {
        let mut v = x0.to_vec();
        v[k] += if v[k] != 0.0 {
            NM_INITIAL_STEP * v[k].abs()
        } else {
            NM_INITIAL_STEP
        };
        simplex.push(v);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(NM_SD_TOL)
        .map_err(|e| argmin_failure(NM_NAME, e))?;
    let res = Executor::new(lsq.clone(), solver)
        .configure(|s| s.max_iters(NM_MAX_ITERS))
        .run()
        .map_err(|e| argmin_failure(NM_NAME, e))?;
    let state = res.state();
    finish_run(
        NM_NAME,
        state.get_termination_reason(),
        state.get_best_param().or(state.get_param()),
        state.get_iter(),
    )
}

fn finish_run(
    solver: &str,
    reason: Option<&TerminationReason>,
    param: Option<&Vec<f64>>,
    iterations: u64,
) -> Result<(Vec<f64>, String, u64), FitError> {
    match reason {
        Some(TerminationReason::SolverConverged) => {}
        other => {
            return Err(FitError::NotConverged {
                solver: solver.to_string(),
                reason: other.map_or("no termination reason".to_string(), |r| r.to_string()),
            })
        }
    }
    let param = param.ok_or_else(|| FitError::NotConverged {
        solver: solver.to_string(),
        reason: "no parameter in the final state".to_string(),
    })?;
    Ok((
        param.clone(),
        TerminationReason::SolverConverged.to_string(),
        iterations,
    ))
}

/// Covariance, stationarity check and χ² at the solver's answer.
fn assess(
    lsq: &Lsq,
    run: (Vec<f64>, String, u64),
    weighted: bool,
    solver: &str,
) -> Result<Solution, FitError> {
    let (param, termination, iterations) = run;
    if param.iter().any(|v| !v.is_finite()) {
        return Err(FitError::NonFiniteResult { what: "parameter" });
    }
    let r = lsq.residuals(&param);
    let jw = lsq.weighted_jacobian(&param);
    if r.iter().any(|v| !v.is_finite()) || jw.data.iter().any(|v| !v.is_finite()) {
        return Err(FitError::NonFiniteResult {
            what: "residual or Jacobian",
        });
    }
    let n = r.len();
    let p = param.len();
    let dof = n - p;
    let chi2: f64 = r.iter().map(|v| v * v).sum();
    let chi2_reduced = chi2 / dof as f64;
    let jt = jw.clone().t();
    let normal_inv = jt.dot(&jw).inv().map_err(|_| FitError::Singular)?;
    let scale = if weighted { 1.0 } else { chi2_reduced };
    let stderr: Vec<f64> = (0..p)
        .map(|k| (normal_inv.at(k, k) * scale).sqrt())
        .collect();
    let step = normal_inv.dot(&jt.dot(&r));
    for k in 0..p {
        let allowed =
            STATIONARITY_TOL_SE * stderr[k] + STATIONARITY_TOL_REL * (1.0 + param[k].abs());
        if step[k].is_nan() || step[k].abs() > allowed {
            return Err(FitError::NotConverged {
                solver: solver.to_string(),
                reason: format!(
                    "terminated, but parameter {k} is still {:.3e} from the Gauss-Newton minimum \
                     (allowed {allowed:.3e})",
                    step[k].abs()
                ),
            });
        }
    }
    if !chi2_reduced.is_finite() {
        return Err(FitError::NonFiniteResult {
            what: "chi2_reduced",
        });
    }
    if stderr.iter().any(|v| !v.is_finite()) {
        return Err(FitError::NonFiniteResult { what: "stderr" });
    }
    Ok(Solution {
        param,
        stderr,
        chi2_reduced,
        dof,
        solver: solver.to_string(),
        termination,
        iterations,
    })
}

fn solve(lsq: &Lsq, x0: &[f64], weighted: bool, opts: &FitOptions) -> Result<Solution, FitError> {
    let gn = || run_gauss_newton(lsq, x0).and_then(|r| assess(lsq, r, weighted, GN_NAME));
    let nm = || run_nelder_mead(lsq, x0).and_then(|r| assess(lsq, r, weighted, NM_NAME));
    match opts.method {
        Method::GaussNewton => gn(),
        Method::NelderMead => nm(),
        Method::Auto => match gn() {
            Ok(s) => Ok(s),
            Err(FitError::Singular) => Err(FitError::Singular),
            Err(gn_err) => nm().map_err(|nm_err| match nm_err {
                FitError::Singular => FitError::Singular,
                nm_err => FitError::NotConverged {
                    solver: format!("{GN_NAME}, then {NM_NAME}"),
                    reason: format!("{gn_err}; {nm_err}"),
                },
            }),
        },
    }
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
        let g = theory::toy_friction(p.psi1, p.e, 1.0, BETA_PAPER, v0_over_c) / lsq.sigma[i];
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

// ---------------------------------------------------------------------------------------------
// Ensembles and bootstrap
// ---------------------------------------------------------------------------------------------

fn group_samples(samples: &[DiskSample]) -> Result<Vec<Vec<DiskSample>>, FitError> {
    for (index, s) in samples.iter().enumerate() {
        for (field, v) in [("psi1", s.psi1), ("e", s.e), ("mu", s.mu)] {
            if !v.is_finite() {
                return Err(FitError::NonFiniteInput { index, field });
            }
        }
    }
    let mut sorted = samples.to_vec();
    sorted.sort_by(|a, b| a.psi1.total_cmp(&b.psi1)); // stable: disk order kept within an angle
    let mut groups: Vec<Vec<DiskSample>> = Vec::new();
    for s in sorted {
        match groups.last_mut() {
            Some(g) if (s.psi1 - g[0].psi1).abs() <= ANGLE_GROUP_TOL * (1.0 + s.psi1.abs()) => {
                g.push(s)
            }
            _ => groups.push(vec![s]),
        }
    }
    Ok(groups)
}

fn mean_sem(xs: impl Iterator<Item = f64> + Clone) -> (f64, Option<f64>) {
    let n = xs.clone().count();
    let mean = xs.clone().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, None);
    }
    let var = xs.map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
    (mean, Some((var / n as f64).sqrt()))
}

/// Per-angle means and SEMs. With `reference` (the full-sample points) the weighting follows it
/// and a resample's zero or undefined SEM is replaced by the reference SEM of that angle.
fn points_from_groups(
    groups: &[Vec<DiskSample>],
    reference: Option<&[AnglePoint]>,
) -> Vec<AnglePoint> {
    let weighted = match reference {
        Some(r) => r.iter().all(|p| p.e_err.is_some()),
        None => groups.iter().all(|g| g.len() >= 2),
    };
    groups
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let (e, e_sem) = mean_sem(g.iter().map(|s| s.e));
            let (mu, mu_sem) = mean_sem(g.iter().map(|s| s.mu));
            let pick = |sem: Option<f64>, refv: Option<f64>| -> Option<f64> {
                if !weighted {
                    return None;
                }
                match (sem, refv) {
                    (Some(s), _) if s > 0.0 => Some(s),
                    (_, Some(r)) => Some(r),
                    (s, None) => s,
                }
            };
            let r = reference.map(|r| r[i]);
            AnglePoint {
                psi1: g[0].psi1,
                e,
                e_err: pick(e_sem, r.and_then(|r| r.e_err)),
                mu,
                mu_err: pick(mu_sem, r.and_then(|r| r.mu_err)),
            }
        })
        .collect()
}

/// Per-angle means and standard errors of the mean from per-disk samples (angles grouped by Ψ1
/// within [`ANGLE_GROUP_TOL`], sorted by Ψ1). If any angle has a single disk, no errors are set
/// (the fits then use unit weights).
pub fn angle_points_from_samples(samples: &[DiskSample]) -> Result<Vec<AnglePoint>, FitError> {
    Ok(points_from_groups(&group_samples(samples)?, None))
}

fn resample(groups: &[Vec<DiskSample>], rng: &mut ChaCha8Rng) -> Vec<Vec<DiskSample>> {
    groups
        .iter()
        .map(|g| {
            (0..g.len())
                .map(|_| g[rng.random_range(0..g.len())])
                .collect()
        })
        .collect()
}

fn summarize(values: Vec<f64>) -> BootstrapSummary {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let sd = (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)).sqrt();
    let mut data = Data::new(values);
    BootstrapSummary {
        mean,
        sd,
        p16: data.quantile(BOOT_LOWER_QUANTILE),
        p84: data.quantile(BOOT_UPPER_QUANTILE),
    }
}

/// Runs `n_boot` refits on resampled groups, returns the successful parameter vectors.
fn bootstrap_runs<F>(
    groups: &[Vec<DiskSample>],
    reference: &[AnglePoint],
    n_boot: usize,
    seed: u64,
    refit: F,
) -> Result<(Vec<Vec<f64>>, usize), FitError>
where
    F: Fn(&[AnglePoint]) -> Result<Vec<f64>, FitError>,
{
    if n_boot < 2 {
        return Err(FitError::InvalidArgument(format!(
            "bootstrap needs at least 2 refits, got {n_boot}"
        )));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut ok = Vec::with_capacity(n_boot);
    let mut failed = 0;
    let mut last = String::new();
    for _ in 0..n_boot {
        let pts = points_from_groups(&resample(groups, &mut rng), Some(reference));
        match refit(&pts) {
            Ok(p) => ok.push(p),
            Err(e) => {
                failed += 1;
                last = e.to_string();
            }
        }
    }
    if failed as f64 > MAX_BOOT_FAIL_FRACTION * n_boot as f64 || ok.len() < 2 {
        return Err(FitError::BootstrapFailed {
            failed,
            total: n_boot,
            last,
        });
    }
    Ok((ok, failed))
}

/// [`fit_mu`] on the per-angle means of `samples`, plus a bootstrap: disks are resampled with
/// replacement within each angle (ChaCha8, `seed`), per-angle means and SEMs recomputed, and
/// eq. (11) refitted `n_boot` times.
pub fn bootstrap_mu(
    samples: &[DiskSample],
    v0_over_c: f64,
    n_boot: usize,
    seed: u64,
) -> Result<MuFit, FitError> {
    let groups = group_samples(samples)?;
    let points = points_from_groups(&groups, None);
    let mut fit = fit_mu(&points, v0_over_c)?;
    let (runs, n_failed) = bootstrap_runs(&groups, &points, n_boot, seed, |pts| {
        fit_mu(pts, v0_over_c).map(|f| vec![f.eta0_rho_r.value, f.beta.value])
    })?;
    fit.bootstrap = Some(MuBootstrap {
        n_boot,
        seed,
        n_failed,
        eta0_rho_r: summarize(runs.iter().map(|r| r[0]).collect()),
        beta: summarize(runs.iter().map(|r| r[1]).collect()),
    });
    Ok(fit)
}

/// [`fit_e_alpha`] on the per-angle means of `samples`, plus a bootstrap as in [`bootstrap_mu`].
pub fn bootstrap_e_alpha(
    samples: &[DiskSample],
    nu: f64,
    sign: TanAlphaSign,
    fit_xc: bool,
    n_boot: usize,
    seed: u64,
) -> Result<EFit, FitError> {
    let groups = group_samples(samples)?;
    let points = points_from_groups(&groups, None);
    let mut fit = fit_e_alpha(&points, nu, sign, fit_xc)?;
    let (runs, n_failed) = bootstrap_runs(&groups, &points, n_boot, seed, |pts| {
        fit_e_alpha(pts, nu, sign, fit_xc).map(|f| {
            let mut v = vec![f.e_alpha.value];
            v.extend(f.xc_xa.map(|x| x.value));
            v
        })
    })?;
    fit.bootstrap = Some(EBootstrap {
        n_boot,
        seed,
        n_failed,
        e_alpha: summarize(runs.iter().map(|r| r[0]).collect()),
        xc_xa: fit_xc.then(|| summarize(runs.iter().map(|r| r[1]).collect())),
    });
    Ok(fit)
}

// ---------------------------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------------------------

fn io_or_csv(path: &Path, err: csv::Error, row: Option<usize>) -> FitError {
    if err.is_io_error() {
        if let csv::ErrorKind::Io(source) = err.into_kind() {
            return FitError::Io {
                path: path.to_path_buf(),
                source,
            };
        }
        unreachable!("is_io_error() implies ErrorKind::Io");
    }
    match row {
        Some(row) => FitError::CsvRow {
            path: path.to_path_buf(),
            row,
            source: err,
        },
        None => FitError::Csv {
            path: path.to_path_buf(),
            source: err,
        },
    }
}

/// Reads per-angle points from a CSV file whose header names the columns `psi1`, `e`, `mu` and
/// optionally `e_err`, `mu_err` (any order, case-insensitive, extra columns ignored; an empty
/// error cell means "not given"). Errors name the file, the data row (1-based, header excluded),
/// the file line and the column.
pub fn read_points_csv(path: impl AsRef<Path>) -> Result<Vec<AnglePoint>, FitError> {
    let path = path.as_ref();
    let file = std::fs::File::open(path).map_err(|source| FitError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(file);
    let headers = reader
        .headers()
        .map_err(|e| io_or_csv(path, e, None))?
        .clone();
    let find = |name: &str| headers.iter().position(|h| h.eq_ignore_ascii_case(name));
    let required = |name: &'static str| {
        find(name).ok_or_else(|| FitError::MissingColumn {
            path: path.to_path_buf(),
            column: name,
        })
    };
    let (c_psi, c_e, c_mu) = (required("psi1")?, required("e")?, required("mu")?);
    let (c_e_err, c_mu_err) = (find("e_err"), find("mu_err"));

    let mut points = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let row = i + 1;
        let record = record.map_err(|e| io_or_csv(path, e, Some(row)))?;
        let line = record.position().map_or(row as u64 + 1, |p| p.line());
        let cell = |col: usize, column: &'static str| -> Result<Option<f64>, FitError> {
            let text = record.get(col).unwrap_or("");
            if text.is_empty() {
                return Ok(None);
            }
            let v: f64 = text.parse().map_err(|_| FitError::BadCell {
                path: path.to_path_buf(),
                row,
                line,
                column,
                value: text.to_string(),
            })?;
            if !v.is_finite() {
                return Err(FitError::NonFiniteCell {
                    path: path.to_path_buf(),
                    row,
                    line,
                    column,
                    value: text.to_string(),
                });
            }
            Ok(Some(v))
        };
        let needed = |col: usize, column: &'static str| -> Result<f64, FitError> {
            cell(col, column)?.ok_or_else(|| FitError::BadCell {
                path: path.to_path_buf(),
                row,
                line,
                column,
                value: String::new(),
            })
        };
        points.push(AnglePoint {
            psi1: needed(c_psi, "psi1")?,
            e: needed(c_e, "e")?,
            e_err: c_e_err.map(|c| cell(c, "e_err")).transpose()?.flatten(),
            mu: needed(c_mu, "mu")?,
            mu_err: c_mu_err.map(|c| cell(c, "mu_err")).transpose()?.flatten(),
        });
    }
    Ok(points)
}

/// Writes theory curve rows ([`CurveRow`]) as CSV with a header of the field names.
pub fn write_curves_csv(path: impl AsRef<Path>, rows: &[CurveRow]) -> Result<(), FitError> {
    let path = path.as_ref();
    let mut writer = csv::Writer::from_path(path).map_err(|e| io_or_csv(path, e, None))?;
    for (i, row) in rows.iter().enumerate() {
        writer
            .serialize(row)
            .map_err(|e| io_or_csv(path, e, Some(i + 1)))?;
    }
    writer.flush().map_err(|source| FitError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes any result (e.g. [`MuFit`], [`EFit`]) as pretty JSON.
pub fn write_json(path: impl AsRef<Path>, value: &impl Serialize) -> Result<(), FitError> {
    let path = path.as_ref();
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text).map_err(|source| FitError::Io {
        path: path.to_path_buf(),
        source,
    })
}
