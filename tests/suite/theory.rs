//! Identities of the phenomenological theory, eqs. (3)–(11) of Kuninaka & Hayakawa (2004),
//! checked against plain vector projections, limits and the parabola geometry of Fig. 3.

use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use restitution::theory::curves::*;
use restitution::theory::*;

/// Closed forms vs projections: a few dozen roundings of O(1) terms whose denominators are kept
/// ≥ 0.05, so relative agreement to 1e-10 leaves a margin of ~1e4 over f64 round-off.
const CLOSED_FORM_TOL: f64 = 1e-10;
/// Pure algebraic rearrangements (no cancellation): agreement to a few ulps.
const ALGEBRA_TOL: f64 = 1e-12;
/// Eq. (11) at Ψ1 = 1e-4: the relative correction to μ ≈ CΨ1² is O(Ψ1²) = 1e-8.
const SMALL_PSI_TOL: f64 = 1e-6;
/// Spline error ratio when h halves: O(h⁴) gives 16; 12 allows pre-asymptotic slack.
const H4_RATIO_MIN: f64 = 12.0;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/theory.txt",
        ))),
        ..ProptestConfig::default()
    })]

    /// Eq. (7) is tan(γ − α) and equals the projection of v(0) on the rotated frame of eq. (6).
    #[test]
    fn eq7_is_tangent_subtraction_and_matches_vectors(
        gamma in 0.0f64..1.4, alpha in -0.3f64..0.3, speed in 0.01f64..1.0
    ) {
        let (psi1, ta) = (gamma.tan(), alpha.tan());
        let closed = psi1_alpha(psi1, ta);
        prop_assert!(close(closed, (gamma - alpha).tan(), CLOSED_FORM_TOL));
        let v0 = [speed * gamma.sin(), -speed * gamma.cos()];
        let lab = observables_in_frame(&Frame::wall(), v0, [0.0, 0.0]);
        prop_assert!(close(lab.psi1, psi1, CLOSED_FORM_TOL));
        let rot = observables_in_frame(&Frame::wall().rotated(alpha), v0, [0.0, 0.0]);
        prop_assert!(close(rot.psi1, closed, CLOSED_FORM_TOL));
    }

    /// For arbitrary v(0), v(τc) and α: eq. (6) rebuilds e from the rotated-frame e_α, Ψ1^α,
    /// Ψ2^α; the rotated friction ratio is (μ − tan α)/(1 + μ tan α), i.e. the printed eq. (9)
    /// with tan α → −tan α; and for centre-of-mass velocities Ψ2^α = Ψ1^α − (1 + e_α) μ_α.
    #[test]
    fn vector_observables_agree_with_closed_forms(
        v0t in 0.0f64..1.0, v0n in -1.0f64..-0.1,
        v1t in -1.0f64..1.0, v1n in 0.05f64..1.0,
        alpha in -0.3f64..0.3
    ) {
        let (v0, v1) = ([v0t, v0n], [v1t, v1n]);
        let frame = Frame::wall();
        let rotated = frame.rotated(alpha);
        let j = [v1[0] - v0[0], v1[1] - v0[1]];
        prop_assume!(dot(v0, rotated.n).abs() > 0.05 && dot(j, rotated.n).abs() > 0.05);
        let ta = alpha.tan();
        let lab = observables_in_frame(&frame, v0, v1);
        let rot = observables_in_frame(&rotated, v0, v1);

        // eq. (6) rotation: components of n_α, t_α on (n, t)
        prop_assert!(close(dot(rotated.n, frame.n), alpha.cos(), ALGEBRA_TOL));
        prop_assert!(close(dot(rotated.n, frame.t), -alpha.sin(), ALGEBRA_TOL));
        prop_assert!(close(dot(rotated.t, frame.n), alpha.sin(), ALGEBRA_TOL));
        prop_assert!(close(dot(rotated.n, rotated.t), 0.0, ALGEBRA_TOL));

        prop_assert!(close(rot.psi1, psi1_alpha(lab.psi1, ta), CLOSED_FORM_TOL));
        prop_assert!(close(lab.e, restitution_from_alpha(rot.e, rot.psi1, rot.psi2, ta), CLOSED_FORM_TOL));
        prop_assert!(close(rot.mu_signed, mu_alpha_from_vectors(lab.mu_signed, ta), CLOSED_FORM_TOL));
        prop_assert!(close(rot.mu_signed, mu_alpha(lab.mu_signed, -ta), CLOSED_FORM_TOL));
        prop_assert!(close(rot.psi2, rot.psi1 - (1.0 + rot.e) * rot.mu_signed, CLOSED_FORM_TOL));
    }

    /// Eq. (8)'s factor 3: a rigid uniform disk (I = MR²/2) without initial spin, hit at its
    /// contact point by a sliding-friction impulse, has the contact-point Ψ2^α of eq. (8).
    #[test]
    fn eq8_holds_for_the_contact_point_of_a_rigid_disk(
        v0t in 0.0f64..1.0, v0n in -1.0f64..-0.2, alpha in -0.2f64..0.2,
        e_a in 0.3f64..1.2, mu_a in 0.0f64..0.5
    ) {
        let (mass, radius) = (1.0, 1.0);
        let inertia = 0.5 * mass * radius * radius;
        let f = Frame::wall().rotated(alpha);
        let v0 = [v0t, v0n];
        let vn = dot(v0, f.n);
        prop_assume!(vn < -0.05);
        // J·n_α from e_α, J·t_α opposing the sliding (friction −μ_α J_n)
        let jn = -mass * (1.0 + e_a) * vn;
        let jt = -mu_a * jn;
        let j = [jn * f.n[0] + jt * f.t[0], jn * f.n[1] + jt * f.t[1]];
        let r = [-radius * f.n[0], -radius * f.n[1]];
        let v1 = [v0[0] + j[0] / mass, v0[1] + j[1] / mass];
        let omega1 = (r[0] * j[1] - r[1] * j[0]) / inertia;
        let u1 = contact_point_velocity(v1, omega1, r);
        let rot = observables_in_frame(&f, v0, v1);
        prop_assert!(close(rot.e, e_a, CLOSED_FORM_TOL));
        let psi2_contact = -dot(u1, f.t) / vn;
        prop_assert!(close(psi2_contact, psi2_alpha(rot.psi1, e_a, mu_a), CLOSED_FORM_TOL));
    }

    /// α = 0 leaves everything unrotated: e = e_α, μ_α = μ, Ψ1^α = Ψ1; μ = 0 gives θ = 1/2,
    /// α = 0, hence e = e_α at every Ψ1 for both signs.
    #[test]
    fn alpha_zero_gives_e_alpha(
        psi1 in 0.0f64..10.0, mu in 0.0f64..1.0, e_a in 0.5f64..1.0, psi2 in -5.0f64..5.0,
        nu in 0.0f64..0.45, xc in 0.1f64..1.0
    ) {
        prop_assert!(close(restitution_from_alpha(e_a, psi1, psi2, 0.0), e_a, ALGEBRA_TOL));
        prop_assert!(close(mu_alpha(mu, 0.0), mu, ALGEBRA_TOL));
        prop_assert!(close(psi1_alpha(psi1, 0.0), psi1, ALGEBRA_TOL));
        for sign in TanAlphaSign::ALL {
            prop_assert!(close(theory_restitution(psi1, 0.0, nu, e_a, xc, sign), e_a, ALGEBRA_TOL));
        }
    }

    /// Eq. (4) gives θ ∈ (0, 1/2]; eq. (5) as printed gives tan α ≤ 0; Derived is its negative.
    #[test]
    fn theta_range_and_printed_sign(nu in 0.0f64..0.49, mu in 0.0f64..10.0, xc in 0.0f64..1.0) {
        let th = theta(nu, mu);
        prop_assert!(th > 0.0 && th <= 0.5);
        let printed = tan_alpha(th, xc, TanAlphaSign::AsPrinted);
        prop_assert!(printed <= 0.0);
        prop_assert_eq!(tan_alpha(th, xc, TanAlphaSign::Derived), -printed);
    }

    /// Eq. (5) is the chord slope of the parabola (3) over AB with (x_c − x_a)/l = 1 − θ:
    /// read left to right with A trailing it is the printed form; with A leading (the contact
    /// reaching ahead of the lowest point) the slope along the motion is the Derived form, and
    /// the n_α of eq. (6) is the chord's outward normal.
    #[test]
    fn eq5_is_the_chord_slope_of_eq3(
        th in 0.01f64..0.5, xc_len in 0.05f64..1.0, x_c in -2.0f64..2.0, y_c in -0.1f64..0.1
    ) {
        let radius = 1.0;
        let f = |x: f64| (x - x_c).powi(2) / (2.0 * radius) - y_c;
        let l = xc_len / (1.0 - th);
        // A trailing (left), B leading (right), disk moving to +x
        let (xa, xb) = (x_c - (1.0 - th) * l, x_c - (1.0 - th) * l + l);
        let slope = (f(xb) - f(xa)) / l;
        prop_assert!(close(slope, tan_alpha(th, xc_len, TanAlphaSign::AsPrinted), CLOSED_FORM_TOL));
        // A leading (right), B trailing (left): slope along the motion, from B to A
        let (xa, xb) = (x_c + (1.0 - th) * l, x_c + (1.0 - th) * l - l);
        let slope = (f(xa) - f(xb)) / l;
        let ta = tan_alpha(th, xc_len, TanAlphaSign::Derived);
        prop_assert!(close(slope, ta, CLOSED_FORM_TOL));
        let fr = Frame::wall().rotated(ta.atan());
        let chord = [xa - xb, f(xa) - f(xb)];
        prop_assert!(close(dot(fr.n, chord), 0.0, CLOSED_FORM_TOL));
        prop_assert!(fr.n[1] > 0.0);
        prop_assert!(ta >= 0.0 && fr.n[0] <= 0.0, "leading edge raised: n_α tilts against +x");
    }

    /// Linear data are reproduced exactly (the natural spline of a line is the line).
    #[test]
    fn spline_reproduces_linear_data(
        steps in prop::collection::vec(0.05f64..2.0, 1..12), a in -5.0f64..5.0, b in -5.0f64..5.0,
        probe in 0.0f64..1.0
    ) {
        let mut xs = vec![0.0];
        for h in &steps { xs.push(xs.last().unwrap() + h); }
        let ys: Vec<f64> = xs.iter().map(|x| a + b * x).collect();
        let s = CubicSpline::natural(&xs, &ys).unwrap();
        let x = probe * xs.last().unwrap();
        prop_assert!(close(s.eval(x), a + b * x, ALGEBRA_TOL * 10.0));
        prop_assert!(close(s.derivative(x), b, ALGEBRA_TOL * 100.0));
    }

    /// The spline passes through its knots, is C² at interior knots, and s'' → 0 at both ends.
    #[test]
    fn spline_interpolates_and_is_natural(
        steps in prop::collection::vec(0.1f64..1.0, 2..10),
        ys in prop::collection::vec(-1.0f64..1.0, 11)
    ) {
        let mut xs = vec![0.0];
        for h in &steps { xs.push(xs.last().unwrap() + h); }
        let ys = &ys[..xs.len()];
        let s = CubicSpline::natural(&xs, ys).unwrap();
        let n = xs.len();
        for i in 0..n {
            prop_assert!(close(s.eval(xs[i]), ys[i], CLOSED_FORM_TOL));
        }
        let eps = 1e-9;
        // C² tolerance: one-sided evaluations 1e-9 apart differ by O(1e-9 · |s'''|).
        let c2_tol = 1e-6;
        for &x in &xs[1..n - 1] {
            prop_assert!(close(s.eval(x - eps), s.eval(x + eps), c2_tol));
            prop_assert!(close(s.derivative(x - eps), s.derivative(x + eps), c2_tol));
            prop_assert!(close(s.second_derivative(x - eps), s.second_derivative(x + eps), c2_tol));
        }
        // s'' is linear on each interval: extrapolate it from the 1/4 and 3/4 points of the end
        // intervals to the end knots, where the natural condition wants zero.
        let scale = 1.0 + (0..n - 1)
            .map(|i| s.second_derivative(0.5 * (xs[i] + xs[i + 1])).abs())
            .fold(0.0, f64::max);
        for (a, b) in [(xs[1], xs[0]), (xs[n - 2], xs[n - 1])] {
            let q1 = s.second_derivative(a + 0.25 * (b - a));
            let q3 = s.second_derivative(a + 0.75 * (b - a));
            let at_end = q3 + 0.5 * (q3 - q1);
            prop_assert!(at_end.abs() <= CLOSED_FORM_TOL * scale, "s''(end) = {at_end}");
        }
    }
}

