//! Curves over time as an SVG or a PNG: each object's angular speed (degrees per second) in
//! the top panel, its angle from its first orientation (degrees) in the middle one and the
//! magnitude of its angular acceleration (degrees per second squared) in the bottom one, whose
//! legend gives each object's `∫|α|² dt`; every object on all three (`inbetween plot`). Pure data in, a file out, written atomically like the
//! images.
//!
//! **SVG.** Text (title, axis descriptions, tick labels, legend) are SVG `<text>` elements laid
//! out from plotters' own size estimate: no font library is linked, the viewer draws the glyphs.
//!
//! **PNG.** The same drawing on an 8-bit image through a plotters backend of ours, with text set
//! in the shipped font ([`crate::output::text`]). It is drawn at twice the size (every length
//! doubled) and reduced by averaging each 2x2 block of sRGB codes, which antialiases plotters'
//! integer-vertex lines; the file is opaque 8-bit RGB, the same bytes for the same curves.

use std::path::Path;

use ::image::codecs::png::PngEncoder;
use ::image::{ExtendedColorType, ImageEncoder, Rgba, RgbaImage};
use plotters::coord::Shift;
use plotters::prelude::*;
use thiserror::Error;

use crate::output::image::{ImageError, write_bytes_atomically};

mod backend;

/// One object's curves. `speed` holds `(t, degrees per second)` (samples between frames, at
/// their midpoint times), `angle` holds `(t, degrees from the first sample)` at the frames,
/// `acceleration` holds `(t, degrees per second squared)` and `energy` is `∫|α|² dt` in
/// rad²/s³ (both from the samples; `None` with fewer than three).
#[derive(Debug, Clone, PartialEq)]
pub struct PlotCurves {
    pub name: String,
    pub speed: Vec<(f64, f64)>,
    pub angle: Vec<(f64, f64)>,
    pub acceleration: Vec<(f64, f64)>,
    pub energy: Option<f64>,
}

/// Why a plot could not be drawn or written.
#[derive(Debug, Error)]
pub enum PlotError {
    #[error("drawing the plot failed: {0}")]
    Draw(String),
    #[error("plot size {0}x{1}: each side must be from {MIN_PLOT_SIDE} to {MAX_PLOT_SIDE} pixels")]
    BadSize(u32, u32),
    #[error(transparent)]
    Write(#[from] ImageError),
}

/// The plot's default size in pixels.
pub const PLOT_SIZE: (u32, u32) = (960, 720);
/// The smallest side of a plot, in pixels.
pub const MIN_PLOT_SIDE: u32 = 200;
/// The largest side of a plot, in pixels.
pub const MAX_PLOT_SIDE: u32 = 8192;

/// Whether `(width, height)` is a plot size the writers accept.
pub fn check_plot_size((w, h): (u32, u32)) -> Result<(), PlotError> {
    let side = MIN_PLOT_SIDE..=MAX_PLOT_SIDE;
    if side.contains(&w) && side.contains(&h) {
        Ok(())
    } else {
        Err(PlotError::BadSize(w, h))
    }
}

/// Renders the three panels to SVG text, `size` pixels.
pub fn render_svg(
    title: &str,
    curves: &[PlotCurves],
    size: (u32, u32),
) -> Result<String, PlotError> {
    check_plot_size(size)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(&root, title, curves, 1).map_err(|e| PlotError::Draw(e.to_string()))?;
        root.present().map_err(|e| PlotError::Draw(e.to_string()))?;
    }
    Ok(svg)
}

/// Renders the three panels to an opaque image of `size` pixels (module docs).
pub fn render_png(
    title: &str,
    curves: &[PlotCurves],
    size: (u32, u32),
) -> Result<RgbaImage, PlotError> {
    check_plot_size(size)?;
    let mut big = RgbaImage::from_pixel(2 * size.0, 2 * size.1, Rgba([255, 255, 255, 255]));
    {
        let root = backend::ImageBackend { image: &mut big }.into_drawing_area();
        draw(&root, title, curves, 2).map_err(|e| PlotError::Draw(e.to_string()))?;
        root.present().map_err(|e| PlotError::Draw(e.to_string()))?;
    }
    Ok(RgbaImage::from_fn(size.0, size.1, |x, y| {
        let mut sum = [0u32; 3];
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let p = big.get_pixel(2 * x + dx, 2 * y + dy);
            for c in 0..3 {
                sum[c] += u32::from(p[c]);
            }
        }
        Rgba([
            ((sum[0] + 2) / 4) as u8,
            ((sum[1] + 2) / 4) as u8,
            ((sum[2] + 2) / 4) as u8,
            255,
        ])
    }))
}

