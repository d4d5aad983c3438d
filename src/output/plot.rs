//! Curves over time as an SVG: each object's angular speed (degrees per second) in the top
//! panel and its angle from its first orientation (degrees) in the bottom one, every object on
//! both (`inbetween plot`). Pure data in, a file out, written atomically like the images.
//!
//! Text (title, axis descriptions, tick labels, legend) are SVG `<text>` elements laid out
//! from plotters' own size estimate: no font library is linked, the viewer draws the glyphs.

use std::path::Path;

use plotters::prelude::*;
use thiserror::Error;

use crate::output::image::{ImageError, write_bytes_atomically};

/// One object's curves. `speed` holds `(t, degrees per second)` (samples between frames, at
/// their midpoint times), `angle` holds `(t, degrees from the first sample)` at the frames.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotCurves {
    pub name: String,
    pub speed: Vec<(f64, f64)>,
    pub angle: Vec<(f64, f64)>,
}

/// Why a plot could not be drawn or written.
#[derive(Debug, Error)]
pub enum PlotError {
    #[error("drawing the plot failed: {0}")]
    Draw(String),
    #[error(transparent)]
    Write(#[from] ImageError),
}

/// The SVG's size in pixels.
pub const PLOT_SIZE: (u32, u32) = (960, 720);

/// Renders the two panels to SVG text.
pub fn render_svg(title: &str, curves: &[PlotCurves]) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, PLOT_SIZE).into_drawing_area();
        draw(&root, title, curves).map_err(|e| PlotError::Draw(e.to_string()))?;
        root.present().map_err(|e| PlotError::Draw(e.to_string()))?;
    }
    Ok(svg)
}

/// Renders the plot and writes it to `path` atomically (the folder must exist).
pub fn write_plot_svg(path: &Path, title: &str, curves: &[PlotCurves]) -> Result<(), PlotError> {
    let svg = render_svg(title, curves)?;
    write_bytes_atomically(path, svg.as_bytes())?;
    Ok(())
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn draw(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    title: &str,
    curves: &[PlotCurves],
) -> DrawResult {
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let panels = root.split_evenly((2, 1));
    let (t0, t1) = time_range(curves);
    panel(
        &panels[0],
        "angular speed",
        "deg/s",
        (t0, t1),
        curves,
        |c| &c.speed,
    )?;
    panel(
        &panels[1],
        "angle from the first plotted frame",
        "deg",
        (t0, t1),
        curves,
        |c| &c.angle,
    )?;
    Ok(())
}

fn panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    caption: &str,
    unit: &str,
    (t0, t1): (f64, f64),
    curves: &[PlotCurves],
    pick: impl Fn(&PlotCurves) -> &Vec<(f64, f64)>,
) -> DrawResult {
    let top = curves
        .iter()
        .flat_map(|c| pick(c).iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    let top = if top > 0.0 { top * 1.08 } else { 1.0 };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(t0..t1, 0.0..top)?;
    chart.configure_mesh().x_desc("t (s)").y_desc(unit).draw()?;
    for (i, c) in curves.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let points = pick(c)
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))?
            .label(c.name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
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
            },
            PlotCurves {
                name: "beta".into(),
                speed: vec![(0.05, 15.0), (0.15, 15.0)],
                angle: vec![(0.0, 0.0), (0.1, 1.5), (0.2, 3.0)],
            },
        ]
    }

    #[test]
    fn the_svg_is_written_and_names_every_object() {
        let dir = std::env::temp_dir().join(format!("inbetween-plot-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("curves.svg");
        write_plot_svg(&path, "test", &curves()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let body = text.trim_start();
        assert!(body.starts_with("<svg"), "{}", &body[..body.len().min(80)]);
        assert!(body.trim_end().ends_with("</svg>"));
        assert!(has_text(&text, "alpha") && has_text(&text, "beta"));
        assert!(text.contains("angular speed") && text.contains("<polyline"));
    }

    #[test]
    fn degenerate_input_still_draws() {
        let one = PlotCurves {
            name: "still".into(),
            speed: vec![],
            angle: vec![(2.0, 0.0)],
        };
        let svg = render_svg("one frame", &[one]).unwrap();
        assert!(has_text(&svg, "still"));
        assert!(render_svg("nothing", &[]).unwrap().starts_with("<svg"));
    }
}
