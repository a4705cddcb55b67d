//! The validation run: elastic constants (claims C1, C2), energy conservation and integrator
//! order (C14), and the audit of the units reading (MODEL.md §6); the verdicts; the report.
//!
//! [`run_validation`] measures everything of a [`Plan`] (the default plan is sized for minutes,
//! [`Plan::full`] for the report); [`write_report`] writes `VALIDATION.md` and
//! `validation.json` atomically (temporary file, then rename). Verdicts are computed from the
//! named tolerances below, never written by hand: a paper value is reproduced when the closest
//! measured value lies within [`PAPER_SIGMAS`] combined standard deviations (the paper's and the
//! standard error of our mean) or within [`RELATIVE_TOLERANCE`] of it.

use crate::files::{write_atomic, WriteError};
use crate::model::impact::ImpactError;
use crate::model::lattice::Lattice;
use crate::model::params::{ContactForm, IntegratorKind, ModelParams, UnitsReading};
use crate::stats::Stat;
use crate::validation::audit::{run_audit, AuditResult, AuditSpec};
use crate::validation::conservation::{
    contact_order, disk_omega_max, drift_study, impact_energy, order_study, ContactOrder,
    DriftResult, ImpactEnergy, Network, OrderResult, OrderSpec,
};
use crate::validation::elastic::{survey, CaseResult, ElasticError, Protocol, SurveySpec};
use crate::validation::markdown::markdown;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Paper: ν = (7.50 ± 0.11)×10⁻².
pub const PAPER_NU: (f64, f64) = (7.50e-2, 0.11e-2);
/// Paper: E = (9.54 ± 0.231)×10³ m c²/R².
pub const PAPER_E: (f64, f64) = (9.54e3, 0.231e3);
/// Agreement within this many combined standard deviations counts as reproduced (a 3σ band
/// leaves a 0.3% chance of calling a true match a miss).
pub const PAPER_SIGMAS: f64 = 3.0;
/// ... or within this relative distance: the paper's lattice differs from ours in details it
/// does not give (placement rule, specimen shape), which can move E and ν by a few percent.
pub const RELATIVE_TOLERANCE: f64 = 0.05;
/// Fewest lattices for a "not reproduced": fewer leave the verdict inconclusive.
pub const MIN_LATTICES_FOR_VERDICT: usize = 4;
/// Fourth-order slopes must lie within 4 ± 0.3 and second-order within 2 ± 0.2: the fit runs
/// over a factor 8 in Δτ in the asymptotic range, where higher-order terms shift it by < 0.1.
pub const ORDER_TOLERANCE_FOURTH: f64 = 0.3;
pub const ORDER_TOLERANCE_SECOND: f64 = 0.2;
/// No secular drift: the mean error of the last block may differ from that of the first by at
/// most this fraction of the largest error of the run (a bounded oscillation keeps its mean).
pub const DRIFT_TOLERANCE: f64 = 0.5;

