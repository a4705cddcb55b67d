//! The stiffest normal mode of a body and the time step it allows.
//!
//! Each point has mass m = 1, each spring the constant k (m c²/R²) of its body. Linearised about
//! the rest state, the spring network's forces are −K u with the stiffness matrix
//! K = Σ_springs k n nᵀ ⊗ [[1, −1], [−1, 1]] (n a spring's unit vector), and its fastest normal
//! mode has ω_max = √λ_max(K) (c/R) on the free points (fixed wall points do not move). A
//! symplectic scheme of step Δτ resolves that mode while ω_max Δτ stays well below its
//! stability limit (1.573 for Forest–Ruth, 2 for Verlet, 1.086 for the inner steps of
//! `respa-forest-ruth`; [`stability_limit`]); [`MAX_OMEGA_DT`] keeps a margin. ω_max is the
//! springs' linear stiffness only: the contact's and the cubic term's are left out.
//!
//! λ_max is estimated by power iteration on K (matrix-free, a fixed start vector, so the result
//! is the same on every run); the Rayleigh quotient approaches λ_max from below, and the
//! Gershgorin bound max_rows Σ_j |K_ij| bounds it from above.
//!
//! [`stability_limit`] is a scheme's limit on ω Δτ, from its own sequence of drifts and kicks on
//! a harmonic oscillator; [`check_time_step`] compares ω_max Δτ of a model with it, as `impact`
//! and `sweep` do before they run.

use crate::model::integrator::{Op, Scheme};
use crate::model::lattice::{Body, Lattice, LatticeError};
use crate::model::params::{IntegratorKind, ModelParams};

/// Largest ω_max Δτ a scan accepts before it halves Δτ (the brief of issue 11: resolve the
/// stiffest body's fastest mode with a margin below the integrators' stability limits).
pub const MAX_OMEGA_DT: f64 = 0.4;
/// Power-iteration steps: the Rayleigh quotient then changes by < 10⁻³ relative on the paper's
/// lattices (its error is second order in the eigenvector's).
pub const POWER_ITERATIONS: usize = 400;

/// λ_max of the stiffness matrix estimated from below (power iteration) and bounded from above
/// (Gershgorin), as ω = √λ in c/R.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OmegaMax {
    /// √ of the Rayleigh quotient after [`POWER_ITERATIONS`] steps.
    pub estimate: f64,
    /// √ of the Gershgorin bound.
    pub bound: f64,
}

fn apply(body: &Body, k: f64, u: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|v| *v = 0.0);
    for &[i, j] in &body.springs {
        let (i, j) = (i as usize, j as usize);
        let (dx, dy) = (body.x[j] - body.x[i], body.y[j] - body.y[i]);
        let r2 = dx * dx + dy * dy;
        let (du, dv) = (u[2 * j] - u[2 * i], u[2 * j + 1] - u[2 * i + 1]);
        // k n (n · (u_j − u_i)), pulling i towards j's displacement and j back.
        let s = k * (dx * du + dy * dv) / r2;
        let (fx, fy) = (s * dx, s * dy);
        out[2 * i] -= fx;
        out[2 * i + 1] -= fy;
        out[2 * j] += fx;
        out[2 * j + 1] += fy;
    }
    for (p, &fixed) in body.fixed.iter().enumerate() {
        if fixed {
            out[2 * p] = 0.0;
            out[2 * p + 1] = 0.0;
        }
    }
}

