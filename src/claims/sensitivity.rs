//! The sensitivity report (issue 11): every cell of a scan ([`crate::ensemble::scan`]) judged by
//! the project's judge, and how far each cell is from the paper.
//!
//! For each cell directory under the scan folder (a sweep directory with `run.json`) it reads
//! the per-angle statistics, judges every claim a single sweep can decide ([`SWEEP_CLAIMS`])
//! through one adapter ([`judge_sweep`]), and measures the cell's distance from the paper on
//! τc(0) (eq. 10's π √ln(4c/v_n) R/c, C15), e(0) (e_α = 0.95, C16), the peak of μ (position
//! against C5's Ψ1 = 3, value against the paper's eq. (11) curve) and the peak of e (position
//! against C4's Ψ1 = 6, value against eqs. (4)–(9) fed with eq. (11)'s μ), each peak the one
//! C4's and C5's rules judge (the maximum of the running mean). It writes
//! `sensitivity.json`, `SENSITIVITY.md` (the verdict matrix claims × cells, the distance table,
//! the small multiples of e(Ψ1) and μ(Ψ1) with the paper's theory, and the answer in words: which
//! cells make [`TOGETHER`] hold at once, or which of those claims pull against each other).

use crate::claims::judge::judge;
use crate::claims::ledger::{claims, AngleStats, ClaimInputs, ClaimResult, LedgerError, Verdict};
use crate::claims::mechanism::{alpha_rows, AlphaRow, C17Rule};
use crate::claims::reproduce::angle_stats;
use crate::claims::sweeps::{self, PeakOf};
use crate::ensemble::summary;
use crate::ensemble::EnsembleError;
use crate::files::write_atomic;
use crate::plot::scan::{heat_map, small_multiples, HeatRow, Panel};
use crate::plot::PlotError;
use crate::theory::{self, TanAlphaSign};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Claims one sweep can decide (those of the ledger are judged; C17 once it is there).
pub const SWEEP_CLAIMS: [&str; 9] = ["C3", "C4", "C5", "C6", "C7", "C13", "C15", "C16", "C17"];
/// The claims the report asks to hold together in one cell.
pub const TOGETHER: [&str; 6] = ["C3", "C4", "C5", "C7", "C15", "C16"];
/// Position of e's peak by claim C4, and of μ's by C5 (Ψ1).
pub const PAPER_E_PEAK_PSI: f64 = 6.0;
pub const PAPER_MU_PEAK_PSI: f64 = 3.0;
/// The paper's e(0): e_α of eq. (6) (C16).
pub const PAPER_E0: f64 = 0.95;
/// The columns of the distance table and heat map.
pub const DISTANCE_COLUMNS: [&str; 6] = [
    "τc(0)",
    "e(0)",
    "μ peak value",
    "μ peak Ψ1",
    "e peak value",
    "e peak Ψ1",
];
/// Fine grid for the peaks of the paper's curves (Ψ1 step).
pub const THEORY_GRID_STEP: f64 = 0.01;
/// Relative distance from the paper below which a cell is marked close, and above which far.
pub const CLOSE: f64 = 0.1;
pub const FAR: f64 = 0.3;

/// Files of the report.
pub const REPORT_JSON: &str = "sensitivity.json";
pub const REPORT_MD: &str = "SENSITIVITY.md";
pub const FIG_E: &str = "sensitivity_e.svg";
pub const FIG_MU: &str = "sensitivity_mu.svg";
pub const FIG_HEAT: &str = "sensitivity_distance.svg";

