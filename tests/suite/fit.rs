//! Fits of eq. (11) and eqs. (4)–(9): recovery of known parameters from synthetic data made by
//! the same model plus Gaussian noise, convergence reasons, bootstrap, CSV errors and guards.

use proptest::prelude::*;
use proptest::test_runner::{FileFailurePersistence, RngSeed};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::Distribution;
use restitution::theory::curves::*;
use restitution::theory::fit::bootstrap::*;
use restitution::theory::fit::lsq::*;
use restitution::theory::fit::table::*;
use restitution::theory::fit::*;
use restitution::theory::*;
use std::io::Write;

/// Recovery band in standard errors. Two-sided Gaussian coverage of 4σ is 99.994 %, so with 16
/// cases × ≤ 2 parameters per property the chance of a false failure is ≈ 0.2 % (and the
/// proptest seed is fixed, so a run is reproducible).
const RECOVERY_Z: f64 = 4.0;
/// χ²_red of a correct model with ~20 dof lies in [0.2, 3] with probability > 99.9 %.
const CHI2_RED_RANGE: (f64, f64) = (0.2, 3.0);
/// Noiseless data: the fit must land on the truth to solver precision.
const NOISELESS_TOL: f64 = 1e-7;
/// Analytic vs central-difference derivatives: O(h²) with h = 1e-5 plus round-off 1e-11/h.
const DERIVATIVE_TOL: f64 = 1e-6;
/// Bootstrap sd vs analytic stderr: with 30 disks per angle and 300 refits both estimate the
/// same spread to ~10–20 %; a factor of 2 either way flags a real mismatch.
const BOOT_VS_STDERR: (f64, f64) = (0.5, 2.0);
/// The Nelder–Mead answer must agree with Gauss–Newton to a small fraction of a standard error.
const SOLVER_AGREEMENT_SE: f64 = 1e-2;
const CONVERGED: &str = "Solver converged";

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    rand_distr::StandardNormal.sample(rng)
}

fn psi_grid() -> Vec<f64> {
    (1..=20).map(|k| 0.5 * k as f64).collect()
}

fn e_profile(psi: f64) -> f64 {
    0.85 + 0.03 * psi
}

/// μ(Ψ1) points from eq. (11) with noise; heteroscedastic σ given as mu_err when `weighted`,
/// otherwise one σ for all points and no errors in the data.
fn synthetic_mu(eta: f64, beta: f64, weighted: bool, seed: u64) -> Vec<AnglePoint> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    psi_grid()
        .into_iter()
        .map(|psi| {
            let e = e_profile(psi);
            let mu = asperity_friction(psi, e, eta, beta, V0_PAPER);
            let sigma = if weighted { 0.03 * mu + 5e-4 } else { 2e-3 };
            AnglePoint {
                psi1: psi,
                e,
                e_err: None,
                mu: mu + sigma * gaussian(&mut rng),
                mu_err: weighted.then_some(sigma),
            }
        })
        .collect()
}

fn synthetic_e(
    e_alpha: f64,
    xc: f64,
    sign: TanAlphaSign,
    sigma: f64,
    seed: u64,
) -> Vec<AnglePoint> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    psi_grid()
        .into_iter()
        .map(|psi| {
            let mu = asperity_friction(psi, 1.0, ETA0_RHO_R_PAPER, BETA_PAPER, V0_PAPER);
            let e = theory_restitution(psi, mu, NU_PAPER, e_alpha, xc, sign);
            AnglePoint {
                psi1: psi,
                e: e + sigma * gaussian(&mut rng),
                e_err: (sigma > 0.0).then_some(sigma),
                mu,
                mu_err: None,
            }
        })
        .collect()
}

