//! A golden digest of a short paper-size trajectory (800/4000 points, Ψ1 = 1, seed 1, 2000
//! steps of the fourth-order scheme, through the first contact): any change in the floating
//! point operations of the simulator changes it. Bitwise determinism is what lets every number in
//! the report be traced to a command; a deliberate change of the physics regenerates this
//! snapshot (`INSTA_UPDATE=always cargo test --test golden`) and the report.

use restitution::model::forces::use_kernel;
use restitution::model::impact::prepare;
use restitution::model::integrator::Scheme;
use restitution::model::params::{IntegratorKind, ModelParams};
use sha2::{Digest, Sha256};

#[test]
fn a_short_paper_size_trajectory_is_bitwise_reproducible() {
    let params = ModelParams::default();
    let (_, mut sys) = prepare(&params, 1.0, 1).unwrap();
    let scheme = Scheme::new(params.integrator);
    let mut contacts = 0;
    for _ in 0..2000 {
        scheme.step(&mut sys, params.time_step);
        contacts += sys.last_contact.points_in_contact;
    }
    assert!(contacts > 0, "the trajectory must reach the contact");
    let mut h = Sha256::new();
    for v in [&sys.x, &sys.y, &sys.vx, &sys.vy] {
        for x in v.iter() {
            h.update(x.to_bits().to_le_bytes());
        }
    }
    let digest: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    insta::with_settings!({snapshot_path => "../snapshots", prepend_module_to_snapshot => false}, {
        insta::assert_snapshot!("golden_trajectory_digest", digest);
    });
}

/// The vectorised spring kernel (AVX-512 or AVX2, chosen at run time) and the portable one give
/// the same bits, so results do not depend on the processor's vector width: both passes (the
/// spring pass and the point pass) on each body's springs, and whole steps, whose kick and drift
/// are fused into the point pass, through the first contact, on every copy this CPU runs.
#[test]
fn vector_and_portable_spring_kernels_agree_bit_for_bit() {
    let (_, sys) = prepare(&ModelParams::default(), 1.0, 2).unwrap();
    let (mut x, y) = (sys.x.clone(), sys.y.clone());
    for (k, v) in x.iter_mut().enumerate() {
        *v += 1e-3 * ((k * 7919) % 13) as f64 / 13.0;
    }
    let n = x.len();
    for set in [&sys.wall_springs, &sys.disk_springs] {
        let mut springs = set.clone();
        let (mut fa, mut ga) = (vec![0.0; n], vec![0.0; n]);
        let (mut fb, mut gb) = (vec![0.0; n], vec![0.0; n]);
        springs.add_forces(&x, &y, &mut fa, &mut ga);
        springs.add_forces_portable(&x, &y, &mut fb, &mut gb);
        assert!(fa.iter().zip(&fb).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(ga.iter().zip(&gb).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(fa.iter().any(|f| *f != 0.0));
    }

    // Whole steps on each copy: Verlet (a kick fused with the forces, then a kick-drift) and the
    // fourth-order default (kick-drift pairs fused with the forces).
    let params = ModelParams::default();
    let mut digests = Vec::new();
    for name in ["portable", "avx2", "avx512"] {
        if !use_kernel(Some(name)) {
            println!("{name}: not on this CPU, skipped");
            continue;
        }
        let (_, mut sys) = prepare(&params, 1.0, 1).unwrap();
        let mut contacts = 0;
        for kind in [IntegratorKind::Verlet, params.integrator] {
            let scheme = Scheme::new(kind);
            for _ in 0..1000 {
                scheme.step(&mut sys, params.time_step);
                contacts += sys.last_contact.points_in_contact;
            }
        }
        sys.compute_forces();
        assert!(contacts > 0, "the steps must reach the contact");
        let mut h = Sha256::new();
        for v in [&sys.x, &sys.y, &sys.vx, &sys.vy, &sys.fx, &sys.fy] {
            for x in v.iter() {
                h.update(x.to_bits().to_le_bytes());
            }
        }
        digests.push((name, h.finalize()));
    }
    use_kernel(None);
    assert!(!digests.is_empty());
    for (name, d) in &digests[1..] {
        assert_eq!(*d, digests[0].1, "{name} and portable differ");
    }
}
