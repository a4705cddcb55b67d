//! The judge: each claim of the ledger ([`crate::claims::ledger`]) against its rule, on the
//! evidence ([`ClaimInputs`], [`crate::claims::evidence`]); a verdict with the paper's value, ours
//! and the reason. The stage after the rules in the claims flow.
//!
//! One function per claim, registered by ledger id in [`JUDGES`]; each reads the numbers of its
//! rule from the claim's `numbers` table in `paper/claims.toml` into its own typed struct, so a
//! tolerance lives in one place. The claims of the validation suite (C1, C2, C14) are judged in
//! [`crate::claims::suite`], the peaks (C4, C5, C10) in [`crate::claims::peaks`], the other
//! sweeps' claims in [`crate::claims::sweeps`] and [`crate::claims::variants`], C17 in [`crate::claims::mechanism`]. A new claim is
//! its function, its ledger entry and one line of [`JUDGES`].

use crate::claims::evidence::ClaimInputs;
use crate::claims::ledger::{claims, Claim, ClaimResult, LedgerError};
use crate::claims::{mechanism, peaks, suite, sweeps, variants};

/// One claim's rule: its ledger entry (statement, paper value, numbers) and the evidence in,
/// the judged claim out; an error only when the ledger entry cannot be applied as written.
pub type Rule = fn(&Claim, &ClaimInputs) -> Result<ClaimResult, LedgerError>;

/// Every claim's judge, by ledger id, in ledger order. `tests/suite/report.rs` checks that every
/// ledger id has exactly one judge here and every judge a ledger entry.
pub const JUDGES: &[(&str, Rule)] = &[
    ("C1", suite::poisson_ratio),
    ("C2", suite::youngs_modulus),
    ("C3", sweeps::e_rises_past_one),
    ("C4", peaks::e_peak),
    ("C5", peaks::mu_peak),
    ("C6", sweeps::rotated_normal_theory),
    ("C7", sweeps::asperity_friction),
    ("C8", variants::hard_wall_jump),
    ("C9", variants::fixed_normal_speed),
    ("C10", peaks::slow_peak_moves),
    ("C11", variants::small_system),
    ("C12", variants::smooth_no_spin),
    ("C13", sweeps::rear_extent),
    ("C14", suite::energy_conservation),
    ("C15", sweeps::contact_time),
    ("C16", sweeps::normal_restitution),
    ("C17", mechanism::rotated_normal),
    ("C18", variants::deformation_lifts_e),
    ("C19", variants::soft_wall_smooth_rise),
    ("C20", sweeps::friction_can_rise),
    ("C21", variants::hertz_not_recovered),
];

/// The judge registered for `id`.
pub fn rule_for(id: &str) -> Option<Rule> {
    JUDGES.iter().find(|(k, _)| *k == id).map(|(_, f)| *f)
}

/// Judges every claim of the compiled-in ledger on `inputs`.
pub fn judge(inputs: &ClaimInputs) -> Result<Vec<ClaimResult>, LedgerError> {
    judge_with(&claims(), inputs)
}

/// Judges every claim of `ledger` on `inputs`, each by its registered rule.
pub fn judge_with(ledger: &[Claim], inputs: &ClaimInputs) -> Result<Vec<ClaimResult>, LedgerError> {
    ledger
        .iter()
        .map(|c| {
            let rule = rule_for(&c.id).ok_or_else(|| LedgerError::NoJudge(c.id.clone()))?;
            rule(c, inputs)
        })
        .collect()
}
