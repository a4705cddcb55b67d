//! The validation run: elastic constants (claims C1, C2), energy conservation and integrator
//! order (C14), and the audit of the units reading (MODEL.md §6); the verdicts; the report.
//!
//! [`run_validation`] measures everything of a [`Plan`] (the default plan is sized for minutes,
//! [`Plan::full`] for the report); [`write_report`] writes `VALIDATION.md` and
//! `validation.json` atomically (temporary file, then rename). Verdicts are computed from the
//! named tolerances below, never written by hand: a paper value is reproduced when the closest
//! measured value lies within [`PAPER_SIGMAS`] combined standard deviations (the paper's and the
//! standard error of our mean) or within [`RELATIVE_TOLERANCE`] of it.

use crate::audit::{run_audit, AuditResult, AuditSpec};
use crate::conservation::{
    contact_order, disk_omega_max, drift_study, impact_energy, order_study, ContactOrder,
    DriftResult, ImpactEnergy, Network, OrderResult, OrderSpec,
};
use crate::elastic::{survey, CaseResult, ElasticError, Protocol, Stat, SurveySpec};
use crate::impact::ImpactError;
use crate::lattice::Lattice;
use crate::params::{ContactForm, IntegratorKind, ModelParams, UnitsReading};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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
        p
    }
}

