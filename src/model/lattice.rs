//! The random lattices of the disk and the wall (paper: "800 mass points at random in a disk",
//! "4000 mass points at random in a wall", joined by the Delaunay triangulation).
//!
//! Construction, for each body (MODEL.md §1):
//! 1. boundary points at the triangular spacing a = √(2A/(√3 N)) (A the body's area, N its point
//!    count): the disk's circle (random phase), the wall's four edges;
//! 2. interior points by random sequential addition with minimum distance
//!    `min_distance_factor` × a ([`Placement::RandomSequential`]) or uniformly
//!    ([`Placement::Uniform`]);
//! 3. Delaunay triangulation (crate `delaunator`) of the smooth body, degenerate (flat) triangles
//!    of collinear boundary points dropped; a spring on every edge;
//! 4. roughening: every disk boundary point moves radially, every free wall top point vertically,
//!    by a normal random number of standard deviation σ (paper: 0.03R);
//! 5. rest lengths are the distances after roughening, so both bodies start at rest.
//!
//! Lengths in R. The disk is centred at the origin; the wall occupies [-W/2, W/2] × [-H, 0] with
//! its sides and bottom fixed. Points are numbered in horizontal strips so that springs touch
//! nearby memory. Every random number comes from a ChaCha8 stream seeded by (seed, body), so a
//! seed gives the same lattice on every machine and thread count.

use crate::model::params::{ModelParams, Placement, RoughnessDirection};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::Serialize;
use std::f64::consts::PI;

/// Errors while building a lattice.
#[derive(Debug, thiserror::Error)]
pub enum LatticeError {
    #[error("random sequential addition jammed in the {body} after placing {placed} of {wanted} points; lower min_distance_factor")]
    Jammed {
        body: &'static str,
        placed: usize,
        wanted: usize,
    },
    #[error("the {body} has {points} points but needs at least {needed} interior points beyond its {boundary} boundary points")]
    TooFewPoints {
        body: &'static str,
        points: usize,
        boundary: usize,
        needed: usize,
    },
    #[error("the Delaunay triangulation of the {body} is degenerate ({reason})")]
    Degenerate { body: &'static str, reason: String },
}

/// One elastic body: points, springs on the Delaunay edges, and its ordered surface.
#[derive(Clone, Debug)]
pub struct Body {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Points held in place (wall sides and bottom).
    pub fixed: Vec<bool>,
    /// Spring end points, i < j, sorted.
    pub springs: Vec<[u32; 2]>,
    /// Rest length of each spring (after roughening).
    pub rest: Vec<f64>,
    /// Triangles of the triangulation (counter-clockwise in the smooth body).
    pub triangles: Vec<[u32; 3]>,
    /// Ordered surface: the disk's whole boundary counter-clockwise from angle 0, or the wall's
    /// top edge from left to right (fixed corners included).
    pub surface: Vec<u32>,
    /// Triangular spacing a used to place the points.
    pub spacing: f64,
    /// Triangles whose orientation the roughening flipped.
    pub inverted_triangles: usize,
}

/// Both bodies of one realisation, and the disk points that feel the wall.
#[derive(Clone, Debug)]
pub struct Lattice {
    pub disk: Body,
    pub wall: Body,
    /// Disk boundary points on the lower half (y < 0 before roughening), ordered by angle:
    /// the points that carry the contact term of eq. (2).
    pub disk_contact: Vec<u32>,
}

/// A short description of a body, for reports and tests.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct BodySummary {
    pub points: usize,
    pub springs: usize,
    pub triangles: usize,
    pub surface_points: usize,
    pub fixed_points: usize,
    pub mean_rest_length: f64,
    pub min_rest_length: f64,
    pub smallest_angle_deg: f64,
    pub inverted_triangles: usize,
}

const DISK_STREAM: u64 = 0;
const WALL_STREAM: u64 = 1;

/// The random stream of one body of realisation `seed`.
pub fn body_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// Triangular-lattice spacing that puts `n` points on area `area`.
pub fn triangular_spacing(area: f64, n: usize) -> f64 {
    (2.0 * area / (3f64.sqrt() * n as f64)).sqrt()
}

