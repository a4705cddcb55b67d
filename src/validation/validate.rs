//! The validation run: elastic constants (claims C1, C2), energy conservation and integrator
//! order (C14), and the audit of the units reading (MODEL.md §6); the report.
//!
//! [`run_validation`] measures everything of a [`Plan`] (the default plan is sized for minutes,
//! [`Plan::full`] for the report); [`crate::validation::markdown::write_report`] writes `VALIDATION.md` and
//! `validation.json` atomically (temporary file, then rename). This stage measures and does not
//! rule: the verdicts on C1, C2 and C14 are the claims judge's (`crate::claims::suite`, with the
//! numbers of `paper/claims.toml`), handed to [`crate::validation::markdown::write_report`] as the report's verdict section.
//! [`ValidationReport`] reads back from `validation.json` (serde), so a report can be judged and
//! rewritten without measuring again.

use crate::files::WriteError;
use crate::model::impact::ImpactError;
use crate::model::lattice::Lattice;
use crate::model::params::{ContactForm, IntegratorKind, ModelParams, UnitsReading};
use crate::stats::Stat;
use crate::theory;
use crate::validation::audit::{run_audit, AuditResult, AuditSpec};
use crate::validation::conservation::{
    contact_order, disk_omega_max, drift_study, impact_energy, order_study, ContactOrder,
    DriftResult, ImpactEnergy, Network, OrderResult, OrderSpec,
};
use crate::validation::elastic::{survey, CaseResult, ElasticError, Protocol, SurveySpec};
use crate::validation::Progress;
use serde::{Deserialize, Serialize};

/// Paper: ν = (7.50 ± 0.11)×10⁻², as the ledger's C1 `paper_value` (tests/suite/report.rs checks they
/// agree); shown beside our values and used to express E relative to the paper's, never to rule.
pub const PAPER_NU: (f64, f64) = (theory::NU_PAPER, theory::NU_PAPER_SD);
/// Paper: E = (9.54 ± 0.231)×10³ m c²/R², as the ledger's C2 `paper_value` (likewise).
pub const PAPER_E: (f64, f64) = (theory::YOUNG_PAPER, theory::YOUNG_PAPER_SD);

/// Errors of a validation run.
#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    #[error(transparent)]
    Elastic(#[from] ElasticError),
    #[error(transparent)]
    Impact(#[from] ImpactError),
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// What one validation run measures, and at which size.
#[derive(Clone, Debug, Serialize, Deserialize)]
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
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Conversion {
    pub reading: UnitsReading,
    pub disk_ka: f64,
    pub wall_ka: f64,
    pub case: String,
    pub youngs_disk: Stat,
    pub youngs_wall: Stat,
    /// E_disk / E_paper.
    pub disk_over_paper: f64,
}

/// The elastic-constant section.
#[derive(Clone, Debug, Serialize, Deserialize)]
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

impl ModuliSection {
    /// E of the disk in m c²/R² for `case` under `reading`: the case's E/k_a times the disk's
    /// k_a of that reading (as in [`Conversion::youngs_disk`]); `None` for a reading not converted.
    pub fn youngs_disk(&self, case: &CaseResult, reading: UnitsReading) -> Option<Stat> {
        let k = self
            .conversions
            .iter()
            .find(|c| c.reading == reading)?
            .disk_ka;
        Some(Stat {
            mean: case.youngs.mean * k,
            sd: case.youngs.sd * k,
            n: case.youngs.n,
        })
    }
}

/// Spring constant and stiffest mode of the disk under one reading.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ReadingStiffness {
    pub reading: String,
    pub disk_ka: f64,
    pub omega_max: f64,
    /// ω_max at the paper's Δτ = 10⁻³ R/c.
    pub omega_dt_paper: f64,
}

/// The energy section.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ConservationSection {
    pub orders: Vec<OrderResult>,
    pub stiffness: Vec<ReadingStiffness>,
    pub drift: DriftResult,
    pub impacts: Vec<ImpactEnergy>,
    pub contact_orders: Vec<ContactOrder>,
    pub energy_bound: f64,
    pub seconds: f64,
}

/// Everything one validation run found.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ValidationReport {
    pub mode: String,
    pub version: String,
    pub plan: Plan,
    pub moduli: ModuliSection,
    pub conservation: ConservationSection,
    pub audit: AuditResult,
    /// The referee's checks, when the plan has them.
    pub referee: Option<crate::validation::referee::RefereeSection>,
    /// Wall seconds of the whole run, re-runs of the referee section included.
    pub seconds: f64,
    /// How many times `validate --full --referee-only` re-ran the referee section since.
    #[serde(default)]
    pub referee_reruns: usize,
}

fn log(progress: Progress, msg: impl AsRef<str>) {
    progress(msg.as_ref());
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

fn moduli_section(plan: &Plan, progress: Progress) -> Result<ModuliSection, ValidateError> {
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
                reading: r,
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

fn conservation_section(
    plan: &Plan,
    progress: Progress,
) -> Result<ConservationSection, ValidateError> {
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
pub fn run_validation(plan: &Plan, progress: Progress) -> Result<ValidationReport, ValidateError> {
    let t = std::time::Instant::now();
    let moduli = moduli_section(plan, progress)?;
    let conservation = conservation_section(plan, progress)?;
    log(progress, format!("audit: {} impacts", plan.audit.impacts()));
    let audit = run_audit(&plan.audit, progress)?;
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
        referee,
        seconds: t.elapsed().as_secs_f64(),
        referee_reruns: 0,
    })
}

/// Re-runs only the referee's checks of a full report (its plan's, or the full plan's when it
/// has none) and puts them in place, keeping every other measurement: for `validate --full
/// --referee-only`, after a change to the referee alone.
pub fn rerun_referee(
    report: &mut ValidationReport,
    progress: Progress,
) -> Result<(), ValidateError> {
    let t = std::time::Instant::now();
    let plan = report
        .plan
        .referee
        .clone()
        .unwrap_or_else(crate::validation::referee::RefereePlan::full);
    log(progress, "referee: Δτ convergence and paired contact laws");
    let section = crate::validation::referee::run_referee(&ModelParams::default(), &plan)?;
    report.plan.referee = Some(plan);
    report.referee = Some(section);
    report.version = env!("CARGO_PKG_VERSION").into();
    report.seconds += t.elapsed().as_secs_f64();
    report.referee_reruns += 1;
    Ok(())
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
        "seconds": r.seconds,
    })
}
