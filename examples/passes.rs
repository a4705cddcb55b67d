use restitution::bench::lammps::network;
use restitution::model::integrator::Scheme;
use restitution::model::params::{IntegratorKind, ModelParams};
use std::time::Instant;
fn min_time(mut f: impl FnMut(), reps: usize) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        for _ in 0..20 {
            f();
        }
        best = best.min(t.elapsed().as_secs_f64() / 20.0);
    }
    best * 1e6
}
fn main() {
    let p = ModelParams::default();
    let mut sys = network(&p, 0.0, 1).unwrap();
    for k in 0..sys.len() {
        if sys.inv_mass[k] > 0.0 {
            sys.x[k] += 1e-3 * ((k * 7919) % 13) as f64 / 13.0;
        }
    }
    let (x, y) = (sys.x.clone(), sys.y.clone());
    let mut fx = vec![0.0; x.len()];
    let mut fy = fx.clone();
    let mut w = sys.wall_springs.clone();
    let mut d = sys.disk_springs.clone();
    let a = min_time(
        || {
            w.evaluate(&x, &y);
            d.evaluate(&x, &y);
        },
        300,
    );
    let b = min_time(
        || {
            w.for_each_point(|p, gx, gy| {
                fx[p] = gx;
                fy[p] = gy;
            });
            d.for_each_point(|p, gx, gy| {
                fx[p] = gx;
                fy[p] = gy;
            });
        },
        300,
    );
    let c = min_time(|| sys.compute_forces(), 300);
    let s = Scheme::new(IntegratorKind::Verlet);
    let mut s2 = sys.clone();
    let e = min_time(|| s.step(&mut s2, 1e-3), 300);
    println!(
        "overflow disk {} wall {} slots {} {}",
        sys.disk_springs.overflow_points(),
        sys.wall_springs.overflow_points(),
        sys.disk_springs.slots(),
        sys.wall_springs.slots()
    );
    println!("spring pass {a:.2} µs, point pass {b:.2} µs, compute_forces {c:.2} µs, verlet step {e:.2} µs");
}
#[allow(dead_code)]
fn stats() {}
