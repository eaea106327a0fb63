//! Line charts: series, shaded vertical bands, legends, optional equal aspect ratio.

use crate::{Color, Curve, FONT, LineStyle, PlotError, backend, padded};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::Color as _;
use plotters_backend::{BackendCoord, DrawingErrorKind};

/// A shaded vertical band `x0 ≤ x ≤ x1` (e.g. the `[ω_nat, ω_mod]` band).
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Left edge.
    pub x0: f64,
    /// Right edge.
    pub x1: f64,
    /// Legend entry.
    pub label: String,
    /// Fill colour (drawn translucent).
    pub color: Color,
}

/// A line chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Panel title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The series.
    pub curves: Vec<Curve>,
    /// Shaded bands, drawn below the series.
    pub bands: Vec<Band>,
    /// Scatter points (drawn as small circles).
    pub markers: Vec<(f64, f64, Color)>,
    /// Legend entries of the markers, by colour.
    pub marker_labels: Vec<(Color, String)>,
    /// Same scale on both axes (trajectories).
    pub equal_aspect: bool,
    /// Fixed x range.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range.
    pub y_range: Option<(f64, f64)>,
}

impl Chart {
    /// An empty chart.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            curves: Vec::new(),
            bands: Vec::new(),
            markers: Vec::new(),
            marker_labels: Vec::new(),
            equal_aspect: false,
            x_range: None,
            y_range: None,
        }
    }

    /// Adds a curve.
    pub fn with_curve(mut self, c: Curve) -> Self {
        self.curves.push(c);
        self
    }

    /// Adds a band.
    pub fn with_band(mut self, b: Band) -> Self {
        self.bands.push(b);
        self
    }

    /// Uses the same scale on both axes.
    pub fn equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }

    pub(crate) fn data_ranges(&self) -> Result<[(f64, f64); 2], PlotError> {
        let pts = self
            .curves
            .iter()
            .flat_map(|c| c.points.iter().copied())
            .chain(self.markers.iter().map(|m| (m.0, m.1)));
        let (mut xl, mut xh, mut yl, mut yh) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for (x, y) in pts.filter(|(x, y)| x.is_finite() && y.is_finite()) {
            xl = xl.min(x);
            xh = xh.max(x);
            yl = yl.min(y);
            yh = yh.max(y);
        }
        for b in &self.bands {
            xl = xl.min(b.x0);
            xh = xh.max(b.x1);
        }
        if !(xl.is_finite() && yl.is_finite()) {
            return Err(PlotError::data(&self.title, "no finite data to draw"));
        }
        let x = self.x_range.unwrap_or_else(|| padded(xl, xh, 0.03));
        let y = self.y_range.unwrap_or_else(|| padded(yl, yh, 0.06));
        Ok([x, y])
    }
}

/// Dash pattern `(dash, gap)` in pixels of a line style (none: solid).
fn dash(style: LineStyle, width: u32) -> Option<(u32, u32)> {
    match style {
        LineStyle::Solid => None,
        LineStyle::Dashed => Some((8 + 2 * width, 5 + width)),
        LineStyle::Dotted => Some((width.max(1), 3 + 2 * width)),
    }
}

/// The colour of point `k` of `n` on a time-coloured curve.
fn time_color(k: usize, n: usize) -> RGBColor {
    let [r, g, b] = crate::colors::sequential(k as f64 / n.saturating_sub(1).max(1) as f64 * 0.92);
    RGBColor(r, g, b)
}

/// Line pieces in backend pixels (a legend swatch, an arrowhead's outline).
pub(crate) struct Strokes {
    /// Endpoints, two per piece.
    points: Vec<BackendCoord>,
    /// Colour and width of each piece.
    styles: Vec<(RGBColor, u32)>,
}

impl<'a> PointCollection<'a, BackendCoord> for &'a Strokes {
    type Point = &'a BackendCoord;
    type IntoIter = &'a [BackendCoord];
    fn point_iter(self) -> &'a [BackendCoord] {
        &self.points
    }
}

impl<DB: DrawingBackend> Drawable<DB> for Strokes {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        pos: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let pts: Vec<BackendCoord> = pos.collect();
        for (pair, (color, width)) in pts.chunks_exact(2).zip(&self.styles) {
            if let [a, b] = pair {
                backend.draw_line(*a, *b, &ShapeStyle::from(color).stroke_width(*width))?;
            }
        }
        Ok(())
    }
}

