//! Animations: frames of shapes in data coordinates (robot bodies, wheels, platforms, trails),
//! drawn anti-aliased with `tiny-skia` at one scale for both axes and encoded as an animated
//! GIF by the `gif` crate.

use crate::{Color, PlotError};
use resvg::tiny_skia::{self, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

/// What a shape is.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeKind {
    /// A filled polygon.
    Polygon(Vec<(f64, f64)>),
    /// An open polyline.
    Line(Vec<(f64, f64)>),
    /// A filled circle.
    Circle {
        /// Centre.
        center: (f64, f64),
        /// Radius, in data units.
        radius: f64,
    },
}

/// A shape of a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// The geometry, in data coordinates.
    pub kind: ShapeKind,
    /// Fill or stroke colour.
    pub color: Color,
    /// Stroke width of lines, in pixels.
    pub width: f32,
    /// Opacity (0 to 1).
    pub opacity: f32,
}

impl Shape {
    /// A filled polygon.
    pub fn polygon(points: Vec<(f64, f64)>, color: Color) -> Self {
        Self {
            kind: ShapeKind::Polygon(points),
            color,
            width: 1.0,
            opacity: 1.0,
        }
    }

    /// A polyline `width` pixels wide.
    pub fn line(points: Vec<(f64, f64)>, color: Color, width: f32) -> Self {
        Self {
            kind: ShapeKind::Line(points),
            color,
            width,
            opacity: 1.0,
        }
    }

    /// A filled circle.
    pub fn circle(center: (f64, f64), radius: f64, color: Color) -> Self {
        Self {
            kind: ShapeKind::Circle { center, radius },
            color,
            width: 1.0,
            opacity: 1.0,
        }
    }

    /// Sets the opacity.
    pub fn opacity(mut self, opacity: f32) -> Self {
        self.opacity = opacity.clamp(0.0, 1.0);
        self
    }
}

/// One frame: its view (the data rectangle shown) and its shapes, drawn in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// `((x0, x1), (y0, y1))`, widened to the image's aspect ratio.
    pub view: ((f64, f64), (f64, f64)),
    /// The shapes.
    pub shapes: Vec<Shape>,
}

/// An animation.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// The frames.
    pub frames: Vec<Frame>,
    /// Image size in pixels.
    pub size: (u32, u32),
    /// Time per frame in hundredths of a second.
    pub delay: u16,
}

/// The transform from a view to pixels (same scale on both axes, y up), centred.
fn view_transform(view: ((f64, f64), (f64, f64)), (w, h): (u32, u32)) -> Option<(f64, f64, f64)> {
    let ((x0, x1), (y0, y1)) = view;
    let (sx, sy) = ((x1 - x0).abs(), (y1 - y0).abs());
    if !(sx.is_finite() && sy.is_finite()) || sx.max(sy) <= 0.0 {
        return None;
    }
    let scale = (w as f64 / sx.max(1e-300)).min(h as f64 / sy.max(1e-300));
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    Some((scale, w as f64 / 2.0 - scale * cx, h as f64 / 2.0 + scale * cy))
}

