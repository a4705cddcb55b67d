//! A referee's checks of the impact observables (issue 13, item 3), each a law of the model:
//! - **Δτ convergence**: e and μ of one impact at Δτ and at Δτ/2 differ by less than
//!   [`DT_TOLERANCE`] (a fourth-order scheme's O(Δτ⁴) error on e is far smaller; the cutoff
//!   jumps of the contact and the chaos of a many-body collision set the real floor);
//! - **paired contact laws**: the default smooth segment-sum contact against the paper's
//!   nearest-segment law ([`ContactForm::Gradient`]) on the same lattices (common random numbers),
//!   the paired difference of e and μ with its standard error over disks.
//!
//! The mirror test (x → −x of both lattices and of v(0): e, μ equal, ω opposite) builds on
//! [`crate::model::lattice::Lattice::mirrored`]; it and reduced-size versions of these checks are in
//! `tests/referee.rs`; `validate --full` runs these at paper size.

use crate::model::impact::{run_impact, ImpactError};
use crate::model::params::{ContactForm, ModelParams};
use crate::stats::Stat;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Largest |Δe| and |Δμ| between Δτ and Δτ/2 that counts as converged: a tenth of the smallest
/// standard error of a mean e over 100 disks (sd ≈ 0.1–0.3).
pub const DT_TOLERANCE: f64 = 1e-3;

/// e and μ of one impact at Δτ and Δτ/2.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct DtPair {
    pub psi1: f64,
    pub seed: u64,
    pub time_step: f64,
    pub e: [f64; 2],
    pub mu: [f64; 2],
}

impl DtPair {
    /// |e(Δτ) − e(Δτ/2)| and the same for μ.
    pub fn differences(&self) -> (f64, f64) {
        (
            (self.e[0] - self.e[1]).abs(),
            (self.mu[0] - self.mu[1]).abs(),
        )
    }

    /// Whether both differences are below [`DT_TOLERANCE`].
    pub fn converged(&self) -> bool {
        let (de, dm) = self.differences();
        de < DT_TOLERANCE && dm < DT_TOLERANCE
    }
}

/// The same params at Δτ/`factor`, checking the energy at the same physical times.
pub fn with_time_step(params: &ModelParams, dt: f64) -> ModelParams {
    ModelParams {
        time_step: dt,
        check_interval: ((params.check_interval as f64 * params.time_step / dt).round() as usize)
            .max(1),
        ..params.clone()
    }
}

/// e and μ at Δτ = `params.time_step` and at half of it, for every (Ψ1, seed), in parallel.
pub fn dt_convergence(
    params: &ModelParams,
    psi: &[f64],
    seeds: &[u64],
) -> Result<Vec<DtPair>, ImpactError> {
    let half = with_time_step(params, params.time_step / 2.0);
    let jobs: Vec<(f64, u64)> = psi
        .iter()
        .flat_map(|&p| seeds.iter().map(move |&s| (p, s)))
        .collect();
    jobs.par_iter()
        .map(|&(p, s)| {
            let a = run_impact(params, p, s)?;
            let b = run_impact(&half, p, s)?;
            Ok(DtPair {
                psi1: p,
                seed: s,
                time_step: params.time_step,
                e: [a.e, b.e],
                mu: [a.mu, b.mu],
            })
        })
        .collect()
}

/// The paired difference (default − nearest-segment) of e and μ at one Ψ1.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PairedLaws {
    pub psi1: f64,
    /// Disks (seeds) that ended normally under both laws.
    pub seeds: Vec<u64>,
    /// Statistics of e_default − e_gradient and of μ_default − μ_gradient over the disks.
    pub de: Stat,
    pub dmu: Stat,
    /// Largest energy error of the nearest-segment runs.
    pub gradient_energy_error: f64,
    /// Time step of the nearest-segment runs.
    pub gradient_time_step: f64,
    /// Pairs where either law failed (status words).
    pub failed: Vec<(u64, String)>,
}

impl PairedLaws {
    /// Whether the mean difference of e is within `k` standard errors of zero.
    pub fn e_consistent(&self, k: f64) -> bool {
        self.de.n > 1 && self.de.mean.abs() <= k * self.de.sem()
    }
}

