//! The spring passes of [`SpringSet`] over a batch of L impacts of one lattice, one impact per
//! SIMD lane (`src/model/batch.rs`).
//!
//! Every impact of a disk (seed) shares its lattice: the same points, springs, rest lengths and
//! slots. Only positions and velocities differ. So each per-point quantity is stored lane-minor,
//! `[point][lane]` as `[f64; L]`, and every load of the passes is contiguous: the first point's
//! coordinates in L impacts, the second point's, a slot's force. A spring's arithmetic is the
//! same in every lane, which is what a vector unit does. There are no gathers.
//!
//! Bits. Each lane does exactly the operations of [`SpringSet`]'s portable path, in its order:
//! the force of every slot by the same expression (`SpringSet::spring_force`, one
//! [`super::inv_sqrt`]), the own sum slot by slot, an overflow sum in incoming order, then own
//! minus the four incoming slots in order. So lane l of a batch has, bit for bit, the
//! forces one impact alone would have.
//!
//! One pass. The spring pass of [`SpringSet`] writes every slot's force (K·N of them) before
//! the point pass reads them back; at L lanes that buffer outgrows the second-level cache. Here
//! both run in one sweep: the spring pass of point q is followed by the point pass (and the
//! caller's visit: kick, drift) of point q − W, where W, the lag, is the farthest any point's
//! incoming springs reach ahead of it. By then every slot into that point is computed, and no
//! later spring reads its position, so a drift in the visit changes nothing the pass still
//! reads. The lattices are numbered in strips, so W is about a strip's width and the forces are
//! read back from the cache. Since a slot's force is read at most W plus a strip's width after
//! it is written, the slot forces live in a ring of that many points' slots (`g`), not in a
//! buffer for every spring: at paper size the wall's ring holds about 1,100 of its 4,000
//! points' slots (PERFORMANCE.md, part 4).

use super::column::Column;
use super::springs::{SpringSet, INCOMING};

/// What the fused pass hands each point to: the positions it reads, and the visit of point p
/// with the sum of its springs' forces in every lane (its kick, drift or store).
pub trait LaneVisitor<const L: usize> {
    /// The positions (x, y) of every point, in every lane.
    fn positions(&self) -> (&[[f64; L]], &[[f64; L]]);
    /// Point p's total spring force (x, y) in every lane.
    fn visit(&mut self, p: usize, force: ([f64; L], [f64; L]));
}

/// No overflow sum at a point.
const NO_OVERFLOW: u32 = u32::MAX;

/// The structure of a [`SpringSet`] (shared by all lanes) and lane-minor buffers for its pass.
#[derive(Clone, Debug)]
pub struct LaneSprings<const L: usize> {
    ka: f64,
    kb: f64,
    lo: usize,
    hi: usize,
    slots: usize,
    /// Second point and rest length of slot k of point q at q·K + k.
    slot_j: Vec<u32>,
    slot_rest: Vec<f64>,
    /// Incoming slot t of point q at t·N + q (positions in `g`), as [`SpringSet`]'s.
    incoming: Vec<u32>,
    /// Incoming slots a point, [`INCOMING`], read from here: a loop of unknown length keeps the
    /// compiler from vectorising the loop over points (with emulated gathers) in place of the
    /// lanes.
    incoming_count: usize,
    /// For each point, its overflow sum's index, or [`NO_OVERFLOW`].
    overflow_of: Vec<u32>,
    overflow_at: Vec<u32>,
    overflow_start: Vec<u32>,
    overflow_slots: Vec<u32>,
    n_points: usize,
    /// The lag W of the fused pass.
    lag: usize,
    /// Rows of the ring of slot forces, R (see `g`).
    ring_rows: usize,
    /// Force (x, then y) of the slots of the last R points the spring pass reached, point-major
    /// (slot k of point q at (q mod R)·K + k, where [`SpringSet`] has k·N + q: the same values,
    /// stored so that a point's slots and, in a lattice numbered in strips, its neighbours' are
    /// close), then a zero, then the overflow sums. R exceeds the farthest any slot is read
    /// after it is written (W plus the farthest a spring's first point lies before its second),
    /// so a ring of R·K slots holds every slot until its last read and stays in the
    /// second-level cache, where a slot for every spring (K·N: 1.5 MB for the wall at L = 8)
    /// would be written out to the next level each pass. One slot's x and y in every lane fill
    /// one cache line at L = 4.
    g: Column<[[f64; L]; 2]>,
    /// Sum of each point's own slots (x, y).
    own: Column<[[f64; L]; 2]>,
}

