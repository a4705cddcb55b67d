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

/// Bit-level first guess of 1/√x for doubles (C. Lomont, "Fast inverse square root", 2003):
/// shifting the bits halves the exponent, the constant sets the mantissa; relative error ≤ 3.5%.
const INV_SQRT_MAGIC: u64 = 0x5FE6_EB50_C7B5_37A9;

/// 1/√x for positive normal x, in IEEE operations only (multiplications, fused multiply-adds, an
/// integer shift), so that every copy of the kernel, vector or scalar, gives the same bits.
///
/// From the bit-level guess (error ≤ 3.5%), three Newton steps y ← y (3/2 − x y²/2) square the
/// error each time (to ≈ 3×10⁻¹¹) and a fourth, written y ← y + y (1/2 − x y²/2) so that the
/// correction is small, lands within a few ulps of the true value (within 2 ulps of the correctly
/// rounded one in the tests). Replaces a square root and a division per spring, which share one
/// slow divider unit. For x = 0 the result is large and finite, not infinite.
///
/// ```
/// let y = restitution::model::forces::inv_sqrt(0.25);
/// assert!((y - 2.0).abs() <= 4.0 * f64::EPSILON);
/// ```
#[inline(always)]
pub fn inv_sqrt(x: f64) -> f64 {
    let h = 0.5 * x;
    let mut y = f64::from_bits(INV_SQRT_MAGIC.wrapping_sub(x.to_bits() >> 1));
    for _ in 0..3 {
        y *= (-h * y).mul_add(y, 1.5);
    }
    y.mul_add((-h * y).mul_add(y, 0.5), y)
}

/// Length of the vector (dx, dy) as the spring kernel computes it: r² = dx² + dy² (one fused
/// multiply-add), r = r² · [`inv_sqrt`]\(r²). The lattice's rest lengths use it too, so a spring
/// at its rest length feels exactly zero force.
#[inline(always)]
pub fn spring_length(dx: f64, dy: f64) -> f64 {
    let r2 = dx.mul_add(dx, dy * dy);
    r2 * inv_sqrt(r2)
}

/// Incoming slots summed per point in the point pass; a point with more gets the rest summed
/// beforehand into one overflow value (in a Delaunay network ≈ 5% of the points have more).
const INCOMING: usize = 4;

/// All springs of one body with one pair of constants (k_a, k_b).
///
/// Layout. Every spring is given a direction (which end is its "first" point) such that no
/// point is first in more than K springs, K as small as possible: for a planar network such as
/// a Delaunay triangulation an orientation with K ≤ 3 exists, and the average m/n ≈ 2.9 is close,
/// so few slots are empty. Slot k of point p sits at k·N + (p − lo), N the points lo..hi the set
/// touches; an empty slot is a spring of rest length 0 from p to itself, whose force is exactly
/// zero.
///
/// Forces are computed in two passes, both over consecutive points and vectorised (an AVX-512
/// or AVX2 copy is chosen at run time): the spring pass by the compiler, the point pass by hand
/// with gather intrinsics, since the compiler leaves a loop of gathers and subtractions scalar.
/// The spring pass computes the force of each of a point's K slots on it,
/// (k_a d + k_b d³)(r_j − r_i)/|r_j − r_i| with 1/|r_j − r_i| from [`inv_sqrt`], and their sum: the point's own coordinates are contiguous
/// loads, only the second points' are gathered. The point pass subtracts from that sum the
/// [`INCOMING`] slots whose second point it is (padded with a zero slot; beyond four, their sum
/// is formed first) and hands the totals to a visitor, which the integrator uses to fuse the
/// kick: no scatter, no pass that only adds. Every copy does the same IEEE operations in the
/// same order, so the results are bitwise identical whichever runs.
#[derive(Clone, Debug)]
pub struct SpringSet {
    /// First and second point of each spring, in the order given to [`SpringSet::new`].
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    /// Rest length of each spring (R).
    pub rest: Vec<f64>,
    /// Linear constant k_a (m c²/R²).
    pub ka: f64,
    /// Cubic constant k_b (m c²/R⁴).
    pub kb: f64,
    /// Number of points the indices refer to.
    n_points: usize,
    /// The springs touch points lo..hi only (lo = hi without springs).
    lo: usize,
    hi: usize,
    /// Slots per point, K.
    slots: usize,
    /// Second point and rest length of every slot (K·N of each).
    slot_j: Vec<u32>,
    slot_rest: Vec<f64>,
    /// Force of every slot on its first point (K·N), then a zero, then the overflow sums.
    gx: Vec<f64>,
    gy: Vec<f64>,
    /// Sum of each point's own slots (N).
    own_x: Vec<f64>,
    own_y: Vec<f64>,
    /// Each point's total, own slots minus incoming ones (N).
    sum_x: Vec<f64>,
    sum_y: Vec<f64>,
    /// Incoming slot t of point q at t·N + q (into gx, gy; the zero slot where there is none).
    incoming: Vec<u32>,
    /// Overflow sums: for each, the position it is written to and its incoming slots.
    overflow_at: Vec<u32>,
    overflow_start: Vec<u32>,
    overflow_slots: Vec<u32>,
}

