//! The rules' error rates, measured (issue 29; `cargo test error_rate` runs them). Every rule that
//! can say "reproduced" is run on many synthetic sweeps, each drawn from its own seed, whose truth
//! is known, and the study counts how often it says "reproduced" when the claim is false and "not
//! reproduced" when it is true.
//!
//! **The worst case is the edge.** A rule decides a claim by where a statistic stands against a
//! region fixed in advance (`src/stats/decide.rs`). Its chance of a wrong verdict is largest when
//! the truth sits exactly on the region's edge: there the claim is false by a hair on one side
//! and true by a hair on the other, so both errors are measured there, and each must stay at or
//! below 5%. Shapes that are false by a wide margin (a plateau, a monotone rise for a peak; a
//! flat curve above 1 for a rise) are added where a rule could be fooled by them.
//!
//! **The ensembles are hard on purpose**: per-disk offsets carrying 70% of the variance (a stiff
//! disk is stiff at every angle), the rest AR(1) noise with correlation 0.8 from one angle to the
//! next, a spread that grows fivefold from Ψ1 = 0 to 10 (the real sd of e grows from 0.016 to
//! 0.24), and failed impacts at a rate that grows to 20% at Ψ1 = 10. Each design is run at
//! n = 20, 50 and 100 disks. At 20 disks no impact fails: a failure there leaves an angle with
//! fewer than the ledger's `min_disks` = 20 disks, where every rule rightly abstains, and the
//! rows would measure the gate, not the rule (the committed 20-disk scan cells have no failures
//! but in the gradient cells). The `decided` column is the share of replications with a verdict
//! either way: beside a wrong rate near 0 it says whether the rule has the power to decide at
//! all.
//!
//! **The bound.** With N replications the observed rate of a rule whose true rate is 5% lies within
//! 5% + 3·√(0.05·0.95/N) but for a chance of 0.13% per row, so that is the largest rate the test
//! accepts (0.071 at the edges' N = 1000): a true rate of 8% fails it four times in five. The resamples are 500 per interval (the ledger's 2000 move the interval ends by
//! a Monte Carlo error well inside the study's own). The table is MODEL.md §9.1's; with
//! `RESTITUTION_BLESS=1` the test writes it there, otherwise it checks that MODEL.md shows it.

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use restitution::claims::evidence::{ClaimInputs, DiskImpact, Observed, Sweep};
use restitution::claims::judge::rule_for;
use restitution::claims::ledger::{claims, find, Claim, EvidencePlan, Verdict};
use restitution::claims::mechanism::eq5_derived;
use std::fmt::Write as _;

/// Replications of a design at a region's edge, and of one far from it (whose rates are 0 or 1).
const EDGE_REPLICATIONS: u64 = 1000;
const FAR_REPLICATIONS: u64 = 200;
/// Monte Carlo standard errors allowed above 5%: about 40 rows are tested, and 3 SE keeps the
/// chance that one of them fails at a true rate of 5% near Bonferroni's 5%.
const MC_ALLOWANCE: f64 = 3.0;
/// Resamples per interval in the study.
const STUDY_RESAMPLES: usize = 500;
/// The largest error rate the test accepts with `n` replications (module docs).
fn bound(n: u64) -> f64 {
    0.05 + MC_ALLOWANCE * (0.05f64 * 0.95 / n as f64).sqrt()
}

/// The disk counts of the study.
const SIZES: [usize; 3] = [20, 50, 100];

fn angles() -> Vec<f64> {
    (0..=20).map(|k| 0.5 * k as f64).collect()
}

/// The spread of a curve at Ψ1: `sd0` at 0, five times that at 10.
fn spread(sd0: f64, psi1: f64) -> f64 {
    sd0 * (1.0 + 0.4 * psi1)
}

/// One observable of a synthetic ensemble: its mean curve and its spread at Ψ1 = 0.
#[derive(Clone, Copy)]
struct Curve {
    mean: fn(f64) -> f64,
    sd0: f64,
}

/// A synthetic sweep: e and μ by their curves; per-disk offsets (70% of the variance) and AR(1)
/// noise (correlation 0.8); impacts failing at a rate `fail · Ψ1/10`; |ω|, τc, x_c − x_a and the
/// tilt from their own curves, each paired to the disk as e is.
#[derive(Clone, Copy)]
struct Design {
    e: Curve,
    mu: Curve,
    omega: Curve,
    tilt: Curve,
    fail: f64,
}

const OFFSET_SHARE: f64 = 0.7;
const RHO: f64 = 0.8;

fn mu_level(_: f64) -> f64 {
    0.3
}
fn spin_rough(_: f64) -> f64 {
    0.02
}
fn spin_tenth(_: f64) -> f64 {
    0.002
}
fn zero(_: f64) -> f64 {
    0.0
}
fn half_eq5(_: f64) -> f64 {
    0.5 * eq5_derived(0.3, 0.3, 0.287)
}

