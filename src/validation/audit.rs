//! The audit of the units reading and of the other choices the paper leaves open (MODEL.md §6).
//!
//! The paper gives k_a^(d) = 1.0 m c²/R² with c "the one-dimensional velocity of sound"; read
//! literally the lattice's own sound speed is ≈ 0.07c and the 0.1c impact is supersonic. Each
//! [`UnitsReading`] is measured against the paper's own clues:
//! - the lattice's longitudinal sound speed c_L, from a plane pulse through a strip
//!   ([`pulse_sound_speed`]) and from the moduli, c_L² = E/((1 - ν²) ρ) in 2D (ρ = m × points per
//!   R²), both as C = c_L/(l̄ √(k_a/m)) and then in units of c for disk and wall under each
//!   reading (c_L ∝ l̄ √k_a exactly);
//! - τc at normal incidence against τc = π (R/c) √ln(4c/v_n) (the paper's eq. for the toy model,
//!   ≈ 6.03 R/c at v_n = 0.1c);
//! - the slide length at Ψ1 = 6 against the room on the 8R wall (its width less
//!   [`END_CLEARANCE`] at each end);
//! - e (eq. 1) and μ = |J·t|/|J·n| at Ψ1 ∈ {0, 3, 6} (paper: μ of order 0.05–0.1 near Ψ1 = 3,
//!   e > 1 near Ψ1 = 6) and whether disks are released, captured or slide off.
//!
//! Every number of the table is computed from the raw per-impact rows, which are kept.

use crate::model::forces::SpringSet;
use crate::model::impact::{run_impact, ImpactOutcome, END_CLEARANCE};
use crate::model::lattice::Lattice;
use crate::model::params::{ContactForm, ModelParams, UnitsReading};
use crate::stats::Stat;
use crate::validation::elastic::{linear_moduli, ElasticError, Protocol, Specimen};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A clue is met by τc if it is within this factor of the formula's value: the paper says only
/// "≈", and its lattice differs from ours in unknown details.
pub const TAU_FACTOR: f64 = 1.5;
/// μ near Ψ1 = 3 "of order 0.05–0.1": accepted within a factor 2 beyond either end.
pub const MU_RANGE: (f64, f64) = (0.025, 0.2);
/// A clue on a mean (μ(3) in range, e(6) > 1) counts as met when it holds within this many
/// standard errors of the mean: with a few disks per angle the means scatter by ~0.1, and a
/// knife-edge comparison of means would pick a reading on noise.
pub const CLUE_SE: f64 = 2.0;
/// Ψ1 values of the table: normal incidence, the μ peak, the e peak.
pub const AUDIT_PSI: [f64; 3] = [0.0, 3.0, 6.0];

/// One configuration of the open choices.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Variant {
    pub reading: UnitsReading,
    /// σ of the roughness (R).
    pub roughness: f64,
    pub contact_form: ContactForm,
}

impl Variant {
    pub fn label(&self) -> String {
        let form = match self.contact_form {
            ContactForm::Gradient => "nearest",
            ContactForm::Literal => "literal-normal",
            ContactForm::SegmentSum => "segment-sum",
        };
        format!("{} σ={} {}", self.reading, self.roughness, form)
    }

    /// The default model apart from the reading: roughness 0.03R, the default (segment-sum)
    /// contact.
    pub fn is_baseline(&self) -> bool {
        self.roughness == 0.03 && self.contact_form == ModelParams::default().contact_form
    }
}

/// The compute budget and the configurations of one audit.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AuditSpec {
    pub disk_points: usize,
    pub wall_points: usize,
    /// Disks (lattice seeds first_seed, first_seed + 1, ...) per variant and Ψ1.
    pub disks: usize,
    pub first_seed: u64,
    pub psi: Vec<f64>,
    pub variants: Vec<Variant>,
    /// Time cap of an impact (R/c), and the lower cap of the literal reading, whose impacts last
    /// hundreds of R/c and slide off.
    pub max_time: f64,
    pub literal_max_time: f64,
}

