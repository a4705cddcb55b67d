//! A disk far from the wall is a free body: its momentum and angular momentum are conserved by
//! the springs (Newton's third law along each spring) and by the symplectic schemes, and a
//! rigid translation leaves every spring at its rest length.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use restitution::model::integrator::Scheme;
use restitution::model::lattice::Lattice;
use restitution::model::params::{IntegratorKind, ModelParams, UnitsReading};
use restitution::model::system::System;

/// Sums of ~10³ terms of size ~1 accumulate round-off of order 10⁻¹³ over 2000 steps.
const CONSERVATION_TOL: f64 = 1e-10;

fn free_disk(kind: IntegratorKind) -> (System, Scheme) {
    let params = ModelParams {
        disk_points: 200,
        wall_points: 1000,
        reading: UnitsReading::WallSound,
        integrator: kind,
        ..ModelParams::default()
    };
    let lattice = Lattice::build(&params, 11).unwrap();
    // Five radii above the wall: no contact is possible in the time simulated.
    let sys = System::new(&lattice, &params, (0.0, 6.0), (0.03, -0.01));
    (sys, Scheme::new(kind))
}

fn momentum(sys: &System) -> (f64, f64, f64) {
    let nd = sys.n_disk;
    let px: f64 = sys.vx[..nd].iter().sum();
    let py: f64 = sys.vy[..nd].iter().sum();
    let l: f64 = (0..nd)
        .map(|k| sys.x[k] * sys.vy[k] - sys.y[k] * sys.vx[k])
        .sum();
    (px, py, l)
}

#[test]
fn momentum_and_angular_momentum_of_a_vibrating_free_disk_are_conserved() {
    for kind in [
        IntegratorKind::ForestRuth,
        IntegratorKind::Pefrl,
        IntegratorKind::Verlet,
    ] {
        let (mut sys, scheme) = free_disk(kind);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for k in 0..sys.n_disk {
            sys.vx[k] += 0.01 * (rng.random::<f64>() - 0.5);
            sys.vy[k] += 0.01 * (rng.random::<f64>() - 0.5);
        }
        let before = momentum(&sys);
        for _ in 0..2000 {
            scheme.step(&mut sys, 1e-3);
        }
        let after = momentum(&sys);
        assert!((after.0 - before.0).abs() < CONSERVATION_TOL, "{kind:?} px");
        assert!((after.1 - before.1).abs() < CONSERVATION_TOL, "{kind:?} py");
        assert!(
            (after.2 - before.2).abs() < CONSERVATION_TOL * 10.0,
            "{kind:?} L {before:?} {after:?}"
        );
        assert_eq!(sys.last_contact.points_in_contact, 0);
    }
}

#[test]
fn a_translating_free_disk_does_not_deform() {
    let (mut sys, scheme) = free_disk(IntegratorKind::ForestRuth);
    let x0 = sys.x.clone();
    let steps = 1000;
    for _ in 0..steps {
        scheme.step(&mut sys, 1e-3);
    }
    let t = steps as f64 * 1e-3;
    let nd = sys.n_disk;
    for (x, x0) in sys.x[..nd].iter().zip(&x0) {
        assert!((x - x0 - 0.03 * t).abs() < 1e-12);
    }
    let strain = sys.disk_springs.energy(&sys.x, &sys.y);
    assert!(
        strain < 1e-20,
        "spring energy {strain} of a rigid translation"
    );
    // The wall, untouched, has not moved either.
    assert!(sys.x[nd..] == x0[nd..]);
}