/// Directions of the springs `pairs` among points lo..hi: true where a spring's second point is
/// to be its first. Minimises K, the largest number of springs that a point is first in.
///
/// Greedy start (each spring from the end that is first in fewer so far), then, for the target
/// T = ⌈m/n⌉ (no orientation does better), every point first in more than T springs hands one
/// on along a directed path to a point first in fewer than T. Where no such path exists, the
/// points reachable from there hold more than T springs each on average, so no orientation
/// reaches T (Hakimi, 1965): T grows by one. A planar network ends at T ≤ 3.
fn orient(pairs: &[[u32; 2]], lo: usize, hi: usize) -> Vec<bool> {
    let n = hi - lo;
    let mut flip = vec![false; pairs.len()];
    if n == 0 {
        return flip;
    }
    let mut touching: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut out = vec![0usize; n];
    for (s, &[a, b]) in pairs.iter().enumerate() {
        let (a, b) = (a as usize - lo, b as usize - lo);
        touching[a].push(s as u32);
        touching[b].push(s as u32);
        flip[s] = out[b] < out[a];
        out[if flip[s] { b } else { a }] += 1;
    }
    let first = |s: usize, flip: &[bool]| {
        let [a, b] = pairs[s];
        let (a, b) = (a as usize - lo, b as usize - lo);
        if flip[s] {
            (b, a)
        } else {
            (a, b)
        }
    };
    let mut target = pairs.len().div_ceil(n);
    let mut parent: Vec<u32> = vec![u32::MAX; n];
    let mut seen: Vec<usize> = vec![0; n];
    let mut queue = Vec::with_capacity(n);
    let mut round = 0;
    let mut v = 0;
    while v < n {
        if out[v] <= target {
            v += 1;
            continue;
        }
        // Breadth-first search along springs directed away from v for a point below target.
        round += 1;
        queue.clear();
        queue.push(v);
        seen[v] = round;
        let mut found = None;
        let mut head = 0;
        'search: while head < queue.len() {
            let u = queue[head];
            head += 1;
            for &s in &touching[u] {
                let (a, b) = first(s as usize, &flip);
                if a != u || seen[b] == round {
                    continue;
                }
                seen[b] = round;
                parent[b] = s;
                if out[b] < target {
                    found = Some(b);
                    break 'search;
                }
                queue.push(b);
            }
        }
        match found {
            Some(mut w) => {
                out[w] += 1;
                out[v] -= 1;
                while w != v {
                    let s = parent[w] as usize;
                    w = first(s, &flip).0;
                    flip[s] = !flip[s];
                }
            }
            None => target += 1,
        }
    }
    flip
}

