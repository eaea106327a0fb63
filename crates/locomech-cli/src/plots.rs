//! Figure layouts: library data turned into `locomech-plot` figures.

use locomech::connection::grid::GridField;
use locomech::figures::platform::{
    AveragePlatformCurv, BodyPlatformControl, PlatformCurv, RotationPlatformCurv, UvPlatformFeedback,
};
use locomech_plot::{Chart, Color, ColorScale, Curve, Figure, Heatmap, Panel, Transform};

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

/// The line `α1 = −α2` across a square range (where `det A_ext = 0` for equal links).
pub fn antidiagonal(lo: f64, hi: f64) -> Curve {
    Curve::new(vec![(lo, -lo), (hi, -hi)])
        .color(Color::Gray)
        .dashed()
        .width(1)
        .label("det A_ext = 0 (α1 = −α2)")
}

/// Heat maps of the components of a planar (R²-valued) curvature field.
fn planar_panels(field: &GridField<2>, names: [&str; 2], subtitle: &str, overlays: &[Curve]) -> Vec<Panel> {
    let (lo, hi) = (field.grid.lo, field.grid.hi);
    (0..2)
        .map(|k| {
            let (scale, transform) = auto_transform(&field.component(k));
            let title = format!("d(−A), {} ({subtitle})", names[k]);
            let mut h = field_heatmap(field, k, &title, &format!("d(−A)_{}", names[k]), scale, transform);
            h.curves.push(diagonal(lo, hi));
            h.curves.extend(overlays.iter().cloned());
            Panel::Heatmap(h)
        })
        .collect()
}

/// Fig. platform-curv.
pub fn platform_curv(f: &PlatformCurv) -> Figure {
    let (lo, hi) = (f.external.grid.lo, f.external.grid.hi);
    let gait = gait_curve(&f.path, "gait B1 = B2 = 1, φ = −π/2");
    let mut panels = planar_panels(
        &f.external,
        ["u_p", "v_p"],
        "platform, body frame",
        &[antidiagonal(lo, hi), gait],
    );
    for p in &mut panels {
        if let Panel::Heatmap(h) = p {
            h.title = h.title.replace("d(−A)", "d(−A_ext)");
        }
    }
    Figure::grid(panels, 1)
}

/// Fig. bodyPlatformControl.
pub fn body_platform_control(f: &BodyPlatformControl) -> Figure {
    let path: Vec<(f64, f64)> = f.trajectory.iter().map(|s| (s.2.x, s.2.y)).collect();
    let mut top = Chart::new("desired robot trajectory (link-1 centre), 4 gait cycles", "x", "y")
        .with_curve(Curve::new(path).color(Color::Blue).label("robot"))
        .equal_aspect();
    for s in f.trajectory.iter().step_by(25) {
        top.markers.push((s.2.x, s.2.y, Color::Blue));
    }
    let t: Vec<f64> = f.inputs.series.iter().map(|s| s.0).collect();
    let series = |k: usize| -> Vec<(f64, f64)> { f.inputs.series.iter().map(|s| (s.0, s.2[k])).collect() };
    let (t0, t1) = (t[0], *t.last().unwrap_or(&1.0));
    let m = f.inputs.mean;
    let bottom = Chart::new("required platform velocities (robot body frame)", "t", "velocity")
        .with_curve(Curve::new(series(0)).color(Color::Blue).label("u̇_p"))
        .with_curve(Curve::new(series(1)).color(Color::Red).label("v̇_p"))
        .with_curve(
            Curve::new(vec![(t0, m[0]), (t1, m[0])])
                .color(Color::Blue)
                .dashed()
                .width(1)
                .label("mean u̇_p"),
        )
        .with_curve(
            Curve::new(vec![(t0, m[1]), (t1, m[1])])
                .color(Color::Red)
                .dashed()
                .width(1)
                .label("mean v̇_p"),
        );
    Figure::grid(vec![Panel::Chart(top), Panel::Chart(bottom)], 1)
}

