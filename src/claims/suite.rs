//! The rules of the claims judged on the validation suite's measurements: the elastic constants
//! ν and E of the random lattice (C1, C2) and energy conservation with the integrators' order
//! (C14). The suite ([`crate::validation`]) measures; these functions rule, on the typed
//! [`ValidationReport`], with the numbers of `paper/claims.toml`. The same rulings head both
//! `REPRODUCTION.md` and `VALIDATION.md` ([`validation_verdicts_md`]).

use crate::claims::evidence::ClaimInputs;
use crate::claims::ledger::{Claim, ClaimResult, LedgerError, Verdict};
use crate::model::params::{ContactForm, ModelParams, UnitsReading};
use crate::stats::Stat;
use crate::validation::elastic::{CaseResult, Protocol};
use crate::validation::validate::{case_label, ValidationReport};
use serde::Deserialize;

/// The claims whose evidence is the validation suite: the verdicts `VALIDATION.md` shows.
pub const VALIDATION_CLAIMS: [&str; 3] = ["C1", "C2", "C14"];

/// The numbers of C1 and C2: the case named in advance, the tolerance, the fewest lattices for
/// a miss, and (C2) the readings a miss must hold under.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConstantNumbers {
    protocol: Protocol,
    aspect: f64,
    agreement_se: f64,
    relative_tolerance: f64,
    min_lattices: usize,
    #[serde(default)]
    readings: Vec<UnitsReading>,
}

/// One measured candidate for a paper constant.
struct Candidate {
    label: String,
    stat: Stat,
    named: bool,
}

/// The three-way rule of C1 and C2: the named case decides a match; a miss needs every
/// candidate to miss and enough lattices.
fn judge_constant(
    c: &Claim,
    p: &ConstantNumbers,
    candidates: &[Candidate],
    digits: usize,
) -> Result<ClaimResult, LedgerError> {
    let (pv, pu) = c.paper_number()?;
    let tolerance = |m: &Stat| {
        (p.agreement_se * (pu * pu + m.sem() * m.sem()).sqrt()).max(p.relative_tolerance * pv.abs())
    };
    let within = |m: &Stat| (m.mean - pv).abs() <= tolerance(m);
    let Some(named) = candidates.iter().find(|k| k.named) else {
        return Ok(c.missing(&format!(
            "the elastic-constant measurement of the named case ({}, aspect {}, linear)",
            p.protocol, p.aspect
        )));
    };
    let m = named.stat;
    let miss = m.mean - pv;
    let tol = tolerance(&m);
    let others: Vec<&Candidate> = candidates
        .iter()
        .filter(|k| !k.named && within(&k.stat))
        .collect();
    let closest = candidates
        .iter()
        .min_by(|a, b| {
            let d = |k: &Candidate| (k.stat.mean / pv).ln().abs();
            d(a).total_cmp(&d(b))
        })
        .expect("the named case is a candidate");
    let mut reason = format!(
        "misses by {:.*} ({:+.0}%), tolerance {:.*}",
        digits,
        miss,
        100.0 * miss / pv,
        digits,
        tol
    );
    let verdict = if within(&m) {
        Verdict::Reproduced
    } else if let Some(o) = others.first() {
        reason.push_str(&format!(
            "; met only by {} ({:.*}), a case the paper does not name",
            o.label, digits, o.stat.mean
        ));
        Verdict::Inconclusive
    } else if m.n < p.min_lattices {
        reason.push_str(&format!(
            "; {} lattices, fewer than the {} a miss needs",
            m.n, p.min_lattices
        ));
        Verdict::Inconclusive
    } else {
        reason.push_str(&format!(
            "; none of {} cases within tolerance (closest: {}, {:.*}, {:+.0}%)",
            candidates.len(),
            closest.label,
            digits,
            closest.stat.mean,
            100.0 * (closest.stat.mean / pv - 1.0)
        ));
        Verdict::NotReproduced
    };
    Ok(c.judged(
        format!(
            "{:.*} ± {:.*} (sd, n = {})",
            digits, m.mean, digits, m.sd, m.n
        ),
        verdict,
        reason,
    ))
}

fn is_named(case: &CaseResult, p: &ConstantNumbers) -> bool {
    case.protocol == p.protocol && case.aspect == p.aspect && case.strain.is_none()
}

fn linear_cases(v: &ValidationReport) -> impl Iterator<Item = &CaseResult> {
    v.moduli.cases.iter().filter(|c| c.strain.is_none())
}

/// C1: Poisson's ratio of the random lattice.
pub fn poisson_ratio(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: ConstantNumbers = c.numbers()?;
    let Some(v) = x.validation.as_deref() else {
        return Ok(c.missing("the elastic-constant measurement"));
    };
    let candidates: Vec<Candidate> = linear_cases(v)
        .map(|k| Candidate {
            label: case_label(k),
            stat: k.poisson,
            named: is_named(k, &p),
        })
        .collect();
    judge_constant(c, &p, &candidates, 4)
}

