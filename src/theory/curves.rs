//! The theory curves of Figs. 2 and 4: a natural cubic spline ([`CubicSpline`]) through the
//! per-angle theory points, as the paper draws its Fig. 2, and the curves of eqs. (4)–(9) and
//! eq. (11) over a Ψ1 grid ([`paper_curves`]), with the paper's or fitted parameters
//! ([`TheoryParams`]).

use crate::theory::{
    asperity_friction, theory_chain, MuAlphaForm, TanAlphaSign, TheoryError, BETA_PAPER,
    ETA0_RHO_R_PAPER, E_ALPHA_PAPER, FIXED_POINT_MAX_ITER, FIXED_POINT_TOL, NU_PAPER,
    PSI1_MAX_PAPER, V0_PAPER, XC_XA_PAPER,
};
use serde::{Deserialize, Serialize};

// ---------------------------------------------------------------------------------------------
// Natural cubic spline
// ---------------------------------------------------------------------------------------------

/// Natural cubic spline (s'' = 0 at both ends), the "cubic spline interpolation" of the paper's
/// Fig. 2 curve. On [x_i, x_{i+1}], with h_i = x_{i+1} − x_i and knot second derivatives M_i,
/// s(x) = M_i (x_{i+1}−x)³/(6h_i) + M_{i+1} (x−x_i)³/(6h_i) + (y_i − M_i h_i²/6)(x_{i+1}−x)/h_i
///        + (y_{i+1} − M_{i+1} h_i²/6)(x−x_i)/h_i,
/// and the M_i solve h_{i−1} M_{i−1} + 2(h_{i−1}+h_i) M_i + h_i M_{i+1}
/// = 6[(y_{i+1}−y_i)/h_i − (y_i−y_{i−1})/h_{i−1}] (tridiagonal, strictly diagonally dominant).
/// Outside [x_0, x_n] it continues linearly (which keeps s'' = 0 there).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CubicSpline {
    xs: Vec<f64>,
    ys: Vec<f64>,
    m: Vec<f64>,
}

impl CubicSpline {
    /// Builds the natural spline through (xs, ys). Errors: fewer than 2 points, lengths differ,
    /// non-finite values, x not strictly increasing (unsorted or duplicate).
    ///
    /// ```
    /// use restitution::theory::curves::CubicSpline;
    /// let s = CubicSpline::natural(&[0.0, 1.0, 2.0], &[0.0, 2.0, 4.0]).unwrap();
    /// assert!((s.eval(1.5) - 3.0).abs() < 1e-14);
    /// ```
    pub fn natural(xs: &[f64], ys: &[f64]) -> Result<CubicSpline, TheoryError> {
        if xs.len() != ys.len() {
            return Err(TheoryError::SplineLengthMismatch {
                xs: xs.len(),
                ys: ys.len(),
            });
        }
        let n = xs.len();
        if n < 2 {
            return Err(TheoryError::SplineTooFewPoints { n });
        }
        for i in 0..n {
            if !xs[i].is_finite() || !ys[i].is_finite() {
                return Err(TheoryError::SplineNonFinite { index: i });
            }
            if i > 0 && xs[i] <= xs[i - 1] {
                return Err(TheoryError::SplineNotIncreasing {
                    index: i,
                    prev: xs[i - 1],
                    next: xs[i],
                });
            }
        }
        let mut m = vec![0.0; n];
        if n > 2 {
            // Thomas algorithm on the interior unknowns M_1..M_{n-2}.
            let k = n - 2;
            let h: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
            let mut diag = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            for j in 0..k {
                let i = j + 1;
                diag[j] = 2.0 * (h[i - 1] + h[i]);
                rhs[j] = 6.0 * ((ys[i + 1] - ys[i]) / h[i] - (ys[i] - ys[i - 1]) / h[i - 1]);
            }
            // sub-diagonal of row j is h[j], super-diagonal is h[j+1]
            for j in 1..k {
                let w = h[j] / diag[j - 1];
                diag[j] -= w * h[j];
                rhs[j] -= w * rhs[j - 1];
            }
            m[k] = rhs[k - 1] / diag[k - 1];
            for j in (0..k - 1).rev() {
                m[j + 1] = (rhs[j] - h[j + 1] * m[j + 2]) / diag[j];
            }
        }
        Ok(CubicSpline {
            xs: xs.to_vec(),
            ys: ys.to_vec(),
            m,
        })
    }

    /// Knot abscissae.
    pub fn knots(&self) -> &[f64] {
        &self.xs
    }

