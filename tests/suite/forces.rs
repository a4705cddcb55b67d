//! Forces are minus the gradient of the energy (eq. 2): springs and every contact form that
//! claims to be conservative, checked against central finite differences.

use proptest::prelude::*;
use restitution::model::forces::{Contact, SpringSet};
use restitution::model::params::ContactForm;

/// Central differences with step h have error O(h²·E''') plus round-off O(ε E / h); with
/// h = 1e-7 R and forces of order 1–10⁴ this bounds the relative mismatch well below 1e-5.
const FD_STEP: f64 = 1e-7;
const FD_RELATIVE_TOL: f64 = 1e-5;

fn assert_gradient(
    x: &[f64],
    y: &[f64],
    energy: &mut dyn FnMut(&[f64], &[f64]) -> f64,
    fx: &[f64],
    fy: &[f64],
) {
    let scale = fx.iter().chain(fy).fold(1e-3f64, |m, f| m.max(f.abs()));
    let (mut worst, mut worst_at) = (0.0f64, 0);
    for k in 0..x.len() {
        for axis in 0..2 {
            let (mut xp, mut yp) = (x.to_vec(), y.to_vec());
            let (mut xm, mut ym) = (x.to_vec(), y.to_vec());
            if axis == 0 {
                xp[k] += FD_STEP;
                xm[k] -= FD_STEP;
            } else {
                yp[k] += FD_STEP;
                ym[k] -= FD_STEP;
            }
            let fd = -(energy(&xp, &yp) - energy(&xm, &ym)) / (2.0 * FD_STEP);
            let f = if axis == 0 { fx[k] } else { fy[k] };
            let err = (fd - f).abs() / scale;
            if err > worst {
                worst = err;
                worst_at = k;
            }
        }
    }
    assert!(
        worst < FD_RELATIVE_TOL,
        "force differs from -dE/dr by {worst:.2e} (relative to the largest force {scale:.3e}) at point {worst_at}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// A small random network of nonlinear springs: F = -∇(k_a x²/2 + k_b x⁴/4).
    #[test]
    fn spring_forces_are_the_energy_gradient(
        coords in proptest::collection::vec(-1.0f64..1.0, 12),
        stretch in proptest::collection::vec(0.5f64..1.5, 6),
        ka in 0.1f64..1e4,
        cubic in 0.0f64..1.0,
    ) {
        let x: Vec<f64> = coords[..6].to_vec();
        let y: Vec<f64> = coords[6..].iter().map(|v| v + 3.0).collect();
        let pairs = [[0u32, 1], [1, 2], [2, 3], [3, 4], [4, 5], [0, 5]];
        let rest: Vec<f64> = pairs.iter().zip(&stretch).map(|(&[i, j], s)| {
            let (i, j) = (i as usize, j as usize);
            s * ((x[j] - x[i]).powi(2) + (y[j] - y[i]).powi(2)).sqrt()
        }).collect();
        prop_assume!(rest.iter().all(|&r| r > 1e-2));
        let mut set = SpringSet::new(&pairs, &rest, 6, ka, ka * cubic);
        let (mut fx, mut fy) = (vec![0.0; 6], vec![0.0; 6]);
        set.add_forces(&x, &y, &mut fx, &mut fy);
        let probe = set.clone();
        assert_gradient(&x, &y, &mut |x, y| probe.energy(x, y), &fx, &fy);
    }

    /// Disk points over a jagged wall surface, with feet inside segments, near their ends and
    /// near valleys where several segments are close.
    #[test]
    fn contact_forces_are_the_energy_gradient(
        heights in proptest::collection::vec(-0.02f64..0.02, 7),
        px in proptest::collection::vec(-0.25f64..0.25, 3),
        py in proptest::collection::vec(0.01f64..0.06, 3),
        segment_sum in any::<bool>(),
    ) {
        // Points 0..3 are the disk's, 3..10 the wall surface, left to right, 0.1 R apart.
        let mut x: Vec<f64> = px.clone();
        let mut y: Vec<f64> = py.iter().enumerate().map(|(k, v)| v + heights[2 + k]).collect();
        for (k, h) in heights.iter().enumerate() {
            x.push(-0.3 + 0.1 * k as f64);
            y.push(*h);
        }
        let form = if segment_sum { ContactForm::SegmentSum } else { ContactForm::Gradient };
        let mut contact = Contact::new(vec![0, 1, 2], (3..10).collect(), 300.0, 150.0, 0.065, form, (-0.3, 0.3));
        let n = x.len();
        let (mut fx, mut fy) = (vec![0.0; n], vec![0.0; n]);
        let stats = contact.add_forces(&x, &y, &mut fx, &mut fy);
        prop_assume!(stats.points_in_contact > 0);
        // Away from the kinks of the nearest-segment distance the gradient is exact; skip
        // configurations within 1e-5 R of a tie between two segments (the kink itself).
        if !segment_sum {
            prop_assume!(!near_tie(&x, &y, 1e-5));
        }
        let mut probe = contact.clone();
        assert_gradient(&x, &y, &mut |x, y| probe.energy(x, y).energy, &fx, &fy);
        // Newton's third law: the contact forces sum to zero.
        prop_assert!(fx.iter().sum::<f64>().abs() < 1e-9 * (1.0 + fx.iter().map(|f| f.abs()).sum::<f64>()));
        prop_assert!(fy.iter().sum::<f64>().abs() < 1e-9 * (1.0 + fy.iter().map(|f| f.abs()).sum::<f64>()));
    }
}

/// Whether a disk point (0..3) is within `tol` of equidistant from its two nearest segments.
fn near_tie(x: &[f64], y: &[f64], tol: f64) -> bool {
    (0..3).any(|p| {
        let mut d: Vec<f64> = (3..9)
            .map(|a| {
                let b = a + 1;
                let (dx, dy) = (x[b] - x[a], y[b] - y[a]);
                let s = (((x[p] - x[a]) * dx + (y[p] - y[a]) * dy) / (dx * dx + dy * dy))
                    .clamp(0.0, 1.0);
                ((x[p] - x[a] - s * dx).powi(2) + (y[p] - y[a] - s * dy).powi(2)).sqrt()
            })
            .collect();
        d.sort_by(f64::total_cmp);
        (d[1] - d[0]).abs() < tol || (d[0] - 0.065).abs() < tol
    })
}

/// The cut at l_th: a point just inside feels the force, a point just outside feels nothing.
#[test]
fn contact_acts_only_within_the_cutoff() {
    let x = vec![0.0, -0.5, 0.5];
    for (height, expect) in [(0.0649, true), (0.0651, false)] {
        let y = vec![height, 0.0, 0.0];
        let mut c = Contact::new(
            vec![0],
            vec![1, 2],
            300.0,
            150.0,
            0.065,
            ContactForm::Gradient,
            (-0.5, 0.5),
        );
        let (mut fx, mut fy) = (vec![0.0; 3], vec![0.0; 3]);
        let stats = c.add_forces(&x, &y, &mut fx, &mut fy);
        assert_eq!(stats.points_in_contact > 0, expect, "height {height}");
        if expect {
            // a V0 e^{-a l} straight up, reaction shared equally by the segment's ends.
            let f = 300.0 * 150.0 * (-300.0 * height).exp();
            assert!((fy[0] - f).abs() < 1e-12 * f);
            assert!((fy[1] + f / 2.0).abs() < 1e-12 * f && (fy[2] + f / 2.0).abs() < 1e-12 * f);
        }
    }
}
