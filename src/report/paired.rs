//! What the paired rule changed (a report stage): for each claim whose rule now takes its
//! uncertainty from whole disks (C3's slope, C4's and C5's peak, C10's shift, C11's fit errors),
//! the verdict or number the retired independence rule gives on the same data beside the paired
//! one, and why they differ. REPRODUCTION.md's section "What the paired rule changed" is this.
//!
//! The independence rule is the one of restitution 0.3.1: standard errors per angle as if the
//! angles' impacts were independent samples; the peaks placed by the angles of the 3-point running
//! mean not below its maximum by z Bonferroni combined SE (family-wise 5%); eq. (11)'s parameter
//! errors from the unscaled Jacobian. It is recomputed here, never read from an old report.

use crate::claims::evidence::{ClaimInputs, Sweep};
use crate::claims::ledger::{claims as ledger_claims, find};
use crate::claims::ledger::{Claim, ClaimResult, LedgerError, Verdict};
use crate::claims::peaks::{independent_tied_set, independent_verdict, window, PeakOf};
use crate::stats::paired::{line_fit, SAME_ANGLE};
use crate::theory::refit::Refit;
use serde::Serialize;
use std::fmt::Write as _;

/// The combined standard errors within which C11's retired rule (0.3.x) let the two fits agree;
/// 0.4.0 replaced it by equivalence (`paper/claims.toml`), and this comparison shows the old rule.
const RETIRED_C11_AGREEMENT_SE: f64 = 3.0;

/// One claim under both rules.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Compared {
    pub id: String,
    /// What the independence rule gives (a verdict, or the number it prints).
    pub independent: String,
    /// What the paired rule gives.
    pub paired: String,
    /// Whether the verdict changed.
    pub changed: bool,
    pub why: String,
}

/// The comparison of the report.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PairedComparison {
    pub claims: Vec<Compared>,
}

fn verdict_of(claims: &[ClaimResult], id: &str) -> Option<Verdict> {
    claims.iter().find(|c| c.id == id).map(|c| c.verdict)
}

fn span(tied: &[f64]) -> String {
    match (tied.first(), tied.last()) {
        (Some(a), Some(b)) if a == b => format!("{a}"),
        (Some(a), Some(b)) => format!("{a}–{b}"),
        _ => "none".into(),
    }
}

/// The number `field` of claim `id`'s rule; a missing one is the ledger's error.
fn number(ledger: &[Claim], id: &str, field: &str) -> Result<f64, LedgerError> {
    let c = find(ledger, id)?;
    c.numbers
        .get(field)
        .and_then(|v| v.as_float())
        .ok_or_else(|| c.bad_numbers(format!("{field} is missing or not a number")))
}