fn within(est: &Estimate, truth: f64) -> bool {
    (est.value - truth).abs() <= RECOVERY_Z * est.stderr
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 16,
        rng_seed: RngSeed::Fixed(20040154301),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/fit.txt",
        ))),
        ..ProptestConfig::default()
    })]

    /// Eq. (11) fit recovers η0ρR and β within RECOVERY_Z standard errors, weighted or not.
    #[test]
    fn fit_mu_recovers_known_parameters(
        eta in 0.05f64..0.5, beta in 0.05f64..1.0, weighted in any::<bool>(), seed in any::<u64>()
    ) {
        let fit = fit_mu(&synthetic_mu(eta, beta, weighted, seed), V0_PAPER).unwrap();
        prop_assert_eq!(&fit.termination, CONVERGED);
        prop_assert!(fit.solver.contains("Gauss-Newton"), "no fallback needed: {}", fit.solver);
        prop_assert_eq!(fit.weighted, weighted);
        prop_assert_eq!(fit.dof, 18);
        prop_assert!(within(&fit.eta0_rho_r, eta), "{:?} vs {eta}", fit.eta0_rho_r);
        prop_assert!(within(&fit.beta, beta), "{:?} vs {beta}", fit.beta);
        // unit weights: chi2_reduced is the residual variance, an estimate of σ² = (2e-3)²
        let chi2 = if weighted { fit.chi2_reduced } else { fit.chi2_reduced / 4e-6 };
        prop_assert!(chi2 > CHI2_RED_RANGE.0 && chi2 < CHI2_RED_RANGE.1, "{chi2}");
    }

    /// Eqs. (4)–(9) fit recovers e_α (and |x_c−x_a|/R) for either sign of eq. (5).
    #[test]
    fn fit_e_alpha_recovers_known_parameters(
        e_alpha in 0.8f64..1.0, xc in 0.3f64..0.8, derived in any::<bool>(),
        fit_xc in any::<bool>(), seed in any::<u64>()
    ) {
        let sign = if derived { TanAlphaSign::Derived } else { TanAlphaSign::AsPrinted };
        let xc = if fit_xc { xc } else { XC_XA_PAPER };
        let fit = fit_e_alpha(&synthetic_e(e_alpha, xc, sign, 0.01, seed), NU_PAPER, sign, fit_xc)
            .unwrap();
        prop_assert_eq!(&fit.termination, CONVERGED);
        prop_assert!(fit.solver.contains("Gauss-Newton"), "no fallback needed: {}", fit.solver);
        prop_assert!(fit.weighted);
        prop_assert!(within(&fit.e_alpha, e_alpha), "{:?} vs {e_alpha}", fit.e_alpha);
        match fit.xc_xa {
            Some(x) => {
                prop_assert!(fit_xc);
                prop_assert!(within(&x, xc), "{x:?} vs {xc}");
            }
            None => prop_assert!(!fit_xc && fit.xc_xa_used == XC_XA_PAPER),
        }
        prop_assert!(fit.chi2_reduced > CHI2_RED_RANGE.0 && fit.chi2_reduced < CHI2_RED_RANGE.1);
    }

    /// The analytic Jacobians used by the fits agree with central differences.
    #[test]
    fn analytic_derivatives_match_central_differences(
        psi in 0.0f64..10.0, e in 0.3f64..1.5, eta in 0.05f64..0.5, beta in 0.0f64..1.0,
        mu in 0.0f64..0.3, xc in 0.2f64..1.0, derived in any::<bool>()
    ) {
        let h = 1e-5;
        let g = asperity_friction_gradient(psi, e, eta, beta, V0_PAPER);
        let d_eta = (asperity_friction(psi, e, eta + h, beta, V0_PAPER)
            - asperity_friction(psi, e, eta - h, beta, V0_PAPER)) / (2.0 * h);
        let d_beta = (asperity_friction(psi, e, eta, beta + h, V0_PAPER)
            - asperity_friction(psi, e, eta, beta - h, V0_PAPER)) / (2.0 * h);
        prop_assert!((g[0] - d_eta).abs() <= DERIVATIVE_TOL * (1.0 + d_eta.abs()));
        prop_assert!((g[1] - d_beta).abs() <= DERIVATIVE_TOL * (1.0 + d_beta.abs()));
        let sign = if derived { TanAlphaSign::Derived } else { TanAlphaSign::AsPrinted };
        let de = theory_restitution_d_e_alpha(psi, mu, NU_PAPER, xc, sign);
        let fd = (theory_restitution(psi, mu, NU_PAPER, 0.9 + h, xc, sign)
            - theory_restitution(psi, mu, NU_PAPER, 0.9 - h, xc, sign)) / (2.0 * h);
        prop_assert!((de - fd).abs() <= DERIVATIVE_TOL * (1.0 + fd.abs()));
    }
}

