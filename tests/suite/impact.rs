//! One impact at reduced size (200/1000 points): the collision is inelastic without any
//! dissipation, energy is conserved to the bound, runs are reproducible bit for bit, and the
//! paper's literal (non-gradient) contact force is shown to drift.

use restitution::model::impact::{run_impact, ImpactError, ImpactOutcome};
use restitution::model::params::{ContactForm, ModelParams, UnitsReading};

fn reduced(reading: UnitsReading, form: ContactForm) -> ModelParams {
    ModelParams {
        disk_points: 200,
        wall_points: 1000,
        reading,
        contact_form: form,
        ..ModelParams::default()
    }
}

/// Same outcome except for the wall-clock time.
fn same(a: &ImpactOutcome, b: &ImpactOutcome) -> bool {
    let mut b = b.clone();
    b.wall_seconds = a.wall_seconds;
    *a == b
}

/// The `quick` preset's committed summary at Ψ1 = 0 (`snapshots/quick__quick_summary.snap`,
/// 200/1000 points, seeds 1–3): e = 0.863 ± 0.036 (sd), μ = 0.052 ± 0.032 (sd).
const QUICK_E0: (f64, f64) = (0.863, 0.036);
const QUICK_MU0: (f64, f64) = (0.052, 0.032);
/// Seed 1's contact time at Ψ1 = 0 at 200/1000 points (R/c), committed with this test. τc moves
/// by about one contact-point spacing per disk, a few percent; 5% flags a change of the contact.
const TAU_C_SEED1: f64 = 11.676;
const TAU_C_TOLERANCE: f64 = 0.05;
/// Disk-to-disk standard deviations a single disk may lie from its ensemble mean.
const DISK_SPREAD: f64 = 3.0;

#[test]
fn a_normal_impact_matches_the_committed_ensemble_and_its_energy_budget() {
    let params = reduced(UnitsReading::WallSound, ContactForm::SegmentSum);
    let o = run_impact(&params, 0.0, 1).unwrap();
    // e and μ of one disk lie within 3 disk-to-disk sd of the committed quick-preset mean.
    assert!(
        (o.e - QUICK_E0.0).abs() < DISK_SPREAD * QUICK_E0.1,
        "e = {}",
        o.e
    );
    assert!(
        (o.mu - QUICK_MU0.0).abs() < DISK_SPREAD * QUICK_MU0.1,
        "μ = {}",
        o.mu
    );
    assert!(
        (o.tau_c / TAU_C_SEED1 - 1.0).abs() < TAU_C_TOLERANCE,
        "τc = {}",
        o.tau_c
    );
    // The budget against an independent computation: the disk's translational energies from
    // its centre-of-mass velocities (M = number of disk points × m).
    let b = o.budget;
    let mass = params.disk_points as f64;
    let ke = |v: [f64; 2]| 0.5 * mass * (v[0] * v[0] + v[1] * v[1]);
    assert!((b.initial / ke(o.v_initial) - 1.0).abs() < 1e-12, "{b:?}");
    assert!(
        (b.disk_translation / ke(o.v_final) - 1.0).abs() < 1e-12,
        "{b:?}"
    );
    // At normal incidence the translational energy left is e² of the initial, up to the small
    // tangential part.
    let tangential = 0.5 * mass * o.v_final[0] * o.v_final[0];
    assert!(
        ((b.disk_translation - tangential) / b.initial - o.e * o.e).abs() < 1e-12,
        "{b:?}"
    );
    // The parts sum to the initial energy within the run's own recorded energy error.
    let total = b.disk_translation + b.disk_rotation + b.disk_vibration + b.wall + b.contact;
    assert!(
        (total - b.initial).abs() <= 1.01 * o.energy_error * b.initial + 1e-15,
        "{b:?}, error {}",
        o.energy_error
    );
    assert!(o.energy_error < 1e-4, "energy error {}", o.energy_error);
}

#[test]
fn the_same_seed_gives_the_same_impact_bit_for_bit() {
    let params = reduced(UnitsReading::WallSound, ContactForm::Gradient);
    let a = run_impact(&params, 2.0, 4).unwrap();
    let b = run_impact(&params, 2.0, 4).unwrap();
    assert!(same(&a, &b), "{a:?}\n{b:?}");
    let c = run_impact(&params, 2.0, 5).unwrap();
    assert_ne!(a.e, c.e);
}

