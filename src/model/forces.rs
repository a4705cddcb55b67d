//! Forces of eq. (2): the nonlinear springs and the disk–wall surface repulsion.
//!
//! Springs: for a spring of rest length l between points i and j, with x = |r_j - r_i| - l,
//! the energy is k_a x²/2 + k_b x⁴/4 and the force on i is (k_a x + k_b x³) (r_j - r_i)/|r_j - r_i|
//! (k in m c²/R², lengths in R).
//!
//! Contact: each disk point on the lower half of the boundary feels U = V0 exp(-a l) for l ≤ l_th,
//! l its distance to the nearest wall surface segment (MODEL.md §3). In the
//! [`ContactForm::Gradient`] form the force is -∇U: a V0 e^{-a l} (p - q)/l with q the nearest
//! point of the segment, which is the paper's a V0 e^{-a l} n_s wherever the foot of the
//! perpendicular falls inside the segment. The reaction goes to the segment's end points A, B with
//! weights 1 - s and s (s the foot's position), so momentum and angular momentum are conserved.
//! [`ContactForm::Literal`] uses the segment normal n_s with the true distance: not a gradient, it
//! changes the energy whenever the nearest segment changes. The cut at l_th leaves a jump of
//! V0 e^{-a l_th} (≈ 5×10⁻⁷ m c² at the paper's values) in U, noted but harmless.
//!
//! The distance is unsigned: a point pushed through the surface would be pushed further in. At
//! the paper's values that takes V0 = 150 m c² per point against a disk energy of 4 m c², so it
//! cannot happen in the runs here; the energy bound of the impact would catch it.
//!
//! Hot loops are plain loops over struct-of-arrays with no allocation.

use crate::model::params::ContactForm;

/// Number of interleaved runs of the spring list (see [`SpringSet::new`]).
const INTERLEAVE: usize = 4;

/// All springs of one body with one pair of constants (k_a, k_b).
///
/// Forces are computed in two passes: a gather pass that computes every spring's force vector
/// into a scratch array (independent per spring, so the compiler vectorises the square roots and
/// divisions; an AVX-512 or AVX2 copy is chosen at run time), then a scatter pass that adds them
/// to the points in spring order. Both copies do the same IEEE operations in the same order, so
/// the results are bitwise identical whichever copy runs.
#[derive(Clone, Debug)]
pub struct SpringSet {
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    pub rest: Vec<f64>,
    /// Linear constant k_a (m c²/R²).
    pub ka: f64,
    /// Cubic constant k_b (m c²/R⁴).
    pub kb: f64,
    /// Number of points the indices refer to.
    n_points: usize,
    gx: Vec<f64>,
    gy: Vec<f64>,
}

impl SpringSet {
    /// Springs `pairs` (indices already offset into the global arrays) with rest lengths `rest`.
    /// Panics if an index is out of `n_points`: that is a bug in the caller.
    pub fn new(pairs: &[[u32; 2]], rest: &[f64], n_points: usize, ka: f64, kb: f64) -> Self {
        assert_eq!(pairs.len(), rest.len());
        assert!(pairs
            .iter()
            .all(|p| (p[0] as usize) < n_points && (p[1] as usize) < n_points));
        // Interleave four quarters of the (sorted) list so that consecutive springs rarely share
        // a point: the scatter pass then has no chain of dependent read-modify-writes.
        let m = pairs.len();
        let q = m.div_ceil(INTERLEAVE);
        let order: Vec<usize> = (0..q)
            .flat_map(|k| (0..INTERLEAVE).map(move |w| w * q + k))
            .filter(|&s| s < m)
            .collect();
        Self {
            i: order.iter().map(|&s| pairs[s][0]).collect(),
            j: order.iter().map(|&s| pairs[s][1]).collect(),
            rest: order.iter().map(|&s| rest[s]).collect(),
            ka,
            kb,
            n_points,
            gx: vec![0.0; pairs.len()],
            gy: vec![0.0; pairs.len()],
        }
    }

    pub fn len(&self) -> usize {
        self.rest.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rest.is_empty()
    }

