//! The judge: each claim of the ledger ([`crate::claims::ledger`]) against its rule, on the
//! [`ClaimInputs`]; a verdict with the paper's value, ours and the reason.

use crate::claims::ledger::{
    claims, AngleStats, Claim, ClaimInputs, ClaimResult, Measured, Verdict, AGREEMENT_SE,
    SIGNIFICANCE_SE,
};
use crate::theory::{self, TanAlphaSign};

/// Reproduced when the rule's condition holds, not reproduced otherwise.
fn holds(condition: bool) -> Verdict {
    if condition {
        Verdict::Reproduced
    } else {
        Verdict::NotReproduced
    }
}

fn result(c: &Claim, paper: String, ours: String, verdict: Verdict, reason: String) -> ClaimResult {
    ClaimResult {
        id: c.id.clone(),
        statement: c.statement.clone(),
        paper,
        ours,
        verdict,
        reason,
    }
}

fn missing(c: &Claim, what: &str) -> ClaimResult {
    result(
        c,
        paper_text(c),
        "not measured".into(),
        Verdict::Inconclusive,
        format!("{what} has not been run; see `{}`", c.command),
    )
}

fn paper_text(c: &Claim) -> String {
    let v = match &c.paper_value {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) => format!("{f}"),
        toml::Value::Integer(i) => format!("{i}"),
        other => other.to_string(),
    };
    match c.paper_uncertainty {
        Some(u) => format!("{v} ± {u}"),
        None => v,
    }
}

/// Mean of up to three neighbours (the 3-point running mean used to locate peaks) and its
/// standard error.
fn smoothed(rows: &[AngleStats], get: impl Fn(&AngleStats) -> (f64, f64)) -> Vec<(f64, f64, f64)> {
    (0..rows.len())
        .map(|k| {
            let lo = k.saturating_sub(1);
            let hi = (k + 1).min(rows.len() - 1);
            let m = (hi - lo + 1) as f64;
            let (s, v) = rows[lo..=hi]
                .iter()
                .map(&get)
                .fold((0.0, 0.0), |(s, v), (x, se)| (s + x, v + se * se));
            (rows[k].psi1, s / m, v.sqrt() / m)
        })
        .collect()
}

/// Peak of a smoothed curve: (Ψ1 of the maximum, whether it is significantly above the last
/// point, the maximum, its standard error).
fn peak(
    rows: &[AngleStats],
    get: impl Fn(&AngleStats) -> (f64, f64),
) -> Option<(f64, bool, f64, f64)> {
    if rows.len() < 3 {
        return None;
    }
    let s = smoothed(rows, &get);
    let (k, &(psi, m, se)) = s
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))?;
    let (last, last_se) = get(rows.last()?);
    let interior =
        k + 1 < rows.len() && m - last > SIGNIFICANCE_SE * (se * se + last_se * last_se).sqrt();
    Some((psi, interior, m, se))
}

