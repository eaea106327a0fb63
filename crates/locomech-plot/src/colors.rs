//! Named colours and colour maps.

use plotters::style::RGBColor;

/// A stroke or fill colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Color {
    /// Black.
    Black,
    /// Blue.
    Blue,
    /// Red.
    Red,
    /// Green.
    Green,
    /// Orange.
    Orange,
    /// Purple.
    Purple,
    /// Gray.
    Gray,
    /// White.
    White,
    /// Any colour.
    Rgb(u8, u8, u8),
}

impl Color {
    /// The palette used for successive series.
    pub fn cycle(i: usize) -> Self {
        const P: [Color; 6] = [
            Color::Blue,
            Color::Red,
            Color::Green,
            Color::Orange,
            Color::Purple,
            Color::Gray,
        ];
        P[i % P.len()]
    }

    pub(crate) fn rgb(self) -> RGBColor {
        match self {
            Color::Black => RGBColor(0, 0, 0),
            Color::Blue => RGBColor(31, 119, 180),
            Color::Red => RGBColor(214, 39, 40),
            Color::Green => RGBColor(44, 160, 44),
            Color::Orange => RGBColor(255, 127, 14),
            Color::Purple => RGBColor(148, 103, 189),
            Color::Gray => RGBColor(127, 127, 127),
            Color::White => RGBColor(255, 255, 255),
            Color::Rgb(r, g, b) => RGBColor(r, g, b),
        }
    }
}

/// Colour for `t ∈ [0, 1]` on a diverging (blue–white–red) map.
pub(crate) fn diverging(t: f64) -> [u8; 3] {
    let c = colorous::RED_BLUE.eval_continuous(1.0 - t.clamp(0.0, 1.0));
    [c.r, c.g, c.b]
}

/// Colour for `t ∈ [0, 1]` on a sequential (viridis) map.
pub(crate) fn sequential(t: f64) -> [u8; 3] {
    let c = colorous::VIRIDIS.eval_continuous(t.clamp(0.0, 1.0));
    [c.r, c.g, c.b]
}
