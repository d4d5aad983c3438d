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
use super::args::{Colour, parse_colour};
use crate::output::image::{read_exr_metadata, read_png_metadata};
use crate::output::sheet::{
    DEFAULT_GAP, SheetError, SheetFrame, SheetOptions, compose, digits_in_name, extension,
    write_sheet_png,
};
use crate::pipeline::provenance::FRAME_KEY;

/// What each tile's label says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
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

/// `inbetween sheet`'s flags.
#[derive(Debug, clap::Args)]
pub struct SheetArgs {
    /// The frames (.png or .exr).
    #[arg(required = true, value_name = "FRAMES")]
    pub frames: Vec<PathBuf>,
    /// The PNG to write.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Tiles per row (default: a near-square grid, ceil(sqrt(frames)); at most the frames).
    #[arg(long)]
    pub columns: Option<u32>,
    /// Tile width in pixels; the height keeps the first frame's aspect (default: the
    /// frame's width, at most 320).
    #[arg(long, value_name = "PIXELS")]
    pub width: Option<u32>,
    /// Each tile's label: the frame number (from the file's metadata, else its name's
    /// digits), the file name, or none.
    #[arg(long, value_enum, default_value_t = LabelSource::Frame)]
    pub label: LabelSource,
    /// Pixels between tiles and around the grid.
    #[arg(long, value_name = "PIXELS", default_value_t = DEFAULT_GAP)]
    pub gap: u32,
    /// Background colour: #rrggbb (sRGB), a grey level 0-255, or r,g,b (linear)
    /// (default #202020).
    #[arg(long, value_name = "COLOUR", value_parser = parse_colour)]
    pub background: Option<Colour>,
    /// A title above the grid.
    #[arg(long)]
    pub title: Option<String>,
}

impl SheetArgs {
    /// The plan the flags ask for.
    pub fn plan(self) -> SheetPlan {
        let mut plan = SheetPlan::new(self.frames, self.out);
        plan.label = self.label;
        plan.options.columns = self.columns;
        plan.options.tile_width = self.width;
        plan.options.gap = self.gap;
        if let Some(b) = self.background {
            plan.options.background = b.srgb8();
        }
        plan.options.title = self.title;
        plan
    }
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

#[cfg(test)]
mod tests {
    use super::*;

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
