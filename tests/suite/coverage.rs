//! The whole-disk bootstrap keeps its promise (`cargo test coverage` runs these): on synthetic
//! paired ensembles with a known peak, strong per-disk offsets and noise correlated across
//! neighbouring angles, the 95% interval of the peak's position covers the true peak in at
//! least 90% of 200 replications, for both estimators; the retired independence rule is shown
//! beside it on the same ensembles; the intervals do not depend on the order in which the
//! impacts or seeds come, and the same plan gives the same bits.

use crate::synthetic;

use restitution::claims::evidence::{DiskImpact, Observed, Sweep};
use restitution::claims::ledger::{evidence_plan, EvidencePlan};
use restitution::claims::peaks::{independent_tied_set, locate, PeakOf};
use restitution::stats::paired::PeakEstimator;
use synthetic::paired_ensemble;

/// The true peak of the synthetic ensembles.
const TRUE_PEAK: f64 = 6.0;
/// Replications of the coverage study.
const REPLICATIONS: u64 = 200;
/// Fewest covered replications allowed, as a share.
const MIN_COVERAGE: f64 = 0.90;

fn angles() -> Vec<f64> {
    (0..=20).map(|k| 0.5 * k as f64).collect()
}

/// Mean e with a peak of 0.12 at Ψ1 = 6 over a base that rises up to Ψ1 = 3, the shape of the
/// paper's Fig. 2 (the base is flat at the peak, so the peak is exactly at 6).
fn mean_e(psi1: f64) -> f64 {
    0.85 + 0.02 * psi1.min(3.0) + 0.12 * (-(psi1 - TRUE_PEAK).powi(2) / 4.0).exp()
}

/// 50 disks, per-disk offsets of sd 0.2 (larger than the peak), AR(1) noise of sd 0.04 with
/// correlation 0.8 between neighbouring angles.
fn ensemble(seed: u64) -> Sweep {
    paired_ensemble(&angles(), 50, mean_e, 0.2, 0.04, 0.8, seed)
}

fn covers(lo: f64, hi: f64) -> bool {
    lo - 1e-9 <= TRUE_PEAK && TRUE_PEAK <= hi + 1e-9
}

fn plan_with(estimator: PeakEstimator) -> EvidencePlan {
    EvidencePlan {
        peak_estimator: estimator,
        ..evidence_plan()
    }
}

/// Coverage and mean width of `estimator`'s interval over the replications of `make`, against
/// the true peak `truth`.
fn study(estimator: PeakEstimator, truth: f64, make: impl Fn(u64) -> Sweep) -> (f64, f64) {
    let plan = plan_with(estimator);
    let (mut covered, mut width) = (0, 0.0);
    for seed in 0..REPLICATIONS {
        let p = locate(&make(seed).e, &plan, [5.0, 7.0]).expect("21 angles");
        covered += (p.lo - 1e-9 <= truth && truth <= p.hi + 1e-9) as usize;
        width += p.hi - p.lo;
    }
    (
        covered as f64 / REPLICATIONS as f64,
        width / REPLICATIONS as f64,
    )
}

#[test]
fn coverage_of_the_peak_interval_on_paired_ensembles_is_at_least_ninety_percent() {
    for estimator in [PeakEstimator::Argmax, PeakEstimator::Quadratic] {
        let (coverage, width) = study(estimator, TRUE_PEAK, ensemble);
        println!("{estimator:?}, peak on the grid: coverage {coverage:.3}, mean width {width:.2}");
        assert!(
            coverage >= MIN_COVERAGE,
            "{estimator:?} covers the true peak in only {coverage:.3} of the replications"
        );
    }
}

