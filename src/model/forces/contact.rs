//! The disk–wall surface repulsion of eq. (2) (MODEL.md §3), with a bin index of the wall's
//! surface segments.

use crate::model::params::ContactForm;

/// One coordinate of every point, read by index: a plain slice (one impact), or one lane of a
/// lane-minor batch ([`Lane`]). The contact reads positions only through it, so both give the
/// same values and the same bits.
pub trait Coords: Copy {
    fn at(self, k: usize) -> f64;
}

impl Coords for &[f64] {
    #[inline(always)]
    fn at(self, k: usize) -> f64 {
        self[k]
    }
}

/// A force buffer, written by index: a plain slice, or one lane of a batch ([`LaneMut`]).
pub trait CoordsMut {
    fn at_mut(&mut self, k: usize) -> &mut f64;
}

impl CoordsMut for [f64] {
    #[inline(always)]
    fn at_mut(&mut self, k: usize) -> &mut f64 {
        &mut self[k]
    }
}

/// Lane `lane` of lane-minor data (`data[point][lane]`).
#[derive(Clone, Copy)]
pub struct Lane<'a, const L: usize> {
    pub data: &'a [[f64; L]],
    pub lane: usize,
}

impl<const L: usize> Coords for Lane<'_, L> {
    #[inline(always)]
    fn at(self, k: usize) -> f64 {
        self.data[k][self.lane]
    }
}

/// Lane `lane` of lane-minor data, for writing.
pub struct LaneMut<'a, const L: usize> {
    pub data: &'a mut [[f64; L]],
    pub lane: usize,
}

impl<const L: usize> CoordsMut for LaneMut<'_, L> {
    #[inline(always)]
    fn at_mut(&mut self, k: usize) -> &mut f64 {
        &mut self.data[k][self.lane]
    }
}

