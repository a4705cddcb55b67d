//! Past Ψ1 = 10 (issue 22, item 3), a report stage: does e have a maximum at all, and where?
//! A sweep and its extension to Ψ1 = 11–14 run the same seeds with the same parameters, so they
//! join into one sweep ([`crate::claims::evidence::joined`]) and e's peak is located over
//! the whole range by C4's rule (the whole-disk interval, [`crate::claims::peaks::locate`]). The
//! disks that slide off the paper's 8R wall, or stay on it, are counted per angle: the geometry
//! is the paper's, and where most impacts fail the range it can test ends.

use crate::claims::evidence::joined;
use crate::claims::ledger::{claims, evidence_plan, find, LedgerError};
use crate::claims::peaks::{locate, window, PeakFinding};
use crate::ensemble::stored::Runs;
use crate::ensemble::EnsembleError;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

/// A sweep and its extension past Ψ1 = 10 (the same disks on the angles beyond).
#[derive(Clone, Debug)]
pub struct Extension {
    pub name: String,
    pub sweep: PathBuf,
    pub extension: PathBuf,
}

/// One angle of the joined sweep.
#[derive(Clone, Debug, Serialize)]
pub struct RangeAngle {
    pub psi1: f64,
    pub n: usize,
    pub n_failed: usize,
    pub e_mean: f64,
    pub e_se: f64,
}

/// A sweep joined with its extension.
#[derive(Clone, Debug, Serialize)]
pub struct Extended {
    pub name: String,
    pub dirs: [String; 2],
    /// The angles from Ψ1 = 8 on.
    pub tail: Vec<RangeAngle>,
    /// e's peak over the whole range, by C4's rule.
    pub peak: Option<PeakFinding>,
    /// The last angle at which at least half the impacts finished.
    pub testable_to: Option<f64>,
}

/// Errors of the section.
#[derive(Debug, thiserror::Error)]
pub enum RangeError {
    #[error(transparent)]
    Ensemble(#[from] EnsembleError),
    #[error(transparent)]
    Ledger(#[from] LedgerError),
    #[error("{0} and its extension differ in more than their angles and disks")]
    Mismatch(String),
}

/// The joined `extensions` whose two directories both exist, read through `runs`.
pub fn extended(runs: &Runs, extensions: &[Extension]) -> Result<Vec<Extended>, RangeError> {
    let ledger = claims();
    let c4 = find(&ledger, "C4")?;
    let plan = evidence_plan();
    let mut out = Vec::new();
    for x in extensions {
        let (Some(ra), Some(rb)) = (runs.find(&x.sweep)?, runs.find(&x.extension)?) else {
            continue;
        };
        let (sa, sb) = (&ra.spec, &rb.spec);
        if sa.params != sb.params || sa.seed_base != sb.seed_base {
            return Err(RangeError::Mismatch(x.sweep.display().to_string()));
        }
        let joined = joined(&[&ra, &rb])?;
        let testable_to = joined
            .rows
            .iter()
            .filter(|r| r.n >= 2 && 2 * r.n >= r.n + r.n_failed)
            .map(|r| r.psi1)
            .fold(None, |m: Option<f64>, p| Some(m.map_or(p, |m| m.max(p))));
        let peak = locate(&joined.with_min_impacts(2).e, &plan, window(c4)?);
        out.push(Extended {
            name: x.name.clone(),
            dirs: [
                x.sweep.display().to_string(),
                x.extension.display().to_string(),
            ],
            tail: joined
                .rows
                .iter()
                .filter(|r| r.psi1 >= 8.0)
                .map(|r| RangeAngle {
                    psi1: r.psi1,
                    n: r.n,
                    n_failed: r.n_failed,
                    e_mean: r.e_mean,
                    e_se: r.e_sem(),
                })
                .collect(),
            peak,
            testable_to,
        });
    }
    Ok(out)
}

/// The section of REPRODUCTION.md.
pub fn markdown(ext: &[Extended]) -> String {
    if ext.is_empty() {
        return String::new();
    }
    let level = evidence_plan().level;
    let mut s = String::from(
        "## Past Ψ1 = 10: does e have a maximum?\n\nEach sweep joined with its extension to \
         Ψ1 = 11–14 (the same seeds and parameters, on the paper's 8R wall), and e's peak located \
         over the whole range by C4's rule. Failed: impacts that slid off the wall, stayed on it \
         (captured) or broke the energy bound.\n\n",
    );
    for x in ext {
        let _ = writeln!(
            s,
            "**`{}`** (`{}` + `{}`): {}; at least half the impacts finish up to Ψ1 = {}.\n",
            x.name,
            x.dirs[0],
            x.dirs[1],
            x.peak
                .as_ref()
                .map_or("no peak located".into(), |p| format!(
                    "e peaks at {}",
                    p.text(level)
                )),
            x.testable_to.map_or("–".into(), |t| t.to_string())
        );
        let _ = writeln!(
            s,
            "| Ψ1 | finished | failed | e (mean ± SE) |\n|---|---|---|---|"
        );
        for a in &x.tail {
            let e = if a.n > 1 {
                format!("{:.3} ± {:.3}", a.e_mean, a.e_se)
            } else {
                "–".into()
            };
            let _ = writeln!(s, "| {} | {} | {} | {e} |", a.psi1, a.n, a.n_failed);
        }
        s.push('\n');
    }
    s
}
