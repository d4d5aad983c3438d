//! Values that several commands' flags share, parsed once: sizes (`WIDTHxHEIGHT`), thread
//! counts, file formats, AOV names and colours. Each parser is a clap `value_parser`, so a bad
//! value is a usage error (exit code 2) naming the flag, before any command runs; and the
//! worker pool every rendering command starts.

use rayon::ThreadPool;

use super::CliError;
use crate::output::image::srgb_decode;
use crate::pipeline::Formats;
use crate::render::frame::Aov;

/// The flags of every command that renders a sequence (`render`, `turntable`).
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct SequenceFlags {
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = parse_threads)]
    pub threads: Option<usize>,
    /// Skip frames whose files exist and decode (resume a render).
    #[arg(long)]
    pub skip_existing: bool,
    /// Quick look: a quarter of the resolution on each side, one sample per pixel.
    #[arg(long)]
    pub preview: bool,
    /// Print rays per second, time per frame and peak memory.
    #[arg(long)]
    pub stats: bool,
}

/// Parses `WIDTHxHEIGHT` (the limits are the settings' own, checked where they are applied).
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("bad size \"{s}\": expected WIDTHxHEIGHT, e.g. 1280x720");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    Ok((
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    ))
}

/// Parses a worker count: at least 1.
pub fn parse_threads(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("\"{s}\": --threads must be at least 1")),
    }
}

/// A file format of frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFormat {
    Png,
    Exr,
}

/// Parses `png` or `exr`.
pub fn parse_format(s: &str) -> Result<FileFormat, String> {
    match s.trim() {
        "png" => Ok(FileFormat::Png),
        "exr" => Ok(FileFormat::Exr),
        other => Err(format!(
            "unknown format \"{other}\"; expected png, exr or png,exr"
        )),
    }
}

/// The formats of a `--format` list (`None` when empty: the output pattern decides).
pub fn formats(list: &[FileFormat]) -> Option<Formats> {
    (!list.is_empty()).then(|| Formats {
        png: list.contains(&FileFormat::Png),
        exr: list.contains(&FileFormat::Exr),
    })
}

/// Parses an AOV's name: `normal`, `depth`, `albedo`, `object` or `cost`.
pub fn parse_aov(s: &str) -> Result<Aov, String> {
    s.trim().parse::<Aov>().map_err(|e| e.to_string())
}

/// A colour given on the command line: `#rrggbb` or `rrggbb` (sRGB codes, as colour pickers
/// give them), a grey level `0` to `255` (an sRGB code), or `r,g,b` (linear values, each at
/// least 0). One grammar for every colour flag; each command takes the form it needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Colour {
    /// sRGB codes.
    Srgb([u8; 3]),
    /// Linear RGB.
    Linear([f64; 3]),
}

impl Colour {
    /// Linear RGB: sRGB codes decoded exactly as the PNG writer encodes them.
    pub fn linear(self) -> [f64; 3] {
        match self {
            Colour::Srgb(c) => c.map(|code| f64::from(srgb_decode(f32::from(code) / 255.0))),
            Colour::Linear(c) => c,
        }
    }

    /// sRGB codes: linear values encoded (clamped to 0..1) and rounded.
    pub fn srgb8(self) -> [u8; 3] {
        match self {
            Colour::Srgb(c) => c,
            Colour::Linear(c) => c.map(|v| {
                let e = crate::output::image::srgb_encode(v.clamp(0.0, 1.0) as f32);
                (e * 255.0).round() as u8
            }),
        }
    }
}

/// Parses a [`Colour`].
pub fn parse_colour(text: &str) -> Result<Colour, String> {
    let bad = || {
        format!(
            "`{text}` is not a colour: use #rrggbb (sRGB), a grey level 0 to 255, or r,g,b \
             (linear, each at least 0)"
        )
    };
    let t = text.trim();
    if let Ok(grey) = t.parse::<u8>() {
        return Ok(Colour::Srgb([grey; 3]));
    }
    if t.contains(',') {
        let values: Option<Vec<f64>> = t.split(',').map(|p| p.trim().parse().ok()).collect();
        return match values {
            Some(v) if v.len() == 3 && v.iter().all(|x| x.is_finite() && *x >= 0.0) => {
                Ok(Colour::Linear([v[0], v[1], v[2]]))
            }
            _ => Err(bad()),
        };
    }
    let hex = t.strip_prefix('#').unwrap_or(t);
    if hex.len() != 6 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(bad());
    }
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| bad());
    Ok(Colour::Srgb([byte(0)?, byte(2)?, byte(4)?]))
}

/// A worker pool of `threads` threads (one per core when `None`).
///
/// # Errors
///
/// [`CliError::Failed`] when the threads cannot be started.
pub fn thread_pool(threads: Option<usize>) -> Result<ThreadPool, CliError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    builder
        .build()
        .map_err(|e| CliError::Failed(format!("cannot start threads: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_threads() {
        assert_eq!(parse_size("1280x720"), Ok((1280, 720)));
        assert_eq!(parse_size(" 3 x 4 "), Ok((3, 4)));
        for bad in ["64", "x", "ax4", "-1x4", "1x2x3"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
        assert_eq!(parse_threads("2"), Ok(2));
        assert!(parse_threads("0").unwrap_err().contains("--threads"));
    }

    #[test]
    fn one_colour_grammar_for_every_flag() {
        assert_eq!(parse_colour("#ff8000"), Ok(Colour::Srgb([255, 128, 0])));
        assert_eq!(parse_colour("0a0B0c"), Ok(Colour::Srgb([10, 11, 12])));
        assert_eq!(parse_colour("40"), Ok(Colour::Srgb([40; 3])));
        assert_eq!(
            parse_colour(" 0.1, 0.2 ,3"),
            Ok(Colour::Linear([0.1, 0.2, 3.0]))
        );
        assert_eq!(parse_colour("#000000").unwrap().linear(), [0.0; 3]);
        assert_eq!(parse_colour("#ffffff").unwrap().linear(), [1.0; 3]);
        let mid = parse_colour("#808080").unwrap().linear()[0];
        assert!((mid - 0.2158605).abs() < 1e-6, "{mid}");
        // Codes survive the round trip through linear values.
        for code in [0u8, 1, 10, 128, 200, 255] {
            let c = Colour::Linear(Colour::Srgb([code; 3]).linear());
            assert_eq!(c.srgb8(), [code; 3]);
        }
        for bad in [
            "",
            "#12345",
            "#gggggg",
            "1,2",
            "1,2,3,4",
            "1,-2,3",
            "a,b,c",
            "nan,0,0",
            "red",
            "256",
            "#ff8000ff",
        ] {
            assert!(parse_colour(bad).is_err(), "{bad}");
        }
    }
}
