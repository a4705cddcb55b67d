use restitution::impact::prepare;
use restitution::integrator::Scheme;
use restitution::params::{IntegratorKind, ModelParams};
use std::time::Instant;
fn main() {
    let params = ModelParams::default();
    let (_, mut sys) = prepare(&params, 3.0, 1).unwrap();
    let n = 3000;
    let t = Instant::now();
    for _ in 0..n { sys.compute_forces(); }
    let all = t.elapsed().as_secs_f64() / n as f64;
    let scheme = Scheme::new(IntegratorKind::ForestRuth);
    let t = Instant::now();
    for _ in 0..n/3 { scheme.step(&mut sys, 1e-3); }
    let st = t.elapsed().as_secs_f64() / (n/3) as f64;
    println!("eval {:.1} us = {:.0} M/s; FR step {:.1} us = {:.1} us/eval", all*1e6, sys.springs() as f64/all/1e6, st*1e6, st*1e6/3.0);
}
