//! The report's second column (issue 11): every claim a sweep can decide, judged again on the
//! scan cell that matches the paper best ([`cells::best_cell`]), beside the paper's stated
//! numbers this cell departs from and by how much, and which stated numbers cannot hold at once.
//!
//! The default reading stays the first column: it is the one closest to the paper's text
//! (MODEL.md §6). The best cell is chosen from the complete cells of the scan folders
//! ([`SCAN_DIRS`]) by the rule of [`cells::best_cell`], decided before the cells were
//! judged: the most claims of [`cells::TOGETHER`] reproduced, then the smallest mean
//! distance from the paper's τc(0), e(0) and peaks.

use crate::claims::cells::{self, CellResult, MatchScore, SensitivityError};
use crate::claims::report::SecondColumn;
use crate::ensemble::spec::RunSpec;
use crate::model::params::{ContactForm, ModelParams};
use crate::theory;
use crate::validation::validate::{headline, ValidationReport, PAPER_E};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Scan folders whose complete cells compete for the second column (full mode): the scan, its
/// refinement, and the deciding cells grown to 100 disks (issue 22). A cell that a later folder
/// repeats with more disks stands for the earlier copy ([`cells::most_disks_of_each`]), so the
/// 50-disk refinement of a cell never outranks its own 100-disk growth.
pub const SCAN_DIRS: [&str; 3] = [
    "paper/results/scan",
    "paper/results/scan-refine",
    "paper/results/scan-decide",
];

/// The paper's stated numbers a cell may depart from: σ = 0.03R, Δτ = 10⁻³ R/c, 100 disks per
/// angle, k_a^(d) = 1.0 m c²/R² (MODEL.md §1–§6).
pub const PAPER_ROUGHNESS: f64 = 0.03;
pub const PAPER_TIME_STEP: f64 = 1e-3;
pub const PAPER_DISKS: usize = 100;
pub const PAPER_DISK_KA: f64 = 1.0;

/// One stated number of the paper beside the default run's and the best cell's.
#[derive(Clone, Debug, Serialize)]
pub struct Departure {
    pub quantity: String,
    pub paper: String,
    pub default: String,
    pub best: String,
    /// The best cell's value against the paper's ("same", a factor or a percentage).
    pub best_by: String,
}

/// The second column of the report.
#[derive(Clone, Debug, Serialize)]
pub struct BestColumn {
    pub name: String,
    pub dir: String,
    pub disks: usize,
    pub angles: usize,
    pub score: MatchScore,
    pub complete_cells: usize,
    /// Claim id → verdict and what was measured, for the claims a sweep decides.
    pub verdicts: BTreeMap<String, String>,
    pub ours: BTreeMap<String, String>,
    pub departures: Vec<Departure>,
    /// Each scan folder's answer in words (which cells make the claims hold together).
    pub answers: Vec<String>,
    /// For each stated number, the cell nearest to it and what the others are there.
    pub tensions: Vec<String>,
    /// Per scan folder, the C4/C5 verdicts the paired rule changed (cells::pairing_changes).
    pub pairing_changes: Vec<String>,
}

impl BestColumn {
    /// The verdict table's second column.
    pub fn column(&self) -> SecondColumn {
        SecondColumn {
            name: self.name.clone(),
            verdicts: self.verdicts.clone(),
            ours: self.ours.clone(),
        }
    }
}

/// E of the disk (m c²/R², the headline elastic case) and k_a^(d) under `params`.
fn stiffness(params: &ModelParams, v: &ValidationReport) -> (f64, f64) {
    let m = &v.moduli;
    let ka = params.disk_spring_constant(m.disk_mean_rest, m.wall_mean_rest);
    (ka, ka * headline(&m.cases).youngs.mean)
}

use crate::format::sized as num;

fn rel(ours: f64, paper: f64) -> String {
    if ours == paper {
        "same".into()
    } else {
        format!("{:+.0}%", 100.0 * (ours / paper - 1.0))
    }
}

fn contact_name(c: ContactForm) -> String {
    match c {
        ContactForm::Gradient => "nearest segment (`gradient`)".into(),
        ContactForm::SegmentSum => "sum over segments (`segment-sum`)".into(),
        ContactForm::Literal => "literal normal force (`literal`)".into(),
    }
}

