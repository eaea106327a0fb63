//! SVG → PNG with `resvg`, text shaped with the bundled font.

use crate::PlotError;
use resvg::usvg::{self, fontdb};
use std::sync::{Arc, OnceLock};

/// Print resolution of the PNGs.
pub const DPI: f64 = 300.0;

/// Resolution of the web-size PNGs: 1.25 image pixels per CSS pixel (a page's figure stays
/// sharp when shown a little enlarged; about a sixth of the print PNG's pixels).
pub const WEB_DPI: f64 = 120.0;

/// SVG pixels per inch of the figure's physical size (the CSS convention).
pub const SVG_PX_PER_INCH: f64 = 96.0;

/// The bundled font, for every family the SVG names.
fn fonts() -> &'static usvg::FontdbResolver {
    static FONTS: OnceLock<usvg::FontdbResolver> = OnceLock::new();
    FONTS.get_or_init(|| {
        usvg::FontdbResolver::new(|| {
            let mut db = fontdb::Database::new();
            db.load_font_data(crate::FONT_BYTES.to_vec());
            db.set_sans_serif_family("DejaVu Sans");
            Arc::new(db)
        })
    })
}

/// The SVG document as resvg renders it, its fonts resolved to the bundled one.
pub(crate) fn parse(svg: &str) -> Result<usvg::Tree, PlotError> {
    let options = usvg::Options {
        font_family: "DejaVu Sans".into(),
        ..usvg::Options::default()
    };
    let resolvers = usvg::Resolvers {
        font: fonts(),
        ..usvg::Resolvers::default()
    };
    usvg::Tree::from_str(svg, &options, &resolvers).map_err(crate::backend)
}

/// Rasterises an SVG document at `dpi` (white background), as PNG bytes with the resolution
/// recorded in the file.
pub(crate) fn svg_to_png(svg: &str, dpi: f64) -> Result<Vec<u8>, PlotError> {
    let tree = parse(svg)?;
    let scale = (dpi / SVG_PX_PER_INCH) as f32;
    let size = tree.size();
    let (w, h) = (
        (size.width() * scale).ceil() as u32,
        (size.height() * scale).ceil() as u32,
    );
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h)
        .ok_or_else(|| PlotError::data("figure", format!("cannot rasterise at {w}×{h} pixels")))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    // opaque (white background): drop the alpha channel
    let rgb: Vec<u8> = pixmap.data().chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    encode_png(&rgb, w, h, dpi)
}

/// RGB bytes as a PNG with its physical resolution.
pub(crate) fn encode_png(rgb: &[u8], w: u32, h: u32, dpi: f64) -> Result<Vec<u8>, PlotError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        // Screen-size images (web pages, rasters embedded in an SVG) are downloaded: zlib
        // level 3 with adaptive filters, 31 % smaller on the heat maps' gradients than `Fast`
        // (fdeflate). Print-size ones are six times the pixels, and there its 3× time is more
        // than `reproduce`'s time budget can spare.
        if dpi <= WEB_DPI {
            enc.set_deflate_compression(png::DeflateCompression::Level(3));
            enc.set_filter(png::Filter::Adaptive);
        } else {
            enc.set_compression(png::Compression::Fast);
        }
        let per_metre = (dpi / 0.0254).round() as u32;
        enc.set_pixel_dims(Some(png::PixelDimensions {
            xppu: per_metre,
            yppu: per_metre,
            unit: png::Unit::Meter,
        }));
        let mut writer = enc.write_header().map_err(crate::backend)?;
        writer.write_image_data(rgb).map_err(crate::backend)?;
    }
    Ok(out)
}
