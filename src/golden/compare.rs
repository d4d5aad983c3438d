//! The per-pixel rule, the metrics and the verdict of one image pair (module docs of
//! [`crate::golden`]).

use std::fmt;

use rayon::prelude::*;

use super::image::{Image, mismatch};

/// The default `fail` and `warn` thresholds: a little more than one 8-bit code (1/255 ≈
/// 0.00392), so that a PNG off by one code passes and one off by two fails.
pub const DEFAULT_FAIL: f32 = 0.004;

/// When an image pair warns or fails. Percentages are percent (0 to 100), as `idiff`'s options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// A pixel fails when any channel differs by more than this.
    pub fail: f32,
    /// The image fails when more than this percentage of its pixels fail.
    pub fail_percent: f32,
    /// The image fails when any value differs by more than this (`f32::INFINITY`: never).
    pub hard_fail: f32,
    /// A pixel warns when any channel differs by more than this.
    pub warn: f32,
    /// The image warns when more than this percentage of its pixels warn.
    pub warn_percent: f32,
}

impl Default for Thresholds {
    /// `fail` and `warn` [`DEFAULT_FAIL`], both percentages 0, `hard_fail` infinite.
    fn default() -> Self {
        Thresholds {
            fail: DEFAULT_FAIL,
            fail_percent: 0.0,
            hard_fail: f32::INFINITY,
            warn: DEFAULT_FAIL,
            warn_percent: 0.0,
        }
    }
}

impl Thresholds {
    /// Checks that the thresholds mean something: `fail` and `warn` finite and at least 0,
    /// `hard_fail` at least 0 (infinity allowed), percentages within 0..=100. The message
    /// names the option (`--fail`, ...).
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [("--fail", self.fail), ("--warn", self.warn)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} {v}: expected a finite value of at least 0"));
            }
        }
        if !(self.hard_fail >= 0.0) {
            return Err(format!(
                "--hardfail {}: expected a value of at least 0 (or inf)",
                self.hard_fail
            ));
        }
        for (name, v) in [
            ("--failpercent", self.fail_percent),
            ("--warnpercent", self.warn_percent),
        ] {
            if !(0.0..=100.0).contains(&v) {
                return Err(format!("{name} {v}: expected a percentage from 0 to 100"));
            }
        }
        Ok(())
    }
}

/// The verdict on an image pair or a set; ordered from best to worst, so a set's verdict is
/// the maximum of its images'.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Verdict {
    Pass,
    Warning,
    Failure,
}

impl Verdict {
    /// `"PASS"`, `"WARNING"` or `"FAILURE"`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Pass => "PASS",
            Verdict::Warning => "WARNING",
            Verdict::Failure => "FAILURE",
        }
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The name of channel `c`: R, G, B, A.
pub fn channel_name(c: usize) -> &'static str {
    ["R", "G", "B", "A"].get(c).copied().unwrap_or("?")
}

/// What [`compare_images`] found.
///
/// When the images could not be compared value by value (sizes, channels or encodings
/// differ), `width`, `height` and `channels` are the golden's, the metrics are NaN, the counts
/// 0, the verdict [`Verdict::Failure`] and `reason` says why.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    pub width: u32,
    pub height: u32,
    pub channels: usize,
    /// Mean absolute difference over the compared values whose two sides are finite (NaN when
    /// there are none).
    pub mean_error: f64,
    /// Root mean square difference over the same values.
    pub rms: f64,
    /// `10 log10(1 / MSE)` in dB, peak 1.0; `+inf` when the images are equal.
    pub psnr: f64,
    /// The largest absolute difference of a value whose two sides are finite (0 for equal
    /// images; NaN only when the images were not compared).
    pub max_error: f32,
    /// Where it is: pixel `x`, `y` and channel (0 R, 1 G, 2 B, 3 A); `None` when `max_error`
    /// is 0.
    pub max_at: Option<(u32, u32, usize)>,
    /// The golden's value there (0 when `max_at` is `None`).
    pub golden_value: f32,
    /// The actual image's value there (0 when `max_at` is `None`).
    pub actual_value: f32,
    /// Pixels with a channel that differs by more than `warn`, or with a non-finite value.
    pub warn_pixels: u64,
    /// Pixels with a channel that differs by more than `fail`, or with a non-finite value.
    pub fail_pixels: u64,
    /// Pixels with a NaN or infinite value in either image.
    pub non_finite: u64,
    pub verdict: Verdict,
    /// Why the verdict is not [`Verdict::Pass`] (every reason, `; `-separated); `None` on a
    /// pass.
    pub reason: Option<String>,
}

