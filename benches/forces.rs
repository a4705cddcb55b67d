//! Throughput of the paper-size system: one force evaluation (springs and contact) and one
//! step of each scheme. Run: `cargo bench --bench forces`. In `paper_size`, springs per second =
//! springs / time; in `paper_size_per_dt`, elements are disk steps Δτ (one a step for
//! `forest-ruth`, M for `respa-forest-ruth`), so the rates of the two schemes compare directly.
//! In `paper_size_lanes`, a `respa-forest-ruth` step of one impact against a batch of 4 impacts
//! of the same lattice, one per SIMD lane (`restitution::model::batch`); elements are impact
//! steps, so the two rates compare per core.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use restitution::model::batch::Batch;
use restitution::model::impact::prepare;
use restitution::model::integrator::Scheme;
use restitution::model::params::{IntegratorKind, ModelParams, UnitsReading};
use std::hint::black_box;

fn paper_system() -> restitution::model::system::System {
    let params = ModelParams {
        reading: UnitsReading::WallSound,
        ..ModelParams::default()
    };
    let (_, mut sys) = prepare(&params, 3.0, 1).expect("paper-size system");
    // Deform the lattice a little so the springs are not all at rest.
    for k in 0..sys.len() {
        if sys.inv_mass[k] > 0.0 {
            sys.x[k] += 1e-3 * ((k * 7919) % 13) as f64 / 13.0;
            sys.y[k] -= 1e-3 * ((k * 104729) % 17) as f64 / 17.0;
        }
    }
    sys
}

fn bench_forces(c: &mut Criterion) {
    let mut sys = paper_system();
    let springs = sys.springs() as u64;
    let mut group = c.benchmark_group("paper_size");
    group.throughput(Throughput::Elements(springs));
    group.bench_function("force_evaluation", |b| {
        b.iter(|| {
            sys.compute_forces();
            black_box(sys.fx[0]);
        })
    });
    for kind in [IntegratorKind::ForestRuth, IntegratorKind::Verlet] {
        let scheme = Scheme::new(kind);
        let mut s = paper_system();
        group.throughput(Throughput::Elements(
            springs * scheme.evaluations_per_step() as u64,
        ));
        group.bench_function(format!("step_{kind:?}"), |b| {
            b.iter(|| {
                scheme.step(&mut s, 1e-4);
                black_box(s.x[0]);
            })
        });
    }
    group.finish();
    let mut group = c.benchmark_group("paper_size_per_dt");
    for kind in [IntegratorKind::ForestRuth, IntegratorKind::RespaForestRuth] {
        let scheme = Scheme::new(kind);
        let mut s = paper_system();
        let dt = scheme.step_length(1e-4);
        group.throughput(Throughput::Elements(scheme.substeps as u64));
        group.bench_function(format!("step_{kind:?}"), |b| {
            b.iter(|| {
                scheme.step(&mut s, dt);
                black_box(s.x[0]);
            })
        });
    }
    group.finish();
    let mut group = c.benchmark_group("paper_size_lanes");
    let scheme = Scheme::new(IntegratorKind::RespaForestRuth);
    let dt = scheme.step_length(1e-4);
    let mut one = paper_system();
    scheme.prologue(&mut one);
    let mut batch = Batch::<4>::new(&one).expect("the spring sets lie apart");
    for l in 0..4 {
        batch.load(l, one.clone());
    }
    group.throughput(Throughput::Elements(1));
    group.bench_function("one_impact", |b| {
        b.iter(|| {
            scheme.step(&mut one, dt);
            black_box(one.x[0]);
        })
    });
    group.throughput(Throughput::Elements(4));
    group.bench_function("batch_of_4", |b| {
        b.iter(|| {
            scheme.step(&mut batch, dt);
            black_box(batch.x[0][0]);
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    // No plots: they need system fonts, which a fresh machine may lack.
    config = Criterion::default().without_plots();
    targets = bench_forces
}
criterion_main!(benches);
