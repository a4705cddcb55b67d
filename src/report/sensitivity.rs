//! The sensitivity report (issue 11), a report stage of the claims flow: the judged cells of a
//! scan ([`crate::claims::cells`]) as `sensitivity.json` and `SENSITIVITY.md` (the verdict
//! matrix claims × cells, each cell's peaks with their whole-disk intervals, the distance table,
//! the small multiples of e(Ψ1) and μ(Ψ1) with the paper's theory, and the answer in words:
//! which cells make [`TOGETHER`] hold at once, or which of those claims pull against each other).

pub use crate::claims::cells::SensitivityError;
use crate::claims::cells::{
    analyse, CellResult, Distance, PerAngle, Sensitivity, DISTANCE_CAP, DISTANCE_COLUMNS, TOGETHER,
};
use crate::files::write_atomic;
use crate::plot::scan::{heat_map, small_multiples, HeatRow, Panel};
use crate::theory;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Relative distance from the paper below which a cell is marked close, and above which far.
pub const CLOSE: f64 = 0.1;
pub const FAR: f64 = 0.3;

/// Files of the report.
pub const REPORT_JSON: &str = "sensitivity.json";
pub const REPORT_MD: &str = "SENSITIVITY.md";
pub const FIG_E: &str = "sensitivity_e.svg";
pub const FIG_MU: &str = "sensitivity_mu.svg";
pub const FIG_HEAT: &str = "sensitivity_distance.svg";

fn mark(d: &Option<Distance>) -> String {
    match d {
        None => "–".into(),
        Some(d) => {
            let m = if d.relative.abs() <= CLOSE {
                "🟩"
            } else if d.relative.abs() <= FAR {
                "🟨"
            } else {
                "🟥"
            };
            format!("{m} {:.3} ({:+.0}%)", d.ours, 100.0 * d.relative)
        }
    }
}

