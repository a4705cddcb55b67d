//! Claim C17, the theory's mechanism measured: does the wall's surface under the contact tilt by
//! the α of eq. (5)?
//!
//! At maximum compression each impact records the tilt of the deformed wall surface over the
//! contact AB ([`crate::model::tilt`]): tan α_chord (chord between the interpolated heights at
//! x_a and x_b) and tan α_fit (least-squares slope of the surface points in [x_a, x_b]), both
//! along the sliding direction t, and the signed x_c − x_a. Per Ψ1 this module sets beside their
//! means and standard errors:
//! - eq. (5) as printed, tan α = (2θ − 1)/(2 − 2θ) · |x_c − x_a|/R with θ of eq. (4) from the
//!   measured mean μ and mean |x_c − x_a|, for the lattice's own ν (measured, ≈ 0.287) and the
//!   paper's ν = 0.075. With the paper's definition tan α ≡ (f(x_b) − f(x_a))/l and x_a < x_b
//!   along the motion, A is the trailing end and this sign follows; it is ≤ 0 (a surface falling
//!   ahead of the disk);
//! - e_theory(α_measured): eqs. (6)–(9) ([`theory::restitution_at_tan_alpha`]) at the measured
//!   mean tan α_fit and μ, with e_α = the measured e at Ψ1 = 0 (the limit α → 0, where eq. (6)
//!   gives e = e_α), and the share of the rise e − e_α that it explains,
//!   (e_theory − e_α)/(e − e_α).
//!
//! The rule's numbers are in the C17 entry of `paper/claims.toml` (table `numbers`, read by
//! [`C17Rule::from_ledger`]); [`judge_c17`] applies them to the rows of
//! [`crate::claims::evidence::alpha_rows`]. The report stage
//! ([`crate::claims::mechanism_report`]) writes the per-Ψ1 table and paragraph of
//! `REPRODUCTION.md` and draws `fig_alpha.{svg,png}`.
//!
//! Each angle is tested on its own standard error (the sign of its mean tilt, its size against
//! eq. (5)); no angle is compared with another, so the rule needs no pairing.

use crate::claims::evidence::{AlphaRow, ClaimInputs};
use crate::claims::ledger::{claims, find, Claim, ClaimResult, LedgerError, Verdict};
use crate::theory::TanAlphaSign;
use serde::{Deserialize, Serialize};

/// The ledger id of this claim.
pub const CLAIM_ID: &str = "C17";

/// The numbers of C17's rule, from its ledger entry (`[claim.numbers]`).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct C17Rule {
    /// Oblique angles judged: Ψ1 ≥ this.
    pub psi1_min: f64,
    /// Impacts with a measured tilt an angle needs to count.
    pub min_n: usize,
    /// Standard errors a mean tan α must clear to have a sign.
    pub sign_se: f64,
    /// Largest factor between the measured |tan α| and eq. (5)'s (either way).
    pub magnitude_factor: f64,
    /// Share of the judged angles at which the condition must hold.
    pub angle_fraction: f64,
    /// The lattice's Poisson ratio, used when no validation run supplies a measured one.
    pub nu_lattice: f64,
}

/// The C17 entry of the compiled-in ledger.
pub fn ledger_claim() -> Result<Claim, LedgerError> {
    find(&claims(), CLAIM_ID).cloned()
}

impl C17Rule {
    /// The numbers of the C17 entry of the compiled-in ledger, read as every rule's are
    /// ([`Claim::numbers`]); a missing entry or a bad number is the ledger's error.
    pub fn from_ledger() -> Result<C17Rule, LedgerError> {
        find(&claims(), CLAIM_ID)?.numbers()
    }
}

/// What the data say about the sign of tan α.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SignFinding {
    /// tan α ≤ 0 along the motion, as eq. (5) is printed ([`TanAlphaSign::AsPrinted`]).
    AsPrinted,
    /// tan α ≥ 0: a surface rising ahead of the disk ([`TanAlphaSign::Derived`]).
    Ramp,
    /// Neither sign holds at the rule's share of the oblique angles.
    Open,
    /// No tilt was measured.
    NoData,
}

impl SignFinding {
    /// The theory's sign option this finding selects, if it selects one.
    pub fn sign(self) -> Option<TanAlphaSign> {
        match self {
            Self::AsPrinted => Some(TanAlphaSign::AsPrinted),
            Self::Ramp => Some(TanAlphaSign::Derived),
            Self::Open | Self::NoData => None,
        }
    }
}

/// The oblique rows the rule judges: Ψ1 ≥ `psi1_min` with at least `min_n` fitted tilts.
fn judged<'a>(rows: &'a [AlphaRow], rule: &C17Rule) -> Vec<&'a AlphaRow> {
    rows.iter()
        .filter(|r| r.psi1 >= rule.psi1_min && r.tilt().n >= rule.min_n)
        .collect()
}

/// +1 or −1 when the mean tan α_fit clears `sign_se` standard errors, 0 otherwise.
fn significant_sign(r: &AlphaRow, rule: &C17Rule) -> i8 {
    let s = r.tilt();
    match s.checked_sem() {
        Some(se) if s.mean > rule.sign_se * se => 1,
        Some(se) if s.mean < -rule.sign_se * se => -1,
        _ => 0,
    }
}

/// The sign of tan α the data support: one sign significant at `angle_fraction` of the judged
/// angles (and the other at none).
pub fn sign_finding(rows: &[AlphaRow], rule: &C17Rule) -> SignFinding {
    let j = judged(rows, rule);
    if j.is_empty() {
        return SignFinding::NoData;
    }
    let need = rule.angle_fraction * j.len() as f64;
    let pos = j.iter().filter(|r| significant_sign(r, rule) > 0).count();
    let neg = j.iter().filter(|r| significant_sign(r, rule) < 0).count();
    if pos as f64 >= need && neg == 0 {
        SignFinding::Ramp
    } else if neg as f64 >= need && pos == 0 {
        SignFinding::AsPrinted
    } else {
        SignFinding::Open
    }
}

