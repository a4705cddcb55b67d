//! The stiffest normal mode of a body and the time step it allows.
//!
//! Each point has mass m = 1, each spring the constant k (m c²/R²) of its body. Linearised about
//! the rest state, the spring network's forces are −K u with the stiffness matrix
//! K = Σ_springs k n nᵀ ⊗ [[1, −1], [−1, 1]] (n a spring's unit vector), and its fastest normal
//! mode has ω_max = √λ_max(K) (c/R) on the free points (fixed wall points do not move). A
//! symplectic scheme of step Δτ resolves that mode while ω_max Δτ stays well below its
//! stability limit (about 1.57 for Forest–Ruth, 2 for Verlet); [`MAX_OMEGA_DT`] keeps a margin.
//!
//! λ_max is estimated by power iteration on K (matrix-free, a fixed start vector, so the result
//! is the same on every run); the Rayleigh quotient approaches λ_max from below, and the
//! Gershgorin bound max_rows Σ_j |K_ij| bounds it from above.

use crate::model::lattice::Body;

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