/// A peak between two grid angles (at 6.25): what each estimator does when the true peak is not
/// an angle of the sweep. Printed for the choice of the ruling estimator (MODEL.md §9.1); the
/// argmax can only name a grid angle, so it is judged against the nearest ones.
#[test]
fn coverage_of_a_peak_between_grid_angles_is_measured_for_both_estimators() {
    let between = |seed: u64| {
        let mean = |p: f64| 0.85 + 0.02 * p.min(3.0) + 0.12 * (-(p - 6.25).powi(2) / 4.0).exp();
        paired_ensemble(&angles(), 50, mean, 0.2, 0.04, 0.8, seed)
    };
    let (q, qw) = study(PeakEstimator::Quadratic, 6.25, between);
    let (a, aw) = study(PeakEstimator::Argmax, 6.25, between);
    println!(
        "peak at 6.25: quadratic coverage {q:.3} (width {qw:.2}), argmax {a:.3} (width {aw:.2})"
    );
    assert!(q >= MIN_COVERAGE, "quadratic coverage {q}");
    // The argmax names 6 or 6.5; its interval covers 6.25 whenever it holds both.
    assert!(a >= MIN_COVERAGE, "argmax coverage {a}");
}

/// The independence rule of 0.3.1 (the angles of the running mean not below its maximum by
/// Bonferroni-combined independent standard errors) on the same ensembles: the per-disk offsets
/// inflate every angle's standard error, so it ties most of the range; the paired interval is
/// several times narrower while still covering.
#[test]
fn coverage_of_the_independence_rule_is_shown_beside_it() {
    let plan = evidence_plan();
    let (mut old_covered, mut old_width, mut new_width) = (0, 0.0, 0.0);
    for seed in 0..REPLICATIONS {
        let s = ensemble(seed);
        let tied = independent_tied_set(&s, PeakOf::E).expect("21 angles");
        let (lo, hi) = (tied[0], tied[tied.len() - 1]);
        old_covered += covers(lo, hi) as usize;
        old_width += hi - lo;
        let p = locate(&s.e, &plan, [5.0, 7.0]).expect("21 angles");
        new_width += p.hi - p.lo;
    }
    let n = REPLICATIONS as f64;
    println!(
        "independence rule: coverage {:.3}, mean span {:.2}; paired interval: mean width {:.2}",
        old_covered as f64 / n,
        old_width / n,
        new_width / n
    );
    assert!(
        new_width < 0.5 * old_width,
        "the paired interval ({}) is not narrower than the independence rule's span ({})",
        new_width / n,
        old_width / n
    );
}

/// The impacts of an ensemble in another order, and with the seeds listed backwards.
fn reordered(s: &Sweep) -> Sweep {
    let mut impacts = Vec::new();
    for (a, &psi1) in s.e.angles().iter().enumerate() {
        for d in (0..s.e.seeds().len()).rev() {
            impacts.push(DiskImpact {
                psi1,
                seed: s.e.seeds()[d],
                observed: Some(Observed::e_mu(
                    s.e.value(d, a).unwrap(),
                    s.mu.value(d, a).unwrap(),
                )),
            });
        }
    }
    impacts.reverse();
    Sweep::from_impacts(s.e.angles(), &impacts).unwrap()
}

#[test]
fn coverage_intervals_do_not_depend_on_the_order_of_seeds() {
    let plan = evidence_plan();
    let s = ensemble(7);
    let a = locate(&s.e, &plan, [5.0, 7.0]).unwrap();
    let b = locate(&reordered(&s).e, &plan, [5.0, 7.0]).unwrap();
    assert_eq!(a, b);
}

#[test]
fn coverage_bootstrap_is_deterministic_for_its_seed() {
    let plan = evidence_plan();
    let s = ensemble(11);
    let boot = plan.bootstrap();
    let mean_at_6 = |c: &[restitution::stats::paired::Curve]| c[0].at(6.0);
    let a = boot.replicate_one(&[&s.e], mean_at_6).unwrap();
    let b = boot.replicate_one(&[&s.e], mean_at_6).unwrap();
    assert_eq!(a, b, "same plan, same bits");
    let other = restitution::stats::paired::Bootstrap {
        seed: plan.seed + 1,
        ..boot
    };
    let c = other.replicate_one(&[&s.e], mean_at_6).unwrap();
    assert_eq!(a.estimate, c.estimate);
    assert_ne!(a.values, c.values, "another seed, another resampling");
    // The bootstrap SE of a mean is the plain SE within a few percent (B = 2000).
    let m = s.e.means();
    let plain = m.0.iter().find(|x| x.psi1 == 6.0).unwrap().sem().unwrap();
    let ratio = a.se().unwrap() / plain;
    assert!(
        (0.9..1.1).contains(&ratio),
        "bootstrap SE / plain SE = {ratio}"
    );
}
