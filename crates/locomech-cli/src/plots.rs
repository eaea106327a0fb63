//! Figure layouts: library data turned into `locomech-plot` figures. Labels use the plot
//! crate's markup (`J_{LT}`, `α_1`) and carry units: angles in rad, time in s, lengths in the
//! model's length unit (the link length `R` for the snake, `a` for the beanie).

use locomech::connection::grid::GridField;
use locomech::figures::band::BeanieBand;
use locomech::figures::beanie::{
    AboveModal, BeaniePlatTraj, FrequencyResponse, FrequencyResponse2, FrequencyResponses, HeadingAnalysis, HeadingRun,
    MomentumPlot, Trajectories, TwoBeanies,
};
use locomech::figures::beyond::FourLinkStokes;
use locomech::figures::design::PlatformDesign;
use locomech::figures::optimal::OptimalGait;
use locomech::figures::platform::{
    AveragePlatformCurv, BodyPlatformControl, PlatformCurv, RotationPlatformCurv, UvPlatformFeedback,
};
use locomech::figures::snake::TlEd;
use locomech::figures::swim::{AmplitudeRow, PurcellOptimal, PurcellStokes, ShearSwimmer, SwimmerOptimum};
use locomech_plot::{Band, Chart, Color, ColorScale, Curve, Figure, Heatmap, Panel, Transform};
use std::f64::consts::PI;

/// Axis labels of the joint angles.
const ALPHA: [&str; 2] = ["α_1 (rad)", "α_2 (rad)"];

/// The singular line `α1 = α2` across a square range.
pub fn diagonal(lo: f64, hi: f64) -> Curve {
    Curve::new(vec![(lo, lo), (hi, hi)])
        .color(Color::Black)
        .dashed()
        .width(1)
        .label("singular line α_1 = α_2")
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
    h.x_label = ALPHA[0].into();
    h.y_label = ALPHA[1].into();
    h
}

/// The x and θ components of `d(−A)` with the singular line and optional gait curves.
pub fn curvature_figure(field: &GridField<3>, gaits: &[Curve], subtitle: &str) -> Figure {
    curvature_map(field, gaits, subtitle, ALPHA, true)
}

/// The x and θ components of `d(−A)` over the shape axes `axes`, with optional gait curves and
/// (`diagonal`) the singular line `α1 = α2`, on one colour scale.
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
        let title = if subtitle.is_empty() {
            format!("d(−A), {name} component")
        } else {
            format!("d(−A), {name} component ({subtitle})")
        };
        let mut h = field_heatmap(
            field,
            k,
            &title,
            &format!("d(−A)_{name}"),
            ColorScale::Diverging,
            Transform::Linear,
        );
        h.x_label = axes[0].to_string();
        h.y_label = axes[1].to_string();
        if diagonal_line {
            h.curves.push(diagonal(lo, hi));
        }
        h.curves.extend(gaits.iter().cloned());
        panels.push(Panel::Heatmap(h));
    }
    let mut fig = Figure::grid(panels, 1);
    // one colour bar at the right, so the panels are narrower by its width
    fig.panel_size = (530, 500);
    fig.share_colorbar("d(−A)");
    fig.share_legend();
    fig
}

/// A gait curve in shape space, with its start and direction.
pub fn gait_curve(path: &[[f64; 2]], label: &str) -> Curve {
    Curve::new(path.iter().map(|b| (b[0], b[1])).collect())
        .color(Color::Black)
        .width(2)
        .arrows(4)
        .start()
        .label(label)
}

/// The line `α1 = −α2` across a square range (where `det A_ext = 0` for equal links).
pub fn antidiagonal(lo: f64, hi: f64) -> Curve {
    Curve::new(vec![(lo, -lo), (hi, -hi)])
        .color(Color::Gray)
        .dotted()
        .width(2)
        .label("det A_{ext} = 0 (α_1 = −α_2)")
}

/// Heat maps of the components of a planar (R²-valued) curvature field.
fn planar_panels(
    field: &GridField<2>,
    names: [&str; 2],
    quantity: &str,
    subtitle: &str,
    overlays: &[Curve],
) -> Vec<Panel> {
    let (lo, hi) = (field.grid.lo(), field.grid.hi());
    (0..2)
        .map(|k| {
            let title = format!("{quantity}, {} ({subtitle})", names[k]);
            let mut h = field_heatmap(
                field,
                k,
                &title,
                &format!("{quantity}, {}", names[k]),
                ColorScale::Diverging,
                Transform::Linear,
            );
            h.curves.push(diagonal(lo, hi));
            h.curves.extend(overlays.iter().cloned());
            Panel::Heatmap(h)
        })
        .collect()
}

/// Fig. TL-ED.
pub fn tl_ed(f: &TlEd) -> Figure {
    let gait = gait_curve(&f.path, "gait B_1 = B_2 = 1, φ = −π/2 (clockwise)");
    curvature_figure(&f.field, &[gait], &format!("R = {}", f.params.r))
}

/// Fig. platform-curv.
pub fn platform_curv(f: &PlatformCurv) -> Figure {
    let (lo, hi) = (f.external.grid.lo(), f.external.grid.hi());
    let gait = gait_curve(&f.path, "gait B_1 = B_2 = 1, φ = −π/2 (clockwise)");
    let panels = planar_panels(
        &f.external,
        ["u_p", "v_p"],
        "d(−A_{ext})",
        "platform, body frame",
        &[antidiagonal(lo, hi), gait],
    );
    let mut fig = Figure::grid(panels, 1);
    fig.panel_size = (530, 500);
    fig.share_colorbar("d(−A_{ext})");
    fig.share_legend();
    fig
}