/// The report as Markdown (figures named relative to it).
pub fn markdown(r: &Sensitivity, figures: bool) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Sensitivity of the claims to the paper's open choices\n"
    );
    let _ = writeln!(
        s,
        "Written by `restitution sensitivity --scan-dir {}` ({} {}) from {} cells, each an \
         ordinary sweep directory judged by the same rules as `REPRODUCTION.md` \
         (`paper/claims.toml`), the cell standing as the main run.\n",
        r.scan_dir,
        r.program,
        r.version,
        r.cells.len()
    );
    let partial = r.cells.iter().filter(|c| !c.complete).count();
    if partial > 0 {
        let _ = writeln!(
            s,
            "**{partial} of the {} cells are partial** (their scan has not finished; `restitution \
             scan` resumes them): their verdicts and distances rest on the impacts so far, and they \
             take no part in the choice of the nearest cell.\n",
            r.cells.len()
        );
    }
    let _ = writeln!(s, "## The answer\n\n{}\n", r.answer);
    if !r.tensions.is_empty() {
        let _ = writeln!(
            s,
            "For each of the paper's numbers, the complete cell that comes nearest, and the \
             others there (E from each cell's k_a and the validation's E per unit k_a):\n"
        );
        for t in &r.tensions {
            let _ = writeln!(s, "- {t}");
        }
        let _ = writeln!(s);
    }
    let complete = r.cells.iter().filter(|c| c.complete).count();
    match r
        .best
        .as_ref()
        .and_then(|b| r.cells.iter().find(|c| &c.name == b))
    {
        Some(b) => {
            let _ = writeln!(
                s,
                "**Nearest cell: `{}`** (mean distance from the paper {:.2}; {} of the {} claims \
                 above reproduced on these disks; of {complete} complete cells). The rule: the \
                 smallest mean of the distances below (each |ours/paper − 1|, capped at \
                 {DISTANCE_CAP}), the rule that picks the cell confirmed on fresh disks \
                 (`paper/REPRODUCTION.md`); the verdicts here are on the disks that picked it, so \
                 they are exploration, not confirmation.\n",
                b.name,
                b.score.mean_distance,
                b.score.together_reproduced,
                TOGETHER.len(),
            );
        }
        None => {
            let _ = writeln!(s, "No cell is complete yet: no nearest cell.\n");
        }
    }
    let _ = writeln!(
        s,
        "## Cells\n\nWall time: the scan runs that finished the cell, from `cell.json` (a run stopped \
         part-way records none, so a resumed cell shows less than it took); impact time: every \
         impact's own time added up, however many runs the cell took.\n"
    );
    let _ = writeln!(s, "| cell | reading | σ/R | contact | Δτ (R/c) | points | disks | impacts ok / failed | complete | wall time (s) | impact time (core-h) |\n|---|---|---|---|---|---|---|---|---|---|---|");
    for c in &r.cells {
        let v = |k: &str| {
            c.params.get(k).map_or("–".into(), |v| {
                v.as_str().map_or(v.to_string(), String::from)
            })
        };
        let ok: usize = c.per_angle.iter().map(|a| a.n_ok).sum();
        let failed: usize = c.per_angle.iter().map(|a| a.n_failed).sum();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {}/{} | {} | {ok} / {failed} | {} | {} | {:.2} |",
            c.name,
            v("reading"),
            v("roughness"),
            v("contact_form"),
            v("time_step"),
            c.points[0],
            c.points[1],
            c.disks,
            if c.complete { "yes" } else { "no" },
            c.wall_seconds.map_or("–".into(), |w| format!("{w:.0}")),
            c.core_seconds / 3600.0
        );
    }
    let _ = writeln!(s, "\n## Verdicts, claims × cells\n");
    let _ = write!(s, "| claim |");
    for c in &r.cells {
        let _ = write!(
            s,
            " {}{} |",
            c.name,
            if c.complete { "" } else { " (partial)" }
        );
    }
    let _ = write!(s, "\n|---|");
    for _ in &r.cells {
        let _ = write!(s, "---|");
    }
    let _ = writeln!(s);
    for id in &r.claims {
        let _ = write!(s, "| {id} |");
        for c in &r.cells {
            let v = c.verdicts.get(id).map_or("–", String::as_str);
            let m = match v {
                "reproduced" => "✅",
                "not reproduced" => "❌",
                _ => "❔",
            };
            let _ = write!(s, " {m} |");
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "\n✅ reproduced, ❌ not reproduced, ❔ inconclusive. What each verdict measured is in \
         `sensitivity.json` (`ours`). Each cell is judged on its own: a table of many cells is \
         many tests, so a verdict picked out of it must be confirmed on fresh disks \
         (`REPRODUCTION.md`, the best-matching cell) or survive the family-wise bound below.\n"
    );
    for j in &r.joint {
        let _ =
            writeln!(
            s,
            "**C3 family-wise over the table.** The {} cells that run the same seeds are {} tests \
             of e > 1 (cells × angles); their joint bootstrap-t bound is {:.2} SE. Of the cells \
             whose C3 is reproduced on its own ({}), the excess over 1 survives the joint bound \
             in {}.\n",
            j.cells.len(),
            j.tests,
            j.c_joint,
            if j.reproduced.is_empty() {
                "none".to_string()
            } else {
                j.reproduced.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", ")
            },
            if j.survive.is_empty() {
                "none".to_string()
            } else {
                j.survive.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", ")
            }
        );
    }
    s.push_str(&peaks_markdown(&r.cells, "##"));
    if r.pairing_changes.is_empty() {
        let _ = writeln!(
            s,
            "\nThe paired rule gives every cell the C4 and C5 verdicts of the independence rule it \
             replaced (the running-mean maximum with Bonferroni-combined independent errors).\n"
        );
    } else {
        let _ = writeln!(
            s,
            "\nVerdicts the paired rule changed (independence rule of 0.3.1 → paired rule): {}.\n",
            r.pairing_changes.join("; ")
        );
    }
    let _ = writeln!(s, "## Claims holding together\n\nComplete cells where both claims of a pair are reproduced (the diagonal: where the claim holds at all):\n");
    let _ = write!(s, "| |");
    for b in TOGETHER {
        let _ = write!(s, " {b} |");
    }
    let _ = writeln!(s, "\n|---|{}", "---|".repeat(TOGETHER.len()));
    for a in TOGETHER {
        let _ = write!(s, "| {a} |");
        for b in TOGETHER {
            let _ = write!(s, " {} |", r.co_holding[a][b]);
        }
        let _ = writeln!(s);
    }
    let speed_note = theory::contact_duration(theory::V0_PAPER);
    let (v0, e_alpha, eta, beta) = (
        theory::V0_PAPER,
        theory::E_ALPHA_PAPER,
        theory::ETA0_RHO_R_PAPER,
        theory::BETA_PAPER,
    );
    let (e_peak, mu_peak) = (theory::E_PEAK_PSI_PAPER, theory::MU_PEAK_PSI_PAPER);
    let _ = writeln!(
        s,
        "\n## Distance from the paper\n\nEach entry: this cell's value and its relative distance \
         from the paper's (🟩 within {:.0}%, 🟨 within {:.0}%, 🟥 beyond). The paper's values: \
         τc(0) = π √ln(4c/v_n) R/c (the formula before eq. (10); {speed_note:.2} at {v0}c, C15); e(0) = {e_alpha} (C16); \
         the peak of μ at Ψ1 = {mu_peak} (C5) with the value of the paper's eq. (11) curve \
         (η0ρR = {eta}, β = {beta}, e = 1); the peak of e at Ψ1 = {e_peak} (C4) with the value of \
         eqs. (4)–(9) (e_α = {e_alpha}) fed with that μ. A peak here is the one the verdicts judge: the \
         largest per-angle mean, as C4's (e) and C5's (μ) rule locate it (its interval is in the \
         table of peaks above).\n",
        100.0 * CLOSE,
        100.0 * FAR
    );
    let _ = writeln!(s, "| cell | τc(0) | e(0) | μ peak value | μ peak Ψ1 | e peak value | e peak Ψ1 | claims held | mean distance |\n|---|---|---|---|---|---|---|---|---|");
    for c in &r.cells {
        let d = &c.distance;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} of {} | {:.2} |",
            c.name,
            mark(&d.tau_c0),
            mark(&d.e0),
            mark(&d.mu_peak_value),
            mark(&d.mu_peak_psi),
            mark(&d.e_peak_value),
            mark(&d.e_peak_psi),
            c.score.together_reproduced,
            TOGETHER.len(),
            c.score.mean_distance
        );
    }
    if figures {
        let _ = writeln!(
            s,
            "\nThe same distances as a heat map (colour: |ours/paper − 1|, from green at 0 to red \
             at {DISTANCE_CAP} and beyond):\n\n![distance from the paper]({FIG_HEAT})"
        );
    }
    if figures {
        let _ = writeln!(
            s,
            "\n## e(Ψ1) and μ(Ψ1) of every cell\n\nRed: the cell's mean ± standard error; green: \
             the paper's theory (eqs. (4)–(9) with e_α = {e_alpha} and the cell's μ for e; \
             eq. (11) with η0ρR = {eta}, β = {beta} and the cell's e for μ). Panels in the order of the \
             tables.\n\n![e of every cell]({FIG_E})\n\n![μ of every cell]({FIG_MU})\n"
        );
    }
    s
}