/// Foot of the perpendicular from point p onto segment (a, b): its position s ∈ [0, 1] along the
/// segment, the vector p − q from the foot q to p, and |p − q|².
#[inline]
fn foot<C: Coords>(x: C, y: C, p: usize, a: usize, b: usize) -> (f64, f64, f64, f64) {
    let (dx, dy) = (x.at(b) - x.at(a), y.at(b) - y.at(a));
    let (px, py) = (x.at(p) - x.at(a), y.at(p) - y.at(a));
    let s = ((px * dx + py * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    let (rx, ry) = (px - s * dx, py - s * dy);
    (s, rx, ry, rx * rx + ry * ry)
}

/// Adds the force (gx, gy) on disk point p and its reaction on the segment's ends a and b, with
/// weights 1 − s and s, so momentum and angular momentum are conserved.
#[inline]
#[allow(clippy::too_many_arguments)]
fn push_pair<F: CoordsMut + ?Sized>(
    fx: &mut F,
    fy: &mut F,
    p: usize,
    a: usize,
    b: usize,
    s: f64,
    gx: f64,
    gy: f64,
) {
    *fx.at_mut(p) += gx;
    *fy.at_mut(p) += gy;
    *fx.at_mut(a) -= (1.0 - s) * gx;
    *fy.at_mut(a) -= (1.0 - s) * gy;
    *fx.at_mut(b) -= s * gx;
    *fy.at_mut(b) -= s * gy;
}

/// The disk–wall repulsion of eq. (2), with a reusable bin index of the wall's surface segments.
#[derive(Clone, Debug)]
pub struct Contact {
    /// Global indices of the disk's lower-half boundary points.
    pub disk_points: Vec<u32>,
    /// Global indices of the wall's surface points, left to right; segment k joins k and k+1.
    pub wall_surface: Vec<u32>,
    /// a (1/R).
    pub decay: f64,
    /// V0 (m c²).
    pub strength: f64,
    /// l_th (R).
    pub cutoff: f64,
    pub form: ContactForm,
    bin_origin: f64,
    bin_width: f64,
    bin_start: Vec<u32>,
    bin_items: Vec<u32>,
    bin_count: Vec<u32>,
    /// How far (R, in x) a surface point may move before the bins are rebuilt: each segment is
    /// listed as if l_th + `bin_skin` wide, so until then every segment within l_th of a point
    /// is still among its bin's, in the same order, and the forces keep their bits.
    bin_skin: f64,
    /// The surface points' abscissae at the last rebuild (empty: no bins yet).
    bin_x: Vec<f64>,
    /// Contact forces of the last [`Contact::evaluate`], one per point of the system: zero but at
    /// the disk's contact points and the wall's surface points.
    force_x: Vec<f64>,
    force_y: Vec<f64>,
    /// Whether the force buffers may hold non-zero values.
    force_dirty: bool,
}

/// What one contact evaluation found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactStats {
    /// Disk points within l_th of the wall.
    pub points_in_contact: usize,
    /// Total contact energy Σ V0 e^{-a l} (m c²).
    pub energy: f64,
    /// Smallest distance l of a disk point to the wall surface (R); infinite without contact.
    pub min_distance: f64,
}

impl Default for ContactStats {
    fn default() -> Self {
        Self {
            points_in_contact: 0,
            energy: 0.0,
            min_distance: f64::INFINITY,
        }
    }
}

impl Contact {
    /// `x_range` is the wall's horizontal extent, used to lay out the bins.
    pub fn new(
        disk_points: Vec<u32>,
        wall_surface: Vec<u32>,
        decay: f64,
        strength: f64,
        cutoff: f64,
        form: ContactForm,
        x_range: (f64, f64),
    ) -> Self {
        let bin_width = 2.0 * cutoff;
        let margin = 4.0 * cutoff;
        let n_bins = (((x_range.1 - x_range.0) + 2.0 * margin) / bin_width).ceil() as usize + 1;
        let segments = wall_surface.len().saturating_sub(1);
        Self {
            disk_points,
            wall_surface,
            decay,
            strength,
            cutoff,
            form,
            bin_origin: x_range.0 - margin,
            bin_width,
            bin_start: vec![0; n_bins + 1],
            bin_items: Vec::with_capacity(4 * segments + 16),
            bin_count: vec![0; n_bins],
            bin_skin: 0.5 * cutoff,
            bin_x: Vec::new(),
            force_x: Vec::new(),
            force_y: Vec::new(),
            force_dirty: false,
        }
    }

    /// The contact law of eq. (2) at distance l (R): U(l) = V0 e^{-a l} (m c²) and
    /// dU/dl = -a U (m c²/R). Every contact evaluation goes through it.
    #[inline]
    pub fn contact_law(&self, l: f64) -> (f64, f64) {
        let u = self.strength * (-self.decay * l).exp();
        (u, -self.decay * u)
    }

    /// Evaluates the contact forces at (x, y) into the contact's own buffers, read with
    /// [`Contact::forces`]: the same forces that [`Contact::add_forces`] adds, summed onto zero.
    pub fn evaluate(&mut self, x: &[f64], y: &[f64]) -> ContactStats {
        let n = x.len();
        if self.force_x.len() != n {
            self.force_x = vec![0.0; n];
            self.force_y = vec![0.0; n];
            self.force_dirty = false;
        }
        if self.force_dirty {
            for &k in self.disk_points.iter().chain(&self.wall_surface) {
                self.force_x[k as usize] = 0.0;
                self.force_y[k as usize] = 0.0;
            }
        }
        let (mut fx, mut fy) = (
            std::mem::take(&mut self.force_x),
            std::mem::take(&mut self.force_y),
        );
        let stats = self.add_forces(x, y, &mut fx, &mut fy);
        (self.force_x, self.force_y) = (fx, fy);
        self.force_dirty = stats.points_in_contact > 0;
        stats
    }

    /// The contact forces of the last [`Contact::evaluate`] on every point (empty before the
    /// first).
    pub fn forces(&self) -> (&[f64], &[f64]) {
        (&self.force_x, &self.force_y)
    }

    /// The bin of abscissa x: ⌊(x − origin)/width⌋, clamped to the bins. Truncation after the
    /// clamp at 0 is the floor there, without a call to the library's `floor`.
    #[inline]
    fn bin_of(&self, x: f64) -> usize {
        let b = (x - self.bin_origin) / self.bin_width;
        (b.max(0.0) as usize).min(self.bin_count.len() - 1)
    }

    /// Rebuilds the bins, unless no surface point has moved more than the skin in x since the
    /// last rebuild: segment k is listed, in order of k, in every bin its x-range, widened by
    /// l_th + skin, touches. Which segments lie within l_th of a point, and the order in which
    /// they are met, does not depend on when the bins were built.
    fn rebuild_bins<C: Coords>(&mut self, x: C) {
        let w = &self.wall_surface;
        if self.bin_x.len() == w.len() {
            let moved = w
                .iter()
                .zip(&self.bin_x)
                .fold(0.0f64, |m, (&k, &x0)| m.max((x.at(k as usize) - x0).abs()));
            if moved <= self.bin_skin {
                return;
            }
        }
        self.bin_x.clear();
        self.bin_x.extend(w.iter().map(|&k| x.at(k as usize)));
        self.bin_count.iter_mut().for_each(|c| *c = 0);
        let reach = self.cutoff + self.bin_skin;
        for k in 0..w.len().saturating_sub(1) {
            let (xa, xb) = (x.at(w[k] as usize), x.at(w[k + 1] as usize));
            let (lo, hi) = (
                self.bin_of(xa.min(xb) - reach),
                self.bin_of(xa.max(xb) + reach),
            );
            for b in lo..=hi {
                self.bin_count[b] += 1;
            }
        }
        let mut acc = 0;
        for (b, c) in self.bin_count.iter().enumerate() {
            self.bin_start[b] = acc;
            acc += c;
        }
        let n_bins = self.bin_count.len();
        self.bin_start[n_bins] = acc;
        self.bin_items.clear();
        self.bin_items.resize(acc as usize, 0);
        self.bin_count.iter_mut().for_each(|c| *c = 0);
        for k in 0..w.len().saturating_sub(1) {
            let (xa, xb) = (x.at(w[k] as usize), x.at(w[k + 1] as usize));
            let (lo, hi) = (
                self.bin_of(xa.min(xb) - reach),
                self.bin_of(xa.max(xb) + reach),
            );
            for b in lo..=hi {
                let slot = self.bin_start[b] + self.bin_count[b];
                self.bin_items[slot as usize] = k as u32;
                self.bin_count[b] += 1;
            }
        }
    }

    /// Highest surface point of the wall and lowest contact point of the disk.
    pub fn extremes(&self, y: &[f64]) -> (f64, f64) {
        self.extremes_in(y)
    }

    /// [`Contact::extremes`] of one impact's coordinates, a slice or a batch's lane.
    pub fn extremes_in<C: Coords>(&self, y: C) -> (f64, f64) {
        let wall_top = self
            .wall_surface
            .iter()
            .map(|&k| y.at(k as usize))
            .fold(f64::NEG_INFINITY, f64::max);
        let disk_bottom = self
            .disk_points
            .iter()
            .map(|&k| y.at(k as usize))
            .fold(f64::INFINITY, f64::min);
        (wall_top, disk_bottom)
    }

    /// Nearest segment of point `p` within l_th: (segment, foot position s, distance, rx, ry)
    /// with (rx, ry) = p - q.
    fn nearest<C: Coords>(&self, p: usize, x: C, y: C) -> Option<(usize, f64, f64, f64, f64)> {
        let b = self.bin_of(x.at(p));
        let (lo, hi) = (self.bin_start[b] as usize, self.bin_start[b + 1] as usize);
        let mut best: Option<(usize, f64, f64, f64, f64)> = None;
        let mut best_d2 = self.cutoff * self.cutoff;
        for &k in &self.bin_items[lo..hi] {
            let k = k as usize;
            let (a, bb) = (
                self.wall_surface[k] as usize,
                self.wall_surface[k + 1] as usize,
            );
            let (s, rx, ry, d2) = foot(x, y, p, a, bb);
            if d2 <= best_d2 {
                best_d2 = d2;
                best = Some((k, s, d2.sqrt(), rx, ry));
            }
        }
        best
    }

    /// Adds the contact forces (and reactions on the wall) to (fx, fy).
    pub fn add_forces(
        &mut self,
        x: &[f64],
        y: &[f64],
        fx: &mut [f64],
        fy: &mut [f64],
    ) -> ContactStats {
        self.add_forces_in(x, y, fx, fy)
    }

    /// [`Contact::add_forces`] on one impact's coordinates and force buffers: slices, or a
    /// batch's lane ([`Lane`], [`LaneMut`]); the same operations either way.
    pub fn add_forces_in<C: Coords, F: CoordsMut + ?Sized>(
        &mut self,
        x: C,
        y: C,
        fx: &mut F,
        fy: &mut F,
    ) -> ContactStats {
        let mut stats = ContactStats::default();
        let (wall_top, disk_bottom) = self.extremes_in(y);
        if disk_bottom > wall_top + self.cutoff {
            return stats;
        }
        self.rebuild_bins(x);
        let reach = wall_top + self.cutoff;
        match self.form {
            ContactForm::SegmentSum => return self.segment_sum(x, y, Some((fx, fy)), reach),
            ContactForm::Gradient | ContactForm::Literal => {} // the nearest segment, below
        }
        for idx in 0..self.disk_points.len() {
            let p = self.disk_points[idx] as usize;
            if y.at(p) > reach {
                continue;
            }
            let Some((k, s, dist, rx, ry)) = self.nearest(p, x, y) else {
                continue;
            };
            let (a, b) = (
                self.wall_surface[k] as usize,
                self.wall_surface[k + 1] as usize,
            );
            let (u, du) = self.contact_law(dist);
            let f = -du;
            let (nx, ny) = match self.form {
                ContactForm::Gradient if dist > 1e-12 => (rx / dist, ry / dist),
                // The literal form, and the gradient form at a point on the segment (where
                // (p - q)/l is undefined), push along the segment normal n_s.
                ContactForm::Gradient | ContactForm::Literal => {
                    let (dx, dy) = (x.at(b) - x.at(a), y.at(b) - y.at(a));
                    let len = (dx * dx + dy * dy).sqrt();
                    (-dy / len, dx / len)
                }
                ContactForm::SegmentSum => unreachable!("the segment sum returned above"),
            };
            push_pair(fx, fy, p, a, b, s, f * nx, f * ny);
            stats.points_in_contact += 1;
            stats.energy += u;
            stats.min_distance = stats.min_distance.min(dist);
        }
        stats
    }

    /// [`ContactForm::SegmentSum`]: every segment within l_th of a point pushes it. With
    /// `forces` = None only the energy and the statistics are computed.
    fn segment_sum<C: Coords, F: CoordsMut + ?Sized>(
        &self,
        x: C,
        y: C,
        mut forces: Option<(&mut F, &mut F)>,
        reach: f64,
    ) -> ContactStats {
        let mut stats = ContactStats::default();
        let c2 = self.cutoff * self.cutoff;
        for idx in 0..self.disk_points.len() {
            let p = self.disk_points[idx] as usize;
            if y.at(p) > reach {
                continue;
            }
            let bin = self.bin_of(x.at(p));
            let (lo, hi) = (
                self.bin_start[bin] as usize,
                self.bin_start[bin + 1] as usize,
            );
            let mut touched = false;
            for item in lo..hi {
                let k = self.bin_items[item] as usize;
                let (a, b) = (
                    self.wall_surface[k] as usize,
                    self.wall_surface[k + 1] as usize,
                );
                let (s, rx, ry, d2) = foot(x, y, p, a, b);
                if d2 > c2 || d2 < 1e-24 {
                    continue;
                }
                let dist = d2.sqrt();
                let (u, du) = self.contact_law(dist);
                if let Some((fx, fy)) = forces.as_mut() {
                    let f = -du / dist;
                    push_pair(*fx, *fy, p, a, b, s, f * rx, f * ry);
                }
                stats.energy += u;
                stats.min_distance = stats.min_distance.min(dist);
                touched = true;
            }
            stats.points_in_contact += usize::from(touched);
        }
        stats
    }

    /// Contact energy Σ V0 e^{-a l} over disk points within l_th (m c²).
    pub fn energy(&mut self, x: &[f64], y: &[f64]) -> ContactStats {
        let mut stats = ContactStats::default();
        let (wall_top, disk_bottom) = self.extremes(y);
        if disk_bottom > wall_top + self.cutoff {
            return stats;
        }
        self.rebuild_bins(x);
        match self.form {
            ContactForm::SegmentSum => {
                return self.segment_sum::<_, [f64]>(x, y, None, f64::INFINITY)
            }
            ContactForm::Gradient | ContactForm::Literal => {} // the nearest segment, below
        }
        for idx in 0..self.disk_points.len() {
            let p = self.disk_points[idx] as usize;
            if let Some((_, _, dist, _, _)) = self.nearest(p, x, y) {
                stats.points_in_contact += 1;
                stats.energy += self.contact_law(dist).0;
            }
        }
        stats
    }

    /// Global indices of the disk points now within l_th of the wall (allocates; not for the
    /// integration loop).
    pub fn points_within_cutoff(&mut self, x: &[f64], y: &[f64]) -> Vec<u32> {
        let (wall_top, disk_bottom) = self.extremes(y);
        if disk_bottom > wall_top + self.cutoff {
            return Vec::new();
        }
        self.rebuild_bins(x);
        self.disk_points
            .iter()
            .copied()
            .filter(|&p| self.nearest(p as usize, x, y).is_some())
            .collect()
    }
}
