//! The bundled font and its metrics, shared by every backend: the GPU
//! renderer lays text out with them ([`render::text`](crate::draw::render::text)),
//! the vector writers ([`svg`](crate::draw::vector::svg), [`pdf`](crate::draw::vector::pdf))
//! place their text so its box is the same box.
//!
//! The font is DejaVu Sans (`assets/fonts`, Bitstream Vera licence),
//! compiled in. A text's size is ab_glyph's `PxScale`: the height from the
//! font's descender to its ascender (hhea), not its em; [`em_per_size`]
//! converts.

use ab_glyph::{Font, FontRef, GlyphId, PxScale, ScaleFont};

/// The font file's bytes.
pub const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Its family name, as a font database or viewer knows it.
pub const FAMILY: &str = "DejaVu Sans";

/// The parsed font.
pub fn font() -> FontRef<'static> {
    FontRef::try_from_slice(FONT).expect("the bundled DejaVu Sans is a valid font")
}

/// Width and height of `text` at `size` (any unit; height: ascent −
/// descent = `size`), with the font's advances and kerning.
pub fn measure(font: &FontRef<'_>, text: &str, size: f32) -> [f32; 2] {
    let font = font.as_scaled(PxScale::from(size));
    let mut width = 0.0;
    let mut prev: Option<GlyphId> = None;
    for ch in text.chars() {
        let id = font.glyph_id(ch);
        if let Some(p) = prev {
            width += font.kern(p, id);
        }
        width += font.h_advance(id);
        prev = Some(id);
    }
    [width, font.ascent() - font.descent()]
}

/// The em (a CSS or PDF font size) of text of size 1.
pub fn em_per_size(font: &FontRef<'_>) -> f32 {
    font.units_per_em().unwrap_or(2048.0) / font.height_unscaled()
}

/// The distance from the top of a text's box to its baseline, for size 1.
pub fn ascent_per_size(font: &FontRef<'_>) -> f32 {
    font.ascent_unscaled() / font.height_unscaled()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_dejavu_sans() {
        let f = font();
        // hhea ascender 1901, descender −483, 2048 units per em.
        assert!((em_per_size(&f) - 2048.0 / 2384.0).abs() < 1e-6);
        assert!((ascent_per_size(&f) - 1901.0 / 2384.0).abs() < 1e-6);
        let [w, h] = measure(&f, "m1", 10.0);
        assert!((h - 10.0).abs() < 1e-4);
        // m (1995 units) and 1 (1303 units) at 10/2384 per unit.
        assert!((w - (1995.0 + 1303.0) * 10.0 / 2384.0).abs() < 1e-3, "{w}");
    }
}