/// Renders the plot and writes it to `path` as SVG, atomically (the folder must exist).
pub fn write_plot_svg(
    path: &Path,
    title: &str,
    curves: &[PlotCurves],
    size: (u32, u32),
) -> Result<(), PlotError> {
    let svg = render_svg(title, curves, size)?;
    write_bytes_atomically(path, svg.as_bytes())?;
    Ok(())
}

/// Renders the plot and writes it to `path` as an 8-bit RGB PNG, atomically (the folder must
/// exist).
pub fn write_plot_png(
    path: &Path,
    title: &str,
    curves: &[PlotCurves],
    size: (u32, u32),
) -> Result<(), PlotError> {
    let image = render_png(title, curves, size)?;
    let rgb: Vec<u8> = image.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect();
    let mut bytes = Vec::new();
    PngEncoder::new(&mut bytes)
        .write_image(&rgb, size.0, size.1, ExtendedColorType::Rgb8)
        .map_err(|e| PlotError::Draw(format!("encoding the PNG: {e}")))?;
    write_bytes_atomically(path, &bytes)?;
    Ok(())
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Draws the plot; every length (text sizes, margins, strokes) is multiplied by `scale`.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    curves: &[PlotCurves],
    scale: u32,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22 * scale))?;
    let panels = root.split_evenly((3, 1));
    let (t0, t1) = time_range(curves);
    let plain = |c: &PlotCurves| c.name.clone();
    let panel_of = |area, caption, unit, pick: fn(&PlotCurves) -> &Vec<(f64, f64)>, label| {
        panel(area, caption, unit, (t0, t1), curves, pick, label, scale)
    };
    panel_of(&panels[0], "angular speed", "deg/s", |c| &c.speed, &plain)?;
    panel_of(
        &panels[1],
        "angle from the first plotted frame",
        "deg",
        |c| &c.angle,
        &plain,
    )?;
    panel_of(
        &panels[2],
        "angular acceleration (legend: integral of |a|^2 dt, rad^2/s^3, from the frames)",
        "deg/s^2",
        |c| &c.acceleration,
        &energy_label,
    )?;
    Ok(())
}

/// The acceleration panel's legend: the name and `∫|α|² dt`.
fn energy_label(c: &PlotCurves) -> String {
    match c.energy {
        Some(e) => format!("{}: {}", c.name, significant(e)),
        None => c.name.clone(),
    }
}

/// Four significant digits, in plain or scientific notation as the size asks.
fn significant(x: f64) -> String {
    if x == 0.0 || (1e-3..1e5).contains(&x.abs()) {
        let digits = if x == 0.0 {
            3
        } else {
            (3 - x.abs().log10().floor() as i32).max(0) as usize
        };
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

#[allow(clippy::too_many_arguments)]
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    unit: &str,
    (t0, t1): (f64, f64),
    curves: &[PlotCurves],
    pick: fn(&PlotCurves) -> &Vec<(f64, f64)>,
    label: &dyn Fn(&PlotCurves) -> String,
    scale: u32,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let top = curves
        .iter()
        .flat_map(|c| pick(c).iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    let top = if top > 0.0 { top * 1.08 } else { 1.0 };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16 * scale))
        .margin(10 * scale)
        .x_label_area_size(36 * scale)
        .y_label_area_size(56 * scale)
        .build_cartesian_2d(t0..t1, 0.0..top)?;
    // plotters' default mesh with the axes scaled; the grid's lines stay one pixel wide, so
    // in a PNG they come out at half their strength, lighter than the curves.
    chart
        .configure_mesh()
        .axis_style(BLACK.stroke_width(scale))
        .label_style(("sans-serif", 12 * scale))
        .axis_desc_style(("sans-serif", 12 * scale))
        .x_desc("t (s)")
        .y_desc(unit)
        .draw()?;
    let stroke = 2 * scale;
    for (i, c) in curves.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let points = pick(c)
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let legend = 20 * scale as i32;
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(stroke)))?
            .label(label(c))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + legend, y)], color.stroke_width(stroke))
            });
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 12 * scale))
        .legend_area_size(30 * scale)
        .margin(10 * scale)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK.stroke_width(scale))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