impl AuditSpec {
    /// The readings of MODEL.md §6 at baseline, then the roughness and contact-form variants at
    /// the wall-sound reading.
    pub fn standard(disk_points: usize, wall_points: usize, disks: usize) -> Self {
        let base = |reading| Variant {
            reading,
            roughness: 0.03,
            contact_form: ModelParams::default().contact_form,
        };
        Self {
            disk_points,
            wall_points,
            disks,
            first_seed: 1,
            psi: AUDIT_PSI.to_vec(),
            variants: vec![
                base(UnitsReading::Literal),
                base(UnitsReading::LatticeSound),
                base(UnitsReading::Scale(30.0)),
                base(UnitsReading::WallSound),
                Variant {
                    roughness: 0.01,
                    ..base(UnitsReading::WallSound)
                },
                Variant {
                    contact_form: ContactForm::Gradient,
                    ..base(UnitsReading::WallSound)
                },
            ],
            max_time: 300.0,
            literal_max_time: 40.0,
        }
    }

    /// Impacts the audit runs.
    pub fn impacts(&self) -> usize {
        self.variants.len() * self.psi.len() * self.disks
    }

    /// The model parameters of `v`.
    pub fn params(&self, v: &Variant) -> ModelParams {
        ModelParams {
            disk_points: self.disk_points,
            wall_points: self.wall_points,
            reading: v.reading,
            roughness: v.roughness,
            contact_form: v.contact_form,
            max_time: match v.reading {
                UnitsReading::Literal => self.literal_max_time,
                UnitsReading::LatticeSound | UnitsReading::WallSound | UnitsReading::Scale(_) => {
                    self.max_time
                }
            },
            ..ModelParams::default()
        }
    }
}

/// One impact of the audit: the outcome, or the status of its failure.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ImpactRow {
    pub variant: String,
    pub reading: String,
    pub roughness: f64,
    pub contact_form: ContactForm,
    pub psi1: f64,
    pub seed: u64,
    /// "released", or the failure's status word (slid-off, captured, energy-bound, ...).
    pub status: String,
    pub message: Option<String>,
    pub e: Option<f64>,
    pub mu: Option<f64>,
    pub omega: Option<f64>,
    pub tau_c: Option<f64>,
    pub slide_length: Option<f64>,
    pub energy_error: Option<f64>,
    pub steps: Option<u64>,
    pub wall_seconds: f64,
}

impl ImpactRow {
    fn new(v: &Variant, psi1: f64, seed: u64) -> Self {
        Self {
            variant: v.label(),
            reading: v.reading.to_string(),
            roughness: v.roughness,
            contact_form: v.contact_form,
            psi1,
            seed,
            status: String::new(),
            message: None,
            e: None,
            mu: None,
            omega: None,
            tau_c: None,
            slide_length: None,
            energy_error: None,
            steps: None,
            wall_seconds: 0.0,
        }
    }

    fn fill(&mut self, o: &ImpactOutcome) {
        self.status = "released".into();
        self.e = Some(o.e);
        self.mu = Some(o.mu);
        self.omega = Some(o.omega);
        self.tau_c = Some(o.tau_c);
        self.slide_length = Some(o.slide_length);
        self.energy_error = Some(o.energy_error);
        self.steps = Some(o.steps);
        self.wall_seconds = o.wall_seconds;
    }
}

/// Sound speed of the lattice, per unit of l̄ √(k_a/m), and for disk and wall under each reading.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SoundSpeed {
    /// c_L/(l̄ √(k_a/m)) from the arrival of a plane pulse at two stations of a strip.
    pub pulse: f64,
    /// The same from the moduli of the strip, √(E/((1 - ν²) ρ)).
    pub from_moduli: f64,
    pub strip_points: usize,
    /// Reading → (disk c_L, wall c_L) in units of c, from the pulse value.
    pub per_reading: BTreeMap<String, [f64; 2]>,
}

