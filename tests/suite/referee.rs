//! A referee's tests (issue 13, item 3), each stating a law of the model, at reduced size
//! (200/1000 points; the paper-size versions run in `validate --full`):
//! - mirror symmetry: x → −x of both lattices and of v(0) leaves e and μ unchanged and reverses
//!   ω, to [`MIRROR_TOLERANCE`];
//! - Δτ convergence: e and μ at Δτ and Δτ/2 agree to [`DT_TOLERANCE`] at Ψ1 ∈ {0, 4, 8}, for the
//!   default model and the hard-wall variant;
//! - the energy error with the disk in contact falls with Δτ at the integrator's order, for the
//!   default (segment-sum) contact law;
//! - the paired difference of e and μ between the default and the nearest-segment contact law;
//! - multiple time stepping (`respa-forest-ruth`, the disk's inner step equal to the default Δτ)
//!   gives the default integrator's e and μ on the same lattices.

use restitution::ensemble::presets::preset;
use restitution::model::impact::{prepare, run_system, RunOptions};
use restitution::model::params::{ContactForm, ModelParams, DEFAULT_RESPA_SUBSTEPS};
use restitution::model::system::System;
use restitution::validation::conservation::contact_order;
use restitution::validation::referee::{
    dt_convergence, paired_contact_laws, paired_runs, reference_params, respa_params, DT_TOLERANCE,
    RESPA_MAX_ENERGY_ERROR,
};

/// Relative agreement of a mirrored impact: only the order of floating-point sums differs
/// between the two images, so anything larger is a physics asymmetry.
const MIRROR_TOLERANCE: f64 = 1e-6;

/// Lowest order of the energy error in contact: the segment-sum law is smooth inside the cutoff,
/// but the cutoff itself is a jump V0 e^{-a l_th} that each crossing point meets at a random phase
/// of the step, which pulls the fourth order down (2.7 at 200/1000 points, Ψ1 = 2); a force that
/// did not belong to the energy would give 1.
const CONTACT_ORDER_MIN: f64 = 2.2;
/// Above 4 by at most the fit's band of the free-network order tests.
const CONTACT_ORDER_BAND: f64 = 0.3;
/// The nearest-segment law's kinks cost O(Δτ) per crossing; at Δτ = 2.5·10⁻⁴ its error must be
/// below the 1e-4 for the paired comparison to compare laws, not integration errors.
const GRADIENT_ENERGY_BOUND: f64 = 1e-4;
/// Largest paired mean difference of e or μ between the two contact laws beyond 3 SE: a tenth of
/// the disk-to-disk sd of e (≈ 0.1), so the law's choice cannot move a figure's points.
const PAIRED_E_TOLERANCE: f64 = 0.01;

