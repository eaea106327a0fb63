//! Heat maps of a scalar field on a uniform grid, with contour lines, a colour bar and curve
//! overlays. Masked grid points (singular shapes) are drawn in light gray.

use crate::colors::{diverging, sequential};
use crate::{Curve, FONT, PlotError, backend};
use contour::ContourBuilder;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// How values map to colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorScale {
    /// Blue–white–red, symmetric about zero.
    Diverging,
    /// Viridis, from the lower to the upper limit.
    Sequential,
}

/// Where a panel's legend sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Corner {
    /// Top left (the default of heat maps).
    #[default]
    UpperLeft,
    /// Top right.
    UpperRight,
    /// Bottom left.
    LowerLeft,
    /// Bottom right.
    LowerRight,
}

impl Corner {
    /// The PGFPlots `legend pos`.
    pub fn tex(self) -> &'static str {
        match self {
            Self::UpperLeft => "north west",
            Self::UpperRight => "north east",
            Self::LowerLeft => "south west",
            Self::LowerRight => "south east",
        }
    }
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
    /// The transformed value (`None` outside the transform's domain).
    pub fn forward(self, v: f64) -> Option<f64> {
        match self {
            Transform::Linear => Some(v),
            Transform::Log => (v > 0.0).then(|| v.log10()),
            Transform::SymLog(c) => Some((v / c).asinh()),
        }
    }

    /// The value of a transformed value.
    pub fn inverse(self, u: f64) -> f64 {
        match self {
            Transform::Linear => u,
            Transform::Log => 10f64.powf(u),
            Transform::SymLog(c) => c * u.sinh(),
        }
    }
}

/// What a colour bar says about a non-linear scale.
fn scale_note(t: Transform) -> Option<String> {
    match t {
        Transform::Linear => None,
        Transform::Log => Some("log scale".into()),
        Transform::SymLog(c) => Some(format!("asinh scale, linear for |v| < {}", tick_label(c))),
    }
}

/// A tick label: at most four significant digits, powers of ten as `10^{k}` markup.
pub fn tick_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { format!("{v}") };
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{v:.digits$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        return s.replace('-', "−");
    }
    let e = a.log10().floor();
    let m = v / 10f64.powf(e);
    let sign = if v < 0.0 { "−" } else { "" };
    if (m.abs() - 1.0).abs() < 1e-9 {
        format!("{sign}10^{{{}}}", e as i64)
    } else {
        format!("{sign}{}×10^{{{}}}", tick_label(m.abs()), e as i64)
    }
}

/// An axis tick label: values within 1e-9 of the axis span of zero are zero (rounding of the
/// tick positions), the rest as [`tick_label`].
pub(crate) fn axis_tick(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() {
        "0".into()
    } else {
        tick_label(v)
    }
}

/// The nice step (1, 2 or 5 × 10^k) nearest above `span / n`, as `(mantissa, k)`.
fn nice_step(span: f64, n: f64) -> (i64, i32) {
    let raw = (span / n).abs().max(f64::MIN_POSITIVE);
    let k = raw.log10().floor() as i32;
    let p = 10f64.powi(k);
    match [1, 2, 5].into_iter().find(|m| *m as f64 * p >= raw * 0.999) {
        Some(m) => (m, k),
        None => (1, k + 1),
    }
}

/// `count · mantissa · 10^k`, correctly rounded (a division for negative `k`), so that ticks
/// are the doubles nearest to their decimal values.
fn decimal(count: i64, mantissa: i64, k: i32) -> f64 {
    let c = (count * mantissa) as f64;
    if k >= 0 { c * 10f64.powi(k) } else { c / 10f64.powi(-k) }
}

