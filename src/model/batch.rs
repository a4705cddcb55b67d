//! The angles of one disk integrated together, one impact per SIMD lane.
//!
//! Disk k has the same seed at every angle, so all its impacts share one lattice: the same
//! points, springs, rest lengths and contact points; only the start position and velocity
//! differ. A [`Batch`] of L impacts keeps every per-point quantity lane-minor (`[point][lane]`,
//! as `[f64; L]`), so the spring passes ([`LaneSprings`]) load contiguous lanes and do each
//! spring's arithmetic L times at once, which the compiler turns into vector instructions.
//!
//! Bits. Each lane does the operations of the single-impact path ([`System`]) in their order:
//! the same spring forces and sums, the same contact ([`crate::model::forces::Contact`],
//! evaluated per lane on the lane's coordinates), the same kicks and drifts, and the same
//! [`Scheme::step`] control flow (written once over [`Stepper`]). What stays per lane is the
//! contact, the watch over the run ([`Tracker`]: contact time, maximum compression, the energy
//! bound, release, failure) and the outcome. Lanes never interact. A lane joins after
//! [`Scheme::prologue`], so every lane takes the same branch of every step; when its impact
//! ends (measured or failed), it takes the disk's next angle.
//!
//! The batch is an explicit type, not a detail of the sweep, so that another backend (a GPU's
//! thread blocks) could take the same layout.

use crate::model::forces::lanes::LaneVisitor;
use crate::model::forces::{kernel, ContactStats, Kernel, Lane, LaneMut, LaneSprings};
use crate::model::impact::{place, run_impact, ImpactState, RunEnd, RunOptions, Tracker};
use crate::model::integrator::{Scheme, Stepper};
use crate::model::lattice::Lattice;
use crate::model::observe::NoObserver;
use crate::model::params::{validate_psi1, ModelParams};
use crate::model::system::System;
use std::ops::Range;
use std::time::Instant;

/// Points per block of [`Batch::drift_slow_points`] (4 arrays of 64 × L doubles: 8 KiB at L = 4).
const DRIFT_BLOCK: usize = 64;

/// Lanes a batch takes on this processor when none is asked for: 8 where the spring kernel runs
/// AVX-512 (eight doubles a register), else 4 (AVX2's four, and the portable build's).
pub fn auto_lanes() -> usize {
    match crate::model::forces::kernel_name() {
        "avx512" => 8,
        _ => 4,
    }
}

/// The lane counts a batch is compiled for (1 runs the single-impact path).
pub const LANE_CHOICES: [usize; 4] = [1, 2, 4, 8];

/// The two spring sets' point ranges, an empty one placed at the other's start, in order.
fn spring_ranges(sys: &System) -> (Range<usize>, Range<usize>) {
    let (mut a, mut b) = (
        sys.disk_springs.point_range(),
        sys.wall_springs.point_range(),
    );
    if a.is_empty() {
        a = b.start..b.start;
    } else if b.is_empty() {
        b = a.end..a.end;
    }
    if a.start <= b.start {
        (a, b)
    } else {
        (b, a)
    }
}

/// Whether the two spring sets touch disjoint points, as every system of [`System::new`] has
/// them (the batch's passes rely on it).
fn spring_sets_apart(sys: &System) -> bool {
    let (a, b) = spring_ranges(sys);
    a.end <= b.start
}

/// One lane's own part: its system (which owns the lane's contact and is the copy the watch
/// reads for its checks), and what the last contact evaluation found.
#[derive(Clone)]
struct LaneSlot {
    sys: System,
    active: bool,
    contact_dirty: bool,
    last_contact: ContactStats,
    /// The batch's force passes and the system's evaluations when the lane joined.
    passes_at_load: u64,
    evaluations_at_load: u64,
}

/// L impacts of one lattice, one per lane, stepped together.
#[derive(Clone)]
pub struct Batch<const L: usize> {
    pub x: Vec<[f64; L]>,
    pub y: Vec<[f64; L]>,
    pub vx: Vec<[f64; L]>,
    pub vy: Vec<[f64; L]>,
    pub fx: Vec<[f64; L]>,
    pub fy: Vec<[f64; L]>,
    slow_fx: Vec<[f64; L]>,
    slow_fy: Vec<[f64; L]>,
    contact_fx: Vec<[f64; L]>,
    contact_fy: Vec<[f64; L]>,
    /// 1/m, the same in every lane.
    inv_mass: Vec<f64>,
    n_disk: usize,
    disk: LaneSprings<L>,
    wall: LaneSprings<L>,
    /// Disk and wall spring ranges, an empty one placed at the other's start, in order.
    ranges: (Range<usize>, Range<usize>),
    surface_points: Vec<u32>,
    slow_points: Vec<Range<usize>>,
    forces_current: bool,
    split_forces: bool,
    /// Force passes (full or fast) so far, the same for every lane.
    passes: u64,
    lanes: Vec<LaneSlot>,
}