#[test]
fn noiseless_data_give_the_truth() {
    let mut pts = synthetic_mu(ETA0_RHO_R_PAPER, BETA_PAPER, false, 1);
    for (p, psi) in pts.iter_mut().zip(psi_grid()) {
        p.mu = asperity_friction(psi, p.e, ETA0_RHO_R_PAPER, BETA_PAPER, V0_PAPER);
    }
    let fit = fit_mu(&pts, V0_PAPER).unwrap();
    assert!((fit.eta0_rho_r.value - ETA0_RHO_R_PAPER).abs() < NOISELESS_TOL);
    assert!((fit.beta.value - BETA_PAPER).abs() < NOISELESS_TOL);

    let pts = synthetic_e(0.93, 0.6, TanAlphaSign::Derived, 0.0, 1);
    let fit = fit_e_alpha(&pts, NU_PAPER, TanAlphaSign::Derived, true).unwrap();
    assert!(!fit.weighted);
    assert!((fit.e_alpha.value - 0.93).abs() < NOISELESS_TOL);
    assert!((fit.xc_xa.unwrap().value - 0.6).abs() < NOISELESS_TOL);
}

/// The Nelder–Mead fallback finds the Gauss–Newton optimum and reports convergence.
#[test]
fn nelder_mead_agrees_with_gauss_newton() {
    let pts = synthetic_mu(0.2, 0.3, true, 11);
    let gn = fit_mu_with(
        &pts,
        V0_PAPER,
        &FitOptions {
            method: Method::GaussNewton,
        },
    )
    .unwrap();
    let nm = fit_mu_with(
        &pts,
        V0_PAPER,
        &FitOptions {
            method: Method::NelderMead,
        },
    )
    .unwrap();
    assert_eq!(gn.termination, CONVERGED);
    assert_eq!(nm.termination, CONVERGED);
    assert!(gn.solver.contains("Gauss-Newton") && nm.solver.contains("Nelder-Mead"));
    for (a, b) in [(gn.eta0_rho_r, nm.eta0_rho_r), (gn.beta, nm.beta)] {
        assert!(
            (a.value - b.value).abs() < SOLVER_AGREEMENT_SE * a.stderr,
            "{a:?} {b:?}"
        );
    }
    let pts = synthetic_e(0.9, 0.5, TanAlphaSign::Derived, 0.01, 12);
    let opts = FitOptions {
        method: Method::NelderMead,
    };
    let nm = fit_e_alpha_with(&pts, NU_PAPER, TanAlphaSign::Derived, true, &opts).unwrap();
    let gn = fit_e_alpha(&pts, NU_PAPER, TanAlphaSign::Derived, true).unwrap();
    assert_eq!(nm.termination, CONVERGED);
    let (a, b) = (gn.e_alpha, nm.e_alpha);
    assert!(
        (a.value - b.value).abs() < SOLVER_AGREEMENT_SE * a.stderr,
        "{a:?} {b:?}"
    );
}

fn disk_samples(seed: u64) -> Vec<DiskSample> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for psi in (1..=12).map(|k| 0.8 * k as f64) {
        let mu = asperity_friction(psi, 1.0, ETA0_RHO_R_PAPER, BETA_PAPER, V0_PAPER);
        let e = theory_restitution(psi, mu, NU_PAPER, 0.95, XC_XA_PAPER, TanAlphaSign::Derived);
        for disk in 0..30 {
            out.push(DiskSample {
                seed: disk,
                psi1: psi,
                e: e + 0.05 * gaussian(&mut rng),
                mu: mu * (1.0 + 0.2 * gaussian(&mut rng)),
            });
        }
    }
    out
}