impl<const L: usize> LaneSprings<L> {
    /// The lane copy of `set`.
    pub fn new(set: &SpringSet) -> Self {
        let (n, k_slots) = (set.hi - set.lo, set.slots);
        let original = |a: usize| (a % k_slots) * n + a / k_slots;
        let slot_j: Vec<u32> = (0..k_slots * n).map(|a| set.slot_j[original(a)]).collect();
        let slot_rest = (0..k_slots * n)
            .map(|a| set.slot_rest[original(a)])
            .collect();
        // The lag: how far past a point the first points of the springs into it lie.
        let mut ready: Vec<usize> = (0..n).collect();
        for (a, &j) in slot_j.iter().enumerate() {
            let (q, j) = (a / k_slots.max(1), j as usize - set.lo);
            ready[j] = ready[j].max(q);
        }
        let lag = ready
            .iter()
            .enumerate()
            .map(|(p, &r)| r - p)
            .max()
            .unwrap_or(0);
        // The ring: a slot of point q is written at step q of the pass and read at the visit of
        // its second point j, step j + W, so it must live W + j − q steps.
        let reach = slot_j
            .iter()
            .enumerate()
            .map(|(a, &j)| (j as usize - set.lo + lag).saturating_sub(a / k_slots.max(1)))
            .max()
            .unwrap_or(0);
        let ring_rows = (reach + 1).min(n).max(1);
        let ring = ring_rows * k_slots;
        // An overflow sum is written after the zero slot (at K·N) and is its point's last
        // incoming slot.
        let zero = k_slots * n;
        // SpringSet's slot position k·N + q, or the zero slot or an overflow sum, in the ring.
        let in_ring = |at: u32| {
            let at = at as usize;
            if at < zero {
                (((at % n) % ring_rows) * k_slots + at / n) as u32
            } else {
                (ring + at - zero) as u32
            }
        };
        let g_len = ring + 1 + set.overflow_at.len();
        let overflow_of = (0..n)
            .map(|q| match set.incoming[(INCOMING - 1) * n + q] as usize {
                at if at > zero => (at - zero - 1) as u32,
                _ => NO_OVERFLOW,
            })
            .collect();
        Self {
            ka: set.ka,
            kb: set.kb,
            lo: set.lo,
            hi: set.hi,
            slots: k_slots,
            slot_j,
            slot_rest,
            incoming: set.incoming.iter().map(|&a| in_ring(a)).collect(),
            incoming_count: INCOMING,
            overflow_of,
            overflow_at: set.overflow_at.iter().map(|&a| in_ring(a)).collect(),
            overflow_start: set.overflow_start.clone(),
            overflow_slots: set.overflow_slots.iter().map(|&a| in_ring(a)).collect(),
            n_points: set.n_points,
            lag,
            ring_rows,
            // Staggered after the batch's ten columns (`Batch::new`).
            g: Column::staggered(g_len, 10),
            own: Column::staggered(n, 11),
        }
    }

    /// The points lo..hi the springs touch, as [`SpringSet::point_range`].
    pub fn point_range(&self) -> std::ops::Range<usize> {
        self.lo..self.hi
    }

    /// The lag W of the fused pass (points).
    pub fn lag(&self) -> usize {
        self.lag
    }

    /// Rows R of the ring of slot forces (points; see the field `g`).
    pub fn ring_rows(&self) -> usize {
        self.ring_rows
    }