/// Fig. bodyPlatformControl.
pub fn body_platform_control(f: &BodyPlatformControl) -> Figure {
    let path: Vec<(f64, f64)> = f.trajectory.iter().map(|s| (s.2.x, s.2.y)).collect();
    let mut top = Chart::new(
        format!(
            "desired robot trajectory (link-1 centre), {} gait cycles",
            locomech::figures::platform::CYCLES
        ),
        "x / R",
        "y / R",
    )
    .with_curve(Curve::new(path).color(Color::Blue).arrows(4).start().label("robot"))
    .equal_aspect();
    // samples every 100 per cycle: the dots mark the start of each cycle
    for s in f.trajectory.iter().step_by(100) {
        top.markers.push((s.2.x, s.2.y, Color::Red));
    }
    top.marker_labels.push((Color::Red, "start of each gait cycle".into()));
    let t: Vec<f64> = f.inputs.series.iter().map(|s| s.0).collect();
    let series = |k: usize| -> Vec<(f64, f64)> { f.inputs.series.iter().map(|s| (s.0, s.2[k])).collect() };
    let (t0, t1) = (t.first().copied().unwrap_or(0.0), t.last().copied().unwrap_or(1.0));
    let m = f.inputs.mean;
    let bottom = Chart::new(
        "required platform velocities (robot body frame)",
        "t (s)",
        "platform velocity (R/s)",
    )
    .with_curve(Curve::new(series(0)).color(Color::Blue).label("u̇_p"))
    .with_curve(Curve::new(series(1)).color(Color::Red).label("v̇_p"))
    .with_curve(
        Curve::new(vec![(t0, m[0]), (t1, m[0])])
            .color(Color::Blue)
            .dashed()
            .width(2)
            .label("mean u̇_p"),
    )
    .with_curve(
        Curve::new(vec![(t0, m[1]), (t1, m[1])])
            .color(Color::Red)
            .dotted()
            .width(2)
            .label("mean v̇_p"),
    );
    Figure::grid(vec![Panel::Chart(top), Panel::Chart(bottom)], 1)
}

/// Fig. UVPlatformFeedback.
pub fn uv_platform_feedback(f: &UvPlatformFeedback) -> Figure {
    let Some(r) = f.runs.first() else {
        return Figure::grid(Vec::new(), 1);
    };
    let s = &r.outcome.series;
    let inputs = Chart::new(
        format!("platform inputs, E = {}", r.inputs.amplitude),
        "t (s)",
        "platform velocity (R/s)",
    )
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
    let mut shapes = Chart::new("joint trajectories", ALPHA[0], ALPHA[1]);
    let (mut lo, mut hi) = (-0.2f64, 0.2f64);
    for (k, run) in f.runs.iter().enumerate() {
        let pts: Vec<(f64, f64)> = run.outcome.series.iter().map(|v| (v.shape[0], v.shape[1])).collect();
        for p in &pts {
            lo = lo.min(p.0).min(p.1);
            hi = hi.max(p.0).max(p.1);
        }
        shapes.curves.push(
            Curve::new(pts)
                .color(Color::cycle(k))
                .width(1)
                .start()
                .label(run.label.clone()),
        );
        if let Some(st) = &run.outcome.stopped {
            shapes.markers.push((st.shape[0], st.shape[1], Color::cycle(k)));
        }
    }
    if f.runs.iter().any(|r| r.outcome.stopped.is_some()) {
        shapes
            .marker_labels
            .push((Color::cycle(1), "stopped: singular shape ahead".into()));
    }
    let pad = 0.1 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    shapes.curves.push(diagonal(lo, hi));
    shapes.curves.push(antidiagonal(lo, hi));
    shapes.x_range = Some((lo, hi));
    shapes.y_range = Some((lo, hi));
    // the small-amplitude run is a blob at this scale: a zoom with the centres
    let blob: Vec<(f64, f64)> = s.iter().map(|v| (v.shape[0], v.shape[1])).collect();
    let (bx, by) = bounds(&blob);
    let zoom = Chart::new(format!("zoom: joints, E = {}", r.inputs.amplitude), ALPHA[0], ALPHA[1])
        .with_curve(
            Curve::new(blob)
                .color(Color::cycle(0))
                .width(1)
                .time_colored()
                .label("joints (colour: time, dark → light)"),
        )
        .with_curve(
            Curve::new(f.centres.iter().map(|c| (c.1[0], c.1[1])).collect())
                .color(Color::Black)
                .width(2)
                .arrows(2)
                .start()
                .label("centre per input period"),
        )
        .equal_aspect();
    let mut zoom = zoom;
    zoom.x_range = Some(locomech_pad(bx));
    zoom.y_range = Some(locomech_pad(by));
    let mut panels = vec![Panel::Chart(inputs), Panel::Chart(shapes), Panel::Chart(zoom)];
    for run in &f.runs {
        let pts: Vec<(f64, f64)> = run.outcome.series.iter().map(|v| (v.pose[0], v.pose[1])).collect();
        // the small run's path is far longer than wide: its own scales show the curvature
        panels.push(Panel::Chart(
            Chart::new(
                format!("robot on the platform, E = {}", run.inputs.amplitude),
                "x / R",
                "y / R",
            )
            .with_curve(
                Curve::new(pts)
                    .width(1)
                    .time_colored()
                    .arrows(3)
                    .start()
                    .label("colour: time, dark → light"),
            ),
        ));
    }
    let mut fig = Figure::grid(panels, 2);
    fig.panel_size = (560, 440);
    fig
}

/// The range of each coordinate of some points.
fn bounds(p: &[(f64, f64)]) -> ((f64, f64), (f64, f64)) {
    let f = |g: &dyn Fn(&(f64, f64)) -> f64| {
        p.iter()
            .map(g)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)))
    };
    (f(&|q| q.0), f(&|q| q.1))
}

/// A range widened by 8 % of its span on both sides.
fn locomech_pad((lo, hi): (f64, f64)) -> (f64, f64) {
    let p = 0.08 * (hi - lo).max(1e-9);
    (lo - p, hi + p)
}

/// Fig. rotationPlatformCurv.
pub fn rotation_platform_curv(f: &RotationPlatformCurv) -> Figure {
    let mut rows: [Vec<Panel>; 2] = [Vec::new(), Vec::new()];
    for (h, field) in f.headings.iter().zip(&f.fields) {
        let panels = planar_panels(
            field,
            ["x_p", "y_p"],
            "d(−Rot(θ) A_{ext})",
            &format!("θ = {:.0}°", h.to_degrees()),
            &[],
        );
        for (k, p) in panels.into_iter().enumerate() {
            rows[k].push(p);
        }
    }
    let [a, b] = rows;
    let mut fig = Figure::grid(a.into_iter().chain(b).collect(), 3);
    fig.panel_size = (470, 430);
    fig.share_colorbar("d(−Rot(θ) A_{ext})");
    fig.share_legend();
    fig
}