/// Errors of the report.
#[derive(Debug, thiserror::Error)]
pub enum SensitivityError {
    #[error(transparent)]
    Ensemble(#[from] EnsembleError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error(transparent)]
    Ledger(#[from] LedgerError),
    #[error("cannot read the scan folder {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("{0} holds no cell (no sub-folder with a run.json); run `restitution scan` first")]
    Empty(String),
    #[error("cannot write {path}: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
}

impl From<crate::files::WriteError> for SensitivityError {
    fn from(e: crate::files::WriteError) -> Self {
        Self::Write {
            path: e.path.display().to_string(),
            source: e.source,
        }
    }
}

/// The one adapter to the judge: every ledger claim on one sweep's per-angle statistics (the
/// sweep standing as the main run), at impact speed `speed` (c). Claims that need another stage
/// come out inconclusive; the caller keeps the ones a single sweep decides.
/// `alpha` is the sweep's measured tilt (C17), where its records have one.
pub fn judge_sweep(
    rows: &[AngleStats],
    speed: f64,
    alpha: Option<Vec<AlphaRow>>,
) -> Result<Vec<ClaimResult>, LedgerError> {
    let inputs = ClaimInputs {
        main: Some(rows.to_vec()),
        speed,
        alpha,
        ..ClaimInputs::default()
    };
    judge(&inputs)
}

/// One angle of a cell.
#[derive(Clone, Debug, Serialize)]
pub struct PerAngle {
    pub psi1: f64,
    pub e_mean: Option<f64>,
    pub e_se: Option<f64>,
    pub mu_mean: Option<f64>,
    pub mu_se: Option<f64>,
    pub tau_c_mean: Option<f64>,
    pub tau_c_se: Option<f64>,
    pub n_ok: usize,
    pub n_failed: usize,
}

/// A measured quantity beside the paper's.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Distance {
    pub ours: f64,
    pub paper: f64,
    /// ours / paper − 1.
    pub relative: f64,
}

fn distance(ours: f64, paper: f64) -> Option<Distance> {
    ours.is_finite().then(|| Distance {
        ours,
        paper,
        relative: ours / paper - 1.0,
    })
}

/// How far a cell is from the paper.
#[derive(Clone, Debug, Serialize)]
pub struct Distances {
    pub tau_c0: Option<Distance>,
    pub e0: Option<Distance>,
    pub mu_peak_value: Option<Distance>,
    pub mu_peak_psi: Option<Distance>,
    pub e_peak_value: Option<Distance>,
    pub e_peak_psi: Option<Distance>,
}

impl Distances {
    /// The six measures in the order of [`DISTANCE_COLUMNS`].
    pub fn all(&self) -> [Option<Distance>; 6] {
        [
            self.tau_c0,
            self.e0,
            self.mu_peak_value,
            self.mu_peak_psi,
            self.e_peak_value,
            self.e_peak_psi,
        ]
    }
}

/// One judged cell.
#[derive(Clone, Debug, Serialize)]
pub struct CellResult {
    pub name: String,
    pub dir: String,
    /// reading, roughness, contact_form, time_step, speed, and every field that differs between cells.
    pub params: BTreeMap<String, serde_json::Value>,
    pub disks: usize,
    pub points: [usize; 2],
    pub per_angle: Vec<PerAngle>,
    /// Claim id → verdict ("reproduced", "not reproduced", "inconclusive").
    pub verdicts: BTreeMap<String, String>,
    /// Claim id → what the judge measured.
    pub ours: BTreeMap<String, String>,
    pub distance: Distances,
    /// Wall time of the cell's scan runs (s), from `cell.json`, if present: the runs that
    /// finished the cell (a run stopped part-way writes none).
    pub wall_seconds: Option<f64>,
    /// The impacts' own wall times added up (core-seconds, from the records): the cell's cost
    /// however many runs it took.
    pub core_seconds: f64,
    /// Every (disk, angle) pair of the cell's design has a record (ok or failed).
    pub complete: bool,
    /// How well the cell matches the paper ([`match_score`]).
    pub score: MatchScore,
}

/// How well a cell matches the paper: the claims of [`TOGETHER`] it reproduces, and the mean
/// distance over the six measures of [`Distances`] (|ours/paper − 1|, each capped at
/// [`DISTANCE_CAP`]; a missing measure counts as the cap).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MatchScore {
    pub together_reproduced: usize,
    pub mean_distance: f64,
}

/// Cap of one measure in [`MatchScore::mean_distance`], so one measure cannot outweigh the rest.
pub const DISTANCE_CAP: f64 = 1.0;