impl Lattice {
    /// Builds the disk and the wall of realisation `seed`.
    pub fn build(params: &ModelParams, seed: u64) -> Result<Self, LatticeError> {
        let mut disk_rng = body_rng(seed, DISK_STREAM);
        let (disk, disk_contact) = build_disk(params, &mut disk_rng)?;
        let mut wall_rng = body_rng(seed, WALL_STREAM);
        let wall = build_wall(params, &mut wall_rng)?;
        Ok(Self {
            disk,
            wall,
            disk_contact,
        })
    }

    /// The mirror image x → −x of both bodies (disk about its own origin, wall about x = 0):
    /// the same springs and rest lengths, the surfaces re-ordered (the wall's left to right,
    /// the disk's counter-clockwise from angle π), the triangles re-oriented counter-clockwise. A law of the model must hold for both images.
    pub fn mirrored(&self) -> Lattice {
        let flip = |b: &Body| Body {
            x: b.x.iter().map(|v| -v).collect(),
            triangles: b.triangles.iter().map(|&[i, j, k]| [i, k, j]).collect(),
            ..b.clone()
        };
        let mut wall = flip(&self.wall);
        wall.surface.reverse();
        let mut disk = flip(&self.disk);
        disk.surface.reverse();
        let mut disk_contact = self.disk_contact.clone();
        disk_contact.reverse();
        Lattice {
            disk,
            wall,
            disk_contact,
        }
    }
}

impl Body {
    /// Mean rest length l̄ of the springs.
    pub fn mean_rest_length(&self) -> f64 {
        self.rest.iter().sum::<f64>() / self.rest.len() as f64
    }

    /// Points, springs, rest lengths and triangle quality.
    pub fn summary(&self) -> BodySummary {
        let mut smallest = f64::INFINITY;
        for t in &self.triangles {
            let p: Vec<(f64, f64)> = t
                .iter()
                .map(|&k| (self.x[k as usize], self.y[k as usize]))
                .collect();
            for c in 0..3 {
                let (a, b, o) = (p[(c + 1) % 3], p[(c + 2) % 3], p[c]);
                let (ux, uy, vx, vy) = (a.0 - o.0, a.1 - o.1, b.0 - o.0, b.1 - o.1);
                let cos =
                    (ux * vx + uy * vy) / ((ux * ux + uy * uy).sqrt() * (vx * vx + vy * vy).sqrt());
                smallest = smallest.min(cos.clamp(-1.0, 1.0).acos());
            }
        }
        BodySummary {
            points: self.x.len(),
            springs: self.springs.len(),
            triangles: self.triangles.len(),
            surface_points: self.surface.len(),
            fixed_points: self.fixed.iter().filter(|&&f| f).count(),
            mean_rest_length: self.mean_rest_length(),
            min_rest_length: self.rest.iter().cloned().fold(f64::INFINITY, f64::min),
            smallest_angle_deg: smallest.to_degrees(),
            inverted_triangles: self.inverted_triangles,
        }
    }
}

/// What a point is before renumbering.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    Interior,
    /// Position along the ordered surface.
    Surface(usize),
    Fixed,
    /// Fixed and also on the ordered surface (the wall's top corners).
    FixedSurface(usize),
}

