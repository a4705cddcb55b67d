//! Throughput of the spring network alone: the network that `restitution export-lammps` writes
//! for LAMMPS (same seed, Ψ1 and model, same positions and velocities), stepped here with its
//! springs only and no contact, so the two engines do the same work. `benches/lammps.sh` runs
//! both side by side.
//!
//! Two timings: whole steps of the chosen integrator ([`Scheme::step`]), and bare force
//! evaluations ([`System::compute_forces`]), each over `steps` repetitions after a warm-up on a
//! copy of the start. Wall-clock times, one thread.

pub mod lammps;

use crate::model::forces::kernel_name;
use crate::model::impact::ImpactError;
use crate::model::integrator::Scheme;
use crate::model::params::{IntegratorKind, ModelParams};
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
}

/// What one bench run measured. `steps_per_second` is whole steps of `integrator`;
/// `evaluations_per_second` bare force evaluations (springs only).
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
    pub seed: u64,
    pub psi1: f64,
    pub time_step: f64,
    pub version: &'static str,
}

/// Times `steps` steps and `steps` force evaluations of [`network`].
pub fn run(opts: &BenchOptions) -> Result<BenchReport, ImpactError> {
    let mut sys = network(&opts.params, opts.psi1, opts.seed)?;
    let scheme = Scheme::with_substeps(opts.integrator, opts.params.respa_substeps);
    let dt = scheme.step_length(opts.params.time_step);
    let warm = opts.steps.clamp(1, 200);
    let mut copy = sys.clone();
    for _ in 0..warm {
        scheme.step(&mut copy, dt);
    }
    let t = Instant::now();
    for _ in 0..opts.steps {
        scheme.step(&mut sys, dt);
    }
    let seconds = t.elapsed().as_secs_f64();
    std::hint::black_box(&sys.x);
    let t = Instant::now();
    for _ in 0..opts.steps {
        sys.compute_forces();
        std::hint::black_box(&sys.fx);
    }
    let evaluation_seconds = t.elapsed().as_secs_f64();
    Ok(BenchReport {
        steps_per_second: opts.steps as f64 / seconds,
        springs: sys.springs(),
        points: sys.len(),
        integrator: opts.integrator,
        seconds,
        steps: opts.steps,
        evaluations_per_second: opts.steps as f64 / evaluation_seconds,
        evaluation_seconds,
        kernel: kernel_name(),
        seed: opts.seed,
        psi1: opts.psi1,
        time_step: dt,
        version: env!("CARGO_PKG_VERSION"),
    })
}
