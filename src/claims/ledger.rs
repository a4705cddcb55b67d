//! The ledger of the paper's claims (C1–C16 of `paper/claims.toml`, compiled in) and the types a
//! verdict is made of: each claim's rule is judged in [`crate::claims::judge`] on the products of
//! the other stages ([`ClaimInputs`]: per-angle ensemble statistics of each sweep
//! ([`AngleStats`]), the typed validation report (elastic constants, integrator orders, energy
//! errors), the fits of the theory). Every number a rule uses is in the entry's `numbers` table;
//! the judge reads it there, typed. A claim whose input is missing, or whose sample cannot
//! decide, is [`Verdict::Inconclusive`] with the reason.

use crate::stats::Stat;
use crate::validation::validate::ValidationReport;
use serde::{Deserialize, Serialize};

/// The ledger, compiled in so that the binary needs no file to judge.
pub const CLAIMS_TOML: &str = include_str!("../../paper/claims.toml");

/// A ledger that cannot be read, or a claim whose rule cannot be applied as written.
#[derive(Debug, thiserror::Error)]
pub enum LedgerError {
    #[error("paper/claims.toml is not a valid ledger: {0}")]
    Toml(String),
    #[error("claim {id}: the numbers of its rule are invalid: {message}")]
    Numbers { id: String, message: String },
    #[error("claim {id}: its paper_value (and paper_uncertainty) must be numbers for this rule")]
    PaperValue { id: String },
    #[error("claim {0} is in the ledger but has no judge in src/claims/judge.rs")]
    NoJudge(String),
    #[error("claim {0} stands twice in the ledger")]
    Duplicate(String),
}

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
    /// Every number the rule uses (tolerances, windows, thresholds, minimum counts), read by the
    /// claim's judge into its own typed struct ([`Claim::numbers`]).
    #[serde(default)]
    pub numbers: toml::Table,
}

impl Claim {
    /// The rule's numbers as the judge's typed struct; a missing, unknown or ill-typed number is
    /// an error naming the claim and the field.
    pub fn numbers<T: serde::de::DeserializeOwned>(&self) -> Result<T, LedgerError> {
        toml::Value::Table(self.numbers.clone())
            .try_into()
            .map_err(|e: toml::de::Error| LedgerError::Numbers {
                id: self.id.clone(),
                message: e.message().to_string(),
            })
    }

    /// The paper's value and uncertainty, for a rule that compares with them as numbers.
    pub fn paper_number(&self) -> Result<(f64, f64), LedgerError> {
        let err = || LedgerError::PaperValue {
            id: self.id.clone(),
        };
        let v = match self.paper_value {
            toml::Value::Float(f) => f,
            toml::Value::Integer(i) => i as f64,
            _ => return Err(err()),
        };
        Ok((v, self.paper_uncertainty.unwrap_or(0.0)))
    }
}

#[derive(Deserialize)]
struct LedgerFile {
    claim: Vec<Claim>,
}

/// Reads a ledger from its TOML text: the claims in order, each id once.
pub fn parse(text: &str) -> Result<Vec<Claim>, LedgerError> {
    let ledger: LedgerFile = toml::from_str(text).map_err(|e| LedgerError::Toml(e.to_string()))?;
    let mut seen = std::collections::BTreeSet::new();
    for c in &ledger.claim {
        if !seen.insert(c.id.as_str()) {
            return Err(LedgerError::Duplicate(c.id.clone()));
        }
    }
    Ok(ledger.claim)
}

/// The claims of the compiled-in ledger, in order.
pub fn claims() -> Vec<Claim> {
    parse(CLAIMS_TOML).expect("paper/claims.toml is a valid ledger (tests/report.rs)")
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
    /// Impacts that failed (slid off the wall, captured, past the energy bound, ...).
    #[serde(default)]
    pub n_failed: usize,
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
    /// The validation suite's measurements (C1, C2, C14), as `validation.json` holds them.
    pub validation: Option<Box<ValidationReport>>,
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
    /// The main run's measured tilt of the wall against eq. (5), per Ψ1 (C17).
    pub alpha: Option<Vec<crate::claims::mechanism::AlphaRow>>,
}