/// Bootstrap over disks: deterministic for a seed, percentiles bracket the point estimate,
/// and its spread matches the Jacobian standard error.
#[test]
fn bootstrap_matches_stderr_and_is_reproducible() {
    let samples = disk_samples(3);
    let a = bootstrap_mu(&samples, V0_PAPER, 300, 42).unwrap();
    let b = bootstrap_mu(&samples, V0_PAPER, 300, 42).unwrap();
    assert_eq!(a, b, "same seed, same bootstrap");
    let boot = a.bootstrap.as_ref().unwrap();
    assert_eq!((boot.n_boot, boot.seed, boot.n_failed), (300, 42, 0));
    for (est, s) in [(a.eta0_rho_r, boot.eta0_rho_r), (a.beta, boot.beta)] {
        let ratio = s.sd / est.stderr;
        assert!(
            ratio > BOOT_VS_STDERR.0 && ratio < BOOT_VS_STDERR.1,
            "sd/stderr = {ratio}"
        );
        assert!(s.p16 < est.value && est.value < s.p84, "{s:?} vs {est:?}");
    }
    let c = bootstrap_mu(&samples, V0_PAPER, 300, 43).unwrap();
    assert_ne!(a.bootstrap, c.bootstrap, "another seed, another resampling");

    let e = bootstrap_e_alpha(&samples, NU_PAPER, TanAlphaSign::Derived, true, 300, 7).unwrap();
    let boot = e.bootstrap.as_ref().unwrap();
    let ratio = boot.e_alpha.sd / e.e_alpha.stderr;
    assert!(
        ratio > BOOT_VS_STDERR.0 && ratio < BOOT_VS_STDERR.1,
        "sd/stderr = {ratio}"
    );
    let x = boot.xc_xa.unwrap();
    let ratio = x.sd / e.xc_xa.unwrap().stderr;
    assert!(
        ratio > BOOT_VS_STDERR.0 && ratio < BOOT_VS_STDERR.1,
        "sd/stderr = {ratio}"
    );
    assert!(bootstrap_mu(&samples, V0_PAPER, 1, 0).is_err());
}

/// Disks group by Ψ1; means and standard errors of the mean per angle.
#[test]
fn angle_points_are_means_and_sems() {
    let s = |psi1, e, mu| DiskSample {
        seed: 0,
        psi1,
        e,
        mu,
    };
    let pts = angle_points_from_samples(&[
        s(2.0, 1.0, 0.1),
        s(1.0, 0.8, 0.0),
        s(2.0, 1.2, 0.3),
        s(1.0, 0.9, 0.2),
        s(1.0, 1.0, 0.1),
    ])
    .unwrap();
    assert_eq!(pts.len(), 2);
    assert_eq!(pts[0].psi1, 1.0);
    assert!((pts[0].e - 0.9).abs() < 1e-15);
    assert!((pts[0].e_err.unwrap() - (0.01f64 / 3.0).sqrt()).abs() < 1e-15);
    assert!((pts[1].mu - 0.2).abs() < 1e-15);
    assert!((pts[1].mu_err.unwrap() - 0.1).abs() < 1e-15);
    // a single disk at some angle: no SEM anywhere, unit weights
    let pts =
        angle_points_from_samples(&[s(1.0, 0.8, 0.0), s(1.0, 0.9, 0.1), s(2.0, 1.0, 0.1)]).unwrap();
    assert!(pts.iter().all(|p| p.e_err.is_none() && p.mu_err.is_none()));
}

fn write_file(dir: &tempfile::TempDir, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.path().join(name);
    let mut f = std::fs::File::create(&path).unwrap();
    f.write_all(text.as_bytes()).unwrap();
    path
}

#[test]
fn csv_reads_columns_in_any_order() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_file(
        &dir,
        "ok.csv",
        "note,mu,e_err,psi1,e\nfirst,0.05,0.01,1.0,0.9\nsecond,0.06,0.02,2.0,1.1\n",
    );
    let table = read_points_csv(&path).unwrap();
    assert_eq!(table.points.len(), 2);
    assert_eq!(
        table.points[0],
        AnglePoint {
            psi1: 1.0,
            e: 0.9,
            e_err: Some(0.01),
            mu: 0.05,
            mu_err: None
        }
    );
    assert_eq!(table.separator, ',');
    assert!(table.left_out.is_empty());
}

/// Comment lines, a tab separator, rows out of order and rows not measured (issue 33): the
/// points come sorted by Ψ1, and a row with an empty `e` or `mu` is left out by name.
#[test]
fn csv_takes_comments_tabs_unsorted_rows_and_empty_cells() {
    let dir = tempfile::tempdir().unwrap();
    let tsv = write_file(
        &dir,
        "data.tsv",
        "# my own sweep\n# Ψ1 out of order\npsi1\te\tmu\n3\t1.0\t0.3\n1\t0.9\t0.2\n# a note\n2\t\t0.25\n0\t0.85\t0.0\n",
    );
    let table = read_points_csv(&tsv).unwrap();
    assert_eq!(table.separator, '\t');
    let psis: Vec<f64> = table.points.iter().map(|p| p.psi1).collect();
    assert_eq!(psis, vec![0.0, 1.0, 3.0]);
    assert_eq!(table.left_out.len(), 1);
    let (at, column) = table.left_out[0];
    assert_eq!((at.row, at.line, column), (3, 7, "e"));
    assert_eq!(at.to_string(), "row 3 (line 7)");
}