/// A legend swatch `[x, x + 24]` drawn in the curve's style (dashes, dots, time colours).
pub(crate) fn swatch(c: &Curve, (x, y): BackendCoord) -> Strokes {
    let color = c.color.rgb();
    let width = c.width.max(1);
    let mut parts: Vec<(i32, i32, RGBColor)> = Vec::new();
    match dash(c.style, c.width) {
        None if c.time_colored => {
            for k in 0..6 {
                parts.push((4 * k, 4 * k + 4, time_color(k as usize, 6)));
            }
        }
        None => parts.push((0, 24, color)),
        Some((d, g)) => {
            let mut a = 0i32;
            while a < 24 {
                parts.push((a, (a + d as i32).min(24), color));
                a += (d + g) as i32;
            }
        }
    }
    Strokes {
        points: parts
            .iter()
            .flat_map(|(a, b, _)| [(x + a, y), (x + (*b).max(a + 1), y)])
            .collect(),
        styles: parts.iter().map(|p| (p.2, width)).collect(),
    }
}

pub(crate) fn draw_curve<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    c: &Curve,
) -> Result<(), PlotError> {
    let color = c.color.rgb();
    let style = ShapeStyle::from(&color).stroke_width(c.width);
    let pieces = c.pieces();
    let total: usize = pieces.iter().map(Vec::len).sum();
    let mut seen = 0usize;
    for (k, piece) in pieces.iter().enumerate() {
        let ann = if c.time_colored {
            let n = piece.len();
            let segments = piece.windows(2).enumerate().map(|(i, w)| {
                let col = time_color(seen + i, total);
                PathElement::new(w.to_vec(), ShapeStyle::from(&col).stroke_width(c.width))
            });
            let a = chart.draw_series(segments).map_err(backend)?;
            seen += n;
            a
        } else {
            match dash(c.style, c.width) {
                None => chart
                    .draw_series(LineSeries::new(piece.clone(), style))
                    .map_err(backend)?,
                Some((d, g)) => chart
                    .draw_series(DashedLineSeries::new(piece.clone(), d, g, style))
                    .map_err(backend)?,
            }
        };
        if k == 0
            && let Some(l) = &c.label
        {
            let proto = c.clone();
            ann.label(l.clone()).legend(move |p| swatch(&proto, p));
        }
    }
    if c.start_marker
        && let Some(&p0) = pieces.first().and_then(|p| p.first())
    {
        let col = if c.time_colored { time_color(0, total) } else { color };
        chart
            .draw_series(std::iter::once(Circle::new(p0, 3 + c.width, col.filled())))
            .map_err(backend)?;
        chart
            .draw_series(std::iter::once(Circle::new(p0, 3 + c.width, BLACK.stroke_width(1))))
            .map_err(backend)?;
    }
    if c.arrows > 0 {
        draw_arrows(chart, c, &pieces, total)?;
    }
    Ok(())
}

/// Arrowheads at `c.arrows` evenly spaced points (by arc length in pixels), pointing along
/// the curve.
fn draw_arrows<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    c: &Curve,
    pieces: &[Vec<(f64, f64)>],
    total: usize,
) -> Result<(), PlotError> {
    let px: Vec<Vec<(f64, f64)>> = pieces
        .iter()
        .map(|p| {
            p.iter()
                .map(|q| {
                    let (x, y) = chart.backend_coord(q);
                    (x as f64, y as f64)
                })
                .collect()
        })
        .collect();
    let lengths: Vec<f64> = px
        .iter()
        .map(|p| p.windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).sum())
        .collect();
    let full: f64 = lengths.iter().sum();
    if full <= 0.0 {
        return Ok(());
    }
    let size = 7.0 + 2.0 * c.width as f64;
    let mut heads = Vec::new();
    let mut index_base = 0usize;
    let mut before = 0.0;
    for (p, len) in px.iter().zip(&lengths) {
        for a in 0..c.arrows {
            let target = (a as f64 + 0.5) / c.arrows as f64 * full;
            if target < before || target >= before + len {
                continue;
            }
            let mut acc = before;
            for (i, w) in p.windows(2).enumerate() {
                let seg = (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
                if acc + seg >= target && seg > 0.0 {
                    let t = (target - acc) / seg;
                    let tip = (w[0].0 + t * (w[1].0 - w[0].0), w[0].1 + t * (w[1].1 - w[0].1));
                    let (ux, uy) = ((w[1].0 - w[0].0) / seg, (w[1].1 - w[0].1) / seg);
                    let back = (tip.0 - size * ux, tip.1 - size * uy);
                    let (nx, ny) = (-uy * size * 0.45, ux * size * 0.45);
                    let col = if c.time_colored {
                        time_color(index_base + i, total)
                    } else {
                        c.color.rgb()
                    };
                    heads.push((
                        vec![
                            (tip.0 + 0.5 * size * ux, tip.1 + 0.5 * size * uy),
                            (back.0 + nx, back.1 + ny),
                            (back.0 - nx, back.1 - ny),
                        ],
                        col,
                    ));
                    break;
                }
                acc += seg;
            }
        }
        before += len;
        index_base += p.len();
    }
    let area = chart.plotting_area().strip_coord_spec();
    let (bx, by) = chart.plotting_area().get_base_pixel();
    for (pts, col) in heads {
        let pts: Vec<BackendCoord> = pts
            .iter()
            .map(|(x, y)| (x.round() as i32 - bx, y.round() as i32 - by))
            .collect();
        area.draw(&Polygon::new(pts, col.filled())).map_err(backend)?;
    }
    Ok(())
}