#[test]
fn the_literal_contact_force_drifts_where_the_smooth_gradient_does_not() {
    let smooth = run_impact(
        &reduced(UnitsReading::WallSound, ContactForm::SegmentSum),
        2.0,
        2,
    )
    .unwrap()
    .energy_error;
    let literal = match run_impact(
        &reduced(UnitsReading::WallSound, ContactForm::Literal),
        2.0,
        2,
    ) {
        Ok(o) => o.energy_error,
        Err(ImpactError::EnergyBound { relative_error, .. }) => relative_error,
        Err(other) => panic!("unexpected failure: {other}"),
    };
    assert!(
        literal > 30.0 * smooth,
        "literal {literal:.2e} vs smooth {smooth:.2e}"
    );
}

#[test]
fn a_blow_up_is_reported_with_its_step() {
    let params = ModelParams {
        time_step: 0.02,
        ..reduced(UnitsReading::WallSound, ContactForm::SegmentSum)
    };
    match run_impact(&params, 0.0, 1) {
        Err(e @ (ImpactError::EnergyBound { .. } | ImpactError::NonFinite { .. })) => {
            assert!(e.step().unwrap() > 0);
            assert!(e.to_string().contains("step"));
        }
        other => panic!("expected an energy-bound failure, got {other:?}"),
    }
}

#[test]
fn bad_input_is_refused_before_running() {
    let params = reduced(UnitsReading::WallSound, ContactForm::SegmentSum);
    for psi in [-1.0, f64::NAN, f64::INFINITY, 1e6] {
        assert!(
            matches!(run_impact(&params, psi, 1), Err(ImpactError::Params(_))),
            "psi {psi}"
        );
    }
    let tiny = ModelParams {
        disk_points: 3,
        ..params.clone()
    };
    assert!(matches!(
        run_impact(&tiny, 0.0, 1),
        Err(ImpactError::Params(_))
    ));
    let negative_step = ModelParams {
        time_step: -1e-3,
        ..params
    };
    assert!(matches!(
        run_impact(&negative_step, 0.0, 1),
        Err(ImpactError::Params(_))
    ));
}

/// The hard-wall variant (k_w = 10 k_d) changes the wall, not the disk: under the wall-sound
/// reading the unit is fixed by the paper's main ratio 10⁻², so k_d is the main run's.
#[test]
fn the_hard_wall_variant_keeps_the_disk() {
    let main = restitution::ensemble::presets::preset("main")
        .unwrap()
        .params();
    let hard = restitution::ensemble::presets::preset("hard-wall")
        .unwrap()
        .params();
    let (_, a) = restitution::model::impact::prepare(&main, 1.0, 1).unwrap();
    let (_, b) = restitution::model::impact::prepare(&hard, 1.0, 1).unwrap();
    assert_eq!(a.disk_springs.ka, b.disk_springs.ka);
    assert!((b.wall_springs.ka / b.disk_springs.ka - 10.0).abs() < 1e-12);
    assert!((a.wall_springs.ka / a.disk_springs.ka - 0.01).abs() < 1e-15);
}

/// The tilt of the wall's displacement under the contact (C17): recorded at maximum
/// compression; on a smooth wall, whose surface at rest is flat, it is the tilt of the surface
/// itself, and on the rough wall the two differ by the slope the roughness carries.
#[test]
fn the_displacement_tilt_is_the_surface_tilt_less_the_surfaces_own_slope() {
    let smooth = ModelParams {
        roughness: 0.0,
        ..reduced(UnitsReading::WallSound, ContactForm::SegmentSum)
    };
    let m = run_impact(&smooth, 2.0, 1)
        .unwrap()
        .max_compression
        .unwrap();
    let (c, d) = (
        m.tan_alpha_chord.unwrap(),
        m.tan_alpha_deform_chord.unwrap(),
    );
    assert!(
        (c - d).abs() < 1e-12,
        "smooth wall: surface {c}, displacement {d}"
    );
    let (f, g) = (m.tan_alpha_fit.unwrap(), m.tan_alpha_deform_fit.unwrap());
    assert!(
        (f - g).abs() < 1e-12,
        "smooth wall: surface fit {f}, displacement fit {g}"
    );
    let rough = reduced(UnitsReading::WallSound, ContactForm::SegmentSum);
    let r = run_impact(&rough, 2.0, 1).unwrap().max_compression.unwrap();
    let (c, d) = (
        r.tan_alpha_chord.unwrap(),
        r.tan_alpha_deform_chord.unwrap(),
    );
    assert!(
        d.is_finite() && (c - d).abs() > 1e-6,
        "rough wall: surface {c}, displacement {d}"
    );
}
