//! How many lanes a batch takes on this processor, measured: `--lanes auto`.
//!
//! The fastest lane count depends on the CPU, not only on its SIMD width. At 8 lanes a
//! network's columns outgrow the second-level cache of some CPUs, and then a batch step costs
//! more per network than one impact alone. (PERFORMANCE.md: on a Zen 4 and an Ice Lake server,
//! both AVX-512, 8 lanes took 1.7× the time of 4 per network step.) So [`calibrate`] times a few
//! steps of the very system and integrator that will run, at each lane count asked for. Each
//! sample steps one batch by [`SAMPLE_NETWORK_STEPS`] network steps (at L lanes, that many
//! divided by L batch steps) after one untimed step that brings its columns back into the
//! caches. The lane counts take turns, [`ROUNDS`] times, each round starting at the next
//! count, so a noisy moment spoils one sample of one count, and each count keeps its best.
//! [`Calibration::fastest`] is the count of the least time per network step, never one slower
//! than 1 lane where 1 was measured.
//!
//! The lanes never change the bits, so neither does this choice: it is a choice of speed only.
//! At paper size (4,800 points) a calibration of 1, 2, 4 and 8 lanes takes about a second.

use super::{Batch, LANE_CHOICES};
use crate::model::integrator::Scheme;
use crate::model::system::System;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Network steps each sample times (64 steps of one impact, 8 steps of a batch of 8).
pub const SAMPLE_NETWORK_STEPS: usize = 64;

/// Samples of each lane count, taken in turn.
pub const ROUNDS: usize = 5;

/// The best time per network step of one lane count.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LaneTiming {
    pub lanes: usize,
    /// The least over the samples of a sample's time divided by its network steps, µs.
    pub us_per_network_step: f64,
}

/// What a calibration measured: one [`LaneTiming`] per lane count, in the order asked.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    pub timings: Vec<LaneTiming>,
}

impl Calibration {
    /// The lane count of the least time per network step; of equal times, the fewer lanes. A
    /// count slower than 1 lane is never the answer, since 1 lane is then faster.
    ///
    /// ```
    /// use restitution::model::batch::calibrate::{Calibration, LaneTiming};
    /// let t = |lanes, us| LaneTiming { lanes, us_per_network_step: us };
    /// let c = Calibration { timings: vec![t(1, 629.0), t(2, 410.0), t(4, 251.0), t(8, 442.0)] };
    /// assert_eq!(c.fastest(), Some(4));
    /// ```
    pub fn fastest(&self) -> Option<usize> {
        let mut best: Option<LaneTiming> = None;
        for &t in &self.timings {
            if best.is_none_or(|b| t.us_per_network_step < b.us_per_network_step) {
                best = Some(t);
            }
        }
        best.map(|b| b.lanes)
    }

    /// The calibrations of several threads, run at once, as one: each lane count's mean over
    /// the threads of its best time (the threads of a sweep share the machine, so a sweep runs
    /// at the rate they show together). Lane counts missing from any thread are dropped.
    pub fn mean_of(all: &[Calibration]) -> Calibration {
        let Some(first) = all.first() else {
            return Calibration::default();
        };
        let timings = first
            .timings
            .iter()
            .filter_map(|t| {
                let times: Vec<f64> = all
                    .iter()
                    .filter_map(|c| c.timings.iter().find(|u| u.lanes == t.lanes))
                    .map(|u| u.us_per_network_step)
                    .collect();
                (times.len() == all.len()).then(|| LaneTiming {
                    lanes: t.lanes,
                    us_per_network_step: times.iter().sum::<f64>() / times.len() as f64,
                })
            })
            .collect();
        Calibration { timings }
    }

    /// `1: 629 µs, 2: 410 µs, 4: 251 µs, 8: 442 µs` (time per network step at each count).
    pub fn describe(&self) -> String {
        self.timings
            .iter()
            .map(|t| format!("{}: {:.0} µs", t.lanes, t.us_per_network_step))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// One lane count's state under calibration: an impact alone, or a batch of L copies of it.
enum Timed {
    One(Box<System>),
    Two(Box<Batch<2>>),
    Four(Box<Batch<4>>),
    Eight(Box<Batch<8>>),
}

impl Timed {
    /// `start` (after [`Scheme::prologue`]) alone, or in every lane of a batch of `lanes`.
    fn new(start: &System, lanes: usize) -> Option<Self> {
        fn batch<const L: usize>(start: &System) -> Option<Box<Batch<L>>> {
            let mut b = Batch::<L>::new(start)?;
            for l in 0..L {
                b.load(l, start.clone());
            }
            Some(Box::new(b))
        }
        Some(match lanes {
            1 => Timed::One(Box::new(start.clone())),
            2 => Timed::Two(batch(start)?),
            4 => Timed::Four(batch(start)?),
            8 => Timed::Eight(batch(start)?),
            _ => return None,
        })
    }

    fn lanes(&self) -> usize {
        match self {
            Timed::One(_) => 1,
            Timed::Two(_) => 2,
            Timed::Four(_) => 4,
            Timed::Eight(_) => 8,
        }
    }

    /// `n` steps of the impact or the batch.
    fn steps(&mut self, scheme: &Scheme, dt: f64, n: usize) {
        for _ in 0..n {
            match self {
                Timed::One(s) => scheme.step(s.as_mut(), dt),
                Timed::Two(b) => scheme.step(b.as_mut(), dt),
                Timed::Four(b) => scheme.step(b.as_mut(), dt),
                Timed::Eight(b) => scheme.step(b.as_mut(), dt),
            }
        }
    }

    /// One sample: an untimed step, then [`SAMPLE_NETWORK_STEPS`] network steps timed; µs per
    /// network step.
    fn sample(&mut self, scheme: &Scheme, dt: f64) -> f64 {
        let lanes = self.lanes();
        let steps = (SAMPLE_NETWORK_STEPS / lanes).max(1);
        self.steps(scheme, dt, 1);
        let t = Instant::now();
        self.steps(scheme, dt, steps);
        1e6 * t.elapsed().as_secs_f64() / (steps * lanes) as f64
    }
}

/// Times steps of `dt` of `scheme` from `start` (a system after [`Scheme::prologue`], e.g. an
/// impact placed above the wall) at each lane count of `choices` (of [`LANE_CHOICES`]; others
/// are skipped), as the module's documentation describes. One thread; wall-clock time.
pub fn calibrate(start: &System, scheme: &Scheme, dt: f64, choices: &[usize]) -> Calibration {
    let mut timed: Vec<Timed> = choices
        .iter()
        .filter(|l| LANE_CHOICES.contains(l))
        .filter_map(|&l| Timed::new(start, l))
        .collect();
    let mut best = vec![f64::INFINITY; timed.len()];
    for t in &mut timed {
        t.steps(scheme, dt, 1);
    }
    for round in 0..ROUNDS {
        for k in 0..timed.len() {
            let i = (round + k) % timed.len();
            best[i] = best[i].min(timed[i].sample(scheme, dt));
        }
    }
    let timings = timed
        .iter()
        .zip(best)
        .map(|(t, us)| LaneTiming {
            lanes: t.lanes(),
            us_per_network_step: us,
        })
        .collect();
    Calibration { timings }
}
