//! PGFPlots/TikZ output: a standalone `.tex` document per figure that compiles with
//! `pdflatex`, its data as tables next to it (one `.dat` per curve, contour set and marker
//! set) and each heat map's raster as a PNG drawn with `\addplot graphics`. Labels become TeX:
//! `J_{LT}` → `J\textsubscript{LT}`, Greek letters and symbols → math mode.

use crate::heatmap::{colorbar_ticks, contour_lines, tick_label};
use crate::markup::{Piece, parse_markup};
use crate::{Chart, Color, ColorScale, Curve, Figure, Heatmap, LineStyle, Panel, PlotError};
use std::fmt::Write as _;

/// A figure as TeX source and the files it reads.
#[derive(Debug, Clone, PartialEq)]
pub struct PgfOutput {
    /// The standalone document.
    pub tex: String,
    /// Files the document reads, by name (relative to the `.tex` file).
    pub files: Vec<(String, Vec<u8>)>,
}

/// TeX for a label with markup: text mode, Greek letters and symbols in math mode, scripts
/// with `\textsubscript`/`\textsuperscript`. Characters TeX cannot set become `?`.
pub fn tex_label(s: &str) -> String {
    parse_markup(s)
        .into_iter()
        .map(|p| match p {
            Piece::Text(t) => tex_text(&t),
            Piece::Sub(t) => format!("\\textsubscript{{{}}}", tex_text(&t)),
            Piece::Sup(t) => format!("\\textsuperscript{{{}}}", tex_text(&t)),
        })
        .collect()
}

fn symbol(c: char) -> Option<&'static str> {
    Some(match c {
        'α' => "\\alpha",
        'β' => "\\beta",
        'γ' => "\\gamma",
        'δ' => "\\delta",
        'ε' => "\\varepsilon",
        'θ' => "\\theta",
        'λ' => "\\lambda",
        'μ' => "\\mu",
        'ν' => "\\nu",
        'ξ' => "\\xi",
        'π' => "\\pi",
        'ρ' => "\\rho",
        'σ' => "\\sigma",
        'τ' => "\\tau",
        'φ' => "\\varphi",
        'ψ' => "\\psi",
        'ω' => "\\omega",
        'Θ' => "\\Theta",
        'Φ' => "\\Phi",
        'Ω' => "\\Omega",
        '−' => "-",
        '≤' => "\\le",
        '≥' => "\\ge",
        '∈' => "\\in",
        '×' => "\\times",
        '·' => "\\cdot",
        '√' => "\\surd",
        '∬' => "\\int\\!\\!\\int",
        // `\to` breaks inside a legend entry (PGFPlots expands it); `\rightarrow` does not
        '→' => "\\rightarrow",
        '°' => "^\\circ",
        '≈' => "\\approx",
        '∓' => "\\mp",
        '±' => "\\pm",
        '∞' => "\\infty",
        '‖' => "\\|",
        '²' => "^2",
        '³' => "^3",
        '₁' => "_1",
        '₂' => "_2",
        '₃' => "_3",
        '∂' => "\\partial",
        '⁻' => "^-",
        '¹' => "^1",
        _ => return None,
    })
}

fn tex_text(s: &str) -> String {
    let mut out = String::new();
    let chars: Vec<char> = s.chars().collect();
    let mut k = 0;
    while let Some(&c) = chars.get(k) {
        // a letter with a combining dot above (u̇) is \dot{u}
        if chars.get(k + 1) == Some(&'\u{307}') {
            let inner = symbol(c).map_or_else(|| c.to_string(), str::to_string);
            let _ = write!(out, "$\\dot{{{inner}}}$");
            k += 2;
            continue;
        }
        match c {
            '#' | '$' | '%' | '&' | '_' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            '\\' => out.push_str("\\textbackslash{}"),
            '|' => out.push_str("$|$"),
            '<' => out.push_str("$<$"),
            '>' => out.push_str("$>$"),
            c if c.is_ascii() => out.push(c),
            c => match symbol(c) {
                Some(m) => {
                    let _ = write!(out, "${m}$");
                }
                None => out.push('?'),
            },
        }
        k += 1;
    }
    out
}