impl<const L: usize> Batch<L> {
    /// A batch whose every lane holds a copy of `sys` (inactive until [`Batch::load`]); `None`
    /// when the two spring sets' points overlap, a system [`System::new`] never builds.
    pub fn new(sys: &System) -> Option<Self> {
        if !spring_sets_apart(sys) {
            return None;
        }
        let (a, b) = spring_ranges(sys);
        let n = sys.len();
        let column = |v: &[f64]| v.iter().map(|&e| [e; L]).collect::<Vec<_>>();
        let zero = vec![[0.0; L]; n];
        let lanes = (0..L)
            .map(|_| LaneSlot {
                sys: sys.clone(),
                active: false,
                contact_dirty: false,
                last_contact: ContactStats::default(),
                passes_at_load: 0,
                evaluations_at_load: 0,
            })
            .collect();
        Some(Self {
            x: column(&sys.x),
            y: column(&sys.y),
            vx: column(&sys.vx),
            vy: column(&sys.vy),
            fx: zero.clone(),
            fy: zero.clone(),
            slow_fx: zero.clone(),
            slow_fy: zero.clone(),
            contact_fx: zero.clone(),
            contact_fy: zero,
            inv_mass: sys.inv_mass.clone(),
            n_disk: sys.n_disk,
            disk: LaneSprings::new(&sys.disk_springs),
            wall: LaneSprings::new(&sys.wall_springs),
            ranges: (a, b),
            surface_points: sys.surface_points.clone(),
            slow_points: sys.slow_points.clone(),
            forces_current: false,
            split_forces: false,
            passes: 0,
            lanes,
        })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Whether lane `l` holds a running impact.
    pub fn is_active(&self, l: usize) -> bool {
        self.lanes[l].active
    }

    /// Puts `sys` (a system of the batch's lattice, after [`Scheme::prologue`]) into lane `l`.
    /// Its flags must be those of the batch's other running lanes (they are, after the
    /// prologue and after each step); the first lane loaded sets them.
    pub fn load(&mut self, l: usize, sys: System) {
        assert_eq!(sys.len(), self.len(), "a lane of the batch's lattice");
        if self.lanes.iter().any(|s| s.active) {
            assert!(
                sys.forces_current == self.forces_current && sys.split_forces == self.split_forces,
                "a lane joins in the state of the others"
            );
        } else {
            (self.forces_current, self.split_forces) = (sys.forces_current, sys.split_forces);
        }
        let n = self.len();
        let slow = |v: &[f64], k: usize| if v.len() == n { v[k] } else { 0.0 };
        for k in 0..n {
            self.x[k][l] = sys.x[k];
            self.y[k][l] = sys.y[k];
            self.vx[k][l] = sys.vx[k];
            self.vy[k][l] = sys.vy[k];
            self.fx[k][l] = sys.fx[k];
            self.fy[k][l] = sys.fy[k];
            self.slow_fx[k][l] = slow(&sys.slow_fx, k);
            self.slow_fy[k][l] = slow(&sys.slow_fy, k);
        }
        self.lanes[l] = LaneSlot {
            active: true,
            contact_dirty: false,
            last_contact: sys.last_contact,
            passes_at_load: self.passes,
            evaluations_at_load: sys.force_evaluations,
            sys,
        };
        self.clear_contact(l);
    }

    /// Takes lane `l` out of the batch as a [`System`] in the very state the lane has: the same
    /// positions, velocities, forces (fast and slow), flags, contact and count of evaluations,
    /// so that [`Scheme::step`] goes on from it with the bits the lane would have had. The lane
    /// stops.
    pub fn take(&mut self, l: usize) -> System {
        let evaluations =
            self.lanes[l].evaluations_at_load + self.passes - self.lanes[l].passes_at_load;
        let mut sys = self.lanes[l].sys.clone();
        let n = self.len();
        if sys.slow_fx.len() != n {
            sys.slow_fx = vec![0.0; n];
            sys.slow_fy = vec![0.0; n];
        }
        for k in 0..n {
            sys.x[k] = self.x[k][l];
            sys.y[k] = self.y[k][l];
            sys.vx[k] = self.vx[k][l];
            sys.vy[k] = self.vy[k][l];
            sys.fx[k] = self.fx[k][l];
            sys.fy[k] = self.fy[k][l];
            sys.slow_fx[k] = self.slow_fx[k][l];
            sys.slow_fy[k] = self.slow_fy[k][l];
        }
        sys.forces_current = self.forces_current;
        sys.split_forces = self.split_forces;
        sys.force_evaluations = evaluations;
        sys.last_contact = self.lanes[l].last_contact;
        self.unload(l);
        sys
    }

    /// Stops lane `l`: its columns keep being stepped (lanes never interact), without contact.
    pub fn unload(&mut self, l: usize) {
        self.clear_contact(l);
        self.lanes[l].active = false;
        self.lanes[l].contact_dirty = false;
    }

    /// Zero contact forces in lane `l`.
    fn clear_contact(&mut self, l: usize) {
        let c = &self.lanes[l].sys.contact;
        for &k in c.disk_points.iter().chain(&c.wall_surface) {
            self.contact_fx[k as usize][l] = 0.0;
            self.contact_fy[k as usize][l] = 0.0;
        }
    }

    /// Lane `l` as the watch reads it.
    fn view(&mut self, l: usize) -> LaneView<'_, L> {
        LaneView {
            x: &self.x,
            y: &self.y,
            vx: &self.vx,
            vy: &self.vy,
            fx: &self.fx,
            fy: &self.fy,
            n_disk: self.n_disk,
            lane: l,
            evaluations: self.lanes[l].evaluations_at_load + self.passes
                - self.lanes[l].passes_at_load,
            slot: &mut self.lanes[l],
            synced: false,
        }
    }