fn panels(r: &Sensitivity, mu: bool) -> Vec<Panel> {
    r.cells
        .iter()
        .map(|c| {
            let speed = c
                .params
                .get("speed")
                .and_then(|v| v.as_f64())
                .unwrap_or(theory::V0_PAPER);
            let rows: Vec<&PerAngle> = c.per_angle.iter().filter(|a| a.n_ok > 0).collect();
            let points = rows
                .iter()
                .filter_map(|a| {
                    let (m, se) = if mu {
                        (a.mu_mean?, a.mu_se.unwrap_or(0.0))
                    } else {
                        (a.e_mean?, a.e_se.unwrap_or(0.0))
                    };
                    Some((a.psi1, m, se))
                })
                .collect();
            let theory = rows
                .iter()
                .filter_map(|a| {
                    let v = if mu {
                        theory::asperity_friction(
                            a.psi1,
                            a.e_mean?,
                            theory::ETA0_RHO_R_PAPER,
                            theory::BETA_PAPER,
                            speed,
                        )
                    } else {
                        theory::paper_e(a.psi1, a.mu_mean?)
                    };
                    v.is_finite().then_some((a.psi1, v))
                })
                .collect();
            Panel {
                title: c.name.clone(),
                points,
                theory,
            }
        })
        .collect()
}

/// What [`write_report`] wrote.
#[derive(Clone, Debug)]
pub struct Written {
    pub report: Sensitivity,
    pub files: Vec<PathBuf>,
    /// One line for the terminal.
    pub summary: String,
}

