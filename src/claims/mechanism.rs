//! Claim C17, the theory's mechanism measured: does the wall's surface under the contact tilt by
//! the α of eq. (5)?
//!
//! At maximum compression each impact records the tilt of the deformed wall surface over the
//! contact AB ([`crate::model::tilt`]): tan α_chord (chord between the interpolated heights at
//! x_a and x_b) and tan α_fit (least-squares slope of the surface points in [x_a, x_b]), both
//! along the sliding direction t, and the signed x_c − x_a. Per Ψ1 this module sets beside their
//! means and standard errors:
//! - eq. (5) as printed, tan α = (2θ − 1)/(2 − 2θ) · |x_c − x_a|/R with θ of eq. (4) from the
//!   measured mean μ and mean |x_c − x_a|, for the lattice's own ν (measured, ≈ 0.287) and the
//!   paper's ν = 0.075. With the paper's definition tan α ≡ (f(x_b) − f(x_a))/l and x_a < x_b
//!   along the motion, A is the trailing end and this sign follows; it is ≤ 0 (a surface falling
//!   ahead of the disk);
//! - e_theory(α_measured): eqs. (6)–(9) ([`theory::restitution_at_tan_alpha`]) at the measured
//!   mean tan α_fit and μ, with e_α = the measured e at Ψ1 = 0 (the limit α → 0, where eq. (6)
//!   gives e = e_α), and the share of the rise e − e_α that it explains,
//!   (e_theory − e_α)/(e − e_α).
//!
//! The rule's numbers are in the C17 entry of `paper/claims.toml` (table `numbers`, read by
//! [`C17Rule::from_ledger`]); `judge_c17` applies them, [`markdown`] writes the per-Ψ1 table
//! and paragraph of `REPRODUCTION.md`, [`evaluate`] reads a run directory and draws
//! `fig_alpha.{svg,png}`.

use crate::claims::ledger::{Claim, ClaimInputs, ClaimResult, LedgerError, Verdict, CLAIMS_TOML};
use crate::ensemble::summary::{self, AngleSummary};
use crate::plot::alpha::{fig_alpha, AlphaCurve, AlphaFigure};
use crate::plot::PlotError;
use crate::stats::Stat;
use crate::theory::{self, MuAlphaForm, TanAlphaSign, NU_PAPER};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The ledger id of this claim.
pub const CLAIM_ID: &str = "C17";
/// File stem of the figure (measured tan α against Ψ1 with eq. (5)).
pub const FIG_ALPHA: &str = "fig_alpha";

/// The numbers of C17's rule, from its ledger entry (`[claim.numbers]`).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct C17Rule {
    /// Oblique angles judged: Ψ1 ≥ this.
    pub psi1_min: f64,
    /// Impacts with a measured tilt an angle needs to count.
    pub min_n: usize,
    /// Standard errors a mean tan α must clear to have a sign.
    pub sign_se: f64,
    /// Largest factor between the measured |tan α| and eq. (5)'s (either way).
    pub magnitude_factor: f64,
    /// Share of the judged angles at which the condition must hold.
    pub angle_fraction: f64,
    /// The lattice's Poisson ratio, used when no validation run supplies a measured one.
    pub nu_lattice: f64,
}

impl C17Rule {
    /// The numbers of the C17 entry of the compiled-in ledger.
    pub fn from_ledger() -> Result<C17Rule, String> {
        Self::from_toml(CLAIMS_TOML)
    }

    /// The numbers of the C17 entry of a ledger text.
    pub fn from_toml(text: &str) -> Result<C17Rule, String> {
        let v: toml::Value = toml::from_str(text).map_err(|e| e.to_string())?;
        let entry = v
            .get("claim")
            .and_then(|c| c.as_array())
            .and_then(|a| {
                a.iter()
                    .find(|c| c.get("id").and_then(|i| i.as_str()) == Some(CLAIM_ID))
            })
            .ok_or_else(|| format!("the ledger has no {CLAIM_ID}"))?;
        let numbers = entry
            .get("numbers")
            .ok_or_else(|| format!("{CLAIM_ID} has no [claim.numbers]"))?;
        numbers
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| e.to_string())
    }
}

