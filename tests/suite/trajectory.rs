//! The extended-XYZ trajectory, read back by a parser of its own: the frames come every `every`
//! steps and at the end, each with every point, and the positions, velocities and energies are
//! the run's bit for bit (checked against an independent integration of the same system). An
//! observed run gives the plain run's outcome, and a path that cannot be written gets one
//! sentence that says the write failed.

use crate::common;

use common::tiny;
use restitution::model::impact::{
    prepare, run_impact_observed, run_impact_with, ImpactError, ImpactOutcome, RunOptions,
};
use restitution::model::integrator::Scheme;
use restitution::model::observe::{Frame, Observer};
use restitution::model::params::ModelParams;
use restitution::model::system::System;
use restitution::record::trajectory::{TrajectoryWriter, PROPERTIES};
use restitution::record::{run_recorded, Recording};
use std::collections::HashMap;
use std::ops::ControlFlow;

/// One frame as read back.
struct ReadFrame {
    info: HashMap<String, String>,
    species: Vec<String>,
    body: Vec<String>,
    surface: Vec<u8>,
    /// x, y, z, vx, vy, vz of every point.
    columns: Vec<[f64; 6]>,
}

/// Splits an extxyz comment line into key=value pairs; values may be double-quoted.
fn parse_info(line: &str) -> HashMap<String, String> {
    let mut out = HashMap::new();
    let mut rest = line.trim();
    while !rest.is_empty() {
        let eq = rest.find('=').expect("key=value");
        let key = rest[..eq].to_string();
        rest = &rest[eq + 1..];
        let value;
        if let Some(r) = rest.strip_prefix('"') {
            let end = r.find('"').expect("closing quote");
            value = r[..end].to_string();
            rest = r[end + 1..].trim_start();
        } else {
            let end = rest.find(' ').unwrap_or(rest.len());
            value = rest[..end].to_string();
            rest = rest[end..].trim_start();
        }
        out.insert(key, value);
    }
    out
}

fn read_xyz(text: &str) -> Vec<ReadFrame> {
    let mut lines = text.lines();
    let mut frames = Vec::new();
    while let Some(count) = lines.next() {
        let n: usize = count.trim().parse().expect("a count line");
        let info = parse_info(lines.next().expect("a comment line"));
        let mut f = ReadFrame {
            info,
            species: Vec::new(),
            body: Vec::new(),
            surface: Vec::new(),
            columns: Vec::new(),
        };
        for _ in 0..n {
            let cols: Vec<&str> = lines.next().expect("a point line").split(' ').collect();
            assert_eq!(cols.len(), 9, "{cols:?}");
            f.species.push(cols[0].to_string());
            let mut v = [0.0; 6];
            for (k, c) in cols[1..7].iter().enumerate() {
                v[k] = c.parse().expect("a float");
            }
            f.columns.push(v);
            f.body.push(cols[7].to_string());
            f.surface.push(cols[8].parse().expect("0 or 1"));
        }
        frames.push(f);
    }
    frames
}

fn num(f: &ReadFrame, key: &str) -> f64 {
    f.info[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} is a number"))
}

/// Asserts that `f` holds the state of `sys` bit for bit.
fn assert_frame_is(f: &ReadFrame, sys: &mut System, step: u64, dt: f64) {
    assert_eq!(f.columns.len(), sys.len());
    for k in 0..sys.len() {
        let c = f.columns[k];
        let want = [sys.x[k], sys.y[k], 0.0, sys.vx[k], sys.vy[k], 0.0];
        for (a, b) in c.iter().zip(want) {
            assert_eq!(a.to_bits(), b.to_bits(), "step {step}, point {k}");
        }
    }
    assert_eq!(f.info["step"], step.to_string());
    assert_eq!(num(f, "Time").to_bits(), (step as f64 * dt).to_bits());
    let e = sys.energy();
    assert_eq!(num(f, "total_energy").to_bits(), e.total().to_bits());
    assert_eq!(
        num(f, "kinetic_energy").to_bits(),
        (e.disk_kinetic + e.wall_kinetic).to_bits()
    );
    assert_eq!(num(f, "contact_energy").to_bits(), e.contact.to_bits());
}