    fn interval(&self, x: f64) -> usize {
        let n = self.xs.len();
        // index i with xs[i] <= x < xs[i+1], clamped to [0, n-2]
        match self.xs.partition_point(|&k| k <= x) {
            0 => 0,
            p if p >= n => n - 2,
            p => p - 1,
        }
    }

    /// s(x); linear continuation outside the knots.
    pub fn eval(&self, x: f64) -> f64 {
        let n = self.xs.len();
        if x < self.xs[0] {
            return self.ys[0] + self.derivative(self.xs[0]) * (x - self.xs[0]);
        }
        if x > self.xs[n - 1] {
            return self.ys[n - 1] + self.derivative(self.xs[n - 1]) * (x - self.xs[n - 1]);
        }
        let i = self.interval(x);
        let (x0, x1) = (self.xs[i], self.xs[i + 1]);
        let h = x1 - x0;
        let (a, b) = ((x1 - x) / h, (x - x0) / h);
        a * self.ys[i]
            + b * self.ys[i + 1]
            + ((a * a * a - a) * self.m[i] + (b * b * b - b) * self.m[i + 1]) * h * h / 6.0
    }

    /// s'(x); constant outside the knots.
    pub fn derivative(&self, x: f64) -> f64 {
        let n = self.xs.len();
        let xc = x.clamp(self.xs[0], self.xs[n - 1]);
        let i = self.interval(xc);
        let (x0, x1) = (self.xs[i], self.xs[i + 1]);
        let h = x1 - x0;
        let (a, b) = ((x1 - xc) / h, (xc - x0) / h);
        (self.ys[i + 1] - self.ys[i]) / h
            + ((1.0 - 3.0 * a * a) * self.m[i] + (3.0 * b * b - 1.0) * self.m[i + 1]) * h / 6.0
    }

    /// s''(x); zero at and outside the end knots.
    pub fn second_derivative(&self, x: f64) -> f64 {
        let n = self.xs.len();
        if x <= self.xs[0] || x >= self.xs[n - 1] {
            return 0.0;
        }
        let i = self.interval(x);
        let (x0, x1) = (self.xs[i], self.xs[i + 1]);
        let h = x1 - x0;
        ((x1 - x) * self.m[i] + (x - x0) * self.m[i + 1]) / h
    }
}

// ---------------------------------------------------------------------------------------------
// Curves for Figs. 2 and 4
// ---------------------------------------------------------------------------------------------

/// Parameters of the two theory curves (eqs. (4)–(9) and eq. (11)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TheoryParams {
    /// e_α of eqs. (6), (8).
    pub e_alpha: f64,
    /// Poisson's ratio in eq. (4).
    pub nu: f64,
    /// |x_c − x_a|/R in eq. (5).
    pub xc_xa_over_r: f64,
    /// Sign of eq. (5).
    pub sign: TanAlphaSign,
    /// Closed form of μ_α.
    pub mu_alpha_form: MuAlphaForm,
    /// η0ρR of eq. (11).
    pub eta0_rho_r: f64,
    /// β of eq. (11).
    pub beta: f64,
    /// |v(0)|/c of eq. (11).
    pub v0_over_c: f64,
}

impl TheoryParams {
    /// The paper's values with the chosen sign of eq. (5) and the printed eq. (9).
    pub fn paper(sign: TanAlphaSign) -> TheoryParams {
        TheoryParams {
            e_alpha: E_ALPHA_PAPER,
            nu: NU_PAPER,
            xc_xa_over_r: XC_XA_PAPER,
            sign,
            mu_alpha_form: MuAlphaForm::AsPrinted,
            eta0_rho_r: ETA0_RHO_R_PAPER,
            beta: BETA_PAPER,
            v0_over_c: V0_PAPER,
        }
    }

    /// e of eqs. (4)–(9) at Ψ1 with the given μ.
    pub fn restitution(&self, psi1: f64, mu: f64) -> f64 {
        theory_chain(
            psi1,
            mu,
            self.nu,
            self.e_alpha,
            self.xc_xa_over_r,
            self.sign,
            self.mu_alpha_form,
        )
        .e
    }

    /// μ of eq. (11) at Ψ1 with the given e.
    pub fn friction(&self, psi1: f64, e: f64) -> f64 {
        asperity_friction(psi1, e, self.eta0_rho_r, self.beta, self.v0_over_c)
    }
}