#[test]
fn csv_errors_name_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let missing = write_file(&dir, "missing.csv", "psi1,e\n1,0.9\n");
    let err = read_points_csv(&missing).unwrap_err();
    assert!(
        matches!(err, FitError::MissingColumn { column: "mu", .. }),
        "{err}"
    );
    assert!(err.to_string().contains("`mu`"));

    let bad = write_file(&dir, "bad.csv", "psi1,e,mu\n1,0.9,0.05\n2,abc,0.06\n");
    let err = read_points_csv(&bad).unwrap_err();
    assert!(
        matches!(
            err,
            FitError::BadCell {
                row: 2,
                line: 3,
                column: "e",
                ..
            }
        ),
        "{err}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("row 2 (line 3)") && msg.contains("column `e`") && msg.contains("abc"),
        "{msg}"
    );

    let inf = write_file(&dir, "inf.csv", "psi1,e,mu,mu_err\n1,0.9,0.05,inf\n");
    let err = read_points_csv(&inf).unwrap_err();
    assert!(
        matches!(
            err,
            FitError::NonFiniteCell {
                row: 1,
                column: "mu_err",
                ..
            }
        ),
        "{err}"
    );

    let no_angle = write_file(&dir, "no_angle.csv", "psi1,e,mu\n1,0.9,0.05\n,0.9,0.05\n");
    let err = read_points_csv(&no_angle).unwrap_err();
    assert!(matches!(err, FitError::MissingAngle { .. }), "{err}");
    assert!(err.to_string().contains("row 2 (line 3)"), "{err}");

    let ragged = write_file(&dir, "ragged.csv", "psi1,e,mu\n1,0.9,0.05\n2,1.0\n");
    let err = read_points_csv(&ragged).unwrap_err();
    assert!(
        matches!(
            err,
            FitError::RowLength {
                found: 2,
                expected: 3,
                ..
            }
        ),
        "{err}"
    );
    assert!(
        err.to_string().contains("row 2 (line 3) has 2 cells"),
        "{err}"
    );

    let twice = write_file(
        &dir,
        "twice.csv",
        "psi1,e,mu\n2,0.9,0.05\n1,1.0,0.1\n2,1.1,0.2\n",
    );
    let err = read_points_csv(&twice).unwrap_err();
    assert!(
        err.to_string()
            .contains("row 1 (line 2) and row 3 (line 4) both have psi1 = 2"),
        "{err}"
    );

    let negative = write_file(&dir, "negative.csv", "psi1,e,mu\n-1,0.9,0.05\n");
    let err = read_points_csv(&negative).unwrap_err();
    assert!(matches!(err, FitError::NegativeAngle { .. }), "{err}");

    let zero_err = write_file(
        &dir,
        "zero.csv",
        "psi1,e,mu,mu_err\n1,0.9,0.05,0.01\n2,1,0.1,0\n",
    );
    let err = read_points_csv(&zero_err).unwrap_err();
    assert!(
        err.to_string()
            .contains("row 2 (line 3), column `mu_err`: 0"),
        "{err}"
    );

    let mixed = write_file(
        &dir,
        "mixed.csv",
        "psi1,e,mu,e_err\n1,0.9,0.05,0.01\n2,1,0.1,\n",
    );
    let err = read_points_csv(&mixed).unwrap_err();
    assert!(
        matches!(
            err,
            FitError::MixedUncertaintyRows {
                column: "e_err",
                ..
            }
        ),
        "{err}"
    );

    let err = read_points_csv(dir.path().join("absent.csv")).unwrap_err();
    assert!(matches!(err, FitError::Io { .. }), "{err}");
    let err = read_points_csv(dir.path()).unwrap_err();
    assert!(
        matches!(err, FitError::Io { .. }),
        "a directory is unreadable: {err}"
    );
}

