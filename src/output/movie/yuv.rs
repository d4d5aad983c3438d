//! 8-bit sRGB frames to the 4:2:0 Y'CbCr pictures (I420, `yuv420p`) that H.264 encodes.
//!
//! **Matrix.** BT.709 (`Kr = 0.2126`, `Kb = 0.0722`), limited ("TV") range, applied to the
//! stored sRGB codes `R', G', B'` in 0..=255 as they are (no change of transfer function):
//!
//! ```text
//! Y'  = 0.2126 R' + 0.7152 G' + 0.0722 B'
//! Y   = 16  + 219/255 · Y'
//! Cb  = 128 + 224/255 · (B' − Y') / 1.8556
//! Cr  = 128 + 224/255 · (R' − Y') / 1.5748
//! ```
//!
//! each rounded to the nearest code. This is what browsers and players assume for HD video,
//! and the stream and the container say so (BT.709 primaries, transfer and matrix, limited
//! range), so a player shows the PNG's codes back, within the rounding and the compression.
//!
//! **Chroma** is the mean of each 2×2 block of pixels (sited at the block's centre).
//!
//! **Odd sizes.** 4:2:0 needs an even width and height ([`even`]): a frame of odd width gets
//! one more column, a copy of its last one, and an odd height one more row, a copy of its last.
//!
//! **Alpha.** An RGBA frame (rendered with a transparent background) is composited over black
//! in linear light, `encode(decode(c) · α)` per channel: the colour the same film stored
//! without alpha would have had (it stores the premultiplied colour, i.e. over black).
//!
//! Rows are converted in parallel (rayon, two rows of luma and one of chroma a task); nothing
//! is allocated per pixel.

use rayon::prelude::*;

use crate::output::image::{srgb_decode, srgb_encode};

const KR: f32 = 0.2126;
const KB: f32 = 0.0722;
const KG: f32 = 1.0 - KR - KB;

/// `n` rounded up to an even number.
pub const fn even(n: u32) -> u32 {
    n + (n & 1)
}

/// A 4:2:0 picture in three planes: luma `width × height`, each chroma plane
/// `width/2 × height/2`; width and height even, no padding between rows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct I420 {
    pub width: usize,
    pub height: usize,
    pub y: Vec<u8>,
    pub u: Vec<u8>,
    pub v: Vec<u8>,
}

impl I420 {
    /// The picture of an interleaved 8-bit image of `channels` (3: RGB, 4: RGBA) per pixel,
    /// `width × height` pixels, rows without padding (module docs: BT.709, limited range,
    /// padded to even sizes, alpha over black).
    ///
    /// # Panics
    ///
    /// If `channels` is not 3 or 4, a side is zero, or `pixels` is not
    /// `width · height · channels` long (the callers pass decoded images).
    pub fn from_srgb8(pixels: &[u8], channels: usize, width: usize, height: usize) -> I420 {
        assert!(channels == 3 || channels == 4, "{channels} channels");
        assert!(width > 0 && height > 0);
        assert_eq!(pixels.len(), width * height * channels);
        let (w, h) = (width + (width & 1), height + (height & 1));
        let (cw, ch) = (w / 2, h / 2);
        let mut y = vec![0; w * h];
        let mut u = vec![0; cw * ch];
        let mut v = vec![0; cw * ch];
        let over_black = over_black_table();
        // The pixel at (x, y) of the padded picture, alpha composited, as f32 codes.
        let pixel = |x: usize, row: usize| -> [f32; 3] {
            let (x, row) = (x.min(width - 1), row.min(height - 1));
            let p = &pixels[(row * width + x) * channels..][..channels];
            let rgb = [p[0], p[1], p[2]];
            if channels == 3 || p[3] == 255 {
                rgb.map(f32::from)
            } else if p[3] == 0 {
                [0.0; 3]
            } else {
                let a = f32::from(p[3]) / 255.0;
                rgb.map(|c| 255.0 * srgb_encode(over_black[usize::from(c)] * a))
            }
        };
        y.par_chunks_mut(2 * w)
            .zip(u.par_chunks_mut(cw).zip(v.par_chunks_mut(cw)))
            .enumerate()
            .for_each(|(j, (luma, (cb, cr)))| {
                for i in 0..cw {
                    let mut sum = [0.0f32; 3];
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let p = pixel(2 * i + dx, 2 * j + dy);
                        luma[dy * w + 2 * i + dx] = code(16.0 + 219.0 / 255.0 * luminance(p));
                        for c in 0..3 {
                            sum[c] += p[c];
                        }
                    }
                    let mean = sum.map(|s| s * 0.25);
                    let l = luminance(mean);
                    cb[i] = code(128.0 + 224.0 / 255.0 * (mean[2] - l) / (2.0 * (1.0 - KB)));
                    cr[i] = code(128.0 + 224.0 / 255.0 * (mean[0] - l) / (2.0 * (1.0 - KR)));
                }
            });
        I420 {
            width: w,
            height: h,
            y,
            u,
            v,
        }
    }
}