/// Drives the left edge of a strip (top and bottom on rollers, so the wave is plane) at a
/// constant small speed and times the front (band-averaged v_x crossing half the drive speed)
/// at a quarter and at half the length; returns c_L/(l̄ √(k/m)) with unit masses and k = 1.
pub fn pulse_sound_speed(s: &Specimen) -> f64 {
    let n = s.len();
    let mut springs = SpringSet::new(&s.springs, &s.rest, n, 1.0, 0.0);
    let mean_rest = s.rest.iter().sum::<f64>() / s.rest.len() as f64;
    let (mut x, mut y) = (s.x.clone(), s.y.clone());
    let (mut vx, mut vy) = (vec![0.0; n], vec![0.0; n]);
    let (mut fx, mut fy) = (vec![0.0; n], vec![0.0; n]);
    let mut driven = vec![false; n];
    let mut roller = vec![false; n];
    s.left.iter().for_each(|&k| driven[k as usize] = true);
    s.top
        .iter()
        .chain(&s.bottom)
        .for_each(|&k| roller[k as usize] = true);
    let v0 = 1e-4;
    let stations = [s.x_lo + 0.25 * s.width(), s.x_lo + 0.5 * s.width()];
    let bands: Vec<Vec<usize>> = stations
        .iter()
        .map(|&xs| {
            (0..n)
                .filter(|&k| (s.x[k] - xs).abs() < s.spacing)
                .collect()
        })
        .collect();
    // Stiffest mode of a unit-k network: ω_max < √(2 z_max) with z_max ≤ 12 neighbours.
    let dt = 0.05;
    let mut arrival = [f64::NAN; 2];
    let max_steps = (4.0 * s.width() / (0.5 * mean_rest) / dt) as usize;
    let force = |x: &[f64], y: &[f64], fx: &mut [f64], fy: &mut [f64], sp: &mut SpringSet| {
        fx.iter_mut().for_each(|f| *f = 0.0);
        fy.iter_mut().for_each(|f| *f = 0.0);
        sp.add_forces(x, y, fx, fy);
    };
    force(&x, &y, &mut fx, &mut fy, &mut springs);
    for step in 1..=max_steps {
        for k in 0..n {
            if driven[k] {
                vx[k] = v0;
                vy[k] = 0.0;
            } else {
                vx[k] += 0.5 * dt * fx[k];
                vy[k] += if roller[k] { 0.0 } else { 0.5 * dt * fy[k] };
            }
            x[k] += dt * vx[k];
            y[k] += dt * vy[k];
        }
        force(&x, &y, &mut fx, &mut fy, &mut springs);
        for k in 0..n {
            if !driven[k] {
                vx[k] += 0.5 * dt * fx[k];
                if !roller[k] {
                    vy[k] += 0.5 * dt * fy[k];
                }
            }
        }
        let t = step as f64 * dt;
        for (b, band) in bands.iter().enumerate() {
            if arrival[b].is_nan() {
                let mean = band.iter().map(|&k| vx[k]).sum::<f64>() / band.len() as f64;
                if mean >= 0.5 * v0 {
                    arrival[b] = t;
                }
            }
        }
        if !arrival[1].is_nan() {
            break;
        }
    }
    (stations[1] - stations[0]) / (arrival[1] - arrival[0]) / mean_rest
}

/// Measures the sound speed on a strip `length` × `height` at `density` points per R².
pub fn sound_speed(
    params: &ModelParams,
    length: f64,
    height: f64,
    density: f64,
    seed: u64,
    readings: &[UnitsReading],
) -> Result<SoundSpeed, ElasticError> {
    let s = Specimen::random(params, length, height, density, seed)?;
    let pulse = pulse_sound_speed(&s);
    let m = linear_moduli(&s, Protocol::FreeEdges, 1.0)?;
    let mean_rest = s.rest.iter().sum::<f64>() / s.rest.len() as f64;
    let rho = s.len() as f64 / (s.width() * s.height());
    let from_moduli = (m.youngs / ((1.0 - m.poisson * m.poisson) * rho)).sqrt() / mean_rest;
    let lattice = Lattice::build(params, seed)?;
    let (ld, lw) = (
        lattice.disk.mean_rest_length(),
        lattice.wall.mean_rest_length(),
    );
    let per_reading = readings
        .iter()
        .map(|&r| {
            let p = ModelParams {
                reading: r,
                ..params.clone()
            };
            let (kd, kw) = p.spring_constants(ld, lw);
            (
                r.to_string(),
                [pulse * ld * kd.sqrt(), pulse * lw * kw.sqrt()],
            )
        })
        .collect();
    Ok(SoundSpeed {
        pulse,
        from_moduli,
        strip_points: s.len(),
        per_reading,
    })
}