fn reduced(p: ModelParams) -> ModelParams {
    ModelParams {
        disk_points: 200,
        wall_points: 1000,
        ..p
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn mirror_image_has_the_same_e_and_mu_and_the_opposite_spin() {
    let params = reduced(ModelParams::default());
    for (psi1, seed) in [(3.0, 2), (0.0, 1)] {
        let (lattice, sys) = prepare(&params, psi1, seed).unwrap();
        let direct = run_system(
            &params,
            psi1,
            seed,
            &lattice,
            sys.clone(),
            RunOptions::default(),
        )
        .unwrap()
        .0;
        // The placement prepare chose: disk point 0 sits at its lattice position plus the centre.
        let (cx, cy) = (sys.x[0] - lattice.disk.x[0], sys.y[0] - lattice.disk.y[0]);
        let m = sys.disk_motion();
        let mirror = lattice.mirrored();
        let msys = System::new(&mirror, &params, (-cx, cy), (-m.vx, m.vy));
        let image = run_system(&params, psi1, seed, &mirror, msys, RunOptions::default())
            .unwrap()
            .0;
        eprintln!(
            "Ψ1 {psi1}: e {} {} mu {} {} omega {} {}",
            direct.e, image.e, direct.mu, image.mu, direct.omega, image.omega
        );
        assert!(
            rel(direct.e, image.e) < MIRROR_TOLERANCE,
            "e {} vs {}",
            direct.e,
            image.e
        );
        assert!(
            rel(direct.mu, image.mu) < MIRROR_TOLERANCE,
            "μ {} vs {}",
            direct.mu,
            image.mu
        );
        assert!(
            rel(direct.omega, -image.omega) < MIRROR_TOLERANCE,
            "ω {} vs {}",
            direct.omega,
            image.omega
        );
        assert_eq!(direct.tau_c, image.tau_c);
    }
}

#[test]
fn e_and_mu_converge_as_the_time_step_halves() {
    for name in ["main", "hard-wall"] {
        let params = reduced(preset(name).unwrap().params());
        let pairs = dt_convergence(&params, &[0.0, 4.0, 8.0], &[1]).unwrap();
        for p in &pairs {
            let (de, dm) = p.differences();
            eprintln!("{name} Ψ1 {}: Δe {de:.2e} Δμ {dm:.2e}", p.psi1);
        }
        for p in &pairs {
            assert!(p.converged(), "{name}: {p:?} (tolerance {DT_TOLERANCE})");
        }
    }
}

#[test]
fn energy_error_in_contact_falls_at_the_integrators_order() {
    let params = reduced(ModelParams::default());
    let r = contact_order(
        &params,
        ContactForm::SegmentSum,
        2.0,
        1,
        &[4e-3, 2e-3, 1e-3],
    )
    .unwrap();
    eprintln!("{:?} slope {}", r.max_errors, r.slope);
    assert!(
        r.slope > CONTACT_ORDER_MIN && r.slope < 4.0 + CONTACT_ORDER_BAND,
        "order {} from errors {:?}",
        r.slope,
        r.max_errors
    );
    // The error is the contact's: the largest error of each run is reached in contact.
    assert!(r
        .runs
        .iter()
        .all(|x| x.max_error_in_contact >= 0.5 * x.max_error));
}

#[test]
fn default_and_nearest_segment_contact_laws_paired() {
    let params = reduced(ModelParams::default());
    let r = paired_contact_laws(&params, &[0.0, 4.0], &[1, 2, 3], 2.5e-4);
    for p in &r {
        assert!(p.failed.is_empty(), "{:?}", p.failed);
        assert!(p.other_energy_error < GRADIENT_ENERGY_BOUND, "{p:?}");
        assert!(
            p.de.mean.abs() < PAIRED_E_TOLERANCE + 3.0 * p.de.sem(),
            "{p:?}"
        );
        assert!(
            p.dmu.mean.abs() < PAIRED_E_TOLERANCE + 3.0 * p.dmu.sem(),
            "{p:?}"
        );
        eprintln!(
            "Ψ1 {}: Δe {:.4} ± {:.4}, Δμ {:.4} ± {:.4}, grad err {:.1e}, failed {:?}",
            p.psi1,
            p.de.mean,
            p.de.sem(),
            p.dmu.mean,
            p.dmu.sem(),
            p.other_energy_error,
            p.failed
        );
    }
}

/// Largest |Δe| + sd and |Δμ| + sd between `forest-ruth` and multiple time stepping
/// on the same lattices: a hundredth of [`DT_TOLERANCE`]; at 200/1000 points the two differ by
/// ~10⁻⁸, the floor the contact's cutoff jumps set for any two schemes.
const RESPA_TOLERANCE: f64 = 1e-5;

#[test]
fn multiple_time_stepping_gives_the_reference_impact() {
    let params = reference_params(&reduced(ModelParams::default()));
    let respa = respa_params(&params, DEFAULT_RESPA_SUBSTEPS);
    for c in paired_runs(&params, &respa, &[0.0, 4.0], &[1, 2, 3]) {
        assert!(c.failed.is_empty(), "{c:?}");
        assert!(c.other_energy_error < RESPA_MAX_ENERGY_ERROR, "{c:?}");
        assert!(c.de.mean.abs() + c.de.sd < RESPA_TOLERANCE, "{c:?}");
        assert!(c.dmu.mean.abs() + c.dmu.sd < RESPA_TOLERANCE, "{c:?}");
        eprintln!(
            "Ψ1 {}: Δe {:.1e} ± {:.1e}, Δμ {:.1e} ± {:.1e}, energy error {:.1e}, time ratio {:.2}",
            c.psi1,
            c.de.mean,
            c.de.sd,
            c.dmu.mean,
            c.dmu.sd,
            c.other_energy_error,
            c.seconds[0] / c.seconds[1]
        );
    }
}