/// Errors of a validation run.
#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    #[error(transparent)]
    Elastic(#[from] ElasticError),
    #[error(transparent)]
    Impact(#[from] ImpactError),
    #[error("cannot write the report {path}: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
}

/// What one validation run measures, and at which size.
#[derive(Clone, Debug, Serialize)]
pub struct Plan {
    pub full: bool,
    pub moduli: SurveySpec,
    /// Sizes of the order studies (disk, wall points) and their reading.
    pub order_sizes: (usize, usize),
    pub order_reading: UnitsReading,
    pub order_halvings: usize,
    pub order_largest_omega_dt: f64,
    pub order_periods: f64,
    pub drift_disk_points: usize,
    pub drift_steps: u64,
    /// Impacts at the paper's Δτ: sizes, readings, contact forms, Ψ1, time cap.
    pub impact_sizes: (usize, usize),
    pub impact_readings: Vec<UnitsReading>,
    pub impact_forms: Vec<ContactForm>,
    pub impact_psi: Vec<f64>,
    pub impact_max_time: f64,
    /// The Δτ study of one impact for each contact form (wall-sound): sizes, Ψ1, Δτ.
    pub contact_sizes: (usize, usize),
    pub contact_psi: Vec<f64>,
    pub contact_time_steps: Vec<f64>,
    pub audit: AuditSpec,
    /// The referee's checks of e and μ (Δτ convergence, paired contact laws): full runs only.
    pub referee: Option<crate::validation::referee::RefereePlan>,
}

impl Plan {
    /// A few minutes on one core: small ensembles, reduced sizes where they suffice.
    pub fn default_run() -> Self {
        Self {
            full: false,
            moduli: SurveySpec {
                area: 8.0,
                density: 800.0 / std::f64::consts::PI,
                aspects: vec![4.0, 0.5],
                strains: vec![1e-3, 1e-2],
                lattices: 6,
                relaxed_lattices: 2,
                first_seed: 1,
            },
            order_sizes: (400, 2000),
            order_reading: UnitsReading::WallSound,
            order_halvings: 3,
            order_largest_omega_dt: 0.4,
            order_periods: 30.0,
            drift_disk_points: 100,
            drift_steps: 200_000,
            impact_sizes: (400, 2000),
            impact_readings: vec![
                UnitsReading::Literal,
                UnitsReading::LatticeSound,
                UnitsReading::WallSound,
            ],
            impact_forms: vec![ContactForm::Gradient, ContactForm::SegmentSum],
            impact_psi: vec![0.0, 6.0],
            impact_max_time: 60.0,
            contact_sizes: (800, 4000),
            contact_psi: vec![0.0],
            contact_time_steps: vec![1e-3, 5e-4],
            audit: AuditSpec::standard(400, 2000, 1),
            referee: None,
        }
    }

    /// The report's run: ≥ 20 lattices, 10⁶ steps, paper-size impacts, more disks.
    pub fn full() -> Self {
        let mut p = Self::default_run();
        p.full = true;
        p.moduli.lattices = 24;
        p.moduli.relaxed_lattices = 6;
        p.order_halvings = 3;
        p.drift_steps = 1_000_000;
        p.impact_sizes = (800, 4000);
        p.impact_max_time = 300.0;
        p.contact_psi = vec![0.0, 3.0];
        p.contact_time_steps = vec![1e-3, 5e-4, 2.5e-4];
        p.audit = AuditSpec::standard(400, 2000, 3);
        p.referee = Some(crate::validation::referee::RefereePlan::full());
        p
    }
}

/// E in m c²/R² of disk and wall under one reading, for one protocol case.
#[derive(Clone, Debug, Serialize)]
pub struct Conversion {
    pub reading: String,
    pub disk_ka: f64,
    pub wall_ka: f64,
    pub case: String,
    pub youngs_disk: Stat,
    pub youngs_wall: Stat,
    /// E_disk / E_paper.
    pub disk_over_paper: f64,
}

/// The elastic-constant section.
#[derive(Clone, Debug, Serialize)]
pub struct ModuliSection {
    pub spec: SurveySpec,
    pub cases: Vec<CaseResult>,
    pub conversions: Vec<Conversion>,
    /// Disk and wall mean rest lengths (R) behind the conversions, paper-size lattices.
    pub disk_mean_rest: f64,
    pub wall_mean_rest: f64,
    /// The stiffness scale s (reading scale:s) at which the disk's E would equal the paper's,
    /// for the headline case.
    pub matching_scale: f64,
    pub seconds: f64,
}

/// Spring constant and stiffest mode of the disk under one reading.
#[derive(Clone, Debug, Serialize)]
pub struct ReadingStiffness {
    pub reading: String,
    pub disk_ka: f64,
    pub omega_max: f64,
    /// ω_max at the paper's Δτ = 10⁻³ R/c.
    pub omega_dt_paper: f64,
}

/// The energy section.
#[derive(Clone, Debug, Serialize)]
pub struct ConservationSection {
    pub orders: Vec<OrderResult>,
    pub stiffness: Vec<ReadingStiffness>,
    pub drift: DriftResult,
    pub impacts: Vec<ImpactEnergy>,
    pub contact_orders: Vec<ContactOrder>,
    pub energy_bound: f64,
    pub seconds: f64,
}

/// A claim's verdict.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Verdict {
    pub verdict: String,
    pub reason: String,
}

fn verdict(v: &str, reason: String) -> Verdict {
    Verdict {
        verdict: v.into(),
        reason,
    }
}