fn rgb(c: Color) -> (u8, u8, u8) {
    let r = c.rgb();
    (r.0, r.1, r.2)
}

/// A number for a TeX table or option (finite; `nan` breaks a line).
fn n(v: f64) -> String {
    if v.is_finite() { format!("{v}") } else { "nan".into() }
}

fn color_name(c: Color, defs: &mut Vec<(String, (u8, u8, u8))>) -> String {
    let v = rgb(c);
    let name = format!("lm{:02x}{:02x}{:02x}", v.0, v.1, v.2);
    if !defs.iter().any(|d| d.0 == name) {
        defs.push((name.clone(), v));
    }
    name
}

fn style_options(c: &Curve, defs: &mut Vec<(String, (u8, u8, u8))>) -> String {
    let dash = match c.style {
        LineStyle::Solid => "solid",
        LineStyle::Dashed => "dashed",
        LineStyle::Dotted => "densely dotted",
    };
    let width = 0.4 * c.width.max(1) as f64;
    if c.time_colored {
        // a mesh's own legend image needs point meta, which a legend does not have: a swatch
        // shaded from viridis' first colour to its last instead
        format!(
            "mesh, colormap/viridis, point meta=explicit, {dash}, line width={width}pt, no markers, legend image code/.code={{\\shade[left color={{rgb,255:red,68;green,1;blue,84}}, right color={{rgb,255:red,253;green,231;blue,37}}] (0cm,-0.06cm) rectangle (0.6cm,0.06cm);}}"
        )
    } else {
        format!(
            "color={}, {dash}, line width={width}pt, no markers",
            color_name(c.color, defs)
        )
    }
}

/// The largest deviation, as a fraction of the axis box, that thinning a curve's table may
/// introduce: 1e-4 of a 13 cm axis is 13 µm, far below a printed line's width.
const THIN_TOLERANCE: f64 = 1e-4;

/// `points` in the unit axis box `ranges`, non-finite points kept as they are.
fn in_box(points: &[(f64, f64)], [(x0, x1), (y0, y1)]: [(f64, f64); 2]) -> Vec<(f64, f64)> {
    let sx = if x1 > x0 { 1.0 / (x1 - x0) } else { 1.0 };
    let sy = if y1 > y0 { 1.0 / (y1 - y0) } else { 1.0 };
    points.iter().map(|&(x, y)| ((x - x0) * sx, (y - y0) * sy)).collect()
}

/// The indices of `points` a `.tex` table keeps: Ramer–Douglas–Peucker on each finite piece
/// in the unit axis box (no point moves the drawn line by more than [`THIN_TOLERANCE`] of the
/// box), with every break (a non-finite point) kept.
fn thinned(points: &[(f64, f64)], ranges: [(f64, f64); 2]) -> Vec<usize> {
    let b = in_box(points, ranges);
    let finite = |i: usize| b[i].0.is_finite() && b[i].1.is_finite();
    let mut keep = vec![false; b.len()];
    let mut i = 0;
    while i < b.len() {
        if !finite(i) {
            keep[i] = true;
            i += 1;
            continue;
        }
        let start = i;
        while i < b.len() && finite(i) {
            i += 1;
        }
        // the piece start..i
        keep[start] = true;
        keep[i - 1] = true;
        let mut stack = vec![(start, i - 1)];
        while let Some((lo, hi)) = stack.pop() {
            if hi <= lo + 1 {
                continue;
            }
            let (p, q) = (b[lo], b[hi]);
            let (dx, dy) = (q.0 - p.0, q.1 - p.1);
            let len = dx.hypot(dy);
            let dist = |r: (f64, f64)| {
                if len > 0.0 {
                    ((r.0 - p.0) * dy - (r.1 - p.1) * dx).abs() / len
                } else {
                    (r.0 - p.0).hypot(r.1 - p.1)
                }
            };
            let (far, d) = (lo + 1..hi)
                .map(|j| (j, dist(b[j])))
                .fold((lo, -1.0), |a, x| if x.1 > a.1 { x } else { a });
            if d > THIN_TOLERANCE {
                keep[far] = true;
                stack.push((lo, far));
                stack.push((far, hi));
            }
        }
    }
    (0..b.len()).filter(|&j| keep[j]).collect()
}

