//! Animations of the trajectory figures: the robots drawn to scale (links, wheels, joints; the
//! beanie's body, rear wheel and rotor; the platform as a moving grid) along their paths.

use locomech::figures::beanie::{AboveModal, BeaniePlatTraj, HeadingRun, Trajectories, TwoBeanies};
use locomech::figures::snake::TlEd;
use locomech_plot::Color;
use locomech_plot::animation::{Animation, Frame, Shape};

/// Frames per animation and their delay (hundredths of a second).
const FRAMES: usize = 60;
const DELAY: u16 = 8;
const SIZE: (u32, u32) = (420, 420);

/// `count` indices spread evenly over `0..len`.
fn picks(len: usize, count: usize) -> Vec<usize> {
    if len == 0 {
        return Vec::new();
    }
    (0..count)
        .map(|k| k * (len - 1) / count.saturating_sub(1).max(1))
        .collect()
}

/// The square (the frames are square) around some points, padded by `pad`, so that the
/// platform grid fills the frame.
fn bounds(pts: impl Iterator<Item = (f64, f64)>, pad: f64) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in pts.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let half = 0.5 * (x1 - x0).max(y1 - y0) + pad;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    ((cx - half, cx + half), (cy - half, cy + half))
}

/// A rectangle of length `l` and width `w` centred at `c`, its length along `angle`.
fn rect(c: (f64, f64), angle: f64, l: f64, w: f64) -> Vec<(f64, f64)> {
    let (s, k) = angle.sin_cos();
    [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
        .iter()
        .map(|(a, b)| (c.0 + a * l * k - b * w * s, c.1 + a * l * s + b * w * k))
        .collect()
}

/// Grid lines of a platform patch offset by `(dx, dy)` over a view (spacing `step`).
fn platform_grid(view: ((f64, f64), (f64, f64)), (dx, dy): (f64, f64), step: f64) -> Vec<Shape> {
    let ((x0, x1), (y0, y1)) = view;
    let mut out = Vec::new();
    let first = |lo: f64, off: f64| ((lo - off) / step).floor() * step + off;
    let mut x = first(x0, dx);
    while x <= x1 && out.len() < 400 {
        out.push(Shape::line(vec![(x, y0), (x, y1)], Color::Gray, 1.0).opacity(0.35));
        x += step;
    }
    let mut y = first(y0, dy);
    while y <= y1 && out.len() < 800 {
        out.push(Shape::line(vec![(x0, y), (x1, y)], Color::Gray, 1.0).opacity(0.35));
        y += step;
    }
    out
}

/// A beanie: body of radius `0.45a` at its centre of mass, the rear wheel `a` behind it along
/// the heading, and the rotor at angle `θ + φ`.
fn beanie(c: (f64, f64), theta: f64, phi: f64, a: f64, color: Color) -> Vec<Shape> {
    let (s, k) = theta.sin_cos();
    let wheel = (c.0 - a * k, c.1 - a * s);
    let (rs, rk) = (theta + phi).sin_cos();
    let r = 0.45 * a;
    vec![
        Shape::line(vec![c, wheel], Color::Black, 2.0),
        Shape::polygon(rect(wheel, theta, 0.4 * a, 0.12 * a), Color::Black),
        Shape::circle(c, r, color).opacity(0.85),
        Shape::line(
            vec![(c.0 - r * rk, c.1 - r * rs), (c.0 + r * rk, c.1 + r * rs)],
            Color::Orange,
            3.0,
        ),
    ]
}

/// Fig. TL-ED: the three links, their wheels and joints along two cycles of the gait.
pub fn tl_ed(f: &TlEd) -> Option<Animation> {
    let r = f.params.r;
    let bodies: Vec<[(f64, f64); 5]> = f
        .trajectory
        .iter()
        .map(|(_, b, g)| {
            let (t1, t2) = (g.theta, g.theta + b[0]);
            let t3 = t2 + b[1];
            let u = |t: f64| (t.cos(), t.sin());
            let (u1, u2, u3) = (u(t1), u(t2), u(t3));
            let c1 = (g.x, g.y);
            let j1 = (c1.0 + 0.5 * r * u1.0, c1.1 + 0.5 * r * u1.1);
            let c2 = (j1.0 + 0.5 * r * u2.0, j1.1 + 0.5 * r * u2.1);
            let j2 = (j1.0 + r * u2.0, j1.1 + r * u2.1);
            let c3 = (j2.0 + 0.5 * r * u3.0, j2.1 + 0.5 * r * u3.1);
            [c1, j1, c2, j2, c3]
        })
        .collect();
    let view = bounds(bodies.iter().flat_map(|b| b.iter().copied()), 0.8 * r);
    let trail: Vec<(f64, f64)> = f.trajectory.iter().map(|s| (s.2.x, s.2.y)).collect();
    let frames = picks(f.trajectory.len(), FRAMES)
        .into_iter()
        .filter_map(|i| {
            let (_, b, g) = f.trajectory.get(i)?;
            let [c1, j1, c2, j2, c3] = *bodies.get(i)?;
            let (t1, t2) = (g.theta, g.theta + b[0]);
            let t3 = t2 + b[1];
            let end = |c: (f64, f64), t: f64, s: f64| (c.0 + s * 0.5 * r * t.cos(), c.1 + s * 0.5 * r * t.sin());
            let mut shapes = vec![Shape::line(trail.get(..=i)?.to_vec(), Color::Blue, 2.0).opacity(0.6)];
            for (c, t) in [(c1, t1), (c2, t2), (c3, t3)] {
                shapes.push(Shape::line(vec![end(c, t, -1.0), end(c, t, 1.0)], Color::Black, 4.0));
                shapes.push(Shape::polygon(rect(c, t, 0.3 * r, 0.12 * r), Color::Red));
            }
            for j in [j1, j2] {
                shapes.push(Shape::circle(j, 0.06 * r, Color::Gray));
            }
            Some(Frame { view, shapes })
        })
        .collect();
    Some(Animation {
        frames,
        size: SIZE,
        delay: DELAY,
    })
}

/// Fig. beanieplattraj: the first 15 s of the beanie on its free platform (the grid moves
/// with the platform).
pub fn beanie_platform(f: &BeaniePlatTraj) -> Option<Animation> {
    let run = &f.0;
    let a = run.params.a;
    // the transient: the first 15 s, where the heading settles
    let samples: Vec<_> = run.samples.iter().filter(|s| s.t <= 15.0).collect();
    let com: Vec<(f64, f64)> = samples
        .iter()
        .map(|s| (s.state[0] + s.state[4], s.state[1] + s.state[5]))
        .collect();
    let view = bounds(com.iter().copied(), 1.6 * a);
    let frames = picks(samples.len(), FRAMES)
        .into_iter()
        .filter_map(|i| {
            let s = samples.get(i)?;
            let mut shapes = platform_grid(view, (s.state[4], s.state[5]), a);
            shapes.push(Shape::line(com.get(..=i)?.to_vec(), Color::Blue, 2.0).opacity(0.6));
            shapes.extend(beanie(*com.get(i)?, s.state[2], s.state[3], a, Color::Blue));
            Some(Frame { view, shapes })
        })
        .collect();
    Some(Animation {
        frames,
        size: SIZE,
        delay: DELAY,
    })
}

/// One or more driven beanies relative to the platform, over the samples from `start` on
/// (the whole trail is drawn); with `follow` the view follows the first beanie.
fn driven(runs: &[(&HeadingRun, Color)], a: f64, start: f64, follow: bool) -> Option<Animation> {
    let (first, _) = runs.first()?;
    let whole = bounds(
        runs.iter().flat_map(|(r, _)| r.path.iter().map(|p| (p.1, p.2))),
        1.5 * a,
    );
    let extent = (whole.0.1 - whole.0.0).max(whole.1.1 - whole.1.0);
    let from = first.path.iter().position(|p| p.0 >= start).unwrap_or(0);
    let frames = picks(first.path.len() - from, FRAMES)
        .into_iter()
        .map(|i| i + from)
        .filter_map(|i| {
            let view = if follow {
                let p = first.path.get(i)?;
                ((p.1 - 8.0 * a, p.1 + 8.0 * a), (p.2 - 8.0 * a, p.2 + 8.0 * a))
            } else {
                whole
            };
            let step = if follow { a } else { (extent / 12.0).max(a) };
            let mut shapes = platform_grid(view, (0.0, 0.0), step);
            for (r, color) in runs {
                let trail: Vec<(f64, f64)> = r.path.get(..=i)?.iter().map(|p| (p.1, p.2)).collect();
                shapes.push(Shape::line(trail, *color, 1.5).opacity(0.6));
                let p = r.path.get(i)?;
                shapes.extend(beanie(
                    (p.1, p.2),
                    r.heading.get(i)?.1,
                    r.rotor.get(i).copied().unwrap_or(0.0),
                    a,
                    *color,
                ));
            }
            Some(Frame { view, shapes })
        })
        .collect();
    Some(Animation {
        frames,
        size: SIZE,
        delay: DELAY,
    })
}

/// Fig. trajectories: the final 20 s of the run inside the band, the view following it (the
/// undulation along its heading).
pub fn trajectories(f: &Trajectories) -> Option<Animation> {
    driven(
        &[(&f.inside, Color::Blue)],
        f.setup.beanie.a,
        f.setup.t_end - 20.0,
        true,
    )
}

/// Fig. twoBeaniesOnAPlatform: both beanies over the whole run.
pub fn two_beanies(f: &TwoBeanies) -> Option<Animation> {
    driven(
        &[(&f.first, Color::Blue), (&f.second, Color::Red)],
        f.setup.beanie.a,
        0.0,
        false,
    )
}

/// Fig. trajectoryabovemodal: the whole run.
pub fn above_modal(f: &AboveModal) -> Option<Animation> {
    driven(&[(&f.run, Color::Blue)], f.setup.beanie.a, 0.0, false)
}