/// The stated numbers under the default run's `def` and the best cell's `best` parameters.
pub fn departures(
    def: &ModelParams,
    def_disks: usize,
    best: &ModelParams,
    best_disks: usize,
    v: &ValidationReport,
) -> Vec<Departure> {
    let (ka_d, e_d) = stiffness(def, v);
    let (ka_b, e_b) = stiffness(best, v);
    let row = |q: &str, paper: String, d: String, b: String, by: String| Departure {
        quantity: q.into(),
        paper,
        default: d,
        best: b,
        best_by: by,
    };
    vec![
        row(
            "reading of k_a^(d) (MODEL.md §6)",
            "1.0 m c²/R²".into(),
            format!("`{}`", def.reading),
            format!("`{}`", best.reading),
            if def.reading == best.reading {
                "same as the default".into()
            } else {
                "another reading".into()
            },
        ),
        row(
            "k_a^(d) (m c²/R²)",
            format!("{PAPER_DISK_KA:.1}"),
            format!("{ka_d:.0}"),
            format!("{ka_b:.0}"),
            format!("× {:.0}", ka_b / PAPER_DISK_KA),
        ),
        row(
            "E of the disk (m c²/R², free edges, aspect 4)",
            format!("{:.0}", PAPER_E.0),
            format!("{e_d:.0}"),
            format!("{e_b:.0}"),
            rel(e_b, PAPER_E.0),
        ),
        row(
            "roughness σ (R)",
            format!("{PAPER_ROUGHNESS}"),
            format!("{}", def.roughness),
            format!("{}", best.roughness),
            rel(best.roughness, PAPER_ROUGHNESS),
        ),
        row(
            "contact law",
            contact_name(ContactForm::Gradient),
            contact_name(def.contact_form),
            contact_name(best.contact_form),
            if best.contact_form == ContactForm::Gradient {
                "same".into()
            } else {
                "differs".into()
            },
        ),
        row(
            "Δτ (R/c)",
            format!("{PAPER_TIME_STEP}"),
            format!("{}", def.time_step),
            format!("{}", best.time_step),
            rel(best.time_step, PAPER_TIME_STEP),
        ),
        row(
            "disks per angle",
            format!("{PAPER_DISKS}"),
            format!("{def_disks}"),
            format!("{best_disks}"),
            rel(best_disks as f64, PAPER_DISKS as f64),
        ),
    ]
}

/// [`tensions`] of the complete `cells`, each cell's E from its run's parameters and the
/// validation's E per unit k_a.
pub fn tensions_of(
    cells: &[CellResult],
    v: &ValidationReport,
) -> Result<Vec<String>, SensitivityError> {
    let with_e: Vec<(&CellResult, f64)> = cells
        .iter()
        .filter(|c| c.complete)
        .map(|c| {
            let e = RunSpec::load(Path::new(&c.dir)).map(|s| stiffness(&s.params, v).1);
            e.map(|e| (c, e))
        })
        .collect::<Result<_, _>>()?;
    Ok(tensions(&with_e))
}

/// For each of the paper's numbers E, τc(0), e(0) and μ's peak value: the complete cell nearest
/// to it, and the other three there. A number that can be met only where another is far off is
/// a tension between the paper's stated numbers.
pub fn tensions(cells: &[(&CellResult, f64)]) -> Vec<String> {
    let tau_paper = theory::contact_duration(theory::V0_PAPER);
    let (_, mu_paper) = theory::paper_mu_peak(theory::V0_PAPER);
    type Get = fn(&(&CellResult, f64)) -> Option<f64>;
    let measures: [(&str, f64, Get); 4] = [
        ("E", PAPER_E.0, |c| Some(c.1)),
        ("τc(0)", tau_paper, |c| c.0.distance.tau_c0.map(|d| d.ours)),
        ("e(0)", cells::PAPER_E0, |c| c.0.distance.e0.map(|d| d.ours)),
        ("μ's peak", mu_paper, |c| {
            c.0.distance.mu_peak_value.map(|d| d.ours)
        }),
    ];
    let describe = |c: &(&CellResult, f64), skip: usize| {
        measures
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != skip)
            .filter_map(|(_, (n, p, g))| g(c).map(|v| format!("{n} = {} ({})", num(v), rel(v, *p))))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut out = Vec::new();
    for (k, (name, paper, get)) in measures.iter().enumerate() {
        let nearest = cells
            .iter()
            .filter_map(|c| get(c).map(|v| (c, v)))
            .min_by(|a, b| {
                (a.1 / paper - 1.0)
                    .abs()
                    .total_cmp(&(b.1 / paper - 1.0).abs())
            });
        if let Some((c, v)) = nearest {
            out.push(format!(
                "{name} = {} (paper) is met nearest by `{}` ({name} = {}, {}), where {}",
                num(*paper),
                c.0.name,
                num(v),
                rel(v, *paper),
                describe(c, k)
            ));
        }
    }
    out
}

