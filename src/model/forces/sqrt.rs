//! The inverse square root of the spring kernel, in IEEE operations only, so that every copy
//! of the kernel gives the same bits, and the spring length built on it.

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
