//! The claims report's table: each judged claim of the paper (C1–C17 of `paper/claims.toml`,
//! see [`crate::claims::ledger`] and [`crate::claims::judge`]) with the paper's value, ours, the
//! verdict and the reason, as Markdown; with a second verdict column where a best-matching scan
//! cell is judged beside the default ([`crate::claims::best`]).

use crate::claims::best::BestColumn;
use crate::claims::ledger::ClaimResult;

/// The verdict table as Markdown; with `best`, two more columns: the best cell's verdict and
/// what it measured ("–" for claims a single sweep does not decide).
pub fn markdown_table(results: &[ClaimResult], best: Option<&BestColumn>) -> String {
    let mut s = match best {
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
        if let Some(b) = best {
            match (b.verdicts.get(&r.id), b.ours.get(&r.id)) {
                (Some(v), Some(o)) => s.push_str(&format!(" **{v}** | {} |", cell(o))),
                _ => s.push_str(" – | not decided by one sweep |"),
            }
        }
        s.push('\n');
    }
    s
}