impl SpringSet {
    /// Springs `pairs` (indices already offset into the global arrays) with rest lengths `rest`.
    /// Panics if an index is out of `n_points`: that is a bug in the caller.
    pub fn new(pairs: &[[u32; 2]], rest: &[f64], n_points: usize, ka: f64, kb: f64) -> Self {
        assert_eq!(pairs.len(), rest.len());
        assert!(pairs
            .iter()
            .all(|p| (p[0] as usize) < n_points && (p[1] as usize) < n_points));
        let lo = pairs.iter().flatten().min().map_or(0, |&p| p as usize);
        let hi = pairs.iter().flatten().max().map_or(0, |&p| p as usize + 1);
        let n = hi - lo;
        let flip = orient(pairs, lo, hi);
        // Out-lists (springs whose first point it is, by spring index) and in-lists.
        let mut outs: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (s, &[a, b]) in pairs.iter().enumerate() {
            let first = if flip[s] { b } else { a };
            outs[first as usize - lo].push(s);
        }
        let slots = outs.iter().map(Vec::len).max().unwrap_or(0);
        assert!((slots + 2) * n < i32::MAX as usize);
        let mut slot_j: Vec<u32> = (0..slots).flat_map(|_| lo as u32..hi as u32).collect();
        let mut slot_rest = vec![0.0; slots * n];
        let mut ins: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (q, list) in outs.iter().enumerate() {
            for (k, &s) in list.iter().enumerate() {
                let [a, b] = pairs[s];
                let second = if flip[s] { a } else { b };
                let at = k * n + q;
                slot_j[at] = second;
                slot_rest[at] = rest[s];
                ins[second as usize - lo].push(at as u32);
            }
        }
        let zero = (slots * n) as u32;
        let mut incoming = vec![zero; INCOMING * n];
        let (mut overflow_at, mut overflow_start, mut overflow_slots) =
            (Vec::new(), vec![0], Vec::new());
        for (q, l) in ins.iter_mut().enumerate() {
            l.sort_unstable();
            if l.len() <= INCOMING {
                for (t, &at) in l.iter().enumerate() {
                    incoming[t * n + q] = at;
                }
            } else {
                for (t, &at) in l[..INCOMING - 1].iter().enumerate() {
                    incoming[t * n + q] = at;
                }
                let at = zero + 1 + overflow_at.len() as u32;
                incoming[(INCOMING - 1) * n + q] = at;
                overflow_at.push(at);
                overflow_slots.extend_from_slice(&l[INCOMING - 1..]);
                overflow_start.push(overflow_slots.len() as u32);
            }
        }
        let g_len = slots * n + 1 + overflow_at.len();
        Self {
            i: pairs.iter().map(|p| p[0]).collect(),
            j: pairs.iter().map(|p| p[1]).collect(),
            rest: rest.to_vec(),
            ka,
            kb,
            n_points,
            lo,
            hi,
            slots,
            slot_j,
            slot_rest,
            gx: vec![0.0; g_len],
            gy: vec![0.0; g_len],
            own_x: vec![0.0; n],
            own_y: vec![0.0; n],
            sum_x: vec![0.0; n],
            sum_y: vec![0.0; n],
            incoming,
            overflow_at,
            overflow_start,
            overflow_slots,
        }
    }

    pub fn len(&self) -> usize {
        self.rest.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rest.is_empty()
    }

