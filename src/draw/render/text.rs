//! Text for the renderer: layout with ab_glyph's metrics and kerning, glyphs
//! rasterised on the CPU into an R8 atlas texture, one instance per glyph.
//!
//! The font is [`draw::font`](crate::draw::font)'s DejaVu Sans, whose
//! metrics the vector backends share. Glyphs are rasterised at the exact
//! pixel size they are drawn at and placed on whole pixels, so text is crisp
//! at every output size; the atlas keeps each (glyph, size) once, packed in
//! shelves. When it fills up it starts over empty (a new
//! [`GlyphAtlas::generation`]), twice its side if one scene's glyphs alone
//! did not fit (large text at a high dpi).

use std::collections::HashMap;

use ab_glyph::{Font, FontRef, GlyphId, PxScale, ScaleFont};
use bytemuck::{Pod, Zeroable};

/// Side of the square atlas texture at first, px.
pub const ATLAS_SIDE: u32 = 1024;

/// One glyph quad. Mirrors `Instance` in shaders/text.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GlyphInstance {
    /// Left, top, width, height, px.
    pub rect_px: [f32; 4],
    /// Atlas u0, v0, u1, v1.
    pub uv: [f32; 4],
    /// Linear premultiplied colour.
    pub color: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<GlyphInstance>() == 48);

#[derive(Debug, Clone, Copy)]
struct Cached {
    /// Offset of the bitmap from the pen position on the baseline, px.
    offset: [f32; 2],
    size: [u32; 2],
    atlas_xy: [u32; 2],
}

/// A region of the atlas that changed and must be uploaded.
#[derive(Debug, Clone, PartialEq)]
pub struct AtlasUpdate {
    /// Where, px.
    pub xy: [u32; 2],
    /// Size, px.
    pub size: [u32; 2],
    /// Coverage bytes, row-major.
    pub pixels: Vec<u8>,
}

/// The font, the glyph cache and the atlas packing state.
pub struct GlyphAtlas {
    font: FontRef<'static>,
    cache: HashMap<(GlyphId, u32), Option<Cached>>,
    side: u32,
    shelf_x: u32,
    shelf_y: u32,
    shelf_h: u32,
    pending: Vec<AtlasUpdate>,
    /// Bumped when the atlas filled up and was cleared: every glyph must
    /// be laid out again.
    pub generation: u64,
}

impl std::fmt::Debug for GlyphAtlas {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GlyphAtlas")
            .field("glyphs", &self.cache.len())
            .field("generation", &self.generation)
            .finish()
    }
}

impl Default for GlyphAtlas {
    fn default() -> GlyphAtlas {
        GlyphAtlas::new()
    }
}

impl GlyphAtlas {
    /// An empty atlas of [`ATLAS_SIDE`] with the built-in font.
    pub fn new() -> GlyphAtlas {
        GlyphAtlas::with_side(ATLAS_SIDE)
    }

    /// An empty atlas `side` px square.
    pub fn with_side(side: u32) -> GlyphAtlas {
        GlyphAtlas {
            font: crate::draw::font::font(),
            cache: HashMap::new(),
            side,
            shelf_x: 1,
            shelf_y: 1,
            shelf_h: 0,
            pending: Vec::new(),
            generation: 0,
        }
    }

    /// Side of the square atlas texture, px.
    pub fn side(&self) -> u32 {
        self.side
    }

    /// Empties the atlas and makes it `side` px square: a new generation.
    pub fn start_over(&mut self, side: u32) {
        self.cache.clear();
        // What was rasterised before belongs to the old texture.
        self.pending.clear();
        self.side = side;
        self.shelf_x = 1;
        self.shelf_y = 1;
        self.shelf_h = 0;
        self.generation += 1;
    }

    /// Width and height of `text` at `size_px`, px (height: ascent − descent).
    pub fn measure(&self, text: &str, size_px: f32) -> [f32; 2] {
        crate::draw::font::measure(&self.font, text, size_px)
    }

    /// Lays out `text` with its box's top-left at `top_left_px` and appends
    /// one instance per visible glyph.
    pub fn layout(
        &mut self,
        text: &str,
        size_px: f32,
        top_left_px: [f32; 2],
        color: [f32; 4],
        out: &mut Vec<GlyphInstance>,
    ) {
        let size_key = size_px.to_bits();
        let scale = PxScale::from(size_px);
        let (ascent, ids) = {
            let font = self.font.as_scaled(scale);
            let mut pen = top_left_px[0];
            let mut prev: Option<GlyphId> = None;
            let mut ids = Vec::with_capacity(text.len());
            for ch in text.chars() {
                let id = font.glyph_id(ch);
                if let Some(p) = prev {
                    pen += font.kern(p, id);
                }
                ids.push((id, pen));
                pen += font.h_advance(id);
                prev = Some(id);
            }
            (font.ascent(), ids)
        };
        let baseline = (top_left_px[1] + ascent).round();
        let inv = 1.0 / self.side as f32;
        for (id, pen) in ids {
            let Some(g) = self.glyph(id, size_key, scale) else {
                continue;
            };
            let x = pen.round() + g.offset[0];
            let y = baseline + g.offset[1];
            let [ax, ay] = g.atlas_xy;
            out.push(GlyphInstance {
                rect_px: [x, y, g.size[0] as f32, g.size[1] as f32],
                uv: [
                    ax as f32 * inv,
                    ay as f32 * inv,
                    (ax + g.size[0]) as f32 * inv,
                    (ay + g.size[1]) as f32 * inv,
                ],
                color,
            });
        }
    }