/// Whether |tan α_fit| is within `magnitude_factor` of |eq. (5)| (lattice ν), allowing
/// `sign_se` standard errors either way.
fn magnitude_agrees(r: &AlphaRow, rule: &C17Rule) -> Option<bool> {
    let p = r.eq5_lattice?.abs();
    let (m, se) = (r.tilt().mean.abs(), r.tilt().checked_sem()?);
    let f = rule.magnitude_factor;
    Some(m + rule.sign_se * se >= p / f && m - rule.sign_se * se <= p * f)
}

fn result(c: &Claim, ours: String, verdict: Verdict, reason: String) -> ClaimResult {
    ClaimResult {
        id: c.id.clone(),
        statement: c.statement.clone(),
        paper: "tan α of eq. (5) (≤ 0 along the motion as printed)".into(),
        ours,
        verdict,
        reason,
    }
}

/// Judges C17 on the rows of a run: at each judged angle (Ψ1 ≥ `psi1_min`, n ≥ `min_n`) the
/// measured mean tan α_fit must have eq. (5)'s printed sign by `sign_se` standard errors and a
/// magnitude within `magnitude_factor` of eq. (5) with the lattice's ν; reproduced when both hold
/// at `angle_fraction` of the judged angles, not reproduced when the opposite sign is significant
/// there or the sign agrees but the magnitude does not, inconclusive otherwise (and for a run
/// without the α columns).
pub fn judge_c17(rows: &[AlphaRow], claim: &Claim, rule: &C17Rule) -> ClaimResult {
    if rows.iter().all(|r| r.tilt().n == 0) {
        return result(
            claim,
            "not measured".into(),
            Verdict::Inconclusive,
            "no α columns in this run (impacts recorded before tan α was measured); rerun the sweep"
                .into(),
        );
    }
    let j = judged(rows, rule);
    if j.is_empty() {
        return result(
            claim,
            "too few impacts".into(),
            Verdict::Inconclusive,
            format!(
                "no angle Ψ1 ≥ {} has {} impacts with a fitted tilt",
                rule.psi1_min, rule.min_n
            ),
        );
    }
    let need = rule.angle_fraction * j.len() as f64;
    let same = j.iter().filter(|r| significant_sign(r, rule) < 0).count();
    let opposite = j.iter().filter(|r| significant_sign(r, rule) > 0).count();
    let both = j
        .iter()
        .filter(|r| significant_sign(r, rule) < 0 && magnitude_agrees(r, rule) == Some(true))
        .count();
    // Angles where the tilt is smaller than eq. (5) allows by more than its factor, beyond
    // `sign_se` standard errors: reported, not a verdict of its own.
    let too_small = j
        .iter()
        .filter(|r| {
            let (Some(p), Some(se)) = (r.eq5_lattice, r.tilt().checked_sem()) else {
                return false;
            };
            r.tilt().mean.abs() + rule.sign_se * se < p.abs() / rule.magnitude_factor
        })
        .count();
    let mean_fit = j.iter().map(|r| r.tilt().mean).sum::<f64>() / j.len() as f64;
    let which = j[0].tilt_name();
    let mean_eq5 = j.iter().filter_map(|r| r.eq5_lattice).sum::<f64>() / j.len() as f64;
    let ours = format!(
        "tan α ({which}) averages {mean_fit:+.3} over Ψ1 ≥ {} (eq. (5), lattice ν: {mean_eq5:+.3}); \
         printed sign at {same}, opposite at {opposite} of {} angles",
        rule.psi1_min,
        j.len()
    );
    let (verdict, why) = if both as f64 >= need {
        (
            Verdict::Reproduced,
            format!(
                "sign and size (factor {}) agree at {both} of {} angles",
                rule.magnitude_factor,
                j.len()
            ),
        )
    } else if opposite as f64 >= need {
        (
            Verdict::NotReproduced,
            format!(
                "the surface rises ahead of the disk (tan α > 0 by {} SE) at {opposite} of {} angles: the opposite of eq. (5) as printed",
                rule.sign_se,
                j.len()
            ),
        )
    } else if same as f64 >= need {
        (
            Verdict::NotReproduced,
            format!(
                "the sign agrees at {same} of {} angles but the size is within a factor {} at only {both}",
                j.len(),
                rule.magnitude_factor
            ),
        )
    } else {
        (
            Verdict::Inconclusive,
            format!(
                "neither sign is significant ({} SE) at the rule's share ({}) of the {} angles \
                 (printed at {same}, opposite at {opposite}); |tan α_fit| lies significantly \
                 below |eq. (5)|/{} at {too_small} of them",
                rule.sign_se,
                rule.angle_fraction,
                j.len(),
                rule.magnitude_factor
            ),
        )
    };
    result(claim, ours, verdict, why)
}

/// C17 where only the general judge's inputs are at hand (no run directory): inconclusive.
/// C17's entry in the judge's table: the rule's numbers from the ledger entry, the main run's
/// tilt rows from the inputs ([`ClaimInputs::alpha`]); inconclusive without them.
pub fn rotated_normal(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let rule: C17Rule = c.numbers()?;
    Ok(match &x.alpha {
        Some(rows) => judge_c17(rows, c, &rule),
        None => without_run(c),
    })
}

pub fn without_run(claim: &Claim) -> ClaimResult {
    result(
        claim,
        "not measured".into(),
        Verdict::Inconclusive,
        format!(
            "C17 is judged on the main run's tilt columns (`judge_c17`); see `{}`",
            claim.command
        ),
    )
}
