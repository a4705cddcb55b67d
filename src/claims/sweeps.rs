//! The rules of the claims judged on the sweeps, but the peaks (C3, C6–C9, C11–C13, C15, C16 of
//! `paper/claims.toml`; the peaks C4, C5, C10 are [`crate::claims::peaks`]): one function per
//! claim, each reading its numbers from the ledger entry's `numbers` table.
//!
//! A rule that compares angles (C3's slope, C8's level, C13's average over angles) or sweeps
//! with the same seeds (C12) takes its interval from the whole-disk bootstrap of the ledger's
//! `[evidence]` plan ([`crate::stats::paired`]); a rule that tests each angle on its own (C9,
//! C15, C16) uses the angle's standard error, which pairing does not change. An angle enters a
//! rule only with at least the rule's `min_impacts` finished impacts (C9 also asks that they be a
//! share of the impacts run, so that a few survivors do not decide it).

use crate::claims::evidence::{AngleStats, ClaimInputs, Sweep};
use crate::claims::ledger::{Claim, ClaimResult, LedgerError, Verdict};
use crate::stats::paired::{line_fit, Curve, SAME_ANGLE};
use crate::theory::{self, TanAlphaSign};
use serde::Deserialize;

/// Fewest points of a line fit with a standard error: two points fit any line exactly.
const MIN_POINTS_FOR_SLOPE: usize = 3;
/// A standard error of zero would make a weight infinite; below this it counts as this.
const SE_FLOOR: f64 = 1e-6;

/// The ordinary least-squares slope of a curve's means over the angles `psi1 <= up_to`.
fn slope_of(c: &Curve, up_to: f64) -> Option<f64> {
    let pts: Vec<(f64, f64, f64)> = c
        .points()
        .into_iter()
        .filter(|p| p.0 <= up_to + SAME_ANGLE)
        .map(|(x, y)| (x, y, 1.0))
        .collect();
    if pts.len() < MIN_POINTS_FOR_SLOPE {
        return None;
    }
    line_fit(&pts).map(|f| f.slope)
}

/// The same angle of another sweep.
fn same_angle(rows: &[AngleStats], psi1: f64) -> Option<&AngleStats> {
    rows.iter().find(|m| (m.psi1 - psi1).abs() < SAME_ANGLE)
}

/// A sweep of `x` on its angles with at least `min_impacts` finished impacts.
fn ok_sweep(s: Option<&Sweep>, min_impacts: usize) -> Option<Sweep> {
    s.map(|s| s.with_min_impacts(min_impacts))
}

/// The numbers of C3.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RisesNumbers {
    family_alpha: f64,
    min_impacts: usize,
}