    /// The contact of every running lane, into its columns of the contact forces (as
    /// [`crate::model::forces::Contact::evaluate`] does for one impact).
    #[inline(always)]
    fn evaluate_contacts(&mut self) {
        for (l, slot) in self.lanes.iter_mut().enumerate() {
            if !slot.active {
                continue;
            }
            let c = &mut slot.sys.contact;
            if slot.contact_dirty {
                for &k in c.disk_points.iter().chain(&c.wall_surface) {
                    self.contact_fx[k as usize][l] = 0.0;
                    self.contact_fy[k as usize][l] = 0.0;
                }
            }
            let stats = c.add_forces_in(
                Lane {
                    data: &self.x,
                    lane: l,
                },
                Lane {
                    data: &self.y,
                    lane: l,
                },
                &mut LaneMut {
                    data: &mut self.contact_fx,
                    lane: l,
                },
                &mut LaneMut {
                    data: &mut self.contact_fy,
                    lane: l,
                },
            );
            slot.contact_dirty = stats.points_in_contact > 0;
            slot.last_contact = stats;
        }
    }

    /// Every lane's forces at its positions, as [`System::compute_forces`], compiled for the
    /// CPU features the kernel runs with (as [`Scheme::step`] is).
    pub fn compute_forces(&mut self) {
        match kernel() {
            // SAFETY: `kernel` found the CPU features these copies are compiled for.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { self.compute_forces_avx512() },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { self.compute_forces_avx2() },
            Kernel::Portable => self.force_pass::<false, false>(0.0, 0.0),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    unsafe fn compute_forces_avx512(&mut self) {
        self.force_pass::<false, false>(0.0, 0.0)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn compute_forces_avx2(&mut self) {
        self.force_pass::<false, false>(0.0, 0.0)
    }

    /// [`System::compute_forces_and_kick`]'s force pass, lane by lane.
    #[inline(always)]
    fn force_pass<const KICK: bool, const DRIFT: bool>(&mut self, h_k: f64, h_d: f64) {
        let n = self.len();
        // The contact reads the positions before the passes move any.
        self.evaluate_contacts();
        let (mut v, parts) = self.split();
        let Parts {
            disk,
            wall,
            ranges: (a, b),
            ..
        } = parts;
        assert!(v.lengths_are(n));
        let zero = ([0.0; L], [0.0; L]);
        for p in (0..a.start).chain(a.end..b.start).chain(b.end..n) {
            v.force::<KICK, DRIFT>(p, zero, h_k, h_d);
        }
        let mut v = ForceVisit::<L, KICK, DRIFT> { v, h_k, h_d };
        disk.pass(&mut v);
        wall.pass(&mut v);
        self.forces_current = !DRIFT;
        self.split_forces = false;
        self.passes += 1;
    }

    /// [`System::fast_forces_and_kick`] and [`System::fast_forces_kick_drift`], lane by lane.
    #[inline(always)]
    fn fast_pass<const DRIFT: bool>(&mut self, h: f64, h_k: f64, h_d: f64) {
        let n = self.len();
        self.evaluate_contacts();
        let reached_only = self.split_forces && !self.slow_points.is_empty();
        assert!(
            !DRIFT || self.split_forces,
            "a fused inner step follows a fast evaluation"
        );
        let (mut v, parts) = self.split();
        let Parts {
            disk,
            surface_points,
            n_disk,
            ..
        } = parts;
        assert!(v.lengths_are(n));
        let r = disk.point_range();
        let zero = ([0.0; L], [0.0; L]);
        if reached_only {
            let nd = n_disk;
            for p in (0..r.start.min(nd)).chain(r.end.max(r.start)..nd) {
                v.fast::<DRIFT>(p, zero, h, h_k, h_d);
            }
            for &p in surface_points.iter() {
                v.fast::<DRIFT>(p as usize, zero, h, h_k, h_d);
            }
        } else {
            for p in (0..r.start).chain(r.end.max(r.start)..n) {
                v.fast::<DRIFT>(p, zero, h, h_k, h_d);
            }
        }
        disk.pass(&mut FastVisit::<L, DRIFT> { v, h, h_k, h_d });
        self.forces_current = !DRIFT;
        self.split_forces = true;
        self.passes += 1;
    }

    /// The batch as a pass sees it: the columns it visits point by point, and the parts it
    /// reads beside them.
    fn split(&mut self) -> (Visit<'_, L>, Parts<'_, L>) {
        let Batch {
            x,
            y,
            vx,
            vy,
            fx,
            fy,
            contact_fx,
            contact_fy,
            inv_mass,
            disk,
            wall,
            ranges,
            surface_points,
            n_disk,
            ..
        } = self;
        let visit = Visit {
            x,
            y,
            vx,
            vy,
            fx,
            fy,
            cx: contact_fx,
            cy: contact_fy,
            w: inv_mass,
        };
        let parts = Parts {
            disk,
            wall,
            ranges,
            surface_points,
            n_disk: *n_disk,
        };
        (visit, parts)
    }

    /// [`System::kick_drift_first`], lane by lane.
    #[inline(always)]
    fn kick_drift_first(&mut self, count: usize, h_k: f64, h_d: f64) {
        let (x, y, vx, vy, fx, fy, w) = (
            &mut self.x[..count],
            &mut self.y[..count],
            &mut self.vx[..count],
            &mut self.vy[..count],
            &self.fx[..count],
            &self.fy[..count],
            &self.inv_mass[..count],
        );
        for k in 0..count {
            for l in 0..L {
                vx[k][l] += h_k * fx[k][l] * w[k];
                x[k][l] += h_d * vx[k][l];
                vy[k][l] += h_k * fy[k][l] * w[k];
                y[k][l] += h_d * vy[k][l];
            }
        }
        self.forces_current = false;
    }
}

impl<const L: usize> Stepper for Batch<L> {
    #[inline(always)]
    fn forces_current(&self) -> bool {
        self.forces_current
    }
    #[inline(always)]
    fn split_forces(&self) -> bool {
        self.split_forces
    }
    #[inline(always)]
    fn mark_forces_stale(&mut self) {
        self.forces_current = false;
    }
    #[inline(always)]
    fn compute_forces_and_kick(&mut self, h_k: f64, h_d: Option<f64>) {
        match h_d {
            Some(h_d) => self.force_pass::<true, true>(h_k, h_d),
            None => self.force_pass::<true, false>(h_k, 0.0),
        }
    }
    #[inline(always)]
    fn kick_drift(&mut self, h_k: f64, h_d: f64) {
        self.kick_drift_first(self.len(), h_k, h_d);
    }
    #[inline(always)]
    fn kick(&mut self, h: f64) {
        let w = &self.inv_mass;
        for k in 0..w.len() {
            for l in 0..L {
                self.vx[k][l] += h * self.fx[k][l] * w[k];
                self.vy[k][l] += h * self.fy[k][l] * w[k];
            }
        }
    }
    #[inline(always)]
    fn drift(&mut self, h: f64) {
        for k in 0..self.x.len() {
            for l in 0..L {
                self.x[k][l] += h * self.vx[k][l];
                self.y[k][l] += h * self.vy[k][l];
            }
        }
        self.forces_current = false;
    }
    #[inline(always)]
    fn fast_forces_and_kick(&mut self, h: f64) {
        self.fast_pass::<false>(h, 0.0, 0.0);
    }
    #[inline(always)]
    fn fast_kick_drift(&mut self, h_k: f64, h_d: f64) {
        let n = self.len();
        let nd = if self.slow_points.is_empty() {
            n
        } else {
            self.n_disk
        };
        self.kick_drift_first(nd, h_k, h_d);
        if nd < n {
            let (x, y, vx, vy) = (&mut self.x, &mut self.y, &mut self.vx, &mut self.vy);
            let (fx, fy, w) = (&self.fx, &self.fy, &self.inv_mass);
            for &p in &self.surface_points {
                let k = p as usize;
                for l in 0..L {
                    vx[k][l] += h_k * fx[k][l] * w[k];
                    x[k][l] += h_d * vx[k][l];
                    vy[k][l] += h_k * fy[k][l] * w[k];
                    y[k][l] += h_d * vy[k][l];
                }
            }
        }
    }
    #[inline(always)]
    fn fast_forces_kick_drift(&mut self, h: f64, h_k: f64, h_d: f64) {
        self.fast_pass::<true>(h, h_k, h_d);
    }
    #[inline(always)]
    fn drift_slow_points(&mut self, h: f64, substeps: usize) {
        for run in &self.slow_points {
            let (x, y) = (&mut self.x[run.clone()], &mut self.y[run.clone()]);
            let (vx, vy) = (&self.vx[run.clone()], &self.vy[run.clone()]);
            let blocks = x
                .chunks_mut(DRIFT_BLOCK)
                .zip(y.chunks_mut(DRIFT_BLOCK))
                .zip(vx.chunks(DRIFT_BLOCK).zip(vy.chunks(DRIFT_BLOCK)));
            for ((x, y), (vx, vy)) in blocks {
                for _ in 0..substeps {
                    for (p, v) in x.iter_mut().zip(vx) {
                        for l in 0..L {
                            p[l] += h * v[l];
                        }
                    }
                    for (p, v) in y.iter_mut().zip(vy) {
                        for l in 0..L {
                            p[l] += h * v[l];
                        }
                    }
                }
            }
        }
    }
    #[inline(always)]
    fn slow_kick(&mut self, h: f64) {
        let w = &self.inv_mass;
        for k in 0..w.len() {
            for l in 0..L {
                self.vx[k][l] += h * self.slow_fx[k][l] * w[k];
                self.vy[k][l] += h * self.slow_fy[k][l] * w[k];
            }
        }
    }
    #[inline(always)]
    fn slow_forces_and_kick(&mut self, h: f64) {
        let n = self.len();
        let r = self.wall.point_range();
        let (sx, sy) = (&mut self.slow_fx[..n], &mut self.slow_fy[..n]);
        let (vx, vy, w) = (&mut self.vx[..n], &mut self.vy[..n], &self.inv_mass[..n]);
        for p in (0..r.start).chain(r.end.max(r.start)..n) {
            for l in 0..L {
                sx[p][l] = 0.0;
                sy[p][l] = 0.0;
                vx[p][l] += h * sx[p][l] * w[p];
                vy[p][l] += h * sy[p][l] * w[p];
            }
        }
        self.wall.pass(&mut SlowVisit {
            x: &self.x,
            y: &self.y,
            sx,
            sy,
            vx,
            vy,
            w,
            h,
        });
    }
}

/// The columns a force pass writes, point by point: the total force (springs' sum plus
/// contact), then the kick and drift of [`System`]'s visitors, in their order, in every lane.
struct Visit<'a, const L: usize> {
    x: &'a mut [[f64; L]],
    y: &'a mut [[f64; L]],
    vx: &'a mut [[f64; L]],
    vy: &'a mut [[f64; L]],
    fx: &'a mut [[f64; L]],
    fy: &'a mut [[f64; L]],
    cx: &'a [[f64; L]],
    cy: &'a [[f64; L]],
    w: &'a [f64],
}

impl<const L: usize> Visit<'_, L> {
    fn lengths_are(&self, n: usize) -> bool {
        [
            self.x.len(),
            self.y.len(),
            self.vx.len(),
            self.vy.len(),
            self.fx.len(),
        ]
        .iter()
        .chain(&[self.fy.len(), self.cx.len(), self.cy.len(), self.w.len()])
        .all(|&l| l == n)
    }

    /// [`System::compute_forces_and_kick`]'s visitor.
    #[inline(always)]
    fn force<const KICK: bool, const DRIFT: bool>(
        &mut self,
        p: usize,
        (sx, sy): ([f64; L], [f64; L]),
        h_k: f64,
        h_d: f64,
    ) {
        let w = self.w[p];
        let (cx, cy) = (&self.cx[p], &self.cy[p]);
        let (fx, fy) = (&mut self.fx[p], &mut self.fy[p]);
        let (vx, vy) = (&mut self.vx[p], &mut self.vy[p]);
        let (x, y) = (&mut self.x[p], &mut self.y[p]);
        for l in 0..L {
            let f = sx[l] + cx[l];
            fx[l] = f;
            let g = sy[l] + cy[l];
            fy[l] = g;
            if KICK {
                vx[l] += h_k * f * w;
                vy[l] += h_k * g * w;
            }
            if DRIFT {
                x[l] += h_d * vx[l];
                y[l] += h_d * vy[l];
            }
        }
    }

    /// [`System::fast_forces_and_kick`]'s and [`System::fast_forces_kick_drift`]'s visitor.
    #[inline(always)]
    fn fast<const DRIFT: bool>(
        &mut self,
        p: usize,
        (sx, sy): ([f64; L], [f64; L]),
        h: f64,
        h_k: f64,
        h_d: f64,
    ) {
        let w = self.w[p];
        let (cx, cy) = (&self.cx[p], &self.cy[p]);
        let (fx, fy) = (&mut self.fx[p], &mut self.fy[p]);
        let (vx, vy) = (&mut self.vx[p], &mut self.vy[p]);
        let (x, y) = (&mut self.x[p], &mut self.y[p]);
        for l in 0..L {
            let f = sx[l] + cx[l];
            let g = sy[l] + cy[l];
            fx[l] = f;
            fy[l] = g;
            vx[l] += h * f * w;
            vy[l] += h * g * w;
            if DRIFT {
                vx[l] += h_k * f * w;
                x[l] += h_d * vx[l];
                vy[l] += h_k * g * w;
                y[l] += h_d * vy[l];
            }
        }
    }
}

/// What a pass reads beside the columns it visits ([`Batch::split`]).
struct Parts<'a, const L: usize> {
    disk: &'a mut LaneSprings<L>,
    wall: &'a mut LaneSprings<L>,
    ranges: &'a (Range<usize>, Range<usize>),
    surface_points: &'a [u32],
    n_disk: usize,
}

