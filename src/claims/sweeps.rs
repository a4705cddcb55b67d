//! The rules of the claims judged on the sweeps (C3–C13, C15, C16 of `paper/claims.toml`): one
//! function per claim, each reading its numbers from the ledger entry's `numbers` table.
//!
//! Shared tools: the running mean of an observable over neighbouring angles and the peak of that
//! curve ([`peak`]), and the weighted least-squares slope with its standard error ([`slope`]).
//! An angle enters a rule only with at least the rule's `min_impacts` finished impacts (C9 also
//! asks that they be a share of the impacts run, so that a few survivors do not decide it).

use crate::claims::judge::{holds, missing, paper_text, result};
use crate::claims::ledger::{AngleStats, Claim, ClaimInputs, ClaimResult, LedgerError, Verdict};
use crate::theory::{self, TanAlphaSign};
use serde::Deserialize;

/// Two grid angles closer than this are the same angle (the grids are multiples of 0.5).
const SAME_ANGLE: f64 = 1e-9;
/// Fewest points of a line fit with a standard error: two points fit any line exactly.
const MIN_POINTS_FOR_SLOPE: usize = 3;
/// A standard error of zero would make a weight infinite; below this it counts as this.
const SE_FLOOR: f64 = 1e-6;

/// Mean of the `points` neighbours centred on each angle (fewer at the ends; `points` odd) and
/// its standard error.
fn smoothed(
    rows: &[AngleStats],
    points: usize,
    get: impl Fn(&AngleStats) -> (f64, f64),
) -> Vec<(f64, f64, f64)> {
    let half = points / 2;
    (0..rows.len())
        .map(|k| {
            let lo = k.saturating_sub(half);
            let hi = (k + half).min(rows.len() - 1);
            let m = (hi - lo + 1) as f64;
            let (s, v) = rows[lo..=hi]
                .iter()
                .map(&get)
                .fold((0.0, 0.0), |(s, v), (x, se)| (s + x, v + se * se));
            (rows[k].psi1, s / m, v.sqrt() / m)
        })
        .collect()
}

/// How a peak is located: the width of the running mean and the family-wise level at which
/// an angle counts as significantly below the maximum.
#[derive(Clone, Copy, Debug)]
struct PeakSpec {
    running_mean_points: usize,
    family_alpha: f64,
}

/// One-sided standard-normal quantile for `comparisons` tests sharing the family-wise level
/// `family_alpha` (Bonferroni): each test is run at `family_alpha / comparisons`.
pub fn bonferroni_z(family_alpha: f64, comparisons: usize) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    Normal::standard().inverse_cdf(1.0 - family_alpha / comparisons.max(1) as f64)
}

/// The peak of a smoothed curve, with the set of angles that may hold it.
#[derive(Clone, Debug)]
struct Peak {
    psi1: f64,
    /// Neither the first nor the last angle can hold the maximum: both lie significantly
    /// below it (at the family-wise level).
    interior: bool,
    value: f64,
    se: f64,
    /// The z every comparison with the maximum clears (Bonferroni over the other angles).
    z: f64,
    /// The angles not significantly below the maximum: a confidence set for the position of
    /// the peak at the family-wise level, which accounts for comparing every angle with the
    /// best one (the maximum itself included).
    tied: Vec<f64>,
}

impl Peak {
    /// The tied angles as ranges of consecutive grid angles, e.g. "5.5–7, 9".
    fn tied_text(&self, step: f64) -> String {
        let mut parts: Vec<String> = Vec::new();
        let mut k = 0;
        while k < self.tied.len() {
            let mut j = k;
            while j + 1 < self.tied.len() && self.tied[j + 1] - self.tied[j] <= step + SAME_ANGLE {
                j += 1;
            }
            parts.push(if j == k {
                format!("{}", self.tied[k])
            } else {
                format!("{}–{}", self.tied[k], self.tied[j])
            });
            k = j + 1;
        }
        parts.join(", ")
    }
}

