//! Line charts: series, shaded vertical bands, legends, optional equal aspect ratio.

use crate::{Color, Curve, FONT, LineStyle, PlotError, backend, padded};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::Color as _;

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

    fn data_ranges(&self) -> Result<[(f64, f64); 2], PlotError> {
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

pub(crate) fn draw_curve<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    c: &Curve,
) -> Result<(), PlotError> {
    let color = c.color.rgb();
    let style = ShapeStyle::from(&color).stroke_width(c.width);
    for (k, piece) in c.pieces().into_iter().enumerate() {
        let ann = match c.style {
            LineStyle::Solid => chart.draw_series(LineSeries::new(piece, style)).map_err(backend)?,
            LineStyle::Dashed => chart
                .draw_series(DashedLineSeries::new(piece, 8, 5, style))
                .map_err(backend)?,
        };
        if k == 0
            && let Some(l) = &c.label
        {
            ann.label(l.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
    }
    Ok(())
}

pub(crate) fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &Chart) -> Result<(), PlotError> {
    let [(mut x0, mut x1), (mut y0, mut y1)] = c.data_ranges()?;
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&c.title, (FONT, 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70);
    if c.equal_aspect {
        // Widen one range so data units per pixel agree (approximate plot-area size).
        let (w, h) = area.dim_in_pixel();
        let (pw, ph) = ((w as f64 - 94.0).max(50.0), (h as f64 - 90.0).max(50.0));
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
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(backend)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .draw()
        .map_err(backend)?;
    for b in &c.bands {
        let fill = b.color.rgb().mix(0.18);
        let ann = chart
            .draw_series(std::iter::once(Rectangle::new([(b.x0, y0), (b.x1, y1)], fill.filled())))
            .map_err(backend)?;
        ann.label(b.label.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], fill.filled()));
    }
    for curve in &c.curves {
        draw_curve(&mut chart, curve)?;
    }
    for &(x, y, col) in &c.markers {
        chart
            .draw_series(std::iter::once(Circle::new((x, y), 4, col.rgb().filled())))
            .map_err(backend)?;
    }
    if c.curves.iter().any(|k| k.label.is_some()) || !c.bands.is_empty() {
        chart
            .configure_series_labels()
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(backend)?;
    }
    Ok(())
}