/// [`Visit::force`] as the visitor of a fused spring pass.
struct ForceVisit<'a, const L: usize, const KICK: bool, const DRIFT: bool> {
    v: Visit<'a, L>,
    h_k: f64,
    h_d: f64,
}

impl<const L: usize, const KICK: bool, const DRIFT: bool> LaneVisitor<L>
    for ForceVisit<'_, L, KICK, DRIFT>
{
    #[inline(always)]
    fn positions(&self) -> (&[[f64; L]], &[[f64; L]]) {
        (self.v.x, self.v.y)
    }
    #[inline(always)]
    fn visit(&mut self, p: usize, force: ([f64; L], [f64; L])) {
        self.v.force::<KICK, DRIFT>(p, force, self.h_k, self.h_d);
    }
}

/// [`Visit::fast`] as the visitor of a fused spring pass.
struct FastVisit<'a, const L: usize, const DRIFT: bool> {
    v: Visit<'a, L>,
    h: f64,
    h_k: f64,
    h_d: f64,
}

impl<const L: usize, const DRIFT: bool> LaneVisitor<L> for FastVisit<'_, L, DRIFT> {
    #[inline(always)]
    fn positions(&self) -> (&[[f64; L]], &[[f64; L]]) {
        (self.v.x, self.v.y)
    }
    #[inline(always)]
    fn visit(&mut self, p: usize, force: ([f64; L], [f64; L])) {
        self.v.fast::<DRIFT>(p, force, self.h, self.h_k, self.h_d);
    }
}

