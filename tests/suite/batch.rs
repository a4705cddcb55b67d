//! The batch of `src/model/batch.rs` (the angles of one disk, one impact per SIMD lane) gives
//! every impact the bits it has alone: lane by lane, whatever the lane count, the integrator,
//! the step at which a lane ends or the way it ends (measured, captured, slid off, energy bound,
//! an invalid angle), and a lane that takes the next angle when its impact ends.

use crate::common;

use restitution::model::batch::{run_angles, LANE_CHOICES};
use restitution::model::impact::{run_impact, ImpactOutcome, RunEnd};
use restitution::model::params::{IntegratorKind, ModelParams};

/// An outcome with its timing removed: what two runs of one impact must agree on, bit for bit
/// (the JSON writes every float at round-trip precision).
fn bits(o: &ImpactOutcome) -> String {
    let mut o = o.clone();
    o.wall_seconds = 0.0;
    serde_json::to_string(&o).unwrap()
}

/// An end as text: the outcome's bits, or the failure's message (which names its step).
fn end_text(end: &Result<ImpactOutcome, String>) -> String {
    match end {
        Ok(o) => bits(o),
        Err(e) => format!("error: {e}"),
    }
}

/// Every angle of `psis` through [`run_angles`] with `lanes` lanes, in the angles' order.
fn batched(params: &ModelParams, seed: u64, psis: &[f64], lanes: usize) -> Vec<String> {
    let mut ends: Vec<Option<String>> = vec![None; psis.len()];
    let mut order = Vec::new();
    run_angles(params, seed, psis, lanes, |i, end: RunEnd, seconds| {
        assert!(seconds >= 0.0 && seconds.is_finite());
        assert!(ends[i].is_none(), "angle {i} ended twice");
        ends[i] = Some(end_text(&end.map(|(o, _)| o).map_err(|e| e.to_string())));
        order.push(i);
    });
    assert_eq!(order.len(), psis.len(), "every angle ends once");
    ends.into_iter().map(Option::unwrap).collect()
}

fn alone(params: &ModelParams, seed: u64, psis: &[f64]) -> Vec<String> {
    psis.iter()
        .map(|&p| end_text(&run_impact(params, p, seed).map_err(|e| e.to_string())))
        .collect()
}

fn assert_same(params: &ModelParams, seed: u64, psis: &[f64], lanes: &[usize]) -> Vec<String> {
    let reference = alone(params, seed, psis);
    for &l in lanes {
        let got = batched(params, seed, psis, l);
        for (k, (a, b)) in reference.iter().zip(&got).enumerate() {
            assert_eq!(
                a, b,
                "Ψ1 = {}, {l} lanes: batch differs from alone",
                psis[k]
            );
        }
    }
    reference
}

#[test]
fn every_lane_has_the_bits_of_its_impact_alone() {
    // Nine valid angles and an invalid one: lanes refill, end at different steps, and the
    // invalid angle is reported in its place.
    let psis = [0.0, 0.5, 1.0, 1.5, -1.0, 2.0, 0.25, 0.75, 1.25, 3.0];
    let ends = assert_same(&common::tiny(), 3, &psis, &LANE_CHOICES);
    assert!(ends[4].starts_with("error: "), "{}", ends[4]);
    let steps: std::collections::BTreeSet<&str> = ends
        .iter()
        .filter_map(|e| e.split("\"steps\":").nth(1))
        .map(|s| s.split(',').next().unwrap())
        .collect();
    assert!(steps.len() >= 5, "lanes end at different steps: {steps:?}");
}

#[test]
fn every_integrator_batches_with_the_same_bits() {
    for integrator in IntegratorKind::ALL {
        let params = ModelParams {
            integrator,
            ..common::tiny()
        };
        assert_same(&params, 2, &[0.0, 2.0, 5.0, 9.0, 1.0], &[4]);
    }
}

