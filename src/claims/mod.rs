//! The claims of the paper and their verdicts: [`ledger`] holds the claims (C1–C16 of
//! `paper/claims.toml`, each rule with its numbers) and what a verdict is made of, [`judge`]
//! registers one rule function per claim and judges the other stages' products with them
//! ([`suite`]: the validation suite's claims C1, C2, C14; [`sweeps`]: the sweeps' claims;
//! [`mechanism`]: C17, the measured tilt of eq. (5)),
//! [`report`] writes the verdict table, and [`reproduce`] runs (or reuses) every stage a claim
//! needs and writes `REPRODUCTION.md` and `VALIDATION.md` from the same rulings; [`sensitivity`] judges every
//! cell of a parameter scan and writes `SENSITIVITY.md`; [`best`] judges the best-matching scan
//! cell as the report's second column.

pub mod best;
pub mod judge;
pub mod ledger;
pub mod mechanism;
pub mod report;
pub mod reproduce;
pub mod sensitivity;
pub mod suite;
pub mod sweeps;