/// The score of a cell with `verdicts` and `distance`.
pub fn match_score(verdicts: &BTreeMap<String, String>, d: &Distances) -> MatchScore {
    let reproduced = Verdict::Reproduced.to_string();
    let together_reproduced = TOGETHER
        .iter()
        .filter(|id| verdicts.get(**id) == Some(&reproduced))
        .count();
    let all = d.all();
    let sum: f64 = all
        .iter()
        .map(|m| m.map_or(DISTANCE_CAP, |m| m.relative.abs().min(DISTANCE_CAP)))
        .sum();
    MatchScore {
        together_reproduced,
        mean_distance: sum / all.len() as f64,
    }
}

/// The complete cells of several scans, one per name (the same axis values): where a
/// refinement repeats a cell, the copy with the most disks, then the most angles, stands for it;
/// on a full tie the first. Ordered by name.
pub fn most_disks_of_each<'a>(cells: impl IntoIterator<Item = &'a CellResult>) -> Vec<CellResult> {
    let mut by_name: BTreeMap<&str, &CellResult> = BTreeMap::new();
    for c in cells.into_iter().filter(|c| c.complete) {
        let size = |c: &CellResult| (c.disks, c.per_angle.len());
        match by_name.get(c.name.as_str()) {
            Some(kept) if size(kept) >= size(c) => {}
            _ => {
                by_name.insert(&c.name, c);
            }
        }
    }
    by_name.into_values().cloned().collect()
}

/// The best-matching complete cell: the most claims of [`TOGETHER`] reproduced, ties broken by
/// the smallest mean distance from the paper. Partial cells (a scan still running) take no part.
pub fn best_cell(cells: &[CellResult]) -> Option<&CellResult> {
    cells.iter().filter(|c| c.complete).min_by(|a, b| {
        b.score
            .together_reproduced
            .cmp(&a.score.together_reproduced)
            .then(a.score.mean_distance.total_cmp(&b.score.mean_distance))
    })
}

/// What `sensitivity.json` holds.
#[derive(Clone, Debug, Serialize)]
pub struct Sensitivity {
    pub program: String,
    pub version: String,
    pub scan_dir: String,
    pub claims: Vec<String>,
    pub cells: Vec<CellResult>,
    /// Complete cells where every claim of [`TOGETHER`] is reproduced.
    pub together: Vec<String>,
    /// For each pair of [`TOGETHER`], the complete cells where both are reproduced.
    pub co_holding: BTreeMap<String, BTreeMap<String, usize>>,
    /// The best-matching complete cell ([`best_cell`]), if any cell is complete.
    pub best: Option<String>,
    /// The answer in words.
    pub answer: String,
    /// For each of the paper's E, τc(0), e(0) and μ's peak, the complete cell nearest to it and
    /// the others there ([`crate::claims::best::tensions`]); empty without a validation report.
    pub tensions: Vec<String>,
}

/// Every cell directory under `scan_dir` (sub-folders with `run.json`), sorted by name.
pub fn cell_dirs(scan_dir: &Path) -> Result<Vec<PathBuf>, SensitivityError> {
    let read = |source| SensitivityError::Read {
        path: scan_dir.display().to_string(),
        source,
    };
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(scan_dir)
        .map_err(read)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join(crate::ensemble::SPEC_JSON).is_file())
        .collect();
    dirs.sort();
    Ok(dirs)
}

/// The largest running-free maximum of `f` on [0, 10] of the fine grid: (Ψ1, value).
fn curve_peak(f: impl Fn(f64) -> f64) -> (f64, f64) {
    let n = (theory::PSI1_MAX_PAPER / THEORY_GRID_STEP).round() as usize;
    (0..=n)
        .map(|k| k as f64 * THEORY_GRID_STEP)
        .map(|p| (p, f(p)))
        .filter(|(_, v)| v.is_finite())
        .fold(
            (0.0, f64::NEG_INFINITY),
            |a, b| if b.1 > a.1 { b } else { a },
        )
}

/// The peak (Ψ1, value) of the paper's eq. (11) μ at impact speed `speed` (e = 1).
pub fn paper_mu_peak(speed: f64) -> (f64, f64) {
    curve_peak(|p| paper_mu(p, speed))
}

/// The paper's μ(Ψ1): eq. (11) with its η0ρR and β, e = 1.
fn paper_mu(psi: f64, speed: f64) -> f64 {
    theory::toy_friction(
        psi,
        1.0,
        theory::ETA0_RHO_R_PAPER,
        theory::BETA_PAPER,
        speed,
    )
}