/// Everything one validation run found.
#[derive(Clone, Debug, Serialize)]
pub struct ValidationReport {
    pub mode: String,
    pub version: String,
    pub plan: Plan,
    pub moduli: ModuliSection,
    pub conservation: ConservationSection,
    pub audit: AuditResult,
    pub verdicts: BTreeMap<String, Verdict>,
    /// The referee's checks, when the plan has them.
    pub referee: Option<crate::validation::referee::RefereeSection>,
    pub seconds: f64,
}

fn log(progress: bool, msg: impl AsRef<str>) {
    if progress {
        eprintln!("validate: {}", msg.as_ref());
    }
}

/// Label of a moduli case.
pub fn case_label(c: &CaseResult) -> String {
    let strain = c
        .strain
        .map_or("linear".to_string(), |e| format!("ε = {e:.0e}"));
    format!("{}, aspect {}, {strain}", c.protocol, c.aspect)
}

/// Mean rest lengths of disk and wall springs over a few paper-size lattices.
fn mean_rest_lengths(params: &ModelParams, seeds: u64) -> Result<(f64, f64), ImpactError> {
    let (mut d, mut w) = (0.0, 0.0);
    for s in 1..=seeds {
        let l = Lattice::build(params, s)?;
        d += l.disk.mean_rest_length();
        w += l.wall.mean_rest_length();
    }
    Ok((d / seeds as f64, w / seeds as f64))
}

/// The readings whose E is reported.
pub fn reported_readings() -> Vec<UnitsReading> {
    vec![
        UnitsReading::Literal,
        UnitsReading::LatticeSound,
        UnitsReading::WallSound,
        UnitsReading::Scale(30.0),
    ]
}

