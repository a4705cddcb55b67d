//! Elastic constants by stretching (MODEL.md §7, claims C1, C2): the laws the measurement must
//! obey before its numbers are compared with the paper's.

use restitution::model::params::ModelParams;
use restitution::validation::elastic::{
    linear_moduli, relaxed_moduli, survey, Protocol, Specimen, SurveySpec,
};
use restitution::validation::network::{affine_fit, solve_constrained, SparseMatrix};

/// The linear solve stops at a relative residual of 1e-10, so an exact law holds to ~1e-8.
const EXACT_TOLERANCE: f64 = 1e-7;
/// Nonlinear relaxation at ε = 1e-3 differs from the linear limit by O(ε) geometric terms.
const SMALL_STRAIN_TOLERANCE: f64 = 5e-3;
/// Disk's point density at the test's reduced size (400 points on π R²).
const TEST_DENSITY: f64 = 400.0 / std::f64::consts::PI;

fn test_specimen(seed: u64) -> Specimen {
    Specimen::random(&ModelParams::default(), 2.0, 1.0, TEST_DENSITY, seed).expect("rectangle")
}

#[test]
fn perfect_triangular_lattice_has_e_two_k_over_root_three_and_nu_one_third() {
    // 2D triangular lattice of central springs k: λ = μ = √3 k/4, so E = 8μ/3 = 2k/√3 and
    // ν = λ/(λ + 2μ) = 1/3, independent of the spacing.
    for (k, a) in [(1.0, 1.0), (3.5, 0.07)] {
        let s = Specimen::triangular(24, 14, a);
        let m = linear_moduli(&s, Protocol::FreeEdges, k).expect("solve");
        let e_exact = 2.0 / 3f64.sqrt();
        assert!(
            (m.youngs - e_exact).abs() < EXACT_TOLERANCE,
            "E/k = {} vs 2/√3 = {e_exact}",
            m.youngs
        );
        assert!(
            (m.poisson - 1.0 / 3.0).abs() < EXACT_TOLERANCE,
            "ν = {} vs 1/3",
            m.poisson
        );
        assert!(
            m.fit.nonaffinity < 1e-6,
            "a perfect lattice deforms affinely"
        );
    }
}

#[test]
fn youngs_modulus_scales_linearly_with_ka_and_poisson_ratio_does_not_depend_on_it() {
    let s = test_specimen(11);
    for protocol in [Protocol::FreeEdges, Protocol::ClampedGrips] {
        let m1 = linear_moduli(&s, protocol, 1.0).expect("solve");
        let m7 = linear_moduli(&s, protocol, 7.3).expect("solve");
        // `youngs` is E/k_a: equal means E ∝ k_a.
        assert!((m1.youngs - m7.youngs).abs() < EXACT_TOLERANCE * m1.youngs);
        assert!((m1.poisson - m7.poisson).abs() < EXACT_TOLERANCE);
    }
}

#[test]
fn nonlinear_relaxation_agrees_with_the_linear_solve_at_small_strain() {
    let s = test_specimen(3);
    for protocol in [Protocol::FreeEdges, Protocol::ClampedGrips] {
        let lin = linear_moduli(&s, protocol, 1.0).expect("linear");
        let nl = relaxed_moduli(&s, protocol, 1.0, 1e-3, 1e-3, lin.youngs).expect("relax");
        let de = (nl.youngs - lin.youngs).abs() / lin.youngs;
        let dnu = (nl.poisson - lin.poisson).abs();
        assert!(
            de < SMALL_STRAIN_TOLERANCE && dnu < SMALL_STRAIN_TOLERANCE,
            "{protocol}: linear E {:.5} ν {:.5}, relaxed E {:.5} ν {:.5}",
            lin.youngs,
            lin.poisson,
            nl.youngs,
            nl.poisson
        );
        if protocol == Protocol::FreeEdges {
            assert!((nl.fit.exx - 1e-3).abs() < 0.05e-3, "target strain reached");
        }
    }
}