/// The paper's e(Ψ1) for a given μ: eqs. (4)–(9) with e_α = 0.95.
fn paper_e(psi: f64, mu: f64) -> f64 {
    theory::theory_restitution(
        psi,
        mu,
        theory::NU_PAPER,
        theory::E_ALPHA_PAPER,
        theory::XC_XA_PAPER,
        TanAlphaSign::Derived,
    )
}

/// The peaks of e and μ in a cell as the judge of C4 and C5 finds them
/// ([`sweeps::running_mean_peak`]: the maximum of the running mean, with those entries' numbers
/// from the ledger).
fn judged_peaks(rows: &[AngleStats]) -> Result<[Option<(f64, f64)>; 2], LedgerError> {
    let claims = claims();
    let find = |id: &str| {
        claims
            .iter()
            .find(|c| c.id == id)
            .ok_or_else(|| LedgerError::Numbers {
                id: id.into(),
                message: "the ledger has no such claim".into(),
            })
    };
    Ok([
        sweeps::running_mean_peak(find("C4")?, rows, PeakOf::E)?,
        sweeps::running_mean_peak(find("C5")?, rows, PeakOf::Mu)?,
    ])
}

fn judge_cell(dir: &Path, ids: &[String]) -> Result<CellResult, SensitivityError> {
    let (spec, rows, _) = angle_stats(dir)?;
    let s = summary::load(dir)?;
    let speed = spec.params.speed;
    let mut verdicts = BTreeMap::new();
    let mut ours = BTreeMap::new();
    // C17 with the ledger's ν of the lattice (a cell has no validation run of its own).
    let alpha = C17Rule::from_ledger()
        .ok()
        .map(|rule| alpha_rows(&s.rows, rule.nu_lattice, &rule));
    for r in judge_sweep(&rows, speed, alpha)? {
        if ids.contains(&r.id) {
            verdicts.insert(r.id.clone(), r.verdict.to_string());
            ours.insert(r.id, r.ours);
        }
    }
    let per_angle = s
        .rows
        .iter()
        .map(|r| PerAngle {
            psi1: r.psi1,
            e_mean: r.e.checked_mean(),
            e_se: r.e.checked_sem(),
            mu_mean: r.mu.checked_mean(),
            mu_se: r.mu.checked_sem(),
            tau_c_mean: r.tau_c.checked_mean(),
            tau_c_se: r.tau_c.checked_sem(),
            n_ok: r.n_ok,
            n_failed: r.n_failed,
        })
        .collect();
    let at0 = rows.iter().find(|r| r.psi1 == 0.0 && r.n > 0);
    let (_, mu_peak_paper) = curve_peak(|p| paper_mu(p, speed));
    let (_, e_peak_paper) = curve_peak(|p| paper_e(p, paper_mu(p, speed)));
    let [e_peak, mu_peak] = judged_peaks(&rows)?;
    let distance = Distances {
        tau_c0: at0.and_then(|r| distance(r.tau_c_mean, theory::contact_duration(speed))),
        e0: at0.and_then(|r| distance(r.e_mean, PAPER_E0)),
        mu_peak_value: mu_peak.and_then(|p| distance(p.1, mu_peak_paper)),
        mu_peak_psi: mu_peak.and_then(|p| distance(p.0, PAPER_MU_PEAK_PSI)),
        e_peak_value: e_peak.and_then(|p| distance(p.1, e_peak_paper)),
        e_peak_psi: e_peak.and_then(|p| distance(p.0, PAPER_E_PEAK_PSI)),
    };
    let params = serde_json::to_value(&spec.params).expect("serialisable");
    let mut picked = BTreeMap::new();
    for k in ["reading", "roughness", "contact_form", "time_step", "speed"] {
        picked.insert(k.to_string(), params[k].clone());
    }
    let complete = s.rows.iter().all(|r| r.n_ok + r.n_failed >= spec.disks);
    let core_seconds = crate::ensemble::records::read_records(dir, &spec)?
        .records
        .iter()
        .map(|r| r.wall_seconds)
        .filter(|w| w.is_finite())
        .sum();
    let score = match_score(&verdicts, &distance);
    let wall_seconds = std::fs::read_to_string(dir.join(crate::ensemble::scan::CELL_FILE))
        .ok()
        .and_then(|t| serde_json::from_str::<crate::ensemble::scan::CellRecord>(&t).ok())
        .map(|r| r.wall_seconds_total);
    Ok(CellResult {
        name: dir
            .file_name()
            .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into()),
        dir: dir.display().to_string(),
        params: picked,
        disks: spec.disks,
        points: [spec.params.disk_points, spec.params.wall_points],
        per_angle,
        verdicts,
        ours,
        distance,
        wall_seconds,
        core_seconds,
        complete,
        score,
    })
}

