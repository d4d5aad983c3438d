//! Tests of the sRGB curve: end points and knee, monotony, round trips, and the 8-bit table.

use super::*;
use crate::output::image::png::{
    SRGB8_BUCKETS, SRGB8_FIRST_BUCKET, encode_channel, encode_channel_8, srgb8_table,
};

#[test]
fn srgb_end_points_and_knee() {
    assert_eq!(srgb_encode(0.0), 0.0);
    assert_eq!(srgb_decode(0.0), 0.0);
    assert!((srgb_encode(1.0) - 1.0).abs() < 1e-6);
    assert!((srgb_decode(1.0) - 1.0).abs() < 1e-6);
    // At the knee both segments agree to the precision of the standard's constants.
    let linear_side = 12.92 * 0.003_130_8_f32;
    let power_side = 1.055 * 0.003_130_8_f32.powf(1.0 / 2.4) - 0.055;
    assert!((linear_side - power_side).abs() < 1e-6);
    assert!((srgb_encode(0.003_130_8) - 0.040_45).abs() < 1e-6);
    assert!((srgb_decode(0.040_45) - 0.003_130_8).abs() < 1e-7);
    // Just below the knee the curve is the linear segment, just above the power one.
    assert_eq!(srgb_encode(0.002), 12.92 * 0.002);
    assert_eq!(srgb_decode(0.02), 0.02 / 12.92);
    assert!((srgb_encode(0.5) - 0.735_356_7).abs() < 1e-6);
    assert!((srgb_decode(0.5) - 0.214_041_14).abs() < 1e-6);
    // Not a 2.2 gamma: that would give 0.7297 for 0.5.
    assert!((srgb_encode(0.5) - 0.5f32.powf(1.0 / 2.2)).abs() > 5e-3);
}

#[test]
fn srgb_is_monotone() {
    // Every float around both knees, then a dense sweep of [0, 1]. The encoding steps down once,
    // by the standard's own 2.6e-8 mismatch at the knee (see srgb_encode); nowhere else.
    let knee = 0.003_130_8_f32;
    for (around, f) in [
        (knee, srgb_encode as fn(f32) -> f32),
        (0.040_45, srgb_decode),
    ] {
        let mut x = f32::from_bits(around.to_bits() - 2000);
        let mut previous = f(x);
        for _ in 0..4000 {
            let next = f32::from_bits(x.to_bits() + 1);
            let y = f(next);
            if x == knee && around == knee {
                assert!(y < previous && previous - y < 3e-8, "the knee step");
            } else {
                assert!(y >= previous, "not monotone at {next}");
            }
            (x, previous) = (next, y);
        }
    }
    for f in [srgb_encode as fn(f32) -> f32, srgb_decode] {
        let mut previous = f(0.0);
        for i in 1..=1_000_000 {
            let y = f(i as f32 / 1_000_000.0);
            assert!(y >= previous, "not monotone at {i}e-6");
            previous = y;
        }
    }
    // The codes are monotone, the knee included.
    for max in [255.0, 65535.0] {
        let mut x = f32::from_bits(knee.to_bits() - 100_000);
        let mut previous = encode_channel(x, max);
        for _ in 0..200_000 {
            x = f32::from_bits(x.to_bits() + 1);
            let c = encode_channel(x, max);
            assert!(c >= previous, "code not monotone at {x}");
            previous = c;
        }
        let mut previous = 0;
        for i in 0..=2_000_000 {
            let c = encode_channel(i as f32 / 2_000_000.0, max);
            assert!(c >= previous);
            previous = c;
        }
        assert_eq!(previous as f32, max);
    }
}

#[test]
fn srgb_round_trips() {
    for i in 0..=10_000 {
        let x = i as f32 / 10_000.0;
        let there_and_back = srgb_decode(srgb_encode(x));
        assert!((there_and_back - x).abs() <= 2e-6 * x.max(1e-3), "{x}");
        let back_and_there = srgb_encode(srgb_decode(x));
        assert!((back_and_there - x).abs() <= 2e-6, "{x}");
    }
}

#[test]
fn srgb8_table_matches_the_formula() {
    let check = |v: f32| {
        assert_eq!(
            u32::from(encode_channel_8(v)),
            encode_channel(v, 255.0),
            "at {v} ({:#x})",
            v.to_bits()
        );
    };
    // Every bucket's first and last floats and its threshold's neighbours.
    for i in 0..SRGB8_BUCKETS {
        let first = ((SRGB8_FIRST_BUCKET + i) << 15) as u32;
        for bits in [first, first + 1, first + (1 << 15) - 1] {
            check(f32::from_bits(bits));
        }
        let threshold = srgb8_table()[i].0;
        if threshold.is_finite() {
            for d in [-1i32, 0, 1] {
                check(f32::from_bits((threshold.to_bits() as i32 + d) as u32));
            }
        }
    }
    // Every 37th float in [0, 1], out-of-range values, the knee.
    let mut bits = 0u32;
    while bits <= 1.0f32.to_bits() {
        check(f32::from_bits(bits));
        bits += 37;
    }
    for v in [
        -0.0,
        -1.0,
        1.5,
        f32::INFINITY,
        f32::NEG_INFINITY,
        0.003_130_8,
        1e-30,
        0.0,
    ] {
        check(v);
    }
    assert_eq!(encode_channel_8(f32::NAN), 0);
}
