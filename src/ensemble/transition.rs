//! The stick–slip transition at small Ψ1 (issue 22, item 4; MODEL.md §9.2), per angle of a
//! sweep: μ, the share of the impacts whose contact gripped at release (slip ratio
//! (v_t + ωR)/v_t(0) below [`GRIP_RATIO`]: the bottom of the disk stopped sliding forward,
//! reversal included) and the share that reversed (below −[`GRIP_RATIO`]), μ of the gripping and of
//! the sliding disks, and the full-stick value Ψ1/(3(1 + e)).
//!
//! The full-stick value: a uniform disk (I = mR²/2) whose contact point ends at rest needs the
//! tangential impulse J_t = m v_t/3, and J_n = (1 + e) m v_n, so μ = J_t/J_n = Ψ1/(3(1 + e)). A
//! contact that grips and recoils (the tangential compliance of Maw, Barber & Fawcett 1976 and
//! Walton 1993: stick, then elastic recoil, then sliding as Ψ1 grows) can exceed it.

use crate::ensemble::records::{read_records, ImpactRecord, GRIP_RATIO};
use crate::ensemble::spec::RunSpec;
use crate::ensemble::EnsembleError;
use crate::stats::Stat;
use serde::Serialize;
use std::path::Path;

/// One angle of the transition table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TransitionRow {
    pub psi1: f64,
    /// Finished impacts with a slip ratio (none at Ψ1 = 0).
    pub n: usize,
    pub mu: Stat,
    pub grip_share: f64,
    pub reversed_share: f64,
    /// μ of the impacts that gripped, and of those that slid.
    pub mu_gripped: Stat,
    pub mu_sliding: Stat,
    /// Ψ1/(3(1 + ē)), the μ of a contact that ends exactly at rest.
    pub mu_full_stick: f64,
}

/// The rows of `records` (finished impacts only) on the angles of `spec`; angles without a slip
/// ratio (normal incidence) are left out.
pub fn rows(spec: &RunSpec, records: &[ImpactRecord]) -> Vec<TransitionRow> {
    spec.angles
        .iter()
        .enumerate()
        .filter_map(|(a, &psi1)| {
            let obs: Vec<(f64, f64, f64)> = records
                .iter()
                .filter(|r| r.psi_index == a && r.is_ok())
                .filter_map(|r| r.observables.as_ref())
                .filter_map(|o| Some((o.slip_ratio?, o.mu, o.e)))
                .collect();
            if obs.is_empty() {
                return None;
            }
            let n = obs.len();
            let gripped = |r: f64| r < GRIP_RATIO;
            let share =
                |f: &dyn Fn(f64) -> bool| obs.iter().filter(|o| f(o.0)).count() as f64 / n as f64;
            let e = Stat::of(obs.iter().map(|o| o.2)).mean;
            Some(TransitionRow {
                psi1,
                n,
                mu: Stat::of(obs.iter().map(|o| o.1)),
                grip_share: share(&gripped),
                reversed_share: share(&|r| r < -GRIP_RATIO),
                mu_gripped: Stat::of(obs.iter().filter(|o| gripped(o.0)).map(|o| o.1)),
                mu_sliding: Stat::of(obs.iter().filter(|o| !gripped(o.0)).map(|o| o.1)),
                mu_full_stick: psi1 / (3.0 * (1.0 + e)),
            })
        })
        .collect()
}

/// The rows of a run directory.
pub fn read(dir: &Path) -> Result<(RunSpec, Vec<TransitionRow>), EnsembleError> {
    let spec = RunSpec::load(dir)?;
    let records = read_records(dir, &spec)?.records;
    let rows = rows(&spec, &records);
    Ok((spec, rows))
}

/// Where the grip share first falls through one half, by linear interpolation between the two
/// angles that bracket it; `None` if it never does (it stays above, or starts below, one half).
pub fn half_grip(rows: &[TransitionRow]) -> Option<f64> {
    let first = rows.first()?;
    if first.grip_share < 0.5 {
        return None;
    }
    rows.windows(2).find_map(|w| {
        let (a, b) = (&w[0], &w[1]);
        (a.grip_share >= 0.5 && b.grip_share < 0.5).then(|| {
            a.psi1 + (a.grip_share - 0.5) / (a.grip_share - b.grip_share) * (b.psi1 - a.psi1)
        })
    })
}

/// The table as Markdown.
pub fn markdown(rows: &[TransitionRow]) -> String {
    let pm = |s: &Stat| match (s.checked_mean(), s.checked_sem()) {
        (None, _) => "–".to_string(),
        (Some(m), None) => format!("{m:.3}"),
        (Some(m), Some(se)) => format!("{m:.3} ± {se:.3}"),
    };
    let mut s = String::from(
        "| Ψ1 | n | μ | grip share | reversed share | μ gripped | μ sliding | full stick Ψ1/(3(1+e)) |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {:.2} | {:.2} | {} | {} | {:.3} |\n",
            r.psi1,
            r.n,
            pm(&r.mu),
            r.grip_share,
            r.reversed_share,
            pm(&r.mu_gripped),
            pm(&r.mu_sliding),
            r.mu_full_stick
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(psi1: f64, grip_share: f64) -> TransitionRow {
        TransitionRow {
            psi1,
            n: 10,
            mu: Stat::default(),
            grip_share,
            reversed_share: 0.0,
            mu_gripped: Stat::default(),
            mu_sliding: Stat::default(),
            mu_full_stick: 0.0,
        }
    }

    #[test]
    fn the_half_grip_angle_interpolates_between_the_bracketing_angles() {
        let rows = [row(0.5, 0.9), row(1.0, 0.7), row(1.5, 0.3), row(2.0, 0.0)];
        assert!((half_grip(&rows).unwrap() - 1.25).abs() < 1e-12);
        assert_eq!(half_grip(&[row(0.5, 0.2), row(1.0, 0.0)]), None);
        assert_eq!(half_grip(&[row(0.5, 0.9), row(1.0, 0.6)]), None);
    }
}
