//! `inbetween sheet FRAMES... --out sheet.png`: a contact sheet of frames, each a labelled
//! thumbnail on one PNG ([`crate::output::sheet`] lays it out and draws it).
//!
//! Labels name each tile's frame: `frame` (the default) takes the number our renderer recorded
//! in the file's metadata (`inbetween:frame`), else the last run of digits in the file name
//! (`frame_0042.png` → `42`), else the file name; `file` is the file name; `none` draws none.
//!
//! Everything a person can get wrong is a usage error (exit 2) found before anything is
//! written: no frames, an input that is not `.png` or `.exr`, `--out` not `.png`, options out
//! of range, a sheet beyond the size limit, a frame that cannot be read or decoded (named).
//! A failed write (a missing folder) is exit 1. The sheet is written atomically.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::CliError;
use crate::output::image::{read_exr_metadata, read_png_metadata};
use crate::output::sheet::{
    SheetError, SheetFrame, SheetOptions, compose, digits_in_name, extension, write_sheet_png,
};
use crate::scene::provenance::FRAME_KEY;

/// What each tile's label says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LabelSource {
    /// The frame number: the file's `inbetween:frame` metadata, else the digits of its name,
    /// else its name.
    #[default]
    Frame,
    /// The file name.
    File,
    /// No labels.
    None,
}

/// What `inbetween sheet` does.
#[derive(Debug, Clone, PartialEq)]
pub struct SheetPlan {
    /// The frames, in the order they go on the sheet.
    pub frames: Vec<PathBuf>,
    /// The PNG to write.
    pub out: PathBuf,
    pub label: LabelSource,
    /// Layout and colours (the title included).
    pub options: SheetOptions,
}

impl SheetPlan {
    /// A plan with the default options and frame-number labels.
    pub fn new(frames: Vec<PathBuf>, out: PathBuf) -> SheetPlan {
        SheetPlan {
            frames,
            out,
            label: LabelSource::Frame,
            options: SheetOptions::default(),
        }
    }
}

/// Checks the plan, composes the sheet, writes it and prints one line about it to `out`:
/// `wrote sheet.png (12 frames, 4x3, 1296x552)`.
pub fn sheet(plan: &SheetPlan, out: &mut dyn Write) -> Result<(), CliError> {
    if extension(&plan.out) != "png" {
        return Err(CliError::Usage(format!(
            "--out {}: a contact sheet is written as .png",
            plan.out.display()
        )));
    }
    if plan.frames.is_empty() {
        return Err(CliError::Usage(SheetError::NoFrames.to_string()));
    }
    let frames: Vec<SheetFrame> = plan
        .frames
        .iter()
        .map(|path| SheetFrame {
            path: path.clone(),
            label: label_for(path, plan.label),
        })
        .collect();
    let (image, layout) = compose(&frames, &plan.options).map_err(cli_error)?;
    write_sheet_png(&plan.out, &image).map_err(cli_error)?;
    writeln!(
        out,
        "wrote {} ({} frame{}, {}x{}, {}x{})",
        plan.out.display(),
        layout.count,
        if layout.count == 1 { "" } else { "s" },
        layout.columns,
        layout.rows,
        layout.size.0,
        layout.size.1
    )?;
    Ok(())
}

/// Bad input is a usage error (exit 2), a failed encode or write exit 1.
fn cli_error(e: SheetError) -> CliError {
    match e {
        SheetError::NoFrames
        | SheetError::BadOption(_)
        | SheetError::TooLarge { .. }
        | SheetError::UnknownFormat(_)
        | SheetError::Read(_) => CliError::Usage(e.to_string()),
        SheetError::Text(_) | SheetError::Encode { .. } | SheetError::Write(_) => {
            CliError::Failed(e.to_string())
        }
    }
}

/// The label of `path`'s tile (module docs). Metadata that cannot be read is passed over:
/// reading the frame itself reports what is wrong with the file.
pub fn label_for(path: &Path, source: LabelSource) -> Option<String> {
    let file_name = || {
        path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    };
    match source {
        LabelSource::None => None,
        LabelSource::File => Some(file_name()),
        LabelSource::Frame => {
            let metadata = match extension(path).as_str() {
                "png" => read_png_metadata(path).ok(),
                "exr" => read_exr_metadata(path).ok(),
                _ => None,
            };
            let recorded = metadata.and_then(|m| {
                let v = m.get(FRAME_KEY)?.trim();
                v.parse::<u64>().ok().map(|n| n.to_string())
            });
            Some(
                recorded
                    .or_else(|| digits_in_name(path))
                    .unwrap_or_else(file_name),
            )
        }
    }
}

/// Parses a colour: `#rrggbb` or `rrggbb` (hexadecimal sRGB), or a grey level `0`..`255`.
pub fn parse_color(s: &str) -> Result<[u8; 3], CliError> {
    let bad = || {
        CliError::Usage(format!(
            "--background \"{s}\": expected #rrggbb (hexadecimal sRGB) or a grey level 0 to 255"
        ))
    };
    let t = s.trim();
    if let Ok(grey) = t.parse::<u8>() {
        return Ok([grey; 3]);
    }
    let hex = t.strip_prefix('#').unwrap_or(t);
    if hex.len() != 6 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(bad());
    }
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| bad());
    Ok([byte(0)?, byte(2)?, byte(4)?])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours() {
        assert_eq!(parse_color("#ff8000").unwrap(), [255, 128, 0]);
        assert_eq!(parse_color("0a0B0c").unwrap(), [10, 11, 12]);
        assert_eq!(parse_color("40").unwrap(), [40, 40, 40]);
        for bad in ["", "#ff80", "red", "#gg0000", "256", "#ff8000ff"] {
            assert_eq!(parse_color(bad).unwrap_err().exit_code(), 2, "{bad}");
        }
    }

    #[test]
    fn labels_fall_back_from_metadata_to_digits_to_the_name() {
        let p = Path::new("/nonexistent/frame_0042.png");
        assert_eq!(label_for(p, LabelSource::Frame).as_deref(), Some("42"));
        assert_eq!(
            label_for(p, LabelSource::File).as_deref(),
            Some("frame_0042.png")
        );
        assert_eq!(label_for(p, LabelSource::None), None);
        let q = Path::new("/nonexistent/title.png");
        assert_eq!(
            label_for(q, LabelSource::Frame).as_deref(),
            Some("title.png")
        );
    }

    #[test]
    fn usage_errors_come_before_anything_is_read() {
        let mut plan = SheetPlan::new(vec![PathBuf::from("a.png")], PathBuf::from("s.jpg"));
        let err = sheet(&plan, &mut Vec::new()).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains(".png"), "{err}");
        plan.out = PathBuf::from("s.png");
        plan.frames = vec![];
        assert_eq!(sheet(&plan, &mut Vec::new()).unwrap_err().exit_code(), 2);
        plan.frames = vec![PathBuf::from("a.png"), PathBuf::from("b.jpg")];
        let err = sheet(&plan, &mut Vec::new()).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("b.jpg"), "{err}");
    }
}
