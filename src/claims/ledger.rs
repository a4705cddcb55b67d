//! The ledger of the paper's claims (C1–C17 of `paper/claims.toml`, compiled in) and the types a
//! verdict is made of: the first stage of the claims flow (ledger → evidence → rules → judge →
//! cells → reports → reproduce; no module imports from a later one). Each claim's rule is judged
//! in [`crate::claims::judge`] on the evidence of the other stages
//! ([`crate::claims::evidence::ClaimInputs`]). Every number a rule uses is in the entry's
//! `numbers` table, and the whole-disk bootstrap's plan in the ledger's `[evidence]` table
//! ([`EvidencePlan`]); the judge reads them there, typed. A claim whose input is missing, or whose
//! sample cannot decide, is [`Verdict::Inconclusive`] with the reason.

use crate::stats::paired::{Bootstrap, PeakEstimator};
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
    #[error("the ledger has no claim {0}")]
    NoClaim(String),
    #[error("the ledger's [evidence] table is invalid: {0}")]
    Evidence(String),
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
    /// The ledger's `[evidence]` table, set on every claim when the ledger is read ([`parse`]).
    #[serde(skip)]
    pub evidence: Option<EvidencePlan>,
}

/// How every rule that compares angles or sweeps weighs its evidence (the ledger's
/// `[evidence]` table; MODEL.md §9): the whole-disk bootstrap (B resamples, level, seed),
/// the fewest disks per angle it is trusted with, and how a peak is located.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvidencePlan {
    pub resamples: usize,
    pub level: f64,
    pub seed: u64,
    /// Fewer disks than this at an angle: a resampled statistic there is not trusted and the
    /// rule is inconclusive ("too few disks").
    pub min_disks: usize,
    /// The estimator whose interval decides C4, C5 and C10; the other is reported beside it.
    pub peak_estimator: PeakEstimator,
    /// Angles on each side of the largest mean that the quadratic vertex is fitted to.
    pub quadratic_half_width: usize,
}

impl EvidencePlan {
    /// The refit's resampling under this plan (the fits of eq. (11) and eqs. (4)–(9)).
    pub fn resampling(&self) -> crate::theory::refit::Resampling {
        crate::theory::refit::Resampling {
            resamples: self.resamples,
            seed: self.seed,
            min_disks: self.min_disks,
        }
    }

    /// The bootstrap of this plan.
    pub fn bootstrap(&self) -> Bootstrap {
        Bootstrap {
            resamples: self.resamples,
            level: self.level,
            seed: self.seed,
        }
    }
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

    /// The ledger's evidence plan (set by [`parse`]).
    pub fn evidence(&self) -> Result<EvidencePlan, LedgerError> {
        self.evidence.ok_or_else(|| {
            LedgerError::Evidence(format!("claim {} was not read by parse", self.id))
        })
    }

    /// The paper's value as the report shows it, with its uncertainty where the ledger gives one.
    pub fn paper_text(&self) -> String {
        let v = match &self.paper_value {
            toml::Value::String(s) => s.clone(),
            toml::Value::Float(f) => format!("{f}"),
            toml::Value::Integer(i) => format!("{i}"),
            other => other.to_string(),
        };
        match self.paper_uncertainty {
            Some(u) => format!("{v} ± {u}"),
            None => v,
        }
    }

    /// This claim judged: the paper's value as `paper`, ours, the verdict and why.
    pub fn result(
        &self,
        paper: String,
        ours: String,
        verdict: Verdict,
        reason: String,
    ) -> ClaimResult {
        ClaimResult {
            id: self.id.clone(),
            statement: self.statement.clone(),
            paper,
            ours,
            verdict,
            reason,
        }
    }

    /// This claim judged against the paper's value as the ledger gives it.
    pub fn judged(&self, ours: String, verdict: Verdict, reason: String) -> ClaimResult {
        self.result(self.paper_text(), ours, verdict, reason)
    }

    /// Inconclusive because the stage `what` has not been run.
    pub fn missing(&self, what: &str) -> ClaimResult {
        self.judged(
            "not measured".into(),
            Verdict::Inconclusive,
            format!("{what} has not been run; see `{}`", self.command),
        )
    }

    /// An error naming this claim: its numbers cannot be applied as written.
    pub fn bad_numbers(&self, message: impl Into<String>) -> LedgerError {
        LedgerError::Numbers {
            id: self.id.clone(),
            message: message.into(),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LedgerFile {
    evidence: EvidencePlan,
    claim: Vec<Claim>,
}

/// Reads a ledger from its TOML text: the claims in order, each id once, each carrying the
/// ledger's evidence plan.
pub fn parse(text: &str) -> Result<Vec<Claim>, LedgerError> {
    let ledger: LedgerFile = toml::from_str(text).map_err(|e| LedgerError::Toml(e.to_string()))?;
    let plan = ledger.evidence;
    plan.bootstrap()
        .check()
        .map_err(|e| LedgerError::Evidence(e.to_string()))?;
    if plan.min_disks < 2 {
        return Err(LedgerError::Evidence("min_disks must be at least 2".into()));
    }
    let mut seen = std::collections::BTreeSet::new();
    let mut out = Vec::with_capacity(ledger.claim.len());
    for mut c in ledger.claim {
        if !seen.insert(c.id.clone()) {
            return Err(LedgerError::Duplicate(c.id.clone()));
        }
        c.evidence = Some(plan);
        out.push(c);
    }
    Ok(out)
}

/// The claim `id` of `ledger`.
pub fn find<'a>(ledger: &'a [Claim], id: &str) -> Result<&'a Claim, LedgerError> {
    ledger
        .iter()
        .find(|c| c.id == id)
        .ok_or_else(|| LedgerError::NoClaim(id.into()))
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

impl Verdict {
    /// Reproduced when the rule's condition holds, not reproduced otherwise.
    pub fn holds(condition: bool) -> Verdict {
        if condition {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        }
    }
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

/// The evidence plan of the compiled-in ledger.
pub fn evidence_plan() -> EvidencePlan {
    claims()[0]
        .evidence
        .expect("parse sets the plan on every claim (tests/report.rs)")
}
