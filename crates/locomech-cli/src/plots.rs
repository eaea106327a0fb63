//! Figure layouts: library data turned into `locomech-plot` figures.

use locomech::connection::grid::GridField;
use locomech_plot::{Color, ColorScale, Curve, Figure, Heatmap, Panel, Transform};

/// The singular line `α1 = α2` across a square range.
pub fn diagonal(lo: f64, hi: f64) -> Curve {
    Curve::new(vec![(lo, lo), (hi, hi)])
        .color(Color::Black)
        .dashed()
        .width(1)
        .label("singular line α1 = α2")
}

/// A heat map of component `k` of a grid field.
pub fn field_heatmap<const K: usize>(
    field: &GridField<K>,
    k: usize,
    title: &str,
    value_label: &str,
    scale: ColorScale,
    transform: Transform,
) -> Heatmap {
    let axis = field.grid.axis();
    let mut h = Heatmap::new(title, axis.clone(), axis, field.component(k));
    h.value_label = value_label.to_string();
    h.scale = scale;
    h.transform = transform;
    h
}

/// A colour transform suited to a curvature component: logarithmic for a positive field,
/// `asinh` (with the median magnitude as its linear range) for a signed one.
pub fn auto_transform(values: &[Option<f64>]) -> (ColorScale, Transform) {
    let v: Vec<f64> = values.iter().flatten().copied().filter(|x| x.is_finite()).collect();
    if !v.is_empty() && v.iter().all(|x| *x > 0.0) {
        return (ColorScale::Sequential, Transform::Log);
    }
    let mut mags: Vec<f64> = v.iter().map(|x| x.abs()).filter(|x| *x > 0.0).collect();
    if mags.is_empty() {
        return (ColorScale::Diverging, Transform::Linear);
    }
    mags.sort_by(f64::total_cmp);
    (ColorScale::Diverging, Transform::SymLog(mags[mags.len() / 2]))
}

/// The x and θ components of `d(−A)` with the singular line and optional gait curves.
pub fn curvature_figure(field: &GridField<3>, gaits: &[Curve], subtitle: &str) -> Figure {
    let (lo, hi) = (field.grid.lo, field.grid.hi);
    let mut panels = Vec::new();
    for (k, name) in [(0, "x"), (2, "θ")] {
        let (scale, transform) = auto_transform(&field.component(k));
        let title = if subtitle.is_empty() {
            format!("d(−A), {name} component")
        } else {
            format!("d(−A), {name} component ({subtitle})")
        };
        let mut h = field_heatmap(field, k, &title, &format!("d(−A)_{name}"), scale, transform);
        h.curves.push(diagonal(lo, hi));
        h.curves.extend(gaits.iter().cloned());
        panels.push(Panel::Heatmap(h));
    }
    Figure::grid(panels, 1)
}

/// A gait curve in shape space.
pub fn gait_curve(path: &[[f64; 2]], label: &str) -> Curve {
    Curve::new(path.iter().map(|b| (b[0], b[1])).collect())
        .color(Color::Black)
        .width(2)
        .label(label)
}
