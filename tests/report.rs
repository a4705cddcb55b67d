//! The claims report judges by the ledger's rules: every claim C1–C16 has an entry and a rule,
//! missing evidence is inconclusive, and synthetic sweeps get the verdicts the rules imply.

use restitution::report::{claims, judge, AngleStats, ClaimInputs, Measured, Verdict};

fn row(psi1: f64, e: f64, mu: f64) -> AngleStats {
    AngleStats {
        psi1,
        n: 100,
        e_mean: e,
        e_sd: 0.1,
        mu_mean: mu,
        mu_sd: 0.02,
        omega_abs_mean: 0.02,
        tau_c_mean: 6.5,
        xc_xa_mean: Some(0.5),
        energy_error_max: 1e-6,
    }
}

/// A sweep shaped like the paper's Fig. 2 and Fig. 4: e rising to a peak at 6, μ peaking at 3.
fn paper_like() -> Vec<AngleStats> {
    (0..=20)
        .map(|k| {
            let p = 0.5 * k as f64;
            let e = 0.9 + 0.4 * (-(p - 6.0).powi(2) / 8.0).exp();
            let mu = 0.1 * (-(p - 3.0).powi(2) / 4.0).exp();
            row(p, e, mu)
        })
        .collect()
}

#[test]
fn the_ledger_lists_c1_to_c16_each_with_a_rule() {
    let c = claims();
    let ids: Vec<String> = c.iter().map(|c| c.id.clone()).collect();
    let expected: Vec<String> = (1..=16).map(|k| format!("C{k}")).collect();
    assert_eq!(ids, expected);
    for r in judge(&ClaimInputs::default()) {
        assert_eq!(
            r.verdict,
            Verdict::Inconclusive,
            "{} without evidence",
            r.id
        );
        assert!(!r.reason.contains("has no rule"), "{}", r.id);
    }
}

#[test]
fn a_paper_like_sweep_reproduces_the_shape_claims() {
    let inputs = ClaimInputs {
        main: Some(paper_like()),
        speed: 0.1,
        ..ClaimInputs::default()
    };
    let v = judge(&inputs);
    let verdict = |id: &str| v.iter().find(|r| r.id == id).unwrap().verdict;
    assert_eq!(verdict("C3"), Verdict::Reproduced);
    assert_eq!(verdict("C4"), Verdict::Reproduced);
    assert_eq!(verdict("C5"), Verdict::Reproduced);
    assert_eq!(verdict("C13"), Verdict::Reproduced);
    assert_eq!(verdict("C15"), Verdict::Reproduced);
    assert_eq!(verdict("C16"), Verdict::Reproduced);
}

#[test]
fn a_flat_sweep_does_not_reproduce_them() {
    let flat: Vec<AngleStats> = (0..=20).map(|k| row(0.5 * k as f64, 0.8, 0.05)).collect();
    let inputs = ClaimInputs {
        main: Some(flat),
        speed: 0.1,
        ..ClaimInputs::default()
    };
    let v = judge(&inputs);
    let verdict = |id: &str| v.iter().find(|r| r.id == id).unwrap().verdict;
    assert_eq!(verdict("C3"), Verdict::NotReproduced);
    assert_eq!(verdict("C4"), Verdict::Inconclusive);
    assert_eq!(verdict("C16"), Verdict::NotReproduced);
}

#[test]
fn constants_are_judged_against_the_papers_uncertainty() {
    let near = ClaimInputs {
        poisson_ratio: Some(Measured {
            mean: 0.0752,
            sd: 0.002,
            n: 20,
        }),
        youngs_modulus_default_reading: Some(Measured {
            mean: 25_000.0,
            sd: 500.0,
            n: 20,
        }),
        ..ClaimInputs::default()
    };
    let v = judge(&near);
    assert_eq!(v[0].verdict, Verdict::Reproduced);
    assert_eq!(v[1].verdict, Verdict::NotReproduced);
}