    /// Every spring as (i, j, rest length), in the order given to [`SpringSet::new`].
    pub fn springs(&self) -> impl Iterator<Item = (u32, u32, f64)> + '_ {
        (0..self.len()).map(|s| (self.i[s], self.j[s], self.rest[s]))
    }

    /// The points lo..hi that the springs touch (every point there is visited by
    /// [`SpringSet::for_each_point`], with a zero sum if it has no spring).
    pub fn point_range(&self) -> std::ops::Range<usize> {
        self.lo..self.hi
    }

    /// Slots per point: the largest number of springs any point is first in.
    pub fn slots(&self) -> usize {
        self.slots
    }

    /// Points with more than [`INCOMING`] incoming springs.
    pub fn overflow_points(&self) -> usize {
        self.overflow_at.len()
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
        let r = self.point_range();
        let (fx, fy) = (&mut fx[r.clone()], &mut fy[r.clone()]);
        self.evaluate(x, y);
        self.for_each_point(|p, gx, gy| {
            fx[p - r.start] += gx;
            fy[p - r.start] += gy;
        });
    }

    /// [`SpringSet::add_forces`] without the vector copies: the portable reference, which must
    /// give the same bits.
    pub fn add_forces_portable(&mut self, x: &[f64], y: &[f64], fx: &mut [f64], fy: &mut [f64]) {
        let r = self.point_range();
        let (fx, fy) = (&mut fx[r.clone()], &mut fy[r.clone()]);
        self.check_positions(x, y);
        self.spring_pass(x, y);
        self.point_sums(0);
        self.visit_sums(&mut |p, gx, gy| {
            fx[p - r.start] += gx;
            fy[p - r.start] += gy;
        });
    }

    fn check_positions(&self, x: &[f64], y: &[f64]) {
        assert!(x.len() == self.n_points && y.len() == self.n_points);
    }

    /// The spring pass at positions (x, y): every slot's force, for
    /// [`SpringSet::for_each_point`].
    pub fn evaluate(&mut self, x: &[f64], y: &[f64]) {
        self.check_positions(x, y);
        match kernel() {
            // SAFETY: `kernel` found the CPU features these copies are compiled for.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { self.spring_pass_avx512(x, y) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { self.spring_pass_avx2(x, y) },
            _ => self.spring_pass(x, y),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    unsafe fn spring_pass_avx512(&mut self, x: &[f64], y: &[f64]) {
        self.spring_pass(x, y)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn spring_pass_avx2(&mut self, x: &[f64], y: &[f64]) {
        self.spring_pass(x, y)
    }

    #[inline(always)]
    fn spring_pass(&mut self, x: &[f64], y: &[f64]) {
        match self.slots {
            3 => self.spring_pass_k::<3>(x, y),
            _ => self.spring_pass_any(x, y),
        }
        // The overflow sums, in incoming order.
        let (gx, gy) = (&mut self.gx[..], &mut self.gy[..]);
        for (o, &at) in self.overflow_at.iter().enumerate() {
            let list = &self.overflow_slots
                [self.overflow_start[o] as usize..self.overflow_start[o + 1] as usize];
            let (mut sx, mut sy) = (gx[list[0] as usize], gy[list[0] as usize]);
            for &t in &list[1..] {
                sx += gx[t as usize];
                sy += gy[t as usize];
            }
            gx[at as usize] = sx;
            gy[at as usize] = sy;
        }
    }

    /// Force of one spring on its first point, (k_a d + k_b d³)(dx, dy)/r with d = r − l and r
    /// as [`spring_length`] computes it, so that d is exactly 0 at rest.
    #[inline(always)]
    fn spring_force(ka: f64, kb: f64, dx: f64, dy: f64, rest: f64) -> (f64, f64) {
        let r2 = dx.mul_add(dx, dy * dy);
        let inv_r = inv_sqrt(r2);
        let d = r2 * inv_r - rest;
        let f = kb.mul_add(d * d, ka) * d * inv_r;
        (f * dx, f * dy)
    }

    /// The spring pass for K slots: all of a point's slots and their sum in one sweep.
    #[inline(always)]
    fn spring_pass_k<const K: usize>(&mut self, x: &[f64], y: &[f64]) {
        let (ka, kb) = (self.ka, self.kb);
        let (lo, n) = (self.lo, self.hi - self.lo);
        let (xi, yi) = (&x[lo..lo + n], &y[lo..lo + n]);
        let sj: [&[u32]; K] = std::array::from_fn(|k| &self.slot_j[k * n..(k + 1) * n]);
        let rest: [&[f64]; K] = std::array::from_fn(|k| &self.slot_rest[k * n..(k + 1) * n]);
        let (gx, gy) = (&mut self.gx[..K * n], &mut self.gy[..K * n]);
        let (own_x, own_y) = (&mut self.own_x[..n], &mut self.own_y[..n]);
        for q in 0..n {
            let (mut sx, mut sy) = (0.0, 0.0);
            for k in 0..K {
                let j = sj[k][q] as usize;
                // SAFETY: every second point is below `n_points` (checked in `new`) and the
                // position arrays have that length (checked by the callers).
                let (dx, dy) =
                    unsafe { (*x.get_unchecked(j) - xi[q], *y.get_unchecked(j) - yi[q]) };
                let (fx, fy) = Self::spring_force(ka, kb, dx, dy, rest[k][q]);
                // SAFETY: k·N + q < K·N.
                unsafe {
                    *gx.get_unchecked_mut(k * n + q) = fx;
                    *gy.get_unchecked_mut(k * n + q) = fy;
                }
                if k == 0 {
                    (sx, sy) = (fx, fy);
                } else {
                    sx += fx;
                    sy += fy;
                }
            }
            own_x[q] = sx;
            own_y[q] = sy;
        }
    }

    /// The spring pass for any K, slot by slot, with the same operations in the same order.
    #[inline(always)]
    fn spring_pass_any(&mut self, x: &[f64], y: &[f64]) {
        let (ka, kb) = (self.ka, self.kb);
        let (lo, n) = (self.lo, self.hi - self.lo);
        let (xi, yi) = (&x[lo..lo + n], &y[lo..lo + n]);
        for k in 0..self.slots {
            for q in 0..n {
                let at = k * n + q;
                let j = self.slot_j[at] as usize;
                let (dx, dy) = (x[j] - xi[q], y[j] - yi[q]);
                let (fx, fy) = Self::spring_force(ka, kb, dx, dy, self.slot_rest[at]);
                self.gx[at] = fx;
                self.gy[at] = fy;
                if k == 0 {
                    (self.own_x[q], self.own_y[q]) = (fx, fy);
                } else {
                    self.own_x[q] += fx;
                    self.own_y[q] += fy;
                }
            }
        }
        if self.slots == 0 {
            self.own_x.iter_mut().for_each(|v| *v = 0.0);
            self.own_y.iter_mut().for_each(|v| *v = 0.0);
        }
    }

    /// The point pass: calls `visit(p, fx, fy)` once for every point p in
    /// [`SpringSet::point_range`], in order, with the sum of its springs' forces from the last
    /// [`SpringSet::evaluate`]: its own slots' sum minus its incoming slots, in a fixed order.
    /// The sums are formed first (vectorised by hand, the incoming slots gathered), then the
    /// visitor runs over them in a loop of its own, compiled into the same vector copy, so a
    /// simple visitor (a kick, a drift) vectorises too.
    #[inline(always)]
    pub fn for_each_point(&mut self, mut visit: impl FnMut(usize, f64, f64)) {
        match kernel() {
            // SAFETY: `kernel` found the CPU features these copies are compiled for.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { self.point_pass_avx512(&mut visit) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { self.point_pass_avx2(&mut visit) },
            _ => {
                self.point_sums(0);
                self.visit_sums(&mut visit);
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    unsafe fn point_pass_avx512(&mut self, visit: &mut impl FnMut(usize, f64, f64)) {
        use std::arch::x86_64::*;
        let n = self.hi - self.lo;
        let whole = n - n % 8;
        let (gx, gy) = (self.gx.as_ptr(), self.gy.as_ptr());
        for q in (0..whole).step_by(8) {
            // SAFETY: q + 8 ≤ n, the length of the own and sum arrays and of each incoming
            // list; every incoming position is below the length of gx and gy (built in `new`)
            // and below 2³¹ (asserted there), so the signed 32-bit gather offsets hold it.
            unsafe {
                let mut sx = _mm512_loadu_pd(self.own_x.as_ptr().add(q));
                let mut sy = _mm512_loadu_pd(self.own_y.as_ptr().add(q));
                for t in 0..INCOMING {
                    let at = self.incoming.as_ptr().add(t * n + q).cast::<__m256i>();
                    let at = _mm256_loadu_si256(at);
                    sx = _mm512_sub_pd(sx, _mm512_i32gather_pd::<8>(at, gx));
                    sy = _mm512_sub_pd(sy, _mm512_i32gather_pd::<8>(at, gy));
                }
                _mm512_storeu_pd(self.sum_x.as_mut_ptr().add(q), sx);
                _mm512_storeu_pd(self.sum_y.as_mut_ptr().add(q), sy);
            }
        }
        self.point_sums(whole);
        self.visit_sums(visit);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn point_pass_avx2(&mut self, visit: &mut impl FnMut(usize, f64, f64)) {
        use std::arch::x86_64::*;
        let n = self.hi - self.lo;
        let whole = n - n % 4;
        let (gx, gy) = (self.gx.as_ptr(), self.gy.as_ptr());
        for q in (0..whole).step_by(4) {
            // SAFETY: as in `point_pass_avx512`, with q + 4 ≤ n.
            unsafe {
                let mut sx = _mm256_loadu_pd(self.own_x.as_ptr().add(q));
                let mut sy = _mm256_loadu_pd(self.own_y.as_ptr().add(q));
                for t in 0..INCOMING {
                    let at = self.incoming.as_ptr().add(t * n + q).cast::<__m128i>();
                    let at = _mm_loadu_si128(at);
                    sx = _mm256_sub_pd(sx, _mm256_i32gather_pd::<8>(gx, at));
                    sy = _mm256_sub_pd(sy, _mm256_i32gather_pd::<8>(gy, at));
                }
                _mm256_storeu_pd(self.sum_x.as_mut_ptr().add(q), sx);
                _mm256_storeu_pd(self.sum_y.as_mut_ptr().add(q), sy);
            }
        }
        self.point_sums(whole);
        self.visit_sums(visit);
    }

    /// The sums of points lo + from .. hi, one by one: own slots' sum minus the incoming slots
    /// in their order (the vector copies do the same operations, lane by lane).
    #[inline(always)]
    fn point_sums(&mut self, from: usize) {
        let n = self.hi - self.lo;
        let (gx, gy) = (&self.gx[..], &self.gy[..]);
        for q in from..n {
            let (mut sx, mut sy) = (self.own_x[q], self.own_y[q]);
            for t in 0..INCOMING {
                let at = self.incoming[t * n + q] as usize;
                sx -= gx[at];
                sy -= gy[at];
            }
            self.sum_x[q] = sx;
            self.sum_y[q] = sy;
        }
    }

    /// Hands every point's sum to `visit`, in order.
    #[inline(always)]
    fn visit_sums(&self, visit: &mut impl FnMut(usize, f64, f64)) {
        let n = self.hi - self.lo;
        let (sum_x, sum_y) = (&self.sum_x[..n], &self.sum_y[..n]);
        for q in 0..n {
            visit(self.lo + q, sum_x[q], sum_y[q]);
        }
    }
}

/// The copies of the kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kernel {
    #[cfg(target_arch = "x86_64")]
    Avx512,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    Portable,
}

/// A copy chosen by [`use_kernel`]: 0 none (the fastest), 1 portable, 2 AVX2, 3 AVX-512.
static KERNEL_CHOICE: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// Makes every later force evaluation of this process run one copy of the kernel: "portable",
/// "avx2" or "avx512", or `None` for the fastest this CPU runs (the default). Returns false,
/// changing nothing, for a copy this CPU cannot run or an unknown name. For the tests that check
/// that every copy gives the same bits; it never changes a result.
pub fn use_kernel(name: Option<&str>) -> bool {
    let (code, runs) = match name {
        None => (0, true),
        Some("portable") => (1, true),
        #[cfg(target_arch = "x86_64")]
        Some("avx2") => (
            2,
            std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma"),
        ),
        #[cfg(target_arch = "x86_64")]
        Some("avx512") => (
            3,
            std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("fma"),
        ),
        Some(_) => (0, false),
    };
    if runs {
        KERNEL_CHOICE.store(code, std::sync::atomic::Ordering::Relaxed);
    }
    runs
}

/// The copy [`use_kernel`] chose, else the fastest this CPU runs.
#[inline]
pub(crate) fn kernel() -> Kernel {
    match KERNEL_CHOICE.load(std::sync::atomic::Ordering::Relaxed) {
        1 => return Kernel::Portable,
        #[cfg(target_arch = "x86_64")]
        2 => return Kernel::Avx2,
        #[cfg(target_arch = "x86_64")]
        3 => return Kernel::Avx512,
        _ => {}
    }
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("fma") {
            return Kernel::Avx512;
        } else if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return Kernel::Avx2;
        }
    }
    Kernel::Portable
}

/// Which copy of the spring kernel runs on this processor: "avx512", "avx2" or "portable"
/// (all give the same bits).
pub fn kernel_name() -> &'static str {
    match kernel() {
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx512 => "avx512",
        #[cfg(target_arch = "x86_64")]
        Kernel::Avx2 => "avx2",
        Kernel::Portable => "portable",
    }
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
    fn rebuild_bins(&mut self, x: &[f64]) {
        let w = &self.wall_surface;
        if self.bin_x.len() == w.len() {
            let moved = w
                .iter()
                .zip(&self.bin_x)
                .fold(0.0f64, |m, (&k, &x0)| m.max((x[k as usize] - x0).abs()));
            if moved <= self.bin_skin {
                return;
            }
        }
        self.bin_x.clear();
        self.bin_x.extend(w.iter().map(|&k| x[k as usize]));
        self.bin_count.iter_mut().for_each(|c| *c = 0);
        let reach = self.cutoff + self.bin_skin;
        for k in 0..w.len().saturating_sub(1) {
            let (xa, xb) = (x[w[k] as usize], x[w[k + 1] as usize]);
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
            let (xa, xb) = (x[w[k] as usize], x[w[k + 1] as usize]);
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