/// Colour-bar ticks (values, not transformed) for the transformed limits `(lo, hi)`: evenly
/// spaced nice values on a linear scale, powers of ten on a log scale, and on an asinh scale
/// zero and ±{1, 2, 5}×10^k spaced at least a tenth of the bar apart. Never more than 12.
pub fn colorbar_ticks(transform: Transform, (lo, hi): (f64, f64)) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Vec::new();
    }
    let mut ticks: Vec<f64> = match transform {
        Transform::Linear => {
            let (m, e) = nice_step(hi - lo, 8.0);
            let step = decimal(1, m, e);
            let first = (lo / step - 1e-9).ceil() as i64;
            let last = (hi / step + 1e-9).floor() as i64;
            (first..=last.min(first + 20)).map(|k| decimal(k, m, e)).collect()
        }
        Transform::Log => {
            let (a, b) = (lo.ceil() as i64, hi.floor() as i64);
            let stride = ((b - a) / 8 + 1).max(1);
            let mut t: Vec<f64> = (a..=b).step_by(stride as usize).map(|k| 10f64.powi(k as i32)).collect();
            if t.len() < 2 {
                let (vlo, vhi) = (10f64.powf(lo), 10f64.powf(hi));
                let (m, e) = nice_step(vhi - vlo, 4.0);
                let step = decimal(1, m, e);
                t = ((vlo / step - 1e-9).ceil() as i64..=(vhi / step + 1e-9).floor() as i64)
                    .take(12)
                    .map(|k| decimal(k, m, e))
                    .filter(|v| *v > 0.0)
                    .collect();
            }
            t
        }
        Transform::SymLog(_) => {
            let gap = (hi - lo) / 10.0;
            let (vlo, vhi) = (transform.inverse(lo), transform.inverse(hi));
            let top = vlo.abs().max(vhi.abs());
            let mut candidates = Vec::new();
            if top > 0.0 && top.is_finite() {
                let kmax = top.log10().floor() as i32;
                for pass in [[1.0].as_slice(), &[2.0, 5.0]] {
                    for k in (kmax - 12..=kmax).rev() {
                        for m in pass {
                            let v = m * 10f64.powi(k);
                            candidates.push(v);
                            candidates.push(-v);
                        }
                    }
                }
            }
            let mut chosen: Vec<f64> = Vec::new();
            let mut pos: Vec<f64> = Vec::new();
            if lo <= 0.0 && hi >= 0.0 {
                chosen.push(0.0);
                pos.push(0.0);
            }
            for v in candidates {
                let Some(u) = transform.forward(v) else { continue };
                if u < lo || u > hi || pos.iter().any(|p| (p - u).abs() < gap) {
                    continue;
                }
                chosen.push(v);
                pos.push(u);
            }
            chosen
        }
    };
    ticks.sort_by(f64::total_cmp);
    ticks.dedup();
    ticks.truncate(12);
    ticks
}