/// The maximum of the running mean of `get` and its confidence set: an angle is tied with the
/// maximum unless the maximum exceeds it by more than z combined standard errors, z the
/// Bonferroni quantile of `spec.family_alpha` over the other angles. Neighbouring running means
/// share impacts and every angle reuses the same disks, so the tests are positively correlated
/// and Bonferroni is conservative (the set errs on the wide side).
fn peak(
    rows: &[AngleStats],
    spec: PeakSpec,
    get: impl Fn(&AngleStats) -> (f64, f64),
) -> Option<Peak> {
    if rows.len() < spec.running_mean_points.max(MIN_POINTS_FOR_SLOPE) {
        return None;
    }
    let s = smoothed(rows, spec.running_mean_points, &get);
    let &(psi1, value, se) = s.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    let z = bonferroni_z(spec.family_alpha, s.len() - 1);
    let below = |q: &(f64, f64, f64)| value - q.1 > z * (se * se + q.2 * q.2).sqrt();
    let tied: Vec<f64> = s.iter().filter(|q| !below(q)).map(|q| q.0).collect();
    let interior = below(s.first()?) && below(s.last()?);
    Some(Peak {
        psi1,
        interior,
        value,
        se,
        z,
        tied,
    })
}

/// Weighted least-squares slope of y over x with its standard error.
fn slope(points: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
    if points.len() < MIN_POINTS_FOR_SLOPE {
        return None;
    }
    let w: Vec<f64> = points
        .iter()
        .map(|p| 1.0 / (p.2 * p.2).max(1e-300))
        .collect();
    let sw: f64 = w.iter().sum();
    let sx: f64 = points.iter().zip(&w).map(|(p, w)| w * p.0).sum();
    let sy: f64 = points.iter().zip(&w).map(|(p, w)| w * p.1).sum();
    let sxx: f64 = points.iter().zip(&w).map(|(p, w)| w * p.0 * p.0).sum();
    let sxy: f64 = points.iter().zip(&w).map(|(p, w)| w * p.0 * p.1).sum();
    let d = sw * sxx - sx * sx;
    if d <= 0.0 {
        return None;
    }
    Some(((sw * sxy - sx * sy) / d, (sw / d).sqrt()))
}

/// An observable of an angle's statistics: (mean, standard error).
type Observable = fn(&AngleStats) -> (f64, f64);

fn e_of(r: &AngleStats) -> (f64, f64) {
    (r.e_mean, r.e_sem())
}

fn mu_of(r: &AngleStats) -> (f64, f64) {
    (r.mu_mean, r.mu_sem())
}

/// The angles of a sweep with at least `min_impacts` finished impacts.
fn ok_rows(rows: Option<&[AngleStats]>, min_impacts: usize) -> Option<Vec<AngleStats>> {
    rows.map(|rows| {
        rows.iter()
            .copied()
            .filter(|r| r.n >= min_impacts)
            .collect()
    })
}

/// The same angle of another sweep.
fn same_angle(rows: &[AngleStats], psi1: f64) -> Option<&AngleStats> {
    rows.iter().find(|m| (m.psi1 - psi1).abs() < SAME_ANGLE)
}

/// The numbers of C3.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RisesNumbers {
    significance_se: f64,
    min_impacts: usize,
}

/// C3: the largest mean e exceeds 1 significantly, and e rises up to it.
pub fn e_rises_past_one(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: RisesNumbers = c.numbers()?;
    let Some(rows) = ok_rows(x.main.as_deref(), p.min_impacts) else {
        return Ok(missing(c, "the main sweep"));
    };
    let Some((kmax, top)) = rows
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.e_mean.total_cmp(&b.1.e_mean))
    else {
        return Ok(missing(c, "the main sweep"));
    };
    let above = top.e_mean - 1.0 > p.significance_se * top.e_sem();
    let rising = slope(
        &rows[..=kmax]
            .iter()
            .map(|r| (r.psi1, r.e_mean, r.e_sem()))
            .collect::<Vec<_>>(),
    );
    let ours = format!(
        "max e = {:.3} ± {:.3} at Ψ1 = {}; slope on [0, {}] = {}",
        top.e_mean,
        top.e_sem(),
        top.psi1,
        top.psi1,
        rising.map_or("n/a".into(), |(s, se)| format!("{s:.4} ± {se:.4}"))
    );
    let rises = rising.is_some_and(|(s, se)| s > p.significance_se * se);
    let verdict = match (above, rises) {
        (true, true) => Verdict::Reproduced,
        _ if rising.is_none() => Verdict::Inconclusive,
        _ => Verdict::NotReproduced,
    };
    let k = p.significance_se;
    let reason = format!("e above 1 by {k} SE: {above}; rising by {k} SE: {rises}");
    Ok(result(c, paper_text(c), ours, verdict, reason))
}