/// One line of the audit table.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AuditLine {
    pub variant: String,
    pub reading: String,
    pub roughness: f64,
    pub contact_form: ContactForm,
    /// Disk and wall c_L (units of c).
    pub sound_disk: f64,
    pub sound_wall: f64,
    pub tau_c_normal: Option<Stat>,
    pub tau_c_formula: f64,
    pub slide_at_6: Option<Stat>,
    pub room: f64,
    /// e and μ at each Ψ1 of the spec (released impacts only).
    pub e: Vec<Option<Stat>>,
    pub mu: Vec<Option<Stat>>,
    /// Status → count over all its impacts.
    pub statuses: BTreeMap<String, usize>,
    pub released: usize,
    pub impacts: usize,
}

/// How the default reading was chosen.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ReadingChoice {
    pub reading: String,
    /// Reading → clues met (completes, τc, μ(3), e(6)).
    pub scores: BTreeMap<String, [bool; 4]>,
    pub reasoning: String,
}

/// Everything the audit measured.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AuditResult {
    pub spec: AuditSpec,
    pub sound: SoundSpeed,
    pub lines: Vec<AuditLine>,
    pub rows: Vec<ImpactRow>,
    pub choice: ReadingChoice,
    pub seconds: f64,
}

/// τc = π (R/c) √ln(4c/v_n) at normal speed v_n (c).
pub fn tau_c_formula(v_n: f64) -> f64 {
    std::f64::consts::PI * (4.0 / v_n).ln().sqrt()
}

/// Runs the audit: every variant at every Ψ1 on `disks` lattices, then the table and the choice.
pub fn run_audit(
    spec: &AuditSpec,
    progress: crate::validation::Progress,
) -> Result<AuditResult, ElasticError> {
    let started = std::time::Instant::now();
    let base = ModelParams {
        disk_points: spec.disk_points,
        wall_points: spec.wall_points,
        ..ModelParams::default()
    };
    let density = spec.disk_points as f64 / std::f64::consts::PI;
    let mut readings: Vec<UnitsReading> = Vec::new();
    for v in &spec.variants {
        if !readings.contains(&v.reading) {
            readings.push(v.reading);
        }
    }
    let sound = sound_speed(&base, 4.0, 1.0, density, spec.first_seed, &readings)?;
    let mut rows = Vec::new();
    for v in &spec.variants {
        let params = spec.params(v);
        for &psi in &spec.psi {
            for d in 0..spec.disks as u64 {
                let seed = spec.first_seed + d;
                let mut row = ImpactRow::new(v, psi, seed);
                let t = std::time::Instant::now();
                match run_impact(&params, psi, seed) {
                    Ok(o) => row.fill(&o),
                    Err(e) => {
                        row.status = e.status().into();
                        row.message = Some(e.to_string());
                        row.wall_seconds = t.elapsed().as_secs_f64();
                    }
                }
                progress(&format!(
                    "audit {} Ψ1={psi} seed {seed}: {} e={} μ={} τc={} ({:.1} s)",
                    row.variant,
                    row.status,
                    crate::format::fixed_opt(row.e, 4),
                    crate::format::fixed_opt(row.mu, 4),
                    crate::format::fixed_opt(row.tau_c, 2),
                    row.wall_seconds
                ));
                rows.push(row);
            }
        }
    }
    let lines = table(spec, &sound, &rows);
    let choice = choose_reading(spec, &lines);
    Ok(AuditResult {
        spec: spec.clone(),
        sound,
        lines,
        rows,
        choice,
        seconds: started.elapsed().as_secs_f64(),
    })
}

fn stat_of(v: Vec<f64>) -> Option<Stat> {
    (!v.is_empty()).then(|| Stat::of(v))
}