#[test]
fn failing_lanes_fail_at_the_step_they_fail_at_alone() {
    // Slid off: the tiny wall (4R) is too narrow for the thin angles' slide.
    let ends = assert_same(&common::tiny(), 4, &[0.0, 4.0, 0.5, 8.0, 10.0], &[4, 8]);
    assert!(ends.iter().any(|e| e.contains("slid")), "{ends:?}");
    assert!(ends.iter().any(|e| !e.starts_with("error")), "{ends:?}");
    // Captured: a max_time between the impacts' lengths, so the longer ones run out of time
    // while the others are measured.
    let params = ModelParams {
        max_time: 15.0,
        ..common::tiny()
    };
    let ends = assert_same(&params, 4, &[0.0, 1.0, 0.5, 1.5], &[4]);
    assert!(ends.iter().any(|e| e.contains("captured")), "{ends:?}");
    assert!(ends.iter().any(|e| !e.starts_with("error")), "{ends:?}");
    // The energy bound: tight enough that some impacts pass it and some do not.
    let params = ModelParams {
        energy_bound: 2e-6,
        time_step: 4e-3,
        ..common::tiny()
    };
    let ends = assert_same(&params, 4, &[0.0, 1.0, 3.0, 6.0, 10.0], &[4]);
    // (Lanes fail there at different steps, while the others run on until they slide off.)
    assert!(ends.iter().any(|e| e.contains("energy error")), "{ends:?}");
    assert!(ends.iter().any(|e| !e.contains("energy error")), "{ends:?}");
}

/// A sweep writes the same `results.csv`, byte for byte, whatever the lanes: one impact at a
/// time (the path before batches), or a disk's angles 2, 4 or 8 at a time.
#[test]
fn a_sweep_writes_the_same_table_whatever_the_lanes() {
    use restitution::ensemble::run::{sweep, SweepOptions};
    use restitution::ensemble::spec::RunSpec;
    let spec = RunSpec::new(
        common::tiny(),
        vec![0.0, 0.5, 1.0, 1.5, 2.0],
        3,
        7,
        None,
        None,
    )
    .unwrap();
    let root = tempfile::tempdir().unwrap();
    let table = |lanes: usize| {
        let dir = root.path().join(format!("lanes-{lanes}"));
        let options = SweepOptions {
            threads: Some(2),
            quiet: true,
            lanes,
            ..Default::default()
        };
        sweep(&spec, &dir, &options).unwrap();
        std::fs::read(dir.join(restitution::ensemble::RESULTS_FILE)).unwrap()
    };
    let one = table(1);
    for lanes in [2, 4, 8] {
        assert!(one == table(lanes), "results.csv differs at {lanes} lanes");
    }
}

/// At paper size (800/4000 points, the main sweep's model), a batch of four of disk 0's angles
/// (Ψ1 = 0, 3, 6.5, 10: lanes that end between 4050 and 8000 steps) gives the records that the
/// committed main run made one impact at a time, with an earlier version of the code.
#[test]
fn a_paper_size_batch_reproduces_the_committed_main_run() {
    use restitution::ensemble::records::{read_records, run_disk};
    use restitution::ensemble::spec::RunSpec;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("paper/results/main");
    let spec = RunSpec::load(&dir).unwrap();
    let committed = read_records(&dir, &spec).unwrap().records;
    let pairs: Vec<_> = [0.0, 3.0, 6.5, 10.0]
        .iter()
        .map(|&psi| {
            let k = spec.angles.iter().position(|&a| a == psi).unwrap();
            spec.pair(k * spec.disks)
        })
        .collect();
    assert!(pairs.iter().all(|p| p.disk == 0));
    let mut got = Vec::new();
    run_disk(&spec, &pairs, 4, |r| got.push(r));
    assert_eq!(got.len(), pairs.len());
    for r in &got {
        let old = committed.iter().find(|c| c.pair == r.pair).unwrap();
        assert!(r.is_ok(), "{r:?}");
        assert!(
            r.same_result(old),
            "pair {} (Ψ1 = {}) differs",
            r.pair,
            r.psi1
        );
    }
}