/// Judges every cell of `scan_dir` and writes `sensitivity.json`, `SENSITIVITY.md` and the two
/// figures into `out`.
/// With `validation` (the report whose moduli convert each cell's k_a into E), the answer also
/// names the cell nearest to each of the paper's stated numbers.
pub fn write_report(
    scan_dir: &Path,
    out: &Path,
    validation: Option<&crate::validation::validate::ValidationReport>,
) -> Result<Written, SensitivityError> {
    let runs = crate::ensemble::stored::Runs::new();
    let mut r = analyse(&runs, scan_dir)?;
    if let Some(v) = validation {
        r.tensions = crate::claims::best::tensions_of(&runs, &r.cells, v)?;
    }
    std::fs::create_dir_all(out).map_err(crate::files::WriteError::at(out))?;
    let (fig_e, fig_mu) = (out.join(FIG_E), out.join(FIG_MU));
    small_multiples(&panels(&r, false), &fig_e, "e", true)?;
    small_multiples(&panels(&r, true), &fig_mu, "μ", false)?;
    let fig_heat = out.join(FIG_HEAT);
    let heat_rows: Vec<HeatRow> = r
        .cells
        .iter()
        .map(|c| {
            let d = &c.distance;
            HeatRow {
                label: c.name.clone(),
                values: d.all().iter().map(|m| m.map(|m| m.relative)).collect(),
            }
        })
        .collect();
    heat_map(&heat_rows, &DISTANCE_COLUMNS, DISTANCE_CAP, &fig_heat)?;
    let json = serde_json::to_string_pretty(&r).expect("serialisable") + "\n";
    let (json_path, md_path) = (out.join(REPORT_JSON), out.join(REPORT_MD));
    write_atomic(&json_path, json.as_bytes())?;
    write_atomic(&md_path, markdown(&r, true).as_bytes())?;
    let summary = format!(
        "{} cells judged; {}\nreport: {}",
        r.cells.len(),
        r.answer,
        md_path.display()
    );
    Ok(Written {
        report: r,
        files: vec![json_path, md_path, fig_e, fig_mu, fig_heat],
        summary,
    })
}

/// The table of peaks of `cells` under a heading of level `heading` ("##"): e's and μ's peak as
/// C4 and C5 locate it, with its whole-disk interval and P(in the window), and the Ψ1 where the
/// grip share falls through one half. `SENSITIVITY.md` and `REPRODUCTION.md` (the deciding
/// cells) both print it.
pub fn peaks_markdown(cells: &[CellResult], heading: &str) -> String {
    let mut s = String::new();
    let level = crate::claims::ledger::evidence_plan().level;
    let _ = writeln!(
        s,
        "{heading} Where e and μ peak\n\nThe peak as C4 (e) and C5 (μ) locate it: the largest per-angle \
         mean, its {:.0}% interval from the whole-disk bootstrap (seeds resampled with all their \
         angles), and the bootstrap probability P that it lies in the claim's window ([5, 7] for \
         e, [2, 4] for μ). \"last\" or \"first\": the largest mean sits at an end of the measured \
         range (censored). Grip ½: the Ψ1 where the share of contacts that grip at release falls \
         through one half (the stick–slip transition, REPRODUCTION.md; – where the grid's first \
         oblique angle already has fewer).\n\n| cell | e peak Ψ1 | interval | P(e peak in window) | μ peak Ψ1 | interval | P(μ peak in window) | grip ½ at Ψ1 |\n|---|---|---|---|---|---|---|---|",
        100.0 * level,
    );
    let peak_cells = |p: &Option<crate::claims::peaks::PeakFinding>| match p {
        None => "– | – | –".to_string(),
        Some(p) => format!(
            "{}{} | [{:.2}, {:.2}] | {:.2}",
            p.psi1,
            match p.censored {
                Some(crate::claims::peaks::Censored::Last) => " (last)",
                Some(crate::claims::peaks::Censored::First) => " (first)",
                None => "",
            },
            p.lo,
            p.hi,
            p.p_in_window
        ),
    };
    for c in cells {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            c.name,
            peak_cells(&c.peaks.e),
            peak_cells(&c.peaks.mu),
            c.half_grip.map_or("–".into(), |h| format!("{h:.2}"))
        );
    }
    s
}
