//! Frame sequences: which frames to render (`--frames`), which of them this worker renders
//! (`--shard I/N`), what time each frame is at, and what each frame's file is called (the output
//! pattern, `####` for the zero-padded frame number). ARCHITECTURE.md (Conventions; Contracts, the command line).
//!
//! Frame `f` is at `t = f / fps`, whatever subset is rendered. Shards are contiguous blocks,
//! 0-based, as a Slurm job array or a Kubernetes Indexed Job hands out indices; the union of
//! the `N` shards is every frame exactly once, and block sizes differ by at most one.

use std::path::PathBuf;

use thiserror::Error;

/// Why a frame list, shard or output pattern is invalid.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum SequenceError {
    #[error("bad frame list \"{spec}\": {why}; expected N, A-B, A-B:STEP or a comma list of those")]
    BadFrames { spec: String, why: String },
    #[error("frame {frame} is outside the scene's range {first}-{last}")]
    OutOfRange { frame: u64, first: u64, last: u64 },
    #[error("bad shard \"{0}\": expected I/N with 0 <= I < N, e.g. 0/4")]
    BadShard(String),
    #[error(
        "bad output pattern \"{0}\": it needs one run of # for the frame number, e.g. out/frame_####.png"
    )]
    BadPattern(String),
    #[error("the scene's frame range {first}-{last} is empty or reversed")]
    BadRange { first: u64, last: u64 },
}

/// The scene's own inclusive frame range, `[first, last]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRange {
    pub first: u64,
    pub last: u64,
}

impl FrameRange {
    pub fn new(first: u64, last: u64) -> Result<Self, SequenceError> {
        if first > last {
            return Err(SequenceError::BadRange { first, last });
        }
        Ok(Self { first, last })
    }

    /// Every frame of the range, in order.
    pub fn all(&self) -> Vec<u64> {
        (self.first..=self.last).collect()
    }

    /// The number of frames (never zero: [`FrameRange::new`] refuses reversed ranges; saturates at
    /// `u64::MAX` for the range of every `u64`).
    pub fn frame_count(&self) -> u64 {
        (self.last - self.first).saturating_add(1)
    }
}

/// The time of frame `frame` at `fps` frames per second: `frame / fps` seconds.
pub fn frame_time(frame: u64, fps: f64) -> f64 {
    frame as f64 / fps
}

/// Parses a frame list — `N`, `A-B` (inclusive), `A-B:STEP`, and comma lists of those — into the
/// sorted frames it names, each once. Every frame must lie in `range`.
pub fn parse_frames(spec: &str, range: FrameRange) -> Result<Vec<u64>, SequenceError> {
    let bad = |why: &str| SequenceError::BadFrames {
        spec: spec.to_string(),
        why: why.to_string(),
    };
    let number = |s: &str| -> Result<u64, SequenceError> {
        let s = s.trim();
        s.parse::<u64>()
            .map_err(|_| bad(&format!("\"{s}\" is not a frame number (0 or more)")))
    };
    let mut frames = Vec::new();
    if spec.trim().is_empty() {
        return Err(bad("it is empty"));
    }
    for part in spec.split(',') {
        let part = part.trim();
        if part.is_empty() {
            return Err(bad("an item of the list is empty"));
        }
        let (span, step) = match part.split_once(':') {
            Some((span, step)) => {
                let step = number(step)?;
                if step == 0 {
                    return Err(bad("the step must be at least 1"));
                }
                (span, step)
            }
            None => (part, 1),
        };
        let (a, b) = match span.split_once('-') {
            Some((a, b)) => (number(a)?, number(b)?),
            None => {
                if step != 1 {
                    return Err(bad("a step needs a range A-B:STEP"));
                }
                let n = number(span)?;
                (n, n)
            }
        };
        if a > b {
            return Err(bad(&format!("the range {a}-{b} runs backwards")));
        }
        for f in [a, b] {
            if f < range.first || f > range.last {
                return Err(SequenceError::OutOfRange {
                    frame: f,
                    first: range.first,
                    last: range.last,
                });
            }
        }
        frames.extend((a..=b).step_by(step as usize));
    }
    frames.sort_unstable();
    frames.dedup();
    Ok(frames)
}

