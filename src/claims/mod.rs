//! The claims of the paper and their verdicts: [`ledger`] holds the claims (C1–C16 of
//! `paper/claims.toml`) and what a verdict is made of, [`judge`] judges each claim on the other
//! stages' products ([`mechanism`] judges C17, the measured tilt of eq. (5)), [`report`] writes the verdict table, and [`reproduce`] runs (or reuses) every
//! stage a claim needs and writes `REPRODUCTION.md`.

pub mod judge;
pub mod ledger;
pub mod mechanism;
pub mod report;
pub mod reproduce;