/// C3: some angle's mean e exceeds 1 at the family-wise level `family_alpha` over the m angles,
/// and e rises up to the largest mean: the whole-disk interval of the least-squares slope over
/// [0, argmax] lies above 0. The family-wise test is the paired max-t bound: with c the
/// (1 − α) quantile over whole-disk resamples of max over angles of (ē*(Ψ1) − ē(Ψ1))/SE(Ψ1),
/// e exceeds 1 where ē − c·SE > 1 (simultaneous over the angles, and less conservative than
/// Bonferroni where neighbouring angles of one disk correlate, as they do).
/// Not reproduced needs evidence against the claim: e below 1 at every angle by the same bound
/// (ē + c·SE < 1) or the slope's interval at or below 0; anything between is inconclusive.
pub fn e_rises_past_one(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: RisesNumbers = c.numbers()?;
    if !(p.family_alpha > 0.0 && p.family_alpha < 1.0) {
        return Err(c.bad_numbers("family_alpha must lie in (0, 1)"));
    }
    let plan = c.evidence()?;
    let Some(sweep) = ok_sweep(x.main.as_ref(), p.min_impacts) else {
        return Ok(c.missing("the main sweep"));
    };
    let rows = &sweep.rows;
    let Some(top) = rows
        .iter()
        .max_by(|a, b| a.e_mean.total_cmp(&b.e_mean))
        .copied()
    else {
        return Ok(c.missing("the main sweep"));
    };
    let full = sweep.e.means();
    let max_t = plan.bootstrap().replicate_one(&[&sweep.e], |cv| {
        full.0
            .iter()
            .zip(&cv[0].0)
            .filter_map(|(f, r)| Some((r.mean - f.mean) / f.sem()?))
            .filter(|t| t.is_finite())
            .reduce(f64::max)
    });
    let z = max_t.as_ref().map_or(f64::NAN, |r| {
        let mut d = statrs::statistics::Data::new(r.values.clone());
        statrs::statistics::OrderStatistics::quantile(&mut d, 1.0 - p.family_alpha)
    });
    let above = rows.iter().any(|r| r.e_mean - 1.0 > z * r.e_sem());
    let below = rows.iter().all(|r| r.e_mean + z * r.e_sem() < 1.0);
    let boot = plan.bootstrap();
    let slope = boot.replicate_one(&[&sweep.e], |cv| slope_of(&cv[0], top.psi1));
    let interval = slope.as_ref().and_then(|r| r.interval());
    let ours = format!(
        "max e = {:.3} ± {:.3} at Ψ1 = {}; slope on [0, {}] = {} (whole-disk bootstrap)",
        top.e_mean,
        top.e_sem(),
        top.psi1,
        top.psi1,
        match (&slope, interval) {
            (Some(r), Some((lo, hi))) => format!(
                "{:.4} ± {:.4}, {:.0}% interval [{lo:.4}, {hi:.4}]",
                r.estimate,
                r.se().unwrap_or(f64::NAN),
                100.0 * plan.level
            ),
            _ => "n/a".into(),
        }
    );
    let rises = interval.is_some_and(|(lo, _)| lo > 0.0);
    let falls = interval.is_some_and(|(_, hi)| hi <= 0.0);
    let thin = sweep.fewest_disks() < plan.min_disks;
    let verdict = match (above, rises) {
        _ if interval.is_none() || thin => Verdict::Inconclusive,
        (true, true) => Verdict::Reproduced,
        _ if below || falls => Verdict::NotReproduced,
        _ => Verdict::Inconclusive,
    };
    let reason = if thin {
        format!(
            "too few disks for the whole-disk bootstrap: {} at the thinnest angle, {} needed",
            sweep.fewest_disks(),
            plan.min_disks
        )
    } else {
        format!(
            "e above 1 at family-wise {} over {} angles (paired max-t bound, {z:.2} SE): {above}; below 1 at every angle: {below}; slope's interval above 0: {rises}, at or below 0: {falls}",
            p.family_alpha,
            rows.len()
        )
    };
    Ok(c.judged(ours, verdict, reason))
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
    let Some(rows) = ok_sweep(x.main.as_ref(), p.min_impacts).map(|s| s.rows) else {
        return Ok(c.missing("the main sweep"));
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
    // (x, y, se) → a weighted line fit with weights 1/se².
    let slope = |pts: &[(f64, f64, f64)]| {
        let w: Vec<(f64, f64, f64)> = pts.iter().map(|p| (p.0, p.1, 1.0 / (p.2 * p.2))).collect();
        (pts.len() >= MIN_POINTS_FOR_SLOPE)
            .then(|| line_fit(&w).map(|f| f.slope))
            .flatten()
    };
    let (Some(ts), Some(ss)) = (slope(&th), slope(&sim)) else {
        return Ok(c.missing("a sweep with at least 3 angles"));
    };
    let mean_gap = gaps.iter().sum::<f64>() / gaps.len() as f64;
    let same_trend = ts.signum() == ss.signum();
    let in_gap = mean_gap > p.gap_min && mean_gap <= p.gap_max;
    Ok(c.judged(
        format!("mean e_sim − e_theory = {mean_gap:.3}; slopes sim {ss:.4}, theory {ts:.4}"),
        Verdict::holds(same_trend && in_gap),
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
    let Some(rows) = ok_sweep(x.main.as_ref(), p.min_impacts).map(|s| s.rows) else {
        return Ok(c.missing("the main sweep"));
    };
    let pts: Vec<&AngleStats> = rows.iter().filter(|r| r.mu_sem() > 0.0).collect();
    if pts.len() < p.min_angles {
        return Ok(c.missing(&format!("a sweep with at least {} angles", p.min_angles)));
    }
    let chi2: f64 = pts
        .iter()
        .map(|r| {
            let m = theory::asperity_friction(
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
    Ok(c.judged(
        format!("χ²/n of the paper's curve = {chi2:.1}; {fitted}"),
        Verdict::holds(chi2 < p.chi2_max),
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
/// "Level" is paired: each angle's difference from the mean over Ψ1 ≤ `level_psi_max` has the
/// whole-disk standard error of that difference (the level and the angle share their disks);
/// the jump is each angle's own test against 1.
pub fn hard_wall_jump(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: HardWallNumbers = c.numbers()?;
    let plan = c.evidence()?;
    let Some(sweep) = ok_sweep(x.hard_wall.as_ref(), p.min_impacts) else {
        return Ok(c.missing("the hard-wall sweep"));
    };
    let rows = &sweep.rows;
    let base = |cv: &Curve| -> Option<f64> {
        let v: Vec<f64> = cv
            .points()
            .into_iter()
            .filter(|q| q.0 <= p.level_psi_max + SAME_ANGLE)
            .map(|q| q.1)
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let flat_angles: Vec<f64> = rows
        .iter()
        .map(|r| r.psi1)
        .filter(|&q| q <= p.flat_psi_max + SAME_ANGLE)
        .collect();
    let diffs = plan.bootstrap().replicate(&[&sweep.e], |cv| {
        let level = base(&cv[0])?;
        flat_angles
            .iter()
            .map(|&q| cv[0].at(q).map(|m| m - level))
            .collect()
    });
    let Some(level) = base(&sweep.e.means()) else {
        return Ok(c.missing(&format!("the hard-wall sweep at Ψ1 ≤ {}", p.level_psi_max)));
    };
    let first_above = rows
        .iter()
        .find(|r| r.e_mean - 1.0 > p.significance_se * r.e_sem());
    let flat = diffs.as_ref().is_some_and(|d| {
        d.iter().all(|r| {
            let se = r.se().unwrap_or(0.0).max(p.flat_se_floor);
            r.estimate.abs() <= p.significance_se * se
        })
    });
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
    Ok(c.judged(
        ours,
        verdict,
        format!(
            "flat up to {} (each angle within {} paired SE of the level): {flat}",
            p.flat_psi_max, p.significance_se
        ),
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
        return Err(c.bad_numbers(format!(
            "min_finished_share = {} must lie in [0, 1]",
            p.min_finished_share
        )));
    }
    let Some(all) = x.fixed_vn.as_ref().map(|s| s.rows.as_slice()) else {
        return Ok(c.missing("the fixed-v_n sweep"));
    };
    let testable = |r: &AngleStats| {
        r.n >= p.min_impacts && r.n as f64 >= p.min_finished_share * (r.n + r.n_failed) as f64
    };
    let rows: Vec<AngleStats> = all.iter().copied().take_while(testable).collect();
    let Some(w) = rows.iter().max_by(|a, b| a.e_mean.total_cmp(&b.e_mean)) else {
        return Ok(c.missing("the fixed-v_n sweep"));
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
    Ok(c.judged(ours, verdict, reason))
}

/// The numbers of C11.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SmallNumbers {
    mean_difference_max: f64,
    agreement_se: f64,
    min_impacts: usize,
}

/// C11: the small system's e is close to the main run's and its eq. (11) fit agrees. The two
/// systems are different lattices (400/2000 against 800/4000 points), so they do not pair: the
/// fits' standard errors (each from its own whole-disk bootstrap, [`ClaimInputs::mu_fit_main`])
/// combine in quadrature.
pub fn small_system(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: SmallNumbers = c.numbers()?;
    let (Some(main), Some(small)) = (
        ok_sweep(x.main.as_ref(), p.min_impacts).map(|s| s.rows),
        ok_sweep(x.small.as_ref(), p.min_impacts).map(|s| s.rows),
    ) else {
        return Ok(c.missing("the main or the small sweep"));
    };
    let diffs: Vec<f64> = small
        .iter()
        .filter_map(|s| same_angle(&main, s.psi1).map(|m| (s.e_mean - m.e_mean).abs()))
        .collect();
    if diffs.is_empty() {
        return Ok(c.missing("common angles of the main and small sweeps"));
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
    Ok(c.judged(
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
/// Both sweeps run the same seeds, so the ratio of mean |ω| at each angle has a whole-disk
/// interval with the seeds resampled together: reproduced if every angle's interval lies below
/// `ratio_max`, not reproduced if some angle's lies above it, inconclusive otherwise.
pub fn smooth_no_spin(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: SmoothNumbers = c.numbers()?;
    let plan = c.evidence()?;
    let (Some(main), Some(smooth)) = (
        ok_sweep(x.main.as_ref(), p.min_impacts),
        ok_sweep(x.smooth.as_ref(), p.min_impacts),
    ) else {
        return Ok(c.missing("the main or the smooth sweep"));
    };
    let common: Vec<f64> = smooth
        .rows
        .iter()
        .filter(|s| s.psi1 > 0.0 && same_angle(&main.rows, s.psi1).is_some())
        .map(|s| s.psi1)
        .collect();
    if common.is_empty() {
        return Ok(c.missing("common oblique angles"));
    }
    let Some(ratios) = plan
        .bootstrap()
        .replicate(&[&smooth.omega_abs, &main.omega_abs], |cv| {
            common
                .iter()
                .map(|&q| Some(cv[0].at(q)? / cv[1].at(q)?))
                .collect()
        })
    else {
        return Ok(c.missing("common oblique angles with finished impacts"));
    };
    let bounds: Vec<(f64, f64, f64, f64)> = common
        .iter()
        .zip(&ratios)
        .map(|(&q, r)| {
            let (lo, hi) = r.interval().unwrap_or((f64::NAN, f64::NAN));
            (q, r.estimate, lo, hi)
        })
        .collect();
    let worst = bounds
        .iter()
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("at least one common angle");
    let all_below = bounds.iter().all(|b| b.3 < p.ratio_max);
    let some_above: Vec<f64> = bounds
        .iter()
        .filter(|b| b.2 > p.ratio_max)
        .map(|b| b.0)
        .collect();
    let thin = main.fewest_disks().min(smooth.fewest_disks()) < plan.min_disks;
    let level = 100.0 * plan.level;
    let (verdict, why) = if thin {
        (
            Verdict::Inconclusive,
            format!("too few disks: fewer than {} at an angle", plan.min_disks),
        )
    } else if all_below {
        (
            Verdict::Reproduced,
            format!(
                "the {level:.0}% interval of the ratio lies below {} at every common angle",
                p.ratio_max
            ),
        )
    } else if !some_above.is_empty() {
        (
            Verdict::NotReproduced,
            format!(
                "the {level:.0}% interval of the ratio lies above {} at Ψ1 = {}",
                p.ratio_max,
                some_above
                    .iter()
                    .map(|q| q.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    } else {
        (
            Verdict::Inconclusive,
            format!(
                "the {level:.0}% interval of the ratio reaches {} at some angle without lying above it",
                p.ratio_max
            ),
        )
    };
    Ok(c.judged(
        format!(
            "largest |ω| ratio smooth/rough = {:.3} at Ψ1 = {} ({level:.0}% interval [{:.3}, {:.3}], seeds resampled together)",
            worst.1, worst.0, worst.2, worst.3
        ),
        verdict,
        why,
    ))
}

/// The numbers of C13 (the target is the paper's value).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RearNumbers {
    tolerance: f64,
    min_impacts: usize,
}

/// C13: the rear extent x_c − x_a at maximum compression, averaged over the oblique angles,
/// with the whole-disk interval of that average: reproduced if it lies within `tolerance` of the
/// paper's value, not reproduced if it lies clear of that band, inconclusive otherwise.
pub fn rear_extent(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: RearNumbers = c.numbers()?;
    let (target, _) = c.paper_number()?;
    let plan = c.evidence()?;
    let Some(sweep) = ok_sweep(x.main.as_ref(), p.min_impacts) else {
        return Ok(c.missing("the main sweep"));
    };
    let oblique = sweep.xc_xa.select_angles(|q| q > 0.0);
    let average = |cv: &Curve| -> Option<f64> {
        let v = cv.points();
        (!v.is_empty()).then(|| v.iter().map(|q| q.1).sum::<f64>() / v.len() as f64)
    };
    let Some(r) = plan
        .bootstrap()
        .replicate_one(&[&oblique], |cv| average(&cv[0]))
    else {
        return Ok(c.missing("maximum-compression data"));
    };
    let n = oblique.means().points().len();
    let (lo, hi) = r.interval().unwrap_or((r.estimate, r.estimate));
    let (a, b) = (target - p.tolerance, target + p.tolerance);
    let verdict = if lo >= a && hi <= b {
        Verdict::Reproduced
    } else if hi < a || lo > b {
        Verdict::NotReproduced
    } else {
        Verdict::Inconclusive
    };
    Ok(c.judged(
        format!(
            "mean x_c − x_a = {:.3} R over {n} oblique angles ({:.0}% interval [{lo:.3}, {hi:.3}], whole-disk bootstrap)",
            r.estimate,
            100.0 * plan.level
        ),
        verdict,
        format!("the interval within {} R of {target} R", p.tolerance),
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
    let Some(r) = x.main.as_ref().and_then(|s| {
        s.rows
            .iter()
            .find(|a| a.psi1 == 0.0 && a.n >= p.min_impacts.max(1))
            .copied()
    }) else {
        return Ok(c.missing("the main sweep at Ψ1 = 0"));
    };
    let formula = theory::contact_duration(x.speed);
    let rel = r.tau_c_mean / formula - 1.0;
    Ok(c.result(
        format!("{formula:.2} R/c at v_n = {}c", x.speed),
        format!("τc = {:.2} R/c", r.tau_c_mean),
        Verdict::holds(rel.abs() <= p.relative_tolerance),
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
    let Some(r) = x.main.as_ref().and_then(|s| {
        s.rows
            .iter()
            .find(|a| a.psi1 == 0.0 && a.n >= p.min_impacts)
            .copied()
    }) else {
        return Ok(c.missing("the main sweep at Ψ1 = 0"));
    };
    let tol = p.tolerance.max(p.significance_se * r.e_sem());
    let miss = (r.e_mean - target).abs();
    Ok(c.judged(
        format!(
            "e(0) = {:.3} ± {:.3} (SE, n = {})",
            r.e_mean,
            r.e_sem(),
            r.n
        ),
        Verdict::holds(miss <= tol),
        format!("|e(0) − {target}| = {miss:.3}, tolerance {tol:.3}"),
    ))
}