/// Default contact law (`params`) against [`ContactForm::Gradient`] at Δτ = `gradient_dt` on
/// the same seeds, at every Ψ1.
pub fn paired_contact_laws(
    params: &ModelParams,
    psi: &[f64],
    seeds: &[u64],
    gradient_dt: f64,
) -> Vec<PairedLaws> {
    let gradient = ModelParams {
        contact_form: ContactForm::Gradient,
        ..with_time_step(params, gradient_dt)
    };
    psi.iter()
        .map(|&p| {
            let runs: Vec<_> = seeds
                .par_iter()
                .map(|&s| (s, run_impact(params, p, s), run_impact(&gradient, p, s)))
                .collect();
            let mut ok = Vec::new();
            let mut failed = Vec::new();
            for (s, a, b) in runs {
                match (a, b) {
                    (Ok(a), Ok(b)) => ok.push((s, a, b)),
                    (a, b) => {
                        let word = |r: &Result<_, ImpactError>| match r {
                            Ok(_) => "ok",
                            Err(e) => e.status(),
                        };
                        failed.push((s, format!("{}/{}", word(&a), word(&b))));
                    }
                }
            }
            PairedLaws {
                psi1: p,
                seeds: ok.iter().map(|r| r.0).collect(),
                de: Stat::of(ok.iter().map(|(_, a, b)| a.e - b.e)),
                dmu: Stat::of(ok.iter().map(|(_, a, b)| a.mu - b.mu)),
                gradient_energy_error: ok.iter().map(|r| r.2.energy_error).fold(0.0, f64::max),
                gradient_time_step: gradient_dt,
                failed,
            }
        })
        .collect()
}

/// The paper-size referee checks of `validate --full`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RefereePlan {
    /// Δτ convergence: Ψ1 and seeds, for the default model and the hard-wall variant.
    pub dt_psi: Vec<f64>,
    pub dt_seeds: Vec<u64>,
    /// Paired contact laws: Ψ1, seeds, and the nearest-segment law's Δτ.
    pub paired_psi: Vec<f64>,
    pub paired_seeds: Vec<u64>,
    pub gradient_time_step: f64,
}

impl RefereePlan {
    /// Paper size: Ψ1 ∈ {0, 4, 8} × 2 disks for Δτ; ≥ 10 disks × Ψ1 ∈ {0, 2, 4, 6, 8} for the
    /// paired laws, the nearest-segment law at Δτ = 2.5·10⁻⁴ (energy error below 1e-4 at
    /// 200/1000 points, where its kinks are coarser).
    pub fn full() -> Self {
        Self {
            dt_psi: vec![0.0, 4.0, 8.0],
            dt_seeds: vec![1, 2],
            paired_psi: vec![0.0, 2.0, 4.0, 6.0, 8.0],
            paired_seeds: (1..=10).collect(),
            gradient_time_step: 2.5e-4,
        }
    }
}

/// What the referee checks found.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RefereeSection {
    /// (variant, pairs) for the default model (`main`) and `hard-wall`.
    pub dt: Vec<(String, Vec<DtPair>)>,
    pub paired: Vec<PairedLaws>,
}

/// Runs the referee checks at the size of `params` (the paper's, in `validate --full`).
pub fn run_referee(
    params: &ModelParams,
    plan: &RefereePlan,
) -> Result<RefereeSection, ImpactError> {
    let mut dt = Vec::new();
    for name in ["main", "hard-wall"] {
        let variant = match crate::ensemble::presets::preset(name) {
            Ok(p) => ModelParams {
                disk_points: params.disk_points,
                wall_points: params.wall_points,
                reading: params.reading,
                ..p.params()
            },
            Err(_) => continue,
        };
        dt.push((
            name.to_string(),
            dt_convergence(&variant, &plan.dt_psi, &plan.dt_seeds)?,
        ));
    }
    let paired = paired_contact_laws(
        params,
        &plan.paired_psi,
        &plan.paired_seeds,
        plan.gradient_time_step,
    );
    Ok(RefereeSection { dt, paired })
}

/// The section of `VALIDATION.md`.
pub fn markdown(r: &RefereeSection) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## Referee's checks of the observables (paper size)\n\n\
         **Δτ convergence**: e and μ of one impact at Δτ = 10⁻³ and Δτ/2; converged when both \
         differ by less than {DT_TOLERANCE:.0e}.\n\n| variant | Ψ1 | seed | \\|Δe\\| | \\|Δμ\\| | converged |\n|---|---|---|---|---|---|"
    );
    for (name, pairs) in &r.dt {
        for p in pairs {
            let (de, dm) = p.differences();
            let _ = writeln!(
                s,
                "| {name} | {} | {} | {de:.1e} | {dm:.1e} | {} |",
                p.psi1,
                p.seed,
                if p.converged() { "yes" } else { "**no**" }
            );
        }
    }
    let _ = writeln!(
        s,
        "\n**Paired contact laws**: default (segment sum) − nearest segment (`gradient`, Δτ = {:.1e}) \
         on the same lattices; mean ± SE over disks.\n\n| Ψ1 | disks | e difference | μ difference | largest energy error, nearest segment | failed |\n|---|---|---|---|---|---|",
        r.paired.first().map_or(f64::NAN, |p| p.gradient_time_step)
    );
    for p in &r.paired {
        let _ = writeln!(
            s,
            "| {} | {} | {:+.4} ± {:.4} | {:+.4} ± {:.4} | {:.1e} | {} |",
            p.psi1,
            p.seeds.len(),
            p.de.mean,
            p.de.sem(),
            p.dmu.mean,
            p.dmu.sem(),
            p.gradient_energy_error,
            if p.failed.is_empty() {
                "none".to_string()
            } else {
                format!("{:?}", p.failed)
            }
        );
    }
    s.push('\n');
    s
}
