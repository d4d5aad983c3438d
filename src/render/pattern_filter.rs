//! Box-filtered procedural patterns: the mean of a pattern over the box that holds a pixel's
//! footprint (`differential.rs`), in closed form, so that a distant checkerboard is its mean
//! grey at one sample instead of noise that changes every frame.
//!
//! Checker and stripes are products of square waves `s(x) = (−1)^⌊x⌋` (+1 on the albedo's cells),
//! one per axis: a checker is `s(x) s(y) s(z)` (the parity of the cell's index sum) and stripes one
//! `s`. The mean of a product of functions of separate axes over an axis-aligned box is the
//! product of the means, and the mean of `s` over `[x − h, x + h]` is
//! `(S(x + h) − S(x − h)) / 2h` with `S`, the integral of `s` from 0, the triangle wave
//! `1 − |(x mod 2) − 1|` (the box-filtered checkerboard of pbrt, Pharr, Jakob & Humphreys,
//! "Physically Based Rendering", §10.5, in three dimensions). A box that holds no cell boundary
//! takes the point value, computed as the unfiltered pattern computes it, so a footprint smaller
//! than the cells leaves the pixels of today's renders as they were.
//!
//! The uv grid is point-sampled: hits carry no uv derivatives, so its footprint in uv is not
//! known (ARCHITECTURE.md, "Filtered patterns").

use glam::Vec3A;

/// The half-extents of the box a pattern is averaged over, per axis, in object and world space
/// (zero: the pattern's value at the point).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatternExtent {
    pub object: Vec3A,
    pub world: Vec3A,
}

impl PatternExtent {
    /// No footprint: patterns are evaluated at the point.
    pub const POINT: PatternExtent = PatternExtent {
        object: Vec3A::ZERO,
        world: Vec3A::ZERO,
    };
}

/// `s(x) = (−1)^⌊x⌋`, from the cell index as the unfiltered pattern computes it.
#[inline]
pub fn square_wave(x: f32) -> f32 {
    if (x.floor() as i64).rem_euclid(2) == 0 {
        1.0
    } else {
        -1.0
    }
}

/// `S(x) = ∫₀ˣ s(u) du`, the triangle wave of period 2 between 0 and 1.
#[inline]
fn square_wave_integral(x: f64) -> f64 {
    1.0 - (x.rem_euclid(2.0) - 1.0).abs()
}

/// The mean of `s` over `[x − h, x + h]` (`h ≥ 0`), in `[−1, 1]`: exactly `s(x)` when the interval
/// holds no cell boundary (then `h` may be zero), else the closed form in f64 (no cancellation for
/// cells far from the origin).
#[inline]
pub fn box_square_wave(x: f32, h: f32) -> f32 {
    if !(h > 0.0) || (x - h).floor() == (x + h).floor() {
        return square_wave(x);
    }
    let (x, h) = (f64::from(x), f64::from(h));
    let mean = (square_wave_integral(x + h) - square_wave_integral(x - h)) / (2.0 * h);
    mean.clamp(-1.0, 1.0) as f32
}