/// The numbers of C4 and C5.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PeakNumbers {
    window: [f64; 2],
    running_mean_points: usize,
    family_alpha: f64,
    min_impacts: usize,
}

/// Checks a running-mean width (odd) and a family-wise level (in (0, 1)).
fn check_peak_numbers(c: &Claim, points: usize, alpha: f64) -> Result<(), LedgerError> {
    if points.is_multiple_of(2) || !(alpha > 0.0 && alpha < 1.0) {
        return Err(LedgerError::Numbers {
            id: c.id.clone(),
            message: "running_mean_points must be odd and family_alpha in (0, 1)".into(),
        });
    }
    Ok(())
}

impl PeakNumbers {
    fn read(c: &Claim) -> Result<Self, LedgerError> {
        let p: Self = c.numbers()?;
        if p.window[0] > p.window[1] {
            return Err(LedgerError::Numbers {
                id: c.id.clone(),
                message: "window must be [low, high]".into(),
            });
        }
        check_peak_numbers(c, p.running_mean_points, p.family_alpha)?;
        Ok(p)
    }
}

/// C4 and C5: the peak's confidence set ([`peak`]) lies inside the window and the peak is
/// interior (reproduced); every angle of the window is significantly below the maximum (not
/// reproduced); anything else is inconclusive. Significance is family-wise over the angles.
fn peak_in_window(
    c: &Claim,
    x: &ClaimInputs,
    get: Observable,
    name: &str,
) -> Result<ClaimResult, LedgerError> {
    let p = PeakNumbers::read(c)?;
    let Some(rows) = ok_rows(x.main.as_deref(), p.min_impacts) else {
        return Ok(missing(c, "the main sweep"));
    };
    let spec = PeakSpec {
        running_mean_points: p.running_mean_points,
        family_alpha: p.family_alpha,
    };
    let Some(pk) = peak(&rows, spec, get) else {
        return Ok(missing(c, "a sweep with at least 3 angles"));
    };
    let step = rows[1].psi1 - rows[0].psi1;
    let (lo, hi) = (p.window[0], p.window[1]);
    let in_window = |q: &f64| (lo - SAME_ANGLE..=hi + SAME_ANGLE).contains(q);
    let tied = pk.tied_text(step);
    let ours = format!(
        "maximum of the running mean of {name}: {:.3} ± {:.3} at Ψ1 = {}; not below it at family-wise {}: Ψ1 = {tied}",
        pk.value, pk.se, pk.psi1, p.family_alpha
    );
    let all_inside = pk.tied.iter().all(in_window);
    let none_inside = !pk.tied.iter().any(in_window);
    let verdict = if all_inside && pk.interior {
        Verdict::Reproduced
    } else if none_inside {
        Verdict::NotReproduced
    } else {
        Verdict::Inconclusive
    };
    let test = format!(
        "{:.2} combined SE (Bonferroni, {} comparisons)",
        pk.z,
        rows.len() - 1
    );
    let reason = match verdict {
        Verdict::Reproduced => format!(
            "every angle that may hold the maximum lies in [{lo}, {hi}], and the ends lie below it by {test}"
        ),
        Verdict::NotReproduced => format!(
            "every angle of [{lo}, {hi}] lies below the maximum by {test}"
        ),
        _ if all_inside => format!(
            "the maximum may lie in [{lo}, {hi}] only, but an end of the sweep is not below it by {test}"
        ),
        _ => format!(
            "the angles not below the maximum by {test} reach both inside and outside [{lo}, {hi}]"
        ),
    };
    Ok(result(c, paper_text(c), ours, verdict, reason))
}

