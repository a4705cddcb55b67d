//! Cross-engine check: LAMMPS (`bond_style class2`, `fix nve`) and this project integrate the
//! same paper-size spring network (800 disk + 4000 wall points, seed 1, no contact) with the same
//! seeded random velocities for 1,000 velocity-Verlet steps at Δτ = 10⁻³ R/c, and must end in
//! the same state. The two codes round differently (LAMMPS: sqrt and a division per bond, its
//! own summation order), so they agree to rounding, not bit for bit.
//!
//! Needs LAMMPS on PATH (`lmp` or `lmp_serial`; Debian's package `lammps`); without it the test
//! prints that it was skipped and why, and passes. `.ci/run` installs the package where it can.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use restitution::bench::lammps::{export, find_lmp, network, run_lammps};
use restitution::model::integrator::Scheme;
use restitution::model::params::{IntegratorKind, ModelParams};

/// Positions after 1,000 steps, in R. Rounding differences of ~10⁻¹⁶ per step grow at most
/// linearly in this nearly harmonic network (k_b/k_a = 10⁻³), to ~10⁻¹³ R; 10⁻⁹ R leaves room
/// while any modelling difference (a wrong constant, mass or rest length) shows up at ≥ 10⁻⁶ R.
const POSITION_TOL: f64 = 1e-9;
/// Total energy, relative: both engines sum ~19,000 terms of order 10⁻⁴ m c² in double precision.
const ENERGY_TOL: f64 = 1e-10;
const STEPS: u64 = 1000;
const DT: f64 = 1e-3;
/// RMS speed of the random velocities, per component (c): strains of ~10⁻³, the impacts' size.
const V_RMS: f64 = 0.01;
const VELOCITY_SEED: u64 = 20;

#[test]
fn lammps_and_this_project_integrate_the_same_network_to_rounding() {
    let Some(lmp) = find_lmp() else {
        println!(
            "skipped: no LAMMPS on PATH (neither lmp nor lmp_serial); install Debian's lammps \
             (apt-get install lammps) to run the cross-engine check"
        );
        return;
    };
    let params = ModelParams {
        time_step: DT,
        ..ModelParams::default()
    };
    let mut sys = network(&params, 0.0, 1).expect("paper-size network");
    let mut rng = ChaCha8Rng::seed_from_u64(VELOCITY_SEED);
    let normal = Normal::new(0.0, V_RMS).unwrap();
    for k in 0..sys.len() {
        if sys.inv_mass[k] > 0.0 {
            sys.vx[k] = normal.sample(&mut rng);
            sys.vy[k] = normal.sample(&mut rng);
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let title = format!("cross-engine check: seed 1, velocity seed {VELOCITY_SEED}, v_rms {V_RMS}");
    export(&sys, DT, &title, dir.path()).unwrap();
    let lammps = run_lammps(&lmp, dir.path(), STEPS).unwrap();

    let e0 = sys.energy().total();
    let scheme = Scheme::new(IntegratorKind::Verlet);
    for _ in 0..STEPS {
        scheme.step(&mut sys, DT);
    }
    let e1 = sys.energy().total();

    assert_eq!(lammps.x.len(), sys.len());
    let (mut worst, mut worst_at, mut sum) = (0.0f64, 0, 0.0);
    let mut worst_v = 0.0f64;
    for k in 0..sys.len() {
        let d = (lammps.x[k] - sys.x[k]).hypot(lammps.y[k] - sys.y[k]);
        sum += d;
        if d > worst {
            (worst, worst_at) = (d, k);
        }
        worst_v = worst_v.max((lammps.vx[k] - sys.vx[k]).hypot(lammps.vy[k] - sys.vy[k]));
    }
    let first = lammps.thermo.first().expect("thermo at step 0");
    let last = lammps.thermo.last().expect("thermo at the last step");
    assert_eq!((first.0, last.0), (0, STEPS));
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    println!(
        "{} points, {} springs, {STEPS} steps: position difference mean {:.2e} R, max {:.2e} R at \
         point {worst_at}; velocity max {:.2e} c; energy {:.17} (here) vs {:.17} (LAMMPS) at the \
         start, {:.17} vs {:.17} at the end (relative {:.2e}, {:.2e})",
        sys.len(),
        sys.springs(),
        sum / sys.len() as f64,
        worst,
        worst_v,
        e0,
        first.3,
        e1,
        last.3,
        rel(e0, first.3),
        rel(e1, last.3),
    );
    assert!(
        worst < POSITION_TOL,
        "positions differ by up to {worst:.3e} R (point {worst_at})"
    );
    assert!(
        rel(e0, first.3) < ENERGY_TOL,
        "start energy {e0} vs {}",
        first.3
    );
    assert!(
        rel(e1, last.3) < ENERGY_TOL,
        "end energy {e1} vs {}",
        last.3
    );
    // The run did something: the energy moved between kinetic and potential.
    assert!(
        last.1 > 1e-3 * last.3,
        "no potential energy after {STEPS} steps"
    );
}