/// Measured and predicted tilt at one Ψ1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AlphaRow {
    pub psi1: f64,
    pub e: Stat,
    pub mu: Stat,
    pub tan_alpha_chord: Stat,
    pub tan_alpha_fit: Stat,
    pub xc_minus_xa: Stat,
    /// Eq. (5) as printed at the measured μ and |x_c − x_a|, lattice ν and paper ν.
    pub eq5_lattice: Option<f64>,
    pub eq5_paper: Option<f64>,
    /// Eqs. (6)–(9) at the measured tan α_fit (and tan α_chord), e_α = e(Ψ1 = 0).
    pub e_theory_fit: Option<f64>,
    pub e_theory_chord: Option<f64>,
    /// (e_theory_fit − e_α)/(e − e_α), where e − e_α clears `sign_se` standard errors.
    pub explained: Option<f64>,
}

/// What the data say about the sign of tan α.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SignFinding {
    /// tan α ≤ 0 along the motion, as eq. (5) is printed ([`TanAlphaSign::AsPrinted`]).
    AsPrinted,
    /// tan α ≥ 0: a surface rising ahead of the disk ([`TanAlphaSign::Derived`]).
    Ramp,
    /// Neither sign holds at the rule's share of the oblique angles.
    Open,
    /// No tilt was measured.
    NoData,
}

impl SignFinding {
    /// The theory's sign option this finding selects, if it selects one.
    pub fn sign(self) -> Option<TanAlphaSign> {
        match self {
            Self::AsPrinted => Some(TanAlphaSign::AsPrinted),
            Self::Ramp => Some(TanAlphaSign::Derived),
            Self::Open | Self::NoData => None,
        }
    }
}

/// C17 on one run: the rows, the sign found and the verdict.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mechanism {
    pub dir: String,
    pub rule: C17Rule,
    /// ν used for the lattice curve, and where it came from.
    pub nu_lattice: f64,
    pub nu_source: String,
    /// e at Ψ1 = 0, the e_α of e_theory.
    pub e_alpha: Option<f64>,
    pub rows: Vec<AlphaRow>,
    pub sign: SignFinding,
}

fn opt_mean(s: &Stat) -> Option<f64> {
    s.checked_mean()
}

/// The rows of C17 from a run's per-angle summaries, with `nu_lattice` for eq. (5).
pub fn alpha_rows(rows: &[AngleSummary], nu_lattice: f64, rule: &C17Rule) -> Vec<AlphaRow> {
    let e_alpha = rows
        .iter()
        .find(|r| r.psi1 == 0.0)
        .and_then(|r| r.e.checked_mean());
    rows.iter()
        .map(|r| {
            let eq5 = |nu: f64| -> Option<f64> {
                let (mu, xc) = (opt_mean(&r.mu)?, opt_mean(&r.xc_minus_xa)?);
                let t = theory::tan_alpha(theory::theta(nu, mu), xc, TanAlphaSign::AsPrinted);
                t.is_finite().then_some(t)
            };
            let e_th = |s: &Stat| -> Option<f64> {
                let e = theory::restitution_at_tan_alpha(
                    r.psi1,
                    opt_mean(&r.mu)?,
                    e_alpha?,
                    opt_mean(s)?,
                    MuAlphaForm::AsPrinted,
                );
                e.is_finite().then_some(e)
            };
            let e_theory_fit = e_th(&r.tan_alpha_fit);
            let explained = (|| {
                let (ea, e, th) = (e_alpha?, r.e.checked_mean()?, e_theory_fit?);
                let rise = e - ea;
                (rise.abs() > rule.sign_se * r.e.checked_sem()?).then(|| (th - ea) / rise)
            })();
            AlphaRow {
                psi1: r.psi1,
                e: r.e,
                mu: r.mu,
                tan_alpha_chord: r.tan_alpha_chord,
                tan_alpha_fit: r.tan_alpha_fit,
                xc_minus_xa: r.xc_minus_xa,
                eq5_lattice: eq5(nu_lattice),
                eq5_paper: eq5(NU_PAPER),
                e_theory_fit,
                e_theory_chord: e_th(&r.tan_alpha_chord),
                explained,
            }
        })
        .collect()
}

