//! Energy conservation and integrator order (claim C14): a symplectic scheme of order p keeps
//! |H - H0|/H0 = O(Δτ^p) with no secular drift on the smooth spring network, and the smooth
//! (segment-sum) contact keeps it at the level of the cutoff jumps.

use restitution::model::lattice::Lattice;
use restitution::model::params::{ContactForm, IntegratorKind, ModelParams, UnitsReading};
use restitution::validation::conservation::{
    disk_omega_max, drift_study, impact_energy, log_log_slope, order_study, Network, OrderSpec,
    TraceEnd,
};

/// Fourth-order slope band: the fit spans a factor 8 in Δτ in the asymptotic range.
const FOURTH_ORDER_BAND: f64 = 0.3;
/// Second-order slope band.
const SECOND_ORDER_BAND: f64 = 0.2;
/// Block-mean drift allowed, as a fraction of the largest error (bounded oscillation).
const DRIFT_BAND: f64 = 0.5;
/// Segment-sum contact: the cutoff jumps V0 e^{-a l_th} are ~1e-7 m c² per crossing against a
/// disk energy of order 1 m c²; 1e-5 leaves room for many crossings.
const SMOOTH_CONTACT_BOUND: f64 = 1e-5;

fn small(reading: UnitsReading) -> ModelParams {
    ModelParams {
        disk_points: 100,
        wall_points: 500,
        reading,
        ..ModelParams::default()
    }
}

fn spec(network: Network, integrator: IntegratorKind) -> OrderSpec {
    OrderSpec {
        network,
        integrator,
        largest_omega_dt: 0.4,
        halvings: 3,
        periods: 20.0,
        v_rms: 0.01,
        seed: 2,
    }
}

#[test]
fn energy_error_falls_as_the_fourth_power_of_the_step_for_forest_ruth_and_pefrl() {
    let mut slopes = Vec::new();
    for network in [Network::FreeDisk, Network::DiskAndWall] {
        for kind in [IntegratorKind::ForestRuth, IntegratorKind::Pefrl] {
            let r =
                order_study(&small(UnitsReading::WallSound), &spec(network, kind)).expect("runs");
            slopes.push(format!("{network:?} {kind:?}: {:.2}", r.slope));
            assert!(
                (r.slope - 4.0).abs() < FOURTH_ORDER_BAND,
                "{network:?} {kind:?}: slope {} errors {:?}",
                r.slope,
                r.max_errors
            );
        }
    }
    // Regression snapshot of the fitted orders, to 2 decimals (the fit's own spread is ~0.05).
    insta::with_settings!({snapshot_path => "../snapshots", prepend_module_to_snapshot => false}, {
        insta::assert_json_snapshot!("validation_orders_quick", slopes);
    });
}

#[test]
fn energy_error_falls_as_the_square_of_the_step_for_velocity_verlet() {
    for network in [Network::FreeDisk, Network::DiskAndWall] {
        let r = order_study(
            &small(UnitsReading::LatticeSound),
            &spec(network, IntegratorKind::Verlet),
        )
        .expect("runs");
        assert!(
            (r.slope - 2.0).abs() < SECOND_ORDER_BAND,
            "{network:?}: slope {} errors {:?}",
            r.slope,
            r.max_errors
        );
    }
}

#[test]
fn symplectic_integration_shows_no_secular_drift() {
    let p = ModelParams {
        disk_points: 40,
        reading: UnitsReading::WallSound,
        ..ModelParams::default()
    };
    let d =
        drift_study(&p, IntegratorKind::ForestRuth, 0.2, 100_000, 10, 5, 0.01, 3).expect("runs");
    assert!(
        d.drift_ratio.abs() < DRIFT_BAND,
        "block means {:?}, maxima {:?}",
        d.block_means,
        d.block_max
    );
}

#[test]
fn stiffest_mode_scales_as_the_square_root_of_the_spring_constant() {
    let ls = small(UnitsReading::LatticeSound);
    let ws = small(UnitsReading::WallSound);
    let lattice = Lattice::build(&ls, 1).expect("lattice");
    let (ld, lw) = (
        lattice.disk.mean_rest_length(),
        lattice.wall.mean_rest_length(),
    );
    let ratio = disk_omega_max(&lattice, &ws) / disk_omega_max(&lattice, &ls);
    let want = (ws.disk_spring_constant(ld, lw) / ls.disk_spring_constant(ld, lw)).sqrt();
    assert!((ratio / want - 1.0).abs() < 1e-9, "{ratio} vs {want}");
}

#[test]
fn smooth_segment_sum_contact_conserves_energy_through_an_impact() {
    let p = ModelParams {
        disk_points: 200,
        wall_points: 1000,
        reading: UnitsReading::WallSound,
        contact_form: ContactForm::SegmentSum,
        max_time: 40.0,
        ..ModelParams::default()
    };
    let r = impact_energy(&p, 0.0, 1, 50).expect("runs");
    assert_eq!(r.end, TraceEnd::Released);
    assert!(
        r.max_error < SMOOTH_CONTACT_BOUND,
        "max error {:.2e}",
        r.max_error
    );
    assert!(r.max_error_in_contact <= r.max_error);
}

#[test]
fn slope_fit_recovers_a_known_power() {
    let x = [1e-3, 5e-4, 2.5e-4, 1.25e-4];
    let y: Vec<f64> = x.iter().map(|v: &f64| 3.0 * v.powf(4.0)).collect();
    assert!((log_log_slope(&x, &y) - 4.0).abs() < 1e-12);
}