/// ω_max of `body` with spring constant `k` (m c²/R², unit masses).
pub fn omega_max(body: &Body, k: f64) -> OmegaMax {
    let n = 2 * body.x.len();
    // Gershgorin: row sums of |K| (a fixed point's rows are zero).
    let mut rows = vec![0.0; n];
    for &[i, j] in &body.springs {
        let (i, j) = (i as usize, j as usize);
        let (dx, dy) = (body.x[j] - body.x[i], body.y[j] - body.y[i]);
        let r2 = dx * dx + dy * dy;
        let (xx, xy, yy) = (dx * dx / r2, (dx * dy / r2).abs(), dy * dy / r2);
        for p in [i, j] {
            rows[2 * p] += 2.0 * k * (xx + xy);
            rows[2 * p + 1] += 2.0 * k * (yy + xy);
        }
    }
    let bound = body
        .fixed
        .iter()
        .enumerate()
        .filter(|(_, &f)| !f)
        .map(|(p, _)| rows[2 * p].max(rows[2 * p + 1]))
        .fold(0.0, f64::max);
    // Power iteration from a fixed, non-symmetric start vector.
    let mut u: Vec<f64> = (0..n)
        .map(|d| {
            ((d as f64 * 0.618_033_988_749_895).fract() - 0.5) * if d % 3 == 0 { -1.0 } else { 1.0 }
        })
        .collect();
    let mut ku = vec![0.0; n];
    let mut lambda = 0.0;
    for _ in 0..POWER_ITERATIONS {
        apply(body, k, &u, &mut ku);
        let (uu, uku): (f64, f64) = u
            .iter()
            .zip(&ku)
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x * x, b + x * y));
        if uu == 0.0 {
            break;
        }
        lambda = uku / uu;
        let norm = ku.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            break;
        }
        for (a, b) in u.iter_mut().zip(&ku) {
            *a = b / norm;
        }
    }
    OmegaMax {
        estimate: lambda.max(0.0).sqrt(),
        bound: bound.sqrt(),
    }
}

/// The time step `base / 2^k` with the smallest k ≥ 0 at which `omega · Δτ ≤ max_omega_dt`.
///
/// ```
/// use restitution::model::stability::halved_time_step;
/// assert_eq!(halved_time_step(1e-3, 300.0, 0.4), 1e-3);
/// assert_eq!(halved_time_step(1e-3, 900.0, 0.4), 2.5e-4);
/// ```
pub fn halved_time_step(base: f64, omega: f64, max_omega_dt: f64) -> f64 {
    let mut dt = base;
    while omega * dt > max_omega_dt && dt > base * 1e-6 {
        dt /= 2.0;
    }
    dt
}

/// ω_max of the stiffer body of `params`, largest over the lattices of `seeds` (c/R).
pub fn stiffest_mode(
    params: &ModelParams,
    seeds: impl IntoIterator<Item = u64>,
) -> Result<OmegaMax, LatticeError> {
    let mut best = OmegaMax {
        estimate: 0.0,
        bound: 0.0,
    };
    for seed in seeds {
        let lattice = Lattice::build(params, seed)?;
        let (kd, kw) = params.spring_constants(
            lattice.disk.mean_rest_length(),
            lattice.wall.mean_rest_length(),
        );
        for w in [omega_max(&lattice.disk, kd), omega_max(&lattice.wall, kw)] {
            best.estimate = best.estimate.max(w.estimate);
            best.bound = best.bound.max(w.bound);
        }
    }
    Ok(best)
}

/// Step of the scan for the first unstable ω Δτ in [`stability_limit`]; the limit is then
/// bisected to far below it.
const LIMIT_SCAN_STEP: f64 = 1e-3;
/// Bisections of that step: 2⁻³⁰ of it, far below any margin that matters.
const LIMIT_BISECTIONS: usize = 30;

