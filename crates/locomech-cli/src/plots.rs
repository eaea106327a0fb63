//! Figure layouts: library data turned into `locomech-plot` figures.

use locomech::connection::grid::GridField;
use locomech::figures::beanie::{
    AboveModal, FrequencyResponses, HeadingAnalysis, PassiveRun, Trajectories, TwoBeanies,
};
use locomech::figures::platform::{
    AveragePlatformCurv, BodyPlatformControl, PlatformCurv, RotationPlatformCurv, UvPlatformFeedback,
};
use locomech_plot::{Band, Chart, Color, ColorScale, Curve, Figure, Heatmap, Panel, Transform};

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
    curvature_map(field, gaits, subtitle, ["α1", "α2"], true)
}

/// The x and θ components of `d(−A)` over the shape axes `axes`, with optional gait curves and
/// (`diagonal`) the singular line `α1 = α2`.
pub fn curvature_map(
    field: &GridField<3>,
    gaits: &[Curve],
    subtitle: &str,
    axes: [&str; 2],
    diagonal_line: bool,
) -> Figure {
    let (lo, hi) = (field.grid.lo(), field.grid.hi());
    let mut panels = Vec::new();
    for (k, name) in [(0, "x"), (2, "θ")] {
        let (scale, transform) = auto_transform(&field.component(k));
        let title = if subtitle.is_empty() {
            format!("d(−A), {name} component")
        } else {
            format!("d(−A), {name} component ({subtitle})")
        };
        let mut h = field_heatmap(field, k, &title, &format!("d(−A)_{name}"), scale, transform);
        h.x_label = axes[0].to_string();
        h.y_label = axes[1].to_string();
        if diagonal_line {
            h.curves.push(diagonal(lo, hi));
        }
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
    let (lo, hi) = (field.grid.lo(), field.grid.hi());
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
    let (lo, hi) = (f.external.grid.lo(), f.external.grid.hi());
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

/// Fig. beanieplattraj.
pub fn beanie_trajectory(f: &PassiveRun) -> Figure {
    let beanie: Vec<(f64, f64)> = f
        .samples
        .iter()
        .map(|s| (s.state[0] + s.state[4], s.state[1] + s.state[5]))
        .collect();
    let platform: Vec<(f64, f64)> = f.samples.iter().map(|s| (s.state[4], s.state[5])).collect();
    let chart = Chart::new("passive beanie on a free platform (inertial frame)", "x", "y")
        .with_curve(Curve::new(beanie).color(Color::Blue).label("beanie centre of mass"))
        .with_curve(Curve::new(platform).color(Color::Red).label("platform"))
        .equal_aspect();
    Figure::single(Panel::Chart(chart))
}

/// Fig. momentumplot.
pub fn momentum_plot(f: &PassiveRun) -> Figure {
    let series = |g: &dyn Fn(&locomech::system::beanie::Sample) -> f64| {
        f.samples.iter().map(|s| (s.t, g(s))).collect::<Vec<_>>()
    };
    let t_end = f.samples.last().map_or(1.0, |s| s.t);
    let chart = Chart::new("momenta and rotor angle of the passive beanie", "t", "")
        .with_curve(
            Curve::new(series(&|s| s.momenta[0].j_rw))
                .color(Color::Blue)
                .label("J_RW"),
        )
        .with_curve(
            Curve::new(series(&|s| s.momenta[0].j_lt))
                .color(Color::Red)
                .label("J_LT"),
        )
        .with_curve(Curve::new(series(&|s| s.state[3])).color(Color::Green).label("φ"))
        .with_curve(
            Curve::new(vec![(0.0, f.stability.j_lt_inf), (t_end, f.stability.j_lt_inf)])
                .color(Color::Red)
                .dashed()
                .width(1)
                .label("|φ0| √(kmM/(m+M))"),
        );
    Figure::single(Panel::Chart(chart))
}

/// Figs. frequencyresponse and frequencyresponse2, with the [ω_nat, ω_mod] bands.
pub fn frequency_responses(f: &FrequencyResponses) -> Figure {
    let mut chart = Chart::new(
        "mean forward momentum over the final three periods",
        "platform frequency ω",
        "mean J_LT",
    );
    for (k, r) in f.responses.iter().enumerate() {
        let c = Color::cycle(k);
        chart.curves.push(
            Curve::new(r.points.iter().map(|p| (p.omega, p.mean_j_lt)).collect())
                .color(c)
                .label(r.label.clone()),
        );
        chart.bands.push(Band {
            x0: r.omega_nat,
            x1: r.omega_mod,
            label: format!("[ω_nat, ω_mod] ({})", r.label),
            color: c,
        });
    }
    Figure::single(Panel::Chart(chart))
}

/// Fig. headinganalysis.
pub fn heading_analysis(f: &HeadingAnalysis) -> Figure {
    let mut chart = Chart::new("heading θ(t) inside and outside [ω_nat, ω_mod]", "t", "θ");
    for (k, r) in f.inside.iter().enumerate() {
        let mut c = Curve::new(r.heading.clone()).color(Color::Blue).width(1);
        if k == 0 {
            c = c.label("ω_nat ≤ ω ≤ ω_mod");
        }
        chart.curves.push(c);
    }
    chart.curves.push(
        Curve::new(f.below.heading.clone())
            .color(Color::Red)
            .width(1)
            .label(format!("ω = {} < ω_nat", f.below.omega)),
    );
    chart.curves.push(
        Curve::new(f.above.heading.clone())
            .color(Color::Green)
            .width(1)
            .label(format!("ω = {} > ω_mod", f.above.omega)),
    );
    Figure::single(Panel::Chart(chart))
}

fn path(r: &locomech::figures::beanie::HeadingRun) -> Vec<(f64, f64)> {
    r.path.iter().map(|p| (p.1, p.2)).collect()
}

/// Fig. trajectories.
pub fn trajectories(f: &Trajectories) -> Figure {
    let inside = Chart::new(format!("inside the band (ω = {})", f.inside.omega), "x", "y")
        .with_curve(Curve::new(path(&f.inside)).color(Color::Blue).width(1))
        .equal_aspect();
    let outside = Chart::new(format!("outside the band (ω = {})", f.outside.omega), "x", "y")
        .with_curve(Curve::new(path(&f.outside)).color(Color::Red).width(1))
        .equal_aspect();
    Figure::grid(vec![Panel::Chart(inside), Panel::Chart(outside)], 2)
}

/// Fig. twoBeaniesOnAPlatform.
pub fn two_beanies(f: &TwoBeanies) -> Figure {
    let chart = Chart::new(
        format!("two beanies, platform following beanie 1 at ω = {}", f.omega),
        "x",
        "y",
    )
    .with_curve(Curve::new(path(&f.first)).color(Color::Blue).width(1).label("beanie 1"))
    .with_curve(Curve::new(path(&f.second)).color(Color::Red).width(1).label("beanie 2"))
    .equal_aspect();
    Figure::single(Panel::Chart(chart))
}

/// Fig. trajectoryabovemodal.
pub fn above_modal(f: &AboveModal) -> Figure {
    let traj = Chart::new(format!("C = 0.5, ω = {}, 500 s", f.run.omega), "x", "y")
        .with_curve(Curve::new(path(&f.run)).color(Color::Blue).width(1))
        .equal_aspect();
    let means = Chart::new("mean J_LT per forcing period", "t", "mean J_LT")
        .with_curve(Curve::new(f.run.period_means.clone()).color(Color::Blue));
    Figure::grid(vec![Panel::Chart(traj), Panel::Chart(means)], 2)
}