impl Design {
    fn base(e: fn(f64) -> f64) -> Design {
        Design {
            e: Curve { mean: e, sd0: 0.03 },
            mu: Curve {
                mean: mu_level,
                sd0: 0.01,
            },
            omega: Curve {
                mean: spin_rough,
                sd0: 0.002,
            },
            tilt: Curve {
                mean: zero,
                sd0: 0.01,
            },
            fail: 0.2,
        }
    }

    /// `disks` disks with seeds `first..`, drawn from `seed`.
    fn draw(&self, disks: usize, first: u64, seed: u64) -> Sweep {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut z = || -> f64 { StandardNormal.sample(&mut rng) };
        let angles = angles();
        let mut impacts = Vec::new();
        let curves = [self.e, self.mu, self.omega, self.tilt];
        for k in 0..disks {
            let offsets: Vec<f64> = curves.iter().map(|_| z()).collect();
            let mut noise: Vec<f64> = curves.iter().map(|_| z()).collect();
            for (a, &q) in angles.iter().enumerate() {
                if a > 0 {
                    for n in noise.iter_mut() {
                        *n = RHO * *n + (1.0 - RHO * RHO).sqrt() * z();
                    }
                }
                let v = |i: usize| {
                    let c = curves[i];
                    (c.mean)(q)
                        + spread(c.sd0, q)
                            * (OFFSET_SHARE.sqrt() * offsets[i]
                                + (1.0 - OFFSET_SHARE).sqrt() * noise[i])
                };
                let u: f64 = z();
                let fail = if disks < 50 { 0.0 } else { self.fail };
                let failed = statrs_cdf(u) < fail * q / 10.0;
                let mu = v(1);
                impacts.push(DiskImpact {
                    psi1: q,
                    seed: first + k as u64,
                    observed: (!failed).then(|| Observed {
                        e: v(0),
                        mu,
                        omega: v(2),
                        tau_c: 6.0 + 0.1 * v(0),
                        xc_xa: 0.3,
                        tilt: v(3),
                        energy_error: 1e-6,
                    }),
                });
            }
        }
        Sweep::from_impacts(&angles, &impacts).expect("a well-formed synthetic sweep")
    }
}

fn statrs_cdf(u: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    Normal::standard().cdf(u)
}

/// The ledger's claim `id` with the study's resamples.
fn claim(id: &str) -> Claim {
    let mut c = find(&claims(), id).unwrap().clone();
    let plan = c.evidence.unwrap();
    c.evidence = Some(EvidencePlan {
        resamples: STUDY_RESAMPLES,
        ..plan
    });
    c
}

/// How often the rule of `id` says reproduced and not reproduced on the inputs `make(n, seed)`.
fn rates(
    id: &str,
    n: usize,
    replications: u64,
    make: &(dyn Fn(usize, u64) -> ClaimInputs + Sync),
) -> (f64, f64) {
    let c = claim(id);
    let rule = rule_for(id).unwrap();
    let verdicts: Vec<Verdict> = (0..replications)
        .into_par_iter()
        .map(|r| rule(&c, &make(n, 1_000 * n as u64 + r)).unwrap().verdict)
        .collect();
    let share =
        |v: Verdict| verdicts.iter().filter(|x| **x == v).count() as f64 / verdicts.len() as f64;
    (share(Verdict::Reproduced), share(Verdict::NotReproduced))
}

/// One row of the study: a rule on a design whose truth makes `wrong` the wrong verdicts.
struct Case {
    rule: &'static str,
    design: &'static str,
    /// Which verdicts are wrong here: (reproduced is wrong, not reproduced is wrong).
    wrong: (bool, bool),
    /// The truth sits on the edge of a region the rule tests (the worst case).
    edge: bool,
    make: Box<dyn Fn(usize, u64) -> ClaimInputs + Sync>,
}

fn main_only(d: Design) -> Box<dyn Fn(usize, u64) -> ClaimInputs + Sync> {
    Box::new(move |n, seed| ClaimInputs {
        main: Some(d.draw(n, 1, seed)),
        speed: 0.1,
        ..ClaimInputs::default()
    })
}