/// [`System::slow_forces_and_kick`]'s visitor: store the wall springs' force, kick by it.
struct SlowVisit<'a, const L: usize> {
    x: &'a [[f64; L]],
    y: &'a [[f64; L]],
    sx: &'a mut [[f64; L]],
    sy: &'a mut [[f64; L]],
    vx: &'a mut [[f64; L]],
    vy: &'a mut [[f64; L]],
    w: &'a [f64],
    h: f64,
}

impl<const L: usize> LaneVisitor<L> for SlowVisit<'_, L> {
    #[inline(always)]
    fn positions(&self) -> (&[[f64; L]], &[[f64; L]]) {
        (self.x, self.y)
    }
    #[inline(always)]
    fn visit(&mut self, p: usize, (gx, gy): ([f64; L], [f64; L])) {
        let (m, h) = (self.w[p], self.h);
        let (sx, sy) = (&mut self.sx[p], &mut self.sy[p]);
        let (vx, vy) = (&mut self.vx[p], &mut self.vy[p]);
        for l in 0..L {
            sx[l] = gx[l];
            sy[l] = gy[l];
            vx[l] += h * gx[l] * m;
            vy[l] += h * gy[l] * m;
        }
    }
}

/// Lane `lane` of a batch, as the watch reads it: the sums straight from the columns, the whole
/// state copied into the lane's own [`System`] when a check asks for it.
struct LaneView<'a, const L: usize> {
    x: &'a [[f64; L]],
    y: &'a [[f64; L]],
    vx: &'a [[f64; L]],
    vy: &'a [[f64; L]],
    fx: &'a [[f64; L]],
    fy: &'a [[f64; L]],
    n_disk: usize,
    lane: usize,
    evaluations: u64,
    slot: &'a mut LaneSlot,
    synced: bool,
}

