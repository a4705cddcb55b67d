//! Ensembles of disks: per-angle means and standard errors of e and μ, and the bootstrap that
//! resamples whole disks and refits. A disk (its seed) carries all its angles into a resample
//! ([`crate::stats::paired::Bootstrap::draws`]): one disk's e and μ at different angles are
//! paired, and resampling within each angle would treat them as independent (the standard
//! errors of eq. (11)'s parameters come out about 3× too small on the main sweep).

use crate::stats::paired::Bootstrap;
use crate::stats::Stat;
use crate::theory::fit::{
    fit_e_alpha, fit_mu, AnglePoint, BootstrapSummary, DiskSample, EBootstrap, EFit, FitError,
    MuBootstrap, MuFit, ANGLE_GROUP_TOL, BOOT_LOWER_QUANTILE, BOOT_UPPER_QUANTILE,
    MAX_BOOT_FAIL_FRACTION,
};
use crate::theory::TanAlphaSign;
use statrs::statistics::{Data, OrderStatistics};

// ---------------------------------------------------------------------------------------------
// Ensembles and bootstrap
// ---------------------------------------------------------------------------------------------

fn group_samples(samples: &[DiskSample]) -> Result<Vec<Vec<DiskSample>>, FitError> {
    for (index, s) in samples.iter().enumerate() {
        for (field, v) in [("psi1", s.psi1), ("e", s.e), ("mu", s.mu)] {
            if !v.is_finite() {
                return Err(FitError::NonFiniteInput { index, field });
            }
        }
    }
    let mut sorted = samples.to_vec();
    sorted.sort_by(|a, b| a.psi1.total_cmp(&b.psi1)); // stable: disk order kept within an angle
    let mut groups: Vec<Vec<DiskSample>> = Vec::new();
    for s in sorted {
        match groups.last_mut() {
            Some(g) if (s.psi1 - g[0].psi1).abs() <= ANGLE_GROUP_TOL * (1.0 + s.psi1.abs()) => {
                g.push(s)
            }
            _ => groups.push(vec![s]),
        }
    }
    Ok(groups)
}

/// Mean and standard error of one angle's disks (no standard error for a single disk). The
/// inputs are checked finite, and a group is never empty.
fn mean_sem(xs: impl Iterator<Item = f64>) -> (f64, Option<f64>) {
    let s = Stat::of(xs);
    (s.mean, s.checked_sem())
}

/// Per-angle means and SEMs. With `reference` (the full-sample points) the weighting follows it
/// and a resample's zero or undefined SEM is replaced by the reference SEM of that angle.
fn points_from_groups(
    groups: &[Vec<DiskSample>],
    reference: Option<&[AnglePoint]>,
) -> Vec<AnglePoint> {
    let weighted = match reference {
        Some(r) => r.iter().all(|p| p.e_err.is_some()),
        None => groups.iter().all(|g| g.len() >= 2),
    };
    groups
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let (e, e_sem) = mean_sem(g.iter().map(|s| s.e));
            let (mu, mu_sem) = mean_sem(g.iter().map(|s| s.mu));
            let pick = |sem: Option<f64>, refv: Option<f64>| -> Option<f64> {
                if !weighted {
                    return None;
                }
                match (sem, refv) {
                    (Some(s), _) if s > 0.0 => Some(s),
                    (_, Some(r)) => Some(r),
                    (s, None) => s,
                }
            };
            let r = reference.map(|r| r[i]);
            AnglePoint {
                psi1: g[0].psi1,
                e,
                e_err: pick(e_sem, r.and_then(|r| r.e_err)),
                mu,
                mu_err: pick(mu_sem, r.and_then(|r| r.mu_err)),
            }
        })
        .collect()
}

/// Per-angle means and standard errors of the mean from per-disk samples (angles grouped by Ψ1
/// within [`ANGLE_GROUP_TOL`], sorted by Ψ1). If any angle has a single disk, no errors are set
/// (the fits then use unit weights).
pub fn angle_points_from_samples(samples: &[DiskSample]) -> Result<Vec<AnglePoint>, FitError> {
    Ok(points_from_groups(&group_samples(samples)?, None))
}

/// The angles' groups of one resample: every sample of a disk drawn `counts[k]` times (k its
/// index in `seeds`) enters that many times; `None` if an angle drew no disk.
fn resample(
    groups: &[Vec<DiskSample>],
    seeds: &[u64],
    counts: &[u32],
) -> Option<Vec<Vec<DiskSample>>> {
    groups
        .iter()
        .map(|g| {
            let r: Vec<DiskSample> = g
                .iter()
                .flat_map(|s| {
                    let k = seeds.binary_search(&s.seed).expect("every seed is listed");
                    std::iter::repeat_n(*s, counts[k] as usize)
                })
                .collect();
            (!r.is_empty()).then_some(r)
        })
        .collect()
}