/// Both rules on the inputs; `claims` the paired verdicts, `main_fit`/`small_fit` the refits.
pub fn compare(
    x: &ClaimInputs,
    claims: &[ClaimResult],
    main_fit: Option<&Refit>,
    small_fit: Option<&Refit>,
) -> Result<PairedComparison, LedgerError> {
    let ledger = ledger_claims();
    let mut out = Vec::new();
    if let Some(main) = x.main.as_ref().map(|s| s.with_min_impacts(2)) {
        for (id, of) in [("C4", PeakOf::E), ("C5", PeakOf::Mu)] {
            let w = window(find(&ledger, id)?)?;
            let (Some(now), Some((old, tied))) =
                (verdict_of(claims, id), independent_verdict(&main, of, w))
            else {
                continue;
            };
            out.push(Compared {
                id: id.into(),
                independent: format!("{old} (tied angles Ψ1 = {})", span(&tied)),
                paired: now.to_string(),
                changed: old != now,
                why: "the peak's position is resampled by whole disks: a disk that bounces high \
                      at every angle lifts the whole curve and leaves the peak where it is, which \
                      independent standard errors cannot see"
                    .into(),
            });
        }
        // C3's slope: weighted least squares on the angle means against the whole-disk bootstrap.
        let top = main
            .rows
            .iter()
            .max_by(|a, b| a.e_mean.total_cmp(&b.e_mean))
            .map(|r| r.psi1);
        let wls = top.and_then(|t| {
            let pts: Vec<(f64, f64, f64)> = main
                .rows
                .iter()
                .filter(|r| r.psi1 <= t + SAME_ANGLE)
                .map(|r| (r.psi1, r.e_mean, 1.0 / r.e_sem().max(1e-6).powi(2)))
                .collect();
            line_fit(&pts)
        });
        if let (Some(w), Some(c3)) = (wls, claims.iter().find(|c| c.id == "C3")) {
            out.push(Compared {
                id: "C3".into(),
                independent: format!(
                    "slope {:.4} ± {:.4} (weighted least squares)",
                    w.slope, w.slope_se
                ),
                paired: c3
                    .ours
                    .split("slope")
                    .nth(1)
                    .map_or(c3.ours.clone(), |t| format!("slope{t}")),
                changed: false,
                why: "neighbouring angles of one disk are correlated, so the angle means scatter \
                      about the line less than their own errors say, and the line's error is \
                      larger than the weighted fit's"
                    .into(),
            });
        }
    }
    if let (Some(main), Some(slow), Some(now)) = (
        x.main.as_ref().map(|s| s.with_min_impacts(2)),
        x.slow.as_ref().map(|s| s.with_min_impacts(2)),
        verdict_of(claims, "C10"),
    ) {
        if let (Some(tm), Some(ts), Some(step)) = (
            independent_tied_set(&main, PeakOf::E),
            independent_tied_set(&slow, PeakOf::E),
            main.step(),
        ) {
            // Interior: neither end of the sweep tied with the maximum.
            let interior = |t: &[f64], s: &Sweep| {
                [s.rows.first(), s.rows.last()]
                    .iter()
                    .flatten()
                    .all(|r| !t.iter().any(|q| (q - r.psi1).abs() < SAME_ANGLE))
            };
            let both = interior(&tm, &main) && interior(&ts, &slow);
            let (m_hi, s_lo, s_hi) = (
                tm.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                ts.iter().copied().fold(f64::INFINITY, f64::min),
                ts.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            );
            let old = if both && s_lo >= m_hi + step - SAME_ANGLE {
                Verdict::Reproduced
            } else if both && s_hi <= m_hi + SAME_ANGLE {
                Verdict::NotReproduced
            } else {
                Verdict::Inconclusive
            };
            out.push(Compared {
                id: "C10".into(),
                independent: format!(
                    "{old} (tied: 0.1c Ψ1 = {}, 0.01c Ψ1 = {})",
                    span(&tm),
                    span(&ts)
                ),
                paired: now.to_string(),
                changed: old != now,
                why:
                    "the two sweeps run the same seeds, so the shift of the peak is resampled with \
                      both sweeps' disks drawn together"
                        .into(),
            });
        }
    }
    if let (Some(main), Some(smooth), Some(now), Some(c12)) = (
        x.main.as_ref(),
        x.smooth.as_ref(),
        verdict_of(claims, "C12"),
        claims.iter().find(|c| c.id == "C12"),
    ) {
        let ratio_max = number(&ledger, "C12", "ratio_max")?;
        let worst = smooth
            .rows
            .iter()
            .filter(|s| s.psi1 > 0.0 && s.n >= 2)
            .filter_map(|s| {
                let m = main
                    .rows
                    .iter()
                    .find(|m| (m.psi1 - s.psi1).abs() < SAME_ANGLE && m.n >= 2)?;
                Some((s.psi1, s.omega_abs_mean / m.omega_abs_mean))
            })
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((psi, r)) = worst {
            let k = ratio_max;
            let old = Verdict::holds(r < k);
            out.push(Compared {
                id: "C12".into(),
                independent: format!(
                    "{old} (largest ratio {r:.3} at Ψ1 = {psi}, point value against {k})"
                ),
                paired: format!("{now}: {}", c12.ours),
                changed: old != now,
                why: "the ratio of the two sweeps' mean spins has a whole-disk interval (the same \
                      seeds in both); a point value a little above the bound is not evidence that \
                      the spin exceeds it"
                    .into(),
            });
        }
    }
    let k = RETIRED_C11_AGREEMENT_SE;
    if let (Some(m), Some(s), Some(now)) = (main_fit, small_fit, verdict_of(claims, "C11")) {
        let jac = |f: &Refit| [f.mu_fit.eta0_rho_r.stderr, f.mu_fit.beta.stderr];
        let (jm, js) = (jac(m), jac(s));
        let z = |a: f64, b: f64, sa: f64, sb: f64| (a - b).abs() / (sa * sa + sb * sb).sqrt();
        let zj = z(m.eta0_rho_r.value, s.eta0_rho_r.value, jm[0], js[0]);
        let zp = z(
            m.eta0_rho_r.value,
            s.eta0_rho_r.value,
            m.eta0_rho_r.stderr,
            s.eta0_rho_r.stderr,
        );
        let zb_j = z(m.beta.value, s.beta.value, jm[1], js[1]);
        let zb_p = z(m.beta.value, s.beta.value, m.beta.stderr, s.beta.stderr);
        // C11's retired agreement test: both parameters within 3 combined SE.
        let agree = |a: f64, b: f64| a <= k && b <= k;
        out.push(Compared {
            id: "C11".into(),
            independent: format!(
                "η0ρR {:.3} ± {:.3} (main) vs {:.3} ± {:.3} (small), {zj:.1} combined SE; β {zb_j:.1} (unscaled Jacobian)",
                m.eta0_rho_r.value, jm[0], s.eta0_rho_r.value, js[0]
            ),
            paired: format!(
                "{now}: η0ρR ± {:.3} vs ± {:.3}, {zp:.1} combined SE; β {zb_p:.1} (whole-disk bootstrap)",
                m.eta0_rho_r.stderr, s.eta0_rho_r.stderr
            ),
            changed: agree(zj, zb_j) != agree(zp, zb_p),
            why: format!(
                "the Jacobian's errors assume the angle means scatter only as their error bars \
                 say, but χ²_red = {:.1} (main) and {:.1} (small); refits of whole-disk resamples \
                 carry the scatter and the pairing",
                m.chi2_reduced, s.chi2_reduced
            ),
        });
    }
    Ok(PairedComparison { claims: out })
}