/// `n` arrowheads evenly spaced by arc length in the unit axis box, at `(k + ½)/n` of it:
/// each as `(tip, back)` in data coordinates, `back` a short step behind the tip along the
/// curve's direction there.
fn arrow_tips(points: &[(f64, f64)], ranges: [(f64, f64); 2], n: usize) -> Vec<((f64, f64), (f64, f64))> {
    let b = in_box(points, ranges);
    let seg = |w: &[(f64, f64)]| {
        let l = (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
        if l.is_finite() { l } else { 0.0 }
    };
    let full: f64 = b.windows(2).map(seg).sum();
    if n == 0 || !full.is_finite() || full <= 0.0 {
        return Vec::new();
    }
    let [(x0, x1), (y0, y1)] = ranges;
    let (wx, wy) = (if x1 > x0 { x1 - x0 } else { 1.0 }, if y1 > y0 { y1 - y0 } else { 1.0 });
    let mut out = Vec::with_capacity(n);
    let mut acc = 0.0;
    let mut a = 0;
    for (i, w) in b.windows(2).enumerate() {
        let l = seg(w);
        while a < n && l > 0.0 && acc + l >= (a as f64 + 0.5) / n as f64 * full {
            let t = ((a as f64 + 0.5) / n as f64 * full - acc) / l;
            let (p, q) = (points[i], points[i + 1]);
            let tip = (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1));
            // a step of 1e-3 of the box back along the segment
            let (ux, uy) = ((w[1].0 - w[0].0) / l, (w[1].1 - w[0].1) / l);
            let back = (tip.0 - 1e-3 * ux * wx, tip.1 - 1e-3 * uy * wy);
            out.push((tip, back));
            a += 1;
        }
        acc += l;
    }
    out
}

/// The most points of a time-coloured curve in the `.tex` output: a 10⁴-point mesh exhausts
/// pdflatex's default main memory (5 000 000 words), 2 000 points compile with room to spare.
const MAX_MESH_POINTS: usize = 2000;

struct Writer<'a> {
    stem: &'a str,
    files: Vec<(String, Vec<u8>)>,
    colors: Vec<(String, (u8, u8, u8))>,
    body: String,
}

