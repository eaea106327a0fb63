//! Heat maps of a scalar field on a uniform grid, with contour lines, a colour bar and curve
//! overlays. Masked grid points (singular shapes) are drawn in light gray.

use crate::colors::{diverging, sequential};
use crate::{Curve, FONT, PlotError, backend};
use contour::ContourBuilder;
use plotters::coord::Shift;
use plotters::prelude::*;

/// How values map to colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorScale {
    /// Blue–white–red, symmetric about zero.
    Diverging,
    /// Viridis, from the lower to the upper limit.
    Sequential,
}

/// How values are transformed before colouring (and where contour levels are spaced).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Transform {
    /// The values themselves.
    Linear,
    /// `log10(v)` (non-positive values are masked).
    Log,
    /// `asinh(v / c)`: linear near zero, logarithmic beyond `|v| ≈ c`; for signed fields that
    /// grow without bound near a singular set.
    SymLog(f64),
}

impl Transform {
    fn forward(self, v: f64) -> Option<f64> {
        match self {
            Transform::Linear => Some(v),
            Transform::Log => (v > 0.0).then(|| v.log10()),
            Transform::SymLog(c) => Some((v / c).asinh()),
        }
    }

    fn inverse(self, u: f64) -> f64 {
        match self {
            Transform::Linear => u,
            Transform::Log => 10f64.powf(u),
            Transform::SymLog(c) => c * u.sinh(),
        }
    }
}

/// A scalar field on a uniform grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Panel title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Colour-bar label.
    pub value_label: String,
    /// x coordinates of the grid columns (uniform, increasing).
    pub x: Vec<f64>,
    /// y coordinates of the grid rows (uniform, increasing).
    pub y: Vec<f64>,
    /// Values, row-major (`values[j * x.len() + i]` at `(x[i], y[j])`); `None` is masked.
    pub values: Vec<Option<f64>>,
    /// Colour map.
    pub scale: ColorScale,
    /// Value transform applied before colouring.
    pub transform: Transform,
    /// Colour limits; `None` picks robust limits (2nd–98th percentiles, symmetric for a
    /// diverging map), so a field that grows without bound near a singular line stays readable.
    pub limits: Option<(f64, f64)>,
    /// Number of contour lines.
    pub contours: usize,
    /// Curves drawn on top.
    pub curves: Vec<Curve>,
}

impl Heatmap {
    /// A heat map with default styling.
    pub fn new(title: impl Into<String>, x: Vec<f64>, y: Vec<f64>, values: Vec<Option<f64>>) -> Self {
        Self {
            title: title.into(),
            x_label: "α1".into(),
            y_label: "α2".into(),
            value_label: String::new(),
            x,
            y,
            values,
            scale: ColorScale::Diverging,
            transform: Transform::Linear,
            limits: None,
            contours: 12,
            curves: Vec::new(),
        }
    }