fn summarize(values: Vec<f64>) -> BootstrapSummary {
    let s = Stat::of(values.iter().copied());
    let mut data = Data::new(values);
    BootstrapSummary {
        mean: s.mean,
        sd: s.sd,
        p16: data.quantile(BOOT_LOWER_QUANTILE),
        p84: data.quantile(BOOT_UPPER_QUANTILE),
    }
}

/// Runs `n_boot` refits on resampled groups, returns the successful parameter vectors.
fn bootstrap_runs<F>(
    groups: &[Vec<DiskSample>],
    reference: &[AnglePoint],
    n_boot: usize,
    seed: u64,
    refit: F,
) -> Result<(Vec<Vec<f64>>, usize), FitError>
where
    F: Fn(&[AnglePoint]) -> Result<Vec<f64>, FitError>,
{
    if n_boot < 2 {
        return Err(FitError::InvalidArgument(format!(
            "bootstrap needs at least 2 refits, got {n_boot}"
        )));
    }
    let mut seeds: Vec<u64> = groups.iter().flatten().map(|s| s.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    let plan = Bootstrap {
        resamples: n_boot,
        level: BOOT_UPPER_QUANTILE - BOOT_LOWER_QUANTILE,
        seed,
    };
    let mut ok = Vec::with_capacity(n_boot);
    let mut failed = 0;
    let mut last = String::new();
    for counts in plan.draws(seeds.len()) {
        let Some(groups) = resample(groups, &seeds, &counts) else {
            failed += 1;
            last = "a resample drew no disk at some angle".into();
            continue;
        };
        let pts = points_from_groups(&groups, Some(reference));
        match refit(&pts) {
            Ok(p) => ok.push(p),
            Err(e) => {
                failed += 1;
                last = e.to_string();
            }
        }
    }
    if failed as f64 > MAX_BOOT_FAIL_FRACTION * n_boot as f64 || ok.len() < 2 {
        return Err(FitError::BootstrapFailed {
            failed,
            total: n_boot,
            last,
        });
    }
    Ok((ok, failed))
}

/// [`fit_mu`] on the per-angle means of `samples`, plus a bootstrap: whole disks (their seeds,
/// all angles together) are resampled with replacement (ChaCha8, `seed`), per-angle means and
/// SEMs recomputed, and eq. (11) refitted `n_boot` times.
pub fn bootstrap_mu(
    samples: &[DiskSample],
    v0_over_c: f64,
    n_boot: usize,
    seed: u64,
) -> Result<MuFit, FitError> {
    let groups = group_samples(samples)?;
    let points = points_from_groups(&groups, None);
    let mut fit = fit_mu(&points, v0_over_c)?;
    let (runs, n_failed) = bootstrap_runs(&groups, &points, n_boot, seed, |pts| {
        fit_mu(pts, v0_over_c).map(|f| vec![f.eta0_rho_r.value, f.beta.value])
    })?;
    fit.bootstrap = Some(MuBootstrap {
        n_boot,
        seed,
        n_failed,
        eta0_rho_r: summarize(runs.iter().map(|r| r[0]).collect()),
        beta: summarize(runs.iter().map(|r| r[1]).collect()),
    });
    Ok(fit)
}

/// [`fit_e_alpha`] on the per-angle means of `samples`, plus a bootstrap as in [`bootstrap_mu`].
pub fn bootstrap_e_alpha(
    samples: &[DiskSample],
    nu: f64,
    sign: TanAlphaSign,
    fit_xc: bool,
    n_boot: usize,
    seed: u64,
) -> Result<EFit, FitError> {
    let groups = group_samples(samples)?;
    let points = points_from_groups(&groups, None);
    let mut fit = fit_e_alpha(&points, nu, sign, fit_xc)?;
    let (runs, n_failed) = bootstrap_runs(&groups, &points, n_boot, seed, |pts| {
        fit_e_alpha(pts, nu, sign, fit_xc).map(|f| {
            let mut v = vec![f.e_alpha.value];
            v.extend(f.xc_xa.map(|x| x.value));
            v
        })
    })?;
    fit.bootstrap = Some(EBootstrap {
        n_boot,
        seed,
        n_failed,
        e_alpha: summarize(runs.iter().map(|r| r[0]).collect()),
        xc_xa: fit_xc.then(|| summarize(runs.iter().map(|r| r[1]).collect())),
    });
    Ok(fit)
}