impl Comparison {
    /// Pixels in the image (of the golden, when the sizes differ).
    pub fn pixel_count(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height)
    }

    /// `warn_pixels` as a percentage of the pixels.
    pub fn warn_percent(&self) -> f64 {
        percent(self.warn_pixels, self.pixel_count())
    }

    /// `fail_pixels` as a percentage of the pixels.
    pub fn fail_percent(&self) -> f64 {
        percent(self.fail_pixels, self.pixel_count())
    }

    /// Whether the images were compared value by value (not a size, channel or encoding
    /// mismatch).
    pub fn compared(&self) -> bool {
        !self.max_error.is_nan()
    }

    fn not_comparable(golden: &Image, reason: String) -> Comparison {
        Comparison {
            width: golden.width(),
            height: golden.height(),
            channels: golden.channels(),
            mean_error: f64::NAN,
            rms: f64::NAN,
            psnr: f64::NAN,
            max_error: f32::NAN,
            max_at: None,
            golden_value: 0.0,
            actual_value: 0.0,
            warn_pixels: 0,
            fail_pixels: 0,
            non_finite: 0,
            verdict: Verdict::Failure,
            reason: Some(reason),
        }
    }
}

fn percent(part: u64, whole: u64) -> f64 {
    if whole == 0 {
        0.0
    } else {
        100.0 * part as f64 / whole as f64
    }
}