/// Fig. averagePlatformCurv.
pub fn average_platform_curv(f: &AveragePlatformCurv) -> Figure {
    let mut panels = Vec::new();
    for r in &f.rows {
        let range = format!("θ ∈ [{:.3}, {:.3}]", r.range.0, r.range.1);
        panels.push(Panel::Chart(
            Chart::new(format!("heading and harmonic fit, {range}"), "t (s)", "θ (rad)")
                .with_curve(
                    Curve::new(r.heading.iter().map(|h| (h.0, h.1)).collect())
                        .color(Color::Blue)
                        .label("θ(t)"),
                )
                .with_curve(
                    Curve::new(r.heading.iter().map(|h| (h.0, h.2)).collect())
                        .color(Color::Red)
                        .dashed()
                        .label("a_1 α_1 + a_2 α_2 + C"),
                ),
        ));
        panels.extend(planar_panels(
            &r.field,
            ["x_p", "y_p"],
            "d(−A_{rep})",
            &format!("representative, {range}"),
            &[],
        ));
    }
    let mut fig = Figure::grid(panels, 3);
    fig.panel_size = (500, 430);
    fig.share_colorbar("d(−A_{rep})");
    fig.share_legend();
    fig
}

/// Fig. beanieplattraj, with a zoom on the transient.
pub fn beanie_trajectory(f: &BeaniePlatTraj) -> Figure {
    let f = &f.0;
    let beanie: Vec<(f64, f64)> = f
        .samples
        .iter()
        .map(|s| (s.state[0] + s.state[4], s.state[1] + s.state[5]))
        .collect();
    let platform: Vec<(f64, f64)> = f.samples.iter().map(|s| (s.state[4], s.state[5])).collect();
    let whole = Chart::new("passive beanie on a free platform (inertial frame)", "x / a", "y / a")
        .with_curve(
            Curve::new(beanie.clone())
                .color(Color::Blue)
                .arrows(3)
                .start()
                .label("beanie centre of mass"),
        )
        .with_curve(
            Curve::new(platform.clone())
                .color(Color::Red)
                .arrows(3)
                .start()
                .label("platform"),
        )
        .equal_aspect();
    // the transient: the first 10 s
    let early = |p: &[(f64, f64)]| -> Vec<(f64, f64)> {
        f.samples
            .iter()
            .zip(p)
            .filter(|(s, _)| s.t <= 10.0)
            .map(|(_, q)| *q)
            .collect()
    };
    let zoom = Chart::new("zoom: the first 10 s", "x / a", "y / a")
        .with_curve(
            Curve::new(early(&beanie))
                .color(Color::Blue)
                .arrows(2)
                .start()
                .label("beanie"),
        )
        .with_curve(
            Curve::new(early(&platform))
                .color(Color::Red)
                .arrows(2)
                .start()
                .label("platform"),
        )
        .equal_aspect();
    Figure::grid(vec![Panel::Chart(whole), Panel::Chart(zoom)], 2)
}

/// Fig. momentumplot: one panel per quantity, on a shared time axis.
pub fn momentum_plot(f: &MomentumPlot) -> Figure {
    let f = &f.0;
    let series = |g: &dyn Fn(&locomech::system::beanie::Sample) -> f64| {
        f.samples.iter().map(|s| (s.t, g(s))).collect::<Vec<_>>()
    };
    let t_end = f.samples.last().map_or(1.0, |s| s.t);
    let lt = Chart::new("longitudinal momentum", "t (s)", "J_{LT} (m a/s)")
        .with_curve(
            Curve::new(series(&|s| s.momenta[0].j_lt))
                .color(Color::Red)
                .label("J_{LT}"),
        )
        .with_curve(
            Curve::new(vec![(0.0, f.stability.j_lt_inf), (t_end, f.stability.j_lt_inf)])
                .color(Color::Black)
                .dotted()
                .width(2)
                .label("limit |φ_0| √(kmM/(m+M))"),
        );
    let rw = Chart::new("rotational momentum about the rear wheel", "t (s)", "J_{RW} (m a^2/s)").with_curve(
        Curve::new(series(&|s| s.momenta[0].j_rw))
            .color(Color::Blue)
            .label("J_{RW}"),
    );
    let phi = Chart::new("rotor angle", "t (s)", "φ (rad)")
        .with_curve(Curve::new(series(&|s| s.state[3])).color(Color::Green).label("φ"));
    let mut fig = Figure::grid(vec![Panel::Chart(lt), Panel::Chart(rw), Panel::Chart(phi)], 1);
    fig.panel_size = (640, 320);
    fig
}

/// Fig. frequencyresponse.
pub fn frequency_response(f: &FrequencyResponse) -> Figure {
    frequency_responses(&f.0)
}

/// Fig. frequencyresponse2.
pub fn frequency_response2(f: &FrequencyResponse2) -> Figure {
    frequency_responses(&f.0)
}

/// Figs. frequencyresponse and frequencyresponse2: one panel per parameter set, each with its
/// `[ω_nat, ω_mod]` band.
fn frequency_responses(f: &FrequencyResponses) -> Figure {
    let panels: Vec<Panel> = f
        .responses
        .iter()
        .map(|r| {
            Panel::Chart(
                Chart::new(
                    format!("mean forward momentum over the final three periods, {}", r.label),
                    "platform frequency ω (rad/s)",
                    "mean J_{LT} (m a/s)",
                )
                .with_curve(
                    Curve::new(r.points.iter().map(|p| (p.omega, p.mean_j_lt)).collect())
                        .color(Color::Blue)
                        .label("mean J_{LT}"),
                )
                .with_band(Band {
                    x0: r.omega_nat,
                    x1: r.omega_mod,
                    label: "[ω_{nat}, ω_{mod}]".into(),
                    color: Color::Orange,
                }),
            )
        })
        .collect();
    let mut fig = Figure::grid(panels, 1);
    if f.responses.len() > 1 {
        fig.panel_size = (640, 360);
    }
    fig.share_legend();
    fig
}

