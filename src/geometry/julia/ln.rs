//! The natural logarithm of the distance estimate, written out so that one lane of the vector
//! form ([`ln8`]) and the scalar form ([`ln`]) perform the same IEEE operations in the same order:
//! the two agree bit for bit, on every CPU, whatever libm it links (glibc picks an FMA variant of
//! `logf` at run time on CPUs that have FMA, whose last bit can differ from the plain one).
//!
//! The method is the classic one (Cody & Waite 1980; Tang 1990; fdlibm's `logf`): write
//! `x = 2ᵏ m` with `m` in `[√½, √2)`, so that `s = (m − 1) / (m + 1)` lies in
//! `[−0.1716, 0.1716]`, and `ln m = 2 atanh s = 2 (s + s³/3 + s⁵/5 + s⁷/7 + s⁹/9 + …)`,
//! truncated after `s⁹` (the next term is below 4e-10 of the sum); then
//! `ln x = k ln2_hi + (ln m + k ln2_lo)`, with `ln 2` split so that `k ln2_hi` is exact.
//! Measured against f64 (tests): within 2 ulp of the correctly rounded logarithm.
//!
//! Preconditions: `x` finite; values below `f32::MIN_POSITIVE` (zero and subnormals) are taken
//! as `f32::MIN_POSITIVE` (`ln` = −87.34), which the estimate multiplies by a zero `|z| / |z'|`.
//!
//! Nothing here allocates, locks or dispatches dynamically.

use wide::{f32x8, i32x8};

/// `ln 2` split: `LN2_HI` has its low 12 bits zero, so `k · LN2_HI` is exact for `|k| < 2¹²`.
const LN2_HI: f32 = 0.693_145_75;
const LN2_LO: f32 = 1.428_606_8e-6;
/// The bits of `√½` (rounded down): mantissas at or above it stay, below it borrow an exponent.
const SQRT_HALF_BITS: i32 = 0x3F35_04F3;
/// `1 / (2k + 1)` for the atanh series.
const C3: f32 = 1.0 / 3.0;
const C5: f32 = 1.0 / 5.0;
const C7: f32 = 1.0 / 7.0;
const C9: f32 = 1.0 / 9.0;

/// `ln x` for finite `x` (module docs).
#[inline(always)]
pub(super) fn ln(x: f32) -> f32 {
    let x = x.max(f32::MIN_POSITIVE);
    let bits = x.to_bits() as i32;
    // k: x = 2^k m with m in [sqrt(1/2), sqrt(2)).
    let k = (bits - SQRT_HALF_BITS) >> 23;
    let m = f32::from_bits((bits - (k << 23)) as u32);
    let kf = k as f32;
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let poly = s2 * (C3 + s2 * (C5 + s2 * (C7 + s2 * C9)));
    let ln_m = 2.0 * (s + s * poly);
    kf * LN2_HI + (ln_m + kf * LN2_LO)
}

/// [`ln`] on eight lanes, lane for lane the same operations.
#[inline(always)]
pub(super) fn ln8(x: f32x8) -> f32x8 {
    let x = x.max(f32x8::splat(f32::MIN_POSITIVE));
    let bits: i32x8 = wide::bytemuck::cast(x);
    let k = (bits - i32x8::splat(SQRT_HALF_BITS)) >> 23;
    let m: f32x8 = wide::bytemuck::cast(bits - (k << 23));
    // k as f32, exactly: 1.5 · 2²³ + k has k in its low mantissa bits (|k| < 2²²).
    let magic: f32x8 = wide::bytemuck::cast(k + i32x8::splat(0x4B40_0000));
    let kf = magic - f32x8::splat(12_582_912.0);
    let one = f32x8::splat(1.0);
    let s = (m - one) / (m + one);
    let s2 = s * s;
    let poly = s2
        * (f32x8::splat(C3)
            + s2 * (f32x8::splat(C5) + s2 * (f32x8::splat(C7) + s2 * f32x8::splat(C9))));
    let ln_m = f32x8::splat(2.0) * (s + s * poly);
    kf * f32x8::splat(LN2_HI) + (ln_m + kf * f32x8::splat(LN2_LO))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ulps between `a` and the f64 value `b` rounded to f32.
    fn ulps(a: f32, b: f64) -> u32 {
        let b = b as f32;
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs() as u32
    }

    #[test]
    fn ln_is_within_two_ulp_of_f64_and_lanes_match_the_scalar() {
        let mut worst = 0;
        let mut x = 1e-37f32;
        let mut batch = [0.0f32; 8];
        let mut n = 0;
        while x < 1e37 {
            let want = f64::from(x).ln();
            let got = ln(x);
            // Near x = 1 the result is tiny: compare absolutely there.
            if (x - 1.0).abs() > 1e-3 {
                worst = worst.max(ulps(got, want));
            } else {
                assert!((f64::from(got) - want).abs() < 1e-9, "{x}: {got} vs {want}");
            }
            batch[n % 8] = x;
            n += 1;
            if n % 8 == 0 {
                let lanes = ln8(f32x8::from(batch)).to_array();
                for (l, &v) in batch.iter().enumerate() {
                    assert_eq!(lanes[l].to_bits(), ln(v).to_bits(), "{v}");
                }
            }
            x = f32::from_bits(x.to_bits() + 9973);
        }
        assert!(worst <= 2, "worst {worst} ulp");
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(ln(0.0), ln(f32::MIN_POSITIVE));
        assert_eq!(ln(1e-40), ln(f32::MIN_POSITIVE));
        println!("ln: {n} values, worst {worst} ulp against f64");
    }
}