/// Same outcome except for the wall-clock time.
fn same(a: &ImpactOutcome, b: &ImpactOutcome) -> bool {
    let mut b = b.clone();
    b.wall_seconds = a.wall_seconds;
    *a == b
}

#[test]
fn a_recorded_trajectory_reads_back_as_the_run_bit_for_bit() {
    let params = tiny();
    let (psi, seed, every) = (1.0, 2, 250);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("impact.xyz");
    let recording = Recording {
        trajectory: Some(path.clone()),
        every,
        movie: None,
        trace: None,
    };
    let (outcome, _, recorded) =
        run_recorded(&params, psi, seed, RunOptions::default(), &recording).unwrap();
    let (plain, _) = run_impact_with(&params, psi, seed, RunOptions::default()).unwrap();
    assert!(same(&plain, &outcome), "recording changed the run");

    let frames = read_xyz(&std::fs::read_to_string(&path).unwrap());
    let steps = outcome.steps;
    let expected = (steps / every + 1) as usize + usize::from(!steps.is_multiple_of(every));
    assert_eq!(
        frames.len(),
        expected,
        "{steps} steps, a frame every {every}"
    );
    assert_eq!(recorded.trajectory_frames, Some(expected));

    // Points, bodies and surface flags, the same in every frame.
    let (lattice, mut sys) = prepare(&params, psi, seed).unwrap();
    let n_fixed = lattice.wall.fixed.iter().filter(|&&f| f).count();
    for f in &frames {
        assert_eq!(f.columns.len(), outcome.points);
        assert_eq!(f.info["Properties"], PROPERTIES);
        assert_eq!(f.info["pbc"], "F F F");
        assert_eq!(f.info["seed"], seed.to_string());
        let count = |name: &str| f.body.iter().filter(|b| *b == name).count();
        assert_eq!(count("disk"), params.disk_points);
        assert_eq!(count("fixed"), n_fixed);
        assert_eq!(count("wall"), params.wall_points - n_fixed);
        assert!(f.body[..params.disk_points].iter().all(|b| b == "disk"));
        let surface: usize = f.surface.iter().map(|&s| s as usize).sum();
        assert_eq!(
            surface,
            lattice.disk.surface.len() + lattice.wall.surface.len()
        );
        assert!(f
            .species
            .iter()
            .all(|s| ["H", "He", "Li"].contains(&s.as_str())));
        // The box encloses every point.
        let lat: Vec<f64> = f.info["Lattice"]
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        let origin: Vec<f64> = f.info["Origin"]
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(lat.len(), 9);
        for c in &f.columns {
            assert!(c[0] > origin[0] && c[0] < origin[0] + lat[0]);
            assert!(c[1] > origin[1] && c[1] < origin[1] + lat[4]);
        }
    }

    // An independent integration of the same system passes through every frame's state.
    let scheme = Scheme::for_params(&params);
    let dt = scheme.step_length(params.time_step);
    let mut step = 0;
    for f in &frames {
        let at: u64 = f.info["step"].parse().unwrap();
        while step < at {
            scheme.step(&mut sys, dt);
            step += 1;
        }
        assert_frame_is(f, &mut sys, at, dt);
    }
    assert_eq!(step, steps, "the last frame is the final state");
}

/// Stops the run at a given step.
struct StopAt(u64);

impl Observer for StopAt {
    fn wants(&self, step: u64) -> bool {
        step == self.0
    }

    fn observe(&mut self, _frame: &Frame) -> ControlFlow<()> {
        ControlFlow::Break(())
    }
}

