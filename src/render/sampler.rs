//! Deterministic sampling: every random number is a hash of (seed, frame, pixel, sample index,
//! dimension), so a frame's pixels never depend on thread count, tile order or timing
//! (DESIGN §8), and samples are stratified within each pixel.
//!
//! Hash: the 32-bit finalizer of Murmur3 (Appleby) chained over the inputs, which passes
//! avalanche tests well enough for rendering. Stratification: N-rooks (Latin hypercube) over the
//! pixel, with the rows permuted by Kensler's (2013) hashed permutation, so any sample count
//! (not only squares) is stratified in x and in y.

use glam::Vec2;

#[inline]
fn fmix32(mut h: u32) -> u32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^= h >> 16;
    h
}

#[inline]
fn combine(h: u32, v: u32) -> u32 {
    fmix32(h ^ v.wrapping_mul(0x9e37_79b9).wrapping_add(0x7f4a_7c15))
}

/// Where in the frame a sample belongs: the key of every random number it uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampleKey {
    seed: u32,
    frame: u32,
    pixel: u32,
}

impl SampleKey {
    /// The key of pixel `pixel` (row-major index) of frame `frame`.
    pub fn new(seed: u64, frame: i64, pixel: u32) -> Self {
        Self {
            seed: (seed as u32) ^ ((seed >> 32) as u32).rotate_left(7),
            frame: frame as u32 ^ ((frame >> 32) as u32).rotate_left(13),
            pixel,
        }
    }

    #[inline]
    fn hash(&self, sample: u32, dimension: u32) -> u32 {
        let h = combine(0x3c6e_f372, self.seed);
        let h = combine(h, self.frame);
        let h = combine(h, self.pixel);
        let h = combine(h, sample);
        combine(h, dimension)
    }

    /// A uniform number in `[0, 1)` for `(sample, dimension)`.
    #[inline]
    pub fn uniform(&self, sample: u32, dimension: u32) -> f32 {
        // 24 random bits: exactly representable, never 1.0.
        (self.hash(sample, dimension) >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Two uniform numbers in `[0, 1)²` for `(sample, dimension)`, `dimension + 1`.
    #[inline]
    pub fn uniform2(&self, sample: u32, dimension: u32) -> Vec2 {
        Vec2::new(
            self.uniform(sample, dimension),
            self.uniform(sample, dimension + 1),
        )
    }

    /// Sample `sample` of `count` stratified over `[0, 1)`: each of the `count` strata holds
    /// exactly one sample, the strata shuffled by a permutation keyed by `dimension` (so the
    /// strata are not correlated with another decision's columns or rows) and jittered by
    /// `dimension + 1`.
    #[inline]
    pub fn stratified1(&self, sample: u32, count: u32, dimension: u32) -> f32 {
        let count = count.max(1);
        let stratum = permute(sample % count, count, self.hash(0, dimension));
        // The sum rounds up to `count` for large counts: keep the result below 1.
        ((stratum as f32 + self.uniform(sample, dimension + 1)) / count as f32)
            .min(1.0 - f32::EPSILON / 2.0)
    }

    /// Sample `sample` of `count` stratified over the unit square (N-rooks): each of the
    /// `count` columns and each of the `count` rows holds exactly one sample. `dimension` keys
    /// the strata permutation and the jitter, so different uses (pixel position, lens, light)
    /// are decorrelated.
    #[inline]
    pub fn stratified2(&self, sample: u32, count: u32, dimension: u32) -> Vec2 {
        let count = count.max(1);
        let row = permute(sample % count, count, self.hash(0, dimension));
        let jitter = self.uniform2(sample, dimension + 1);
        Vec2::new((sample % count) as f32 + jitter.x, row as f32 + jitter.y) / count as f32
    }
}

/// Kensler's (2013, "Correlated Multi-Jittered Sampling") hashed permutation: element `i` of a
/// pseudo-random permutation of `0..n` chosen by `key`. Bijective for each `(n, key)`.
pub fn permute(mut i: u32, n: u32, key: u32) -> u32 {
    if n <= 1 {
        return 0;
    }
    let mut w = n - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= key;
        i = i.wrapping_mul(0xe170_893d);
        i ^= key >> 16;
        i ^= (i & w) >> 4;
        i ^= key >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= key >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | key >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < n {
            break;
        }
    }
    (i.wrapping_add(key)) % n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_in_range() {
        let k = SampleKey::new(7, 12, 345);
        assert_eq!(k.uniform(3, 1), SampleKey::new(7, 12, 345).uniform(3, 1));
        assert_ne!(k.uniform(3, 1), SampleKey::new(8, 12, 345).uniform(3, 1));
        assert_ne!(k.uniform(3, 1), SampleKey::new(7, 13, 345).uniform(3, 1));
        let mut sum = 0.0;
        for s in 0..10_000 {
            let u = k.uniform(s, 0);
            assert!((0.0..1.0).contains(&u));
            sum += u as f64;
        }
        assert!((sum / 10_000.0 - 0.5).abs() < 0.02);
    }

    #[test]
    fn permute_is_a_permutation() {
        for n in [1u32, 2, 3, 7, 16, 33, 100] {
            for key in [0u32, 1, 0xdead_beef] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let p = permute(i, n, key);
                    assert!(p < n && !seen[p as usize]);
                    seen[p as usize] = true;
                }
            }
        }
    }

    #[test]
    fn stratified1_has_one_sample_per_stratum() {
        let k = SampleKey::new(1, 2, 3);
        for n in [1u32, 2, 5, 8, 13, 256] {
            let mut strata = vec![0; n as usize];
            for s in 0..n {
                let u = k.stratified1(s, n, 6);
                assert!((0.0..1.0).contains(&u));
                strata[(u * n as f32) as usize] += 1;
            }
            assert!(strata.iter().all(|&c| c == 1), "{n}");
        }
    }

    #[test]
    fn stratified_has_one_sample_per_row_and_column() {
        let k = SampleKey::new(1, 2, 3);
        for n in [1u32, 2, 5, 8, 13] {
            let mut cols = vec![0; n as usize];
            let mut rows = vec![0; n as usize];
            for s in 0..n {
                let p = k.stratified2(s, n, 4);
                assert!(p.x >= 0.0 && p.x < 1.0 && p.y >= 0.0 && p.y < 1.0);
                cols[(p.x * n as f32) as usize] += 1;
                rows[(p.y * n as f32) as usize] += 1;
            }
            assert!(
                cols.iter().all(|&c| c == 1) && rows.iter().all(|&r| r == 1),
                "{n}"
            );
        }
    }
}