/// Fig. headinganalysis, with a zoom on the in-band family.
pub fn heading_analysis(f: &HeadingAnalysis) -> Figure {
    let mut chart = Chart::new("heading θ(t) inside and outside [ω_{nat}, ω_{mod}]", "t (s)", "θ (rad)");
    let family = |chart: &mut Chart| {
        for (k, r) in f.inside.iter().enumerate() {
            let mut c = Curve::new(r.heading.clone()).color(Color::Blue).width(1);
            if k == 0 {
                c = c.label("ω_{nat} ≤ ω ≤ ω_{mod}");
            }
            chart.curves.push(c);
        }
    };
    family(&mut chart);
    chart.curves.push(
        Curve::new(f.below.heading.clone())
            .color(Color::Red)
            .width(1)
            .label(format!("ω = {} < ω_{{nat}}", f.below.omega)),
    );
    chart.curves.push(
        Curve::new(f.above.heading.clone())
            .color(Color::Green)
            .width(1)
            .label(format!("ω = {} > ω_{{mod}}", f.above.omega)),
    );
    // the settled oscillations: the in-band family over the final 30 s
    let t_end = f.setup.t_end;
    let t0 = t_end - 30.0;
    let mut zoom = Chart::new("zoom: the in-band family, final 30 s", "t (s)", "θ (rad)");
    let mut lines: Vec<&HeadingRun> = f.inside.iter().collect();
    lines.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (k, r) in lines.iter().enumerate() {
        let window: Vec<(f64, f64)> = r.heading.iter().copied().filter(|h| h.0 >= t0).collect();
        for h in &window {
            lo = lo.min(h.1);
            hi = hi.max(h.1);
        }
        zoom.curves.push(
            Curve::new(window)
                .color(Color::cycle(k))
                .width(2)
                .label(format!("ω = {:.3}", r.omega)),
        );
    }
    if hi > lo {
        zoom.y_range = Some((lo - 0.05 * (hi - lo), hi + 0.35 * (hi - lo)));
    }
    Figure::grid(vec![Panel::Chart(chart), Panel::Chart(zoom)], 1)
}

fn path(r: &HeadingRun) -> Vec<(f64, f64)> {
    r.path.iter().map(|p| (p.1, p.2)).collect()
}

/// Fig. optimalGait: the optimum and the circle on `d(−A)_x` (log scale) inside the box of
/// the joint bounds, and the body's motion over one cycle of each with its net displacement.
pub fn optimal_gait(f: &OptimalGait) -> Figure {
    let b = f.params.bound;
    let (lo, hi) = (f.field.grid.lo(), f.field.grid.hi());
    let (o, c) = (&f.optimal, &f.circle);
    let mut map = field_heatmap(
        &f.field,
        0,
        &format!("d(−A)_x with the joint bounds |α_i| ≤ {b} (R = {})", f.params.r),
        "d(−A)_x (R per rad²)",
        ColorScale::Sequential,
        Transform::Log,
    );
    map.curves.push(diagonal(lo, hi));
    map.curves.push(
        Curve::new(vec![(-b, -b), (b, -b), (b, b), (-b, b), (-b, -b)])
            .color(Color::Gray)
            .dotted()
            .width(2)
            .label(format!("joint bounds ±{b} rad")),
    );
    map.curves.push(
        Curve::new(c.path.iter().map(|p| (p[0], p[1])).collect())
            .color(Color::White)
            .dashed()
            .width(2)
            .arrows(4)
            .start()
            .label("circle of radius B (crosses the line)"),
    );
    map.curves.push(
        Curve::new(o.path.iter().map(|p| (p[0], p[1])).collect())
            .color(Color::Black)
            .width(3)
            .arrows(4)
            .start()
            .label(format!("optimal ellipse (clearance ε = {})", f.params.clearance)),
    );
    let net = |g: &locomech::figures::optimal::GaitSummary, color: Color, name: &str| {
        Curve::new(vec![(0.0, 0.0), (g.displacement[0], g.displacement[1])])
            .color(color)
            .width(2)
            .arrows(1)
            .label(format!(
                "{name} g(T): x = {} R, y = {} R, θ = {} rad",
                fmt2(g.displacement[0]),
                fmt2(g.displacement[1]),
                fmt2(g.displacement[2])
            ))
    };
    let mut motion = Chart::new(
        format!(
            "one cycle; efficiency x/L: optimum {}, circle {}",
            fmt2(o.efficiency),
            fmt2(c.efficiency)
        ),
        "x / R",
        "y / R",
    )
    .with_curve(
        Curve::new(o.motion.iter().map(|p| (p[0], p[1])).collect())
            .color(Color::Blue)
            .width(2)
            .start()
            .label("link 1 centre, optimal ellipse"),
    )
    .with_curve(
        Curve::new(c.motion.iter().map(|p| (p[0], p[1])).collect())
            .color(Color::Red)
            .dashed()
            .width(2)
            .start()
            .label("link 1 centre, circle"),
    )
    .with_curve(net(o, Color::Blue, "optimum"))
    .with_curve(net(c, Color::Red, "circle"))
    .equal_aspect();
    motion.markers.push((o.displacement[0], o.displacement[1], Color::Blue));
    motion.markers.push((c.displacement[0], c.displacement[1], Color::Red));
    let mut fig = Figure::grid(vec![Panel::Heatmap(map), Panel::Chart(motion)], 2);
    fig.panel_size = (620, 520);
    fig
}