/// The oblique rows the rule judges: Ψ1 ≥ `psi1_min` with at least `min_n` fitted tilts.
fn judged<'a>(rows: &'a [AlphaRow], rule: &C17Rule) -> Vec<&'a AlphaRow> {
    rows.iter()
        .filter(|r| r.psi1 >= rule.psi1_min && r.tan_alpha_fit.n >= rule.min_n)
        .collect()
}

/// +1 or −1 when the mean tan α_fit clears `sign_se` standard errors, 0 otherwise.
fn significant_sign(r: &AlphaRow, rule: &C17Rule) -> i8 {
    let s = &r.tan_alpha_fit;
    match s.checked_sem() {
        Some(se) if s.mean > rule.sign_se * se => 1,
        Some(se) if s.mean < -rule.sign_se * se => -1,
        _ => 0,
    }
}

/// The sign of tan α the data support: one sign significant at `angle_fraction` of the judged
/// angles (and the other at none).
pub fn sign_finding(rows: &[AlphaRow], rule: &C17Rule) -> SignFinding {
    let j = judged(rows, rule);
    if j.is_empty() {
        return SignFinding::NoData;
    }
    let need = rule.angle_fraction * j.len() as f64;
    let pos = j.iter().filter(|r| significant_sign(r, rule) > 0).count();
    let neg = j.iter().filter(|r| significant_sign(r, rule) < 0).count();
    if pos as f64 >= need && neg == 0 {
        SignFinding::Ramp
    } else if neg as f64 >= need && pos == 0 {
        SignFinding::AsPrinted
    } else {
        SignFinding::Open
    }
}

/// Whether |tan α_fit| is within `magnitude_factor` of |eq. (5)| (lattice ν), allowing
/// `sign_se` standard errors either way.
fn magnitude_agrees(r: &AlphaRow, rule: &C17Rule) -> Option<bool> {
    let p = r.eq5_lattice?.abs();
    let (m, se) = (r.tan_alpha_fit.mean.abs(), r.tan_alpha_fit.checked_sem()?);
    let f = rule.magnitude_factor;
    Some(m + rule.sign_se * se >= p / f && m - rule.sign_se * se <= p * f)
}

fn result(c: &Claim, ours: String, verdict: Verdict, reason: String) -> ClaimResult {
    ClaimResult {
        id: c.id.clone(),
        statement: c.statement.clone(),
        paper: "tan α of eq. (5) (≤ 0 along the motion as printed)".into(),
        ours,
        verdict,
        reason,
    }
}