/// Space of the axes around the plotting area: margin, x-label area, y-label area.
const MARGIN: u32 = 12;
const X_LABEL_AREA: u32 = 48;
const Y_LABEL_AREA: u32 = 74;

pub(crate) fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &Chart) -> Result<(), PlotError> {
    let [(mut x0, mut x1), (mut y0, mut y1)] = c.data_ranges()?;
    let area = area.titled(&c.title, (FONT, 19)).map_err(backend)?;
    if c.equal_aspect {
        // widen one range so data units per pixel agree on the exact plotting area
        let (w, h) = area.dim_in_pixel();
        let pw = (w as f64 - (2 * MARGIN + Y_LABEL_AREA) as f64).max(20.0);
        let ph = (h as f64 - (2 * MARGIN + X_LABEL_AREA) as f64).max(20.0);
        let (sx, sy) = ((x1 - x0) / pw, (y1 - y0) / ph);
        if sx > sy {
            let extra = (sx * ph - (y1 - y0)) / 2.0;
            y0 -= extra;
            y1 += extra;
        } else {
            let extra = (sy * pw - (x1 - x0)) / 2.0;
            x0 -= extra;
            x1 += extra;
        }
    }
    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(backend)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .x_labels(7)
        .y_labels(7)
        .x_label_formatter(&|v| crate::heatmap::axis_tick(*v, x1 - x0))
        .y_label_formatter(&|v| crate::heatmap::axis_tick(*v, y1 - y0))
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .draw()
        .map_err(backend)?;
    for b in &c.bands {
        let fill = b.color.rgb().mix(0.18);
        let ann = chart
            .draw_series(std::iter::once(Rectangle::new([(b.x0, y0), (b.x1, y1)], fill.filled())))
            .map_err(backend)?;
        if !b.label.is_empty() {
            ann.label(b.label.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 24, y + 5)], fill.filled()));
        }
    }
    for curve in &c.curves {
        draw_curve(&mut chart, curve)?;
    }
    for &(x, y, col) in &c.markers {
        chart
            .draw_series(std::iter::once(Circle::new((x, y), 4, col.rgb().filled())))
            .map_err(backend)?;
    }
    for (col, label) in &c.marker_labels {
        let col = col.rgb();
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(backend)?
            .label(label.clone())
            .legend(move |(x, y)| Circle::new((x + 12, y), 4, col.filled()));
    }
    if c.curves.iter().any(|k| k.label.is_some())
        || c.bands.iter().any(|b| !b.label.is_empty())
        || !c.marker_labels.is_empty()
    {
        chart
            .configure_series_labels()
            .label_font((FONT, 13))
            .legend_area_size(30)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(backend)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swatches_are_in_the_line_style() {
        let pieces = |c: Curve| swatch(&c, (0, 0)).styles.len();
        assert_eq!(pieces(Curve::new(Vec::new())), 1, "solid: one stroke");
        for width in [1, 2, 3] {
            assert!(
                pieces(Curve::new(Vec::new()).dashed().width(width)) >= 2,
                "dashed, width {width}"
            );
            assert!(
                pieces(Curve::new(Vec::new()).dotted().width(width)) >= 2,
                "dotted, width {width}"
            );
        }
        let s = swatch(&Curve::new(Vec::new()).time_colored(), (0, 0));
        assert!(
            s.styles.windows(2).all(|w| w[0].0 != w[1].0),
            "time colours change along it"
        );
    }
}