#[test]
fn too_few_points_is_an_error() {
    let pts = synthetic_mu(0.2, 0.2, true, 5);
    for n in 0..=2 {
        assert!(matches!(
            fit_mu(&pts[..n], V0_PAPER),
            Err(FitError::TooFewPoints { parameters: 2, .. })
        ));
    }
    let pts = synthetic_e(0.9, 0.55, TanAlphaSign::Derived, 0.01, 5);
    assert!(matches!(
        fit_e_alpha(&pts[..1], NU_PAPER, TanAlphaSign::Derived, false),
        Err(FitError::TooFewPoints {
            points: 1,
            parameters: 1
        })
    ));
    assert!(matches!(
        fit_e_alpha(&pts[..2], NU_PAPER, TanAlphaSign::Derived, true),
        Err(FitError::TooFewPoints {
            points: 2,
            parameters: 2
        })
    ));
    assert!(fit_e_alpha(&pts[..2], NU_PAPER, TanAlphaSign::Derived, false).is_ok());
}

#[test]
fn bad_inputs_are_errors_not_nans() {
    let mut pts = synthetic_mu(0.2, 0.2, true, 5);
    pts[3].mu_err = None;
    assert!(matches!(
        fit_mu(&pts, V0_PAPER),
        Err(FitError::MixedUncertainties { field: "mu_err" })
    ));
    pts[3].mu_err = Some(0.0);
    assert!(matches!(
        fit_mu(&pts, V0_PAPER),
        Err(FitError::InvalidUncertainty { index: 3, .. })
    ));
    pts[3].mu_err = Some(1e-3);
    pts[4].e = f64::NAN;
    assert!(matches!(
        fit_mu(&pts, V0_PAPER),
        Err(FitError::NonFiniteInput {
            index: 4,
            field: "e"
        })
    ));
    pts[4].e = 0.9;
    assert!(matches!(
        fit_mu(&pts, 5.0),
        Err(FitError::InvalidArgument(_))
    ));
    // e = −1 makes eq. (11) infinite at every angle
    let mut bad = pts.clone();
    bad.iter_mut().for_each(|p| p.e = -1.0);
    assert!(fit_mu(&bad, V0_PAPER).is_err());
    // μ = 0 everywhere: α = 0, x_c − x_a cannot be determined
    let mut flat = synthetic_e(0.9, 0.55, TanAlphaSign::Derived, 0.01, 5);
    flat.iter_mut().for_each(|p| p.mu = 0.0);
    assert!(matches!(
        fit_e_alpha(&flat, NU_PAPER, TanAlphaSign::Derived, true),
        Err(FitError::Singular)
    ));
}

/// Results serialise with the field names the report reads.
#[test]
fn json_field_names() {
    let fit = fit_mu(&synthetic_mu(0.2, 0.2, true, 8), V0_PAPER).unwrap();
    let v: serde_json::Value = serde_json::to_value(&fit).unwrap();
    for key in ["eta0_rho_r", "beta"] {
        assert!(
            v[key]["value"].is_f64() && v[key]["stderr"].is_f64(),
            "{key}"
        );
    }
    assert!(v["chi2_reduced"].is_f64());
    let fit = fit_e_alpha(
        &synthetic_e(0.9, 0.55, TanAlphaSign::Derived, 0.01, 8),
        NU_PAPER,
        TanAlphaSign::Derived,
        false,
    )
    .unwrap();
    let v: serde_json::Value = serde_json::to_value(&fit).unwrap();
    assert!(v["e_alpha"]["value"].is_f64() && v["e_alpha"]["stderr"].is_f64());
    assert!(v["chi2_reduced"].is_f64());
    assert!(v["xc_xa"].is_null());
    assert_eq!(v["sign"], "Derived");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fit.json");
    write_json(&path, &fit).unwrap();
    let back: EFit = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    // serde_json's default float parser may be off by one ulp
    assert!((back.e_alpha.value - fit.e_alpha.value).abs() <= 4.0 * f64::EPSILON);
    assert_eq!((back.sign, back.dof, back.xc_xa), (fit.sign, fit.dof, None));
}

#[test]
fn curves_csv_round_trip() {
    let params = TheoryParams::paper(TanAlphaSign::Derived);
    let rows = paper_curves(&psi1_grid(21), |p| 0.01 * p, |_| 0.95, &params).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("curves.csv");
    write_curves_csv(&path, &rows).unwrap();
    let mut reader = csv::Reader::from_path(&path).unwrap();
    let headers: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        headers,
        [
            "psi1",
            "mu_input",
            "e_input",
            "tan_alpha",
            "e_theory",
            "mu_theory"
        ]
    );
    let back: Vec<CurveRow> = reader.deserialize().map(|r| r.unwrap()).collect();
    assert_eq!(back, rows);
}
