//! # locomech-plot
//!
//! Publication figures from plain data: heat maps with contour lines, a colour bar and curve
//! overlays (gaits, singular lines), and line charts (time series, trajectories, frequency
//! responses with shaded bands). A [`Figure`] is a grid of panels rendered to an SVG string,
//! to PNG bytes (the SVG rasterised by `resvg` at 300 dpi of the figure's physical size, 96 SVG
//! pixels to the inch), to PGFPlots/TikZ source ([`pgf`]), or, for frames of shapes, to an
//! animated GIF ([`animation`]); this crate never touches the
//! file system.
//!
//! Text is set in the bundled DejaVu Sans (Bitstream Vera licence, `fonts/`), so PNGs render
//! identically on machines without system fonts. Labels may carry sub- and superscripts as
//! `J_{LT}` and `10^{3}`; they are set as such in the SVG, the PNG and the TeX output.
//!
//! ```
//! use locomech_plot::{Chart, Curve, Figure, Panel, render_png};
//! let chart = Chart::new("sine", "t", "sin t")
//!     .with_curve(Curve::new((0..50).map(|i| (i as f64 * 0.1, (i as f64 * 0.1).sin())).collect()));
//! let png = render_png(&Figure::single(Panel::Chart(chart))).unwrap();
//! assert_eq!(&png[1..4], b"PNG");
//! ```

#![forbid(unsafe_code)]

pub mod animation;
mod chart;
mod colors;
mod heatmap;
mod markup;
pub mod pgf;
mod raster;
mod svg;

pub use chart::{Band, Chart};
pub use colors::Color;
pub use heatmap::{ColorScale, Corner, Heatmap, Transform, colorbar_ticks, tick_label};
pub use markup::{Piece, parse_markup};
pub use raster::{DPI, SVG_PX_PER_INCH};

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
    /// A dotted line.
    Dotted,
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
    /// Arrowheads showing the direction of travel, evenly spaced along the curve.
    pub arrows: usize,
    /// A filled circle at the first point (the start).
    pub start_marker: bool,
    /// Colour the curve by time (point order, viridis from dark to light) instead of `color`.
    pub time_colored: bool,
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
            arrows: 0,
            start_marker: false,
            time_colored: false,
        }
    }

    /// Makes the curve dotted.
    pub fn dotted(mut self) -> Self {
        self.style = LineStyle::Dotted;
        self
    }

    /// Draws `n` direction arrows along the curve.
    pub fn arrows(mut self, n: usize) -> Self {
        self.arrows = n;
        self
    }

    /// Marks the start with a filled circle.
    pub fn start(mut self) -> Self {
        self.start_marker = true;
        self
    }

    /// Colours the curve by time.
    pub fn time_colored(mut self) -> Self {
        self.time_colored = true;
        self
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
            panel_size: (640, 500),
        }
    }

    /// Gives every heat map the same colour map, transform and limits (computed over all of
    /// them), so that equal colours mean equal values across the panels.
    pub fn share_color_scale(&mut self) {
        let maps: Vec<&Heatmap> = self
            .panels
            .iter()
            .filter_map(|p| match p {
                Panel::Heatmap(h) => Some(h),
                Panel::Chart(_) => None,
            })
            .collect();
        let Some((scale, transform, limits)) = heatmap::shared_scale(&maps) else {
            return;
        };
        for p in &mut self.panels {
            if let Panel::Heatmap(h) = p {
                h.scale = scale;
                h.transform = transform;
                h.limits = Some(limits);
            }
        }
    }

    /// The figure's size in SVG pixels (96 to the inch).
    pub fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(self.columns).max(1) as u32;
        let cols = self.columns.min(self.panels.len()).max(1) as u32;
        (self.panel_size.0 * cols, self.panel_size.1 * rows)
    }
}

pub(crate) const FONT: &str = "sans-serif";
pub(crate) static FONT_BYTES: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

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

/// Renders a figure as PNG bytes: its SVG rasterised at [`DPI`] dots per inch of its physical
/// size.
///
/// # Errors
/// [`PlotError`] when the data cannot be drawn or the rasteriser fails.
pub fn render_png(fig: &Figure) -> Result<Vec<u8>, PlotError> {
    raster::svg_to_png(&render_svg(fig)?, DPI)
}

/// Renders a figure as an SVG document (heat-map rasters are embedded as PNG images; label
/// markup becomes sub- and superscripts).
///
/// # Errors
/// [`PlotError`] when the data cannot be drawn or the backend fails.
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    register_font();
    let mut out = String::new();
    let rasters = std::cell::RefCell::new(svg::Rasters::default());
    {
        let root = svg::SvgWithRasters::with_string(&mut out, fig.size(), &rasters).into_drawing_area();
        draw(root, fig)?;
    }
    rasters.into_inner().embed(&mut out)?;
    Ok(markup::svg_text(&out))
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