/// [`box_square_wave`] on three axes at once, bit for bit: the cells' floors are taken in vector
/// registers (a scalar `floor` is a library call on baseline x86-64), and only an axis whose
/// interval holds a cell boundary takes the closed form.
#[inline]
pub fn box_square_wave3(x: Vec3A, h: Vec3A) -> Vec3A {
    let cell = x.floor();
    let lo = (x - h).floor();
    let hi = (x + h).floor();
    let axis = |i: usize| {
        if !(h[i] > 0.0) || lo[i] == hi[i] {
            if (cell[i] as i64).rem_euclid(2) == 0 {
                1.0
            } else {
                -1.0
            }
        } else {
            let (x, h) = (f64::from(x[i]), f64::from(h[i]));
            let mean = (square_wave_integral(x + h) - square_wave_integral(x - h)) / (2.0 * h);
            mean.clamp(-1.0, 1.0) as f32
        }
    };
    Vec3A::new(axis(0), axis(1), axis(2))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mean of a function over `[x − h, x + h]` by the midpoint rule with `n` samples.
    fn supersampled(f: impl Fn(f64) -> f64, x: f64, h: f64, n: usize) -> f64 {
        (0..n)
            .map(|i| f(x - h + 2.0 * h * (i as f64 + 0.5) / n as f64))
            .sum::<f64>()
            / n as f64
    }

    /// The closed-form box-filtered square wave equals the supersampled footprint to 1e-3 over
    /// widths from a tenth of a cell to many cells, cells near and far from the origin.
    #[test]
    fn box_filtered_square_wave_equals_a_4096_sample_footprint() {
        let s = |u: f64| {
            if (u.floor() as i64).rem_euclid(2) == 0 {
                1.0
            } else {
                -1.0
            }
        };
        for &x in &[0.3f32, 0.97, 1.5, -2.25, 17.1, -123.45, 1000.6] {
            for &h in &[0.05f32, 0.1, 0.3, 0.5, 0.99, 1.0, 1.7, 3.3, 10.0] {
                let got = f64::from(box_square_wave(x, h));
                let want = supersampled(s, f64::from(x), f64::from(h), 4096);
                assert!((got - want).abs() < 1e-3, "x {x} h {h}: {got} vs {want}");
            }
        }
    }

    /// The three-dimensional checker is the product of its axes' means: checked against a 4096-
    /// sample (16³) supersampled box of the parity function.
    #[test]
    fn box_filtered_checker_is_the_product_of_its_axes() {
        let parity = |p: [f64; 3]| {
            let k: i64 = p.iter().map(|c| c.floor() as i64).sum();
            if k.rem_euclid(2) == 0 { 1.0 } else { -1.0 }
        };
        let n = 16;
        for (c, h) in [
            ([0.3f32, 0.7, 0.2], [0.4f32, 0.6, 0.25]),
            ([5.5, -0.2, 2.9], [1.3, 0.05, 0.2]),
        ] {
            let got: f32 = (0..3).map(|i| box_square_wave(c[i], h[i])).product();
            let mut sum = 0.0;
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        let at = |a: usize, idx: usize| {
                            f64::from(c[a]) - f64::from(h[a])
                                + 2.0 * f64::from(h[a]) * (idx as f64 + 0.5) / n as f64
                        };
                        sum += parity([at(0, i), at(1, j), at(2, k)]);
                    }
                }
            }
            let want = sum / (n * n * n) as f64;
            // 16 samples an axis: the midpoint rule's error is at most 1/16 of a boundary's jump
            // per axis, so compare the closed form with the 1D references' product instead.
            let s = |u: f64| {
                if (u.floor() as i64).rem_euclid(2) == 0 {
                    1.0
                } else {
                    -1.0
                }
            };
            let product: f64 = (0..3)
                .map(|a| supersampled(s, f64::from(c[a]), f64::from(h[a]), 4096))
                .product();
            assert!(
                (f64::from(got) - product).abs() < 1e-3,
                "{got} vs {product}"
            );
            assert!((want - product).abs() < 0.1, "{want} vs {product}");
        }
    }

    #[test]
    fn three_axes_at_once_are_the_scalar_filter_bit_for_bit() {
        let xs = [0.3f32, -0.97, 1.5, -2.25, 17.1, 1000.6, 0.0, -1.0];
        let hs = [0.0f32, 0.05, 0.49, 0.5, 1.7, 10.0, 1e-7, 3.0];
        for i in 0..xs.len() {
            let x = Vec3A::new(xs[i], xs[(i + 3) % 8], xs[(i + 5) % 8]);
            let h = Vec3A::new(hs[i], hs[(i + 1) % 8], hs[(i + 6) % 8]);
            let v = box_square_wave3(x, h);
            for a in 0..3 {
                assert_eq!(
                    v[a].to_bits(),
                    box_square_wave(x[a], h[a]).to_bits(),
                    "{x} {h}"
                );
            }
        }
    }

    #[test]
    fn a_box_inside_one_cell_is_the_point_value() {
        assert_eq!(box_square_wave(0.5, 0.2), 1.0);
        assert_eq!(box_square_wave(1.5, 0.49), -1.0);
        assert_eq!(box_square_wave(1.5, 0.0), -1.0);
        assert_eq!(box_square_wave(-0.5, 0.0), -1.0);
        // A wide box is the wave's mean, zero.
        assert!(box_square_wave(0.3, 1000.0).abs() < 1e-3);
    }
}