    /// The spring pass and the point pass in one sweep (see the module's documentation): every
    /// point p of [`LaneSprings::point_range`] is visited once, with the sum of its springs'
    /// forces at the positions `v` had before the pass, in every lane.
    #[inline(always)]
    pub fn pass<V: LaneVisitor<L>>(&mut self, v: &mut V) {
        let n = self.hi - self.lo;
        {
            let (x, y) = v.positions();
            assert!(x.len() == self.n_points && y.len() == self.n_points);
        }
        let lag = self.lag;
        // Point q's slots start at row q mod R of the ring: (q mod R)·K.
        let (ring, step) = (self.ring_rows * self.slots, self.slots);
        let mut row = 0;
        match self.slots {
            3 => {
                for q in 0..n {
                    self.spring_pass_at::<V, 3>(v, q, row);
                    row += step;
                    if row == ring {
                        row = 0;
                    }
                    if q >= lag {
                        self.visit_at(v, q - lag);
                    }
                }
            }
            _ => {
                for q in 0..n {
                    self.spring_pass_any_at(v, q, row);
                    row += step;
                    if row == ring {
                        row = 0;
                    }
                    if q >= lag {
                        self.visit_at(v, q - lag);
                    }
                }
            }
        }
        for p in n.saturating_sub(lag)..n {
            self.visit_at(v, p);
        }
    }

    /// The forces of one slot in every lane: second point `xj, yj`, first `xi, yi`.
    #[inline(always)]
    fn slot_force(
        &self,
        xi: &[f64; L],
        yi: &[f64; L],
        xj: &[f64; L],
        yj: &[f64; L],
        rest: f64,
    ) -> ([f64; L], [f64; L]) {
        let (mut fx, mut fy) = ([0.0; L], [0.0; L]);
        for l in 0..L {
            (fx[l], fy[l]) =
                SpringSet::spring_force(self.ka, self.kb, xj[l] - xi[l], yj[l] - yi[l], rest);
        }
        (fx, fy)
    }

    #[inline(always)]
    fn spring_pass_at<V: LaneVisitor<L>, const K: usize>(&mut self, v: &V, q: usize, row: usize) {
        self.spring_pass_slots(K, v, q, row)
    }

    #[inline(always)]
    fn spring_pass_any_at<V: LaneVisitor<L>>(&mut self, v: &V, q: usize, row: usize) {
        self.spring_pass_slots(self.slots, v, q, row)
    }

    /// The spring pass of point lo + q over its `k_slots` = K slots (a constant where the
    /// caller is specialised for one): every slot's force, into the ring from `row` =
    /// (q mod R)·K, and their sum.
    #[inline(always)]
    fn spring_pass_slots<V: LaneVisitor<L>>(
        &mut self,
        k_slots: usize,
        v: &V,
        q: usize,
        row: usize,
    ) {
        let (x, y) = v.positions();
        let n = self.hi - self.lo;
        assert!(q < n && self.own.len() == n);
        assert!(self.slot_j.len() == k_slots * n && self.slot_rest.len() == k_slots * n);
        assert!(row + k_slots <= self.ring_rows * k_slots && self.g.len() > row + k_slots);
        let (mut sx, mut sy) = ([0.0; L], [0.0; L]);
        // SAFETY: lo + q < hi ≤ n_points, the positions' length (asserted in `pass`); every
        // second point is below n_points (checked by `SpringSet::new`); q·K + k < K·n, within
        // the slot arrays, and row + k < R·K, within g (asserted above).
        unsafe {
            let (xi, yi) = (x.get_unchecked(self.lo + q), y.get_unchecked(self.lo + q));
            for k in 0..k_slots {
                let at = q * k_slots + k;
                let j = *self.slot_j.get_unchecked(at) as usize;
                let (xj, yj) = (x.get_unchecked(j), y.get_unchecked(j));
                let (fx, fy) = self.slot_force(xi, yi, xj, yj, *self.slot_rest.get_unchecked(at));
                *self.g.get_unchecked_mut(row + k) = [fx, fy];
                if k == 0 {
                    (sx, sy) = (fx, fy);
                } else {
                    add(&mut sx, &fx);
                    add(&mut sy, &fy);
                }
            }
        }
        self.own[q] = [sx, sy];
    }