fn cases() -> Vec<Case> {
    let mut v = Vec::new();
    let mut add = |rule, design: &'static str, wrong, make| {
        v.push(Case {
            rule,
            design,
            wrong,
            edge: design.contains("(edge)"),
            make,
        })
    };
    // C3: e rises past 1.
    add(
        "C3",
        "rises to exactly 1 at Ψ1 = 10 (edge)",
        (true, true),
        main_only(Design::base(|q| 0.85 + 0.015 * q)),
    );
    add(
        "C3",
        "flat at 1.05: above 1, slope 0 (edge)",
        (true, false),
        main_only(Design::base(|_| 1.05)),
    );
    // C4: e peaks in [5, 7] (a fall beyond it of at least a tenth of the rise into it).
    add(
        "C4",
        "interior peak, fall = 0.1 × rise (edge)",
        (true, true),
        main_only(Design::base(|q| {
            if q < 5.0 {
                0.9
            } else if q <= 7.0 {
                1.0
            } else {
                0.99
            }
        })),
    );
    add(
        "C4",
        "plateau from Ψ1 = 5",
        (true, false),
        main_only(Design::base(|q| if q < 5.0 { 0.9 } else { 1.0 })),
    );
    add(
        "C4",
        "monotone rise",
        (true, false),
        main_only(Design::base(|q| 0.85 + 0.02 * q)),
    );
    add(
        "C4",
        "interior peak, fall = 0.7 × rise",
        (false, true),
        main_only(Design::base(|q| {
            if q < 5.0 {
                0.9
            } else if q <= 7.0 {
                1.0
            } else {
                0.93
            }
        })),
    );
    add(
        "C4",
        "flat at 1.0",
        (true, false),
        main_only(Design::base(|_| 1.0)),
    );
    // C5: μ peaks in [2, 4], as C4.
    let mu_shaped = |mu: fn(f64) -> f64| {
        let mut d = Design::base(|q| 0.85 + 0.02 * q);
        d.mu.mean = mu;
        main_only(d)
    };
    add("C5", "flat μ", (true, false), mu_shaped(mu_level));
    add(
        "C5",
        "interior peak, fall = 0.7 × rise",
        (false, true),
        mu_shaped(|q| {
            if q < 2.0 {
                0.25
            } else if q <= 4.0 {
                0.30
            } else {
                0.265
            }
        }),
    );
    // C10: the peak of e moves by at least one grid step from main to slow (paired disks).
    let pair = |m: Design, s: Design| -> Box<dyn Fn(usize, u64) -> ClaimInputs + Sync> {
        Box::new(move |n, seed| ClaimInputs {
            main: Some(m.draw(n, 1, seed)),
            slow: Some(s.draw(n, 1, seed)),
            speed: 0.1,
            ..ClaimInputs::default()
        })
    };
    add(
        "C10",
        "no shift (peaks at 5 and 5)",
        (true, false),
        pair(
            Design::base(|q| 0.9 + 0.15 * (-(q - 5.0).powi(2) / 2.0).exp()),
            Design::base(|q| 0.9 + 0.15 * (-(q - 5.0).powi(2) / 2.0).exp()),
        ),
    );
    add(
        "C10",
        "a shift of 3 (peaks at 4 and 7)",
        (false, true),
        pair(
            Design::base(|q| 0.9 + 0.15 * (-(q - 4.0).powi(2) / 2.0).exp()),
            Design::base(|q| 0.9 + 0.15 * (-(q - 7.0).powi(2) / 2.0).exp()),
        ),
    );
    // C11: the small system's e within ±0.05 of the main's at every angle (two lattices: drawn
    // apart); identical fits that follow μ.
    let small = |shift: fn(f64) -> f64| -> Box<dyn Fn(usize, u64) -> ClaimInputs + Sync> {
        Box::new(move |n, seed| {
            let mut d = Design::base(|q| 0.85 + 0.02 * q);
            d.mu.mean =
                |q| restitution::theory::asperity_friction(q, 0.85 + 0.02 * q, 0.78, 0.12, 0.1);
            let mut s = d;
            s.e.mean = shift;
            s.mu.mean = d.mu.mean;
            let fit = Some([(0.78, 0.05), (0.12, 0.01)]);
            ClaimInputs {
                main: Some(d.draw(n, 1, seed)),
                small: Some(s.draw(n, 1, seed + 7_777_777)),
                mu_fit_main: fit,
                mu_fit_small: fit,
                speed: 0.1,
                ..ClaimInputs::default()
            }
        })
    };
    add(
        "C11",
        "small = main + 0.05 at every angle (edge)",
        (true, true),
        small(|q| 0.9 + 0.02 * q),
    );
    // C12: the smooth/rough spin ratio below 0.1 at every angle.
    let spin = Box::new(move |n: usize, seed: u64| {
        let rough = Design::base(|q| 0.85 + 0.02 * q);
        let mut smooth = rough;
        smooth.omega = Curve {
            mean: spin_tenth,
            sd0: 0.0002,
        };
        ClaimInputs {
            main: Some(rough.draw(n, 1, seed)),
            smooth: Some(smooth.draw(n, 1, seed + 3_333_333)),
            speed: 0.1,
            ..ClaimInputs::default()
        }
    });
    add("C12", "ratio 0.1 at every angle (edge)", (true, true), spin);
    // C16: e(0) within 0.95 ± 0.05.
    add(
        "C16",
        "e(0) = 0.90 (edge)",
        (true, true),
        main_only(Design::base(|q| 0.90 + 0.02 * q)),
    );
    // C17: the pooled tilt within 1 ± 0.5 of eq. (5).
    let tilted = |mean: fn(f64) -> f64| -> Box<dyn Fn(usize, u64) -> ClaimInputs + Sync> {
        Box::new(move |n, seed| {
            let mut d = Design::base(|q| 0.85 + 0.02 * q);
            d.tilt.mean = mean;
            let main = d.draw(n, 1, seed);
            let alpha = Some(alpha_rows_of(&main));
            ClaimInputs {
                main: Some(main),
                alpha,
                speed: 0.1,
                ..ClaimInputs::default()
            }
        })
    };
    add(
        "C17",
        "tilt = half of eq. (5) (edge)",
        (true, true),
        tilted(half_eq5),
    );
    add("C17", "no tilt", (true, false), tilted(zero));
    v
}

