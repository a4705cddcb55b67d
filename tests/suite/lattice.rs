//! The random lattices: a proper triangulation of each body, reproducible from its seed.

use restitution::model::lattice::{Body, Lattice};
use restitution::model::params::{ModelParams, Placement};

fn small() -> ModelParams {
    ModelParams {
        disk_points: 200,
        wall_points: 1000,
        ..ModelParams::default()
    }
}

fn check_triangulation(name: &str, body: &Body) {
    let n = body.x.len();
    // No duplicate springs, none of zero length, every point connected.
    let mut pairs = body.springs.clone();
    pairs.sort_unstable();
    pairs.dedup();
    assert_eq!(pairs.len(), body.springs.len(), "{name}: duplicate springs");
    assert!(
        body.springs.iter().all(|s| s[0] != s[1]),
        "{name}: self spring"
    );
    let min_rest = body.rest.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        min_rest > 0.05 * body.spacing,
        "{name}: spring of length {min_rest}"
    );
    let mut degree = vec![0usize; n];
    for s in &body.springs {
        degree[s[0] as usize] += 1;
        degree[s[1] as usize] += 1;
    }
    assert!(
        degree.iter().all(|&d| d >= 2),
        "{name}: a point with fewer than 2 springs"
    );
    // Euler's formula for a triangulated simply connected region: V - E + F = 1 (F without the
    // outer face), and E = 3V - 3 - h with h points on the boundary.
    let (v, e, f) = (
        n as i64,
        body.springs.len() as i64,
        body.triangles.len() as i64,
    );
    assert_eq!(v - e + f, 1, "{name}: Euler characteristic");
    // Each interior edge borders two triangles, each boundary edge one: 3F = 2E - h.
    let h = 2 * e - 3 * f;
    assert_eq!(e, 3 * v - 3 - h, "{name}: E = 3V - 3 - h");
    // Every boundary point of the construction lies on the hull (no point left inside it).
    let on_boundary = (0..n)
        .filter(|&k| body.fixed[k] || body.surface.contains(&(k as u32)))
        .count() as i64;
    let expected = if name == "disk" {
        body.surface.len() as i64
    } else {
        on_boundary
    };
    assert_eq!(h, expected, "{name}: boundary edges");
}

#[test]
fn disk_and_wall_are_triangulations() {
    let lattice = Lattice::build(&small(), 7).unwrap();
    check_triangulation("disk", &lattice.disk);
    check_triangulation("wall", &lattice.wall);
    let s = lattice.disk.summary();
    assert_eq!(s.points, 200);
    assert!(s.smallest_angle_deg > 5.0, "sliver in the disk: {s:?}");
    // The lower half of the boundary carries the contact term.
    let b = lattice.disk.surface.len();
    let c = lattice.disk_contact.len();
    assert!(c.abs_diff(b / 2) <= 1, "{c} contact points of {b}");
}

#[test]
fn paper_size_lattice_has_the_papers_counts() {
    let lattice = Lattice::build(&ModelParams::default(), 1).unwrap();
    check_triangulation("disk", &lattice.disk);
    check_triangulation("wall", &lattice.wall);
    assert_eq!(lattice.disk.x.len(), 800);
    assert_eq!(lattice.wall.x.len(), 4000);
    let springs = lattice.disk.springs.len() + lattice.wall.springs.len();
    assert!((13_500..14_500).contains(&springs), "{springs} springs");
    // Side and bottom points of the wall are fixed, the top edge (but its corners) is free.
    let wall = &lattice.wall;
    let top_free = wall
        .surface
        .iter()
        .filter(|&&k| !wall.fixed[k as usize])
        .count();
    assert_eq!(top_free, wall.surface.len() - 2);
}

#[test]
fn same_seed_same_lattice_other_seed_other_lattice() {
    let p = small();
    let a = Lattice::build(&p, 3).unwrap();
    let b = Lattice::build(&p, 3).unwrap();
    let c = Lattice::build(&p, 4).unwrap();
    assert_eq!(a.disk.x, b.disk.x);
    assert_eq!(a.wall.y, b.wall.y);
    assert_eq!(a.disk.springs, b.disk.springs);
    assert_eq!(a.wall.rest, b.wall.rest);
    assert_ne!(a.disk.x, c.disk.x);
    assert_ne!(a.wall.x, c.wall.x);
}

#[test]
fn roughness_moves_only_the_surface_and_sets_rest_lengths() {
    let smooth = ModelParams {
        roughness: 0.0,
        ..small()
    };
    let l = Lattice::build(&smooth, 5).unwrap();
    // Without roughness the disk boundary lies on the unit circle, the wall top at y = 0.
    for &k in &l.disk.surface {
        let r = (l.disk.x[k as usize].powi(2) + l.disk.y[k as usize].powi(2)).sqrt();
        assert!((r - 1.0).abs() < 1e-12);
    }
    assert!(l.wall.surface.iter().all(|&k| l.wall.y[k as usize] == 0.0));
    let rough = Lattice::build(&small(), 5).unwrap();
    let radii: Vec<f64> = rough
        .disk
        .surface
        .iter()
        .map(|&k| {
            (rough.disk.x[k as usize].powi(2) + rough.disk.y[k as usize].powi(2)).sqrt() - 1.0
        })
        .collect();
    let sd = (radii.iter().map(|r| r * r).sum::<f64>() / radii.len() as f64).sqrt();
    assert!(
        (0.015..0.05).contains(&sd),
        "radial roughness sd {sd}, expected about 0.03"
    );
    // Springs start at rest: rest length equals the distance after roughening, as the spring
    // kernel computes it (exactly), and the correctly rounded distance to a few ulps.
    for (s, &[i, j]) in rough.wall.springs.iter().enumerate() {
        let (i, j) = (i as usize, j as usize);
        let (dx, dy) = (
            rough.wall.x[j] - rough.wall.x[i],
            rough.wall.y[j] - rough.wall.y[i],
        );
        assert_eq!(
            restitution::model::forces::spring_length(dx, dy),
            rough.wall.rest[s]
        );
        let d = (dx.powi(2) + dy.powi(2)).sqrt();
        assert!((d - rough.wall.rest[s]).abs() <= 4.0 * f64::EPSILON * d);
    }
}

#[test]
fn uniform_placement_gives_shorter_springs_than_sequential_addition() {
    let rsa = Lattice::build(&small(), 9).unwrap().disk.summary();
    let uni = Lattice::build(
        &ModelParams {
            placement: Placement::Uniform,
            ..small()
        },
        9,
    )
    .unwrap()
    .disk
    .summary();
    assert!(
        uni.min_rest_length < 0.5 * rsa.min_rest_length,
        "{uni:?} vs {rsa:?}"
    );
}
