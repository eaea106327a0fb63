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
mod legend;
mod markup;
pub mod pgf;
mod raster;
mod svg;

pub use chart::{Band, Chart};
pub use colors::Color;
pub use heatmap::{ColorScale, Corner, Heatmap, Transform, colorbar_ticks, tick_label};
pub use markup::{Piece, parse_markup};
pub use raster::{DPI, SVG_PX_PER_INCH, WEB_DPI};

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

/// An entry of a figure's shared legend: what its swatch is drawn from and its text.
#[derive(Debug, Clone, PartialEq)]
pub enum LegendEntry {
    /// A line in a curve's style (colour, dashes, width, time colouring; the curve has no
    /// points).
    Line(Curve),
    /// A band's translucent fill.
    Band {
        /// The text.
        label: String,
        /// The fill colour.
        color: Color,
    },
    /// A marker.
    Marker {
        /// The text.
        label: String,
        /// The marker colour.
        color: Color,
    },
}

impl LegendEntry {
    /// The entry of a labelled curve (its style without its points).
    fn of_curve(c: &Curve) -> Option<Self> {
        c.label.as_ref()?;
        Some(Self::Line(Curve {
            points: Vec::new(),
            arrows: 0,
            start_marker: false,
            ..c.clone()
        }))
    }

    /// The text of the entry.
    pub fn label(&self) -> &str {
        match self {
            Self::Line(c) => c.label.as_deref().unwrap_or(""),
            Self::Band { label, .. } | Self::Marker { label, .. } => label,
        }
    }
}

impl Panel {
    /// The panel's own legend entries, in order, without repeats.
    pub fn legend_entries(&self) -> Vec<LegendEntry> {
        let mut out: Vec<LegendEntry> = Vec::new();
        let mut push = |e: LegendEntry| {
            if !out.contains(&e) {
                out.push(e);
            }
        };
        match self {
            Panel::Heatmap(h) => h.curves.iter().filter_map(LegendEntry::of_curve).for_each(&mut push),
            Panel::Chart(c) => {
                c.bands.iter().filter(|b| !b.label.is_empty()).for_each(|b| {
                    push(LegendEntry::Band {
                        label: b.label.clone(),
                        color: b.color,
                    });
                });
                c.curves.iter().filter_map(LegendEntry::of_curve).for_each(&mut push);
                c.marker_labels.iter().for_each(|(color, label)| {
                    push(LegendEntry::Marker {
                        label: label.clone(),
                        color: *color,
                    });
                });
            }
        }
        out
    }

