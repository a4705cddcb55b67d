//! Synthetic sweeps for the claims tests: per-disk impacts made to order, so that the rules,
//! which resample whole disks, see a disk-by-angle table with known means and spreads.
#![allow(dead_code)]

use restitution::claims::evidence::{AngleStats, DiskImpact, Observed, Sweep};
use statrs::distribution::{ContinuousCDF, Normal};

/// How the disks of a synthetic sweep relate across angles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pairing {
    /// Disk k sits at the same quantile of every angle's spread: a pure per-disk offset, as a
    /// stiff disk is stiff everywhere (differences between angles are exact).
    Offsets,
    /// Disk k's quantile is rotated from angle to angle: the disks do not pair.
    Scrambled,
}

/// n standard scores with mean exactly 0 and sample sd exactly 1 (normal quantiles, rescaled).
pub fn scores(n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![0.0; n];
    }
    let q: Vec<f64> = (0..n)
        .map(|k| Normal::standard().inverse_cdf((k as f64 + 0.5) / n as f64))
        .collect();
    let m = q.iter().sum::<f64>() / n as f64;
    let sd = (q.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    q.iter().map(|x| (x - m) / sd).collect()
}

/// A sweep whose every row has the given means and sds: `r.n` finished disks (seeds 0..n) and
/// `r.n_failed` failed ones (seeds after them), |ω|, τc and x_c − x_a at the row's means.
pub fn sweep(rows: &[AngleStats], pairing: Pairing) -> Sweep {
    let angles: Vec<f64> = rows.iter().map(|r| r.psi1).collect();
    let mut impacts = Vec::new();
    for (a, r) in rows.iter().enumerate() {
        let z = scores(r.n);
        let at = |k: usize, shift: usize| match pairing {
            Pairing::Offsets => z[k],
            Pairing::Scrambled => z[(k + shift * a) % r.n],
        };
        for k in 0..r.n {
            impacts.push(DiskImpact {
                psi1: r.psi1,
                seed: k as u64,
                observed: Some(Observed {
                    e: r.e_mean + r.e_sd * at(k, 7),
                    mu: r.mu_mean + r.mu_sd * at(k, 13),
                    omega: r.omega_abs_mean,
                    tau_c: r.tau_c_mean,
                    xc_xa: r.xc_xa_mean.unwrap_or(f64::NAN),
                    tilt: f64::NAN,
                    energy_error: r.energy_error_max,
                }),
            });
        }
        for k in r.n..r.n + r.n_failed {
            impacts.push(DiskImpact {
                psi1: r.psi1,
                seed: k as u64,
                observed: None,
            });
        }
    }
    Sweep::from_impacts(&angles, &impacts).expect("a well-formed synthetic sweep")
}

/// A paired ensemble: `disks` disks at `angles`, disk k's e at Ψ1 = `mean(Ψ1)` + a per-disk
/// offset (sd `offset_sd`) + noise correlated across neighbouring angles (AR(1) with
/// correlation `rho` from one angle to the next, sd `noise_sd`); μ likewise, a tenth the size.
pub fn paired_ensemble(
    angles: &[f64],
    disks: usize,
    mean: impl Fn(f64) -> f64,
    offset_sd: f64,
    noise_sd: f64,
    rho: f64,
    seed: u64,
) -> Sweep {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut impacts = Vec::new();
    for k in 0..disks {
        let z0: f64 = StandardNormal.sample(&mut rng);
        let offset = offset_sd * z0;
        let mut noise: f64 = StandardNormal.sample(&mut rng);
        for (a, &psi1) in angles.iter().enumerate() {
            if a > 0 {
                let fresh: f64 = StandardNormal.sample(&mut rng);
                noise = rho * noise + (1.0 - rho * rho).sqrt() * fresh;
            }
            let e = mean(psi1) + offset + noise_sd * noise;
            impacts.push(DiskImpact {
                psi1,
                seed: 1 + k as u64,
                observed: Some(Observed::e_mu(e, 0.1 * e)),
            });
        }
    }
    Sweep::from_impacts(angles, &impacts).expect("a well-formed synthetic ensemble")
}