impl Writer<'_> {
    fn file(&mut self, suffix: &str, bytes: Vec<u8>) -> String {
        let name = format!("{}-{suffix}", self.stem);
        self.files.push((name.clone(), bytes));
        name
    }

    fn curve(&mut self, panel: usize, k: usize, c: &Curve, ranges: [(f64, f64); 2]) {
        let mut dat = String::from(if c.time_colored { "x y t\n" } else { "x y\n" });
        let count = c.points.len().max(2) - 1;
        let mut kept = thinned(&c.points, ranges);
        // a time-coloured curve is a PGFPlots mesh, whose memory grows with its points: at
        // most MAX_MESH_POINTS of them (every stride-th kept one, the last, and every break)
        if c.time_colored && kept.len() > MAX_MESH_POINTS {
            let stride = kept.len().div_ceil(MAX_MESH_POINTS);
            let last = kept.len() - 1;
            kept = kept
                .iter()
                .enumerate()
                .filter(|&(j, &i)| {
                    let (x, y) = c.points[i];
                    j % stride == 0 || j == last || !(x.is_finite() && y.is_finite())
                })
                .map(|(_, &i)| i)
                .collect();
        }
        for &i in &kept {
            let (x, y) = c.points[i];
            if c.time_colored {
                let _ = writeln!(dat, "{} {} {}", n(x), n(y), i as f64 / count as f64);
            } else {
                let _ = writeln!(dat, "{} {}", n(x), n(y));
            }
        }
        let name = self.file(&format!("p{panel}-c{k}.dat"), dat.into_bytes());
        let opts = style_options(c, &mut self.colors);
        let meta = if c.time_colored { ", meta=t" } else { "" };
        let _ = writeln!(
            self.body,
            "\\addplot[{opts}, unbounded coords=jump{}] table[x=x, y=y{meta}] {{{name}}};",
            if c.label.is_none() { ", forget plot" } else { "" }
        );
        if let Some(l) = &c.label {
            let _ = writeln!(self.body, "\\addlegendentry{{{}}}", tex_label(l));
        }
        if c.arrows > 0 {
            // direction arrows evenly spaced by arc length in the axis box, as in the SVG: a
            // tiny segment along the curve ending in an arrowhead at each (a decoration along
            // the whole path would measure its length in TeX points, which overflow)
            let col = color_name(if c.time_colored { Color::Black } else { c.color }, &mut self.colors);
            let size = 0.4 * c.width.max(1) as f64;
            for (tip, back) in arrow_tips(&c.points, ranges, c.arrows) {
                let _ = writeln!(
                    self.body,
                    "\\addplot[-{{Stealth[length={}pt, width={}pt]}}, color={col}, line width={size}pt, no markers, forget plot] coordinates {{({}, {}) ({}, {})}};",
                    n(5.0 + 3.0 * size),
                    n(4.0 + 2.4 * size),
                    n(back.0),
                    n(back.1),
                    n(tip.0),
                    n(tip.1),
                );
            }
        }
        if c.start_marker
            && let Some((x, y)) = c.points.iter().find(|p| p.0.is_finite() && p.1.is_finite())
        {
            let col = color_name(if c.time_colored { Color::Black } else { c.color }, &mut self.colors);
            let _ = writeln!(
                self.body,
                "\\addplot[only marks, mark=*, mark size=2pt, color={col}, forget plot] coordinates {{({}, {})}};",
                n(*x),
                n(*y)
            );
        }
    }

    fn chart(&mut self, panel: usize, c: &Chart) -> Result<(), PlotError> {
        let [(x0, x1), (y0, y1)] = c.data_ranges()?;
        let _ = writeln!(
            self.body,
            "\\nextgroupplot[title={{{}}}, xlabel={{{}}}, ylabel={{{}}}, xmin={}, xmax={}, ymin={}, ymax={}{}, legend pos=north east, legend style={{font=\\scriptsize}}]",
            tex_label(&c.title),
            tex_label(&c.x_label),
            tex_label(&c.y_label),
            n(x0),
            n(x1),
            n(y0),
            n(y1),
            if c.equal_aspect { ", axis equal" } else { "" }
        );
        for b in &c.bands {
            let col = color_name(b.color, &mut self.colors);
            let _ = writeln!(
                self.body,
                "\\addplot[fill={col}, fill opacity=0.18, draw=none, area legend{}] coordinates {{({}, {}) ({}, {}) ({}, {}) ({}, {})}} \\closedcycle;",
                if b.label.is_empty() { ", forget plot" } else { "" },
                n(b.x0),
                n(y0),
                n(b.x0),
                n(y1),
                n(b.x1),
                n(y1),
                n(b.x1),
                n(y0),
            );
            if !b.label.is_empty() {
                let _ = writeln!(self.body, "\\addlegendentry{{{}}}", tex_label(&b.label));
            }
        }
        for (k, curve) in c.curves.iter().enumerate() {
            self.curve(panel, k, curve, [(x0, x1), (y0, y1)]);
        }
        let mut groups: Vec<(Color, Vec<(f64, f64)>)> = Vec::new();
        for &(x, y, col) in &c.markers {
            match groups.iter_mut().find(|g| g.0 == col) {
                Some(g) => g.1.push((x, y)),
                None => groups.push((col, vec![(x, y)])),
            }
        }
        for (k, (col, pts)) in groups.into_iter().enumerate() {
            let mut dat = String::from("x y\n");
            for (x, y) in pts {
                let _ = writeln!(dat, "{} {}", n(x), n(y));
            }
            let name = self.file(&format!("p{panel}-m{k}.dat"), dat.into_bytes());
            let cname = color_name(col, &mut self.colors);
            let label = c.marker_labels.iter().find(|m| m.0 == col).map(|m| tex_label(&m.1));
            let _ = writeln!(
                self.body,
                "\\addplot[only marks, mark=*, mark size=1.5pt, color={cname}{}] table[x=x, y=y] {{{name}}};",
                if label.is_none() { ", forget plot" } else { "" }
            );
            if let Some(l) = label {
                let _ = writeln!(self.body, "\\addlegendentry{{{l}}}");
            }
        }
        Ok(())
    }

    /// A heat map; `bar`: its colour bar's label (none: no bar, the figure's shared bar is
    /// drawn by another panel of the row).
    fn heatmap(&mut self, panel: usize, h: &Heatmap, bar: Option<&str>) -> Result<(), PlotError> {
        h.validate()?;
        let limits = h.color_limits();
        let tvals = h.transformed();
        let (w, hh) = (
            (h.x.len() * 2).clamp(64, 600) as u32,
            (h.y.len() * 2).clamp(64, 600) as u32,
        );
        let png = crate::raster::encode_png(&h.raster(&tvals, limits, w, hh), w, hh, 300.0)?;
        let image = self.file(&format!("p{panel}.png"), png);
        // the colour map: 33 samples of the panel's own map
        let stops: Vec<String> = (0..=32)
            .map(|k| {
                let t = k as f64 / 32.0;
                let [r, g, b] = match h.scale {
                    ColorScale::Diverging => crate::colors::diverging(t),
                    ColorScale::Sequential => crate::colors::sequential(t),
                };
                format!("rgb255({k}cm)=({r},{g},{b})")
            })
            .collect();
        let ticks = colorbar_ticks(h.transform, limits);
        let tick_pos: Vec<String> = ticks.iter().filter_map(|v| h.transform.forward(*v)).map(n).collect();
        let tick_labels: Vec<String> = ticks
            .iter()
            .map(|v| format!("{{{}}}", tex_label(&tick_label(*v))))
            .collect();
        let (x0, x1) = (h.x.first().copied().unwrap_or(0.0), h.x.last().copied().unwrap_or(1.0));
        let (y0, y1) = (h.y.first().copied().unwrap_or(0.0), h.y.last().copied().unwrap_or(1.0));
        let note = match h.transform {
            crate::Transform::Linear => String::new(),
            crate::Transform::Log => " (log scale)".into(),
            crate::Transform::SymLog(c) => format!(" (asinh scale, linear for |v| < {})", tick_label(c)),
        };
        let colorbar = match bar {
            Some(label) => format!(
                ", colorbar, colorbar style={{ytick={{{}}}, yticklabels={{{}}}, ylabel={{{}}}, font=\\scriptsize}}",
                tick_pos.join(","),
                tick_labels.join(","),
                tex_label(&format!("{label}{note}")),
            ),
            None => String::new(),
        };
        let _ = writeln!(
            self.body,
            "\\nextgroupplot[title={{{}}}, xlabel={{{}}}, ylabel={{{}}}, xmin={}, xmax={}, ymin={}, ymax={}, axis on top, enlargelimits=false{colorbar}, colormap={{lm{panel}}}{{{}}}, point meta min={}, point meta max={}, legend pos={}, legend style={{font=\\scriptsize}}]",
            tex_label(&h.title),
            tex_label(&h.x_label),
            tex_label(&h.y_label),
            n(x0),
            n(x1),
            n(y0),
            n(y1),
            stops.join(" "),
            n(limits.0),
            n(limits.1),
            h.legend.tex()
        );
        let _ = writeln!(
            self.body,
            "\\addplot[forget plot] graphics[xmin={}, xmax={}, ymin={}, ymax={}] {{{image}}};",
            n(x0),
            n(x1),
            n(y0),
            n(y1)
        );
        let lines = contour_lines(h, &tvals, limits)?;
        if !lines.is_empty() {
            let mut dat = String::from("x y\n");
            for line in lines {
                for (x, y) in line {
                    let _ = writeln!(dat, "{} {}", n(x), n(y));
                }
                dat.push_str("nan nan\n");
            }
            let name = self.file(&format!("p{panel}-contours.dat"), dat.into_bytes());
            let _ = writeln!(
                self.body,
                "\\addplot[black, opacity=0.45, line width=0.3pt, unbounded coords=jump, no markers, forget plot] table[x=x, y=y] {{{name}}};"
            );
        }
        for (k, c) in h.curves.iter().enumerate() {
            self.curve(panel, k, c, [(x0, x1), (y0, y1)]);
        }
        Ok(())
    }
}

