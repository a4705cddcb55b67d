//! The ledger of the paper's claims (C1–C16 of `paper/claims.toml`, compiled in) and the types a
//! verdict is made of: each claim's rule is judged in [`crate::claims::judge`] on the products of
//! the other stages ([`ClaimInputs`]: per-angle ensemble statistics of each sweep
//! ([`AngleStats`]), the elastic constants and the integrator orders of the validation suite, the
//! fits of the theory). A claim whose input is missing, or whose sample cannot decide, is
//! [`Verdict::Inconclusive`] with the reason.

use crate::stats::Stat;
use serde::{Deserialize, Serialize};

/// The ledger, compiled in so that the binary needs no file to judge.
pub const CLAIMS_TOML: &str = include_str!("../../paper/claims.toml");

/// Standard errors a mean must clear to count as above (or below) a bound: one-sided 2.3%.
pub const SIGNIFICANCE_SE: f64 = 2.0;
/// Combined standard errors within which a measured constant counts as the paper's (C1, C2).
pub const AGREEMENT_SE: f64 = 3.0;

/// One entry of `paper/claims.toml`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Claim {
    pub id: String,
    pub statement: String,
    pub paper_value: toml::Value,
    #[serde(default)]
    pub paper_uncertainty: Option<f64>,
    pub location: String,
    pub command: String,
    pub rule: String,
    pub reason: String,
}

#[derive(Deserialize)]
struct Ledger {
    claim: Vec<Claim>,
}

/// The claims of the ledger, in order.
pub fn claims() -> Vec<Claim> {
    let ledger: Ledger = toml::from_str(CLAIMS_TOML).expect("paper/claims.toml is valid TOML");
    ledger.claim
}

/// What the evidence says about a claim.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    Reproduced,
    NotReproduced,
    Inconclusive,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Reproduced => "reproduced",
            Self::NotReproduced => "not reproduced",
            Self::Inconclusive => "inconclusive",
        })
    }
}

/// A judged claim.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ClaimResult {
    pub id: String,
    pub statement: String,
    pub paper: String,
    pub ours: String,
    pub verdict: Verdict,
    pub reason: String,
}

/// Ensemble statistics at one angle of one sweep.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct AngleStats {
    pub psi1: f64,
    /// Impacts that ended normally.
    pub n: usize,
    pub e_mean: f64,
    pub e_sd: f64,
    pub mu_mean: f64,
    pub mu_sd: f64,
    /// Mean of |ω| (c/R).
    pub omega_abs_mean: f64,
    pub tau_c_mean: f64,
    /// Mean rear extent x_c - x_a of the contact at maximum compression (R).
    pub xc_xa_mean: Option<f64>,
    pub energy_error_max: f64,
}

impl AngleStats {
    pub fn e_sem(&self) -> f64 {
        self.e_sd / (self.n as f64).sqrt()
    }
    pub fn mu_sem(&self) -> f64 {
        self.mu_sd / (self.n as f64).sqrt()
    }
}

/// A measured constant: mean, standard deviation over lattices, and their number.
pub type Measured = Stat;

/// Everything the verdicts need; `None` where the stage has not been run.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ClaimInputs {
    /// ν (free edges, small strain).
    pub poisson_ratio: Option<Measured>,
    /// E in m c²/R² under the default reading (free edges, small strain).
    pub youngs_modulus_default_reading: Option<Measured>,
    pub order_fourth: Option<f64>,
    pub order_verlet: Option<f64>,
    pub main: Option<Vec<AngleStats>>,
    pub hard_wall: Option<Vec<AngleStats>>,
    pub fixed_vn: Option<Vec<AngleStats>>,
    pub slow: Option<Vec<AngleStats>>,
    pub small: Option<Vec<AngleStats>>,
    pub smooth: Option<Vec<AngleStats>>,
    /// Refitted (η0ρR, β) with standard errors, main run and small system.
    pub mu_fit_main: Option<[(f64, f64); 2]>,
    pub mu_fit_small: Option<[(f64, f64); 2]>,
    /// |v(0)|/c of the main run (eq. 11).
    pub speed: f64,
}