/// Fig. platformDesign: the designed loop, the naive circle and the paper's gait on the
/// normalised determinant of `A_ext` with both singular sets, and the body-frame platform
/// velocities and the inertial platform acceleration over one period.
pub fn platform_design(f: &PlatformDesign) -> Figure {
    let (lo, hi) = (f.field.grid.lo(), f.field.grid.hi());
    let p = &f.params;
    let mut map = field_heatmap(
        &f.field,
        0,
        &format!("normalised det A_{{ext}}, both singular sets, |α_i| ≤ {}", p.bound),
        "det_n A_{ext}",
        ColorScale::Diverging,
        Transform::Linear,
    );
    map.limits = Some((-1.0, 1.0));
    map.contours = 8;
    map.legend = locomech_plot::Corner::LowerRight;
    map.curves.push(diagonal(lo, hi).label("A_{int} singular (α_1 = α_2)"));
    map.curves
        .push(antidiagonal(lo, hi).label("det A_{ext} = 0 (α_1 = −α_2, α_1 ± α_2 = ±π)"));
    // det A_ext also vanishes on α1 ± α2 = ±π
    let pi = std::f64::consts::PI;
    for (a, b) in [(1.0, pi), (1.0, -pi), (-1.0, pi), (-1.0, -pi)] {
        // α2 = b − a α1 over the range
        let pts: Vec<(f64, f64)> = [lo, hi].iter().map(|x| (*x, b - a * x)).collect();
        map.curves.push(Curve::new(pts).color(Color::Gray).dotted().width(2));
    }
    let bound = p.bound;
    map.curves.push(
        Curve::new(vec![
            (-bound, -bound),
            (bound, -bound),
            (bound, bound),
            (-bound, bound),
            (-bound, -bound),
        ])
        .color(Color::Purple)
        .dotted()
        .width(1)
        .label(format!("joint bounds ±{bound} rad")),
    );
    map.curves.push(
        Curve::new(f.paper_path.iter().map(|b| (b[0], b[1])).collect())
            .color(Color::Orange)
            .dashed()
            .width(2)
            .arrows(4)
            .label("paper's gait (crosses both sets)"),
    );
    map.curves.push(
        Curve::new(f.naive.path.iter().map(|b| (b[0], b[1])).collect())
            .color(Color::Rgb(0, 120, 0))
            .dashed()
            .width(3)
            .arrows(3)
            .start()
            .label(format!("naive circle, area {} rad²", p.area)),
    );
    map.curves.push(
        Curve::new(f.designed.path.iter().map(|b| (b[0], b[1])).collect())
            .color(Color::Black)
            .width(3)
            .arrows(4)
            .start()
            .label(format!("least-effort loop (ε = {})", p.clearance)),
    );
    let series = |e: &locomech::analysis::design::Evaluation, k: usize| -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = e.nodes.iter().map(|n| (n.t, n.body_velocity[k])).collect();
        // close the period
        if let Some(first) = e.nodes.first() {
            v.push((p.period, first.body_velocity[k]));
        }
        v
    };
    let (d, c) = (&f.designed.evaluation, &f.naive.evaluation);
    let velocities = Chart::new(
        "platform velocity input (robot body frame)",
        "t (s)",
        "platform velocity (R/s)",
    )
    .with_curve(
        Curve::new(series(d, 0))
            .color(Color::Blue)
            .width(2)
            .label("u̇_p, least-effort loop"),
    )
    .with_curve(
        Curve::new(series(d, 1))
            .color(Color::Red)
            .width(2)
            .label("v̇_p, least-effort loop"),
    )
    .with_curve(
        Curve::new(series(c, 0))
            .color(Color::Blue)
            .dashed()
            .width(1)
            .label("u̇_p, naive circle"),
    )
    .with_curve(
        Curve::new(series(c, 1))
            .color(Color::Red)
            .dashed()
            .width(1)
            .label("v̇_p, naive circle"),
    );
    let magnitude = |e: &locomech::analysis::design::Evaluation| -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = e
            .nodes
            .iter()
            .map(|n| (n.t, n.acceleration[0].hypot(n.acceleration[1])))
            .collect();
        if let Some(first) = e.nodes.first() {
            v.push((p.period, first.acceleration[0].hypot(first.acceleration[1])));
        }
        v
    };
    let acceleration = Chart::new(
        format!(
            "inertial platform acceleration; ∫|ẍ_p|² dt: {} vs {}",
            fmt2(f.design.effort),
            fmt2(f.design.naive_effort)
        ),
        "t (s)",
        "|ẍ_p| (R/s²)",
    )
    .with_curve(
        Curve::new(magnitude(d))
            .color(Color::Black)
            .width(2)
            .label("least-effort loop"),
    )
    .with_curve(
        Curve::new(magnitude(c))
            .color(Color::Rgb(0, 120, 0))
            .dashed()
            .width(2)
            .label("naive circle"),
    );
    let mut fig = Figure::grid(
        vec![
            Panel::Heatmap(map),
            Panel::Chart(velocities),
            Panel::Chart(acceleration),
        ],
        3,
    );
    fig.panel_size = (700, 560);
    fig
}

/// A number with three significant digits for a label.
fn fmt2(v: f64) -> String {
    let s = format!("{v:.3}");
    if s == "-0.000" { "0.000".into() } else { s }
}

/// Fig. trajectories.
pub fn trajectories(f: &Trajectories) -> Figure {
    let inside = Chart::new(format!("inside the band (ω = {})", f.inside.omega), "x / a", "y / a")
        .with_curve(
            Curve::new(path(&f.inside))
                .color(Color::Blue)
                .width(1)
                .arrows(3)
                .start(),
        )
        .equal_aspect();
    let outside = Chart::new(format!("outside the band (ω = {})", f.outside.omega), "x / a", "y / a")
        .with_curve(
            Curve::new(path(&f.outside))
                .color(Color::Red)
                .width(1)
                .arrows(3)
                .start(),
        )
        .equal_aspect();
    Figure::grid(vec![Panel::Chart(inside), Panel::Chart(outside)], 2)
}

/// Fig. twoBeaniesOnAPlatform, with a zoom on beanie 1.
pub fn two_beanies(f: &TwoBeanies) -> Figure {
    let chart = Chart::new(
        format!("two beanies, platform following beanie 1 at ω = {}", f.omega),
        "x / a",
        "y / a",
    )
    .with_curve(
        Curve::new(path(&f.first))
            .color(Color::Blue)
            .width(1)
            .start()
            .label("beanie 1"),
    )
    .with_curve(
        Curve::new(path(&f.second))
            .color(Color::Red)
            .width(1)
            .arrows(3)
            .start()
            .label("beanie 2"),
    )
    .equal_aspect();
    let zoom = Chart::new("zoom: beanie 1", "x / a", "y / a")
        .with_curve(
            Curve::new(path(&f.first))
                .color(Color::Blue)
                .width(1)
                .time_colored()
                .start()
                .label("beanie 1 (colour: time, dark → light)"),
        )
        .equal_aspect();
    Figure::grid(vec![Panel::Chart(chart), Panel::Chart(zoom)], 2)
}

