//! The BVH motion-capture format (Biovision Hierarchy), parsed into plain data: the joints of
//! the `HIERARCHY` (name, parent, `OFFSET`, `CHANNELS` in the joint's own order, an optional
//! `End Site`) and the `MOTION` (frame count, `Frame Time`, one row of channel values per
//! frame). Nothing here knows what the angles mean: [`super::bvh_pose`] composes them.
//!
//! Bad input is a [`BvhError`] with the line, never a panic: missing or unbalanced braces,
//! unknown keywords or channels, non-numeric or non-finite values, a channel count that does
//! not match its list, a row with too many or too few values, a frame count that does not match
//! the rows, a frame time that is not positive. Allocations are bounded by the input's size
//! (the declared frame count is checked against the rows present, never trusted for a
//! capacity), and the parse is iterative (no recursion, whatever the nesting).
//!
//! ```
//! use inbetween::import::bvh::parse;
//! let bvh = parse("HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n \
//!                  End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.04\n90 0 0\n")
//!     .unwrap();
//! assert_eq!(bvh.joints[0].name, "Hips");
//! assert_eq!(bvh.row(0), &[90.0, 0.0, 0.0]);
//! ```

use std::path::{Path, PathBuf};

use glam::DVec3;
use thiserror::Error;

use crate::interp::euler::Axis;

/// The largest BVH file read, in bytes (256 MiB).
pub const MAX_BVH_BYTES: u64 = 256 << 20;
/// The most joints (and End Sites) in one hierarchy.
pub const MAX_BVH_JOINTS: usize = 4096;
/// The most channels of one joint.
pub const MAX_JOINT_CHANNELS: usize = 64;

/// One channel of a joint: a translation or a rotation (degrees) about one of its axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    Position(Axis),
    Rotation(Axis),
}

impl Channel {
    /// The file's name of the channel (`Xposition`, `Zrotation`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Channel::Position(Axis::X) => "Xposition",
            Channel::Position(Axis::Y) => "Yposition",
            Channel::Position(Axis::Z) => "Zposition",
            Channel::Rotation(Axis::X) => "Xrotation",
            Channel::Rotation(Axis::Y) => "Yrotation",
            Channel::Rotation(Axis::Z) => "Zrotation",
        }
    }

    /// Reads a channel name; case is ignored (`XROTATION` appears in some exporters' files).
    fn parse(s: &str) -> Option<Channel> {
        let lower = s.to_ascii_lowercase();
        let (axis, kind) = lower.split_at_checked(1)?;
        let axis = match axis {
            "x" => Axis::X,
            "y" => Axis::Y,
            "z" => Axis::Z,
            _ => return None,
        };
        match kind {
            "position" => Some(Channel::Position(axis)),
            "rotation" => Some(Channel::Rotation(axis)),
            _ => None,
        }
    }
}

/// A joint of the hierarchy (`ROOT` or `JOINT`).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    /// The index of the parent joint; `None` for a `ROOT`. Always below the joint's own index.
    pub parent: Option<usize>,
    /// `OFFSET`: the joint's origin in its parent's frame (file units).
    pub offset: DVec3,
    /// `CHANNELS`, in the order listed (the order the values appear in each motion row).
    pub channels: Vec<Channel>,
    /// The column of the joint's first channel in a motion row.
    pub first_channel: usize,
    /// The `OFFSET` of the joint's `End Site`, if it has one.
    pub end_site: Option<DVec3>,
    /// The line of the joint's `ROOT`/`JOINT` keyword (1-based).
    pub line: usize,
}

/// A parsed BVH file.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// In file order: every joint after its parent.
    pub joints: Vec<Joint>,
    /// The number of values per motion row (the sum of the joints' channels).
    pub channel_count: usize,
    /// `Frame Time`, seconds per frame (positive).
    pub frame_time: f64,
    /// The values of all rows, row after row (`frame_count() * channel_count` values).
    pub motion: Vec<f64>,
    frames: usize,
}

impl Bvh {
    /// The number of motion frames (at least 1).
    pub fn frame_count(&self) -> usize {
        self.frames
    }

    /// The channel values of frame `frame`, in column order.
    ///
    /// # Panics
    ///
    /// When `frame >= frame_count()`.
    pub fn row(&self, frame: usize) -> &[f64] {
        &self.motion[frame * self.channel_count..(frame + 1) * self.channel_count]
    }