/// C2: Young's modulus of the disk in m c²/R² (the named case under the default reading).
pub fn youngs_modulus(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: ConstantNumbers = c.numbers()?;
    let Some(v) = x.validation.as_deref() else {
        return Ok(c.missing("the elastic-constant measurement"));
    };
    let default = ModelParams::default().reading;
    let mut readings = p.readings.clone();
    if !readings.contains(&default) {
        readings.push(default);
    }
    let mut candidates = Vec::new();
    for r in readings {
        for k in linear_cases(v) {
            if let Some(stat) = v.moduli.youngs_disk(k, r) {
                candidates.push(Candidate {
                    label: format!("{} ({r})", case_label(k)),
                    stat,
                    named: r == default && is_named(k, &p),
                });
            }
        }
    }
    judge_constant(c, &p, &candidates, 0)
}

/// The numbers of C14.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EnergyNumbers {
    fourth_order_tolerance: f64,
    second_order_tolerance: f64,
    drift_max: f64,
    sweep_energy_error_max: f64,
    paper_contact_energy_error_max: f64,
}

/// C14: the integrators' orders, the drift, the main sweep's energy errors, and the paper's
/// nearest-segment contact at the paper's Δτ.
pub fn energy_conservation(c: &Claim, x: &ClaimInputs) -> Result<ClaimResult, LedgerError> {
    let p: EnergyNumbers = c.numbers()?;
    let Some(v) = x.validation.as_deref() else {
        return Ok(c.missing("the conservation check"));
    };
    let Some(sweep_worst) = x.main.as_ref().map(|s| {
        s.rows
            .iter()
            .map(|a| a.energy_error_max)
            .fold(0.0, f64::max)
    }) else {
        return Ok(c.missing("the main sweep"));
    };
    let cons = &v.conservation;
    let mut failures = Vec::new();
    for o in &cons.orders {
        let want = o.integrator.order() as f64;
        let tol = if o.integrator.order() == 4 {
            p.fourth_order_tolerance
        } else {
            p.second_order_tolerance
        };
        if (o.slope - want).abs() > tol {
            failures.push(format!(
                "{:?} on {:?}: order {:.2}, want {want} ± {tol}",
                o.integrator, o.network, o.slope
            ));
        }
    }
    if cons.drift.drift_ratio.abs() > p.drift_max {
        failures.push(format!(
            "drift ratio {:.2} over {} steps exceeds {}",
            cons.drift.drift_ratio, cons.drift.steps, p.drift_max
        ));
    }
    if sweep_worst >= p.sweep_energy_error_max {
        failures.push(format!(
            "main-sweep energy error {sweep_worst:.1e} not below {:e}",
            p.sweep_energy_error_max
        ));
    }
    // The paper's contact (nearest segment) traced at the paper's Δτ, under the audit's reading
    // where it was traced, else under every reading traced.
    let paper_dt = ModelParams::default().time_step;
    let chosen: Option<UnitsReading> = v
        .audit
        .choice
        .reading
        .parse()
        .ok()
        .filter(|r| cons.impacts.iter().any(|i| i.reading == *r));
    let traced: Vec<f64> = cons
        .impacts
        .iter()
        .filter(|i| i.time_step == paper_dt && i.contact_form == ContactForm::Gradient)
        .filter(|i| chosen.is_none_or(|r| i.reading == r))
        .map(|i| i.max_error)
        .collect();
    let paper_contact = (!traced.is_empty()).then(|| traced.iter().copied().fold(0.0, f64::max));
    let orders = |order: u32| {
        cons.orders
            .iter()
            .filter(|o| o.integrator.order() == order)
            .map(|o| format!("{:.2}", o.slope))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let ours = format!(
        "orders {} (fourth-order schemes) and {} (Verlet); drift ratio {:.3} over {} steps; largest impact energy error {sweep_worst:.1e} (main sweep), {} (paper's nearest-segment contact at Δτ = {paper_dt}{})",
        orders(4),
        orders(2),
        cons.drift.drift_ratio,
        cons.drift.steps,
        paper_contact.map_or("not traced".into(), |e| format!("{e:.1e}")),
        chosen.map_or(String::new(), |r| format!(", {r}")),
    );
    let rule = format!(
        "orders 4 ± {} and 2 ± {}, drift ratio within {}, energy error below {:e}",
        p.fourth_order_tolerance, p.second_order_tolerance, p.drift_max, p.sweep_energy_error_max
    );
    let (verdict, reason) = if !failures.is_empty() {
        (
            Verdict::NotReproduced,
            format!("{rule}; failed: {}", failures.join("; ")),
        )
    } else {
        match paper_contact {
            None => (
                Verdict::Inconclusive,
                format!("{rule}: all hold; the paper's contact was not traced at its Δτ"),
            ),
            Some(e) if e > p.paper_contact_energy_error_max => (
                Verdict::Inconclusive,
                format!(
                    "{rule}: all hold; but the paper's nearest-segment contact errs by {e:.1e} at its Δτ, above the {:e} at which e is trusted",
                    p.paper_contact_energy_error_max
                ),
            ),
            Some(_) => (
                Verdict::Reproduced,
                format!(
                    "{rule}, and below {:e} with the paper's contact",
                    p.paper_contact_energy_error_max
                ),
            ),
        }
    };
    Ok(c.judged(ours, verdict, reason))
}