/// The second column: the best complete cell of the scan folders [`SCAN_DIRS`] (relative to the
/// working directory, the repository root), with `def` the default run's parameters and disks.
/// `None` when no scan has a complete cell.
pub fn best_column(
    def: &ModelParams,
    def_disks: usize,
    v: &ValidationReport,
) -> Result<Option<BestColumn>, SensitivityError> {
    let mut scans = Vec::new();
    for d in SCAN_DIRS {
        let dir = Path::new(d);
        if dir.is_dir() && !cells::cell_dirs(dir)?.is_empty() {
            scans.push(cells::analyse(dir)?);
        }
    }
    // A cell the refinement repeats with more disks stands for the scan's copy.
    let complete = cells::most_disks_of_each(scans.iter().flat_map(|s| s.cells.iter()));
    let Some(best) = cells::best_cell(&complete) else {
        return Ok(None);
    };
    let spec = RunSpec::load(Path::new(&best.dir))?;
    Ok(Some(BestColumn {
        name: best.name.clone(),
        dir: best.dir.clone(),
        disks: best.disks,
        angles: best.per_angle.len(),
        score: best.score,
        complete_cells: complete.len(),
        verdicts: best.verdicts.clone(),
        ours: best.ours.clone(),
        departures: departures(def, def_disks, &spec.params, spec.disks, v),
        answers: scans
            .iter()
            .map(|s| format!("`{}`: {}", s.scan_dir, s.answer))
            .collect(),
        tensions: tensions_of(&complete, v)?,
        pairing_changes: scans
            .iter()
            .map(|s| {
                let n = s.cells.len();
                if s.pairing_changes.is_empty() {
                    format!("`{}` ({n} cells): none", s.scan_dir)
                } else {
                    format!(
                        "`{}` ({n} cells, {} changed): {}",
                        s.scan_dir,
                        s.pairing_changes.len(),
                        s.pairing_changes.join("; ")
                    )
                }
            })
            .collect(),
    }))
}

/// The section of `REPRODUCTION.md` on the best cell.
pub fn markdown(b: &BestColumn) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## The best-matching scan cell\n\nThe column \"best cell\" of the claims table judges \
         the claims a sweep decides on `{}` ({} disks × {} angles, run directory `{}`), the \
         best of {} complete scan cells by the rule of `paper/SENSITIVITY.md`: {} of the {} \
         claims {} reproduced, mean distance from the paper {:.2}. The default reading stays \
         the first column, as the one closest to the paper's text.\n",
        b.name,
        b.disks,
        b.angles,
        b.dir,
        b.complete_cells,
        b.score.together_reproduced,
        cells::TOGETHER.len(),
        cells::TOGETHER.join(", "),
        b.score.mean_distance
    );
    let _ = writeln!(
        s,
        "The paper's stated numbers, under the default run and under the best cell:\n\n\
         | quantity | paper | default | best cell | best cell against the paper |\n|---|---|---|---|---|"
    );
    for d in &b.departures {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            d.quantity, d.paper, d.default, d.best, d.best_by
        );
    }
    let _ = writeln!(
        s,
        "\nThe default is not moved to the best cell: it keeps the numbers the paper states (σ, and \
         the reading that makes c the main wall's sound speed), where a fitted cell departs from \
         them, as listed, to meet numbers the paper derives (τc, μ's level). The reasoning, with \
         the scan's numbers, is in `src/model/params.rs` (`UnitsReading`)."
    );
    let _ = writeln!(
        s,
        "\n### Which of the paper's numbers hold together\n\n{}\n\nFor each of the paper's \
         numbers, the complete cell that comes nearest, and the others there:\n",
        b.answers.join("\n\n")
    );
    for t in &b.tensions {
        let _ = writeln!(s, "- {t}");
    }
    let _ = writeln!(s);
    s
}
