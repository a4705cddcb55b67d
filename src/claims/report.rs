//! The claims report's table: each judged claim of the paper (C1–C16 of `paper/claims.toml`,
//! see [`crate::claims::ledger`] and [`crate::claims::judge`]) with the paper's value, ours, the
//! verdict and the reason, as Markdown.

use crate::claims::ledger::ClaimResult;

/// The verdict table as Markdown.
pub fn markdown_table(results: &[ClaimResult]) -> String {
    let mut s = String::from(
        "| claim | statement | paper | this project | verdict | why |\n|---|---|---|---|---|---|\n",
    );
    // A `|` inside a cell (|J·t|, |x_c − x_a|) would end the cell.
    let cell = |t: &str| t.replace('|', "\\|");
    for r in results {
        s.push_str(&format!(
            "| {} | {} | {} | {} | **{}** | {} |\n",
            r.id,
            cell(&r.statement),
            cell(&r.paper),
            cell(&r.ours),
            r.verdict,
            cell(&r.reason)
        ));
    }
    s
}
