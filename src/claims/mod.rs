//! The claims of the paper and their verdicts, as a one-way flow (no module imports from a later
//! stage):
//!
//! 1. [`ledger`]: the claims (C1–C21 of `paper/claims.toml`, each rule with its numbers, and the
//!    `[evidence]` plan of the whole-disk bootstrap) and what a verdict is made of;
//! 2. [`evidence`]: the sweeps as per-angle rows and per-disk tables, the validation inputs, the
//!    measured tilt of C17;
//! 3. the rules, one function per claim: [`suite`] (C1, C2, C14), [`peaks`] (C4, C5, C10),
//!    [`sweeps`] (the main sweep's other claims and C20), [`variants`] (C8, C9, C11, C12, C18,
//!    C19, C21), [`mechanism`] (C17); [`bounds`] holds the tests they share;
//! 4. [`judge`]: every claim by its registered rule;
//! 5. [`cells`]: the scan cells judged, their distances from the paper, the best cell;
//! 6. the reports: [`report`] (the verdict table), [`sensitivity`] (`SENSITIVITY.md`),
//!    [`best`] (the report's second column), [`mechanism_report`] (C17's section and figure),
//!    [`paired_report`] (what the paired rule changed), [`range_report`] (past Ψ1 = 10);
//! 7. [`reproduce`]: runs or reuses every stage and writes `REPRODUCTION.md`.

pub mod best;
pub mod bounds;
pub mod cells;
pub mod evidence;
pub mod family;
pub mod findings;
pub mod judge;
pub mod ledger;
pub mod mechanism;
pub mod mechanism_report;
pub mod own_run;
pub mod paired_report;
pub mod peaks;
pub mod range_report;
pub mod report;
pub mod reproduce;
pub mod reproduction_md;
pub mod runs;
pub mod sensitivity;
pub mod suite;
pub mod sweeps;
pub mod variants;