/// The audit table, one line a variant, from the raw rows.
pub fn table(spec: &AuditSpec, sound: &SoundSpeed, rows: &[ImpactRow]) -> Vec<AuditLine> {
    let base = ModelParams::default();
    let room = base.wall_width - 2.0 * END_CLEARANCE;
    spec.variants
        .iter()
        .map(|v| {
            let label = v.label();
            let mine: Vec<&ImpactRow> = rows.iter().filter(|r| r.variant == label).collect();
            let at = |psi: f64| mine.iter().filter(move |r| r.psi1 == psi);
            let col = |psi: f64, f: &dyn Fn(&ImpactRow) -> Option<f64>| {
                stat_of(at(psi).filter_map(|r| f(r)).collect())
            };
            let mut statuses = BTreeMap::new();
            for r in &mine {
                *statuses.entry(r.status.clone()).or_insert(0) += 1;
            }
            let speeds = sound
                .per_reading
                .get(&v.reading.to_string())
                .copied()
                .unwrap_or([f64::NAN; 2]);
            AuditLine {
                variant: label.clone(),
                reading: v.reading.to_string(),
                roughness: v.roughness,
                contact_form: v.contact_form,
                sound_disk: speeds[0],
                sound_wall: speeds[1],
                tau_c_normal: col(0.0, &|r| r.tau_c),
                tau_c_formula: tau_c_formula(base.speed),
                slide_at_6: col(6.0, &|r| r.slide_length),
                room,
                e: spec.psi.iter().map(|&p| col(p, &|r| r.e)).collect(),
                mu: spec.psi.iter().map(|&p| col(p, &|r| r.mu)).collect(),
                released: mine.iter().filter(|r| r.status == "released").count(),
                impacts: mine.len(),
                statuses,
            }
        })
        .collect()
}

/// Scores each baseline reading on four clues of the paper and picks the best: every impact
/// completes (released, neither captured nor slid off), τc(0) within [`TAU_FACTOR`] of the
/// formula, μ(3) in [`MU_RANGE`], e(6) > 1, the last two within [`CLUE_SE`] standard errors.
/// Ties go to the τc closest to the formula.
pub fn choose_reading(spec: &AuditSpec, lines: &[AuditLine]) -> ReadingChoice {
    let idx = |psi: f64| spec.psi.iter().position(|&p| p == psi);
    let mut scores = BTreeMap::new();
    let mut best: Option<(usize, f64, String)> = None;
    let mut why = Vec::new();
    for l in lines.iter().filter(|l| {
        spec.variants
            .iter()
            .any(|v| v.label() == l.variant && v.is_baseline())
    }) {
        let completes = l.released == l.impacts && l.impacts > 0;
        let tau = l.tau_c_normal.map(|s| s.mean);
        let tau_ok = tau.is_some_and(|t| {
            t / l.tau_c_formula <= TAU_FACTOR && l.tau_c_formula / t <= TAU_FACTOR
        });
        let sem = |s: &Stat| s.sem();
        let mu3s = idx(3.0).and_then(|i| l.mu[i]);
        let mu3 = mu3s.map(|s| s.mean);
        let mu_ok = mu3s.is_some_and(|s| {
            s.mean + CLUE_SE * sem(&s) >= MU_RANGE.0 && s.mean - CLUE_SE * sem(&s) <= MU_RANGE.1
        });
        let e6s = idx(6.0).and_then(|i| l.e[i]);
        let e6 = e6s.map(|s| s.mean);
        let e_ok = e6s.is_some_and(|s| s.mean + CLUE_SE * sem(&s) > 1.0);
        let marks = [completes, tau_ok, mu_ok, e_ok];
        let score = marks.iter().filter(|&&b| b).count();
        let closeness = tau.map_or(f64::INFINITY, |t| (t / l.tau_c_formula).ln().abs());
        let fmt = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.3}"));
        why.push(format!(
            "{}: {}/4 clues (completes {} of {} impacts; τc(0) = {} vs {:.2}; μ(3) = {}; e(6) = {})",
            l.reading,
            score,
            l.released,
            l.impacts,
            fmt(tau),
            l.tau_c_formula,
            fmt(mu3),
            fmt(e6)
        ));
        scores.insert(l.reading.clone(), marks);
        let better = match &best {
            None => true,
            Some((s, c, _)) => score > *s || (score == *s && closeness < *c),
        };
        if better {
            best = Some((score, closeness, l.reading.clone()));
        }
    }
    let reading = best.map_or_else(|| "none".to_string(), |b| b.2);
    let reasoning = format!(
        "Chosen: {reading} (most clues met; ties broken by τc(0) nearest the formula). {}.",
        why.join("; ")
    );
    ReadingChoice {
        reading,
        scores,
        reasoning,
    }
}