fn max_spline_error(f: fn(f64) -> f64, lo: f64, hi: f64, n: usize, window: (f64, f64)) -> f64 {
    let xs: Vec<f64> = (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect();
    let ys: Vec<f64> = xs.iter().map(|&x| f(x)).collect();
    let s = CubicSpline::natural(&xs, &ys).unwrap();
    (0..=2000)
        .map(|k| window.0 + (window.1 - window.0) * k as f64 / 2000.0)
        .map(|x| (s.eval(x) - f(x)).abs())
        .fold(0.0, f64::max)
}

/// sin on [0, π] has f'' = 0 at both ends, so the natural spline is O(h⁴) everywhere; exp has
/// f'' ≠ 0 at the ends, so the natural end condition costs O(h²) there but the interior stays
/// O(h⁴) (the boundary error decays by ≈ 2 − √3 per knot).
#[test]
fn spline_converges_as_h4() {
    let pi = std::f64::consts::PI;
    for (f, lo, hi, window) in [
        (f64::sin as fn(f64) -> f64, 0.0, pi, (0.0, pi)),
        (f64::exp as fn(f64) -> f64, 0.0, 1.0, (0.4, 0.6)),
    ] {
        let e1 = max_spline_error(f, lo, hi, 21, window);
        let e2 = max_spline_error(f, lo, hi, 41, window);
        let e3 = max_spline_error(f, lo, hi, 81, window);
        assert!(
            e1 / e2 > H4_RATIO_MIN,
            "ratio {} ({e1:e} -> {e2:e})",
            e1 / e2
        );
        assert!(
            e2 / e3 > H4_RATIO_MIN,
            "ratio {} ({e2:e} -> {e3:e})",
            e2 / e3
        );
    }
}

#[test]
fn spline_rejects_bad_knots() {
    assert_eq!(
        CubicSpline::natural(&[1.0], &[1.0]),
        Err(TheoryError::SplineTooFewPoints { n: 1 })
    );
    assert_eq!(
        CubicSpline::natural(&[0.0, 1.0], &[1.0]),
        Err(TheoryError::SplineLengthMismatch { xs: 2, ys: 1 })
    );
    assert!(matches!(
        CubicSpline::natural(&[0.0, 1.0, 1.0], &[0.0, 1.0, 2.0]),
        Err(TheoryError::SplineNotIncreasing { index: 2, .. })
    ));
    assert!(matches!(
        CubicSpline::natural(&[0.0, 2.0, 1.0], &[0.0, 1.0, 2.0]),
        Err(TheoryError::SplineNotIncreasing { index: 2, .. })
    ));
    assert_eq!(
        CubicSpline::natural(&[0.0, f64::NAN], &[0.0, 1.0]),
        Err(TheoryError::SplineNonFinite { index: 1 })
    );
    // two knots: the straight line, continued linearly outside
    let s = CubicSpline::natural(&[0.0, 2.0], &[1.0, 5.0]).unwrap();
    assert!(close(s.eval(3.0), 7.0, ALGEBRA_TOL));
}

/// Eq. (11) at small Ψ1 is *quadratic*, not linear: the sliding length l_sl = v_t τc brings a
/// second factor of v_t, and √[Ψ1²/(1+Ψ1²) ln(..)] → Ψ1 √ln(4c/|v(0)|). So μ/Ψ1 → 0 and
/// μ/Ψ1² → C = π η0ρR √ln(4c/|v(0)|) (|v(0)|/c)/(1 + e).
#[test]
fn eq11_small_psi1_is_quadratic() {
    let (e, eta, beta, v0) = (0.9, ETA0_RHO_R_PAPER, BETA_PAPER, V0_PAPER);
    let c = std::f64::consts::PI * eta * (4.0 / v0).ln().sqrt() * v0 / (1.0 + e);
    for psi in [1e-4, 1e-5] {
        let mu = asperity_friction(psi, e, eta, beta, v0);
        assert!(
            close(mu / (psi * psi), c, SMALL_PSI_TOL),
            "{} vs {c}",
            mu / (psi * psi)
        );
        assert!(mu / psi < 2.0 * c * psi, "mu/psi1 vanishes with psi1");
    }
    assert_eq!(asperity_friction(0.0, e, eta, beta, v0), 0.0);
}

/// The generalised 4/(|v(0)|/c) reduces to the printed 40 at |v(0)| = 0.1c.
#[test]
fn eq11_reduces_to_the_printed_40() {
    let pi = std::f64::consts::PI;
    for psi in [0.3, 1.0, 3.0, 6.0, 10.0] {
        let e = 0.8;
        let printed = pi * ETA0_RHO_R_PAPER / (1.0 + e) * psi / (1.0 + BETA_PAPER * psi * psi)
            * (psi * psi / (1.0 + psi * psi) * (40.0 * (1.0 + psi * psi).sqrt()).ln()).sqrt()
            * 0.1;
        let ours = asperity_friction(psi, e, ETA0_RHO_R_PAPER, BETA_PAPER, V0_PAPER);
        assert!(close(ours, printed, ALGEBRA_TOL));
    }
}

/// τc = π √ln(40) R/c ≈ 6.034 R/c at normal incidence with |v(0)| = 0.1c.
#[test]
fn contact_duration_at_paper_speed() {
    assert!((contact_duration(0.1) - 6.033886).abs() < 1e-6);
    assert!(
        contact_duration(0.01) > contact_duration(0.1),
        "slower impacts last longer"
    );
}

fn closed_loop_curve(sign: TanAlphaSign, form: MuAlphaForm) -> Vec<(f64, f64)> {
    let mut params = TheoryParams::paper(sign);
    params.mu_alpha_form = form;
    (0..=40)
        .map(|k| 0.25 * k as f64)
        .map(|psi| (psi, closed_loop_restitution(psi, &params).unwrap().e))
        .collect()
}

/// The sign finding (MODEL.md §8), with the paper's e_α = 0.95, β = 0.21, η0ρR = 0.18,
/// |x_c−x_a| = 0.55R, ν = 0.075 and μ from eq. (11) solved together with e (no simulation input):
/// * printed eq. (5): e falls monotonically from 0.95 to ≈ 0.26 at Ψ1 = 10 — never above 1;
/// * derived sign: e rises monotonically, crosses 1 between Ψ1 = 1 and 1.5 and reaches ≈ 1.33
///   at Ψ1 = 10. It has no peak in [0, 10]: the paper's peak near Ψ1 = 6 must come from the
///   simulated μ(Ψ1), not from eq. (11).
///
/// Both μ_α closed forms give the same picture (μ_α enters e only through Ψ2^α tan α).
#[test]
fn sign_of_eq5_decides_whether_e_exceeds_one() {
    for form in [MuAlphaForm::AsPrinted, MuAlphaForm::FromVectors] {
        let printed = closed_loop_curve(TanAlphaSign::AsPrinted, form);
        assert!(close(printed[0].1, E_ALPHA_PAPER, ALGEBRA_TOL));
        assert!(printed.windows(2).all(|w| w[1].1 < w[0].1), "{printed:?}");
        assert!(printed.iter().all(|&(_, e)| e <= E_ALPHA_PAPER));
        assert!(printed.last().unwrap().1 < 0.3);

        let derived = closed_loop_curve(TanAlphaSign::Derived, form);
        assert!(close(derived[0].1, E_ALPHA_PAPER, ALGEBRA_TOL));
        assert!(derived.windows(2).all(|w| w[1].1 > w[0].1), "{derived:?}");
        let first_above = derived.iter().find(|&&(_, e)| e > 1.0).unwrap().0;
        assert!(
            (1.0..=1.5).contains(&first_above),
            "crosses 1 at {first_above}"
        );
        let last = derived.last().unwrap().1;
        assert!(last > 1.25 && last < 1.4, "e(10) = {last}");
    }
    // Same conclusion with the crude placeholder e = 1 inside eq. (11).
    for psi in [2.0, 5.0, 10.0] {
        let mu = asperity_friction(psi, 1.0, ETA0_RHO_R_PAPER, BETA_PAPER, V0_PAPER);
        let both = theory_restitution_both(psi, mu, NU_PAPER, E_ALPHA_PAPER, XC_XA_PAPER);
        assert!(
            both.as_printed < E_ALPHA_PAPER && both.derived > 1.0,
            "{both:?}"
        );
    }
}

/// paper_curves feeds μ_at to eqs. (4)–(9) and e_at to eq. (11), row by row.
#[test]
fn paper_curves_use_both_inputs() {
    let params = TheoryParams::paper(TanAlphaSign::Derived);
    let grid = psi1_grid(11);
    assert_eq!(grid.len(), 11);
    assert_eq!(*grid.last().unwrap(), PSI1_MAX_PAPER);
    let mu_at = |p: f64| 0.02 * p / (1.0 + 0.1 * p * p);
    let e_at = |p: f64| 0.9 + 0.02 * p;
    let rows = paper_curves(&grid, mu_at, e_at, &params).unwrap();
    for r in &rows {
        assert_eq!(r.mu_input, mu_at(r.psi1));
        assert_eq!(r.e_input, e_at(r.psi1));
        let e = theory_restitution(
            r.psi1,
            r.mu_input,
            NU_PAPER,
            E_ALPHA_PAPER,
            XC_XA_PAPER,
            TanAlphaSign::Derived,
        );
        assert_eq!(r.e_theory, e);
        assert_eq!(
            r.mu_theory,
            asperity_friction(r.psi1, r.e_input, ETA0_RHO_R_PAPER, BETA_PAPER, V0_PAPER)
        );
    }
    // e = −1 makes eq. (11) blow up: an error, not a NaN row
    assert!(matches!(
        paper_curves(&grid, mu_at, |_| -1.0, &params),
        Err(TheoryError::NonFinite { .. })
    ));
    // the Fig. 2 spline passes through the theory points
    let mus: Vec<f64> = grid.iter().map(|&p| mu_at(p)).collect();
    let spline = theory_e_spline(&grid, &mus, &params).unwrap();
    for r in &rows {
        assert!(close(spline.eval(r.psi1), r.e_theory, CLOSED_FORM_TOL));
    }
}