impl<const L: usize> ImpactState for LaneView<'_, L> {
    fn last_contact(&self) -> ContactStats {
        self.slot.last_contact
    }

    fn disk_points(&self) -> usize {
        self.n_disk
    }

    fn disk_x_sum(&self) -> f64 {
        self.x[..self.n_disk]
            .iter()
            .map(|p| p[self.lane])
            .sum::<f64>()
    }

    fn disk_vy_sum(&self) -> f64 {
        self.vy[..self.n_disk]
            .iter()
            .map(|p| p[self.lane])
            .sum::<f64>()
    }

    fn system(&mut self) -> &mut System {
        if !self.synced {
            let (sys, l) = (&mut self.slot.sys, self.lane);
            for k in 0..sys.len() {
                sys.x[k] = self.x[k][l];
                sys.y[k] = self.y[k][l];
                sys.vx[k] = self.vx[k][l];
                sys.vy[k] = self.vy[k][l];
                sys.fx[k] = self.fx[k][l];
                sys.fy[k] = self.fy[k][l];
            }
            sys.force_evaluations = self.evaluations;
            sys.last_contact = self.slot.last_contact;
            self.synced = true;
        }
        &mut self.slot.sys
    }
}

/// Runs the impacts of disk `seed` at the angles `psis`, `lanes` at a time (one of
/// [`LANE_CHOICES`]; 0 for [`auto_lanes`]), the steepest first, and hands each end to `done`
/// with the angle's index and the seconds since it was placed, as it comes. The outcomes are, bit for bit, those of
/// [`run_impact`] at each angle; only their order and their timings differ. With one lane, or
/// when the model or the lattice is invalid, each angle runs alone through [`run_impact`] (which
/// reports the error).
pub fn run_angles(
    params: &ModelParams,
    seed: u64,
    psis: &[f64],
    lanes: usize,
    mut done: impl FnMut(usize, RunEnd, f64),
) {
    let lanes = if lanes == 0 { auto_lanes() } else { lanes };
    let lattice = match params.validate().map(|_| Lattice::build(params, seed)) {
        Ok(Ok(lattice)) if lanes > 1 => lattice,
        _ => return run_one_by_one(params, seed, psis, &mut done),
    };
    match lanes {
        2 => run_batch::<2>(params, seed, &lattice, psis, &mut done),
        4 => run_batch::<4>(params, seed, &lattice, psis, &mut done),
        8 => run_batch::<8>(params, seed, &lattice, psis, &mut done),
        other => panic!("lanes must be one of {LANE_CHOICES:?}, not {other}"),
    }
}