/// Random sequential addition (or uniform placement) of `wanted` interior points, tested against
/// `existing`; `sample` draws a candidate inside the body.
fn place_interior(
    params: &ModelParams,
    body: &'static str,
    spacing: f64,
    existing: &[(f64, f64)],
    wanted: usize,
    rng: &mut ChaCha8Rng,
    mut sample: impl FnMut(&mut ChaCha8Rng) -> (f64, f64),
) -> Result<Vec<(f64, f64)>, LatticeError> {
    let min_dist = match params.placement {
        Placement::RandomSequential => params.min_distance_factor * spacing,
        // Uniform points only avoid coincidences, which would break the triangulation.
        Placement::Uniform => 1e-6 * spacing,
    };
    let (mut xmin, mut ymin, mut xmax, mut ymax) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for &(x, y) in existing {
        xmin = xmin.min(x);
        ymin = ymin.min(y);
        xmax = xmax.max(x);
        ymax = ymax.max(y);
    }
    let cell = min_dist.max(spacing * 0.5);
    let nx = ((xmax - xmin) / cell).ceil() as usize + 1;
    let ny = ((ymax - ymin) / cell).ceil() as usize + 1;
    let mut grid: Vec<Vec<(f64, f64)>> = vec![Vec::new(); nx * ny];
    let cell_of = |x: f64, y: f64| -> (usize, usize) {
        (
            (((x - xmin) / cell).floor().max(0.0) as usize).min(nx - 1),
            (((y - ymin) / cell).floor().max(0.0) as usize).min(ny - 1),
        )
    };
    for &(x, y) in existing {
        let (cx, cy) = cell_of(x, y);
        grid[cy * nx + cx].push((x, y));
    }
    let reach = (min_dist / cell).ceil() as usize;
    let max_attempts = 5000 * wanted.max(1) + 100_000;
    let mut placed = Vec::with_capacity(wanted);
    let mut attempts = 0;
    let d2 = min_dist * min_dist;
    while placed.len() < wanted {
        attempts += 1;
        if attempts > max_attempts {
            return Err(LatticeError::Jammed {
                body,
                placed: placed.len(),
                wanted,
            });
        }
        let (x, y) = sample(rng);
        let (cx, cy) = cell_of(x, y);
        let mut ok = true;
        'scan: for gy in cy.saturating_sub(reach)..=(cy + reach).min(ny - 1) {
            for gx in cx.saturating_sub(reach)..=(cx + reach).min(nx - 1) {
                for &(px, py) in &grid[gy * nx + gx] {
                    if (px - x) * (px - x) + (py - y) * (py - y) < d2 {
                        ok = false;
                        break 'scan;
                    }
                }
            }
        }
        if ok {
            grid[cy * nx + cx].push((x, y));
            placed.push((x, y));
        }
    }
    Ok(placed)
}

fn build_disk(
    params: &ModelParams,
    rng: &mut ChaCha8Rng,
) -> Result<(Body, Vec<u32>), LatticeError> {
    let n = params.disk_points;
    let spacing = triangular_spacing(PI, n);
    let n_boundary = ((2.0 * PI / spacing).round() as usize).max(8);
    if n < n_boundary + 4 {
        return Err(LatticeError::TooFewPoints {
            body: "disk",
            points: n,
            boundary: n_boundary,
            needed: 4,
        });
    }
    let phase: f64 = rng.random::<f64>() * 2.0 * PI / n_boundary as f64;
    let mut pts = Vec::with_capacity(n);
    let mut roles = Vec::with_capacity(n);
    for k in 0..n_boundary {
        let phi = phase + 2.0 * PI * k as f64 / n_boundary as f64;
        pts.push((phi.cos(), phi.sin()));
        roles.push(Role::Surface(k));
    }
    let interior = place_interior(params, "disk", spacing, &pts, n - n_boundary, rng, |r| {
        loop {
            let x = 2.0 * r.random::<f64>() - 1.0;
            let y = 2.0 * r.random::<f64>() - 1.0;
            if x * x + y * y < 1.0 {
                break (x, y);
            }
        }
    })?;
    roles.extend(std::iter::repeat_n(Role::Interior, interior.len()));
    pts.extend(interior);
    let mut body = assemble("disk", pts, roles, n_boundary, spacing)?;
    // Lower half, chosen once on the smooth disk, in order of angle.
    let contact: Vec<u32> = body
        .surface
        .iter()
        .copied()
        .filter(|&k| body.y[k as usize] < 0.0)
        .collect();
    let normal = Normal::new(0.0, params.roughness.max(0.0)).expect("finite roughness");
    for &k in &body.surface {
        let k = k as usize;
        match params.roughness_direction {
            RoughnessDirection::Normal => {
                let dr = normal.sample(rng);
                let r = (body.x[k] * body.x[k] + body.y[k] * body.y[k]).sqrt();
                body.x[k] *= 1.0 + dr / r;
                body.y[k] *= 1.0 + dr / r;
            }
            RoughnessDirection::Isotropic => {
                body.x[k] += normal.sample(rng);
                body.y[k] += normal.sample(rng);
            }
        }
    }
    finish(&mut body);
    Ok((body, contact))
}