    /// Every spring as (i, j, rest length).
    pub fn springs(&self) -> impl Iterator<Item = (u32, u32, f64)> + '_ {
        (0..self.len()).map(|s| (self.i[s], self.j[s], self.rest[s]))
    }

    /// Potential energy Σ k_a x²/2 + k_b x⁴/4 (m c²).
    pub fn energy(&self, x: &[f64], y: &[f64]) -> f64 {
        let mut e = 0.0;
        for s in 0..self.len() {
            let (i, j) = (self.i[s] as usize, self.j[s] as usize);
            let (dx, dy) = (x[j] - x[i], y[j] - y[i]);
            let d = (dx * dx + dy * dy).sqrt() - self.rest[s];
            let d2 = d * d;
            e += 0.5 * self.ka * d2 + 0.25 * self.kb * d2 * d2;
        }
        e
    }

    /// Adds the spring forces to (fx, fy).
    pub fn add_forces(&mut self, x: &[f64], y: &[f64], fx: &mut [f64], fy: &mut [f64]) {
        let n = self.n_points;
        assert!(x.len() == n && y.len() == n && fx.len() == n && fy.len() == n);
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                // SAFETY: the CPU has AVX-512F (checked just above).
                unsafe { self.gather_avx512(x, y) };
            } else if std::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (checked just above).
                unsafe { self.gather_avx2(x, y) };
            } else {
                self.gather(x, y);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        self.gather(x, y);
        self.scatter(fx, fy);
    }

    /// [`SpringSet::add_forces`] without the vector copies: the portable reference, which must
    /// give the same bits.
    pub fn add_forces_portable(&mut self, x: &[f64], y: &[f64], fx: &mut [f64], fy: &mut [f64]) {
        let n = self.n_points;
        assert!(x.len() == n && y.len() == n && fx.len() == n && fy.len() == n);
        self.gather(x, y);
        self.scatter(fx, fy);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn gather_avx512(&mut self, x: &[f64], y: &[f64]) {
        self.gather(x, y)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn gather_avx2(&mut self, x: &[f64], y: &[f64]) {
        self.gather(x, y)
    }

    /// Force on point i of every spring, (k_a d + k_b d³)(r_j - r_i)/|r_j - r_i|, into (gx, gy).
    #[inline(always)]
    fn gather(&mut self, x: &[f64], y: &[f64]) {
        let (ka, kb) = (self.ka, self.kb);
        let m = self.i.len();
        let (si, sj, rest) = (&self.i[..m], &self.j[..m], &self.rest[..m]);
        let (gx, gy) = (&mut self.gx[..m], &mut self.gy[..m]);
        for s in 0..m {
            let (i, j) = (si[s] as usize, sj[s] as usize);
            // SAFETY: every index is below `n_points` (checked in `new`) and the position arrays
            // have that length (asserted in `add_forces`).
            let (dx, dy) = unsafe {
                (
                    *x.get_unchecked(j) - *x.get_unchecked(i),
                    *y.get_unchecked(j) - *y.get_unchecked(i),
                )
            };
            let r = (dx * dx + dy * dy).sqrt();
            let d = r - rest[s];
            let f = (ka + kb * d * d) * d / r;
            gx[s] = f * dx;
            gy[s] = f * dy;
        }
    }

    /// Adds each spring's force to its two end points, in spring order.
    #[inline(always)]
    fn scatter(&self, fx: &mut [f64], fy: &mut [f64]) {
        let m = self.i.len();
        let (si, sj, gx, gy) = (&self.i[..m], &self.j[..m], &self.gx[..m], &self.gy[..m]);
        for s in 0..m {
            let (i, j) = (si[s] as usize, sj[s] as usize);
            // SAFETY: as in `gather`; the force arrays have length `n_points` too.
            unsafe {
                *fx.get_unchecked_mut(i) += gx[s];
                *fy.get_unchecked_mut(i) += gy[s];
                *fx.get_unchecked_mut(j) -= gx[s];
                *fy.get_unchecked_mut(j) -= gy[s];
            }
        }
    }
}

/// Which copy of the spring kernel [`SpringSet::add_forces`] runs on this processor: "avx512",
/// "avx2" or "portable" (all give the same bits).
pub fn kernel_name() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            return "avx512";
        } else if std::is_x86_feature_detected!("avx2") {
            return "avx2";
        }
    }
    "portable"
}