fn run_one_by_one(
    params: &ModelParams,
    seed: u64,
    psis: &[f64],
    done: &mut impl FnMut(usize, RunEnd, f64),
) {
    for (i, &psi1) in psis.iter().enumerate() {
        let started = Instant::now();
        let end = run_impact(params, psi1, seed).map(|o| (o, None));
        done(i, end, started.elapsed().as_secs_f64());
    }
}

/// An impact placed, watched and through its prologue, ready to join a batch.
struct Job {
    index: usize,
    tracker: Tracker,
    started: Instant,
    sys: System,
}

fn run_batch<const L: usize>(
    params: &ModelParams,
    seed: u64,
    lattice: &Lattice,
    psis: &[f64],
    done: &mut impl FnMut(usize, RunEnd, f64),
) {
    if !spring_sets_apart(&place(params, lattice, 0.0)) {
        // Overlapping spring sets (never a lattice's): each angle alone.
        return run_one_by_one(params, seed, psis, done);
    }
    let scheme = Scheme::for_params(params);
    let dt = scheme.step_length(params.time_step);
    // Longest first: an impact's length grows with Ψ1 (its normal speed falls), so the lanes
    // that run dry at the end hold the shortest impacts and wait the least. The order changes
    // no bits; `done` hears each angle by its index.
    let mut order: Vec<(usize, f64)> = psis.iter().copied().enumerate().collect();
    order.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()).then(a.0.cmp(&b.0)));
    let mut queue = order.into_iter();
    let mut next_job = |done: &mut dyn FnMut(usize, RunEnd, f64)| -> Option<Job> {
        for (index, psi1) in queue.by_ref() {
            let started = Instant::now();
            if let Err(e) = validate_psi1(psi1) {
                done(index, Err(e.into()), started.elapsed().as_secs_f64());
                continue;
            }
            let mut sys = place(params, lattice, psi1);
            let options = RunOptions::default();
            let tracker = Tracker::new(params, psi1, seed, lattice, &mut sys, options, started);
            scheme.prologue(&mut sys);
            return Some(Job {
                index,
                tracker,
                started,
                sys,
            });
        }
        None
    };
    let Some(first) = next_job(done) else { return };
    let mut batch = Batch::<L>::new(&first.sys).expect("the spring sets lie apart (checked)");
    let mut running: Vec<Option<(usize, Tracker, Instant)>> = (0..L).map(|_| None).collect();
    let mut pending = Some(first);
    let mut queue_empty = false;
    for (l, slot) in running.iter_mut().enumerate() {
        let Some(job) = pending.take().or_else(|| next_job(done)) else {
            queue_empty = true;
            break;
        };
        batch.load(l, job.sys);
        *slot = Some((job.index, job.tracker, job.started));
    }
    while running.iter().any(Option::is_some) {
        // A batch costs the same with idle lanes: once no angle is left to load and half the
        // lanes or fewer still run, each goes on alone, from the lane's very state.
        let active = running.iter().filter(|r| r.is_some()).count();
        if queue_empty && active <= L / 2 {
            for (l, slot) in running.iter_mut().enumerate() {
                let Some((index, mut tracker, started)) = slot.take() else {
                    continue;
                };
                let mut sys = batch.take(l);
                let end = loop {
                    scheme.step(&mut sys, dt);
                    if let Some(end) = tracker.after_step(params, &mut sys, &mut NoObserver) {
                        break end;
                    }
                };
                done(index, end, started.elapsed().as_secs_f64());
            }
            return;
        }
        scheme.step(&mut batch, dt);
        for (l, slot) in running.iter_mut().enumerate() {
            let Some((index, tracker, started)) = slot else {
                continue;
            };
            let Some(end) = tracker.after_step(params, &mut batch.view(l), &mut NoObserver) else {
                continue;
            };
            done(*index, end, started.elapsed().as_secs_f64());
            match next_job(done) {
                Some(job) => {
                    batch.load(l, job.sys);
                    *slot = Some((job.index, job.tracker, job.started));
                }
                None => {
                    batch.unload(l);
                    *slot = None;
                    queue_empty = true;
                }
            }
        }
    }
}