/// A percentage for messages: up to four decimals, trailing zeros dropped.
pub fn format_percent(p: f64) -> String {
    let s = format!("{p:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("{s}%")
}

/// Compares two images value by value under `thresholds` (module docs of [`crate::golden`]).
///
/// One pass over the values, in parallel over blocks of rows (the result does not depend on
/// the thread count), no allocation per pixel: a 1280×720 RGBA pair takes a few milliseconds. The thresholds are taken as given (see [`Thresholds::validate`]).
pub fn compare_images(golden: &Image, actual: &Image, thresholds: &Thresholds) -> Comparison {
    if let Some(reason) = mismatch(golden, actual) {
        return Comparison::not_comparable(golden, reason);
    }
    let n = golden.channels();
    let width = golden.width() as usize;
    let (warn, fail) = (f64::from(thresholds.warn), f64::from(thresholds.fail));

    // Blocks of rows in parallel, merged in order: the block size does not depend on the
    // thread count, so neither do the sums.
    let block = BLOCK_ROWS * width * n;
    let scans: Vec<Scan> = golden
        .data()
        .par_chunks(block)
        .zip(actual.data().par_chunks(block))
        .enumerate()
        .map(|(b, (g, a))| {
            let mut s = if n == 4 {
                scan::<4>(g, a, warn, fail)
            } else {
                scan::<3>(g, a, warn, fail)
            };
            s.offset(b * block);
            s
        })
        .collect();
    let scan = scans.into_iter().fold(Scan::default(), Scan::merge);
    let Scan {
        sum_abs,
        sum_sq,
        finite_values,
        max_error,
        max_index,
        warn_pixels,
        fail_pixels,
        non_finite,
        first_non_finite,
    } = scan;

    let (mean_error, rms, psnr) = if finite_values == 0 {
        (f64::NAN, f64::NAN, f64::NAN)
    } else {
        let mse = sum_sq / finite_values as f64;
        let psnr = if mse == 0.0 {
            f64::INFINITY
        } else {
            -10.0 * mse.log10()
        };
        (sum_abs / finite_values as f64, mse.sqrt(), psnr)
    };
    let locate = |i: usize| {
        let p = i / n;
        ((p % width) as u32, (p / width) as u32, i % n)
    };
    let max_at = max_index.map(locate);
    let (golden_value, actual_value) =
        max_index.map_or((0.0, 0.0), |i| (golden.data()[i], actual.data()[i]));

    let mut comparison = Comparison {
        width: golden.width(),
        height: golden.height(),
        channels: n,
        mean_error,
        rms,
        psnr,
        max_error: max_error as f32,
        max_at,
        golden_value,
        actual_value,
        warn_pixels,
        fail_pixels,
        non_finite,
        verdict: Verdict::Pass,
        reason: None,
    };

    // The verdict, with every reason for it.
    let mut failures: Vec<String> = Vec::new();
    if let Some(i) = first_non_finite {
        let (x, y, c) = locate(i);
        let (gv, av) = (golden.data()[i], actual.data()[i]);
        let which = match (gv.is_finite(), av.is_finite()) {
            (false, false) => format!("both images hold {gv} / {av}"),
            (false, true) => format!("the golden holds {gv}"),
            _ => format!("the actual image holds {av}"),
        };
        failures.push(format!(
            "{non_finite} pixel{} with NaN or infinite values (first at ({x}, {y}) channel {}: \
             {which}); non-finite values fail whatever the thresholds",
            plural(non_finite),
            channel_name(c)
        ));
    }
    let over_fail = comparison.fail_percent();
    if comparison.fail_pixels > comparison.non_finite
        && over_fail > f64::from(thresholds.fail_percent)
    {
        failures.push(format!(
            "{} pixel{} ({}) differ{} by more than --fail {}, more than --failpercent {}",
            fail_pixels,
            plural(fail_pixels),
            format_percent(over_fail),
            verb_s(fail_pixels),
            thresholds.fail,
            format_percent(f64::from(thresholds.fail_percent))
        ));
    }
    if max_error > f64::from(thresholds.hard_fail) {
        let (x, y, c) = max_at.expect("a positive error has a place");
        failures.push(format!(
            "pixel ({x}, {y}) channel {} differs by {}, more than --hardfail {}",
            channel_name(c),
            max_error as f32,
            thresholds.hard_fail
        ));
    }
    if !failures.is_empty() {
        comparison.verdict = Verdict::Failure;
        comparison.reason = Some(failures.join("; "));
    } else if comparison.warn_percent() > f64::from(thresholds.warn_percent) {
        comparison.verdict = Verdict::Warning;
        comparison.reason = Some(format!(
            "{} pixel{} ({}) differ{} by more than --warn {}, more than --warnpercent {}",
            warn_pixels,
            plural(warn_pixels),
            format_percent(comparison.warn_percent()),
            verb_s(warn_pixels),
            thresholds.warn,
            format_percent(f64::from(thresholds.warn_percent))
        ));
    }
    comparison
}

/// The sums and counts of one pass over two images' values.
#[derive(Default)]
struct Scan {
    sum_abs: f64,
    sum_sq: f64,
    finite_values: u64,
    max_error: f64,
    /// The index in the data of the first value with the largest error.
    max_index: Option<usize>,
    warn_pixels: u64,
    fail_pixels: u64,
    non_finite: u64,
    /// The index in the data of the first non-finite value.
    first_non_finite: Option<usize>,
}

/// Rows per block of the parallel scan.
const BLOCK_ROWS: usize = 32;

impl Scan {
    /// Moves the indices of a block's scan to the whole image's.
    fn offset(&mut self, by: usize) {
        self.max_index = self.max_index.map(|i| i + by);
        self.first_non_finite = self.first_non_finite.map(|i| i + by);
    }

    /// The scan of `self`'s values followed by `next`'s.
    fn merge(self, next: Scan) -> Scan {
        let later_max = next.max_error > self.max_error;
        Scan {
            sum_abs: self.sum_abs + next.sum_abs,
            sum_sq: self.sum_sq + next.sum_sq,
            finite_values: self.finite_values + next.finite_values,
            max_error: if later_max {
                next.max_error
            } else {
                self.max_error
            },
            max_index: if later_max {
                next.max_index
            } else {
                self.max_index
            },
            warn_pixels: self.warn_pixels + next.warn_pixels,
            fail_pixels: self.fail_pixels + next.fail_pixels,
            non_finite: self.non_finite + next.non_finite,
            first_non_finite: self.first_non_finite.or(next.first_non_finite),
        }
    }
}

/// One pass over `N`-channel data. Differences are taken in f64, where the difference of two
/// finite f32 values is finite, so a non-finite sum of a pixel's differences means a non-finite
/// value in it: the common case is branch-free per channel.
fn scan<const N: usize>(golden: &[f32], actual: &[f32], warn: f64, fail: f64) -> Scan {
    let mut s = Scan::default();
    for (p, (g, a)) in golden
        .chunks_exact(N)
        .zip(actual.chunks_exact(N))
        .enumerate()
    {
        let mut d = [0.0f64; N];
        for c in 0..N {
            d[c] = (f64::from(g[c]) - f64::from(a[c])).abs();
        }
        let sum: f64 = d.iter().sum();
        if sum.is_finite() {
            let pixel_error = d.iter().fold(0.0f64, |m, &v| m.max(v));
            s.sum_abs += sum;
            s.sum_sq += d.iter().map(|v| v * v).sum::<f64>();
            s.finite_values += N as u64;
            s.warn_pixels += u64::from(pixel_error > warn);
            s.fail_pixels += u64::from(pixel_error > fail);
            if pixel_error > s.max_error {
                s.max_error = pixel_error;
                let c = d.iter().position(|&v| v == pixel_error).unwrap_or(0);
                s.max_index = Some(p * N + c);
            }
            continue;
        }
        // A NaN or an infinity: the finite channels still count in the metrics.
        s.non_finite += 1;
        s.warn_pixels += 1;
        s.fail_pixels += 1;
        for c in 0..N {
            if !(g[c].is_finite() && a[c].is_finite()) {
                s.first_non_finite.get_or_insert(p * N + c);
                continue;
            }
            s.sum_abs += d[c];
            s.sum_sq += d[c] * d[c];
            s.finite_values += 1;
            if d[c] > s.max_error {
                s.max_error = d[c];
                s.max_index = Some(p * N + c);
            }
        }
    }
    s
}

fn plural(n: u64) -> &'static str {
    if n == 1 { "" } else { "s" }
}

fn verb_s(n: u64) -> &'static str {
    if n == 1 { "s" } else { "" }
}
