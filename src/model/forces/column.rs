//! A batch's per-point columns, stored from a cache-line boundary.
//!
//! A column holds one value a point, the point's quantity in every lane: `[f64; L]` for a
//! coordinate, `[[f64; L]; 2]` for a slot's force (x, y). A `Vec` of them is only as aligned as
//! an `f64`, 8 bytes, and the allocator hands out large blocks 16 bytes past a page boundary.
//! At L = 8, 64 bytes a point, every point's lanes then straddle two cache lines, so every
//! vector load and store of the passes touches two lines. A [`Column`] starts on a 64-byte
//! boundary: at L = 8 each point is one cache line, at L = 4 two points share one. Only the
//! addresses change, never a value or the order of the arithmetic, so the bits stay.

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
    len: usize,
    _values: PhantomData<T>,
}

impl<T: LaneData> Column<T> {
    /// `len` zeros.
    pub fn zeros(len: usize) -> Self {
        let bytes = std::mem::size_of::<T>() * len;
        Self {
            lines: vec![Line([0; 64]); bytes.div_ceil(64)],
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

    /// The values of `values`, in order.
    pub fn from_values(values: impl ExactSizeIterator<Item = T>) -> Self {
        let mut c = Self::zeros(values.len());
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
        // SAFETY: `lines` holds at least len · size_of::<T>() bytes, all initialised, from a
        // 64-byte boundary (no less than T's alignment), and every bit pattern is a T
        // (`LaneData`).
        unsafe { std::slice::from_raw_parts(self.lines.as_ptr().cast::<T>(), self.len) }
    }
}

impl<T: LaneData> DerefMut for Column<T> {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [T] {
        // SAFETY: as in `deref`; `&mut self` makes the borrow unique.
        unsafe { std::slice::from_raw_parts_mut(self.lines.as_mut_ptr().cast::<T>(), self.len) }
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
        let c = Column::<[f64; 8]>::from_values((0..100).map(|k| [k as f64; 8]));
        assert_eq!(c.as_ptr() as usize % 64, 0);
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