/// C17's per-angle rows of a synthetic sweep: only the count of measured tilts matters to the
/// rule (the pooled ratio is computed from the per-disk tables).
fn alpha_rows_of(s: &Sweep) -> Vec<restitution::claims::evidence::AlphaRow> {
    use restitution::stats::Stat;
    s.rows
        .iter()
        .map(|r| {
            let n = Stat {
                mean: 0.0,
                sd: 0.01,
                n: r.n,
            };
            restitution::claims::evidence::AlphaRow {
                psi1: r.psi1,
                e: n,
                mu: n,
                tan_alpha_chord: n,
                tan_alpha_fit: n,
                xc_minus_xa: n,
                tan_alpha_deform_chord: n,
                tan_alpha_deform_fit: n,
                eq5_lattice: None,
                eq5_paper: None,
                e_theory_fit: None,
                e_theory_chord: None,
                explained: None,
            }
        })
        .collect()
}

/// The study's table, one line per case and size, and the worst rate of each kind.
fn study() -> (String, Vec<String>) {
    let mut table = String::from(
        "| rule | truth | disks | replications | reproduced | not reproduced | decided | wrong |\n|---|---|---|---|---|---|---|---|\n",
    );
    let mut failures = Vec::new();
    for c in cases() {
        for n in SIZES {
            let reps = if c.edge {
                EDGE_REPLICATIONS
            } else {
                FAR_REPLICATIONS
            };
            let (r, nr) = rates(c.rule, n, reps, &*c.make);
            let wrong = match c.wrong {
                (true, true) => r.max(nr),
                (true, false) => r,
                (false, true) => nr,
                (false, false) => 0.0,
            };
            let which = match c.wrong {
                (true, true) => "either",
                (true, false) => "reproduced",
                (false, true) => "not reproduced",
                (false, false) => "none",
            };
            let _ = writeln!(
                table,
                "| {} | {} | {n} | {reps} | {r:.3} | {nr:.3} | {:.3} | {wrong:.3} ({which}) |",
                c.rule,
                c.design,
                r + nr
            );
            if wrong > bound(reps) {
                failures.push(format!(
                    "{} on '{}' at {n} disks: wrong verdicts {wrong:.3} > {:.3}",
                    c.rule,
                    c.design,
                    bound(reps)
                ));
            }
        }
    }
    (table, failures)
}

const BEGIN: &str = "<!-- BEGIN ERROR RATES (tests/suite/error_rate.rs) -->";
const END: &str = "<!-- END ERROR RATES -->";

#[test]
fn error_rate_of_every_rule_is_at_most_five_percent_either_way() {
    let (table, failures) = study();
    println!("{table}");
    let block = format!(
        "{BEGIN}\nWritten by `RESTITUTION_BLESS=1 cargo test --test suite error_rate::` \
         ({STUDY_RESAMPLES} resamples per interval, min_disks = {}; the largest accepted rate is \
         {:.3} at {EDGE_REPLICATIONS} replications, {:.3} at {FAR_REPLICATIONS}):\n\n{table}{END}",
        restitution::claims::ledger::evidence_plan().min_disks,
        bound(EDGE_REPLICATIONS),
        bound(FAR_REPLICATIONS)
    );
    let model = std::fs::read_to_string("paper/MODEL.md").unwrap();
    let (Some(a), Some(b)) = (model.find(BEGIN), model.find(END)) else {
        panic!("paper/MODEL.md has no error-rate block ({BEGIN} … {END})");
    };
    let shown = &model[a..b + END.len()];
    if std::env::var("RESTITUTION_BLESS").is_ok() {
        std::fs::write("paper/MODEL.md", model.replacen(shown, &block, 1)).unwrap();
    } else {
        assert_eq!(
            shown, block,
            "paper/MODEL.md's error-rate table is not the study's: rerun with RESTITUTION_BLESS=1"
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