    /// The colour limits actually used, in transformed units.
    pub fn color_limits(&self) -> (f64, f64) {
        if let Some((lo, hi)) = self.limits {
            let (a, b) = (self.transform.forward(lo), self.transform.forward(hi));
            if let (Some(a), Some(b)) = (a, b)
                && b > a
            {
                return (a, b);
            }
        }
        let mut v: Vec<f64> = self.transformed().into_iter().flatten().collect();
        if v.is_empty() {
            return (-1.0, 1.0);
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
        let (lo, hi) = match self.scale {
            ColorScale::Diverging => {
                let m = q(0.98).abs().max(q(0.02).abs());
                (-m, m)
            }
            ColorScale::Sequential => (q(0.02), q(0.98)),
        };
        if hi > lo { (lo, hi) } else { crate::padded(lo, hi, 0.0) }
    }

    /// The transformed values (`None` where masked or outside the transform's domain).
    fn transformed(&self) -> Vec<Option<f64>> {
        self.values
            .iter()
            .map(|v| v.filter(|x| x.is_finite()).and_then(|x| self.transform.forward(x)))
            .collect()
    }

    fn validate(&self) -> Result<(), PlotError> {
        let (nx, ny) = (self.x.len(), self.y.len());
        if nx < 2 || ny < 2 {
            return Err(PlotError::data(&self.title, "a heat map needs at least 2×2 points"));
        }
        if self.values.len() != nx * ny {
            return Err(PlotError::data(
                &self.title,
                format!("{} values for a {nx}×{ny} grid", self.values.len()),
            ));
        }
        let inc = |a: &[f64]| a.windows(2).all(|w| w[1] > w[0]) && a.iter().all(|v| v.is_finite());
        if !inc(&self.x) || !inc(&self.y) {
            return Err(PlotError::data(
                &self.title,
                "grid coordinates must be finite and increasing",
            ));
        }
        Ok(())
    }

    /// Bilinear value of `vals` at `(x, y)` where all four corners exist, else the nearest node.
    fn sample(&self, vals: &[Option<f64>], x: f64, y: f64) -> Option<f64> {
        let (nx, ny) = (self.x.len(), self.y.len());
        let fx = ((x - self.x[0]) / (self.x[nx - 1] - self.x[0]) * (nx - 1) as f64).clamp(0.0, (nx - 1) as f64);
        let fy = ((y - self.y[0]) / (self.y[ny - 1] - self.y[0]) * (ny - 1) as f64).clamp(0.0, (ny - 1) as f64);
        let (i0, j0) = ((fx.floor() as usize).min(nx - 2), (fy.floor() as usize).min(ny - 2));
        let (tx, ty) = (fx - i0 as f64, fy - j0 as f64);
        let at = |i: usize, j: usize| vals[j * nx + i];
        match (at(i0, j0), at(i0 + 1, j0), at(i0, j0 + 1), at(i0 + 1, j0 + 1)) {
            (Some(a), Some(b), Some(c), Some(d)) => {
                Some((a * (1.0 - tx) + b * tx) * (1.0 - ty) + (c * (1.0 - tx) + d * tx) * ty)
            }
            _ => at(fx.round() as usize, fy.round() as usize),
        }
    }

    fn color(&self, v: f64, (lo, hi): (f64, f64)) -> [u8; 3] {
        let t = (v - lo) / (hi - lo);
        match self.scale {
            ColorScale::Diverging => diverging(t),
            ColorScale::Sequential => sequential(t),
        }
    }
}

pub(crate) fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, h: &Heatmap) -> Result<(), PlotError> {
    h.validate()?;
    let limits = h.color_limits();
    let tvals = h.transformed();
    let (w, _) = area.dim_in_pixel();
    let (main, bar) = area.split_horizontally(w.saturating_sub(110));
    let (x0, x1) = (h.x[0], h.x[h.x.len() - 1]);
    let (y0, y1) = (h.y[0], h.y[h.y.len() - 1]);
    let mut chart = ChartBuilder::on(&main)
        .caption(&h.title, (FONT, 20))
        .margin(10)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(backend)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&h.x_label)
        .y_desc(&h.y_label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .draw()
        .map_err(backend)?;
    let (px, py) = chart.plotting_area().get_pixel_range();
    let (pw, ph) = ((px.end - px.start).max(1) as u32, (py.end - py.start).max(1) as u32);
    let mut raster = vec![0u8; (pw * ph * 3) as usize];
    for j in 0..ph {
        let y = y1 - (j as f64 + 0.5) / ph as f64 * (y1 - y0);
        for i in 0..pw {
            let x = x0 + (i as f64 + 0.5) / pw as f64 * (x1 - x0);
            let rgb = match h.sample(&tvals, x, y) {
                Some(v) if v.is_finite() => h.color(v, limits),
                _ => [215, 215, 215],
            };
            let k = ((j * pw + i) * 3) as usize;
            raster[k..k + 3].copy_from_slice(&rgb);
        }
    }
    let image = BitMapElement::with_owned_buffer((x0, y1), (pw, ph), raster)
        .ok_or_else(|| PlotError::data(&h.title, "raster size mismatch"))?;
    chart.draw_series(std::iter::once(image)).map_err(backend)?;
    draw_contours(&mut chart, h, &tvals, limits)?;
    for c in &h.curves {
        crate::chart::draw_curve(&mut chart, c)?;
    }
    if h.curves.iter().any(|c| c.label.is_some()) {
        chart
            .configure_series_labels()
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(backend)?;
    }
    draw_colorbar(&bar, h, limits)
}