/// Fig. trajectoryabovemodal: the path coloured by time, with arrows.
pub fn above_modal(f: &AboveModal) -> Figure {
    let traj = Chart::new(
        format!("C = 0.5, ω = {}, {} s", f.run.omega, f.setup.t_end),
        "x / a",
        "y / a",
    )
    .with_curve(
        Curve::new(path(&f.run))
            .width(1)
            .time_colored()
            .arrows(12)
            .start()
            .label("beanie (colour: time, dark → light)"),
    )
    .equal_aspect();
    let means = Chart::new("mean J_{LT} per forcing period", "t (s)", "mean J_{LT} (m a/s)")
        .with_curve(
            Curve::new(f.run.period_means.clone())
                .time_colored()
                .label("mean J_{LT}"),
        )
        .with_curve(
            Curve::new(vec![(0.0, 0.0), (f.run.period_means.last().map_or(1.0, |m| m.0), 0.0)])
                .color(Color::Gray)
                .dashed()
                .width(1),
        );
    Figure::grid(vec![Panel::Chart(traj), Panel::Chart(means)], 2)
}

/// Fig. fourLinkStokes.
pub fn four_link_stokes(f: &FourLinkStokes) -> Figure {
    let mut panels = Vec::new();
    // the slices' shared legend (their gait)
    let mut legend = Vec::new();
    for s in &f.slices {
        let (i, j) = (s.axes[0], s.axes[1]);
        let gait = Curve::new(f.path.iter().map(|b| (b[i], b[j])).collect())
            .color(Color::Black)
            .width(2)
            .arrows(3)
            .start()
            .label("largest gait (projection)");
        let axes = [format!("α_{} (rad)", i + 1), format!("α_{} (rad)", j + 1)];
        let sub = format!("α_{} = {}", s.fixed.0 + 1, s.fixed.1);
        let fig = curvature_map(&s.field, &[gait], &sub, [&axes[0], &axes[1]], false);
        panels.extend(fig.panels);
        for e in fig.legend {
            if !legend.contains(&e) {
                legend.push(e);
            }
        }
    }
    let mut chart = Chart::new(
        "relative error of the plain Stokes estimate ∬(−dA)",
        "gait amplitude (rad)",
        "relative translation error",
    );
    chart.curves.push(
        Curve::new(f.errors.iter().map(|e| (e.amplitude, e.link1)).collect())
            .color(Color::Red)
            .label("link-1 frame"),
    );
    chart.curves.push(
        Curve::new(f.errors.iter().map(|e| (e.amplitude, e.fitted)).collect())
            .color(Color::Blue)
            .dashed()
            .label("minimum-perturbation frame"),
    );
    for e in &f.errors {
        chart.markers.push((e.amplitude, e.link1, Color::Red));
        chart.markers.push((e.amplitude, e.fitted, Color::Blue));
    }
    // headroom above the curves for the legend
    chart.y_range = Some((0.0, f.errors.iter().map(|e| e.link1).fold(0.0, f64::max) * 1.4));
    panels.push(Panel::Chart(chart));
    let mut fig = Figure::grid(panels, 2);
    fig.panel_size = (500, 440);
    fig.share_colorbar("d(−A)");
    fig.legend = legend;
    fig.share_legend();
    fig
}

/// Fig. purcellOptimal: `d(−A)_x` with the two optima, and their motion over a cycle.
pub fn purcell_optimal(f: &PurcellOptimal) -> Figure {
    let b = f.params.bound;
    let mut map = field_heatmap(
        &f.field,
        0,
        &format!("Purcell's swimmer (c_n/c_t = {}): d(−A)_x", f.params.ratio),
        "d(−A)_x (link lengths per rad²)",
        ColorScale::Diverging,
        Transform::Linear,
    );
    map.curves.push(
        Curve::new(vec![(-b, -b), (b, -b), (b, b), (-b, b), (-b, -b)])
            .color(Color::Gray)
            .dotted()
            .width(2)
            .label(format!("joint bounds ±{b} rad")),
    );
    let gait = |o: &SwimmerOptimum, color: Color, dashed: bool| {
        let c = Curve::new(o.path.iter().map(|p| (p[0], p[1])).collect())
            .color(color)
            .width(3)
            .arrows(4)
            .start()
            .label(format!(
                "most efficient, {} metric: x = {} per cycle",
                o.metric,
                fmt2(o.optimum.displacement[0])
            ));
        if dashed { c.dashed() } else { c }
    };
    map.curves.push(gait(&f.identity, Color::Black, false));
    map.curves.push(gait(&f.power, Color::Purple, true));
    let motion = |o: &SwimmerOptimum, color: Color, dashed: bool| {
        let c = Curve::new(o.motion.iter().map(|p| (p[0], p[1])).collect())
            .color(color)
            .width(2)
            .start()
            .label(format!(
                "{} optimum: efficiency {} (identity), {} (power)",
                o.metric,
                fmt2(o.efficiency_identity),
                fmt2(o.efficiency_power)
            ));
        if dashed { c.dashed() } else { c }
    };
    let mut chart = Chart::new(
        "the middle link's centre over one cycle",
        "x (link lengths)",
        "y (link lengths)",
    )
    .with_curve(motion(&f.identity, Color::Black, false))
    .with_curve(motion(&f.power, Color::Purple, true))
    .equal_aspect();
    for (o, c) in [(&f.identity, Color::Black), (&f.power, Color::Purple)] {
        chart
            .markers
            .push((o.optimum.displacement[0], o.optimum.displacement[1], c));
    }
    let mut fig = Figure::grid(vec![Panel::Heatmap(map), Panel::Chart(chart)], 2);
    fig.panel_size = (640, 540);
    fig
}

