//! Contact sheets: many frames as labelled thumbnails on one image (`inbetween sheet`).
//!
//! **Grid** ([`SheetLayout`]). Every tile has the same size: `tile_width` wide (default the
//! first frame's width, at most [`DEFAULT_TILE_WIDTH`]) and as high as the first frame's aspect
//! makes it. Tiles fill rows left to right, top to bottom, `columns` to a row (default
//! `ceil(sqrt(n))`, a near-square grid, so 16:9 frames make a sheet of about 16:9; never more
//! columns than frames). `gap` pixels of background separate the tiles and surround the grid;
//! an optional title gets a band of its own above it. So the sheet is
//! `columns * tile_w + (columns + 1) * gap` wide and
//! `title_band + rows * tile_h + (rows + 1) * gap` high, at most
//! [`MAX_DIMENSION`] on a side.
//!
//! **Frames** are read as the image readers give them ([`read_png`], [`read_exr`]): linear
//! light, premultiplied alpha. An EXR's linear values are shown as the PNG writer shows a film
//! at exposure 0: clamped to [0, 1] and sRGB-encoded (no tone mapping, so values above 1 clip).
//! A frame whose size differs from the first one's is letterboxed: scaled to fit inside the tile
//! with its own aspect, centred, background around it.
//!
//! **Scaling** happens in linear light on premultiplied values (so edges against transparency
//! do not darken and averages are averages of light), with a Catmull-Rom filter whose support
//! the `image` crate widens by the reduction factor: a big reduction averages every source
//! pixel under the tile pixel's footprint, and the cubic keeps thumbnails sharper than a tent.
//! Its small overshoot is clamped. A frame at the tile's size is copied unchanged, so its
//! codes come through exactly. The tile is then composited over the background in linear
//! light and sRGB-encoded to 8 bits.
//!
//! **Labels** are drawn on each tile, bottom-left, in white with a dark outline so they read on
//! any picture ([`crate::output::text`]); a label wider than its tile is clipped to it.
//!
//! The sheet is an opaque 8-bit RGB PNG, written atomically ([`write_sheet_png`]). Given the
//! same frames and options it is the same bytes.

use std::path::{Path, PathBuf};

use ::image::codecs::png::PngEncoder;
use ::image::imageops::{self, FilterType};
use ::image::{ExtendedColorType, ImageBuffer, ImageEncoder, Rgba, RgbaImage};
use glam::Vec4;
use rayon::prelude::*;
use thiserror::Error;

use crate::output::image::{
    ImageError, read_exr, read_png, srgb_decode, srgb_encode, write_bytes_atomically,
};
use crate::output::text::{Anchor, Font, TextError, TextStyle};
use crate::render::film::{Film, MAX_DIMENSION};

/// The default tile width, in pixels (smaller frames keep their own width).
pub const DEFAULT_TILE_WIDTH: u32 = 320;
/// The default gap between tiles, in pixels.
pub const DEFAULT_GAP: u32 = 4;
/// The largest gap, in pixels.
pub const MAX_GAP: u32 = 1024;
/// The default background: a dark grey, sRGB.
pub const DEFAULT_BACKGROUND: [u8; 3] = [32, 32, 32];

/// How a sheet is laid out and drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct SheetOptions {
    /// Tiles per row (default `ceil(sqrt(n))`); more than the frames is taken as the frames.
    pub columns: Option<u32>,
    /// Tile width in pixels (default: the first frame's width, at most [`DEFAULT_TILE_WIDTH`]).
    pub tile_width: Option<u32>,
    /// Background pixels between tiles and around the grid, at most [`MAX_GAP`].
    pub gap: u32,
    /// The background colour, sRGB.
    pub background: [u8; 3],
    /// A title drawn in a band above the grid.
    pub title: Option<String>,
}

impl Default for SheetOptions {
    fn default() -> Self {
        SheetOptions {
            columns: None,
            tile_width: None,
            gap: DEFAULT_GAP,
            background: DEFAULT_BACKGROUND,
            title: None,
        }
    }
}

/// One frame of a sheet: its file and the label to draw on its tile.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SheetFrame {
    pub path: PathBuf,
    pub label: Option<String>,
}