fn build_wall(params: &ModelParams, rng: &mut ChaCha8Rng) -> Result<Body, LatticeError> {
    let mut body = rectangle_points(
        params,
        "wall",
        params.wall_width,
        params.wall_height,
        params.wall_points,
        true,
        rng,
    )?;
    let normal = Normal::new(0.0, params.roughness.max(0.0)).expect("finite roughness");
    for &k in &body.surface {
        let k = k as usize;
        if body.fixed[k] {
            continue;
        }
        match params.roughness_direction {
            RoughnessDirection::Isotropic => body.x[k] += normal.sample(rng),
            RoughnessDirection::Normal => {}
        }
        body.y[k] += normal.sample(rng);
    }
    finish(&mut body);
    Ok(body)
}

/// A smooth rectangle [-w/2, w/2] × [-h, 0] of `points` points placed like the wall (same
/// boundary spacing, same placement rule), with no fixed points and no roughness: the specimen
/// for measuring the elastic constants (paper: "stretch the rectangle of random lattice").
/// Its `surface` is the top edge, left to right; boundary points lie exactly on the edges.
pub fn rectangle(
    params: &ModelParams,
    width: f64,
    height: f64,
    points: usize,
    seed: u64,
) -> Result<Body, LatticeError> {
    let mut rng = body_rng(seed, RECTANGLE_STREAM);
    let mut body = rectangle_points(params, "rectangle", width, height, points, false, &mut rng)?;
    finish(&mut body);
    Ok(body)
}

const RECTANGLE_STREAM: u64 = 2;

fn rectangle_points(
    params: &ModelParams,
    name: &'static str,
    w: f64,
    h: f64,
    n: usize,
    fix_sides_and_bottom: bool,
    rng: &mut ChaCha8Rng,
) -> Result<Body, LatticeError> {
    let spacing = triangular_spacing(w * h, n);
    let nx = ((w / spacing).round() as usize).max(2);
    let ny = ((h / spacing).round() as usize).max(2);
    let n_boundary = 2 * nx + 2 * ny;
    if n < n_boundary + 4 {
        return Err(LatticeError::TooFewPoints {
            body: name,
            points: n,
            boundary: n_boundary,
            needed: 4,
        });
    }
    let (fixed, fixed_surface) = if fix_sides_and_bottom {
        (Role::Fixed, Role::FixedSurface as fn(usize) -> Role)
    } else {
        (Role::Interior, Role::Surface as fn(usize) -> Role)
    };
    let mut pts = Vec::with_capacity(n);
    let mut roles = Vec::with_capacity(n);
    // Top edge, left to right, corners included: the surface.
    for k in 0..=nx {
        pts.push((-w / 2.0 + w * k as f64 / nx as f64, 0.0));
        let corner = k == 0 || k == nx;
        roles.push(if corner {
            fixed_surface(k)
        } else {
            Role::Surface(k)
        });
    }
    // Bottom edge, corners included; both sides without the corners.
    for k in 0..=nx {
        pts.push((-w / 2.0 + w * k as f64 / nx as f64, -h));
        roles.push(fixed);
    }
    for k in 1..ny {
        let y = -h * k as f64 / ny as f64;
        pts.push((-w / 2.0, y));
        pts.push((w / 2.0, y));
        roles.push(fixed);
        roles.push(fixed);
    }
    let interior = place_interior(params, name, spacing, &pts, n - pts.len(), rng, |r| {
        (w * (r.random::<f64>() - 0.5), -h * r.random::<f64>())
    })?;
    roles.extend(std::iter::repeat_n(Role::Interior, interior.len()));
    pts.extend(interior);
    assemble(name, pts, roles, nx + 1, spacing)
}