/// One worker's share of a sequence: block `index` of `count`, 0-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    /// Parses `I/N` (0 ≤ I < N).
    pub fn parse(s: &str) -> Result<Self, SequenceError> {
        let bad = || SequenceError::BadShard(s.to_string());
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: u32 = i.trim().parse().map_err(|_| bad())?;
        let count: u32 = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// This shard's contiguous block of `frames`: the first `len % count` shards take one frame
    /// more than the others, so sizes differ by at most one and the blocks tile `frames`.
    pub fn select<'a>(&self, frames: &'a [u64]) -> &'a [u64] {
        let (n, k, i) = (frames.len(), self.count as usize, self.index as usize);
        let base = n / k;
        let extra = n % k;
        let start = i * base + i.min(extra);
        let len = base + usize::from(i < extra);
        &frames[start..start + len]
    }
}

/// An output file pattern: a path with one run of `#` that stands for the frame number,
/// zero-padded to the run's width (wider numbers keep all their digits).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputPattern {
    before: String,
    width: usize,
    after: String,
}

impl OutputPattern {
    pub fn parse(pattern: &str) -> Result<Self, SequenceError> {
        let bad = || SequenceError::BadPattern(pattern.to_string());
        let start = pattern.find('#').ok_or_else(bad)?;
        let width = pattern[start..].chars().take_while(|&c| c == '#').count();
        let after = &pattern[start + width..];
        if after.contains('#') {
            return Err(bad());
        }
        Ok(Self {
            before: pattern[..start].to_string(),
            width,
            after: after.to_string(),
        })
    }

    /// The file of frame `frame`.
    pub fn path(&self, frame: u64) -> PathBuf {
        PathBuf::from(format!(
            "{}{:0width$}{}",
            self.before,
            frame,
            self.after,
            width = self.width
        ))
    }

    /// The file of frame `frame` with its extension replaced by `extension` (for `--format
    /// png,exr`, which writes both beside each other).
    pub fn path_with_extension(&self, frame: u64, extension: &str) -> PathBuf {
        self.path(frame).with_extension(extension)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn range() -> FrameRange {
        FrameRange::new(0, 95).unwrap()
    }

    #[test]
    fn frame_lists() {
        assert_eq!(parse_frames("7", range()).unwrap(), vec![7]);
        assert_eq!(parse_frames("3-6", range()).unwrap(), vec![3, 4, 5, 6]);
        assert_eq!(parse_frames("0-10:4", range()).unwrap(), vec![0, 4, 8]);
        assert_eq!(
            parse_frames("5, 1-2, 5, 90-95:5", range()).unwrap(),
            vec![1, 2, 5, 90, 95]
        );
        assert_eq!(parse_frames("0-95", range()).unwrap(), range().all());
    }

    #[test]
    fn bad_frame_lists_say_why() {
        for (spec, needle) in [
            ("", "empty"),
            ("1,,2", "empty"),
            ("x", "not a frame number"),
            ("-3", "not a frame number"),
            ("6-3", "backwards"),
            ("1-5:0", "step"),
            ("4:2", "needs a range"),
        ] {
            let e = parse_frames(spec, range()).unwrap_err().to_string();
            assert!(e.contains(needle), "{spec}: {e}");
        }
        assert_eq!(
            parse_frames("90-100", range()),
            Err(SequenceError::OutOfRange {
                frame: 100,
                first: 0,
                last: 95
            })
        );
        assert!(FrameRange::new(5, 4).is_err());
    }

    #[test]
    fn shards_tile_the_sequence_exactly_once() {
        for n_frames in [0usize, 1, 7, 96, 100] {
            let frames: Vec<u64> = (0..n_frames as u64).collect();
            for count in [1u32, 2, 3, 7, 16, 200] {
                let mut seen = Vec::new();
                let mut sizes = Vec::new();
                for index in 0..count {
                    let part = Shard { index, count }.select(&frames);
                    sizes.push(part.len());
                    seen.extend_from_slice(part);
                }
                assert_eq!(seen, frames, "{n_frames} frames in {count} shards");
                let (min, max) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
                assert!(max - min <= 1);
            }
        }
        assert_eq!(Shard::parse("2/4"), Ok(Shard { index: 2, count: 4 }));
        for bad in ["4/4", "1/0", "a/3", "3", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn output_patterns() {
        let p = OutputPattern::parse("out/slerp/frame_####.png").unwrap();
        assert_eq!(p.path(7), PathBuf::from("out/slerp/frame_0007.png"));
        assert_eq!(p.path(123_456), PathBuf::from("out/slerp/frame_123456.png"));
        assert_eq!(
            p.path_with_extension(7, "exr"),
            PathBuf::from("out/slerp/frame_0007.exr")
        );
        assert!(OutputPattern::parse("out/frame.png").is_err());
        assert!(OutputPattern::parse("out/##_frame_##.png").is_err());
        assert_eq!(frame_time(36, 24.0), 1.5);
    }
}