/// Paper size, briefly: the run is stopped after 300 steps, the trajectory so far holds 4,800
/// points a frame and the run's states.
#[test]
fn a_paper_size_trajectory_has_4800_points_a_frame() {
    let params = ModelParams::default();
    let (psi, seed) = (1.0, 1);
    let (lattice, mut sys) = prepare(&params, psi, seed).unwrap();
    let mut observers = (
        TrajectoryWriter::new(
            Vec::new(),
            "memory".into(),
            100,
            &lattice,
            psi,
            seed,
            Scheme::for_params(&params).step_length(params.time_step),
        ),
        StopAt(300),
    );
    let run = run_impact_observed(&params, psi, seed, RunOptions::default(), &mut observers);
    assert!(
        matches!(run, Err(ImpactError::Stopped { step: 300, .. })),
        "{run:?}"
    );
    let bytes = observers.0.finish().unwrap();
    let frames = read_xyz(std::str::from_utf8(&bytes).unwrap());
    assert_eq!(frames.len(), 4, "steps 0, 100, 200, 300");
    let scheme = Scheme::for_params(&params);
    let dt = scheme.step_length(params.time_step);
    let mut step = 0;
    for f in &frames {
        assert_eq!(f.columns.len(), 4800);
        let at: u64 = f.info["step"].parse().unwrap();
        while step < at {
            scheme.step(&mut sys, dt);
            step += 1;
        }
        assert_frame_is(f, &mut sys, at, dt);
    }
}

#[test]
fn an_unwritable_trajectory_says_the_write_failed() {
    let out = common::assert_one_line_failure(
        &["impact", "--psi", "1", "--trajectory", "/no/such/dir/t.xyz"],
        "cannot write the trajectory /no/such/dir/t.xyz",
    );
    assert!(out.stdout.is_empty());
}

/// The trace of a recorded impact: a row every `every` steps, its forces integrate to the
/// impulse the run measured (the change of the disk's momentum), its last slip is the record's
/// v_t + ωR, and recording it leaves the run's bits alone.
#[test]
fn a_trace_integrates_to_the_impulse_and_ends_at_the_records_slip() {
    let params = tiny();
    let (psi, seed, every) = (1.0, 2, 50);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trace.csv");
    let recording = Recording {
        trace: Some(path.clone()),
        every,
        ..Recording::default()
    };
    let (outcome, _, recorded) =
        run_recorded(&params, psi, seed, RunOptions::default(), &recording).unwrap();
    let (plain, _) = run_impact_with(&params, psi, seed, RunOptions::default()).unwrap();
    assert!(same(&plain, &outcome), "the trace changed the run");
    let mut reader = csv::Reader::from_path(&path).unwrap();
    assert_eq!(
        reader.headers().unwrap().iter().collect::<Vec<_>>(),
        restitution::record::trace::TRACE_HEADER
    );
    let rows: Vec<Vec<f64>> = reader
        .records()
        .map(|r| r.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(Some(rows.len()), recorded.trace_rows);
    assert!(rows.len() > 10, "{} rows", rows.len());
    // Σ f Δt over the rows = M (v_final − v_initial), along t and along n.
    let (mut jt, mut jn) = (0.0, 0.0);
    for w in rows.windows(2) {
        let dt = w[1][0] - w[0][0];
        jt += w[1][1] * dt;
        jn += w[1][2] * dt;
    }
    let mass = params.disk_points as f64;
    let (dvt, dvn) = (
        outcome.v_final[0] - outcome.v_initial[0],
        outcome.v_final[1] - outcome.v_initial[1],
    );
    assert!(
        (jt - mass * dvt).abs() <= 1e-9 * (mass * dvt).abs().max(1.0),
        "{jt} vs {}",
        mass * dvt
    );
    assert!(
        (jn - mass * dvn).abs() <= 1e-9 * (mass * dvn).abs().max(1.0),
        "{jn} vs {}",
        mass * dvn
    );
    let slip = rows.last().unwrap()[3];
    assert!(
        (slip - (outcome.v_final[0] + outcome.omega)).abs() < 1e-12,
        "{slip}"
    );
}