/// The trace of one step's matrix on the oscillator x'' = −ω² x, state (x, v/ω), at h = ω Δτ.
/// Under `respa-forest-ruth` the disk's modes move only in the inner velocity-Verlet steps of
/// d Δτ, M of them for each drift d (the outer kicks carry the wall's springs).
fn step_trace(scheme: &Scheme, h: f64) -> f64 {
    let mut m = [[1.0, 0.0], [0.0, 1.0]];
    let mut apply = |op: Op| {
        let [[a, b], [c, d]] = m;
        m = match op {
            Op::Drift(k) => [[a + k * h * c, b + k * h * d], [c, d]],
            Op::Kick(k) => [[a, b], [c - k * h * a, d - k * h * b]],
        };
    };
    for &op in &scheme.ops {
        match (scheme.kind, op) {
            (IntegratorKind::RespaForestRuth, Op::Kick(_)) => {}
            (IntegratorKind::RespaForestRuth, Op::Drift(d)) => {
                for _ in 0..scheme.substeps {
                    apply(Op::Kick(d / 2.0));
                    apply(Op::Drift(d));
                    apply(Op::Kick(d / 2.0));
                }
            }
            (_, op) => apply(op),
        }
    }
    m[0][0] + m[1][1]
}

/// The largest ω Δτ at which `scheme` is stable on a harmonic oscillator of frequency ω: below
/// it, the step's matrix (determinant 1) has |trace| < 2 and the motion stays bounded; past it,
/// it grows by a factor each step. Δτ is the model's `time_step` (the disk's step), so under
/// `respa-forest-ruth` the limit is that of the disk's inner velocity-Verlet steps of θ Δτ,
/// (1 − 2θ) Δτ and θ Δτ, M of each, in sequence: 1.086 (the wall's outer step M Δτ is kept
/// below the disk's by [`ModelParams::validate`]). Forest–Ruth's is 1.573 and Verlet's 2.
///
/// ```
/// use restitution::model::integrator::Scheme;
/// use restitution::model::params::IntegratorKind;
/// use restitution::model::stability::stability_limit;
/// assert!((stability_limit(&Scheme::new(IntegratorKind::Verlet)) - 2.0).abs() < 1e-6);
/// assert!((stability_limit(&Scheme::new(IntegratorKind::ForestRuth)) - 1.573).abs() < 1e-3);
/// assert!((stability_limit(&Scheme::new(IntegratorKind::RespaForestRuth)) - 1.086).abs() < 1e-3);
/// ```
pub fn stability_limit(scheme: &Scheme) -> f64 {
    let stable = |h: f64| step_trace(scheme, h).abs() < 2.0;
    let mut lo = 0.0;
    while stable(lo + LIMIT_SCAN_STEP) {
        lo += LIMIT_SCAN_STEP;
    }
    let mut hi = lo + LIMIT_SCAN_STEP;
    for _ in 0..LIMIT_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// A model's time step against its stiffest mode, as a scan cell's Δτ is chosen.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TimeStepCheck {
    /// Δτ (R/c), the model's `time_step`.
    pub time_step: f64,
    /// ω_max of the stiffer body ([`stiffest_mode`]).
    pub omega_max: OmegaMax,
    /// ω_max Δτ with the estimate.
    pub omega_dt: f64,
    /// The scheme's limit on ω Δτ ([`stability_limit`]).
    pub limit: f64,
    /// A Δτ that would do: the largest (paper's Δτ) / 2^k with ω_max Δτ ≤ [`MAX_OMEGA_DT`], as a
    /// scan would choose.
    pub suggested: f64,
}

impl TimeStepCheck {
    /// Whether ω_max Δτ lies within the scheme's stable range.
    pub fn stable(&self) -> bool {
        self.omega_dt < self.limit
    }
}

/// ω_max Δτ of `params` on the lattices of `seeds`, against the limit of its scheme.
pub fn check_time_step(
    params: &ModelParams,
    seeds: impl IntoIterator<Item = u64>,
) -> Result<TimeStepCheck, LatticeError> {
    let omega = stiffest_mode(params, seeds)?;
    Ok(TimeStepCheck {
        time_step: params.time_step,
        omega_max: omega,
        omega_dt: omega.estimate * params.time_step,
        limit: stability_limit(&Scheme::for_params(params)),
        suggested: halved_time_step(
            ModelParams::default().time_step,
            omega.estimate,
            MAX_OMEGA_DT,
        ),
    })
}