/// Why a sheet could not be made. Read errors name the file.
#[derive(Debug, Error)]
pub enum SheetError {
    #[error("a contact sheet needs at least one frame")]
    NoFrames,
    #[error("{0}")]
    BadOption(String),
    #[error(
        "the sheet would be {width}x{height} pixels; each side must be at most {MAX_DIMENSION} \
         (use fewer columns, a smaller --width or fewer frames)"
    )]
    TooLarge { width: u64, height: u64 },
    #[error("{}: not a PNG or EXR file (by its extension)", .0.display())]
    UnknownFormat(PathBuf),
    #[error(transparent)]
    Read(ImageError),
    #[error("drawing a label failed: {0}")]
    Text(#[from] TextError),
    #[error("{}: encoding the PNG failed: {message}", path.display())]
    Encode { path: PathBuf, message: String },
    #[error(transparent)]
    Write(ImageError),
}

/// Where everything goes on a sheet, in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SheetLayout {
    /// The number of frames.
    pub count: usize,
    pub columns: u32,
    pub rows: u32,
    /// Every tile's size.
    pub tile: (u32, u32),
    pub gap: u32,
    /// The title band's height (0 without a title).
    pub title_height: u32,
    /// The whole sheet.
    pub size: (u32, u32),
}

impl SheetLayout {
    /// The layout of `count` frames whose first frame is `first` (width, height) in size.
    ///
    /// # Errors
    ///
    /// [`SheetError::NoFrames`]; [`SheetError::BadOption`] for zero columns, a tile width of 0
    /// or above [`MAX_DIMENSION`], a gap above [`MAX_GAP`]; [`SheetError::TooLarge`].
    pub fn new(
        count: usize,
        first: (u32, u32),
        options: &SheetOptions,
    ) -> Result<SheetLayout, SheetError> {
        if count == 0 {
            return Err(SheetError::NoFrames);
        }
        let columns = match options.columns {
            Some(0) => return Err(SheetError::BadOption("--columns must be at least 1".into())),
            Some(c) => u64::from(c).min(count as u64),
            None => (count as f64).sqrt().ceil() as u64,
        };
        let tile_w = match options.tile_width {
            Some(w) if w == 0 || w > MAX_DIMENSION => {
                return Err(SheetError::BadOption(format!(
                    "--width {w}: expected 1 to {MAX_DIMENSION} pixels"
                )));
            }
            Some(w) => w,
            None => first.0.clamp(1, DEFAULT_TILE_WIDTH),
        };
        if options.gap > MAX_GAP {
            return Err(SheetError::BadOption(format!(
                "--gap {}: expected 0 to {MAX_GAP} pixels",
                options.gap
            )));
        }
        let (fw, fh) = (u64::from(first.0.max(1)), u64::from(first.1.max(1)));
        let tile_h = ((u64::from(tile_w) * fh + fw / 2) / fw).max(1);
        let rows = (count as u64).div_ceil(columns);
        let gap = u64::from(options.gap);
        let title_height = match &options.title {
            Some(t) if !t.trim().is_empty() => u64::from(title_band(title_size(
                (columns * u64::from(tile_w)).min(u64::from(MAX_DIMENSION)) as u32,
            ))),
            _ => 0,
        };
        let width = columns * u64::from(tile_w) + (columns + 1) * gap;
        let height = title_height + rows * tile_h + (rows + 1) * gap;
        let max = u64::from(MAX_DIMENSION);
        if width > max || height > max || tile_h > max {
            return Err(SheetError::TooLarge { width, height });
        }
        Ok(SheetLayout {
            count,
            columns: columns as u32,
            rows: rows as u32,
            tile: (tile_w, tile_h as u32),
            gap: gap as u32,
            title_height: title_height as u32,
            size: (width as u32, height as u32),
        })
    }

    /// The top-left pixel of tile `i` (row-major).
    pub fn tile_origin(&self, i: usize) -> (u32, u32) {
        let (c, r) = (i as u32 % self.columns, i as u32 / self.columns);
        (
            self.gap + c * (self.tile.0 + self.gap),
            self.title_height + self.gap + r * (self.tile.1 + self.gap),
        )
    }
}

/// The title's size in pixels per em for a grid `width` pixels wide.
fn title_size(width: u32) -> f32 {
    (width as f32 / 40.0).clamp(12.0, 32.0).round()
}

/// The title band's height for a title of `size`.
fn title_band(size: f32) -> u32 {
    (size * 1.8).round() as u32
}

/// The label's size for tiles `tile_height` pixels high.
pub fn label_size(tile_height: u32) -> f32 {
    (tile_height as f32 * 0.14).clamp(10.0, 28.0).round()
}

/// Reads a frame as a film (linear, premultiplied): a PNG or an EXR, by the extension.
///
/// # Errors
///
/// [`SheetError::UnknownFormat`], [`SheetError::Read`] (naming the file).
pub fn read_frame(path: &Path) -> Result<Film, SheetError> {
    match extension(path).as_str() {
        "png" => read_png(path).map_err(SheetError::Read),
        "exr" => read_exr(path).map_err(SheetError::Read),
        _ => Err(SheetError::UnknownFormat(path.to_path_buf())),
    }
}

