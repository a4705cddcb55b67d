//! Throughput of the spring network alone: the network that `restitution export-lammps` writes
//! for LAMMPS (same seed, Ψ1 and model, same positions and velocities), stepped here with its
//! springs only and no contact, so the two engines do the same work. `benches/lammps.sh` runs
//! both side by side.
//!
//! Two timings: whole steps of the chosen integrator ([`Scheme::step`]), and bare force
//! evaluations ([`System::compute_forces`]), each over `steps` repetitions after a warm-up on a
//! copy of the start. Wall-clock times, one thread.
//!
//! With `lanes` L > 1 the network runs as a [`Batch`] of L copies, one per SIMD lane, as a sweep
//! runs the angles of one disk; the rates count network steps summed over the lanes, so they
//! compare per core with one LAMMPS process stepping one network. With `lanes` 0 (`auto`) the
//! count is the one a sweep's `auto` would take for this network and integrator: a calibration
//! ([`calibrate`]) of every count first, then the timing at the fastest.
//!
//! The report names the processor ([`CpuId`]: vendor, family, model, L2, the kernel's SIMD
//! width), as every speed figure of PERFORMANCE.md does.

pub mod lammps;

use crate::cpu::CpuId;
use crate::model::batch::calibrate::{calibrate, Calibration};
use crate::model::batch::{Batch, LANE_CHOICES};
use crate::model::forces::kernel_name;
use crate::model::impact::ImpactError;
use crate::model::integrator::{Scheme, Stepper};
use crate::model::params::{IntegratorKind, ModelParams};
use crate::model::system::System;
use lammps::network;
use serde::Serialize;
use std::time::Instant;

/// Options of one bench run.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    pub steps: u64,
    pub seed: u64,
    pub psi1: f64,
    pub integrator: IntegratorKind,
    pub params: ModelParams,
    /// Networks stepped together, one per SIMD lane: 1 (the single-impact path), 2, 4 or 8, or 0
    /// for the count a calibration finds fastest (`auto`).
    pub lanes: usize,
}

/// What one bench run measured. `steps_per_second` is whole steps of `integrator`;
/// `evaluations_per_second` bare force evaluations (springs only); both are network steps (or
/// evaluations) summed over the `lanes` networks stepped together, on one thread.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    pub steps_per_second: f64,
    pub springs: usize,
    pub points: usize,
    pub integrator: IntegratorKind,
    /// Wall time of the timed steps (s).
    pub seconds: f64,
    pub steps: u64,
    pub evaluations_per_second: f64,
    /// Wall time of `steps` bare force evaluations (s).
    pub evaluation_seconds: f64,
    /// Which copy of the spring kernel ran (avx512, avx2, portable).
    pub kernel: &'static str,
    /// Networks stepped together, one per SIMD lane (1: the single-impact path).
    pub lanes: usize,
    /// With `auto`: the calibration that chose `lanes`, per network step at each count.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibration: Option<Calibration>,
    /// The processor: vendor, family and model numbers, L2 a core, the kernel's SIMD width.
    pub cpu: CpuId,
    pub seed: u64,
    pub psi1: f64,
    pub time_step: f64,
    pub version: &'static str,
}

/// Times `steps` steps and `steps` force evaluations of [`network`].
pub fn run(opts: &BenchOptions) -> Result<BenchReport, ImpactError> {
    let sys = network(&opts.params, opts.psi1, opts.seed)?;
    let scheme = Scheme::with_substeps(opts.integrator, opts.params.respa_substeps);
    let dt = scheme.step_length(opts.params.time_step);
    let calibration = (opts.lanes == 0).then(|| {
        let mut start = sys.clone();
        scheme.prologue(&mut start);
        calibrate(&start, &scheme, dt, &LANE_CHOICES)
    });
    let lanes = match &calibration {
        Some(c) => c.fastest().unwrap_or(1),
        None => opts.lanes,
    };
    let (seconds, evaluation_seconds) = match lanes {
        1 => time_single(sys.clone(), &scheme, dt, opts.steps),
        2 => time_batch::<2>(&sys, &scheme, dt, opts.steps),
        4 => time_batch::<4>(&sys, &scheme, dt, opts.steps),
        8 => time_batch::<8>(&sys, &scheme, dt, opts.steps),
        other => {
            return Err(ImpactError::Params(
                crate::model::params::ParamsError::Invalid {
                    field: "lanes",
                    value: other.to_string(),
                    reason: "must be 1, 2, 4 or 8",
                },
            ))
        }
    };
    let per = lanes as f64 * opts.steps as f64;
    Ok(BenchReport {
        steps_per_second: per / seconds,
        springs: sys.springs(),
        points: sys.len(),
        integrator: opts.integrator,
        seconds,
        steps: opts.steps,
        evaluations_per_second: per / evaluation_seconds,
        evaluation_seconds,
        kernel: kernel_name(),
        lanes,
        calibration,
        cpu: CpuId::here(),
        seed: opts.seed,
        psi1: opts.psi1,
        time_step: dt,
        version: env!("CARGO_PKG_VERSION"),
    })
}

/// Seconds of `steps` steps and of `steps` force evaluations of one network, after a warm-up.
fn time_single(sys: System, scheme: &Scheme, dt: f64, steps: u64) -> (f64, f64) {
    time(sys, scheme, dt, steps, System::compute_forces)
}

/// [`time_single`] for a batch of L copies of the network.
fn time_batch<const L: usize>(sys: &System, scheme: &Scheme, dt: f64, steps: u64) -> (f64, f64) {
    let mut start = sys.clone();
    scheme.prologue(&mut start);
    let mut batch = Batch::<L>::new(&start).expect("the network's spring sets do not overlap");
    for l in 0..L {
        batch.load(l, start.clone());
    }
    time(batch, scheme, dt, steps, Batch::compute_forces)
}

/// Seconds of `steps` steps of `state` (after as many warm-up steps, at most 200, on a copy),
/// then of `steps` calls of `evaluate`, its bare force evaluation.
fn time<S: Stepper + Clone>(
    mut state: S,
    scheme: &Scheme,
    dt: f64,
    steps: u64,
    evaluate: fn(&mut S),
) -> (f64, f64) {
    let mut copy = state.clone();
    for _ in 0..steps.clamp(1, 200) {
        scheme.step(&mut copy, dt);
    }
    let t = Instant::now();
    for _ in 0..steps {
        scheme.step(&mut state, dt);
    }
    let seconds = t.elapsed().as_secs_f64();
    std::hint::black_box(&mut state);
    let t = Instant::now();
    for _ in 0..steps {
        evaluate(&mut state);
        std::hint::black_box(&mut state);
    }
    (seconds, t.elapsed().as_secs_f64())
}