#[test]
fn random_lattice_moduli_are_near_the_perfect_lattice_and_short_clamped_specimens_show_lower_nu() {
    let spec = SurveySpec {
        area: 2.0,
        density: TEST_DENSITY,
        aspects: vec![0.5],
        strains: vec![],
        lattices: 4,
        relaxed_lattices: 0,
        first_seed: 1,
    };
    let cases = survey(&ModelParams::default(), &spec).expect("survey");
    let free = &cases[0];
    let clamped = &cases[1];
    assert_eq!(free.protocol, Protocol::FreeEdges);
    assert_eq!(free.youngs.n, 4);
    // A random Delaunay network of equal springs has mean coordination near 6, like the perfect
    // lattice: E/k_a within 25% of 2/√3 ≈ 1.155 and ν below the affine (Cauchy) value 1/3,
    // which non-affine relaxation lowers.
    assert!(
        (free.youngs.mean - 2.0 / 3f64.sqrt()).abs() < 0.25 * 2.0 / 3f64.sqrt(),
        "E/k_a = {:?}",
        free.youngs
    );
    assert!(
        free.poisson.mean > 0.15 && free.poisson.mean < 1.0 / 3.0,
        "ν = {:?}",
        free.poisson
    );
    // Grips that forbid lateral contraction make the waist of a short specimen contract less and
    // the specimen stiffer.
    assert!(clamped.poisson.mean < free.poisson.mean);
    assert!(clamped.youngs.mean > free.youngs.mean);
    // Regression snapshot (seeds 1–4, 2R² specimens): 4 decimals is far above solver round-off
    // (CG to 1e-10) and far below the 0.02 lattice-to-lattice sd.
    let r4 = |v: f64| (v * 1e4).round() / 1e4;
    let snap: Vec<serde_json::Value> = cases
        .iter()
        .map(|c| {
            serde_json::json!({
                "protocol": format!("{:?}", c.protocol),
                "aspect": c.aspect,
                "youngs_over_ka": [r4(c.youngs.mean), r4(c.youngs.sd)],
                "poisson": [r4(c.poisson.mean), r4(c.poisson.sd)],
                "lattices": c.youngs.n,
            })
        })
        .collect();
    insta::with_settings!({snapshot_path => "../snapshots", prepend_module_to_snapshot => false}, {
        insta::assert_json_snapshot!("validation_moduli_quick", snap);
    });
}

#[test]
fn affine_fit_recovers_a_known_strain_field() {
    let s = test_specimen(5);
    let (exx, exy, eyx, eyy) = (2e-3, -4e-4, 7e-4, -9e-4);
    let ux: Vec<f64> = (0..s.len())
        .map(|k| 0.3 + exx * s.x[k] + exy * s.y[k])
        .collect();
    let uy: Vec<f64> = (0..s.len())
        .map(|k| -0.1 + eyx * s.x[k] + eyy * s.y[k])
        .collect();
    let sel: Vec<usize> = (0..s.len()).collect();
    let fit = affine_fit(&s.x, &s.y, &ux, &uy, &sel).expect("fit");
    for (got, want) in [
        (fit.exx, exx),
        (fit.exy, exy),
        (fit.eyx, eyx),
        (fit.eyy, eyy),
    ] {
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }
    assert!(fit.nonaffinity < 1e-9);
}

#[test]
fn conjugate_gradients_solve_a_spring_chain_to_tolerance() {
    // A 1D chain of unit springs, one end held, unit pull at the other: u_k = k (per unit k).
    let n = 50;
    let mut t = Vec::new();
    for i in 0..n - 1 {
        for (a, b, v) in [
            (i, i, 1.0),
            (i + 1, i + 1, 1.0),
            (i, i + 1, -1.0),
            (i + 1, i, -1.0),
        ] {
            t.push((a as u32, b as u32, v));
        }
    }
    let k = SparseMatrix::from_triplets(n, t);
    let mut f = vec![0.0; n];
    f[n - 1] = 1.0;
    let mut free = vec![true; n];
    free[0] = false;
    let mut u = vec![0.0; n];
    let rep = solve_constrained(&k, &f, &free, &mut u).expect("converges");
    assert!(rep.relative_residual < 1e-10);
    for (i, ui) in u.iter().enumerate() {
        assert!((ui - i as f64).abs() < 1e-6, "u[{i}] = {ui}");
    }
}