/// Which observable's peak [`running_mean_peak`] finds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PeakOf {
    /// e, by C4's rule.
    E,
    /// μ, by C5's rule.
    Mu,
}

/// The maximum (Ψ1, value) of the running mean of e or μ that the rule of C4 or C5 (the entry
/// `c`, with its `running_mean_points` and `min_impacts`) finds on `rows`; `None` with too few
/// angles. The sensitivity report's distances use it, so that they name the peak the verdicts
/// judge.
pub fn running_mean_peak(
    c: &Claim,
    rows: &[AngleStats],
    of: PeakOf,
) -> Result<Option<(f64, f64)>, LedgerError> {
    let p = PeakNumbers::read(c)?;
    let Some(rows) = ok_rows(Some(rows), p.min_impacts) else {
        return Ok(None);
    };
    let spec = PeakSpec {
        running_mean_points: p.running_mean_points,
        family_alpha: p.family_alpha,
    };
    let get = match of {
        PeakOf::E => e_of,
        PeakOf::Mu => mu_of,
    };
    Ok(peak(&rows, spec, get).map(|pk| (pk.psi1, pk.value)))
}

/// C4: the peak of e.
pub fn e_peak(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    peak_in_window(c, x, e_of, "e")
}

/// C5: the peak of μ.
pub fn mu_peak(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    peak_in_window(c, x, mu_of, "μ")
}

/// The numbers of C6.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TheoryNumbers {
    gap_min: f64,
    gap_max: f64,
    min_impacts: usize,
}

/// C6: eqs. (4)–(9) with the simulated μ rise with Ψ1 as the simulation does and lie a little
/// below it.
pub fn rotated_normal_theory(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: TheoryNumbers = c.numbers()?;
    let Some(rows) = ok_rows(x.main.as_deref(), p.min_impacts) else {
        return Ok(missing(c, "the main sweep"));
    };
    let gaps: Vec<f64> = rows
        .iter()
        .map(|r| {
            r.e_mean
                - theory::theory_restitution(
                    r.psi1,
                    r.mu_mean,
                    theory::NU_PAPER,
                    theory::E_ALPHA_PAPER,
                    theory::XC_XA_PAPER,
                    TanAlphaSign::Derived,
                )
        })
        .collect();
    let th: Vec<(f64, f64, f64)> = rows
        .iter()
        .zip(&gaps)
        .map(|(r, g)| (r.psi1, r.e_mean - g, 1.0))
        .collect();
    let sim: Vec<(f64, f64, f64)> = rows
        .iter()
        .map(|r| (r.psi1, r.e_mean, r.e_sem().max(SE_FLOOR)))
        .collect();
    let (Some((ts, _)), Some((ss, _))) = (slope(&th), slope(&sim)) else {
        return Ok(missing(c, "a sweep with at least 3 angles"));
    };
    let mean_gap = gaps.iter().sum::<f64>() / gaps.len() as f64;
    let same_trend = ts.signum() == ss.signum();
    let in_gap = mean_gap > p.gap_min && mean_gap <= p.gap_max;
    Ok(result(
        c,
        paper_text(c),
        format!("mean e_sim − e_theory = {mean_gap:.3}; slopes sim {ss:.4}, theory {ts:.4}"),
        holds(same_trend && in_gap),
        format!(
            "same trend: {same_trend}; gap in ({}, {}]: {in_gap}",
            p.gap_min, p.gap_max
        ),
    ))
}

/// The numbers of C7.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FrictionNumbers {
    chi2_max: f64,
    min_angles: usize,
    min_impacts: usize,
}