/// One row of the theory curves: e_theory from eqs. (4)–(9) fed with `mu_input`, and
/// mu_theory from eq. (11) fed with `e_input`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CurveRow {
    /// Ψ1 = tan γ.
    pub psi1: f64,
    /// μ used in eqs. (4)–(9) (from data or from eq. (11)).
    pub mu_input: f64,
    /// e used in eq. (11) (from data).
    pub e_input: f64,
    /// tan α of eq. (5).
    pub tan_alpha: f64,
    /// e of eqs. (4)–(9) (Fig. 2 solid line).
    pub e_theory: f64,
    /// μ of eq. (11) (Fig. 4 solid line).
    pub mu_theory: f64,
}

/// Uniform Ψ1 grid of `n` points from 0 to [`PSI1_MAX_PAPER`] (n < 2 gives `vec![0.0]`).
pub fn psi1_grid(n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![0.0];
    }
    (0..n)
        .map(|i| PSI1_MAX_PAPER * i as f64 / (n - 1) as f64)
        .collect()
}

/// Rows (Ψ1, e_theory, μ_theory) for Figs. 2 and 4. Both inputs are explicit: `mu_at(Ψ1)` is the
/// μ fed to eqs. (4)–(9) (simulation data, a spline through it, or eq. (11)); `e_at(Ψ1)` is the e
/// fed to eq. (11) (simulation data). Errors if any value is not finite.
pub fn paper_curves(
    psi_grid: &[f64],
    mu_at: impl Fn(f64) -> f64,
    e_at: impl Fn(f64) -> f64,
    params: &TheoryParams,
) -> Result<Vec<CurveRow>, TheoryError> {
    psi_grid
        .iter()
        .map(|&psi1| {
            let mu_input = mu_at(psi1);
            let e_input = e_at(psi1);
            let chain = theory_chain(
                psi1,
                mu_input,
                params.nu,
                params.e_alpha,
                params.xc_xa_over_r,
                params.sign,
                params.mu_alpha_form,
            );
            let row = CurveRow {
                psi1,
                mu_input,
                e_input,
                tan_alpha: chain.tan_alpha,
                e_theory: chain.e,
                mu_theory: params.friction(psi1, e_input),
            };
            for (what, v) in [
                ("mu input", row.mu_input),
                ("e input", row.e_input),
                ("e of eqs. (4)-(9)", row.e_theory),
                ("mu of eq. (11)", row.mu_theory),
            ] {
                if !v.is_finite() {
                    return Err(TheoryError::NonFinite { what, psi1 });
                }
            }
            Ok(row)
        })
        .collect()
}

/// The paper's Fig. 2 procedure: e of eqs. (4)–(9) at each measured Ψ1 with the measured μ,
/// then a natural cubic spline through those points.
pub fn theory_e_spline(
    psi1: &[f64],
    mu: &[f64],
    params: &TheoryParams,
) -> Result<CubicSpline, TheoryError> {
    if psi1.len() != mu.len() {
        return Err(TheoryError::SplineLengthMismatch {
            xs: psi1.len(),
            ys: mu.len(),
        });
    }
    let e: Vec<f64> = psi1
        .iter()
        .zip(mu)
        .map(|(&p, &m)| params.restitution(p, m))
        .collect();
    CubicSpline::natural(psi1, &e)
}

/// Theory with no simulation input: e and μ at Ψ1 solving e = e(Ψ1, μ) of eqs. (4)–(9) and
/// μ = μ(Ψ1, e) of eq. (11) together (fixed-point iteration from e = e_α).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClosedLoop {
    /// Restitution.
    pub e: f64,
    /// Friction ratio.
    pub mu: f64,
    /// Iterations used.
    pub iterations: usize,
}

/// Solves the closed loop of eqs. (4)–(9) and (11) at one Ψ1 (see [`ClosedLoop`]).
pub fn closed_loop_restitution(
    psi1: f64,
    params: &TheoryParams,
) -> Result<ClosedLoop, TheoryError> {
    let mut e = params.e_alpha;
    for it in 1..=FIXED_POINT_MAX_ITER {
        let mu = params.friction(psi1, e);
        let e_new = params.restitution(psi1, mu);
        if !e_new.is_finite() || !mu.is_finite() {
            return Err(TheoryError::NonFinite {
                what: "closed-loop e",
                psi1,
            });
        }
        if (e_new - e).abs() <= FIXED_POINT_TOL {
            return Ok(ClosedLoop {
                e: e_new,
                mu: params.friction(psi1, e_new),
                iterations: it,
            });
        }
        e = e_new;
    }
    Err(TheoryError::FixedPointNotReached {
        psi1,
        iterations: FIXED_POINT_MAX_ITER,
    })
}
