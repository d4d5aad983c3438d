//! Which random dimension each decision of a camera sample uses.
//!
//! A random number is `hash(seed, frame, pixel, sample, dimension)` ([`SampleKey`]); two
//! decisions of one sample that read the same dimension get the same number, and are then
//! correlated (shadows that move together, AO rays that coincide). Every decision here reads two
//! consecutive dimensions (`uniform2(d)` reads `d` and `d + 1`; `stratified2(d)` reads `d`
//! for its permutation and `d + 1`, `d + 2` for the jitter), and no two decisions of a sample
//! share one, whatever the number of lights, of AO rays and the depth (up to
//! [`MAX_DEPTH`](super::frame::MAX_DEPTH)).
//!
//! The layout (u32 dimensions):
//!
//! | dimensions | decision |
//! |---|---|
//! | 0–2 | [`PIXEL`]: the sample's position in the pixel (the renderer's) |
//! | 3–5 | [`LENS`]: the point on the lens (the renderer's) |
//! | 6–7 | [`TIME`]: the sample's instant in the shutter interval (the renderer's, with the shutter open) |
//! | `b + 2i`, `i < 20` | [`light`]: area light `i` at depth `d`, where `b = 8 + 64 d` |
//! | `b + 40 + 2k`, `k < 12` | [`ambient_occlusion`]: AO ray `k` at depth `d` |
//! | `2³⁰ + 4 (65 n + d) + 2 j` | the rest ([`OVERFLOW`]): light `n ≥ 20` (`j = 0`) or AO ray `n ≥ 12` (`j = 1`) at depth `d` |
//!
//! The blocks of 64 per depth (from 8, ending at `8 + 64 · 65 = 4168`) are the renderer's
//! original layout, kept so that every frame with at most 20 lights and 12 AO rays renders the
//! same pixels as before; the decisions that did not fit (they used to share dimensions: light
//! 20 with AO, light 32 with the next depth, AO ray `k` with ray `k + 12`) go to the overflow
//! range, where `(n, d, j)` ↦ `4 (65 n + d) + 2 j` is injective for `d < 65` and never reaches
//! below `2³⁰`. It stays below `2³²` for `n <` [`MAX_OVERFLOW_INDEX`] (about 12 million); past
//! that (more lights than any frame can shade) dimensions wrap around and may repeat.
//!
//! [`SampleKey`]: super::sampler::SampleKey

use super::frame::MAX_DEPTH;

/// First of the pixel position's three dimensions.
pub const PIXEL: u32 = 0;
/// First of the lens position's three dimensions.
pub const LENS: u32 = 3;
/// First of the shutter time's two dimensions (read only with the shutter open, so frames with
/// it closed keep their pixels).
pub const TIME: u32 = 6;
/// The first dimension of depth 0's block.
const FIRST_BLOCK: u32 = 8;
/// Dimensions per depth in the blocks.
const BLOCK: u32 = 64;
/// Lights with dimensions in the blocks.
const BLOCK_LIGHTS: u32 = 20;
/// Offset of the AO rays in a block.
const BLOCK_AO: u32 = 2 * BLOCK_LIGHTS;
/// AO rays with dimensions in the blocks.
const BLOCK_AO_RAYS: u32 = (BLOCK - BLOCK_AO) / 2;
/// The first dimension of the overflow range.
pub const OVERFLOW: u32 = 1 << 30;
/// Depths the overflow range has room for.
const DEPTHS: u32 = MAX_DEPTH + 1;
/// The overflow index (light or AO ray) below which overflow dimensions are distinct.
pub const MAX_OVERFLOW_INDEX: u32 = ((u32::MAX - OVERFLOW) as u64 / (4 * DEPTHS as u64)) as u32;

// The blocks end below the overflow range.
const _: () = assert!(FIRST_BLOCK + DEPTHS * BLOCK <= OVERFLOW);

/// Light or AO ray `index` of depth `depth` in the overflow range; `kind` 0 for lights, 1 for AO.
#[inline]
fn overflow(depth: u32, kind: u32, index: u32) -> u32 {
    let slot = index.wrapping_mul(DEPTHS).wrapping_add(depth);
    OVERFLOW
        .wrapping_add(slot.wrapping_mul(4))
        .wrapping_add(2 * kind)
}

/// The first of the two dimensions that sample area light `light` (its index in the frame's
/// lights) at a hit of depth `depth` (0: the camera ray's).
#[inline]
pub fn light(depth: u32, light: u32) -> u32 {
    if light < BLOCK_LIGHTS {
        FIRST_BLOCK + depth * BLOCK + 2 * light
    } else {
        overflow(depth, 0, light)
    }
}

/// The first of the two dimensions of ambient-occlusion ray `ray` at a hit of depth `depth`.
#[inline]
pub fn ambient_occlusion(depth: u32, ray: u32) -> u32 {
    if ray < BLOCK_AO_RAYS {
        FIRST_BLOCK + depth * BLOCK + BLOCK_AO + 2 * ray
    } else {
        overflow(depth, 1, ray)
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;

    /// Every dimension a sample can read with 40 lights, 1024 AO rays and every depth, with the
    /// decision that reads it: no dimension is read by two decisions.
    #[test]
    fn no_two_decisions_share_a_dimension() {
        let mut owner: HashMap<u32, String> = HashMap::new();
        let mut claim = |first: u32, count: u32, what: String| {
            for d in first..first + count {
                if let Some(other) = owner.insert(d, what.clone()) {
                    panic!("dimension {d}: {other} and {what}");
                }
            }
        };
        claim(PIXEL, 3, "pixel".into());
        claim(LENS, 3, "lens".into());
        claim(TIME, 2, "time".into());
        for depth in 0..=MAX_DEPTH {
            for i in 0..40 {
                claim(light(depth, i), 2, format!("light {i} at depth {depth}"));
            }
            for k in 0..1024 {
                claim(
                    ambient_occlusion(depth, k),
                    2,
                    format!("AO {k} at depth {depth}"),
                );
            }
        }
        assert_eq!(owner.len(), 8 + 2 * 65 * (40 + 1024));
        // The largest indices stay distinct and below 2³².
        let top = [
            overflow(MAX_DEPTH, 1, MAX_OVERFLOW_INDEX - 1),
            overflow(MAX_DEPTH, 0, MAX_OVERFLOW_INDEX - 1),
        ];
        assert!(top[0] > top[1] && top[0].checked_add(1).is_some());
        assert!(overflow(0, 0, BLOCK_LIGHTS) >= OVERFLOW);
    }

    /// The dimensions the renderer used before the overflow range existed, for the decisions
    /// that did not collide: frames of up to 20 lights and 12 AO rays render as before.
    #[test]
    fn the_original_layout_is_kept_where_it_did_not_collide() {
        for depth in 0..=MAX_DEPTH {
            let dim0 = 8 + depth * 64;
            for i in 0..20 {
                assert_eq!(light(depth, i), dim0 + 2 * i);
            }
            for k in 0..12 {
                assert_eq!(ambient_occlusion(depth, k), dim0 + 40 + 2 * k);
            }
        }
        assert_eq!((PIXEL, LENS), (0, 3));
    }
}