/// C7: the paper's eq. (11) parameters against our μ(Ψ1).
pub fn asperity_friction(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: FrictionNumbers = c.numbers()?;
    let Some(rows) = ok_rows(x.main.as_deref(), p.min_impacts) else {
        return Ok(missing(c, "the main sweep"));
    };
    let pts: Vec<&AngleStats> = rows.iter().filter(|r| r.mu_sem() > 0.0).collect();
    if pts.len() < p.min_angles {
        return Ok(missing(
            c,
            &format!("a sweep with at least {} angles", p.min_angles),
        ));
    }
    let chi2: f64 = pts
        .iter()
        .map(|r| {
            let m = theory::toy_friction(
                r.psi1,
                r.e_mean,
                theory::ETA0_RHO_R_PAPER,
                theory::BETA_PAPER,
                x.speed,
            );
            ((r.mu_mean - m) / r.mu_sem()).powi(2)
        })
        .sum::<f64>()
        / pts.len() as f64;
    let fitted = x.mu_fit_main.map_or("not fitted".into(), |[eta, beta]| {
        format!(
            "refit η0ρR = {:.3} ± {:.3}, β = {:.3} ± {:.3}",
            eta.0, eta.1, beta.0, beta.1
        )
    });
    Ok(result(
        c,
        paper_text(c),
        format!("χ²/n of the paper's curve = {chi2:.1}; {fitted}"),
        holds(chi2 < p.chi2_max),
        format!("χ²/n < {} needed", p.chi2_max),
    ))
}

/// The numbers of C8.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HardWallNumbers {
    level_psi_max: f64,
    flat_psi_max: f64,
    jump_window: [f64; 2],
    significance_se: f64,
    flat_se_floor: f64,
    min_impacts_for_verdict: usize,
    min_impacts: usize,
}

/// C8: with the hard wall, e level up to a point and first significantly above 1 in the window.
pub fn hard_wall_jump(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: HardWallNumbers = c.numbers()?;
    let Some(rows) = ok_rows(x.hard_wall.as_deref(), p.min_impacts) else {
        return Ok(missing(c, "the hard-wall sweep"));
    };
    let base: Vec<&AngleStats> = rows.iter().filter(|r| r.psi1 <= p.level_psi_max).collect();
    if base.is_empty() {
        return Ok(missing(
            c,
            &format!("the hard-wall sweep at Ψ1 ≤ {}", p.level_psi_max),
        ));
    }
    let level = base.iter().map(|r| r.e_mean).sum::<f64>() / base.len() as f64;
    let first_above = rows
        .iter()
        .find(|r| r.e_mean - 1.0 > p.significance_se * r.e_sem());
    let flat = rows
        .iter()
        .filter(|r| r.psi1 <= p.flat_psi_max)
        .all(|r| (r.e_mean - level).abs() <= p.significance_se * r.e_sem().max(p.flat_se_floor));
    let ours = format!(
        "e ≈ {level:.3} for Ψ1 ≤ {}; first significantly above 1 at {}",
        p.level_psi_max,
        first_above.map_or("none".into(), |r| format!("Ψ1 = {}", r.psi1))
    );
    let window = p.jump_window[0]..=p.jump_window[1];
    let verdict = match first_above {
        Some(r) if flat && window.contains(&r.psi1) => Verdict::Reproduced,
        _ if rows.iter().all(|r| r.n < p.min_impacts_for_verdict) => Verdict::Inconclusive,
        _ => Verdict::NotReproduced,
    };
    Ok(result(
        c,
        paper_text(c),
        ours,
        verdict,
        format!("flat up to {}: {flat}", p.flat_psi_max),
    ))
}

/// The numbers of C9.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FixedVnNumbers {
    significance_se: f64,
    min_impacts: usize,
    min_finished_share: f64,
    psi1_required: f64,
}