    /// Removes the legend entries in `shared` from the panel (the curves stay, unlabelled).
    fn drop_entries(&mut self, shared: &[LegendEntry]) {
        let drop_curves = |curves: &mut Vec<Curve>| {
            for c in curves {
                if LegendEntry::of_curve(c).is_some_and(|e| shared.contains(&e)) {
                    c.label = None;
                }
            }
        };
        match self {
            Panel::Heatmap(h) => drop_curves(&mut h.curves),
            Panel::Chart(c) => {
                drop_curves(&mut c.curves);
                for b in &mut c.bands {
                    let e = LegendEntry::Band {
                        label: b.label.clone(),
                        color: b.color,
                    };
                    if shared.contains(&e) {
                        b.label.clear();
                    }
                }
                c.marker_labels.retain(|(color, label)| {
                    !shared.contains(&LegendEntry::Marker {
                        label: label.clone(),
                        color: *color,
                    })
                });
            }
        }
    }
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
    /// The figure's own legend, drawn once in a strip above the panels (entries the panels
    /// share; see [`Figure::share_legend`]).
    pub legend: Vec<LegendEntry>,
    /// The label of one colour bar for all heat maps, drawn at the right of the figure when
    /// they all use the same colour map, transform and limits (see
    /// [`Figure::share_colorbar`]); otherwise each heat map draws its own.
    pub colorbar: Option<String>,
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
            legend: Vec::new(),
            colorbar: None,
        }
    }

    /// Moves every legend entry that appears in more than one panel (same text and same
    /// swatch) into the figure's legend, drawn once above the panels; entries of a single
    /// panel stay in its own legend. Returns how many entries moved.
    pub fn share_legend(&mut self) -> usize {
        let per: Vec<Vec<LegendEntry>> = self.panels.iter().map(Panel::legend_entries).collect();
        let mut shared: Vec<LegendEntry> = Vec::new();
        for (i, entries) in per.iter().enumerate() {
            for e in entries {
                if !shared.contains(e) && per.iter().enumerate().any(|(j, o)| j != i && o.contains(e)) {
                    shared.push(e.clone());
                }
            }
        }
        for p in &mut self.panels {
            p.drop_entries(&shared);
        }
        let n = shared.len();
        for e in shared {
            if !self.legend.contains(&e) {
                self.legend.push(e);
            }
        }
        n
    }

    /// Shares one colour scale between the heat maps ([`Figure::share_color_scale`]) and
    /// draws it as one colour bar labelled `label` at the right of the figure.
    pub fn share_colorbar(&mut self, label: impl Into<String>) {
        self.share_color_scale();
        self.colorbar = Some(label.into());
    }

    /// The colour map, transform and transformed limits of the figure's one colour bar: when
    /// [`Figure::colorbar`] is set and every heat map has the same ones.
    pub fn shared_colorbar(&self) -> Option<(ColorScale, Transform, (f64, f64), &str)> {
        let label = self.colorbar.as_deref()?;
        let mut maps = self.panels.iter().filter_map(|p| match p {
            Panel::Heatmap(h) => Some(h),
            Panel::Chart(_) => None,
        });
        let first = maps.next()?;
        let key = (first.scale, first.transform, first.color_limits());
        maps.all(|h| (h.scale, h.transform, h.color_limits()) == key)
            .then_some((key.0, key.1, key.2, label))
    }

    /// The height of the figure's legend strip in pixels (0 without one).
    fn legend_height(&self) -> u32 {
        if self.legend.is_empty() {
            return 0;
        }
        register_font();
        let rows = legend::layout(&self.legend, self.size_without_legend().0).len() as u32;
        legend::ROW * rows + 2 * legend::PAD
    }

    fn size_without_legend(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(self.columns).max(1) as u32;
        let cols = self.columns.min(self.panels.len()).max(1) as u32;
        let bar = if self.shared_colorbar().is_some() {
            heatmap::BAR_WIDTH
        } else {
            0
        };
        (self.panel_size.0 * cols + bar, self.panel_size.1 * rows)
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

    /// The figure's size in SVG pixels (96 to the inch): the panels, the shared colour bar
    /// and the legend strip.
    pub fn size(&self) -> (u32, u32) {
        let (w, h) = self.size_without_legend();
        (w, h + self.legend_height())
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
    let strip = fig.legend_height();
    let (top, rest) = root.split_vertically(strip);
    if strip > 0 {
        legend::draw(&top, &fig.legend)?;
    }
    let rows = fig.panels.len().div_ceil(fig.columns);
    let bar = fig.shared_colorbar();
    let (w, _) = rest.dim_in_pixel();
    let (grid, bar_area) = rest.split_horizontally(w - if bar.is_some() { heatmap::BAR_WIDTH } else { 0 });
    let cols = fig.columns.min(fig.panels.len()).max(1);
    let areas = grid.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(areas) {
        match panel {
            Panel::Heatmap(h) => heatmap::draw(&area, h, bar.is_none())?,
            Panel::Chart(c) => chart::draw(&area, c)?,
        }
    }
    if let Some((scale, transform, limits, label)) = bar {
        // the bar spans the rows that hold heat maps
        let map_rows: Vec<usize> = fig
            .panels
            .iter()
            .enumerate()
            .filter(|(_, p)| matches!(p, Panel::Heatmap(_)))
            .map(|(k, _)| k / cols)
            .collect();
        let (r0, r1) = (
            map_rows.iter().copied().min().unwrap_or(0) as u32,
            map_rows.iter().copied().max().unwrap_or(0) as u32 + 1,
        );
        let (_, h) = bar_area.dim_in_pixel();
        let ph = fig.panel_size.1;
        let area = bar_area.shrink((0, r0 * ph), (heatmap::BAR_WIDTH, (r1 * ph).min(h) - r0 * ph));
        heatmap::draw_colorbar(&area, scale, transform, label, limits)?;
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
    render_png_at(fig, DPI)
}

/// Renders a figure as PNG bytes at `dpi` dots per inch of its physical size (e.g.
/// [`WEB_DPI`] for a web page).
///
/// # Errors
/// [`PlotError`] when the data cannot be drawn or the rasteriser fails.
pub fn render_png_at(fig: &Figure, dpi: f64) -> Result<Vec<u8>, PlotError> {
    raster::svg_to_png(&render_svg(fig)?, dpi)
}

/// Rasterises an SVG document from [`render_svg`] at `dpi` dots per inch of its physical
/// size, as PNG bytes (so one drawing gives the SVG and PNGs at several resolutions).
///
/// # Errors
/// [`PlotError`] when the document cannot be parsed or the rasteriser fails.
pub fn rasterize(svg: &str, dpi: f64) -> Result<Vec<u8>, PlotError> {
    raster::svg_to_png(svg, dpi)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn map(title: &str, scale: f64) -> Heatmap {
        let x: Vec<f64> = (0..9).map(|i| i as f64 / 8.0 - 0.5).collect();
        let values = x
            .iter()
            .flat_map(|y| x.iter().map(move |x| Some(scale * (x - y))))
            .collect();
        let mut h = Heatmap::new(title, x.clone(), x, values);
        h.value_label = format!("{title} value");
        h.curves.push(
            Curve::new(vec![(-0.5, -0.5), (0.5, 0.5)])
                .dashed()
                .width(1)
                .label("singular line α_1 = α_2"),
        );
        h
    }

    /// The trimmed contents of the `<text>` elements.
    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| {
                let body = &t[t.find('>')? + 1..];
                Some(body[..body.find("</text>")?].trim().to_string())
            })
            .collect()
    }

    /// Count of `<image` elements (each heat map's raster, each colour bar's).
    fn images(svg: &str) -> usize {
        svg.matches("<image ").count()
    }

    /// The filter each raster image of a parsed tree is scaled with, in drawing order.
    fn image_filters(group: &resvg::usvg::Group, out: &mut Vec<resvg::usvg::ImageRendering>) {
        for node in group.children() {
            match node {
                resvg::usvg::Node::Group(g) => image_filters(g, out),
                resvg::usvg::Node::Image(i) => out.push(i.rendering_mode()),
                _ => {}
            }
        }
    }

    #[test]
    fn heat_map_rasters_are_scaled_bilinearly_when_rasterised() {
        let fig = Figure::grid(vec![Panel::Heatmap(map("a", 1.0))], 1);
        let tree = raster::parse(&render_svg(&fig).unwrap()).unwrap();
        let mut filters = Vec::new();
        image_filters(tree.root(), &mut filters);
        // the map's raster and its colour bar's, both smooth (bilinear): the default,
        // bicubic, took half of a small figure's rendering time
        assert_eq!(filters, vec![resvg::usvg::ImageRendering::Smooth; 2]);
    }

    #[test]
    fn a_legend_the_panels_share_is_drawn_once() {
        let mut fig = Figure::grid(vec![Panel::Heatmap(map("a", 1.0)), Panel::Heatmap(map("b", 2.0))], 1);
        let own = render_svg(&fig).unwrap();
        assert_eq!(own.matches("singular line").count(), 2);
        let (w, h) = fig.size();
        assert_eq!(fig.share_legend(), 1);
        let shared = render_svg(&fig).unwrap();
        assert_eq!(
            shared.matches("singular line").count(),
            1,
            "one legend entry for the figure"
        );
        // the strip sits above the panels, which keep their size
        assert_eq!(fig.size().0, w);
        assert!(fig.size().1 > h);
        let Some(LegendEntry::Line(c)) = fig.legend.first() else {
            panic!("{:?}", fig.legend)
        };
        assert_eq!(c.style, LineStyle::Dashed, "the swatch keeps the curve's style");
        // an entry of one panel only stays in that panel
        let mut fig = Figure::grid(vec![Panel::Heatmap(map("a", 1.0)), Panel::Heatmap(map("b", 2.0))], 1);
        if let Panel::Heatmap(h) = &mut fig.panels[1] {
            h.curves
                .push(Curve::new(vec![(0.0, 0.0), (0.1, 0.2)]).label("only here"));
        }
        assert_eq!(fig.share_legend(), 1);
        assert_eq!(fig.panels[1].legend_entries().len(), 1);
        assert!(fig.panels[0].legend_entries().is_empty());
        // and the TeX has the entry once, in the shared legend
        let tex = pgf::render_pgf(&fig, "f").unwrap().tex;
        assert_eq!(tex.matches("singular line").count(), 1, "{tex}");
        assert!(tex.contains("name=lmsharedlegend, hide axis"), "{tex}");
    }

    #[test]
    fn a_shared_scale_gets_one_colour_bar() {
        let panels = || vec![Panel::Heatmap(map("a", 1.0)), Panel::Heatmap(map("b", 2.0))];
        // two maps with their own scales: a map and a bar each
        let fig = Figure::grid(panels(), 2);
        assert_eq!(images(&render_svg(&fig).unwrap()), 4);
        // one shared scale: two maps and one bar, at the right of the figure
        let mut fig = Figure::grid(panels(), 2);
        fig.share_colorbar("value");
        assert!(fig.shared_colorbar().is_some());
        let svg = render_svg(&fig).unwrap();
        assert_eq!(images(&svg), 3);
        let t = texts(&svg);
        assert!(t.iter().any(|t| t == "value"), "the shared bar's label");
        assert!(!t.iter().any(|t| t == "a value"), "no panel's own bar label");
        // the TeX: one bar for the row
        let tex = pgf::render_pgf(&fig, "f").unwrap().tex;
        assert_eq!(tex.matches(", colorbar,").count(), 1, "{tex}");
        let own = pgf::render_pgf(&Figure::grid(panels(), 2), "f").unwrap().tex;
        assert_eq!(own.matches(", colorbar,").count(), 2);
        // scales that differ after all keep their own bars
        let mut fig = Figure::grid(panels(), 2);
        fig.colorbar = Some("value".into());
        assert!(fig.shared_colorbar().is_none());
        assert_eq!(images(&render_svg(&fig).unwrap()), 4);
    }
}