fn draw_frame(frame: &Frame, size: (u32, u32)) -> Result<Pixmap, PlotError> {
    let mut pixmap = Pixmap::new(size.0, size.1)
        .ok_or_else(|| PlotError::data("animation", format!("cannot draw {}×{} frames", size.0, size.1)))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    let Some((scale, ox, oy)) = view_transform(frame.view, size) else {
        return Err(PlotError::data("animation", "a frame's view is empty or not finite"));
    };
    let px = |(x, y): (f64, f64)| ((ox + scale * x) as f32, (oy - scale * y) as f32);
    for s in &frame.shapes {
        let c = s.color.rgb();
        let mut paint = Paint::default();
        paint.set_color_rgba8(c.0, c.1, c.2, (s.opacity * 255.0).round() as u8);
        paint.anti_alias = true;
        let mut pb = PathBuilder::new();
        let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
        match &s.kind {
            ShapeKind::Polygon(pts) | ShapeKind::Line(pts) => {
                let mut first = true;
                for p in pts.iter().filter(finite) {
                    let (x, y) = px(*p);
                    if first {
                        pb.move_to(x, y);
                        first = false;
                    } else {
                        pb.line_to(x, y);
                    }
                }
                if matches!(s.kind, ShapeKind::Polygon(_)) {
                    pb.close();
                }
            }
            ShapeKind::Circle { center, radius } => {
                let (x, y) = px(*center);
                pb.push_circle(x, y, ((scale * radius) as f32).max(0.5));
            }
        }
        let Some(path) = pb.finish() else { continue };
        match s.kind {
            ShapeKind::Line(_) => {
                let stroke = Stroke {
                    width: s.width,
                    line_cap: tiny_skia::LineCap::Round,
                    line_join: tiny_skia::LineJoin::Round,
                    ..Stroke::default()
                };
                pixmap.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
            }
            _ => pixmap.fill_path(&path, &paint, FillRule::Winding, Transform::identity(), None),
        }
    }
    Ok(pixmap)
}

/// Encodes an animation as a looping GIF.
///
/// # Errors
/// [`PlotError`] for an animation without frames, a frame with an empty view, or an encoder
/// failure.
pub fn render_gif(a: &Animation) -> Result<Vec<u8>, PlotError> {
    if a.frames.is_empty() {
        return Err(PlotError::data("animation", "it has no frames"));
    }
    let (w, h) = a.size;
    let (gw, gh) = (
        u16::try_from(w).map_err(|_| PlotError::data("animation", "wider than 65535 pixels"))?,
        u16::try_from(h).map_err(|_| PlotError::data("animation", "taller than 65535 pixels"))?,
    );
    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, gw, gh, &[]).map_err(crate::backend)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(crate::backend)?;
        for f in &a.frames {
            let mut rgba = draw_frame(f, a.size)?.take();
            let mut frame = gif::Frame::from_rgba_speed(gw, gh, &mut rgba, 30);
            frame.delay = a.delay;
            enc.write_frame(&frame).map_err(crate::backend)?;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(view: ((f64, f64), (f64, f64))) -> Frame {
        Frame {
            view,
            shapes: vec![
                Shape::circle((0.0, 0.0), 0.5, Color::Blue),
                Shape::line(vec![(-1.0, -1.0), (f64::NAN, 0.0), (1.0, 1.0)], Color::Red, 2.0),
                Shape::polygon(vec![], Color::Green),
            ],
        }
    }

    #[test]
    fn frames_become_a_looping_gif() {
        let a = Animation {
            frames: vec![frame(((-2.0, 2.0), (-1.0, 1.0))); 3],
            size: (64, 48),
            delay: 5,
        };
        let gif = render_gif(&a).unwrap();
        assert_eq!(&gif[..6], b"GIF89a");
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::RGBA);
        let mut d = opts.read_info(gif.as_slice()).unwrap();
        let mut n = 0;
        while let Some(f) = d.read_next_frame().unwrap() {
            assert_eq!((f.width, f.height), (64, 48));
            n += 1;
        }
        assert_eq!(n, 3);
    }

    #[test]
    fn bad_animations_are_errors() {
        let empty = Animation {
            frames: vec![],
            size: (10, 10),
            delay: 1,
        };
        assert!(render_gif(&empty).is_err());
        let flat = Animation {
            frames: vec![frame(((1.0, 1.0), (2.0, 2.0)))],
            size: (10, 10),
            delay: 1,
        };
        assert!(render_gif(&flat).is_err());
        let nan = Animation {
            frames: vec![frame(((f64::NAN, 1.0), (0.0, 2.0)))],
            size: (10, 10),
            delay: 1,
        };
        assert!(render_gif(&nan).is_err());
    }
}