/// Foot of the perpendicular from point p onto segment (a, b): its position s ∈ [0, 1] along the
/// segment, the vector p − q from the foot q to p, and |p − q|².
#[inline]
fn foot(x: &[f64], y: &[f64], p: usize, a: usize, b: usize) -> (f64, f64, f64, f64) {
    let (dx, dy) = (x[b] - x[a], y[b] - y[a]);
    let (px, py) = (x[p] - x[a], y[p] - y[a]);
    let s = ((px * dx + py * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    let (rx, ry) = (px - s * dx, py - s * dy);
    (s, rx, ry, rx * rx + ry * ry)
}

/// Adds the force (gx, gy) on disk point p and its reaction on the segment's ends a and b, with
/// weights 1 − s and s, so momentum and angular momentum are conserved.
#[inline]
#[allow(clippy::too_many_arguments)]
fn push_pair(
    fx: &mut [f64],
    fy: &mut [f64],
    p: usize,
    a: usize,
    b: usize,
    s: f64,
    gx: f64,
    gy: f64,
) {
    fx[p] += gx;
    fy[p] += gy;
    fx[a] -= (1.0 - s) * gx;
    fy[a] -= (1.0 - s) * gy;
    fx[b] -= s * gx;
    fy[b] -= s * gy;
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
        }
    }

    /// The contact law of eq. (2) at distance l (R): U(l) = V0 e^{-a l} (m c²) and
    /// dU/dl = -a U (m c²/R). Every contact evaluation goes through it.
    #[inline]
    pub fn contact_law(&self, l: f64) -> (f64, f64) {
        let u = self.strength * (-self.decay * l).exp();
        (u, -self.decay * u)
    }

    fn bin_of(&self, x: f64) -> usize {
        let b = ((x - self.bin_origin) / self.bin_width).floor();
        (b.max(0.0) as usize).min(self.bin_count.len() - 1)
    }

    /// Rebuilds the bins: segment k is listed in every bin its x-range, widened by l_th, touches.
    fn rebuild_bins(&mut self, x: &[f64]) {
        self.bin_count.iter_mut().for_each(|c| *c = 0);
        let w = &self.wall_surface;
        for k in 0..w.len().saturating_sub(1) {
            let (xa, xb) = (x[w[k] as usize], x[w[k + 1] as usize]);
            let (lo, hi) = (
                self.bin_of(xa.min(xb) - self.cutoff),
                self.bin_of(xa.max(xb) + self.cutoff),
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
            let (xa, xb) = (x[w[k] as usize], x[w[k + 1] as usize]);
            let (lo, hi) = (
                self.bin_of(xa.min(xb) - self.cutoff),
                self.bin_of(xa.max(xb) + self.cutoff),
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
        let wall_top = self
            .wall_surface
            .iter()
            .map(|&k| y[k as usize])
            .fold(f64::NEG_INFINITY, f64::max);
        let disk_bottom = self
            .disk_points
            .iter()
            .map(|&k| y[k as usize])
            .fold(f64::INFINITY, f64::min);
        (wall_top, disk_bottom)
    }

    /// Nearest segment of point `p` within l_th: (segment, foot position s, distance, rx, ry)
    /// with (rx, ry) = p - q.
    fn nearest(&self, p: usize, x: &[f64], y: &[f64]) -> Option<(usize, f64, f64, f64, f64)> {
        let b = self.bin_of(x[p]);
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
        let mut stats = ContactStats::default();
        let (wall_top, disk_bottom) = self.extremes(y);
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
            if y[p] > reach {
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
                    let (dx, dy) = (x[b] - x[a], y[b] - y[a]);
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
    fn segment_sum(
        &self,
        x: &[f64],
        y: &[f64],
        mut forces: Option<(&mut [f64], &mut [f64])>,
        reach: f64,
    ) -> ContactStats {
        let mut stats = ContactStats::default();
        let c2 = self.cutoff * self.cutoff;
        for idx in 0..self.disk_points.len() {
            let p = self.disk_points[idx] as usize;
            if y[p] > reach {
                continue;
            }
            let bin = self.bin_of(x[p]);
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
                    push_pair(fx, fy, p, a, b, s, f * rx, f * ry);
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
            ContactForm::SegmentSum => return self.segment_sum(x, y, None, f64::INFINITY),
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