fn moduli_section(plan: &Plan, progress: bool) -> Result<ModuliSection, ValidateError> {
    let t = std::time::Instant::now();
    let params = ModelParams::default();
    let cases = survey(&params, &plan.moduli)?;
    log(progress, format!("moduli: {} cases", cases.len()));
    let (ld, lw) = mean_rest_lengths(&params, 3)?;
    let mut conversions = Vec::new();
    for r in reported_readings() {
        let p = ModelParams {
            reading: r,
            ..params.clone()
        };
        let (kd, kw) = p.spring_constants(ld, lw);
        for c in cases.iter().filter(|c| c.strain.is_none()) {
            let scale = |k: f64| Stat {
                mean: c.youngs.mean * k,
                sd: c.youngs.sd * k,
                n: c.youngs.n,
            };
            conversions.push(Conversion {
                reading: r.to_string(),
                disk_ka: kd,
                wall_ka: kw,
                case: case_label(c),
                youngs_disk: scale(kd),
                youngs_wall: scale(kw),
                disk_over_paper: c.youngs.mean * kd / PAPER_E.0,
            });
        }
    }
    let head = headline(&cases);
    let matching_scale = PAPER_E.0 * ld * ld / head.youngs.mean;
    Ok(ModuliSection {
        spec: plan.moduli.clone(),
        cases,
        conversions,
        disk_mean_rest: ld,
        wall_mean_rest: lw,
        matching_scale,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// The headline case: free edges, the first (long) aspect ratio, linear.
pub fn headline(cases: &[CaseResult]) -> &CaseResult {
    cases
        .iter()
        .find(|c| c.protocol == Protocol::FreeEdges && c.strain.is_none())
        .expect("the survey always has a linear free-edge case")
}

fn conservation_section(plan: &Plan, progress: bool) -> Result<ConservationSection, ValidateError> {
    let t = std::time::Instant::now();
    let order_params = ModelParams {
        disk_points: plan.order_sizes.0,
        wall_points: plan.order_sizes.1,
        reading: plan.order_reading,
        ..ModelParams::default()
    };
    let mut orders = Vec::new();
    for network in [Network::FreeDisk, Network::DiskAndWall] {
        for integrator in IntegratorKind::ALL {
            let spec = OrderSpec {
                network,
                integrator,
                largest_omega_dt: plan.order_largest_omega_dt,
                halvings: plan.order_halvings,
                periods: plan.order_periods,
                v_rms: 0.01,
                seed: 1,
            };
            let r = order_study(&order_params, &spec)?;
            log(
                progress,
                format!("order {network:?} {integrator:?}: slope {:.3}", r.slope),
            );
            orders.push(r);
        }
    }
    let mut stiffness = Vec::new();
    let paper = ModelParams::default();
    let lattice = Lattice::build(&paper, 1).map_err(ImpactError::from)?;
    for r in reported_readings() {
        let p = ModelParams {
            reading: r,
            ..paper.clone()
        };
        let w = disk_omega_max(&lattice, &p);
        stiffness.push(ReadingStiffness {
            reading: r.to_string(),
            disk_ka: p.disk_spring_constant(
                lattice.disk.mean_rest_length(),
                lattice.wall.mean_rest_length(),
            ),
            omega_max: w,
            omega_dt_paper: w * paper.time_step,
        });
    }
    let drift_params = ModelParams {
        disk_points: plan.drift_disk_points,
        reading: plan.order_reading,
        ..ModelParams::default()
    };
    let drift = drift_study(
        &drift_params,
        IntegratorKind::ForestRuth,
        0.2,
        plan.drift_steps,
        10,
        10,
        0.01,
        1,
    )?;
    log(
        progress,
        format!("drift over {} steps: {:.3}", drift.steps, drift.drift_ratio),
    );
    let mut impacts = Vec::new();
    for &reading in &plan.impact_readings {
        for &form in &plan.impact_forms {
            for &psi in &plan.impact_psi {
                let p = ModelParams {
                    disk_points: plan.impact_sizes.0,
                    wall_points: plan.impact_sizes.1,
                    reading,
                    contact_form: form,
                    max_time: plan.impact_max_time,
                    ..ModelParams::default()
                };
                let r = impact_energy(&p, psi, 1, 100)?;
                log(
                    progress,
                    format!(
                        "impact energy {reading} {form:?} Ψ1={psi}: {:.2e} ({:?}, {:.0} R/c)",
                        r.max_error, r.end, r.simulated_time
                    ),
                );
                impacts.push(r);
            }
        }
    }
    let mut contact_orders = Vec::new();
    let paper_ws = ModelParams {
        disk_points: plan.contact_sizes.0,
        wall_points: plan.contact_sizes.1,
        reading: UnitsReading::WallSound,
        max_time: 100.0,
        ..ModelParams::default()
    };
    for &psi in &plan.contact_psi {
        for form in [ContactForm::Gradient, ContactForm::SegmentSum] {
            let r = contact_order(&paper_ws, form, psi, 1, &plan.contact_time_steps)?;
            log(
                progress,
                format!(
                    "contact order {form:?} Ψ1={psi}: {:?} slope {:.2}",
                    r.max_errors, r.slope
                ),
            );
            contact_orders.push(r);
        }
    }
    Ok(ConservationSection {
        orders,
        stiffness,
        drift,
        impacts,
        contact_orders,
        energy_bound: ModelParams::default().energy_bound,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// Runs every measurement of `plan`.
pub fn run_validation(plan: &Plan, progress: bool) -> Result<ValidationReport, ValidateError> {
    let t = std::time::Instant::now();
    let moduli = moduli_section(plan, progress)?;
    let conservation = conservation_section(plan, progress)?;
    log(progress, format!("audit: {} impacts", plan.audit.impacts()));
    let audit = run_audit(&plan.audit, progress)?;
    let verdicts = verdicts(&moduli, &conservation, &audit);
    let referee = match &plan.referee {
        Some(r) => {
            log(progress, "referee: Δτ convergence and paired contact laws");
            Some(crate::validation::referee::run_referee(
                &ModelParams::default(),
                r,
            )?)
        }
        None => None,
    };
    Ok(ValidationReport {
        mode: if plan.full { "full" } else { "default" }.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        plan: plan.clone(),
        moduli,
        conservation,
        audit,
        verdicts,
        referee,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// Compares a measured mean (with its standard error) with a paper value (with its σ).
fn compare(measured: Stat, paper: (f64, f64)) -> (f64, f64, bool) {
    let diff = measured.mean - paper.0;
    let sigma = (paper.1.powi(2) + measured.sem().powi(2)).sqrt();
    let z = diff.abs() / sigma;
    let ok = z <= PAPER_SIGMAS || diff.abs() <= RELATIVE_TOLERANCE * paper.0.abs();
    (diff, z, ok)
}

fn moduli_verdict(
    name: &str,
    candidates: &[(String, Stat)],
    paper: (f64, f64),
    unit: &str,
) -> Verdict {
    let best = candidates
        .iter()
        .min_by(|a, b| {
            let ra = (a.1.mean / paper.0).ln().abs();
            let rb = (b.1.mean / paper.0).ln().abs();
            ra.total_cmp(&rb)
        })
        .expect("at least one case");
    let (diff, z, ok) = compare(best.1, paper);
    let misses: Vec<String> = candidates
        .iter()
        .map(|(l, s)| {
            format!(
                "{l}: {:.4} ({:+.0}%)",
                s.mean,
                100.0 * (s.mean / paper.0 - 1.0)
            )
        })
        .collect();
    let reason = format!(
        "{name} paper {:.4} ± {:.4}{unit}; closest: {} = {:.4} ± {:.4} (n = {}), off by {:+.4} ({:.0} combined σ, {:+.0}%); tolerance {} σ or {:.0}%. All: {}",
        paper.0,
        paper.1,
        best.0,
        best.1.mean,
        best.1.sd,
        best.1.n,
        diff,
        z,
        100.0 * diff / paper.0,
        PAPER_SIGMAS,
        100.0 * RELATIVE_TOLERANCE,
        misses.join("; ")
    );
    let v = if ok {
        "reproduced"
    } else if best.1.n >= MIN_LATTICES_FOR_VERDICT {
        "not reproduced"
    } else {
        "inconclusive"
    };
    verdict(v, reason)
}

/// The verdicts for C1, C2 and C14 from the measurements and the named tolerances.
pub fn verdicts(
    moduli: &ModuliSection,
    cons: &ConservationSection,
    audit: &AuditResult,
) -> BTreeMap<String, Verdict> {
    let mut out = BTreeMap::new();
    let linear: Vec<&CaseResult> = moduli.cases.iter().filter(|c| c.strain.is_none()).collect();
    let nu: Vec<(String, Stat)> = linear.iter().map(|c| (case_label(c), c.poisson)).collect();
    out.insert("C1".into(), moduli_verdict("ν:", &nu, PAPER_NU, ""));
    let named = ["literal", "lattice-sound", "wall-sound"];
    let e: Vec<(String, Stat)> = moduli
        .conversions
        .iter()
        .filter(|c| named.contains(&c.reading.as_str()))
        .map(|c| (format!("{} ({})", c.case, c.reading), c.youngs_disk))
        .collect();
    let mut c2 = moduli_verdict("E (disk, m c²/R²):", &e, PAPER_E, " m c²/R²");
    let _ = write!(
        c2.reason,
        ". The disk's E would match at the free scale s = {:.1} (reading scale:s).",
        moduli.matching_scale
    );
    out.insert("C2".into(), c2);
    out.insert("C14".into(), energy_verdict(cons, audit));
    out
}

fn energy_verdict(cons: &ConservationSection, audit: &AuditResult) -> Verdict {
    let mut failures = Vec::new();
    for o in &cons.orders {
        let (want, tol) = match o.integrator.order() {
            2 => (2.0, ORDER_TOLERANCE_SECOND),
            4 => (4.0, ORDER_TOLERANCE_FOURTH),
            p => unreachable!("no tolerance for an integrator of order {p}"),
        };
        if (o.slope - want).abs() > tol {
            failures.push(format!(
                "{:?} on {:?}: slope {:.2}, want {want} ± {tol}",
                o.integrator, o.network, o.slope
            ));
        }
    }
    let drift_ok = cons.drift.drift_ratio.abs() <= DRIFT_TOLERANCE;
    if !drift_ok {
        failures.push(format!(
            "drift ratio {:.2} over {} steps exceeds {DRIFT_TOLERANCE}",
            cons.drift.drift_ratio, cons.drift.steps
        ));
    }
    let paper_dt = ModelParams::default().time_step;
    let at_paper_dt = |r: &&ImpactEnergy| r.time_step == paper_dt;
    // The audit's reading where its impacts were traced; otherwise every reading traced.
    let chosen = if cons
        .impacts
        .iter()
        .any(|r| r.reading == audit.choice.reading)
    {
        audit.choice.reading.clone()
    } else {
        "every reading traced".to_string()
    };
    let mine: Vec<&ImpactEnergy> = cons
        .impacts
        .iter()
        .filter(at_paper_dt)
        .filter(|r| r.reading == chosen || chosen == "every reading traced")
        .collect();
    let worst = |form: ContactForm| {
        mine.iter()
            .filter(|r| r.contact_form == form)
            .map(|r| r.max_error)
            .fold(0.0, f64::max)
    };
    let (wg, ws) = (worst(ContactForm::Gradient), worst(ContactForm::SegmentSum));
    let slopes: Vec<String> = cons
        .contact_orders
        .iter()
        .map(|c| format!("{:?} Ψ1={}: slope {:.2}", c.contact_form, c.psi1, c.slope))
        .collect();
    let fourth: Vec<f64> = cons
        .orders
        .iter()
        .filter(|o| o.integrator.order() == 4)
        .map(|o| o.slope)
        .collect();
    let verlet: Vec<f64> = cons
        .orders
        .iter()
        .filter(|o| o.integrator.order() == 2)
        .map(|o| o.slope)
        .collect();
    let reason = format!(
        "spring network: fourth-order slopes {:?}, Verlet {:?}, drift ratio {:.3} over {} steps; impacts at Δτ = {paper_dt} under {chosen}: largest error {:.2e} (nearest-segment contact), {:.2e} (segment-sum), bound {:.0e}; error against Δτ in contact: {}{}",
        fourth.iter().map(|s| format!("{s:.2}")).collect::<Vec<_>>(),
        verlet.iter().map(|s| format!("{s:.2}")).collect::<Vec<_>>(),
        cons.drift.drift_ratio,
        cons.drift.steps,
        wg,
        ws,
        cons.energy_bound,
        slopes.join(", "),
        if failures.is_empty() {
            String::new()
        } else {
            format!("; failures: {}", failures.join("; "))
        }
    );
    let v = if !failures.is_empty() {
        "not reproduced"
    } else if mine.is_empty() || wg > cons.energy_bound {
        "inconclusive"
    } else {
        "reproduced"
    };
    verdict(v, reason)
}

/// The short JSON object of `validate --json`.
pub fn json_summary(r: &ValidationReport) -> serde_json::Value {
    let head = headline(&r.moduli.cases);
    let slope = |net: Network, kind: IntegratorKind| {
        r.conservation
            .orders
            .iter()
            .find(|o| o.network == net && o.integrator == kind)
            .map(|o| o.slope)
    };
    serde_json::json!({
        "mode": r.mode,
        "youngs_modulus": head.youngs,
        "youngs_modulus_unit": "k_a",
        "poisson_ratio": head.poisson,
        "moduli_protocol": case_label(head),
        "order_fourth": slope(Network::FreeDisk, IntegratorKind::ForestRuth),
        "order_pefrl": slope(Network::FreeDisk, IntegratorKind::Pefrl),
        "order_verlet": slope(Network::FreeDisk, IntegratorKind::Verlet),
        "recommended_reading": r.audit.choice.reading,
        "verdicts": r.verdicts,
        "seconds": r.seconds,
    })
}

impl From<WriteError> for ValidateError {
    fn from(e: WriteError) -> Self {
        ValidateError::Write {
            path: e.path.display().to_string(),
            source: e.source,
        }
    }
}

/// Writes `validation.json` and `VALIDATION.md` under `dir` (created if missing), each
/// atomically.
pub fn write_report(r: &ValidationReport, dir: &Path) -> Result<(), ValidateError> {
    let json = serde_json::to_string_pretty(r).expect("the report serialises");
    let json_path = dir.join("validation.json");
    std::fs::create_dir_all(dir).map_err(|source| ValidateError::Write {
        path: json_path.display().to_string(),
        source,
    })?;
    write_atomic(&json_path, json.as_bytes())?;
    write_atomic(&dir.join("VALIDATION.md"), markdown(r).as_bytes())?;
    Ok(())
}
