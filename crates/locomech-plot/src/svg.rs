//! The SVG backend, with rasters (heat maps, colour bars) embedded as PNG images.
//!
//! plotters' SVG backend can embed bitmaps only through the `image` crate and its codecs. This
//! backend delegates every vector primitive to it and handles bitmaps itself: each one is
//! encoded with the `png` crate and drawn first as a placeholder rectangle of a marker colour,
//! which [`Rasters::embed`] replaces by the `<image>` element, so that the raster keeps
//! its place in the drawing order.

use crate::PlotError;
use base64::Engine;
use plotters_backend::{BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind};
use plotters_svg::SVGBackend;
use std::cell::RefCell;

type Error = <SVGBackend<'static> as DrawingBackend>::ErrorType;

/// One raster: where it sits and its PNG data.
struct Raster {
    pos: BackendCoord,
    size: (u32, u32),
    png: Vec<u8>,
}

/// The rasters of one drawing, filled by [`SvgWithRasters`] and put into its SVG by
/// [`Rasters::embed`] once the backend is gone.
#[derive(Default)]
pub(crate) struct Rasters {
    rasters: Vec<Raster>,
    failure: Option<PlotError>,
}

/// An SVG backend writing into a string, with bitmaps as embedded PNGs.
pub(crate) struct SvgWithRasters<'a> {
    inner: SVGBackend<'a>,
    rasters: &'a RefCell<Rasters>,
}

/// The marker colour of raster `k`: red 1 never occurs in the figures' palettes as a filled
/// rectangle, and the placeholder is found by its exact geometry as well.
fn marker(k: usize) -> BackendColor {
    BackendColor {
        alpha: 1.0,
        rgb: (1, (k >> 8) as u8, (k & 0xff) as u8),
    }
}

/// The placeholder's text as plotters' SVG backend writes a filled rectangle.
fn placeholder(k: usize, r: &Raster) -> String {
    let (_, g, b) = marker(k).rgb;
    format!(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" opacity=\"1\" fill=\"#01{g:02X}{b:02X}\" stroke=\"none\"/>",
        r.pos.0, r.pos.1, r.size.0, r.size.1
    )
}

impl<'a> SvgWithRasters<'a> {
    /// A backend of `size` pixels writing into `out`, collecting its bitmaps in `rasters`.
    pub(crate) fn with_string(out: &'a mut String, size: (u32, u32), rasters: &'a RefCell<Rasters>) -> Self {
        Self {
            inner: SVGBackend::with_string(out, size),
            rasters,
        }
    }
}

impl Rasters {
    /// Puts the rasters into `svg`, the string the backend wrote.
    ///
    /// # Errors
    /// [`PlotError`] when a raster could not be encoded or its placeholder is missing.
    pub(crate) fn embed(self, svg: &mut String) -> Result<(), PlotError> {
        if let Some(e) = self.failure {
            return Err(e);
        }
        for (k, r) in self.rasters.iter().enumerate() {
            let mark = placeholder(k, r);
            let at = svg
                .find(&mark)
                .ok_or_else(|| PlotError::data("raster", format!("placeholder {k} is missing")))?;
            let image = format!(
                "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" href=\"data:image/png;base64,{}\"/>",
                r.pos.0,
                r.pos.1,
                r.size.0,
                r.size.1,
                base64::engine::general_purpose::STANDARD.encode(&r.png)
            );
            svg.replace_range(at..at + mark.len(), &image);
        }
        Ok(())
    }
}

impl DrawingBackend for SvgWithRasters<'_> {
    type ErrorType = Error;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.present()
    }

    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.fill_polygon(vert, style)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Error>> {
        self.inner.draw_text(text, style, pos)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Error>> {
        self.inner.estimate_text_size(text, style)
    }

    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> Result<(), DrawingErrorKind<Error>> {
        let mut rasters = self.rasters.borrow_mut();
        match crate::raster::encode_png(src, size.0, size.1, crate::raster::SVG_PX_PER_INCH) {
            Ok(png) => {
                let k = rasters.rasters.len();
                let end = (pos.0 + size.0 as i32, pos.1 + size.1 as i32);
                self.inner.draw_rect(pos, end, &marker(k), true)?;
                rasters.rasters.push(Raster { pos, size, png });
            }
            // reported by `embed`: the backend's error type is the SVG writer's
            Err(e) => {
                rasters.failure.get_or_insert(e);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::{Figure, Heatmap, Panel, render_png, render_svg};
    use base64::Engine;

    fn map(n: usize) -> Heatmap {
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let values = x.iter().flat_map(|y| x.iter().map(move |x| Some(x - y))).collect();
        Heatmap::new("map", x.clone(), x, values)
    }

    /// The attribute `name="…"` of an element's text.
    fn attr<'s>(elem: &'s str, name: &str) -> &'s str {
        let key = format!(" {name}=\"");
        let start = elem
            .find(&key)
            .map(|i| i + key.len())
            .unwrap_or_else(|| panic!("{name} in {elem}"));
        let len = elem[start..]
            .find('"')
            .unwrap_or_else(|| panic!("closing quote in {elem}"));
        &elem[start..start + len]
    }

    #[test]
    fn rasters_become_png_images_in_their_place() {
        let fig = Figure::grid(vec![Panel::Heatmap(map(9)), Panel::Heatmap(map(5))], 2);
        let svg = render_svg(&fig).unwrap();
        // no placeholder is left, and every heat map has its map and its colour bar
        assert!(!svg.contains("fill=\"#01"), "a placeholder is left");
        let images: Vec<&str> = svg
            .match_indices("<image ")
            .map(|(i, _)| &svg[i..i + svg[i..].find("/>").unwrap()])
            .collect();
        assert_eq!(images.len(), 4);
        for im in &images {
            let href = attr(im, "href");
            let data = href.strip_prefix("data:image/png;base64,").expect("a PNG data URL");
            let png = base64::engine::general_purpose::STANDARD.decode(data).unwrap();
            // the PNG's own size is the element's
            let header = png::Decoder::new(std::io::Cursor::new(png))
                .read_info()
                .unwrap()
                .info()
                .clone();
            assert_eq!(header.width.to_string(), attr(im, "width"));
            assert_eq!(header.height.to_string(), attr(im, "height"));
        }
        // in its place in the drawing order, not appended: the first map is followed by its
        // contour lines, and the last colour bar by its tick labels
        let first_image = svg.find("<image ").unwrap();
        assert!(
            svg[first_image..].contains("<polyline"),
            "no contours after the first map"
        );
        let last_image = svg.rfind("<image ").unwrap();
        assert!(
            svg[last_image..].contains("<text"),
            "no tick labels after the last colour bar"
        );
        // and the rasteriser shows them: the centre of the first map is coloured, not white
        let png = render_png(&fig).unwrap();
        let mut reader = png::Decoder::new(std::io::Cursor::new(png)).read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        let im = images[0];
        let scale = info.width as f64 / f64::from(fig.size().0);
        let px = |a: &str| a.parse::<f64>().unwrap();
        let cx = ((px(attr(im, "x")) + 0.25 * px(attr(im, "width"))) * scale) as usize;
        let cy = ((px(attr(im, "y")) + 0.25 * px(attr(im, "height"))) * scale) as usize;
        let k = (cy * info.width as usize + cx) * 3;
        assert_ne!(&buf[k..k + 3], &[255, 255, 255], "the map is not drawn");
    }
}