/// Options of the `validate` command.
#[derive(Clone, Debug)]
pub struct ValidateOptions {
    pub full: bool,
    pub json: bool,
    pub out_dir: PathBuf,
    /// Progress lines on stderr.
    pub progress: bool,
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
        let kd = p.disk_spring_constant(ld, lw);
        let kw = kd * p.wall_spring_ratio;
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
        for integrator in [
            IntegratorKind::ForestRuth,
            IntegratorKind::Pefrl,
            IntegratorKind::Verlet,
        ] {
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
    Ok(ValidationReport {
        mode: if plan.full { "full" } else { "default" }.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        plan: plan.clone(),
        moduli,
        conservation,
        audit,
        verdicts,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// Compares a measured mean (with its standard error) with a paper value (with its σ).
fn compare(measured: Stat, paper: (f64, f64)) -> (f64, f64, bool) {
    let diff = measured.mean - paper.0;
    let sigma = (paper.1.powi(2) + measured.se().powi(2)).sqrt();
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
        let (want, tol) = match o.integrator {
            IntegratorKind::Verlet => (2.0, ORDER_TOLERANCE_SECOND),
            _ => (4.0, ORDER_TOLERANCE_FOURTH),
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
        .filter(|o| o.integrator != IntegratorKind::Verlet)
        .map(|o| o.slope)
        .collect();
    let verlet: Vec<f64> = cons
        .orders
        .iter()
        .filter(|o| o.integrator == IntegratorKind::Verlet)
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

/// Writes `contents` to `path` through a temporary file in the same folder and a rename.
pub fn write_atomic(path: &Path, contents: &str) -> Result<(), ValidateError> {
    let err = |source| ValidateError::Write {
        path: path.display().to_string(),
        source,
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(err)?;
    }
    crate::files::write_atomic(path, contents.as_bytes()).map_err(err)
}

/// Writes `VALIDATION.md` and `validation.json` under `dir`.
pub fn write_report(r: &ValidationReport, dir: &Path) -> Result<(), ValidateError> {
    let json = serde_json::to_string_pretty(r).expect("the report serialises");
    write_atomic(&dir.join("validation.json"), &json)?;
    write_atomic(&dir.join("VALIDATION.md"), &markdown(r))
}

fn contact_span(i: &ImpactEnergy) -> String {
    match (i.contact_start, i.contact_end) {
        (Some(a), Some(b)) => format!("{a:.1}–{b:.1}"),
        _ => "—".into(),
    }
}

fn fmt_stat(s: &Option<Stat>, digits: usize) -> String {
    match s {
        Some(s) if s.n > 1 => format!("{:.*} ± {:.*}", digits, s.mean, digits, s.sd),
        Some(s) => format!("{:.*}", digits, s.mean),
        None => "—".into(),
    }
}

/// The Markdown report.
pub fn markdown(r: &ValidationReport) -> String {
    let mut m = String::new();
    let w = &mut m;
    let _ = writeln!(w, "# Validation report ({} run)\n", r.mode);
    let _ = writeln!(
        w,
        "Generated by `restitution validate{}` (version {}) in {:.0} s. Every number below is computed; \
the raw rows are in `validation.json`. Paper: Kuninaka & Hayakawa, PRL 93, 154301 (2004).\n",
        if r.mode == "full" { " --full" } else { "" },
        r.version,
        r.seconds
    );
    let _ = writeln!(
        w,
        "## Verdicts\n\n| claim | verdict | reason |\n|---|---|---|"
    );
    for (k, v) in &r.verdicts {
        let _ = writeln!(
            w,
            "| {k} | {} | {} |",
            v.verdict,
            v.reason.replace('|', "/")
        );
    }
    // Moduli.
    let mo = &r.moduli;
    let _ = writeln!(
        w,
        "\n## Elastic constants (C1, C2; MODEL.md §7)\n\nRectangles of the random lattice (area {} R², \
{:.1} points/R² = the disk's density, placement as the wall's), stretched along x. E in units of k_a (in 2D \
E/k_a does not depend on the density), ν = -ε_yy/ε_xx from an affine fit to the central half, \
{} lattices (seeds from {}); finite-strain rows relax the nonlinear network (eq. 2 with k_b) on the first {} \
lattices and give the change from the linear value on the same lattices. \"End\" columns use grip travel and \
waist width instead of the fit.\n",
        mo.spec.area, mo.spec.density, mo.spec.lattices, mo.spec.first_seed, mo.spec.relaxed_lattices
    );
    let _ = writeln!(
        w,
        "| protocol | points | E/k_a | ν | E_end/k_a | ν_end | non-affinity | ΔE/E vs linear | Δν vs linear |\n|---|---|---|---|---|---|---|---|---|"
    );
    for c in &mo.cases {
        let _ = writeln!(
            w,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            case_label(c),
            c.points,
            fmt_stat(&Some(c.youngs), 4),
            fmt_stat(&Some(c.poisson), 4),
            fmt_stat(&Some(c.youngs_end), 4),
            fmt_stat(&Some(c.poisson_end), 4),
            fmt_stat(&Some(c.nonaffinity), 3),
            fmt_stat(&c.youngs_vs_linear, 5),
            fmt_stat(&c.poisson_vs_linear, 5),
        );
    }
    let _ = writeln!(
        w,
        "\nIn m c²/R² under each reading (k_a from the mean rest lengths l̄_d = {:.5} R, l̄_w = {:.5} R of paper-size \
lattices). Paper: E = ({:.2} ± {:.3})×10³ m c²/R², ν = {:.4} ± {:.4}.\n",
        mo.disk_mean_rest,
        mo.wall_mean_rest,
        PAPER_E.0 / 1e3,
        PAPER_E.1 / 1e3,
        PAPER_NU.0,
        PAPER_NU.1
    );
    let _ = writeln!(
        w,
        "| reading | k_a^(d) | k_a^(w) | protocol | E disk | E wall | E disk / paper |\n|---|---|---|---|---|---|---|"
    );
    for c in &mo.conversions {
        let _ = writeln!(
            w,
            "| {} | {:.4} | {:.4} | {} | {:.4e} ± {:.2e} | {:.4e} | {:.3} |",
            c.reading,
            c.disk_ka,
            c.wall_ka,
            c.case,
            c.youngs_disk.mean,
            c.youngs_disk.sd,
            c.youngs_wall.mean,
            c.disk_over_paper
        );
    }
    let lowest = mo
        .cases
        .iter()
        .filter(|c| c.strain.is_none())
        .min_by(|a, b| a.poisson.mean.total_cmp(&b.poisson.mean))
        .expect("linear cases");
    let stiffest = mo
        .cases
        .iter()
        .filter(|c| c.strain.is_none())
        .max_by(|a, b| a.youngs.mean.total_cmp(&b.youngs.mean))
        .expect("linear cases");
    let _ = writeln!(
        w,
        "\nThe disk's E would equal the paper's at reading scale:{:.1}. The lowest apparent ν is {:.4} ({}), \
{:.1} times the paper's {:.3}; the stiffest case is E = {:.4} k_a ({}).",
        mo.matching_scale,
        lowest.poisson.mean,
        case_label(lowest),
        lowest.poisson.mean / PAPER_NU.0,
        PAPER_NU.0,
        stiffest.youngs.mean,
        case_label(stiffest)
    );
    // Conservation.
    let c = &r.conservation;
    let _ = writeln!(
        w,
        "\n## Energy conservation and integrator order (C14)\n\nSpring network alone, random initial velocities \
(rms 0.01c a component), ω_max from a power iteration on the disk's stiffness matrix; max relative energy \
error over {} periods of the stiffest mode.\n",
        r.plan.order_periods
    );
    let _ = writeln!(
        w,
        "| network | integrator | reading | points | ω_max (c/R) | ω_max Δτ | max error | slope |\n|---|---|---|---|---|---|---|---|"
    );
    for o in &c.orders {
        let _ = writeln!(
            w,
            "| {:?} | {:?} | {} | {} | {:.1} | {} | {} | {:.3} |",
            o.network,
            o.integrator,
            o.reading,
            o.points,
            o.omega_max,
            o.omega_dt
                .iter()
                .map(|v| format!("{v:.3}"))
                .collect::<Vec<_>>()
                .join(", "),
            o.max_errors
                .iter()
                .map(|v| format!("{v:.2e}"))
                .collect::<Vec<_>>()
                .join(", "),
            o.slope
        );
    }
    let _ = writeln!(
        w,
        "\nThe disk's stiffest mode under each reading (paper size, seed 1):\n\n| reading | k_a^(d) | ω_max (c/R) | ω_max × 10⁻³ |\n|---|---|---|---|"
    );
    for s in &c.stiffness {
        let _ = writeln!(
            w,
            "| {} | {:.4} | {:.2} | {:.4} |",
            s.reading, s.disk_ka, s.omega_max, s.omega_dt_paper
        );
    }
    let d = &c.drift;
    let _ = writeln!(
        w,
        "\nDrift: Forest–Ruth, free disk of {} points, ω_max Δτ = {}, {} steps in {} blocks: block means {} ; \
block maxima {}; (last − first mean)/max = {:.3} (tolerance {DRIFT_TOLERANCE}).\n",
        d.points,
        d.omega_dt,
        d.steps,
        d.block_means.len(),
        d.block_means
            .iter()
            .map(|v| format!("{v:.2e}"))
            .collect::<Vec<_>>()
            .join(", "),
        d.block_max
            .iter()
            .map(|v| format!("{v:.2e}"))
            .collect::<Vec<_>>()
            .join(", "),
        d.drift_ratio
    );
    let _ = writeln!(
        w,
        "Full impacts at the paper's Δτ (seed 1, {}/{} points, capped at {} R/c). \"/E_n\" is the error in units of \
the initial normal kinetic energy, which sets e².\n\n| reading | contact | Ψ1 | end | τ (R/c) | contact (R/c) | error rises (10%→90%) | ω_max Δτ | max error | in contact | /E_n |\n|---|---|---|---|---|---|---|---|---|---|---|",
        r.plan.impact_sizes.0, r.plan.impact_sizes.1, r.plan.impact_max_time
    );
    for i in &c.impacts {
        let _ = writeln!(
            w,
            "| {} | {:?} | {} | {:?} | {:.1} | {} | {:.1}→{:.1} | {:.3} | {:.2e} | {:.2e} | {:.2e} |",
            i.reading,
            i.contact_form,
            i.psi1,
            i.end,
            i.simulated_time,
            contact_span(i),
            i.error_rise[0],
            i.error_rise[1],
            i.omega_dt,
            i.max_error,
            i.max_error_in_contact,
            i.max_error_over_normal_energy
        );
    }
    let _ = writeln!(
        w,
        "\nEnergy error of one impact against Δτ ({}/{} points, wall-sound, seed 1):\n\n| contact | Ψ1 | Δτ | max error | slope | contact (R/c) | error rises (10%→90%) |\n|---|---|---|---|---|---|---|",
        r.plan.contact_sizes.0, r.plan.contact_sizes.1
    );
    for co in &c.contact_orders {
        let _ = writeln!(
            w,
            "| {:?} | {} | {} | {} | {:.2} | {} | {} |",
            co.contact_form,
            co.psi1,
            co.time_steps
                .iter()
                .map(|v| format!("{v:.1e}"))
                .collect::<Vec<_>>()
                .join(", "),
            co.max_errors
                .iter()
                .map(|v| format!("{v:.2e}"))
                .collect::<Vec<_>>()
                .join(", "),
            co.slope,
            co.runs.first().map_or("—".into(), contact_span),
            co.runs
                .iter()
                .map(|r| format!("{:.1}→{:.1}", r.error_rise[0], r.error_rise[1]))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = writeln!(
        w,
        "\nThe simulator stops a run whose relative energy error passes energy_bound = {:.0e}: beyond it the \
run is not Hamiltonian enough to trust e. At Ψ1 = 6 the normal kinetic energy is only 1/(1 + Ψ1²) = 1/37 of \
the total, so the bound allows an error of up to 37% of the normal energy there (see the /E_n column).\n\n\
The nearest-segment distance of the paper's contact (gradient form) has a kink wherever the nearest wall \
segment changes, at every valley of the rough wall, where the force direction jumps; integrating across such \
kinks loses the integrator's order, which is what the slopes of the Δτ table show for that form (compare 4 on \
the smooth network). The segment-sum form is smooth inside the cutoff; its remaining error, flat in Δτ, is set \
by the cutoff jumps V0 e^(−a l_th) (≈ 10⁻⁷ m c² per crossing at the paper's values).",
        c.energy_bound
    );
    // Audit.
    let a = &r.audit;
    let _ = writeln!(
        w,
        "\n## The units reading and the other open choices (MODEL.md §6)\n\nBudget: {} impacts ({} disks per \
variant and Ψ1, {}/{} points, Δτ = 10⁻³ R/c, forest-ruth, cap {} R/c, literal reading capped at {} R/c), {:.0} s. \
Sound speed c_L of the lattice: C = c_L/(l̄ √(k_a/m)) = {:.3} from a plane pulse through a strip of {} points \
(top and bottom on rollers), {:.3} from the moduli (√(E/((1 − ν²) ρ))). τc formula π √ln(4c/v_n) at v_n = 0.1c. \
Room = wall width − 2 × end clearance.\n",
        a.spec.impacts(),
        a.spec.disks,
        a.spec.disk_points,
        a.spec.wall_points,
        a.spec.max_time,
        a.spec.literal_max_time,
        a.seconds,
        a.sound.pulse,
        a.sound.strip_points,
        a.sound.from_moduli
    );
    let mut header = String::from(
        "| variant | c_L disk (c) | c_L wall (c) | τc(0) | formula | slide(6) / room |",
    );
    let mut rule = String::from("|---|---|---|---|---|---|");
    for p in &a.spec.psi {
        let _ = write!(header, " e({p}) |");
        rule.push_str("---|");
    }
    for p in &a.spec.psi {
        let _ = write!(header, " μ({p}) |");
        rule.push_str("---|");
    }
    header.push_str(" released | statuses |");
    rule.push_str("---|---|");
    let _ = writeln!(w, "{header}\n{rule}");
    for l in &a.lines {
        let slide = l.slide_at_6.map_or("—".to_string(), |s| {
            format!("{:.2} / {:.0}", s.mean, l.room)
        });
        let mut row = format!(
            "| {} | {:.3} | {:.3} | {} | {:.2} | {} |",
            l.variant,
            l.sound_disk,
            l.sound_wall,
            fmt_stat(&l.tau_c_normal, 2),
            l.tau_c_formula,
            slide
        );
        for e in &l.e {
            let _ = write!(row, " {} |", fmt_stat(e, 3));
        }
        for mu in &l.mu {
            let _ = write!(row, " {} |", fmt_stat(mu, 3));
        }
        let statuses: Vec<String> = l.statuses.iter().map(|(k, v)| format!("{k} {v}")).collect();
        let _ = write!(
            row,
            " {}/{} | {} |",
            l.released,
            l.impacts,
            statuses.join(", ")
        );
        let _ = writeln!(w, "{row}");
    }
    let _ = writeln!(
        w,
        "\nPaper: τc ≈ 6 R/c at normal incidence, μ of order 0.05–0.1 near Ψ1 = 3, e > 1 near Ψ1 = 6.\n\n\
**Default reading.** {}\n\nThe clues scored (baseline variants only): every impact released; τc(0) within a \
factor {} of the formula; μ(3) in [{}, {}]; e(6) > 1. This chooses among the readings tried; the current \
default of `ModelParams` is not changed by the report.",
        a.choice.reasoning,
        crate::audit::TAU_FACTOR,
        crate::audit::MU_RANGE.0,
        crate::audit::MU_RANGE.1
    );
    m
}

/// The `validate` command: runs the plan, writes the report under `opts.out_dir`, prints the
/// JSON summary (`--json`) or a short text summary.
pub fn run_command(opts: &ValidateOptions) -> Result<(), ValidateError> {
    let plan = if opts.full {
        Plan::full()
    } else {
        Plan::default_run()
    };
    let report = run_validation(&plan, opts.progress)?;
    write_report(&report, &opts.out_dir)?;
    if opts.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json_summary(&report)).expect("serialisable")
        );
    } else {
        let head = headline(&report.moduli.cases);
        println!(
            "validation ({}) in {:.0} s; report in {}",
            report.mode,
            report.seconds,
            opts.out_dir.display()
        );
        println!(
            "  E = {:.4} ± {:.4} k_a, ν = {:.4} ± {:.4} ({})",
            head.youngs.mean,
            head.youngs.sd,
            head.poisson.mean,
            head.poisson.sd,
            case_label(head)
        );
        println!("  recommended reading: {}", report.audit.choice.reading);
        for (k, v) in &report.verdicts {
            println!("  {k}: {}", v.verdict);
        }
    }
    Ok(())
}