/// The common colour map, transform and limits of several heat maps: a symmetric diverging
/// map when any value is negative (asinh-scaled when the values span more than two decades,
/// with the median magnitude as its linear range), else a sequential one (log-scaled in the
/// same case).
pub(crate) fn shared_scale(maps: &[&Heatmap]) -> Option<(ColorScale, Transform, (f64, f64))> {
    let mut v: Vec<f64> = maps
        .iter()
        .flat_map(|h| h.values.iter().flatten().copied())
        .filter(|x| x.is_finite())
        .collect();
    if v.is_empty() {
        return None;
    }
    let signed = v.iter().any(|x| *x < 0.0);
    let mut mags: Vec<f64> = v.iter().map(|x| x.abs()).filter(|x| *x > 0.0).collect();
    mags.sort_by(f64::total_cmp);
    v.sort_by(f64::total_cmp);
    let q = |s: &[f64], p: f64| {
        s.get(((s.len().saturating_sub(1)) as f64 * p).round() as usize)
            .copied()
    };
    let (Some(m_lo), Some(m_med), Some(m_hi)) = (q(&mags, 0.02), q(&mags, 0.5), q(&mags, 0.98)) else {
        return Some((ColorScale::Diverging, Transform::Linear, (-1.0, 1.0)));
    };
    let wide = m_hi > 100.0 * m_lo.max(f64::MIN_POSITIVE);
    if signed {
        let t = if wide {
            Transform::SymLog(m_med)
        } else {
            Transform::Linear
        };
        Some((ColorScale::Diverging, t, (-m_hi, m_hi)))
    } else {
        let t = if wide { Transform::Log } else { Transform::Linear };
        let lo = q(&v, 0.02).unwrap_or(m_lo);
        let hi = q(&v, 0.98).unwrap_or(m_hi);
        if hi > lo {
            Some((ColorScale::Sequential, t, (lo, hi)))
        } else {
            None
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
    /// Where the legend of the curves sits.
    pub legend: Corner,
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
            legend: Corner::UpperLeft,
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
    pub(crate) fn transformed(&self) -> Vec<Option<f64>> {
        self.values
            .iter()
            .map(|v| v.filter(|x| x.is_finite()).and_then(|x| self.transform.forward(x)))
            .collect()
    }

    pub(crate) fn validate(&self) -> Result<(), PlotError> {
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

    /// The field as `pw × ph` RGB pixels (top row first), masked points gray.
    pub(crate) fn raster(&self, tvals: &[Option<f64>], limits: (f64, f64), pw: u32, ph: u32) -> Vec<u8> {
        let (x0, x1) = (self.x[0], self.x[self.x.len() - 1]);
        let (y0, y1) = (self.y[0], self.y[self.y.len() - 1]);
        let mut raster = Vec::with_capacity((pw * ph * 3) as usize);
        for j in 0..ph {
            let y = y1 - (j as f64 + 0.5) / ph as f64 * (y1 - y0);
            for i in 0..pw {
                let x = x0 + (i as f64 + 0.5) / pw as f64 * (x1 - x0);
                let rgb = match self.sample(tvals, x, y) {
                    Some(v) if v.is_finite() => self.color(v, limits),
                    _ => [215, 215, 215],
                };
                raster.extend_from_slice(&rgb);
            }
        }
        raster
    }

    pub(crate) fn color(&self, v: f64, limits: (f64, f64)) -> [u8; 3] {
        color(self.scale, v, limits)
    }
}

/// Width in pixels of a colour bar with its ticks and label.
pub(crate) const BAR_WIDTH: u32 = 110;

/// Draws a heat map panel, with its own colour bar at its right when `own_bar`.
pub(crate) fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    h: &Heatmap,
    own_bar: bool,
) -> Result<(), PlotError> {
    h.validate()?;
    let limits = h.color_limits();
    let tvals = h.transformed();
    let (w, _) = area.dim_in_pixel();
    let (main, bar) = area.split_horizontally(w.saturating_sub(if own_bar { BAR_WIDTH } else { 0 }));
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
        .x_label_formatter(&|v| axis_tick(*v, x1 - x0))
        .y_label_formatter(&|v| axis_tick(*v, y1 - y0))
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .draw()
        .map_err(backend)?;
    let (px, py) = chart.plotting_area().get_pixel_range();
    let (pw, ph) = ((px.end - px.start).max(1) as u32, (py.end - py.start).max(1) as u32);
    let raster = h.raster(&tvals, limits, pw, ph);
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
            .position(match h.legend {
                Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
                Corner::UpperRight => SeriesLabelPosition::UpperRight,
                Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
                Corner::LowerRight => SeriesLabelPosition::LowerRight,
            })
            .draw()
            .map_err(backend)?;
    }
    if own_bar {
        draw_colorbar(&bar, h.scale, h.transform, &h.value_label, limits)?;
    }
    Ok(())
}

fn draw_contours<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    h: &Heatmap,
    tvals: &[Option<f64>],
    limits: (f64, f64),
) -> Result<(), PlotError> {
    let style = ShapeStyle::from(&BLACK.mix(0.45)).stroke_width(1);
    for pts in contour_lines(h, tvals, limits)? {
        chart
            .draw_series(std::iter::once(PathElement::new(pts, style)))
            .map_err(backend)?;
    }
    Ok(())
}

/// The part of segment `a`–`b` inside the rectangle (Liang–Barsky), if any.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0 - x0), (dx, x1 - a.0), (-dy, a.1 - y0), (dy, y1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some(((a.0 + t0 * dx, a.1 + t0 * dy), (a.0 + t1 * dx, a.1 + t1 * dy)))
}