fn reproduced(c: &CellResult, id: &str) -> bool {
    c.verdicts.get(id).map(String::as_str) == Some(&Verdict::Reproduced.to_string()[..])
}

/// The order of cells in the report: the stiffness scale s of the reading (MODEL.md §6.1:
/// literal ≈ 0.005, lattice-sound 1, wall-sound ≈ 100, scale:s), the roughness, the contact law.
fn cell_order(p: &crate::model::params::ModelParams) -> (f64, f64, String) {
    use crate::model::params::UnitsReading;
    let s = match p.reading {
        UnitsReading::Literal => 0.005,
        UnitsReading::LatticeSound => 1.0,
        UnitsReading::WallSound => 100.0,
        UnitsReading::Scale(s) => s,
    };
    (s, p.roughness, format!("{:?}", p.contact_form))
}

/// Judges every cell of `scan_dir`.
pub fn analyse(scan_dir: &Path) -> Result<Sensitivity, SensitivityError> {
    let mut dirs = cell_dirs(scan_dir)?;
    // Softest to stiffest, then by roughness and contact law: the grid's own order.
    let mut keyed = dirs
        .drain(..)
        .map(|d| crate::ensemble::spec::RunSpec::load(&d).map(|s| (cell_order(&s.params), d)))
        .collect::<Result<Vec<_>, _>>()?;
    keyed.sort_by(|a, b| {
        a.0 .0
            .total_cmp(&b.0 .0)
            .then(a.0 .1.total_cmp(&b.0 .1))
            .then(a.0 .2.cmp(&b.0 .2))
            .then(a.1.cmp(&b.1))
    });
    let dirs: Vec<PathBuf> = keyed.into_iter().map(|(_, d)| d).collect();
    if dirs.is_empty() {
        return Err(SensitivityError::Empty(scan_dir.display().to_string()));
    }
    let ledger: Vec<String> = claims().into_iter().map(|c| c.id).collect();
    let ids: Vec<String> = SWEEP_CLAIMS
        .iter()
        .filter(|id| ledger.iter().any(|l| l == *id))
        .map(|s| s.to_string())
        .collect();
    let mut cells = dirs
        .iter()
        .map(|d| judge_cell(d, &ids))
        .collect::<Result<Vec<_>, _>>()?;
    // Every field that differs between cells joins the params shown.
    let specs: Vec<serde_json::Value> = dirs
        .iter()
        .map(|d| {
            crate::ensemble::spec::RunSpec::load(d)
                .map(|s| serde_json::to_value(&s.params).expect("serialisable"))
        })
        .collect::<Result<_, _>>()?;
    if let Some(first) = specs.first().and_then(|v| v.as_object()) {
        for key in first.keys() {
            if specs.iter().any(|s| s[key] != first[key]) {
                for (c, s) in cells.iter_mut().zip(&specs) {
                    c.params.insert(key.clone(), s[key].clone());
                }
            }
        }
    }
    // The answer speaks of complete cells only: a partial cell's verdicts may still move.
    let complete: Vec<CellResult> = cells.iter().filter(|c| c.complete).cloned().collect();
    let together: Vec<String> = complete
        .iter()
        .filter(|c| TOGETHER.iter().all(|id| reproduced(c, id)))
        .map(|c| c.name.clone())
        .collect();
    let mut co_holding = BTreeMap::new();
    for a in TOGETHER {
        let row: BTreeMap<String, usize> = TOGETHER
            .iter()
            .map(|b| {
                let n = complete
                    .iter()
                    .filter(|c| reproduced(c, a) && reproduced(c, b))
                    .count();
                (b.to_string(), n)
            })
            .collect();
        co_holding.insert(a.to_string(), row);
    }
    let answer = answer_text(&complete, &together, &co_holding);
    let best = best_cell(&cells).map(|c| c.name.clone());
    Ok(Sensitivity {
        program: env!("CARGO_PKG_NAME").into(),
        version: env!("CARGO_PKG_VERSION").into(),
        scan_dir: scan_dir.display().to_string(),
        claims: ids,
        cells,
        together,
        co_holding,
        best,
        answer,
        tensions: Vec::new(),
    })
}