    /// The values of joint `joint`'s channels at frame `frame`, in its channel order.
    pub fn joint_values(&self, joint: usize, frame: usize) -> &[f64] {
        let j = &self.joints[joint];
        &self.row(frame)[j.first_channel..j.first_channel + j.channels.len()]
    }
}

/// What is wrong in a BVH text.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BvhErrorKind {
    #[error("expected {expected}, found {found}")]
    Expected { expected: String, found: String },
    #[error("the file ends inside the hierarchy: a `}}` is missing")]
    UnclosedBrace,
    #[error("\"{0}\" is not a number")]
    NotANumber(String),
    #[error("{0} is not finite")]
    NotFinite(String),
    #[error(
        "\"{0}\" is not a channel (Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)"
    )]
    UnknownChannel(String),
    #[error("CHANNELS says {declared} but lists {listed} on its line")]
    ChannelCount { declared: usize, listed: usize },
    #[error("a joint has at most {MAX_JOINT_CHANNELS} channels, not {0}")]
    TooManyChannels(usize),
    #[error("more than {MAX_BVH_JOINTS} joints")]
    TooManyJoints,
    #[error("a joint has two End Sites")]
    TwoEndSites,
    #[error("a joint needs a name")]
    NoName,
    #[error("the Frame Time must be positive and finite, not {0}")]
    FrameTime(f64),
    #[error("Frames: {0}: a motion needs at least one frame")]
    NoFrames(u64),
    #[error("motion row {row} has {found} values, not {expected} (one per channel)")]
    RowLength {
        row: usize,
        found: usize,
        expected: usize,
    },
    #[error("Frames says {declared}, but the file has {found} motion rows")]
    FrameCount { declared: u64, found: usize },
}

/// An error in a BVH text: the line (1-based) and what is wrong.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("line {line}: {kind}")]
pub struct ParseError {
    pub line: usize,
    pub kind: BvhErrorKind,
}

/// A BVH file that could not be read or parsed.
#[derive(Debug, Error)]
pub enum BvhError {
    #[error("cannot read the BVH file {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}:{}: {}", path.display(), error.line, error.kind)]
    Parse { path: PathBuf, error: ParseError },
}

/// Reads and parses the BVH file at `path` (at most [`MAX_BVH_BYTES`], UTF-8 or Latin-1 names
/// tolerated as lossy UTF-8).
///
/// # Errors
///
/// [`BvhError::Read`] for a file that cannot be read or is too large, [`BvhError::Parse`] with
/// the path and line otherwise.
pub fn read(path: &Path) -> Result<Bvh, BvhError> {
    let read_err = |source| BvhError::Read {
        path: path.to_path_buf(),
        source,
    };
    let size = std::fs::metadata(path).map_err(read_err)?.len();
    if size > MAX_BVH_BYTES {
        return Err(read_err(std::io::Error::other(format!(
            "it has {size} bytes, more than the limit of {MAX_BVH_BYTES}"
        ))));
    }
    let bytes = std::fs::read(path).map_err(read_err)?;
    let text = String::from_utf8_lossy(&bytes);
    parse(&text).map_err(|error| BvhError::Parse {
        path: path.to_path_buf(),
        error,
    })
}

/// The words of a text with their lines; `{` and `}` are words of their own even when written
/// against a name.
struct Words<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    current: Vec<&'a str>,
    next: usize,
    line: usize,
    eof_line: usize,
}

impl<'a> Words<'a> {
    fn new(text: &'a str) -> Words<'a> {
        Words {
            lines: text.lines().enumerate(),
            current: Vec::new(),
            next: 0,
            line: 0,
            eof_line: text.lines().count().max(1),
        }
    }

    /// Splits one line into words, braces apart.
    fn split(line: &'a str, out: &mut Vec<&'a str>) {
        out.clear();
        for w in line.split_whitespace() {
            let mut rest = w;
            while let Some(k) = rest.find(['{', '}']) {
                if k > 0 {
                    out.push(&rest[..k]);
                }
                out.push(&rest[k..k + 1]);
                rest = &rest[k + 1..];
            }
            if !rest.is_empty() {
                out.push(rest);
            }
        }
    }

    /// The next word and its line, across lines.
    fn next(&mut self) -> Option<(&'a str, usize)> {
        while self.next >= self.current.len() {
            let (i, l) = self.lines.next()?;
            self.line = i + 1;
            let mut v = std::mem::take(&mut self.current);
            Self::split(l, &mut v);
            self.current = v;
            self.next = 0;
        }
        self.next += 1;
        Some((self.current[self.next - 1], self.line))
    }

    /// The rest of the current line's words.
    fn rest_of_line(&mut self) -> &[&'a str] {
        let r = &self.current[self.next.min(self.current.len())..];
        self.next = self.current.len();
        r
    }

    /// The words left on the current line up to a `{` (which stays unread).
    fn words_before_brace(&mut self) -> Vec<&'a str> {
        let mut out = Vec::new();
        while let Some(&word) = self.current.get(self.next) {
            if word == "{" {
                break;
            }
            out.push(word);
            self.next += 1;
        }
        out
    }