fn draw_contours<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    h: &Heatmap,
    tvals: &[Option<f64>],
    (lo, hi): (f64, f64),
) -> Result<(), PlotError> {
    if h.contours == 0 {
        return Ok(());
    }
    let (nx, ny) = (h.x.len(), h.y.len());
    let span = hi - lo;
    let clamp = |v: f64| v.clamp(lo - 0.02 * span, hi + 0.02 * span);
    // Masked nodes take the mean of their clamped neighbours, so no level line is drawn
    // through them (levels lie strictly inside the colour limits).
    let mut vals = vec![0.0; nx * ny];
    for j in 0..ny {
        for i in 0..nx {
            vals[j * nx + i] = match tvals[j * nx + i] {
                Some(v) => clamp(v),
                _ => {
                    let mut acc = (0.0, 0);
                    for (di, dj) in [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)] {
                        let (a, b) = (i as i64 + di, j as i64 + dj);
                        if a >= 0
                            && b >= 0
                            && (a as usize) < nx
                            && (b as usize) < ny
                            && let Some(v) = tvals[b as usize * nx + a as usize]
                        {
                            acc = (acc.0 + clamp(v), acc.1 + 1);
                        }
                    }
                    if acc.1 > 0 {
                        acc.0 / acc.1 as f64
                    } else {
                        hi + 0.02 * span
                    }
                }
            };
        }
    }
    let levels: Vec<f64> = (0..h.contours)
        .map(|k| lo + (k as f64 + 0.5) / h.contours as f64 * span)
        .collect();
    let dx = h.x[1] - h.x[0];
    let dy = h.y[1] - h.y[0];
    let builder = ContourBuilder::new(nx, ny, true)
        .x_origin(h.x[0] - 0.5 * dx)
        .y_origin(h.y[0] - 0.5 * dy)
        .x_step(dx)
        .y_step(dy);
    let lines = builder
        .lines(&vals, &levels)
        .map_err(|e| PlotError::data(&h.title, format!("{e:?}")))?;
    let style = ShapeStyle::from(&BLACK.mix(0.45)).stroke_width(1);
    let (x0, x1, y0, y1) = (h.x[0], h.x[nx - 1], h.y[0], h.y[ny - 1]);
    for line in lines {
        for ls in line.geometry().0.iter() {
            let pts: Vec<(f64, f64)> = ls.0.iter().map(|c| (c.x.clamp(x0, x1), c.y.clamp(y0, y1))).collect();
            if pts.len() >= 2 {
                chart
                    .draw_series(std::iter::once(PathElement::new(pts, style)))
                    .map_err(backend)?;
            }
        }
    }
    Ok(())
}

fn draw_colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    h: &Heatmap,
    (lo, hi): (f64, f64),
) -> Result<(), PlotError> {
    let mut bar = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(55)
        .margin_right(8)
        .y_label_area_size(0)
        .right_y_label_area_size(62)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(backend)?;
    let tf = h.transform;
    let label = move |u: &f64| {
        let v = tf.inverse(*u);
        if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-2) {
            format!("{v:.1e}")
        } else {
            format!("{}", (v * 100.0).round() / 100.0)
        }
    };
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(7)
        .y_label_formatter(&label)
        .y_desc(&h.value_label)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .draw()
        .map_err(backend)?;
    let (px, py) = bar.plotting_area().get_pixel_range();
    let (pw, ph) = ((px.end - px.start).max(1) as u32, (py.end - py.start).max(1) as u32);
    let mut raster = vec![0u8; (pw * ph * 3) as usize];
    for j in 0..ph {
        let v = hi - (j as f64 + 0.5) / ph as f64 * (hi - lo);
        let rgb = h.color(v, (lo, hi));
        for i in 0..pw {
            let k = ((j * pw + i) * 3) as usize;
            raster[k..k + 3].copy_from_slice(&rgb);
        }
    }
    let image = BitMapElement::with_owned_buffer((0.0, hi), (pw, ph), raster)
        .ok_or_else(|| PlotError::data("colour bar", "raster size mismatch"))?;
    bar.draw_series(std::iter::once(image)).map_err(backend)?;
    Ok(())
}