/// The section of REPRODUCTION.md, with `scans` the scan folders' changed cell verdicts (one
/// line each).
pub fn markdown(p: &PairedComparison, scans: &[String]) -> String {
    if p.claims.is_empty() && scans.is_empty() {
        return String::new();
    }
    let mut s = String::from(
        "## What the paired rule changed\n\nEvery disk runs at every angle, and the variant sweeps \
         run the same seeds, so a disk's results at two angles, or in two sweeps, are paired. The \
         rules that compare angles or sweeps now resample whole disks (the `[evidence]` plan of \
         `paper/claims.toml`). Beside them, the independence rule of 0.3.1 on the same data:\n\n\
         | claim | independence rule (0.3.1) | paired rule | verdict changed | why |\n|---|---|---|---|---|\n",
    );
    for c in &p.claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            c.id,
            c.independent.replace('|', "\\|"),
            c.paired.replace('|', "\\|"),
            if c.changed { "**yes**" } else { "no" },
            c.why
        );
    }
    if !scans.is_empty() {
        s.push_str(
            "\nIn the scan cells, C4 and C5 under the independence rule → the paired rule \
             (`SENSITIVITY.md` of each folder has the intervals):\n\n",
        );
        for line in scans {
            let _ = writeln!(s, "- {line}");
        }
    }
    s.push('\n');
    s
}