/// The figure's shared legend: the legend of a hidden axis set centred above the panels (one
/// pass of pdflatex, no reference to resolve).
fn shared_legend(fig: &Figure, colors: &mut Vec<(String, (u8, u8, u8))>) -> String {
    if fig.legend.is_empty() {
        return String::new();
    }
    let columns = crate::legend::layout(&fig.legend, fig.size().0)
        .iter()
        .map(|r| r.0.len())
        .max()
        .unwrap_or(1);
    let mut out = format!(
        "\\begin{{axis}}[name=lmsharedlegend, hide axis, scale only axis, width=1pt, height=1pt, xmin=0, xmax=1, ymin=0, ymax=1, at={{(current bounding box.north)}}, anchor=south, legend columns={columns}, legend style={{at={{(0.5,0)}}, anchor=south, draw=none, font=\\small, /tikz/every even column/.append style={{column sep=0.4cm}}}}]\n"
    );
    for e in &fig.legend {
        let image = match e {
            crate::LegendEntry::Line(c) => {
                let c = Curve {
                    time_colored: false,
                    color: if c.time_colored { Color::Purple } else { c.color },
                    ..c.clone()
                };
                style_options(&c, colors)
            }
            crate::LegendEntry::Band { color, .. } => {
                format!(
                    "area legend, fill={}, fill opacity=0.18, draw=none",
                    color_name(*color, colors)
                )
            }
            crate::LegendEntry::Marker { color, .. } => {
                format!(
                    "only marks, mark=*, mark size=1.5pt, color={}",
                    color_name(*color, colors)
                )
            }
        };
        let _ = writeln!(
            out,
            "\\addlegendimage{{{image}}}\n\\addlegendentry{{{}}}",
            tex_label(e.label())
        );
    }
    out.push_str("\\end{axis}\n");
    out
}