fn answer_text(
    cells: &[CellResult],
    together: &[String],
    co: &BTreeMap<String, BTreeMap<String, usize>>,
) -> String {
    let list = TOGETHER.join(", ");
    if !together.is_empty() {
        return format!(
            "{} of {} complete cells make {list} hold together: {}.",
            together.len(),
            cells.len(),
            together.join(", ")
        );
    }
    let mut s = format!(
        "No complete cell of the {} makes {list} hold together. ",
        cells.len()
    );
    let holds: Vec<String> = TOGETHER
        .iter()
        .map(|id| format!("{id} in {}", co[*id][*id]))
        .collect();
    let _ = write!(s, "Each claim alone holds in: {}. ", holds.join(", "));
    // The most of them any one cell makes hold at once.
    let held = |c: &CellResult| -> Vec<&str> {
        TOGETHER
            .iter()
            .copied()
            .filter(|id| reproduced(c, id))
            .collect()
    };
    if let Some(most) = cells.iter().map(|c| held(c).len()).max().filter(|n| *n > 0) {
        let at: Vec<String> = cells
            .iter()
            .filter(|c| held(c).len() == most)
            .map(|c| format!("{} in `{}`", held(c).join(", "), c.name))
            .collect();
        let _ = write!(
            s,
            "At most {most} of the {} hold in one cell: {}. ",
            TOGETHER.len(),
            at.join("; ")
        );
    }
    let mut against = Vec::new();
    for (i, a) in TOGETHER.iter().enumerate() {
        for b in &TOGETHER[i + 1..] {
            let (na, nb, nab) = (co[*a][*a], co[*b][*b], co[*a][*b]);
            if na > 0 && nb > 0 && nab == 0 {
                against.push(format!("{a} and {b} ({na} and {nb} cells, never both)"));
            }
        }
    }
    if against.is_empty() {
        let never: Vec<&str> = TOGETHER
            .iter()
            .copied()
            .filter(|id| co[*id][*id] == 0)
            .collect();
        let _ = write!(
            s,
            "No two claims that hold somewhere exclude each other; {} hold{} in no cell.",
            if never.is_empty() {
                "all claims".to_string()
            } else {
                never.join(", ")
            },
            if never.len() == 1 { "s" } else { "" }
        );
    } else {
        let _ = write!(
            s,
            "Claims that pull against each other: {}.",
            against.join("; ")
        );
    }
    s
}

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
             take no part in the choice of the best-matching cell.\n",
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
                "**Best-matching cell: `{}`** ({} of the {} claims above reproduced, mean distance \
                 from the paper {:.2}; of {complete} complete cells). The rule: the most of {} \
                 reproduced, ties broken by the smallest mean of the six distances below (each \
                 |ours/paper − 1|, capped at {DISTANCE_CAP}).\n",
                b.name,
                b.score.together_reproduced,
                TOGETHER.len(),
                b.score.mean_distance,
                TOGETHER.join(", ")
            );
        }
        None => {
            let _ = writeln!(s, "No cell is complete yet: no best-matching cell.\n");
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
         `sensitivity.json` (`ours`).\n"
    );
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
    let _ = writeln!(
        s,
        "\n## Distance from the paper\n\nEach entry: this cell's value and its relative distance \
         from the paper's (🟩 within {:.0}%, 🟨 within {:.0}%, 🟥 beyond). The paper's values: \
         τc(0) = π √ln(4c/v_n) R/c (eq. 10; {speed_note:.2} at 0.1c, C15); e(0) = 0.95 (C16); the \
         peak of μ at Ψ1 = 3 (C5) with the value of the paper's eq. (11) curve (η0ρR = 0.18, \
         β = 0.21, e = 1); the peak of e at Ψ1 = 6 (C4) with the value of eqs. (4)–(9) \
         (e_α = 0.95) fed with that μ. A peak here is the one the verdicts judge: the \
         maximum of the running mean of C4's (e) or C5's (μ) rule.\n",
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
             the paper's theory (eqs. (4)–(9) with e_α = 0.95 and the cell's μ for e; eq. (11) \
             with η0ρR = 0.18, β = 0.21 and the cell's e for μ). Panels in the order of the \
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
                        theory::toy_friction(
                            a.psi1,
                            a.e_mean?,
                            theory::ETA0_RHO_R_PAPER,
                            theory::BETA_PAPER,
                            speed,
                        )
                    } else {
                        paper_e(a.psi1, a.mu_mean?)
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
    let mut r = analyse(scan_dir)?;
    if let Some(v) = validation {
        r.tensions = crate::claims::best::tensions_of(&r.cells, v)?;
    }
    std::fs::create_dir_all(out).map_err(|source| SensitivityError::Write {
        path: out.display().to_string(),
        source,
    })?;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(name: &str, reproduced: &[&str], tau_c0: f64, complete: bool) -> CellResult {
        let verdicts: BTreeMap<String, String> = TOGETHER
            .iter()
            .map(|id| {
                let v = if reproduced.contains(id) {
                    Verdict::Reproduced
                } else {
                    Verdict::NotReproduced
                };
                (id.to_string(), v.to_string())
            })
            .collect();
        let distance = Distances {
            tau_c0: distance(tau_c0, 6.0),
            e0: distance(0.95, PAPER_E0),
            mu_peak_value: None,
            mu_peak_psi: None,
            e_peak_value: None,
            e_peak_psi: None,
        };
        let score = match_score(&verdicts, &distance);
        CellResult {
            name: name.into(),
            dir: name.into(),
            params: BTreeMap::new(),
            disks: 20,
            points: [800, 4000],
            per_angle: Vec::new(),
            verdicts,
            ours: BTreeMap::new(),
            distance,
            wall_seconds: None,
            core_seconds: 0.0,
            complete,
            score,
        }
    }

    #[test]
    fn the_best_cell_holds_most_claims_then_lies_nearest_and_is_complete() {
        let cells = [
            cell("near", &["C3"], 6.1, true),
            cell("more-claims", &["C3", "C15"], 9.0, true),
            cell("more-claims-nearer", &["C3", "C16"], 7.0, true),
            cell("partial", &["C3", "C4", "C5"], 6.0, false),
        ];
        // Four measures missing count as the cap: (|7/6 − 1| + 0 + 4) / 6.
        let s = cells[2].score;
        assert_eq!(s.together_reproduced, 2);
        assert!((s.mean_distance - (1.0 / 6.0 + 4.0) / 6.0).abs() < 1e-12);
        assert_eq!(best_cell(&cells).unwrap().name, "more-claims-nearer");
        assert_eq!(best_cell(&cells[..1]).unwrap().name, "near");
        assert!(best_cell(&cells[3..]).is_none());
    }

    #[test]
    fn a_refined_cell_stands_for_the_same_cell_with_fewer_disks() {
        let scan = cell("s300", &["C3"], 6.3, true);
        let mut refined = cell("s300", &["C3"], 6.4, true);
        refined.disks = 50;
        let mut partial = cell("s450", &["C3"], 6.0, false);
        partial.disks = 50;
        let kept = most_disks_of_each([&scan, &refined, &partial, &cell("s200", &[], 7.0, true)]);
        let names: Vec<(&str, usize)> = kept.iter().map(|c| (c.name.as_str(), c.disks)).collect();
        assert_eq!(names, [("s200", 20), ("s300", 50)]);
        // The order of the scans does not matter.
        assert_eq!(most_disks_of_each([&refined, &scan])[0].disks, 50);
    }
}