/// A polyline clipped to a rectangle: the pieces inside, split where it leaves.
fn clip_polyline(pts: &[(f64, f64)], xr: (f64, f64), yr: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for w in pts.windows(2) {
        match clip_segment(w[0], w[1], xr, yr) {
            Some((a, b)) => {
                if cur.last() != Some(&a) {
                    if cur.len() >= 2 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur = vec![a];
                }
                cur.push(b);
            }
            None => {
                if cur.len() >= 2 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() >= 2 {
        out.push(cur);
    }
    out
}

/// The contour lines of a heat map, at levels evenly spaced in transformed units strictly
/// inside the colour limits, clipped to the grid.
pub(crate) fn contour_lines(
    h: &Heatmap,
    tvals: &[Option<f64>],
    (lo, hi): (f64, f64),
) -> Result<Vec<Vec<(f64, f64)>>, PlotError> {
    if h.contours == 0 {
        return Ok(Vec::new());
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
    let (x0, x1, y0, y1) = (h.x[0], h.x[nx - 1], h.y[0], h.y[ny - 1]);
    let mut out = Vec::new();
    for line in lines {
        for ls in line.geometry().0.iter() {
            let pts: Vec<(f64, f64)> = ls.0.iter().map(|c| (c.x, c.y)).collect();
            out.extend(clip_polyline(&pts, (x0, x1), (y0, y1)));
        }
    }
    Ok(out)
}

/// The colour of the transformed value `v` between the transformed limits.
fn color(scale: ColorScale, v: f64, (lo, hi): (f64, f64)) -> [u8; 3] {
    let t = (v - lo) / (hi - lo);
    match scale {
        ColorScale::Diverging => diverging(t),
        ColorScale::Sequential => sequential(t),
    }
}

/// A colour bar filling `area`: the map between the transformed limits, ticks at round
/// values, and `label` with the scale's note.
pub(crate) fn draw_colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: ColorScale,
    transform: Transform,
    label: &str,
    (lo, hi): (f64, f64),
) -> Result<(), PlotError> {
    let desc = match scale_note(transform) {
        Some(n) if label.is_empty() => n,
        Some(n) => format!("{label} ({n})"),
        None => label.to_string(),
    };
    let mut bar = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(55)
        .margin_right(8)
        .y_label_area_size(0)
        .right_y_label_area_size(80)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(backend)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(0)
        .y_desc(&desc)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .draw()
        .map_err(backend)?;
    let (px, py) = bar.plotting_area().get_pixel_range();
    let (pw, ph) = ((px.end - px.start).max(1) as u32, (py.end - py.start).max(1) as u32);
    let mut raster = vec![0u8; (pw * ph * 3) as usize];
    for j in 0..ph {
        let v = hi - (j as f64 + 0.5) / ph as f64 * (hi - lo);
        let rgb = color(scale, v, (lo, hi));
        for i in 0..pw {
            let k = ((j * pw + i) * 3) as usize;
            raster[k..k + 3].copy_from_slice(&rgb);
        }
    }
    let image = BitMapElement::with_owned_buffer((0.0, hi), (pw, ph), raster)
        .ok_or_else(|| PlotError::data("colour bar", "raster size mismatch"))?;
    bar.draw_series(std::iter::once(image)).map_err(backend)?;
    // ticks, at the transformed positions of round values
    let (bx, by) = area.get_base_pixel();
    let style = TextStyle::from((FONT, 13).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for v in colorbar_ticks(transform, (lo, hi)) {
        let Some(u) = transform.forward(v) else { continue };
        let (x, y) = bar.backend_coord(&(1.0, u));
        let (x, y) = (x - bx, y - by);
        area.draw(&PathElement::new(vec![(x, y), (x + 5, y)], BLACK.stroke_width(1)))
            .map_err(backend)?;
        area.draw(&Text::new(tick_label(v), (x + 8, y), style.clone()))
            .map_err(backend)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Figure, Panel, render_svg};

    fn field(nx: usize, ny: usize, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> Heatmap {
        let x: Vec<f64> = (0..nx).map(|i| x0 + (x1 - x0) * i as f64 / (nx - 1) as f64).collect();
        let y: Vec<f64> = (0..ny).map(|j| y0 + (y1 - y0) * j as f64 / (ny - 1) as f64).collect();
        let values = y
            .iter()
            .flat_map(|yv| x.iter().map(move |xv| Some(xv + 10.0 * yv)))
            .collect();
        Heatmap::new("plane", x, y, values)
    }

    #[test]
    fn contours_follow_the_field_on_uneven_axes() {
        // x over [0, 4] with 41 points, y over [−1, 0] with 7: v = x + 10 y
        let mut h = field(41, 7, (0.0, 4.0), (-1.0, 0.0));
        // limits that cover the data: no level runs through a saturated (clamped) region
        h.limits = Some((-10.0, 10.0));
        let limits = h.color_limits();
        let lines = contour_lines(&h, &h.transformed(), limits).unwrap();
        assert!(!lines.is_empty());
        let levels: Vec<f64> = (0..h.contours)
            .map(|k| limits.0 + (k as f64 + 0.5) / h.contours as f64 * (limits.1 - limits.0))
            .collect();
        for line in &lines {
            for &(x, y) in line {
                assert!(
                    (0.0..=4.0).contains(&x) && (-1.0..=0.0).contains(&y),
                    "({x}, {y}) off the grid"
                );
            }
            // a plane's contours are straight: every point is on one level
            let v0 = line[0].0 + 10.0 * line[0].1;
            assert!(levels.iter().any(|l| (l - v0).abs() < 1e-9), "{v0} is no level");
            for &(x, y) in line {
                assert!((x + 10.0 * y - v0).abs() < 1e-9, "contour bends at ({x}, {y})");
            }
        }
        // and it draws
        assert!(render_svg(&Figure::single(Panel::Heatmap(h))).is_ok());
    }

    #[test]
    fn linear_ticks_are_round_and_inside() {
        let t = colorbar_ticks(Transform::Linear, (-0.37, 1.2));
        assert_eq!(t, vec![-0.2, 0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2]);
        assert!(colorbar_ticks(Transform::Linear, (1.0, 1.0)).is_empty());
        assert!(colorbar_ticks(Transform::Linear, (f64::NAN, 1.0)).is_empty());
    }

    #[test]
    fn log_ticks_are_powers_of_ten() {
        let t = colorbar_ticks(Transform::Log, (-2.3, 3.1));
        assert_eq!(t, vec![0.01, 0.1, 1.0, 10.0, 100.0, 1000.0]);
        // less than a decade: round values instead
        let t = colorbar_ticks(Transform::Log, (0.1, 0.5));
        assert!(t.len() >= 2 && t.iter().all(|v| (1.25..=3.17).contains(v)), "{t:?}");
    }

    #[test]
    fn asinh_ticks_are_zero_and_round_values_spaced_apart() {
        let tf = Transform::SymLog(0.94);
        let limits = (-(200.0f64 / 0.94).asinh(), (200.0f64 / 0.94).asinh());
        let t = colorbar_ticks(tf, limits);
        assert!(t.contains(&0.0) && t.contains(&100.0) && t.contains(&-100.0), "{t:?}");
        let gap = (limits.1 - limits.0) / 10.0;
        let pos: Vec<f64> = t.iter().map(|v| tf.forward(*v).unwrap()).collect();
        for w in pos.windows(2) {
            assert!(w[1] - w[0] >= gap - 1e-12, "{t:?}");
        }
        for v in &t {
            let m = v.abs() / 10f64.powf(v.abs().log10().floor());
            assert!(
                *v == 0.0 || [1.0, 2.0, 5.0].iter().any(|r| (m - r).abs() < 1e-9),
                "{v} is not round"
            );
        }
        // the bar says it is non-linear
        assert_eq!(scale_note(tf).as_deref(), Some("asinh scale, linear for |v| < 0.94"));
        assert_eq!(scale_note(Transform::Log).as_deref(), Some("log scale"));
        assert_eq!(scale_note(Transform::Linear), None);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(-1.5), "−1.5");
        assert_eq!(tick_label(127.73), "127.7");
        assert_eq!(tick_label(1e5), "10^{5}");
        assert_eq!(tick_label(-2e-5), "−2×10^{-5}");
        assert_eq!(axis_tick(-2.776e-17, 0.6), "0");
    }

    #[test]
    fn a_shared_scale_is_symmetric_for_signed_fields() {
        let a = field(5, 5, (0.0, 1.0), (0.0, 1.0));
        let mut b = field(5, 5, (0.0, 1.0), (0.0, 1.0));
        b.values = b.values.iter().map(|v| v.map(|x| -3.0 * x)).collect();
        let (scale, _, (lo, hi)) = shared_scale(&[&a, &b]).unwrap();
        assert_eq!(scale, ColorScale::Diverging);
        assert_eq!(lo, -hi);
        assert!(shared_scale(&[]).is_none());
    }

    #[test]
    fn any_title_or_label_draws_without_panicking() {
        for text in ["", "_", "^{", "a_{b", "}{", "日本語_{x}", "d(−A)_θ", &"x".repeat(500)] {
            let mut h = field(3, 4, (0.0, 1.0), (-1.0, 1.0));
            h.title = text.to_string();
            h.x_label = text.to_string();
            h.value_label = text.to_string();
            let fig = Figure::single(Panel::Heatmap(h));
            assert!(render_svg(&fig).is_ok(), "{text:?}");
            assert!(crate::pgf::render_pgf(&fig, "f").is_ok(), "{text:?}");
        }
    }

    #[test]
    fn bad_grids_are_errors() {
        let mut h = field(3, 3, (0.0, 1.0), (0.0, 1.0));
        h.values.pop();
        assert!(render_svg(&Figure::single(Panel::Heatmap(h))).is_err());
        let mut h = field(3, 3, (0.0, 1.0), (0.0, 1.0));
        h.x = vec![0.0, 2.0, 1.0];
        assert!(render_svg(&Figure::single(Panel::Heatmap(h))).is_err());
    }
}