/// Judges C17 on the rows of a run: at each judged angle (Ψ1 ≥ `psi1_min`, n ≥ `min_n`) the
/// measured mean tan α_fit must have eq. (5)'s printed sign by `sign_se` standard errors and a
/// magnitude within `magnitude_factor` of eq. (5) with the lattice's ν; reproduced when both hold
/// at `angle_fraction` of the judged angles, not reproduced when the opposite sign is significant
/// there or the sign agrees but the magnitude does not, inconclusive otherwise (and for a run
/// without the α columns).
pub fn judge_c17(rows: &[AlphaRow], claim: &Claim, rule: &C17Rule) -> ClaimResult {
    if rows.iter().all(|r| r.tan_alpha_fit.n == 0) {
        return result(
            claim,
            "not measured".into(),
            Verdict::Inconclusive,
            "no α columns in this run (impacts recorded before tan α was measured); rerun the sweep"
                .into(),
        );
    }
    let j = judged(rows, rule);
    if j.is_empty() {
        return result(
            claim,
            "too few impacts".into(),
            Verdict::Inconclusive,
            format!(
                "no angle Ψ1 ≥ {} has {} impacts with a fitted tilt",
                rule.psi1_min, rule.min_n
            ),
        );
    }
    let need = rule.angle_fraction * j.len() as f64;
    let same = j.iter().filter(|r| significant_sign(r, rule) < 0).count();
    let opposite = j.iter().filter(|r| significant_sign(r, rule) > 0).count();
    let both = j
        .iter()
        .filter(|r| significant_sign(r, rule) < 0 && magnitude_agrees(r, rule) == Some(true))
        .count();
    // Angles where the tilt is smaller than eq. (5) allows by more than its factor, beyond
    // `sign_se` standard errors: reported, not a verdict of its own.
    let too_small = j
        .iter()
        .filter(|r| {
            let (Some(p), Some(se)) = (r.eq5_lattice, r.tan_alpha_fit.checked_sem()) else {
                return false;
            };
            r.tan_alpha_fit.mean.abs() + rule.sign_se * se < p.abs() / rule.magnitude_factor
        })
        .count();
    let mean_fit = j.iter().map(|r| r.tan_alpha_fit.mean).sum::<f64>() / j.len() as f64;
    let mean_eq5 = j.iter().filter_map(|r| r.eq5_lattice).sum::<f64>() / j.len() as f64;
    let ours = format!(
        "tan α_fit averages {mean_fit:+.3} over Ψ1 ≥ {} (eq. (5), lattice ν: {mean_eq5:+.3}); \
         printed sign at {same}, opposite at {opposite} of {} angles",
        rule.psi1_min,
        j.len()
    );
    let (verdict, why) = if both as f64 >= need {
        (
            Verdict::Reproduced,
            format!(
                "sign and size (factor {}) agree at {both} of {} angles",
                rule.magnitude_factor,
                j.len()
            ),
        )
    } else if opposite as f64 >= need {
        (
            Verdict::NotReproduced,
            format!(
                "the surface rises ahead of the disk (tan α > 0 by {} SE) at {opposite} of {} angles: the opposite of eq. (5) as printed",
                rule.sign_se,
                j.len()
            ),
        )
    } else if same as f64 >= need {
        (
            Verdict::NotReproduced,
            format!(
                "the sign agrees at {same} of {} angles but the size is within a factor {} at only {both}",
                j.len(),
                rule.magnitude_factor
            ),
        )
    } else {
        (
            Verdict::Inconclusive,
            format!(
                "neither sign is significant ({} SE) at the rule's share ({}) of the {} angles \
                 (printed at {same}, opposite at {opposite}); |tan α_fit| lies significantly \
                 below |eq. (5)|/{} at {too_small} of them",
                rule.sign_se,
                rule.angle_fraction,
                j.len(),
                rule.magnitude_factor
            ),
        )
    };
    result(claim, ours, verdict, why)
}

/// The C17 entry of the ledger.
pub fn ledger_claim() -> Option<Claim> {
    crate::claims::ledger::claims()
        .into_iter()
        .find(|c| c.id == CLAIM_ID)
}

/// C17 where only the general judge's inputs are at hand (no run directory): inconclusive.
/// C17's entry in the judge's table: the rule's numbers from the ledger entry, the main run's
/// tilt rows from the inputs ([`ClaimInputs::alpha`]); inconclusive without them.
pub fn rotated_normal(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let rule: C17Rule = c.numbers()?;
    Ok(match &x.alpha {
        Some(rows) => judge_c17(rows, c, &rule),
        None => without_run(c),
    })
}

pub fn without_run(claim: &Claim) -> ClaimResult {
    result(
        claim,
        "not measured".into(),
        Verdict::Inconclusive,
        format!(
            "C17 is judged on the main run's tilt columns (`judge_c17`); see `{}`",
            claim.command
        ),
    )
}