/// Fig. purcellStokes: displacement per cycle against radius, and the estimates' errors.
pub fn purcell_stokes(f: &PurcellStokes) -> Figure {
    let series =
        |g: fn(&AmplitudeRow) -> f64| -> Vec<(f64, f64)> { f.rows.iter().map(|r| (r.amplitude, g(r))).collect() };
    let mut x = Chart::new(
        format!(
            "clockwise circles about the straight shape (c = {} per rad²)",
            fmt2(f.coefficient)
        ),
        "radius a (rad)",
        "x per cycle (link lengths)",
    )
    .with_curve(
        Curve::new(series(|r| r.exact))
            .color(Color::Black)
            .width(3)
            .label("exact g(T)"),
    )
    .with_curve(
        Curve::new(series(|r| r.corrected))
            .color(Color::Blue)
            .dashed()
            .label("∬(−dA + [A_1, A_2])"),
    )
    .with_curve(
        Curve::new(series(|r| r.plain))
            .color(Color::Red)
            .dotted()
            .label("∬(−dA)"),
    )
    .with_curve(
        Curve::new(series(|r| r.law))
            .color(Color::Gray)
            .dashed()
            .label("π a² c"),
    );
    for r in &f.rows {
        x.markers.push((r.amplitude, r.exact, Color::Black));
    }
    let err = |g: fn(&AmplitudeRow) -> f64| -> Vec<(f64, f64)> {
        f.rows
            .iter()
            .map(|r| (r.amplitude, PurcellStokes::error(r, g(r))))
            .collect()
    };
    let mut e = Chart::new(
        "relative error of the estimates",
        "radius a (rad)",
        "|estimate − x| / x",
    )
    .with_curve(
        Curve::new(err(|r| r.corrected))
            .color(Color::Blue)
            .dashed()
            .label("∬(−dA + [A_1, A_2])"),
    )
    .with_curve(Curve::new(err(|r| r.law)).color(Color::Gray).dashed().label("π a² c"))
    .with_curve(Curve::new(err(|r| r.plain)).color(Color::Red).dotted().label("∬(−dA)"));
    let top = f
        .rows
        .iter()
        .map(|r| PurcellStokes::error(r, r.plain))
        .fold(0.0, f64::max);
    e.y_range = Some((0.0, top * 1.35));
    let mut fig = Figure::grid(vec![Panel::Chart(x), Panel::Chart(e)], 2);
    fig.panel_size = (600, 460);
    fig.share_legend();
    fig
}

/// Fig. shearSwimmer: trajectories, headings, and one cycle's displacement against the start.
pub fn shear_swimmer(f: &ShearSwimmer) -> Figure {
    let colors = [Color::Blue, Color::Red, Color::Green, Color::Orange];
    let p = &f.params;
    let mut paths = Chart::new(
        format!("{} cycles in u = (γ y, 0), γ = {}", p.cycles, p.rate),
        "x (link lengths)",
        "y (link lengths)",
    );
    let mut heading = Chart::new("heading of the middle link", "t", "θ (rad)");
    for ((t, th), c) in f.sheared.iter().zip(&p.headings).zip(colors.iter().cycle()) {
        paths.curves.push(
            Curve::new(t.iter().map(|r| (r[1], r[2])).collect())
                .color(*c)
                .width(2)
                .arrows(3)
                .start()
                .label(format!("θ_0 = {} rad", fmt2(*th))),
        );
        heading.curves.push(
            Curve::new(t.iter().map(|r| (r[0], r[3])).collect())
                .color(*c)
                .width(2)
                .label(format!(
                    "θ_0 = {}: mean rate {}",
                    fmt2(*th),
                    fmt2(ShearSwimmer::mean_rate(t))
                )),
        );
    }
    paths.curves.push(
        Curve::new(f.still.iter().map(|r| (r[1], r[2])).collect())
            .color(Color::Black)
            .dashed()
            .width(2)
            .arrows(3)
            .label("still fluid, θ_0 = 0"),
    );
    heading.curves.push(
        Curve::new(f.still.iter().map(|r| (r[0], r[3])).collect())
            .color(Color::Black)
            .dashed()
            .label("still fluid"),
    );
    let paths = paths.equal_aspect();
    let mut scan = Chart::new(
        "one cycle from the origin, in the start frame",
        "starting heading θ_0 (rad)",
        "displacement per cycle",
    );
    let th0: Vec<f64> = f.scan.iter().map(|r| r[0]).collect();
    for (k, (name, c)) in [("x", Color::Blue), ("y", Color::Red), ("θ (rad)", Color::Green)]
        .into_iter()
        .enumerate()
    {
        scan.curves.push(
            Curve::new(th0.iter().zip(&f.scan).map(|(t, r)| (*t, r[k + 1])).collect())
                .color(c)
                .width(2)
                .label(format!("{name} in shear")),
        );
        let (lo, hi) = (th0.first().copied().unwrap_or(0.0), th0.last().copied().unwrap_or(PI));
        scan.curves.push(
            Curve::new(vec![(lo, f.still_cycle[k]), (hi, f.still_cycle[k])])
                .color(c)
                .dashed()
                .width(1)
                .label(format!("{name} in still fluid")),
        );
    }
    let mut fig = Figure::grid(vec![Panel::Chart(paths), Panel::Chart(heading), Panel::Chart(scan)], 3);
    fig.panel_size = (560, 500);
    fig
}

/// `asinh(v/c)`: a signed quantity spanning decades, linear near zero.
fn symlog(v: f64, c: f64) -> f64 {
    (v / c).asinh()
}