/// Weighted least-squares slope of y over x with its standard error.
fn slope(points: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
    if points.len() < 3 {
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

fn ok_rows(rows: &[AngleStats]) -> Vec<AngleStats> {
    rows.iter().copied().filter(|r| r.n >= 2).collect()
}

/// Judges every claim of the ledger on `inputs`.
pub fn judge(inputs: &ClaimInputs) -> Vec<ClaimResult> {
    claims().iter().map(|c| judge_one(c, inputs)).collect()
}

fn judge_constant(c: &Claim, m: Option<Measured>, digits: usize) -> ClaimResult {
    let Some(m) = m else {
        return missing(c, "the elastic-constant measurement");
    };
    let (pv, pu) = (
        c.paper_value.as_float().unwrap_or(f64::NAN),
        c.paper_uncertainty.unwrap_or(0.0),
    );
    let tol = AGREEMENT_SE * (pu * pu + m.sem() * m.sem()).sqrt();
    let miss = m.mean - pv;
    let verdict = holds(miss.abs() <= tol);
    result(
        c,
        paper_text(c),
        format!(
            "{:.*} ± {:.*} (sd, n = {})",
            digits, m.mean, digits, m.sd, m.n
        ),
        verdict,
        format!(
            "misses by {:.*} ({:+.0}%), tolerance {:.*}",
            digits,
            miss,
            100.0 * miss / pv,
            digits,
            tol
        ),
    )
}

fn judge_one(c: &Claim, x: &ClaimInputs) -> ClaimResult {
    match c.id.as_str() {
        "C1" => judge_constant(c, x.poisson_ratio, 4),
        "C2" => judge_constant(c, x.youngs_modulus_default_reading, 0),
        "C3" => {
            let Some(rows) = x.main.as_deref().map(ok_rows) else {
                return missing(c, "the main sweep");
            };
            let Some((kmax, top)) = rows
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.e_mean.total_cmp(&b.1.e_mean))
            else {
                return missing(c, "the main sweep");
            };
            let above = top.e_mean - 1.0 > SIGNIFICANCE_SE * top.e_sem();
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
            let rises = rising.is_some_and(|(s, se)| s > SIGNIFICANCE_SE * se);
            let verdict = match (above, rises) {
                (true, true) => Verdict::Reproduced,
                _ if rising.is_none() => Verdict::Inconclusive,
                _ => Verdict::NotReproduced,
            };
            let reason = format!("e above 1 by 2 SE: {above}; rising by 2 SE: {rises}");
            result(c, paper_text(c), ours, verdict, reason)
        }
        "C4" | "C5" => {
            let Some(rows) = x.main.as_deref().map(ok_rows) else {
                return missing(c, "the main sweep");
            };
            let (get, window, name): (Observable, (f64, f64), &str) = if c.id == "C4" {
                (e_of, (5.0, 7.0), "e")
            } else {
                (mu_of, (2.0, 4.0), "μ")
            };
            let Some((psi, interior, m, se)) = peak(&rows, get) else {
                return missing(c, "a sweep with at least 3 angles");
            };
            let ours =
                format!("maximum of the running mean of {name}: {m:.3} ± {se:.3} at Ψ1 = {psi}");
            let inside = (window.0..=window.1).contains(&psi);
            // Best of the window against the maximum outside it: a window that stays
            // significantly below the curve elsewhere holds no peak.
            let curve = smoothed(&rows, get);
            let in_window = curve
                .iter()
                .filter(|p| (window.0..=window.1).contains(&p.0))
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .copied();
            let below_elsewhere = in_window.is_some_and(|(_, mw, sw)| {
                !inside && m - mw > SIGNIFICANCE_SE * (se * se + sw * sw).sqrt()
            });
            let verdict = match (interior, inside, below_elsewhere) {
                (true, true, _) => Verdict::Reproduced,
                (_, _, true) | (true, false, _) => Verdict::NotReproduced,
                _ => Verdict::Inconclusive,
            };
            let reason = if interior && inside {
                format!(
                    "significant interior maximum at Ψ1 = {psi}; window [{}, {}]",
                    window.0, window.1
                )
            } else if let (true, Some((pw, mw, sw))) = (below_elsewhere, in_window) {
                format!("the window's best, {mw:.3} ± {sw:.3} at Ψ1 = {pw}, lies significantly below the maximum at Ψ1 = {psi}")
            } else {
                "no maximum significantly above the value at the largest Ψ1".into()
            };
            result(c, paper_text(c), ours, verdict, reason)
        }
        "C6" => {
            let Some(rows) = x.main.as_deref().map(ok_rows) else {
                return missing(c, "the main sweep");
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
                .map(|r| (r.psi1, r.e_mean, r.e_sem().max(1e-6)))
                .collect();
            let (Some((ts, _)), Some((ss, _))) = (slope(&th), slope(&sim)) else {
                return missing(c, "a sweep with at least 3 angles");
            };
            let mean_gap = gaps.iter().sum::<f64>() / gaps.len() as f64;
            let same_trend = ts.signum() == ss.signum();
            let verdict = holds(same_trend && mean_gap > 0.0 && mean_gap <= 0.2);
            result(
                c,
                paper_text(c),
                format!(
                    "mean e_sim − e_theory = {mean_gap:.3}; slopes sim {ss:.4}, theory {ts:.4}"
                ),
                verdict,
                format!(
                    "same trend: {same_trend}; gap in (0, 0.2]: {}",
                    mean_gap > 0.0 && mean_gap <= 0.2
                ),
            )
        }
        "C7" => {
            let Some(rows) = x.main.as_deref().map(ok_rows) else {
                return missing(c, "the main sweep");
            };
            let pts: Vec<&AngleStats> = rows.iter().filter(|r| r.mu_sem() > 0.0).collect();
            if pts.len() < 3 {
                return missing(c, "a sweep with at least 3 angles");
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
            let verdict = holds(chi2 < 2.0);
            result(
                c,
                paper_text(c),
                format!("χ²/n of the paper's curve = {chi2:.1}; {fitted}"),
                verdict,
                "χ²/n < 2 needed".into(),
            )
        }
        "C8" => {
            let Some(rows) = x.hard_wall.as_deref().map(ok_rows) else {
                return missing(c, "the hard-wall sweep");
            };
            let base: Vec<&AngleStats> = rows.iter().filter(|r| r.psi1 <= 3.0).collect();
            if base.is_empty() {
                return missing(c, "the hard-wall sweep at Ψ1 ≤ 3");
            }
            let level = base.iter().map(|r| r.e_mean).sum::<f64>() / base.len() as f64;
            let first_above = rows
                .iter()
                .find(|r| r.e_mean - 1.0 > SIGNIFICANCE_SE * r.e_sem());
            let flat = rows
                .iter()
                .filter(|r| r.psi1 <= 3.5)
                .all(|r| (r.e_mean - level).abs() <= SIGNIFICANCE_SE * r.e_sem().max(0.02));
            let ours = format!(
                "e ≈ {level:.3} for Ψ1 ≤ 3; first significantly above 1 at {}",
                first_above.map_or("none".into(), |r| format!("Ψ1 = {}", r.psi1))
            );
            let verdict = match first_above {
                Some(r) if flat && (3.5..=5.5).contains(&r.psi1) => Verdict::Reproduced,
                _ if rows.iter().all(|r| r.n < 10) => Verdict::Inconclusive,
                _ => Verdict::NotReproduced,
            };
            result(
                c,
                paper_text(c),
                ours,
                verdict,
                format!("flat up to 3.5: {flat}"),
            )
        }
        "C9" => {
            let Some(rows) = x.fixed_vn.as_deref().map(ok_rows) else {
                return missing(c, "the fixed-v_n sweep");
            };
            let worst = rows.iter().max_by(|a, b| a.e_mean.total_cmp(&b.e_mean));
            let Some(w) = worst else {
                return missing(c, "the fixed-v_n sweep");
            };
            let exceeds = w.e_mean - 1.0 > SIGNIFICANCE_SE * w.e_sem();
            result(
                c,
                paper_text(c),
                format!(
                    "max e = {:.3} ± {:.3} at Ψ1 = {} (angles with at least 2 finished impacts: Ψ1 ≤ {})",
                    w.e_mean,
                    w.e_sem(),
                    w.psi1,
                    rows.iter().map(|r| r.psi1).fold(0.0, f64::max)
                ),
                if exceeds {
                    Verdict::NotReproduced
                } else {
                    Verdict::Reproduced
                },
                format!("exceeds 1 by 2 SE: {exceeds}"),
            )
        }
        "C10" => {
            let (Some(main), Some(slow)) = (
                x.main.as_deref().map(ok_rows),
                x.slow.as_deref().map(ok_rows),
            ) else {
                return missing(c, "the main or the slow sweep");
            };
            let (Some(pm), Some(ps)) = (peak(&main, e_of), peak(&slow, e_of)) else {
                return missing(c, "sweeps with at least 3 angles");
            };
            let step = main.get(1).map_or(0.5, |r| r.psi1 - main[0].psi1);
            let moved = ps.0 >= pm.0 + step;
            let verdict = if !(pm.1 && ps.1) {
                Verdict::Inconclusive
            } else {
                holds(moved)
            };
            // A maximum at the last angle is no peak: say which curve lacks one, since a
            // peak cannot be seen to move when either curve only rises.
            let peak_text = |p: (f64, bool, f64, f64)| {
                if p.1 {
                    format!("peak at Ψ1 = {}", p.0)
                } else {
                    format!("no significant peak (largest running mean at Ψ1 = {})", p.0)
                }
            };
            result(
                c,
                paper_text(c),
                format!("0.1c: {}; 0.01c: {}", peak_text(pm), peak_text(ps)),
                verdict,
                format!(
                    "both peaks significant: {}; moved by a grid step: {moved}",
                    pm.1 && ps.1
                ),
            )
        }
        "C11" => {
            let (Some(main), Some(small)) = (
                x.main.as_deref().map(ok_rows),
                x.small.as_deref().map(ok_rows),
            ) else {
                return missing(c, "the main or the small sweep");
            };
            let diffs: Vec<f64> = small
                .iter()
                .filter_map(|s| {
                    main.iter()
                        .find(|m| (m.psi1 - s.psi1).abs() < 1e-9)
                        .map(|m| (s.e_mean - m.e_mean).abs())
                })
                .collect();
            if diffs.is_empty() {
                return missing(c, "common angles of the main and small sweeps");
            }
            let mean_diff = diffs.iter().sum::<f64>() / diffs.len() as f64;
            let fits_agree = match (x.mu_fit_main, x.mu_fit_small) {
                (Some(a), Some(b)) => Some(a.iter().zip(&b).all(|(p, q)| {
                    (p.0 - q.0).abs() <= AGREEMENT_SE * (p.1 * p.1 + q.1 * q.1).sqrt()
                })),
                _ => None,
            };
            let verdict = match fits_agree {
                Some(true) if mean_diff < 0.2 => Verdict::Reproduced,
                Some(_) => Verdict::NotReproduced,
                None => Verdict::Inconclusive,
            };
            result(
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
                "mean |Δe| < 0.2 and eq. (11) parameters within 3 combined SE".into(),
            )
        }
        "C12" => {
            let (Some(main), Some(smooth)) = (
                x.main.as_deref().map(ok_rows),
                x.smooth.as_deref().map(ok_rows),
            ) else {
                return missing(c, "the main or the smooth sweep");
            };
            let ratios: Vec<(f64, f64)> = smooth
                .iter()
                .filter(|s| s.psi1 > 0.0)
                .filter_map(|s| {
                    main.iter()
                        .find(|m| (m.psi1 - s.psi1).abs() < 1e-9)
                        .map(|m| (s.psi1, s.omega_abs_mean / m.omega_abs_mean))
                })
                .collect();
            if ratios.is_empty() {
                return missing(c, "common oblique angles");
            }
            let worst = ratios
                .iter()
                .cloned()
                .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
            result(
                c,
                paper_text(c),
                format!(
                    "largest |ω| ratio smooth/rough = {:.3} at Ψ1 = {}",
                    worst.1, worst.0
                ),
                holds(worst.1 < 0.1),
                "ratio below 0.1 at every common angle".into(),
            )
        }
        "C13" => {
            let Some(rows) = x.main.as_deref().map(ok_rows) else {
                return missing(c, "the main sweep");
            };
            let v: Vec<f64> = rows
                .iter()
                .filter(|r| r.psi1 > 0.0)
                .filter_map(|r| r.xc_xa_mean)
                .collect();
            if v.is_empty() {
                return missing(c, "maximum-compression data");
            }
            let m = v.iter().sum::<f64>() / v.len() as f64;
            result(
                c,
                paper_text(c),
                format!("mean x_c − x_a = {m:.3} R over {} oblique angles", v.len()),
                holds((m - 0.55).abs() <= 0.1),
                "within 0.1 R of 0.55 R".into(),
            )
        }
        "C14" => {
            let worst = x
                .main
                .as_deref()
                .map(|r| r.iter().map(|a| a.energy_error_max).fold(0.0, f64::max));
            let (Some(o4), Some(o2), Some(w)) = (x.order_fourth, x.order_verlet, worst) else {
                return missing(c, "the conservation check or the main sweep");
            };
            let ok = (o4 - 4.0).abs() <= 0.3 && (o2 - 2.0).abs() <= 0.2 && w < 1e-5;
            result(
                c,
                paper_text(c),
                format!("orders {o4:.2} (fourth-order scheme) and {o2:.2} (Verlet); largest impact energy error {w:.1e}"),
                holds(ok),
                "orders 4 ± 0.3 and 2 ± 0.2, energy error below 1e-5".into(),
            )
        }
        "C15" => {
            let Some(r) = x
                .main
                .as_deref()
                .and_then(|r| r.iter().find(|a| a.psi1 == 0.0 && a.n > 0).copied())
            else {
                return missing(c, "the main sweep at Ψ1 = 0");
            };
            let formula = theory::contact_duration(x.speed);
            let rel = r.tau_c_mean / formula - 1.0;
            result(
                c,
                format!("{formula:.2} R/c at v_n = {}c", x.speed),
                format!("τc = {:.2} R/c", r.tau_c_mean),
                holds(rel.abs() <= 0.2),
                format!("{:+.0}% from the formula; 20% allowed", 100.0 * rel),
            )
        }
        "C16" => {
            let Some(r) = x
                .main
                .as_deref()
                .and_then(|r| r.iter().find(|a| a.psi1 == 0.0 && a.n > 1).copied())
            else {
                return missing(c, "the main sweep at Ψ1 = 0");
            };
            let tol = 0.05f64.max(SIGNIFICANCE_SE * r.e_sem());
            result(
                c,
                paper_text(c),
                format!(
                    "e(0) = {:.3} ± {:.3} (SE, n = {})",
                    r.e_mean,
                    r.e_sem(),
                    r.n
                ),
                holds((r.e_mean - 0.95).abs() <= tol),
                format!(
                    "|e(0) − 0.95| = {:.3}, tolerance {tol:.3}",
                    (r.e_mean - 0.95).abs()
                ),
            )
        }
        "C17" => crate::claims::mechanism::without_run(c),
        other => result(
            c,
            paper_text(c),
            "no rule".into(),
            Verdict::Inconclusive,
            format!("claim {other} has no rule in src/claims/judge.rs"),
        ),
    }
}
