//! Symplectic integrators for Hamilton's equations of the spring network (MODEL.md §4).
//!
//! A scheme is a sequence of drifts r += c Δτ v and kicks v += d Δτ F/m. Each scheme's
//! coefficients sum to one in drifts and in kicks. Forest–Ruth / Yoshida's triple jump
//! (fourth order, θ = 1/(2 - 2^{1/3})) and velocity Verlet are written in velocity form, starting
//! and ending with a kick,
//! so the last force evaluation of a step is reused by the next ("first same as last"); PEFRL
//! keeps its published position form. Forest–Ruth costs 3 evaluations a step, PEFRL 4 and
//! velocity Verlet 1.
//! Fixed points (inverse mass 0, velocity 0) never move.

use crate::model::params::IntegratorKind;
use crate::model::system::System;

/// One substep of a splitting scheme.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// r += c Δτ v
    Drift(f64),
    /// v += c Δτ F/m (forces at the current positions)
    Kick(f64),
}

/// A symplectic splitting scheme.
#[derive(Clone, Debug, PartialEq)]
pub struct Scheme {
    pub kind: IntegratorKind,
    pub ops: Vec<Op>,
}

/// θ = 1/(2 - 2^{1/3}) of the triple jump.
pub fn triple_jump_theta() -> f64 {
    1.0 / (2.0 - 2f64.powf(1.0 / 3.0))
}

impl Scheme {
    pub fn new(kind: IntegratorKind) -> Self {
        use Op::{Drift as D, Kick as K};
        let ops = match kind {
            IntegratorKind::Verlet => vec![K(0.5), D(1.0), K(0.5)],
            IntegratorKind::ForestRuth => {
                let t = triple_jump_theta();
                vec![
                    K(t / 2.0),
                    D(t),
                    K((1.0 - t) / 2.0),
                    D(1.0 - 2.0 * t),
                    K((1.0 - t) / 2.0),
                    D(t),
                    K(t / 2.0),
                ]
            }
            IntegratorKind::Pefrl => {
                // Omelyan, Mryglod & Folk, Comput. Phys. Commun. 146, 188 (2002), eq. (20),
                // position form (4 fresh evaluations a step).
                let xi = 0.178_617_895_844_809_1;
                let lambda = -0.212_341_831_062_605_4;
                let chi = -0.066_264_582_669_818_5;
                vec![
                    D(xi),
                    K((1.0 - 2.0 * lambda) / 2.0),
                    D(chi),
                    K(lambda),
                    D(1.0 - 2.0 * (chi + xi)),
                    K(lambda),
                    D(chi),
                    K((1.0 - 2.0 * lambda) / 2.0),
                    D(xi),
                ]
            }
        };
        Self { kind, ops }
    }

    /// Force evaluations per step once the first-same-as-last force is reused.
    pub fn evaluations_per_step(&self) -> usize {
        let kicks = self.ops.iter().filter(|o| matches!(o, Op::Kick(_))).count();
        let reused = matches!(self.ops.first(), Some(Op::Kick(_)))
            && matches!(self.ops.last(), Some(Op::Kick(_)));
        kicks - usize::from(reused)
    }

    /// Advances `sys` by one step Δτ.
    pub fn step(&self, sys: &mut System, dt: f64) {
        let mut k = 0;
        while k < self.ops.len() {
            match (self.ops[k], self.ops.get(k + 1)) {
                // A kick followed by a drift is done in one pass over the points: the same
                // arithmetic, one sweep of memory fewer.
                (Op::Kick(c), Some(&Op::Drift(d))) => {
                    if !sys.forces_current {
                        sys.compute_forces();
                    }
                    kick_drift(sys, c * dt, d * dt);
                    k += 2;
                }
                (Op::Kick(c), _) => {
                    if !sys.forces_current {
                        sys.compute_forces();
                    }
                    kick(sys, c * dt);
                    k += 1;
                }
                (Op::Drift(d), _) => {
                    drift(sys, d * dt);
                    k += 1;
                }
            }
        }
    }
}

fn kick_drift(sys: &mut System, hk: f64, hd: f64) {
    let n = sys.x.len();
    let (x, v, f, w) = (
        &mut sys.x[..n],
        &mut sys.vx[..n],
        &sys.fx[..n],
        &sys.inv_mass[..n],
    );
    for k in 0..n {
        v[k] += hk * f[k] * w[k];
        x[k] += hd * v[k];
    }
    let (y, v, f) = (&mut sys.y[..n], &mut sys.vy[..n], &sys.fy[..n]);
    for k in 0..n {
        v[k] += hk * f[k] * w[k];
        y[k] += hd * v[k];
    }
    sys.forces_current = false;
}

fn drift(sys: &mut System, h: f64) {
    for (x, v) in sys.x.iter_mut().zip(&sys.vx) {
        *x += h * v;
    }
    for (y, v) in sys.y.iter_mut().zip(&sys.vy) {
        *y += h * v;
    }
    sys.forces_current = false;
}

fn kick(sys: &mut System, h: f64) {
    for ((v, f), w) in sys.vx.iter_mut().zip(&sys.fx).zip(&sys.inv_mass) {
        *v += h * f * w;
    }
    for ((v, f), w) in sys.vy.iter_mut().zip(&sys.fy).zip(&sys.inv_mass) {
        *v += h * f * w;
    }
}