/// Fig. UVPlatformFeedback.
pub fn uv_platform_feedback(f: &UvPlatformFeedback) -> Figure {
    let r = &f.runs[0];
    let s = &r.outcome.series;
    let inputs = Chart::new(format!("platform inputs, {}", r.label), "t", "velocity")
        .with_curve(
            Curve::new(s.iter().map(|v| (v.t, v.input[0])).collect())
                .color(Color::Blue)
                .width(1)
                .label("u̇_p"),
        )
        .with_curve(
            Curve::new(s.iter().map(|v| (v.t, v.input[1])).collect())
                .color(Color::Red)
                .width(1)
                .label("v̇_p"),
        );
    let mut shapes = Chart::new("joint trajectories", "α1", "α2");
    let (mut lo, mut hi) = (-0.2f64, 0.2f64);
    for (k, run) in f.runs.iter().enumerate() {
        let pts: Vec<(f64, f64)> = run.outcome.series.iter().map(|v| (v.shape[0], v.shape[1])).collect();
        for p in &pts {
            lo = lo.min(p.0).min(p.1);
            hi = hi.max(p.0).max(p.1);
        }
        shapes
            .curves
            .push(Curve::new(pts).color(Color::cycle(k)).width(1).label(run.label.clone()));
        if let Some(st) = &run.outcome.stopped {
            shapes.markers.push((st.shape[0], st.shape[1], Color::cycle(k)));
        }
    }
    let pad = 0.1 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    shapes.curves.push(diagonal(lo, hi));
    shapes.curves.push(antidiagonal(lo, hi));
    shapes.curves.push(
        Curve::new(f.centres.iter().map(|c| (c.1[0], c.1[1])).collect())
            .color(Color::Black)
            .width(3)
            .label("centre per input period"),
    );
    shapes.x_range = Some((lo, hi));
    shapes.y_range = Some((lo, hi));
    let mut panels = vec![Panel::Chart(inputs), Panel::Chart(shapes)];
    for (k, run) in f.runs.iter().enumerate() {
        let pts: Vec<(f64, f64)> = run.outcome.series.iter().map(|v| (v.pose[0], v.pose[1])).collect();
        panels.push(Panel::Chart(
            Chart::new(format!("robot relative to the platform, {}", run.label), "x", "y")
                .with_curve(Curve::new(pts).color(Color::cycle(k)))
                .equal_aspect(),
        ));
    }
    Figure::grid(panels, 2)
}

/// Fig. rotationPlatformCurv.
pub fn rotation_platform_curv(f: &RotationPlatformCurv) -> Figure {
    let mut rows: [Vec<Panel>; 2] = [Vec::new(), Vec::new()];
    for (h, field) in f.headings.iter().zip(&f.fields) {
        let panels = planar_panels(field, ["x_p", "y_p"], &format!("θ = {:.0}°", h.to_degrees()), &[]);
        for (k, p) in panels.into_iter().enumerate() {
            rows[k].push(p);
        }
    }
    let [a, b] = rows;
    let mut fig = Figure::grid(a.into_iter().chain(b).collect(), 3);
    fig.panel_size = (620, 500);
    fig
}

/// Fig. averagePlatformCurv.
pub fn average_platform_curv(f: &AveragePlatformCurv) -> Figure {
    let mut panels = Vec::new();
    for r in &f.rows {
        let range = format!("θ ∈ [{:.3}, {:.3}]", r.range.0, r.range.1);
        panels.push(Panel::Chart(
            Chart::new(format!("heading and harmonic fit, {range}"), "t", "θ")
                .with_curve(
                    Curve::new(r.heading.iter().map(|h| (h.0, h.1)).collect())
                        .color(Color::Blue)
                        .label("θ(t)"),
                )
                .with_curve(
                    Curve::new(r.heading.iter().map(|h| (h.0, h.2)).collect())
                        .color(Color::Red)
                        .dashed()
                        .label("a1 α1 + a2 α2 + C"),
                ),
        ));
        panels.extend(planar_panels(
            &r.field,
            ["x_p", "y_p"],
            &format!("representative, {range}"),
            &[],
        ));
    }
    let mut fig = Figure::grid(panels, 3);
    fig.panel_size = (620, 500);
    fig
}
