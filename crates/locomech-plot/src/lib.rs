//! # locomech-plot
//!
//! Publication figures from plain data: heat maps with contour lines, a colour bar and curve
//! overlays (gaits, singular lines), and line charts (time series, trajectories, frequency
//! responses with shaded bands). A [`Figure`] is a grid of panels rendered to PNG bytes or an
//! SVG string; this crate never touches the file system.
//!
//! Text is set in the bundled DejaVu Sans (Bitstream Vera licence, `fonts/`), registered at first
//! use, so PNGs render identically on machines without system fonts.
//!
//! ```
//! use locomech_plot::{Chart, Curve, Figure, Panel, render_png};
//! let chart = Chart::new("sine", "t", "sin t")
//!     .with_curve(Curve::new((0..50).map(|i| (i as f64 * 0.1, (i as f64 * 0.1).sin())).collect()));
//! let png = render_png(&Figure::single(Panel::Chart(chart))).unwrap();
//! assert_eq!(&png[1..4], b"PNG");
//! ```

#![forbid(unsafe_code)]

mod chart;
mod colors;
mod heatmap;

pub use chart::{Band, Chart};
pub use colors::Color;
pub use heatmap::{ColorScale, Heatmap, Transform};

use plotters::coord::Shift;
use plotters::prelude::*;
use std::sync::Once;

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The data cannot be drawn (empty, inconsistent sizes, non-finite ranges).
    #[error("cannot draw {what}: {reason}")]
    InvalidData {
        /// Which panel or element.
        what: String,
        /// What is wrong.
        reason: String,
    },
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Backend(String),
}

impl PlotError {
    pub(crate) fn data(what: &str, reason: impl Into<String>) -> Self {
        Self::InvalidData {
            what: what.to_string(),
            reason: reason.into(),
        }
    }
}

pub(crate) fn backend<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Backend(format!("{e:?}"))
}

/// How a curve is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineStyle {
    /// A continuous line.
    Solid,
    /// A dashed line.
    Dashed,
}

/// A polyline drawn on a panel: a data series, a gait, a singular line.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Points in data coordinates; a NaN point breaks the line.
    pub points: Vec<(f64, f64)>,
    /// Legend entry (none: not in the legend).
    pub label: Option<String>,
    /// Stroke colour.
    pub color: Color,
    /// Stroke style.
    pub style: LineStyle,
    /// Stroke width in pixels.
    pub width: u32,
}

impl Curve {
    /// A solid black curve without a label.
    pub fn new(points: Vec<(f64, f64)>) -> Self {
        Self {
            points,
            label: None,
            color: Color::Black,
            style: LineStyle::Solid,
            width: 2,
        }
    }

    /// Sets the legend entry.
    pub fn label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    /// Sets the colour.
    pub fn color(mut self, color: Color) -> Self {
        self.color = color;
        self
    }

    /// Makes the curve dashed.
    pub fn dashed(mut self) -> Self {
        self.style = LineStyle::Dashed;
        self
    }

    /// Sets the stroke width.
    pub fn width(mut self, width: u32) -> Self {
        self.width = width;
        self
    }

    /// The continuous pieces between NaN breaks.
    pub(crate) fn pieces(&self) -> Vec<Vec<(f64, f64)>> {
        let mut out = vec![Vec::new()];
        for &(x, y) in &self.points {
            if x.is_finite() && y.is_finite() {
                out.last_mut().expect("non-empty").push((x, y));
            } else if !out.last().expect("non-empty").is_empty() {
                out.push(Vec::new());
            }
        }
        out.retain(|p| !p.is_empty());
        out
    }
}

/// One panel of a figure.
#[derive(Debug, Clone, PartialEq)]
pub enum Panel {
    /// A heat map.
    Heatmap(Heatmap),
    /// A line chart.
    Chart(Chart),
}

/// Panels on a grid, filled row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The panels.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
    /// Size of one panel in pixels.
    pub panel_size: (u32, u32),
}

impl Figure {
    /// A figure with one panel.
    pub fn single(panel: Panel) -> Self {
        Self::grid(vec![panel], 1)
    }

    /// Panels on a grid with `columns` per row.
    pub fn grid(panels: Vec<Panel>, columns: usize) -> Self {
        Self {
            panels,
            columns: columns.max(1),
            panel_size: (720, 560),
        }
    }

    fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(self.columns).max(1) as u32;
        let cols = self.columns.min(self.panels.len()).max(1) as u32;
        (self.panel_size.0 * cols, self.panel_size.1 * rows)
    }
}

pub(crate) const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            // The bundled font is valid; a failure would only mean no text, not a crash.
            let _ = plotters::style::register_font(FONT, style, FONT_BYTES);
        }
    });
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> Result<(), PlotError> {
    if fig.panels.is_empty() {
        return Err(PlotError::data("figure", "it has no panels"));
    }
    root.fill(&WHITE).map_err(backend)?;
    let rows = fig.panels.len().div_ceil(fig.columns);
    let areas = root.split_evenly((rows, fig.columns));
    for (panel, area) in fig.panels.iter().zip(areas) {
        match panel {
            Panel::Heatmap(h) => heatmap::draw(&area, h)?,
            Panel::Chart(c) => chart::draw(&area, c)?,
        }
    }
    root.present().map_err(backend)?;
    Ok(())
}

/// Renders a figure as PNG bytes.
///
/// # Errors
/// [`PlotError`] when the data cannot be drawn or the backend fails.
pub fn render_png(fig: &Figure) -> Result<Vec<u8>, PlotError> {
    register_font();
    let (w, h) = fig.size();
    let mut buf = vec![255u8; (w as usize) * (h as usize) * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(root, fig)?;
    }
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&buf, w, h, image::ColorType::Rgb8)
        .map_err(backend)?;
    Ok(png)
}

use image::ImageEncoder;

/// Renders a figure as an SVG document (heat-map rasters are embedded as PNG images).
///
/// # Errors
/// [`PlotError`] when the data cannot be drawn or the backend fails.
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    register_font();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, fig.size()).into_drawing_area();
        draw(root, fig)?;
    }
    Ok(out)
}

/// `[lo, hi]` extended by `frac` of its span on both sides (a unit interval around a point).
pub(crate) fn padded(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    if hi > lo {
        let p = (hi - lo) * frac;
        (lo - p, hi + p)
    } else {
        let c = if lo.is_finite() { lo } else { 0.0 };
        let p = c.abs().max(1.0) * 0.5;
        (c - p, c + p)
    }
}