/// C9: with v_n fixed, no mean e above 1 significantly, over the paper's range of Ψ1. An angle
/// tests the claim only if at least `min_impacts` of its impacts finished and they are at least
/// `min_finished_share` of those run: where most disks slide off the paper's 8R wall (once v_t
/// is large), the few that finish are the ones that left the wall soonest, a selected sample
/// whose mean e says nothing about the ensemble. The tested range runs from the first angle up
/// to the first that fails this; if it stops short of `psi1_required`, the claim is untestable
/// there, and the verdict says so with the failures counted and the survivors' e named.
pub fn fixed_normal_speed(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: FixedVnNumbers = c.numbers()?;
    if !(0.0..=1.0).contains(&p.min_finished_share) {
        return Err(LedgerError::Numbers {
            id: c.id.clone(),
            message: format!(
                "min_finished_share = {} must lie in [0, 1]",
                p.min_finished_share
            ),
        });
    }
    let Some(all) = x.fixed_vn.as_deref() else {
        return Ok(missing(c, "the fixed-v_n sweep"));
    };
    let testable = |r: &AngleStats| {
        r.n >= p.min_impacts && r.n as f64 >= p.min_finished_share * (r.n + r.n_failed) as f64
    };
    let rows: Vec<AngleStats> = all.iter().copied().take_while(testable).collect();
    let Some(w) = rows.iter().max_by(|a, b| a.e_mean.total_cmp(&b.e_mean)) else {
        return Ok(missing(c, "the fixed-v_n sweep"));
    };
    let exceeds = w.e_mean - 1.0 > p.significance_se * w.e_sem();
    let tested_to = rows.iter().map(|r| r.psi1).fold(0.0, f64::max);
    // The angles beyond the tested range, how their impacts ended, and the survivors' e.
    let beyond: Vec<&AngleStats> = all.iter().filter(|r| r.psi1 > tested_to).collect();
    let failed: usize = beyond.iter().map(|r| r.n_failed).sum();
    let finished: usize = beyond.iter().map(|r| r.n).sum();
    let survivors_e = beyond
        .iter()
        .filter(|r| r.n > 0)
        .map(|r| r.e_mean)
        .reduce(f64::max);
    let short = tested_to + SAME_ANGLE < p.psi1_required;
    let ours = format!(
        "max e = {:.3} ± {:.3} at Ψ1 = {} (angles where at least {} impacts and a share {} of \
         them finished: Ψ1 ≤ {tested_to})",
        w.e_mean,
        w.e_sem(),
        w.psi1,
        p.min_impacts,
        p.min_finished_share,
    );
    let (verdict, reason) = if exceeds {
        (
            Verdict::NotReproduced,
            format!("exceeds 1 by {} SE at Ψ1 = {}", p.significance_se, w.psi1),
        )
    } else if short {
        let first = beyond.first().map_or(p.psi1_required, |r| r.psi1);
        let survivors = survivors_e.map_or(String::new(), |e| {
            format!(
                " (the survivors, a selected few, average e up to {e:.2} at an angle: not a test)"
            )
        });
        (
            Verdict::Inconclusive,
            format!(
                "untestable in the paper's geometry beyond Ψ1 = {tested_to}: at Ψ1 ≥ {first}, {failed} \
                 impacts failed (slid off the wall or captured) and {finished} finished{survivors}; up \
                 to Ψ1 = {tested_to} e stays below 1 + {} SE",
                p.significance_se
            ),
        )
    } else {
        (
            Verdict::Reproduced,
            format!(
                "exceeds 1 by {} SE: false, over Ψ1 ≤ {tested_to}",
                p.significance_se
            ),
        )
    };
    Ok(result(c, paper_text(c), ours, verdict, reason))
}

/// The numbers of C10.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SlowNumbers {
    running_mean_points: usize,
    family_alpha: f64,
    min_grid_steps: f64,
    min_impacts: usize,
}