    /// The point pass of point lo + q: its overflow sum if it has one (incoming order), then
    /// own minus incoming slots in order, handed to the visitor.
    #[inline(always)]
    fn visit_at<V: LaneVisitor<L>>(&mut self, v: &mut V, q: usize) {
        let n = self.hi - self.lo;
        let o = self.overflow_of[q];
        if o != NO_OVERFLOW {
            let o = o as usize;
            let list = &self.overflow_slots
                [self.overflow_start[o] as usize..self.overflow_start[o + 1] as usize];
            let [mut sx, mut sy] = self.g[list[0] as usize];
            for &t in &list[1..] {
                add(&mut sx, &self.g[t as usize][0]);
                add(&mut sy, &self.g[t as usize][1]);
            }
            self.g[self.overflow_at[o] as usize] = [sx, sy];
        }
        let [mut sx, mut sy] = self.own[q];
        for t in 0..self.incoming_count {
            let at = self.incoming[t * n + q] as usize;
            // SAFETY: every incoming position is below the length of g (built by
            // `SpringSet::new`, whose positions this maps one to one onto g's).
            let [gx, gy] = unsafe { self.g.get_unchecked(at) };
            sub(&mut sx, gx);
            sub(&mut sy, gy);
        }
        v.visit(self.lo + q, (sx, sy));
    }
}

#[inline(always)]
fn add<const L: usize>(a: &mut [f64; L], b: &[f64; L]) {
    for l in 0..L {
        a[l] += b[l];
    }
}

#[inline(always)]
fn sub<const L: usize>(a: &mut [f64; L], b: &[f64; L]) {
    for l in 0..L {
        a[l] -= b[l];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Keeps each point's force.
    struct Store<'a, const L: usize> {
        x: &'a [[f64; L]],
        y: &'a [[f64; L]],
        force: Vec<([f64; L], [f64; L])>,
    }

    impl<const L: usize> LaneVisitor<L> for Store<'_, L> {
        fn positions(&self) -> (&[[f64; L]], &[[f64; L]]) {
            (self.x, self.y)
        }
        fn visit(&mut self, p: usize, force: ([f64; L], [f64; L])) {
            self.force[p] = force;
        }
    }

    /// A ladder of 400 points, each tied to the next three: its ring holds a few rows, far
    /// fewer than the points, so every slot is overwritten many times in a pass; yet each lane
    /// gets the forces of [`SpringSet`], bit for bit.
    #[test]
    fn the_ring_of_slot_forces_keeps_every_slot_until_it_is_read() {
        let n = 400;
        let pairs: Vec<[u32; 2]> = (0..n)
            .flat_map(|k| (1..=3).filter(move |d| k + d < n).map(move |d| [k, k + d]))
            .map(|[a, b]| [a as u32, b as u32])
            .collect();
        let rest: Vec<f64> = pairs.iter().map(|[a, b]| 0.9 * f64::from(b - a)).collect();
        let mut set = SpringSet::new(&pairs, &rest, n, 3.0, 50.0);
        let mut lanes = LaneSprings::<4>::new(&set);
        assert!(lanes.ring_rows() > lanes.lag() && lanes.ring_rows() <= n / 16);
        let wobble = |k: usize, l: usize, a: f64| 0.05 * (a * k as f64 + l as f64).sin();
        let x: Vec<[f64; 4]> = (0..n)
            .map(|k| std::array::from_fn(|l| k as f64 + wobble(k, l, 1.3)))
            .collect();
        let y: Vec<[f64; 4]> = (0..n)
            .map(|k| std::array::from_fn(|l| wobble(k, l, 0.7)))
            .collect();
        let mut store = Store {
            x: &x,
            y: &y,
            force: vec![([0.0; 4], [0.0; 4]); n],
        };
        lanes.pass(&mut store);
        for l in 0..4 {
            let (xl, yl): (Vec<f64>, Vec<f64>) = (0..n).map(|k| (x[k][l], y[k][l])).unzip();
            let (mut fx, mut fy) = (vec![0.0; n], vec![0.0; n]);
            set.add_forces_portable(&xl, &yl, &mut fx, &mut fy);
            assert!(fx.iter().any(|f| *f != 0.0));
            for p in 0..n {
                // add_forces adds onto zero: 0 + f, which is f but for the sign of a zero.
                let (gx, gy) = store.force[p];
                assert_eq!(
                    (0.0 + gx[l]).to_bits(),
                    fx[p].to_bits(),
                    "lane {l}, point {p}"
                );
                assert_eq!(
                    (0.0 + gy[l]).to_bits(),
                    fy[p].to_bits(),
                    "lane {l}, point {p}"
                );
            }
        }
    }
}
