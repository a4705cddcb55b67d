//! The claims report judges by the ledger's rules: every claim C1–C17 has an entry and a rule,
//! missing evidence is inconclusive, and synthetic sweeps get the verdicts the rules imply.

use restitution::claims::judge::judge;
use restitution::claims::ledger::{claims, AngleStats, ClaimInputs, Measured, Verdict};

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
fn the_ledger_lists_c1_to_c17_each_with_a_rule() {
    let c = claims();
    let ids: Vec<String> = c.iter().map(|c| c.id.clone()).collect();
    let expected: Vec<String> = (1..=17).map(|k| format!("C{k}")).collect();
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

/// e(Ψ1) with a Gaussian peak of height 0.4 at `at` over a base of 0.9.
fn peaked_at(at: f64) -> Vec<AngleStats> {
    (0..=20)
        .map(|k| {
            let p = 0.5 * k as f64;
            row(p, 0.9 + 0.4 * (-(p - at).powi(2) / 8.0).exp(), 0.05)
        })
        .collect()
}

/// e(Ψ1) rising linearly: `e0` at Ψ1 = 0, `per_step` more at each step of 0.5.
fn rising_line(e0: f64, per_step: f64) -> Vec<AngleStats> {
    (0..=20)
        .map(|k| row(0.5 * k as f64, e0 + per_step * k as f64, 0.05))
        .collect()
}

#[test]
fn the_variant_claims_follow_their_rules() {
    // C8: flat at 0.9 up to Ψ1 = 4, then above 1 from 4.5 on.
    let hard: Vec<AngleStats> = (0..=20)
        .map(|k| {
            let p = 0.5 * k as f64;
            row(p, if p < 4.5 { 0.9 } else { 1.3 }, 0.05)
        })
        .collect();
    // C8 fails when e climbs from the start.
    let climbing = rising_line(0.8, 0.1);
    // C12: a tenth of the rough run's spin fails, a twentieth passes.
    let spin = |s: f64| -> Vec<AngleStats> {
        paper_like()
            .into_iter()
            .map(|mut r| {
                r.omega_abs_mean *= s;
                r
            })
            .collect()
    };
    let judged =
        |inputs: ClaimInputs, id: &str| judge(&inputs).into_iter().find(|r| r.id == id).unwrap();
    let with = |f: fn(&mut ClaimInputs, Vec<AngleStats>), v: Vec<AngleStats>| {
        let mut x = ClaimInputs {
            main: Some(peaked_at(6.0)),
            speed: 0.1,
            ..ClaimInputs::default()
        };
        f(&mut x, v);
        x
    };
    let hard_wall = |x: &mut ClaimInputs, v| x.hard_wall = Some(v);
    let fixed_vn = |x: &mut ClaimInputs, v| x.fixed_vn = Some(v);
    let slow = |x: &mut ClaimInputs, v| x.slow = Some(v);
    let smooth = |x: &mut ClaimInputs, v| x.smooth = Some(v);

    assert_eq!(
        judged(with(hard_wall, hard), "C8").verdict,
        Verdict::Reproduced
    );
    assert_eq!(
        judged(with(hard_wall, climbing.clone()), "C8").verdict,
        Verdict::NotReproduced
    );
    assert_eq!(
        judged(
            with(
                fixed_vn,
                peaked_at(6.0)
                    .iter()
                    .map(|r| row(r.psi1, 0.9, 0.1))
                    .collect()
            ),
            "C9"
        )
        .verdict,
        Verdict::Reproduced
    );
    assert_eq!(
        judged(with(fixed_vn, climbing), "C9").verdict,
        Verdict::NotReproduced
    );
    // C10: a peak at 8 at 0.01c against one at 6 moved; one at 6 did not.
    assert_eq!(
        judged(with(slow, peaked_at(8.0)), "C10").verdict,
        Verdict::Reproduced
    );
    assert_eq!(
        judged(with(slow, peaked_at(6.0)), "C10").verdict,
        Verdict::NotReproduced
    );
    // A main run that only rises has no peak to move: undecidable, and the report says why.
    let mut x = with(slow, peaked_at(8.0));
    x.main = Some(rising_line(0.8, 0.02));
    let c10 = judged(x, "C10");
    assert_eq!(c10.verdict, Verdict::Inconclusive);
    assert!(
        c10.ours.contains("0.1c: no significant peak"),
        "{}",
        c10.ours
    );
    assert_eq!(
        judged(with(smooth, spin(0.05)), "C12").verdict,
        Verdict::Reproduced
    );
    assert_eq!(
        judged(with(smooth, spin(0.15)), "C12").verdict,
        Verdict::NotReproduced
    );
}