/// C10: the peak of e at 0.01c lies at least a grid step beyond the one at 0.1c.
pub fn slow_peak_moves(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: SlowNumbers = c.numbers()?;
    check_peak_numbers(c, p.running_mean_points, p.family_alpha)?;
    let (Some(main), Some(slow)) = (
        ok_rows(x.main.as_deref(), p.min_impacts),
        ok_rows(x.slow.as_deref(), p.min_impacts),
    ) else {
        return Ok(missing(c, "the main or the slow sweep"));
    };
    let spec = PeakSpec {
        running_mean_points: p.running_mean_points,
        family_alpha: p.family_alpha,
    };
    let (Some(pm), Some(ps)) = (peak(&main, spec, e_of), peak(&slow, spec, e_of)) else {
        return Ok(missing(c, "sweeps with at least 3 angles"));
    };
    // `peak` found at least three angles, so the grid step is defined.
    let step = main[1].psi1 - main[0].psi1;
    let span = |q: &Peak| {
        let lo = q.tied.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = q.tied.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let ((_, main_hi), (slow_lo, slow_hi)) = (span(&pm), span(&ps));
    // Moved: every angle that may hold the slow peak lies beyond every one that may hold the
    // main peak, by the grid steps asked; not moved: none lies beyond every one of the main set.
    let moved = slow_lo >= main_hi + p.min_grid_steps * step - SAME_ANGLE;
    let not_moved = slow_hi <= main_hi + SAME_ANGLE;
    let both = pm.interior && ps.interior;
    let verdict = match (both, moved, not_moved) {
        (true, true, _) => Verdict::Reproduced,
        (true, _, true) => Verdict::NotReproduced,
        _ => Verdict::Inconclusive,
    };
    // A maximum that an end of the sweep may hold is no peak: say which curve lacks one, since a
    // peak cannot be seen to move when either curve only rises.
    let peak_text = |q: &Peak| {
        let set = q.tied_text(step);
        if q.interior {
            format!("peak at Ψ1 = {} (may lie at {set})", q.psi1)
        } else {
            format!(
                "no significant peak (largest running mean at Ψ1 = {}; tied: {set})",
                q.psi1
            )
        }
    };
    let steps = if p.min_grid_steps == 1.0 {
        "a grid step".to_string()
    } else {
        format!("{} grid steps", p.min_grid_steps)
    };
    Ok(result(
        c,
        paper_text(c),
        format!("0.1c: {}; 0.01c: {}", peak_text(&pm), peak_text(&ps)),
        verdict,
        format!(
            "both peaks significant (family-wise {}): {both}; the slow set beyond the main one by {steps}: {moved}",
            p.family_alpha
        ),
    ))
}

/// The numbers of C11.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SmallNumbers {
    mean_difference_max: f64,
    agreement_se: f64,
    min_impacts: usize,
}

/// C11: the small system's e is close to the main run's and its eq. (11) fit agrees.
pub fn small_system(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: SmallNumbers = c.numbers()?;
    let (Some(main), Some(small)) = (
        ok_rows(x.main.as_deref(), p.min_impacts),
        ok_rows(x.small.as_deref(), p.min_impacts),
    ) else {
        return Ok(missing(c, "the main or the small sweep"));
    };
    let diffs: Vec<f64> = small
        .iter()
        .filter_map(|s| same_angle(&main, s.psi1).map(|m| (s.e_mean - m.e_mean).abs()))
        .collect();
    if diffs.is_empty() {
        return Ok(missing(c, "common angles of the main and small sweeps"));
    }
    let mean_diff = diffs.iter().sum::<f64>() / diffs.len() as f64;
    let fits_agree =
        match (x.mu_fit_main, x.mu_fit_small) {
            (Some(a), Some(b)) => Some(a.iter().zip(&b).all(|(u, v)| {
                (u.0 - v.0).abs() <= p.agreement_se * (u.1 * u.1 + v.1 * v.1).sqrt()
            })),
            _ => None,
        };
    let verdict = match fits_agree {
        Some(true) if mean_diff < p.mean_difference_max => Verdict::Reproduced,
        Some(_) => Verdict::NotReproduced,
        None => Verdict::Inconclusive,
    };
    Ok(result(
        c,
        paper_text(c),
        format!(
            "mean |Δe| = {mean_diff:.3} over {} angles; fits agree: {}{}",
            diffs.len(),
            fits_agree.map_or("not fitted".into(), |b| b.to_string()),
            match (x.mu_fit_main, x.mu_fit_small) {
                (Some(a), Some(b)) => format!(
                    " (η0ρR {:.3} ± {:.3} small vs {:.3} ± {:.3} main; β {:.3} ± {:.3} vs {:.3} ± {:.3})",
                    b[0].0, b[0].1, a[0].0, a[0].1, b[1].0, b[1].1, a[1].0, a[1].1
                ),
                _ => String::new(),
            }
        ),
        verdict,
        format!(
            "mean |Δe| < {} and eq. (11) parameters within {} combined SE",
            p.mean_difference_max, p.agreement_se
        ),
    ))
}

/// The numbers of C12.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SmoothNumbers {
    ratio_max: f64,
    min_impacts: usize,
}