    /// The line after the last word read (for "expected ..., found the end").
    fn line(&self) -> usize {
        if self.line == 0 { 1 } else { self.line }
    }
}

fn err(line: usize, kind: BvhErrorKind) -> ParseError {
    ParseError { line, kind }
}

fn expected(line: usize, what: &str, found: Option<&str>) -> ParseError {
    err(
        line,
        BvhErrorKind::Expected {
            expected: what.to_owned(),
            found: found.map_or("the end of the file".to_owned(), |f| format!("\"{f}\"")),
        },
    )
}

/// A finite number, or the error naming the word.
fn number(word: &str, line: usize) -> Result<f64, ParseError> {
    let v: f64 = word
        .parse()
        .map_err(|_| err(line, BvhErrorKind::NotANumber(word.to_owned())))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(err(line, BvhErrorKind::NotFinite(word.to_owned())))
    }
}

impl Words<'_> {
    fn expect(&mut self, keyword: &str) -> Result<usize, ParseError> {
        match self.next() {
            Some((w, line)) if w.eq_ignore_ascii_case(keyword) => Ok(line),
            Some((w, line)) => Err(expected(line, &format!("`{keyword}`"), Some(w))),
            None => Err(expected(self.eof_line, &format!("`{keyword}`"), None)),
        }
    }

    fn number(&mut self, what: &str) -> Result<f64, ParseError> {
        match self.next() {
            Some((w, line)) => number(w, line),
            None => Err(expected(self.eof_line, what, None)),
        }
    }

    fn offset(&mut self) -> Result<DVec3, ParseError> {
        self.expect("OFFSET")?;
        let x = self.number("the offset's x")?;
        let y = self.number("the offset's y")?;
        let z = self.number("the offset's z")?;
        Ok(DVec3::new(x, y, z))
    }
}