/// The lower-case extension of `path` ("" without one).
pub fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Reads every frame (in parallel, at most one full frame per worker in memory), scales it to
/// its tile, labels it and composes the sheet. Frames are read in the order given; the error
/// reported is the first frame's (in that order) that fails.
///
/// # Errors
///
/// [`SheetError::NoFrames`], [`SheetError::UnknownFormat`] (checked for every frame before any
/// is read), the errors of [`SheetLayout::new`] and [`read_frame`].
pub fn compose(
    frames: &[SheetFrame],
    options: &SheetOptions,
) -> Result<(RgbaImage, SheetLayout), SheetError> {
    let Some(first) = frames.first() else {
        return Err(SheetError::NoFrames);
    };
    if let Some(f) = frames
        .iter()
        .find(|f| !matches!(extension(&f.path).as_str(), "png" | "exr"))
    {
        return Err(SheetError::UnknownFormat(f.path.clone()));
    }
    let first_film = read_frame(&first.path)?;
    let layout = SheetLayout::new(
        frames.len(),
        (first_film.width(), first_film.height()),
        options,
    )?;
    let background = options.background;
    let first_tile = make_tile(&first_film, layout.tile, background, first.label.as_deref())?;
    drop(first_film);
    let rest: Vec<Result<RgbaImage, SheetError>> = frames[1..]
        .par_iter()
        .map(|f| {
            let film = read_frame(&f.path)?;
            make_tile(&film, layout.tile, background, f.label.as_deref())
        })
        .collect();
    let mut sheet = blank_sheet(&layout, options)?;
    put(&mut sheet, &first_tile, layout.tile_origin(0));
    for (i, tile) in rest.into_iter().enumerate() {
        put(&mut sheet, &tile?, layout.tile_origin(i + 1));
    }
    Ok((sheet, layout))
}

/// The sheet's background with the title drawn, if any.
fn blank_sheet(layout: &SheetLayout, options: &SheetOptions) -> Result<RgbaImage, SheetError> {
    let [r, g, b] = options.background;
    let mut sheet = RgbaImage::from_pixel(layout.size.0, layout.size.1, Rgba([r, g, b, 255]));
    if let Some(title) = options.title.as_deref()
        && layout.title_height > 0
    {
        let size = title_size(layout.columns * layout.tile.0);
        let text = Font::builtin().render(title, &TextStyle::new(size).with_outline(1.0))?;
        let at = (
            (layout.gap + (size * 0.25) as u32) as f32,
            (layout.gap + layout.title_height) as f32 / 2.0 + layout.gap as f32 / 2.0,
        );
        let pos = text.place(at, Anchor::Left);
        text.draw_rgba8(
            &mut sheet,
            pos,
            Rgba([235, 235, 235, 255]),
            Rgba([0, 0, 0, 160]),
        );
    }
    Ok(sheet)
}

/// Copies `tile` into `sheet` with its top-left pixel at `origin`.
fn put(sheet: &mut RgbaImage, tile: &RgbaImage, origin: (u32, u32)) {
    imageops::replace(sheet, tile, i64::from(origin.0), i64::from(origin.1));
}

/// One tile: `film` scaled to fit `tile` (letterboxed when its aspect differs), over the
/// background, sRGB-encoded, with `label` drawn bottom-left.
///
/// # Errors
///
/// [`SheetError::Text`] (not for any label text: only if the label size were refused).
pub fn make_tile(
    film: &Film,
    tile: (u32, u32),
    background: [u8; 3],
    label: Option<&str>,
) -> Result<RgbaImage, SheetError> {
    let (tw, th) = tile;
    let (fw, fh) = (film.width(), film.height());
    // Fit inside the tile, keeping the frame's aspect.
    let scale = (f64::from(tw) / f64::from(fw)).min(f64::from(th) / f64::from(fh));
    let sw = ((f64::from(fw) * scale).round() as u32).clamp(1, tw);
    let sh = ((f64::from(fh) * scale).round() as u32).clamp(1, th);
    let source: ImageBuffer<Rgba<f32>, Vec<f32>> =
        ImageBuffer::from_fn(fw, fh, |x, y| Rgba(film.pixel(x, y).to_array()));
    let scaled = imageops::resize(&source, sw, sh, FilterType::CatmullRom);
    drop(source);
    let bg = Vec4::new(
        srgb_decode(f32::from(background[0]) / 255.0),
        srgb_decode(f32::from(background[1]) / 255.0),
        srgb_decode(f32::from(background[2]) / 255.0),
        1.0,
    );
    let code = |v: f32| (srgb_encode(v.clamp(0.0, 1.0)) * 255.0).round() as u8;
    let (ox, oy) = ((tw - sw) / 2, (th - sh) / 2);
    let mut out = RgbaImage::from_pixel(
        tw,
        th,
        Rgba([background[0], background[1], background[2], 255]),
    );
    for (x, y, p) in scaled.enumerate_pixels() {
        let v = Vec4::from_array(p.0).max(Vec4::ZERO);
        let a = v.w.min(1.0);
        let c = v + bg * (1.0 - a);
        out.put_pixel(ox + x, oy + y, Rgba([code(c.x), code(c.y), code(c.z), 255]));
    }
    if let Some(label) = label {
        draw_label(&mut out, label)?;
    }
    Ok(out)
}