/// C12: the smooth disk's spin is a small fraction of the rough one's at every oblique angle.
pub fn smooth_no_spin(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: SmoothNumbers = c.numbers()?;
    let (Some(main), Some(smooth)) = (
        ok_rows(x.main.as_deref(), p.min_impacts),
        ok_rows(x.smooth.as_deref(), p.min_impacts),
    ) else {
        return Ok(missing(c, "the main or the smooth sweep"));
    };
    let ratios: Vec<(f64, f64)> = smooth
        .iter()
        .filter(|s| s.psi1 > 0.0)
        .filter_map(|s| {
            same_angle(&main, s.psi1).map(|m| (s.psi1, s.omega_abs_mean / m.omega_abs_mean))
        })
        .collect();
    if ratios.is_empty() {
        return Ok(missing(c, "common oblique angles"));
    }
    let worst = ratios
        .iter()
        .cloned()
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    Ok(result(
        c,
        paper_text(c),
        format!(
            "largest |ω| ratio smooth/rough = {:.3} at Ψ1 = {}",
            worst.1, worst.0
        ),
        holds(worst.1 < p.ratio_max),
        format!("ratio below {} at every common angle", p.ratio_max),
    ))
}

/// The numbers of C13 (the target is the paper's value).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RearNumbers {
    tolerance: f64,
    min_impacts: usize,
}

/// C13: the rear extent x_c − x_a at maximum compression, over the oblique angles.
pub fn rear_extent(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: RearNumbers = c.numbers()?;
    let (target, _) = c.paper_number()?;
    let Some(rows) = ok_rows(x.main.as_deref(), p.min_impacts) else {
        return Ok(missing(c, "the main sweep"));
    };
    let v: Vec<f64> = rows
        .iter()
        .filter(|r| r.psi1 > 0.0)
        .filter_map(|r| r.xc_xa_mean)
        .collect();
    if v.is_empty() {
        return Ok(missing(c, "maximum-compression data"));
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    Ok(result(
        c,
        paper_text(c),
        format!("mean x_c − x_a = {m:.3} R over {} oblique angles", v.len()),
        holds((m - target).abs() <= p.tolerance),
        format!("within {} R of {target} R", p.tolerance),
    ))
}

/// The numbers of C15.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ContactTimeNumbers {
    relative_tolerance: f64,
    min_impacts: usize,
}

/// C15: τc at normal incidence against the formula.
pub fn contact_time(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: ContactTimeNumbers = c.numbers()?;
    let Some(r) = x.main.as_deref().and_then(|r| {
        r.iter()
            .find(|a| a.psi1 == 0.0 && a.n >= p.min_impacts.max(1))
            .copied()
    }) else {
        return Ok(missing(c, "the main sweep at Ψ1 = 0"));
    };
    let formula = theory::contact_duration(x.speed);
    let rel = r.tau_c_mean / formula - 1.0;
    Ok(result(
        c,
        format!("{formula:.2} R/c at v_n = {}c", x.speed),
        format!("τc = {:.2} R/c", r.tau_c_mean),
        holds(rel.abs() <= p.relative_tolerance),
        format!(
            "{:+.0}% from the formula; {:.0}% allowed",
            100.0 * rel,
            100.0 * p.relative_tolerance
        ),
    ))
}

/// The numbers of C16 (the target is the paper's value).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NormalNumbers {
    tolerance: f64,
    significance_se: f64,
    min_impacts: usize,
}

/// C16: e at normal incidence against e_α.
pub fn normal_restitution(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: NormalNumbers = c.numbers()?;
    let (target, _) = c.paper_number()?;
    let Some(r) = x.main.as_deref().and_then(|r| {
        r.iter()
            .find(|a| a.psi1 == 0.0 && a.n >= p.min_impacts)
            .copied()
    }) else {
        return Ok(missing(c, "the main sweep at Ψ1 = 0"));
    };
    let tol = p.tolerance.max(p.significance_se * r.e_sem());
    let miss = (r.e_mean - target).abs();
    Ok(result(
        c,
        paper_text(c),
        format!(
            "e(0) = {:.3} ± {:.3} (SE, n = {})",
            r.e_mean,
            r.e_sem(),
            r.n
        ),
        holds(miss <= tol),
        format!("|e(0) − {target}| = {miss:.3}, tolerance {tol:.3}"),
    ))
}