/// Fig. beanieBand: the rate g(ω) with the engine's check, the two maps with the band's edges,
/// the growth law, the reversal time scales and the undulation's Floquet radius.
pub fn beanie_band(f: &BeanieBand) -> Figure {
    let band = |label: &str| Band {
        x0: f.band[0],
        x1: f.band[1],
        label: label.into(),
        color: Color::Orange,
    };
    // (a) the rate, theory and engine, on an asinh scale
    let c = 0.01;
    let mut rate = Chart::new(
        "small-amplitude growth rate: ⟨dJ_{LT}/dt⟩ = g(ω) A^2",
        "platform frequency ω (rad/s)",
        "asinh(g / 0.01)",
    )
    .with_curve(
        Curve::new(f.scan.iter().map(|s| (s[0], symlog(s[1], c))).collect())
            .color(Color::Blue)
            .label("theory g(ω), on the forced response"),
    )
    .with_curve(
        Curve::new(f.scan.iter().map(|s| (s[0], symlog(s[2], c))).collect())
            .color(Color::Gray)
            .dashed()
            .label("theory from rest (free modes included)"),
    )
    .with_band(band("band where g > 0"));
    for (w, v) in &f.check {
        if let Some(v) = v {
            rate.markers.push((*w, symlog(v[1], c), Color::Red));
        }
    }
    rate.marker_labels
        .push((Color::Red, "engine at A = 0.01, first 20 periods".into()));
    rate.x_range = Some((f.scan.first().map_or(0.0, |s| s[0]).max(0.2), 3.0));
    // (b), (c) the maps with the edges
    let omegas = locomech::ode::linspace(f.params.map_omega.0, f.params.map_omega.1, f.params.map_omega.2);
    let amps = locomech::ode::linspace(
        f.params.map_amplitude.0,
        f.params.map_amplitude.1,
        f.params.map_amplitude.2,
    );
    let cs = locomech::ode::linspace(f.params.map_inertia.0, f.params.map_inertia.1, f.params.map_inertia.2);
    let edge = |x: f64, (lo, hi): (f64, f64), label: &str| {
        Curve::new(vec![(x, lo), (x, hi)])
            .color(Color::Black)
            .dashed()
            .width(1)
            .label(label)
    };
    let mut map_a = Heatmap::new(
        format!("mean J_{{LT}} over the final 3 periods, T = {}", f.params.map_t_end),
        omegas.clone(),
        amps.clone(),
        f.map_amplitude.clone(),
    );
    map_a.x_label = "platform frequency ω (rad/s)".into();
    map_a.y_label = "amplitude A (a)".into();
    map_a.value_label = "mean J_{LT} (m a/s)".into();
    map_a.scale = ColorScale::Diverging;
    map_a.transform = Transform::SymLog(0.1);
    map_a.contours = 0;
    let ar = (amps[0], amps[amps.len() - 1]);
    map_a.curves.push(edge(f.omega_nat, ar, "ω_{nat}"));
    map_a.curves.push(edge(f.omega_mod, ar, "ω_{mod}").dotted());
    let mut map_c = Heatmap::new(
        format!("the same over (ω, C), A = 1, T = {}", f.params.map_t_end),
        omegas.clone(),
        cs.clone(),
        f.map_inertia.clone(),
    );
    map_c.x_label = "platform frequency ω (rad/s)".into();
    map_c.y_label = "body inertia C (m a^2)".into();
    map_c.value_label = "mean J_{LT} (m a/s)".into();
    map_c.transform = Transform::SymLog(0.1);
    map_c.contours = 0;
    let p = f.params.beanie;
    let cr = (cs[0], cs[cs.len() - 1]);
    map_c.curves.push(edge((p.k / p.b).sqrt(), cr, "ω_{nat}"));
    let fine = locomech::ode::linspace(cr.0, cr.1, 200);
    map_c.curves.push(
        Curve::new(
            fine.iter()
                .map(|&c| ((p.k * (p.b + c) / (p.b * c)).sqrt(), c))
                .filter(|(w, _)| *w <= f.params.map_omega.1)
                .collect(),
        )
        .color(Color::Black)
        .dotted()
        .width(1)
        .label("ω_{mod}(C)"),
    );
    // (d) the growth law, log–log
    let colors = [Color::Blue, Color::Green, Color::Purple];
    let mut law = Chart::new(
        "growth law in the band: J^3 ≈ 3 c A^2 t",
        "log_{10} t (s)",
        "log_{10} J_{LT} (m a/s)",
    );
    for (k, (g, color)) in f.growth.iter().zip(colors).enumerate() {
        let predicted = Curve::new(
            g.points
                .iter()
                .map(|q| (q[0].log10(), (3.0 * g.predicted * q[0]).cbrt().log10()))
                .collect(),
        )
        .color(Color::Black)
        .dashed()
        .width(1);
        law = law
            .with_curve(
                Curve::new(g.points.iter().map(|q| (q[0].log10(), q[1].log10())).collect())
                    .color(color)
                    .label(format!("ω = {}: fitted γ = {:.4}", g.omega, g.exponent)),
            )
            .with_curve(if k == 0 {
                predicted.label("averaged law (3 c A^2 t)^{1/3}")
            } else {
                predicted
            });
    }
    // (e) the reversal time scales
    let mut rev = Chart::new(
        "reversals outside the band (C = 0.5, A = 1)",
        "platform frequency ω (rad/s)",
        "log_{10} mean time between (s)",
    )
    .with_band(band("band where g > 0"));
    for r in &f.reversals {
        if let Some(t) = r.1 {
            rev.markers.push((r.0, t.log10(), Color::Red));
        }
        if let Some(t) = r.2 {
            rev.markers.push((r.0, t.log10(), Color::Blue));
        }
    }
    rev.marker_labels.push((Color::Red, "reversals of J_{LT}".into()));
    rev.marker_labels
        .push((Color::Blue, "switches of the turning direction".into()));
    // (f) the undulation's Floquet radius
    let mut floq = Chart::new(
        "stability of the undulation at fixed J_{LT}",
        "log_{10} |J_{LT}| (m a/s)",
        "spectral radius of the monodromy",
    );
    for (k, (w, color)) in f.params.growth.0.iter().zip(colors).enumerate() {
        floq = floq
            .with_curve(
                Curve::new(f.floquet.iter().map(|q| (q.0.log10(), q.1[k])).collect())
                    .color(color)
                    .label(format!("ω = {w}, J_{{LT}} > 0")),
            )
            .with_curve(
                Curve::new(
                    f.floquet
                        .iter()
                        .filter_map(|q| q.2.as_ref().map(|r| (q.0.log10(), r[k].min(3.0))))
                        .collect(),
                )
                .color(color)
                .dashed()
                .label(format!("ω = {w}, J_{{LT}} < 0 (capped at 3)")),
            );
    }
    let (j0, j1) = (f.params.floquet_momenta.0.log10(), f.params.floquet_momenta.1.log10());
    floq = floq.with_curve(
        Curve::new(vec![(j0, 1.0), (j1, 1.0)])
            .color(Color::Black)
            .dotted()
            .width(1)
            .label("unit circle"),
    );
    let mut fig = Figure::grid(
        vec![
            Panel::Chart(rate),
            Panel::Heatmap(map_a),
            Panel::Heatmap(map_c),
            Panel::Chart(law),
            Panel::Chart(rev),
            Panel::Chart(floq),
        ],
        2,
    );
    fig.panel_size = (640, 420);
    fig
}