/// The figure's data: measured chord and fit (mean ± SE) and the curves of eq. (5), both signs,
/// lattice and paper ν.
pub fn figure(m: &Mechanism, about: &str) -> AlphaFigure {
    let pts = |f: fn(&AlphaRow) -> &Stat| -> Vec<(f64, f64, Option<f64>)> {
        m.rows
            .iter()
            .filter_map(|r| {
                let s = f(r);
                Some((r.psi1, s.checked_mean()?, s.checked_sem()))
            })
            .collect()
    };
    let curve = |f: fn(&AlphaRow) -> Option<f64>, sign: f64| -> Vec<(f64, f64)> {
        m.rows
            .iter()
            .filter_map(|r| Some((r.psi1, sign * f(r)?)))
            .collect()
    };
    let nu = m.nu_lattice;
    AlphaFigure {
        title: format!("tan α at maximum compression ({about})"),
        chord: pts(|r| &r.tan_alpha_chord),
        fit: pts(|r| &r.tan_alpha_fit),
        curves: vec![
            AlphaCurve {
                label: format!("eq. (5) as printed, lattice ν = {nu:.3}"),
                points: curve(|r| r.eq5_lattice, 1.0),
                colour: 0,
                dashed: false,
            },
            AlphaCurve {
                label: format!("eq. (5) as printed, paper ν = {NU_PAPER}"),
                points: curve(|r| r.eq5_paper, 1.0),
                colour: 1,
                dashed: false,
            },
            AlphaCurve {
                label: format!("opposite sign, lattice ν = {nu:.3}"),
                points: curve(|r| r.eq5_lattice, -1.0),
                colour: 0,
                dashed: true,
            },
            AlphaCurve {
                label: format!("opposite sign, paper ν = {NU_PAPER}"),
                points: curve(|r| r.eq5_paper, -1.0),
                colour: 1,
                dashed: true,
            },
        ],
    }
}

/// Reads the run in `dir`, judges C17, and draws `fig_alpha.{svg,png}` into `out` when the run
/// has measured tilts. `nu_measured` is the validation suite's ν (the ledger's `nu_lattice` is
/// used without it). None when `dir` holds no run.
pub fn evaluate(
    dir: &Path,
    nu_measured: Option<f64>,
    out: &Path,
) -> Result<Option<(Mechanism, Vec<PathBuf>)>, PlotError> {
    if !dir.join("run.json").exists() {
        return Ok(None);
    }
    let Ok(rule) = C17Rule::from_ledger() else {
        return Ok(None);
    };
    let s = summary::load(dir)?;
    let (nu, nu_source) = match nu_measured {
        Some(nu) => (nu, "measured by the validation suite".to_string()),
        None => (rule.nu_lattice, "the ledger's nu_lattice".to_string()),
    };
    let rows = alpha_rows(&s.rows, nu, &rule);
    let m = Mechanism {
        dir: dir.display().to_string(),
        e_alpha: rows
            .iter()
            .find(|r| r.psi1 == 0.0)
            .and_then(|r| r.e.checked_mean()),
        sign: sign_finding(&rows, &rule),
        rule,
        nu_lattice: nu,
        nu_source,
        rows,
    };
    let mut files = Vec::new();
    if m.rows.iter().any(|r| r.tan_alpha_fit.n > 0) {
        let about = format!(
            "{}+{} points, {} disks/angle",
            s.spec.params.disk_points, s.spec.params.wall_points, s.spec.disks
        );
        std::fs::create_dir_all(out).map_err(|e| PlotError::Draw {
            path: out.display().to_string(),
            message: e.to_string(),
        })?;
        files = fig_alpha(&figure(&m, &about), &out.join(FIG_ALPHA))?;
    }
    Ok(Some((m, files)))
}