    /// Regions rasterised since the last call, to upload.
    pub fn take_updates(&mut self) -> Vec<AtlasUpdate> {
        std::mem::take(&mut self.pending)
    }

    fn glyph(&mut self, id: GlyphId, size_key: u32, scale: PxScale) -> Option<Cached> {
        if let Some(c) = self.cache.get(&(id, size_key)) {
            return *c;
        }
        let glyph = id.with_scale_and_position(scale, ab_glyph::point(0.0, 0.0));
        let entry = match self.font.outline_glyph(glyph) {
            // Space and other blank glyphs have no outline.
            None => None,
            Some(outlined) => {
                let b = outlined.px_bounds();
                let (w, h) = (b.width() as u32, b.height() as u32);
                if w == 0 || h == 0 {
                    None
                } else {
                    let xy = self.allocate(w, h)?;
                    let mut pixels = vec![0u8; (w * h) as usize];
                    outlined.draw(|x, y, c| {
                        if x < w && y < h {
                            pixels[(y * w + x) as usize] =
                                (c.clamp(0.0, 1.0) * 255.0).round() as u8;
                        }
                    });
                    self.pending.push(AtlasUpdate {
                        xy,
                        size: [w, h],
                        pixels,
                    });
                    Some(Cached {
                        offset: [b.min.x, b.min.y],
                        size: [w, h],
                        atlas_xy: xy,
                    })
                }
            }
        };
        self.cache.insert((id, size_key), entry);
        entry
    }

    /// A free w×h spot in the atlas (one pixel of padding around each glyph).
    /// When the atlas is full it starts over: the cache is dropped and the
    /// generation bumps, so a frame in progress simply lays its text out
    /// again.
    fn allocate(&mut self, w: u32, h: u32) -> Option<[u32; 2]> {
        if w + 2 > self.side || h + 2 > self.side {
            return None;
        }
        if self.shelf_x + w + 1 > self.side {
            self.shelf_y += self.shelf_h + 1;
            self.shelf_x = 1;
            self.shelf_h = 0;
        }
        if self.shelf_y + h + 1 > self.side {
            self.start_over(self.side);
        }
        let xy = [self.shelf_x, self.shelf_y];
        self.shelf_x += w + 1;
        self.shelf_h = self.shelf_h.max(h);
        Some(xy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lays_out_visible_glyphs_on_whole_pixels() {
        let mut atlas = GlyphAtlas::new();
        let mut out = Vec::new();
        atlas.layout("k1 m2", 20.0, [10.3, 5.0], [1.0; 4], &mut out);
        assert_eq!(out.len(), 4, "the space has no quad");
        for g in &out {
            assert_eq!(g.rect_px[0], g.rect_px[0].round());
            assert!(g.rect_px[2] > 0.0 && g.rect_px[3] > 0.0);
        }
        // Left to right.
        assert!(out.windows(2).all(|w| w[0].rect_px[0] < w[1].rect_px[0]));
        let updates = atlas.take_updates();
        assert_eq!(updates.len(), 4, "k, 1, m, 2 rasterised once each");
        assert!(updates.iter().all(|u| u.pixels.iter().any(|&c| c > 128)));
        // Cached: a second layout rasterises nothing new.
        atlas.layout("m1", 20.0, [0.0, 0.0], [1.0; 4], &mut out);
        assert!(atlas.take_updates().is_empty());
    }

    #[test]
    fn a_full_atlas_starts_over_and_lays_out_again() {
        let mut atlas = GlyphAtlas::with_side(64);
        let mut out = Vec::new();
        atlas.layout("ab", 20.0, [0.0, 0.0], [1.0; 4], &mut out);
        assert_eq!(atlas.generation, 0);
        atlas.layout(
            "cdefghijklmnopqrstuvwxyzABCDEFGH",
            20.0,
            [0.0, 0.0],
            [1.0; 4],
            &mut out,
        );
        assert!(atlas.generation > 0, "30 glyphs of 20 px overfill 64²");
        // After starting over, only glyphs placed since are pending, and
        // the cache knows nothing of the first generation.
        let updates = atlas.take_updates();
        assert!(!updates.is_empty() && updates.len() < 30);
        atlas.start_over(128);
        assert_eq!(atlas.side(), 128);
        out.clear();
        atlas.layout("ab", 20.0, [0.0, 0.0], [1.0; 4], &mut out);
        assert_eq!(atlas.take_updates().len(), 2, "rasterised again");
        assert!(
            out.iter()
                .all(|g| g.uv.iter().all(|&v| (0.0..=1.0).contains(&v)))
        );
        assert!(
            out.iter()
                .all(|g| g.uv[2] * 128.0 - g.uv[0] * 128.0 == g.rect_px[2])
        );
    }

    #[test]
    fn measure_scales_with_size() {
        let atlas = GlyphAtlas::new();
        let a = atlas.measure("Mode 1", 10.0);
        let b = atlas.measure("Mode 1", 20.0);
        assert!((b[0] / a[0] - 2.0).abs() < 1e-4 && (b[1] / a[1] - 2.0).abs() < 1e-4);
    }
}
