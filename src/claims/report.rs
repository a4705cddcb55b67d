//! The claims report's tables, a report stage of the claims flow: each judged claim of the paper
//! (C1–C17 of `paper/claims.toml`, see [`crate::claims::ledger`] and [`crate::claims::judge`])
//! with the paper's value, ours, the verdict and the reason, as Markdown; with a second verdict
//! column where another set of rulings (the best-matching scan cell, [`crate::claims::best`]) is
//! judged beside the default.

use crate::claims::ledger::ClaimResult;
use crate::claims::suite::VALIDATION_CLAIMS;
use std::collections::BTreeMap;

/// A second verdict column: its heading's name, and per claim id the verdict and what was
/// measured (claims it does not decide are absent).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SecondColumn {
    pub name: String,
    pub verdicts: BTreeMap<String, String>,
    pub ours: BTreeMap<String, String>,
}

/// The verdict table as Markdown; with `second`, two more columns: its verdict and what it
/// measured ("–" for claims it does not decide).
pub fn markdown_table(results: &[ClaimResult], second: Option<&SecondColumn>) -> String {
    let mut s = match second {
        None => String::from(
            "| claim | statement | paper | this project | verdict | why |\n|---|---|---|---|---|---|\n",
        ),
        Some(b) => format!(
            "| claim | statement | paper | this project (default) | verdict (default) | why | \
             verdict (best cell `{}`) | best cell measured |\n|---|---|---|---|---|---|---|---|\n",
            b.name
        ),
    };
    // A `|` inside a cell (|J·t|, |x_c − x_a|) would end the cell.
    let cell = |t: &str| t.replace('|', "\\|");
    for r in results {
        s.push_str(&format!(
            "| {} | {} | {} | {} | **{}** | {} |",
            r.id,
            cell(&r.statement),
            cell(&r.paper),
            cell(&r.ours),
            r.verdict,
            cell(&r.reason)
        ));
        if let Some(b) = second {
            match (b.verdicts.get(&r.id), b.ours.get(&r.id)) {
                (Some(v), Some(o)) => s.push_str(&format!(" **{v}** | {} |", cell(o))),
                _ => s.push_str(" – | not decided by one sweep |"),
            }
        }
        s.push('\n');
    }
    s
}

/// The verdict section of `VALIDATION.md`: the judge's rulings on the validation claims, the
/// same rows as in `REPRODUCTION.md`.
pub fn validation_verdicts_md(results: &[ClaimResult]) -> String {
    let rows: Vec<ClaimResult> = results
        .iter()
        .filter(|r| VALIDATION_CLAIMS.contains(&r.id.as_str()))
        .cloned()
        .collect();
    format!(
        "## Verdicts\n\nRuled by the claims judge (`src/claims/`, the rules and numbers of \
         `paper/claims.toml`) on this report's measurements; `REPRODUCTION.md` shows the same \
         rows. C14 also needs the main sweep's energy errors: without them (`restitution \
         validate` alone) it is inconclusive until `restitution reproduce` judges it.\n\n{}",
        markdown_table(&rows, None)
    )
}