fn pm(s: &Stat, d: usize) -> String {
    match (s.checked_mean(), s.checked_sem()) {
        (None, _) => "–".into(),
        (Some(m), None) => format!("{m:+.d$}"),
        (Some(m), Some(se)) => format!("{m:+.d$} ± {se:.d$}"),
    }
}

fn o(v: Option<f64>, d: usize) -> String {
    v.map_or("–".into(), |v| format!("{v:.d$}"))
}

/// The C17 section of `REPRODUCTION.md`: the per-Ψ1 table (measured tan α chord and fit, mean ±
/// SE; eq. (5) as printed for both ν; e, e_theory(α_fit) and the share of e − e_α explained) and
/// a paragraph with the sign found and `c17`, the judge's ruling.
pub fn markdown(m: &Mechanism, c17: &ClaimResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## C17: the tilt of the wall under the contact (eq. 5), measured\n\n\
         Run directory: `{}`. At maximum compression, tan α along the motion from the deformed \
         wall surface over the contact [x_a, x_b]: the chord between the interpolated heights and \
         the least-squares slope of the surface points (mean ± SE over disks). Eq. (5) as printed \
         (A the trailing end, tan α ≤ 0) at the measured mean μ and |x_c − x_a|, for the \
         lattice's ν = {:.3} ({}) and the paper's ν = {}. e_th: eqs. (6)–(9) at the measured \
         tan α_fit and μ with e_α = e(Ψ1 = 0) = {}; share = (e_th − e_α)/(e − e_α), shown where \
         e − e_α clears {} SE.\n",
        m.dir,
        m.nu_lattice,
        m.nu_source,
        NU_PAPER,
        o(m.e_alpha, 3),
        m.rule.sign_se
    );
    let _ = writeln!(
        s,
        "| Ψ1 | n | μ | x_c − x_a (R) | tan α chord | tan α fit | eq. (5), lattice ν | eq. (5), ν = 0.075 | e | e_th(α_fit) | share of e − e_α |\n\
         |---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &m.rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.psi1,
            r.tan_alpha_fit.n,
            o(r.mu.checked_mean(), 3),
            pm(&r.xc_minus_xa, 3),
            pm(&r.tan_alpha_chord, 3),
            pm(&r.tan_alpha_fit, 3),
            r.eq5_lattice.map_or("–".into(), |v| format!("{v:+.3}")),
            r.eq5_paper.map_or("–".into(), |v| format!("{v:+.3}")),
            pm(&r.e, 3),
            o(r.e_theory_fit, 3),
            o(r.explained, 2),
        );
    }
    let sign = match m.sign {
        SignFinding::Ramp => "the surface rises ahead of the disk (tan α > 0): the opposite of eq. (5) as printed, the `Derived` sign of `TanAlphaSign`",
        SignFinding::AsPrinted => "the surface falls ahead of the disk (tan α < 0), as eq. (5) is printed (`TanAlphaSign::AsPrinted`)",
        SignFinding::Open => "neither sign holds at the rule's share of the oblique angles: the sign stays open",
        SignFinding::NoData => "no angle has enough impacts with a fitted tilt to decide it",
    };
    let shares: Vec<f64> = m
        .rows
        .iter()
        .filter(|r| r.psi1 >= m.rule.psi1_min)
        .filter_map(|r| r.explained)
        .collect();
    let share = if shares.is_empty() {
        String::new()
    } else {
        format!(
            " Over Ψ1 ≥ {}, the measured rotation explains on average {:.2} of the rise e − e_α \
             (range {:.2} to {:.2}).",
            m.rule.psi1_min,
            shares.iter().sum::<f64>() / shares.len() as f64,
            shares.iter().cloned().fold(f64::INFINITY, f64::min),
            shares.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        )
    };
    let _ = writeln!(
        s,
        "\n**Sign of tan α, from these data:** {sign}.{share} Verdict on C17: **{}** ({}).\n\n\
         ![tan α against Ψ1]({FIG_ALPHA}.svg)\n",
        c17.verdict, c17.reason
    );
    s
}
