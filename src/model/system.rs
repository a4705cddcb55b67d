//! The state of disk and wall together: positions, velocities and forces of every point
//! (struct-of-arrays, disk points first), the two spring sets and the contact.
//!
//! Every point has mass m = 1. Fixed wall points have inverse mass 0 and zero velocity, so the
//! integrator's plain loops leave them where they are. Spring constants follow the units reading
//! of [`ModelParams::disk_spring_constant`]; k_b = k_a × `cubic_factor`/R² (eq. 2).

use crate::model::forces::{Contact, ContactStats, SpringSet};
use crate::model::lattice::Lattice;
use crate::model::params::ModelParams;
use serde::Serialize;

/// Disk and wall, ready to integrate.
#[derive(Clone, Debug)]
pub struct System {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub fx: Vec<f64>,
    pub fy: Vec<f64>,
    /// 1/m: 1 for free points, 0 for fixed ones.
    pub inv_mass: Vec<f64>,
    /// Points 0..n_disk are the disk's.
    pub n_disk: usize,
    pub disk_springs: SpringSet,
    pub wall_springs: SpringSet,
    pub contact: Contact,
    /// Whether (fx, fy) belong to the current positions.
    pub forces_current: bool,
    /// Force evaluations so far.
    pub force_evaluations: u64,
    /// What the last force evaluation found at the contact.
    pub last_contact: ContactStats,
}

/// The parts of the total energy (m c²).
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Energy {
    pub disk_kinetic: f64,
    pub wall_kinetic: f64,
    pub disk_springs: f64,
    pub wall_springs: f64,
    pub contact: f64,
}

impl Energy {
    pub fn total(&self) -> f64 {
        self.disk_kinetic + self.wall_kinetic + self.disk_springs + self.wall_springs + self.contact
    }
}

/// Rigid-body view of the disk: centre of mass, its velocity, and the spin about it.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct DiskMotion {
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    /// Spin ω = L/I about the centre of mass, counter-clockwise positive (c/R).
    pub omega: f64,
    /// Moment of inertia about the centre of mass (m R²).
    pub inertia: f64,
    /// Total mass M (m).
    pub mass: f64,
    /// M V²/2.
    pub translational: f64,
    /// I ω²/2.
    pub rotational: f64,
}

impl System {
    /// Places the disk of `lattice` with its centre at `centre` and velocity `velocity`; the
    /// wall stays where the lattice put it, at rest.
    pub fn new(
        lattice: &Lattice,
        params: &ModelParams,
        centre: (f64, f64),
        velocity: (f64, f64),
    ) -> Self {
        let (disk, wall) = (&lattice.disk, &lattice.wall);
        let nd = disk.x.len();
        let n = nd + wall.x.len();
        let mut x = Vec::with_capacity(n);
        let mut y = Vec::with_capacity(n);
        x.extend(disk.x.iter().map(|v| v + centre.0));
        y.extend(disk.y.iter().map(|v| v + centre.1));
        x.extend(&wall.x);
        y.extend(&wall.y);
        let mut vx = vec![0.0; n];
        let mut vy = vec![0.0; n];
        vx[..nd].iter_mut().for_each(|v| *v = velocity.0);
        vy[..nd].iter_mut().for_each(|v| *v = velocity.1);
        let mut inv_mass = vec![1.0; n];
        for (k, &f) in wall.fixed.iter().enumerate() {
            if f {
                inv_mass[nd + k] = 0.0;
            }
        }
        let (ld, lw) = (disk.mean_rest_length(), wall.mean_rest_length());
        let (kd, kw) = params.spring_constants(ld, lw);
        let disk_springs =
            SpringSet::new(&disk.springs, &disk.rest, n, kd, kd * params.cubic_factor);
        let offset = nd as u32;
        let wall_pairs: Vec<[u32; 2]> = wall
            .springs
            .iter()
            .map(|&[i, j]| [i + offset, j + offset])
            .collect();
        let wall_springs = SpringSet::new(&wall_pairs, &wall.rest, n, kw, kw * params.cubic_factor);
        let a = params.contact_decay;
        let contact = Contact::new(
            lattice.disk_contact.clone(),
            wall.surface.iter().map(|&k| k + offset).collect(),
            a,
            params.contact_strength * a,
            params.cutoff_factor * ld,
            params.contact_form,
            (-params.wall_width / 2.0, params.wall_width / 2.0),
        );
        Self {
            x,
            y,
            vx,
            vy,
            fx: vec![0.0; n],
            fy: vec![0.0; n],
            inv_mass,
            n_disk: nd,
            disk_springs,
            wall_springs,
            contact,
            forces_current: false,
            force_evaluations: 0,
            last_contact: ContactStats::default(),
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Springs of both bodies.
    pub fn springs(&self) -> usize {
        self.disk_springs.len() + self.wall_springs.len()
    }

    /// Evaluates all forces at the current positions into (fx, fy).
    pub fn compute_forces(&mut self) {
        self.fx.iter_mut().for_each(|f| *f = 0.0);
        self.fy.iter_mut().for_each(|f| *f = 0.0);
        self.disk_springs
            .add_forces(&self.x, &self.y, &mut self.fx, &mut self.fy);
        self.wall_springs
            .add_forces(&self.x, &self.y, &mut self.fx, &mut self.fy);
        self.last_contact = self
            .contact
            .add_forces(&self.x, &self.y, &mut self.fx, &mut self.fy);
        self.forces_current = true;
        self.force_evaluations += 1;
    }

    /// The parts of the total energy at the current state.
    pub fn energy(&mut self) -> Energy {
        let nd = self.n_disk;
        let ke = |vx: &[f64], vy: &[f64]| -> f64 {
            0.5 * vx.iter().zip(vy).map(|(a, b)| a * a + b * b).sum::<f64>()
        };
        Energy {
            disk_kinetic: ke(&self.vx[..nd], &self.vy[..nd]),
            wall_kinetic: ke(&self.vx[nd..], &self.vy[nd..]),
            disk_springs: self.disk_springs.energy(&self.x, &self.y),
            wall_springs: self.wall_springs.energy(&self.x, &self.y),
            contact: self.contact.energy(&self.x, &self.y).energy,
        }
    }

    /// Centre of mass, velocity and spin of the disk.
    pub fn disk_motion(&self) -> DiskMotion {
        let nd = self.n_disk;
        let m = nd as f64;
        let cx = self.x[..nd].iter().sum::<f64>() / m;
        let cy = self.y[..nd].iter().sum::<f64>() / m;
        let vx = self.vx[..nd].iter().sum::<f64>() / m;
        let vy = self.vy[..nd].iter().sum::<f64>() / m;
        let (mut l, mut inertia) = (0.0, 0.0);
        for k in 0..nd {
            let (rx, ry) = (self.x[k] - cx, self.y[k] - cy);
            let (ux, uy) = (self.vx[k] - vx, self.vy[k] - vy);
            l += rx * uy - ry * ux;
            inertia += rx * rx + ry * ry;
        }
        let omega = l / inertia;
        DiskMotion {
            x: cx,
            y: cy,
            vx,
            vy,
            omega,
            inertia,
            mass: m,
            translational: 0.5 * m * (vx * vx + vy * vy),
            rotational: 0.5 * inertia * omega * omega,
        }
    }
}