/// Renumbers the points in horizontal strips, triangulates, and records springs and surface.
fn assemble(
    name: &'static str,
    pts: Vec<(f64, f64)>,
    roles: Vec<Role>,
    surface_len: usize,
    spacing: f64,
) -> Result<Body, LatticeError> {
    let strip = 4.0 * spacing;
    let mut order: Vec<usize> = (0..pts.len()).collect();
    let key = |k: usize| ((pts[k].1 / strip).floor() as i64, pts[k].0);
    order.sort_by(|&a, &b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    });
    let x: Vec<f64> = order.iter().map(|&k| pts[k].0).collect();
    let y: Vec<f64> = order.iter().map(|&k| pts[k].1).collect();
    let mut fixed = vec![false; pts.len()];
    let mut surface = vec![u32::MAX; surface_len];
    for (new, &old) in order.iter().enumerate() {
        match roles[old] {
            Role::Interior => {}
            Role::Surface(s) => surface[s] = new as u32,
            Role::Fixed => fixed[new] = true,
            Role::FixedSurface(s) => {
                fixed[new] = true;
                surface[s] = new as u32;
            }
        }
    }
    let points: Vec<delaunator::Point> = x
        .iter()
        .zip(&y)
        .map(|(&x, &y)| delaunator::Point { x, y })
        .collect();
    let tri = delaunator::triangulate(&points);
    if tri.triangles.is_empty() {
        return Err(LatticeError::Degenerate {
            body: name,
            reason: "no triangles".into(),
        });
    }
    // Drop flat triangles (collinear boundary points): they would add springs across a point.
    let flat = 1e-9 * spacing * spacing;
    let mut triangles = Vec::with_capacity(tri.triangles.len() / 3);
    for t in tri.triangles.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]];
        let area2 = (x[b] - x[a]) * (y[c] - y[a]) - (x[c] - x[a]) * (y[b] - y[a]);
        if area2.abs() > flat {
            // delaunator gives clockwise triangles in a y-up frame; store counter-clockwise.
            let t = if area2 > 0.0 { [a, b, c] } else { [a, c, b] };
            triangles.push(t.map(|k| k as u32));
        }
    }
    let mut springs: Vec<[u32; 2]> = triangles
        .iter()
        .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
        .map(|[a, b]| [a.min(b), a.max(b)])
        .collect();
    springs.sort_unstable();
    springs.dedup();
    let mut connected = vec![false; x.len()];
    for s in &springs {
        connected[s[0] as usize] = true;
        connected[s[1] as usize] = true;
    }
    if let Some(k) = connected.iter().position(|c| !c) {
        return Err(LatticeError::Degenerate {
            body: name,
            reason: format!("point {k} has no spring"),
        });
    }
    Ok(Body {
        x,
        y,
        fixed,
        springs,
        rest: Vec::new(),
        triangles,
        surface,
        spacing,
        inverted_triangles: 0,
    })
}

/// Rest lengths from the (roughened) positions, in the spring kernel's own arithmetic
/// ([`crate::model::forces::spring_length`]) so that a spring at rest feels exactly no force, and
/// the count of flipped triangles.
fn finish(body: &mut Body) {
    body.rest = body
        .springs
        .iter()
        .map(|&[i, j]| {
            let (i, j) = (i as usize, j as usize);
            crate::model::forces::spring_length(body.x[j] - body.x[i], body.y[j] - body.y[i])
        })
        .collect();
    body.inverted_triangles = body
        .triangles
        .iter()
        .filter(|t| {
            let [a, b, c] = t.map(|k| k as usize);
            let (x, y) = (&body.x, &body.y);
            (x[b] - x[a]) * (y[c] - y[a]) - (x[c] - x[a]) * (y[b] - y[a]) <= 0.0
        })
        .count();
}