/// `Y'` of sRGB codes.
fn luminance([r, g, b]: [f32; 3]) -> f32 {
    KR * r + KG * g + KB * b
}

/// The nearest 8-bit code.
fn code(value: f32) -> u8 {
    (value + 0.5).clamp(0.0, 255.0) as u8
}

/// The linear value of each 8-bit sRGB code (for compositing alpha).
fn over_black_table() -> [f32; 256] {
    std::array::from_fn(|c| srgb_decode(c as f32 / 255.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference conversion of one colour, in f64.
    fn reference([r, g, b]: [u8; 3]) -> [f64; 3] {
        let (r, g, b) = (f64::from(r), f64::from(g), f64::from(b));
        let l = 0.2126 * r + 0.7152 * g + 0.0722 * b;
        [
            16.0 + 219.0 * l / 255.0,
            128.0 + 224.0 * (b - l) / 1.8556 / 255.0,
            128.0 + 224.0 * (r - l) / 1.5748 / 255.0,
        ]
    }

    #[test]
    fn bt709_limited_range_of_flat_colours() {
        // Black, white and the primaries land on the codes BT.709 gives them.
        let cases: [([u8; 3], [u8; 3]); 5] = [
            ([0, 0, 0], [16, 128, 128]),
            ([255, 255, 255], [235, 128, 128]),
            ([255, 0, 0], [63, 102, 240]),
            ([0, 255, 0], [173, 42, 26]),
            ([0, 0, 255], [32, 240, 118]),
        ];
        for (rgb, want) in cases {
            let pixels: Vec<u8> = std::iter::repeat_n(rgb, 4 * 2).flatten().collect();
            let p = I420::from_srgb8(&pixels, 3, 4, 2);
            assert_eq!((p.width, p.height, p.y.len(), p.u.len()), (4, 2, 8, 2));
            assert!(p.y.iter().all(|&c| c == want[0]), "{rgb:?}: {:?}", p.y);
            assert!(p.u.iter().all(|&c| c == want[1]), "{rgb:?}: {:?}", p.u);
            assert!(p.v.iter().all(|&c| c == want[2]), "{rgb:?}: {:?}", p.v);
        }
        // Any colour is within half a code of the formula.
        for rgb in [[12u8, 200, 77], [250, 128, 3], [90, 90, 91]] {
            let pixels: Vec<u8> = std::iter::repeat_n(rgb, 4).flatten().collect();
            let p = I420::from_srgb8(&pixels, 3, 2, 2);
            let want = reference(rgb);
            for (got, want) in [p.y[0], p.u[0], p.v[0]].iter().zip(want) {
                assert!(
                    (f64::from(*got) - want).abs() <= 0.5,
                    "{rgb:?}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn odd_sizes_repeat_the_last_column_and_row() {
        // 3x3: a grey ramp along x and y; padded to 4x4 with the last column and row copied.
        let mut pixels = Vec::new();
        for row in 0..3u8 {
            for x in 0..3u8 {
                pixels.extend_from_slice(&[30 * x + 60 * row; 3]);
            }
        }
        let p = I420::from_srgb8(&pixels, 3, 3, 3);
        assert_eq!((p.width, p.height), (4, 4));
        for row in 0..4 {
            assert_eq!(p.y[row * 4 + 3], p.y[row * 4 + 2], "row {row}");
        }
        assert_eq!(p.y[12..16], p.y[8..12]);
        assert_eq!((even(161), even(90), even(1)), (162, 90, 2));
    }

    #[test]
    fn alpha_is_composited_over_black_in_linear_light() {
        // Opaque keeps its colour, transparent is black, half alpha is half the linear value.
        let rgba = [
            [200, 100, 50, 255],
            [200, 100, 50, 0],
            [255, 255, 255, 128],
            [255, 255, 255, 128],
        ];
        let pixels: Vec<u8> = rgba.iter().flatten().copied().collect();
        let p = I420::from_srgb8(&pixels, 4, 2, 2);
        assert_eq!(p.y[0], reference([200, 100, 50])[0].round() as u8);
        assert_eq!(p.y[1], 16);
        let half = (255.0 * srgb_encode(128.0 / 255.0)).round() as u8;
        assert_eq!(p.y[2], reference([half; 3])[0].round() as u8);
    }
}