/// A figure as a standalone PGFPlots document; `stem` names the files it reads
/// (`<stem>-p1.png`, `<stem>-p1-c1.dat`, …).
///
/// # Errors
/// [`PlotError`] when the data cannot be drawn.
pub fn render_pgf(fig: &Figure, stem: &str) -> Result<PgfOutput, PlotError> {
    if fig.panels.is_empty() {
        return Err(PlotError::data("figure", "it has no panels"));
    }
    let mut w = Writer {
        stem,
        files: Vec::new(),
        colors: Vec::new(),
        body: String::new(),
    };
    let cols = fig.columns.min(fig.panels.len()).max(1);
    // a shared colour bar: drawn by the last heat map of each row, at the right of the row
    let shared = fig.shared_colorbar();
    let last_of_row = |k: usize| {
        let row_end = ((k / cols + 1) * cols).min(fig.panels.len());
        !fig.panels[k + 1..row_end]
            .iter()
            .any(|p| matches!(p, Panel::Heatmap(_)))
    };
    for (k, p) in fig.panels.iter().enumerate() {
        match p {
            Panel::Heatmap(h) => {
                let bar = match shared {
                    None => Some(h.value_label.as_str()),
                    Some((.., label)) => last_of_row(k).then_some(label),
                };
                w.heatmap(k + 1, h, bar)?;
            }
            Panel::Chart(c) => w.chart(k + 1, c)?,
        }
    }
    let rows = fig.panels.len().div_ceil(cols);
    // the panel's physical size (96 SVG pixels to the inch), less room for labels
    let (pw, ph) = (
        fig.panel_size.0 as f64 / 96.0 * 2.54,
        fig.panel_size.1 as f64 / 96.0 * 2.54,
    );
    let legend = shared_legend(fig, &mut w.colors);
    let mut tex = String::from(
        "% Generated by locomech; compile with pdflatex (needs the pgfplots package).\n\\documentclass{standalone}\n\\usepackage[utf8]{inputenc}\n\\usepackage[T1]{fontenc}\n\\usepackage{pgfplots}\n\\pgfplotsset{compat=1.16}\n\\usepgfplotslibrary{groupplots}\n\\usetikzlibrary{arrows.meta}\n",
    );
    for (name, (r, g, b)) in &w.colors {
        let _ = writeln!(tex, "\\definecolor{{{name}}}{{RGB}}{{{r},{g},{b}}}");
    }
    let _ = write!(
        tex,
        "\\begin{{document}}\n\\begin{{tikzpicture}}\n\\begin{{groupplot}}[group style={{group size={cols} by {rows}, horizontal sep=3.2cm, vertical sep=2.4cm}}, width={:.2}cm, height={:.2}cm, scale only axis=false, tick label style={{font=\\footnotesize}}, label style={{font=\\small}}, title style={{font=\\small}}]\n{}\\end{{groupplot}}\n{legend}\\end{{tikzpicture}}\n\\end{{document}}\n",
        pw * 0.8,
        ph * 0.8,
        w.body
    );
    Ok(PgfOutput { tex, files: w.files })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_become_tex() {
        assert_eq!(tex_label("J_{LT} (m a/s)"), "J\\textsubscript{LT} (m a/s)");
        assert_eq!(tex_label("α_1 ≤ 50%"), "$\\alpha$\\textsubscript{1} $\\le$ 50\\%");
        assert_eq!(tex_label("u̇_p"), "$\\dot{u}$\\textsubscript{p}");
        assert_eq!(tex_label("a_{b"), "a\\_\\{b");
        assert_eq!(tex_label("日"), "?");
    }

    #[test]
    fn a_chart_writes_its_curves_as_tables() {
        let fig = Figure::single(Panel::Chart(
            Chart::new("t", "x", "y").with_curve(
                Curve::new(vec![(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0)])
                    .dashed()
                    .label("a_{b}"),
            ),
        ));
        let out = render_pgf(&fig, "fig").unwrap();
        assert!(out.tex.contains("\\addplot[color="), "{}", out.tex);
        assert!(out.tex.contains("dashed"));
        assert!(out.tex.contains("{fig-p1-c0.dat}"));
        assert!(!out.tex.contains("decorate"), "no arrows asked for");
        let (name, dat) = &out.files[0];
        assert_eq!(name, "fig-p1-c0.dat");
        assert_eq!(String::from_utf8_lossy(dat), "x y\n0 1\n1 nan\n2 3\n");
    }

    /// The rows of a `.dat` table.
    fn rows(dat: &[u8]) -> Vec<Vec<f64>> {
        String::from_utf8_lossy(dat)
            .lines()
            .skip(1)
            .map(|l| l.split(' ').map(|v| v.parse().unwrap()).collect())
            .collect()
    }

    #[test]
    fn thinning_keeps_ends_and_breaks_and_moves_no_point_beyond_the_tolerance() {
        let n = 10_001;
        let mut points: Vec<(f64, f64)> = (0..n).map(|i| (f64::from(i), (f64::from(i) * 0.01).sin())).collect();
        points[4_001] = (f64::NAN, f64::NAN);
        let ranges = [(0.0, 10_000.0), (-1.0, 1.0)];
        let kept = thinned(&points, ranges);
        assert!(kept.len() < n as usize / 10, "{} of {n} kept", kept.len());
        for must in [0, 4_000, 4_001, 4_002, 10_000] {
            assert!(kept.contains(&must), "{must} is kept");
        }
        // every dropped point lies within the tolerance of the chord that replaces it
        let b = in_box(&points, ranges);
        for w in kept.windows(2) {
            let (lo, hi) = (w[0], w[1]);
            if !(b[lo].0.is_finite() && b[hi].0.is_finite()) {
                continue;
            }
            let (p, q) = (b[lo], b[hi]);
            let len = (q.0 - p.0).hypot(q.1 - p.1);
            for r in &b[lo + 1..hi] {
                let d = ((r.0 - p.0) * (q.1 - p.1) - (r.1 - p.1) * (q.0 - p.0)).abs() / len;
                assert!(d <= THIN_TOLERANCE, "{d}");
            }
        }
        // and the curve is not reduced to its breaks and ends
        assert!(kept.len() > 20);
    }

    #[test]
    fn long_time_coloured_curves_keep_their_times_within_the_mesh_limit() {
        // a curve that thinning cannot shorten: every point is a corner
        let points: Vec<(f64, f64)> = (0..10_001).map(|i| (f64::from(i), f64::from(i % 2))).collect();
        let fig = Figure::single(Panel::Chart(
            Chart::new("t", "x", "y").with_curve(Curve::new(points).time_colored()),
        ));
        let out = render_pgf(&fig, "fig").unwrap();
        let table = rows(&out.files[0].1);
        assert!(table.len() <= MAX_MESH_POINTS + 2, "{} rows", table.len());
        assert!(table.len() >= MAX_MESH_POINTS / 2, "{} rows", table.len());
        assert_eq!(table[0], vec![0.0, 0.0, 0.0]);
        assert_eq!(table.last().unwrap()[0], 10_000.0);
        for r in &table {
            assert_eq!(r[2], r[0] / 10_000.0, "each point keeps its own time");
        }
        // a short one is written whole
        let short = Figure::single(Panel::Chart(Chart::new("t", "x", "y").with_curve(
            Curve::new((0..50).map(|i| (f64::from(i), f64::from(i % 2))).collect()).time_colored(),
        )));
        assert_eq!(rows(&render_pgf(&short, "s").unwrap().files[0].1).len(), 50);
    }

    #[test]
    fn direction_arrows_sit_on_the_curve_evenly_by_arc_length() {
        // a straight line from (0, 0) to (10, 0): arrows at 1.25, 3.75, 6.25, 8.75
        let curve = Curve::new((0..=10).map(|i| (f64::from(i), 0.0)).collect());
        let fig = Figure::single(Panel::Chart(
            Chart::new("t", "x", "y").with_curve(curve.clone().arrows(4)),
        ));
        let tex = render_pgf(&fig, "fig").unwrap().tex;
        assert!(tex.contains("\\usetikzlibrary{arrows.meta}"), "{tex}");
        let tips = arrow_tips(&curve.points, [(0.0, 10.0), (-1.0, 1.0)], 4);
        assert_eq!(tips.len(), 4);
        for (k, (tip, back)) in tips.iter().enumerate() {
            assert!(
                (tip.0 - (k as f64 + 0.5) * 2.5).abs() < 1e-12 && tip.1 == 0.0,
                "{tip:?}"
            );
            // pointing forward, a short step behind
            assert!(back.0 < tip.0 && tip.0 - back.0 < 0.1, "{back:?}");
        }
        assert_eq!(tex.matches("-{Stealth[").count(), 4, "{tex}");
        // on a heat map too, and for a time-coloured curve, in black
        let x: Vec<f64> = vec![0.0, 1.0, 2.0];
        let mut h = Heatmap::new("h", x.clone(), x, vec![Some(1.0); 9]);
        h.curves.push(curve.time_colored().arrows(2));
        let tex = render_pgf(&Figure::single(Panel::Heatmap(h)), "fig").unwrap().tex;
        assert_eq!(tex.matches("-{Stealth[").count(), 2, "{tex}");
        assert!(tex.contains("color=lm000000, line width"), "{tex}");
    }
}
