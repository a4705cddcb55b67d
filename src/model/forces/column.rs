//! A batch's per-point columns, stored from a cache-line boundary.
//!
//! A column holds one value a point, the point's quantity in every lane: `[f64; L]` for a
//! coordinate, `[[f64; L]; 2]` for a slot's force (x, y). A `Vec` of them is only as aligned as
//! an `f64`, 8 bytes, and the allocator hands out large blocks 16 bytes past a page boundary.
//! At L = 8, 64 bytes a point, every point's lanes then straddle two cache lines, so every
//! vector load and store of the passes touches two lines. A [`Column`] starts on a 64-byte
//! boundary: at L = 8 each point is one cache line, at L = 4 two points share one. Only the
//! addresses change, never a value or the order of the arithmetic, so the bits stay.
//!
//! Staggered. The allocator starts every large block at the same offset within its page, and
//! a paper-size column at L = 8 (4,800 points, 64 bytes each) is exactly 75 pages long. So the
//! same point of every column sat at the same address modulo 4096, and a load of one column
//! just after a store to another at the same point was held back as if it read the stored
//! bytes (a "4K alias"; the visit of a point stores its force and loads its velocity, and so
//! on). [`Column::staggered`] starts column k of a batch k·320 bytes into its block, which sets
//! twelve columns apart modulo 4096 (PERFORMANCE.md, part 4).

use std::marker::PhantomData;
use std::ops::{Deref, DerefMut};

/// One cache line of storage.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Line([u8; 64]);

/// What a [`Column`] may hold: arrays of `f64`.
///
/// # Safety
/// An implementing type is plain `f64` data: no padding, every bit pattern a value (all zero
/// bits are 0.0), a size that is a multiple of 8 bytes, and an alignment of at most 64.
pub unsafe trait LaneData: Copy {}

// SAFETY: L f64 values, 8 L bytes, alignment 8.
unsafe impl<const L: usize> LaneData for [f64; L] {}
// SAFETY: 2 L f64 values, 16 L bytes, alignment 8.
unsafe impl<const L: usize> LaneData for [[f64; L]; 2] {}

/// `len` values of `T` from a 64-byte boundary, read and written as a slice (`Deref`).
#[derive(Clone)]
pub struct Column<T: LaneData> {
    lines: Vec<Line>,
    /// The line the values start at.
    start: usize,
    len: usize,
    _values: PhantomData<T>,
}

impl<T: LaneData> Column<T> {
    /// `len` zeros.
    pub fn zeros(len: usize) -> Self {
        Self::staggered(len, 0)
    }

    /// `len` zeros, starting `k`·5 cache lines (k·320 bytes, modulo 4096) into the block, so
    /// that the columns k = 0, 1, …, 12 of a batch lie apart modulo a page (see the module's
    /// documentation).
    pub fn staggered(len: usize, k: usize) -> Self {
        let start = (5 * k) % 64;
        let bytes = std::mem::size_of::<T>() * len;
        Self {
            lines: vec![Line([0; 64]); start + bytes.div_ceil(64)],
            start,
            len,
            _values: PhantomData,
        }
    }

    /// `len` copies of `value`.
    pub fn filled(value: T, len: usize) -> Self {
        let mut c = Self::zeros(len);
        c.fill(value);
        c
    }

    /// The values of `values`, in order, as column `k` of a batch ([`Column::staggered`]).
    pub fn from_values(values: impl ExactSizeIterator<Item = T>, k: usize) -> Self {
        let mut c = Self::staggered(values.len(), k);
        for (slot, v) in c.iter_mut().zip(values) {
            *slot = v;
        }
        c
    }
}

impl<T: LaneData> Deref for Column<T> {
    type Target = [T];
    #[inline(always)]
    fn deref(&self) -> &[T] {
        // SAFETY: `lines` holds at least len · size_of::<T>() bytes from `start`, all
        // initialised, from a 64-byte boundary (no less than T's alignment), and every bit
        // pattern is a T (`LaneData`).
        unsafe {
            std::slice::from_raw_parts(self.lines[self.start..].as_ptr().cast::<T>(), self.len)
        }
    }
}

impl<T: LaneData> DerefMut for Column<T> {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [T] {
        // SAFETY: as in `deref`; `&mut self` makes the borrow unique.
        let lines = &mut self.lines[self.start..];
        unsafe { std::slice::from_raw_parts_mut(lines.as_mut_ptr().cast::<T>(), self.len) }
    }
}

impl<T: LaneData + std::fmt::Debug> std::fmt::Debug for Column<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_column_starts_on_a_cache_line_and_holds_its_values() {
        let c = Column::<[f64; 8]>::from_values((0..100).map(|k| [k as f64; 8]), 0);
        assert_eq!(c.as_ptr() as usize % 64, 0);
        let s = Column::<[f64; 8]>::staggered(100, 3);
        assert_eq!(s.as_ptr() as usize % 64, 0);
        assert_eq!(s.len(), 100);
        assert!(s.iter().all(|v| *v == [0.0; 8]));
        assert_eq!(c.len(), 100);
        assert_eq!(c[37], [37.0; 8]);
        let mut z = Column::<[[f64; 2]; 2]>::zeros(3);
        z[2][1][0] = 1.5;
        assert_eq!(
            z.to_vec(),
            vec![[[0.0; 2]; 2], [[0.0; 2]; 2], [[0.0, 0.0], [1.5, 0.0]]]
        );
        assert_eq!(
            Column::<[f64; 4]>::filled([2.0; 4], 5).to_vec(),
            vec![[2.0; 4]; 5]
        );
    }
}