/// Parses a BVH text.
///
/// # Errors
///
/// A [`ParseError`] with the line of the first problem.
pub fn parse(text: &str) -> Result<Bvh, ParseError> {
    let mut w = Words::new(text);
    w.expect("HIERARCHY")?;
    let mut joints: Vec<Joint> = Vec::new();
    let mut channel_count = 0usize;
    // The open joints, innermost last.
    let mut stack: Vec<usize> = Vec::new();
    loop {
        let Some((word, line)) = w.next() else {
            return Err(if stack.is_empty() {
                expected(w.eof_line, "`ROOT` or `MOTION`", None)
            } else {
                err(w.eof_line, BvhErrorKind::UnclosedBrace)
            });
        };
        let upper = word.to_ascii_uppercase();
        match upper.as_str() {
            "MOTION" if stack.is_empty() && !joints.is_empty() => break,
            "ROOT" | "JOINT" => {
                if (upper == "ROOT") != stack.is_empty() {
                    let want = if stack.is_empty() {
                        "`ROOT` or `MOTION`"
                    } else {
                        "`JOINT`, `End Site`, `CHANNELS` or `}`"
                    };
                    return Err(expected(line, want, Some(word)));
                }
                if joints.len() >= MAX_BVH_JOINTS {
                    return Err(err(line, BvhErrorKind::TooManyJoints));
                }
                let name = w.words_before_brace().join(" ");
                if name.is_empty() {
                    return Err(err(line, BvhErrorKind::NoName));
                }
                w.expect("{")?;
                let offset = w.offset()?;
                let parent = stack.last().copied();
                joints.push(Joint {
                    name,
                    parent,
                    offset,
                    channels: Vec::new(),
                    first_channel: channel_count,
                    end_site: None,
                    line,
                });
                stack.push(joints.len() - 1);
            }
            "CHANNELS" if !stack.is_empty() => {
                let j = *stack.last().unwrap_or(&0);
                let declared_word = w.next().filter(|(_, l)| *l == line);
                let Some((n, _)) = declared_word else {
                    return Err(expected(line, "the number of channels", None));
                };
                let declared: usize = n
                    .parse()
                    .map_err(|_| expected(line, "the number of channels", Some(n)))?;
                if declared > MAX_JOINT_CHANNELS {
                    return Err(err(line, BvhErrorKind::TooManyChannels(declared)));
                }
                let listed = w.rest_of_line();
                if listed.len() != declared {
                    return Err(err(
                        line,
                        BvhErrorKind::ChannelCount {
                            declared,
                            listed: listed.len(),
                        },
                    ));
                }
                let mut channels = Vec::with_capacity(declared);
                for c in listed {
                    channels.push(
                        Channel::parse(c)
                            .ok_or_else(|| err(line, BvhErrorKind::UnknownChannel((*c).into())))?,
                    );
                }
                if !joints[j].channels.is_empty() {
                    return Err(expected(
                        line,
                        "one `CHANNELS` line per joint",
                        Some("CHANNELS"),
                    ));
                }
                // Channels must come before the joint's children, so columns follow file order.
                if joints.len() - 1 != j {
                    return Err(expected(
                        line,
                        "`CHANNELS` before the joint's children",
                        Some("CHANNELS"),
                    ));
                }
                channel_count += channels.len();
                joints[j].channels = channels;
            }
            "END" if !stack.is_empty() => {
                w.expect("Site")?;
                w.expect("{")?;
                let offset = w.offset()?;
                w.expect("}")?;
                let j = *stack.last().unwrap_or(&0);
                if joints[j].end_site.is_some() {
                    return Err(err(line, BvhErrorKind::TwoEndSites));
                }
                joints[j].end_site = Some(offset);
            }
            "}" if !stack.is_empty() => {
                stack.pop();
            }
            _ => {
                let want = if stack.is_empty() {
                    "`ROOT` or `MOTION`"
                } else {
                    "`JOINT`, `End Site`, `CHANNELS` or `}`"
                };
                return Err(expected(line, want, Some(word)));
            }
        }
    }

    // MOTION: `Frames: N` and `Frame Time: x`, then one row per line.
    let frames_line = w.expect("Frames:")?;
    let declared = match w.next() {
        Some((n, l)) => n
            .parse::<u64>()
            .map_err(|_| expected(l, "the number of frames", Some(n)))?,
        None => return Err(expected(w.eof_line, "the number of frames", None)),
    };
    if declared == 0 {
        return Err(err(frames_line, BvhErrorKind::NoFrames(0)));
    }
    let time_line = w.expect("Frame")?;
    w.expect("Time:")?;
    let frame_time = w.number("the frame time")?;
    if frame_time <= 0.0 {
        return Err(err(time_line, BvhErrorKind::FrameTime(frame_time)));
    }
    let last_header_line = w.line();
    if let Some(extra) = w.rest_of_line().first() {
        return Err(expected(
            last_header_line,
            "the end of the line",
            Some(extra),
        ));
    }

    // Each value takes at least two bytes ("0 "), so the rows present bound the allocation;
    // the declared count is compared with them, never trusted.
    let rest = text
        .lines()
        .enumerate()
        .skip(last_header_line)
        .filter(|(_, l)| !l.trim().is_empty());
    let want = usize::try_from(declared)
        .ok()
        .and_then(|d| d.checked_mul(channel_count))
        .unwrap_or(usize::MAX);
    let mut motion = Vec::with_capacity(want.min(text.len() / 2 + 1));
    let mut rows = 0usize;
    for (i, l) in rest {
        let line = i + 1;
        let before = motion.len();
        for v in l.split_whitespace() {
            motion.push(number(v, line)?);
            if motion.len() - before > channel_count {
                break;
            }
        }
        let found = motion.len() - before;
        if found != channel_count {
            return Err(err(
                line,
                BvhErrorKind::RowLength {
                    row: rows,
                    found,
                    expected: channel_count,
                },
            ));
        }
        rows += 1;
        if rows as u64 > declared {
            return Err(err(
                line,
                BvhErrorKind::FrameCount {
                    declared,
                    found: rows,
                },
            ));
        }
    }
    if (rows as u64) != declared {
        return Err(err(
            w.eof_line,
            BvhErrorKind::FrameCount {
                declared,
                found: rows,
            },
        ));
    }
    Ok(Bvh {
        joints,
        channel_count,
        frame_time,
        motion,
        frames: rows,
    })
}

#[cfg(test)]
#[path = "bvh_tests.rs"]
mod tests;