/// The time axis: all samples' times, widened when empty or a single instant.
fn time_range(curves: &[PlotCurves]) -> (f64, f64) {
    let times = curves
        .iter()
        .flat_map(|c| c.speed.iter().chain(&c.angle).map(|p| p.0))
        .filter(|t| t.is_finite());
    let (lo, hi) = times.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
        (lo.min(t), hi.max(t))
    });
    if !(lo <= hi) {
        (0.0, 1.0)
    } else if hi - lo < 1e-9 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Whether the SVG has a text element whose content is `label` (plotters writes it on
    /// its own line).
    pub(crate) fn has_text(svg: &str, label: &str) -> bool {
        svg.lines().any(|l| l.trim() == label)
    }

    fn curves() -> Vec<PlotCurves> {
        vec![
            PlotCurves {
                name: "alpha".into(),
                speed: vec![(0.05, 10.0), (0.15, 20.0)],
                angle: vec![(0.0, 0.0), (0.1, 1.0), (0.2, 3.0)],
                acceleration: vec![(0.1, 100.0)],
                energy: Some(0.030_461_7),
            },
            PlotCurves {
                name: "beta".into(),
                speed: vec![(0.05, 15.0), (0.15, 15.0)],
                angle: vec![(0.0, 0.0), (0.1, 1.5), (0.2, 3.0)],
                acceleration: vec![(0.1, 0.0)],
                energy: Some(0.0),
            },
        ]
    }

    #[test]
    fn the_svg_is_written_and_names_every_object() {
        let dir = std::env::temp_dir().join(format!("inbetween-plot-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("curves.svg");
        write_plot_svg(&path, "test", &curves(), PLOT_SIZE).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let body = text.trim_start();
        assert!(body.starts_with("<svg"), "{}", &body[..body.len().min(80)]);
        assert!(body.trim_end().ends_with("</svg>"));
        assert!(has_text(&text, "alpha") && has_text(&text, "beta"));
        assert!(text.contains("angular speed") && text.contains("<polyline"));
        // The third panel, its legend with each object's energy.
        assert!(text.contains("angular acceleration") && text.contains("deg/s^2"));
        assert!(has_text(&text, "alpha: 0.03046") && has_text(&text, "beta: 0.000"));
    }

    #[test]
    fn the_png_shows_every_curve_in_its_colour_and_is_deterministic() {
        let a = render_png("test", &curves(), PLOT_SIZE).unwrap();
        assert_eq!(a.dimensions(), PLOT_SIZE);
        for i in 0..2 {
            let c = Palette99::pick(i).to_rgba();
            let n = a.pixels().filter(|p| p.0 == [c.0, c.1, c.2, 255]).count();
            assert!(n > 200, "curve {i}: {n} pixels of its colour");
        }
        // Black text and axes, a white background.
        let dark = a
            .pixels()
            .filter(|p| p.0[..3].iter().all(|&c| c < 64))
            .count();
        assert!(dark > 2000, "{dark} dark pixels");
        assert_eq!(a.get_pixel(2, 2).0, [255, 255, 255, 255]);
        let b = render_png("test", &curves(), PLOT_SIZE).unwrap();
        assert!(a == b);
    }

    #[test]
    fn degenerate_input_still_draws() {
        let one = PlotCurves {
            name: "still".into(),
            speed: vec![],
            angle: vec![(2.0, 0.0)],
            acceleration: vec![],
            energy: None,
        };
        let svg = render_svg("one frame", std::slice::from_ref(&one), PLOT_SIZE).unwrap();
        assert!(has_text(&svg, "still"));
        assert!(
            render_svg("nothing", &[], PLOT_SIZE)
                .unwrap()
                .starts_with("<svg")
        );
        // The PNG too, at its size, and bad sizes are refused.
        let png = render_png("one frame", &[one], (300, 200)).unwrap();
        assert_eq!(png.dimensions(), (300, 200));
        render_png("nothing", &[], (200, 200)).unwrap();
        for bad in [(0, 100), (199, 300), (300, MAX_PLOT_SIDE + 1)] {
            assert!(matches!(
                render_png("x", &[], bad),
                Err(PlotError::BadSize(..))
            ));
        }
    }
}