/// Draws `label` at the bottom-left of `tile`, white with a dark outline.
fn draw_label(tile: &mut RgbaImage, label: &str) -> Result<(), SheetError> {
    let size = label_size(tile.height());
    let outline = (size / 10.0).max(1.0);
    let text = Font::builtin().render(label, &TextStyle::new(size).with_outline(outline))?;
    let margin = (outline.ceil() + size * 0.2).round();
    let pos = text.place_ink((margin, tile.height() as f32 - margin), Anchor::BottomLeft);
    text.draw_rgba8(tile, pos, Rgba([255, 255, 255, 255]), Rgba([0, 0, 0, 200]));
    Ok(())
}

/// Writes `sheet` to `path` as an opaque 8-bit RGB PNG, atomically (the folder must exist).
///
/// # Errors
///
/// [`SheetError::Encode`], [`SheetError::Write`].
pub fn write_sheet_png(path: &Path, sheet: &RgbaImage) -> Result<(), SheetError> {
    let rgb: Vec<u8> = sheet.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect();
    let mut bytes = Vec::new();
    PngEncoder::new(&mut bytes)
        .write_image(&rgb, sheet.width(), sheet.height(), ExtendedColorType::Rgb8)
        .map_err(|e| SheetError::Encode {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    write_bytes_atomically(path, &bytes).map_err(SheetError::Write)
}

/// The frame number in a file name: the last run of ASCII digits in its stem, without leading
/// zeros (`frame_0042.png` gives `42`); `None` without digits.
pub fn digits_in_name(path: &Path) -> Option<String> {
    let stem = path.file_stem()?.to_string_lossy();
    let end = stem.rfind(|c: char| c.is_ascii_digit())? + 1;
    let start = stem[..end]
        .rfind(|c: char| !c.is_ascii_digit())
        .map_or(0, |i| i + 1);
    let digits = stem[start..end].trim_start_matches('0');
    Some(if digits.is_empty() { "0" } else { digits }.to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn film(w: u32, h: u32, f: impl Fn(u32, u32) -> Vec4) -> Film {
        let pixels = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y));
        Film::from_pixels(w, h, pixels.collect()).unwrap()
    }

    #[test]
    fn the_grid_is_near_square_with_gaps_around() {
        let o = SheetOptions::default();
        let l = SheetLayout::new(12, (1280, 720), &o).unwrap();
        assert_eq!((l.columns, l.rows, l.tile), (4, 3, (320, 180)));
        assert_eq!(l.size, (4 * 320 + 5 * 4, 3 * 180 + 4 * 4));
        assert_eq!(l.tile_origin(0), (4, 4));
        assert_eq!(l.tile_origin(5), (4 + 324, 4 + 184));
        let l = SheetLayout::new(
            10,
            (64, 36),
            &SheetOptions {
                columns: Some(4),
                gap: 0,
                ..o.clone()
            },
        )
        .unwrap();
        assert_eq!(
            (l.columns, l.rows, l.tile, l.size),
            (4, 3, (64, 36), (256, 108))
        );
        // More columns than frames: one row of the frames.
        let l = SheetLayout::new(
            3,
            (64, 36),
            &SheetOptions {
                columns: Some(10),
                ..o.clone()
            },
        )
        .unwrap();
        assert_eq!((l.columns, l.rows), (3, 1));
        assert_eq!(SheetLayout::new(1, (100, 50), &o).unwrap().size, (108, 58));
        // A title adds a band above the grid.
        let titled = SheetOptions {
            title: Some("slerp".into()),
            ..o.clone()
        };
        let l = SheetLayout::new(4, (64, 36), &titled).unwrap();
        assert!(l.title_height > 0);
        assert_eq!(l.tile_origin(0).1, l.title_height + 4);
    }

    #[test]
    fn bad_options_and_huge_sheets_are_errors() {
        let o = SheetOptions::default();
        assert!(matches!(
            SheetLayout::new(0, (10, 10), &o),
            Err(SheetError::NoFrames)
        ));
        for bad in [
            SheetOptions {
                columns: Some(0),
                ..o.clone()
            },
            SheetOptions {
                tile_width: Some(0),
                ..o.clone()
            },
            SheetOptions {
                gap: MAX_GAP + 1,
                ..o.clone()
            },
        ] {
            assert!(matches!(
                SheetLayout::new(4, (10, 10), &bad),
                Err(SheetError::BadOption(_))
            ));
        }
        let wide = SheetOptions {
            tile_width: Some(4000),
            ..o.clone()
        };
        assert!(matches!(
            SheetLayout::new(25, (1920, 1080), &wide),
            Err(SheetError::TooLarge { .. })
        ));
        // A very tall frame at the largest width.
        let tall = SheetOptions {
            tile_width: Some(MAX_DIMENSION),
            ..o
        };
        assert!(matches!(
            SheetLayout::new(1, (1, 100), &tall),
            Err(SheetError::TooLarge { .. })
        ));
    }

    #[test]
    fn tiles_keep_codes_scale_in_linear_light_and_letterbox() {
        // At the tile's size the codes come through exactly.
        let f = film(8, 4, |x, y| {
            let c = srgb_decode((x * 30 + y * 7) as f32 / 255.0);
            Vec4::new(c, c, c, 1.0)
        });
        let t = make_tile(&f, (8, 4), [0, 0, 0], None).unwrap();
        for (x, y, p) in t.enumerate_pixels() {
            assert_eq!(u32::from(p[0]), x * 30 + y * 7);
        }
        // A black and white checkerboard halves to mid-grey light (sRGB code 188), not code 128.
        let f = film(64, 64, |x, y| {
            let v = ((x + y) % 2) as f32;
            Vec4::new(v, v, v, 1.0)
        });
        let t = make_tile(&f, (8, 8), [0, 0, 0], None).unwrap();
        for p in t.pixels() {
            assert!((i32::from(p[0]) - 188).abs() <= 2, "{:?}", p);
        }
        // A square frame in a wide tile: background bars left and right.
        let f = film(10, 10, |_, _| Vec4::ONE);
        let t = make_tile(&f, (20, 10), [10, 20, 30], None).unwrap();
        assert_eq!(t.get_pixel(0, 5).0, [10, 20, 30, 255]);
        assert_eq!(t.get_pixel(19, 5).0, [10, 20, 30, 255]);
        assert_eq!(t.get_pixel(10, 5).0, [255, 255, 255, 255]);
        // Transparent pixels show the background.
        let f = film(4, 4, |_, _| Vec4::ZERO);
        let t = make_tile(&f, (4, 4), [10, 20, 30], None).unwrap();
        assert!(t.pixels().all(|p| p.0 == [10, 20, 30, 255]));
    }

    #[test]
    fn labels_mark_the_bottom_left_only() {
        let f = film(64, 36, |_, _| Vec4::new(0.2, 0.3, 0.4, 1.0));
        let plain = make_tile(&f, (64, 36), [0, 0, 0], None).unwrap();
        let labelled = make_tile(&f, (64, 36), [0, 0, 0], Some("42")).unwrap();
        let differs = |x: u32, y: u32| plain.get_pixel(x, y) != labelled.get_pixel(x, y);
        let changed: Vec<(u32, u32)> = (0..36)
            .flat_map(|y| (0..64).map(move |x| (x, y)))
            .filter(|&(x, y)| differs(x, y))
            .collect();
        assert!(changed.len() > 20);
        assert!(
            changed.iter().all(|&(x, y)| x < 32 && y >= 18),
            "{changed:?}"
        );
        // Empty and outsized labels are fine.
        make_tile(&f, (64, 36), [0, 0, 0], Some("")).unwrap();
        make_tile(&f, (4, 2), [0, 0, 0], Some(&"long label ".repeat(50))).unwrap();
    }

    #[test]
    fn frame_numbers_from_file_names() {
        let d = |s: &str| digits_in_name(Path::new(s));
        assert_eq!(d("out/frame_0042.png").as_deref(), Some("42"));
        assert_eq!(d("frame_0000.png").as_deref(), Some("0"));
        assert_eq!(d("shot2_take_17.exr").as_deref(), Some("17"));
        assert_eq!(d("a9/b.png"), None);
        assert_eq!(d("noise.png"), None);
    }
}
