//! A figure's shared legend: one strip above the panels, its entries in rows centred on the
//! figure, each a swatch in the entry's own style and its text.

use crate::{FONT, LegendEntry, PlotError, backend, markup};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Height of one row of entries.
pub(crate) const ROW: u32 = 24;
/// Padding above and below the rows.
pub(crate) const PAD: u32 = 8;
/// Width of a swatch, the gap after it and the gap between entries.
const SWATCH: i32 = 24;
const GAP: i32 = 6;
const SPACING: i32 = 26;
const FONT_SIZE: u32 = 14;

/// The width of an entry's text as set (markup removed; scripts counted at full size).
fn text_width(label: &str) -> i32 {
    let plain: String = markup::parse_markup(label)
        .into_iter()
        .map(|p| match p {
            markup::Piece::Text(t) | markup::Piece::Sub(t) | markup::Piece::Sup(t) => t,
        })
        .collect();
    let font = FontDesc::new(FontFamily::Name(FONT), FONT_SIZE as f64, FontStyle::Normal);
    font.box_size(&plain)
        .map_or(plain.chars().count() as i32 * 8, |(w, _)| w as i32)
}

/// The entries of each row (indices) and each row's width, wrapped at `width`.
pub(crate) fn layout(entries: &[LegendEntry], width: u32) -> Vec<(Vec<usize>, i32)> {
    let max = width as i32 - 2 * SPACING;
    let mut rows: Vec<(Vec<usize>, i32)> = Vec::new();
    for (k, e) in entries.iter().enumerate() {
        let w = SWATCH + GAP + text_width(e.label());
        match rows.last_mut() {
            Some((row, used)) if *used + SPACING + w <= max => {
                row.push(k);
                *used += SPACING + w;
            }
            _ => rows.push((vec![k], w)),
        }
    }
    rows
}

/// Draws the legend strip.
pub(crate) fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
) -> Result<(), PlotError> {
    let (w, _) = area.dim_in_pixel();
    let style = TextStyle::from((FONT, FONT_SIZE).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (r, (row, used)) in layout(entries, w).iter().enumerate() {
        let y = (PAD + ROW * r as u32 + ROW / 2) as i32;
        let mut x = (w as i32 - used) / 2;
        for &k in row {
            let e = &entries[k];
            match e {
                LegendEntry::Line(c) => area.draw(&crate::chart::swatch(c, (x, y))).map_err(backend)?,
                LegendEntry::Band { color, .. } => area
                    .draw(&Rectangle::new(
                        [(x, y - 5), (x + SWATCH, y + 5)],
                        color.rgb().mix(0.18).filled(),
                    ))
                    .map_err(backend)?,
                LegendEntry::Marker { color, .. } => area
                    .draw(&Circle::new((x + SWATCH / 2, y), 4, color.rgb().filled()))
                    .map_err(backend)?,
            }
            area.draw(&Text::new(e.label().to_string(), (x + SWATCH + GAP, y), style.clone()))
                .map_err(backend)?;
            x += SWATCH + GAP + text_width(e.label()) + SPACING;
        }
    }
    Ok(())
}
