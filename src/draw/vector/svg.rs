//! The SVG backend: a [`Scene`] as a vector document of a printed size.
//!
//! **What it writes.** The document is `size_mm` wide and high (`width` and
//! `height` in mm) and its user unit is the printer's point: the viewBox is
//! `0 0 W H` in pt, and the scene's `view` maps onto all of it, y flipped,
//! just as the renderer maps it onto the pixels of its target (positions
//! with one scale per axis, lengths with the horizontal one, text sizes with
//! the vertical one). Nothing is rasterised:
//! - consecutive segments of one colour and width whose ends meet (a
//!   spring's zig-zag, a plot's curve) become one `<path>` with round caps
//!   and joins, a lone segment a `<line>`;
//! - discs are `<circle>`s, rounded boxes `<rect>`s with `rx` (and a
//!   rotation where they have one); outlines lie inside the shape as in the
//!   renderer (the stroke is inset by half its width);
//! - text is `<text>` in DejaVu Sans (with fallbacks), drawn after every
//!   shape like the renderer does. Its box is the renderer's box: the same
//!   font metrics ([`font`]) place the baseline and the start, and labels
//!   anchored at their start, middle or end say so (`text-anchor`), so they
//!   stay anchored where a viewer substitutes another font. (`textLength`
//!   would pin the width too, but in a narrower font it spreads the digits
//!   of "10" apart; a label a little wider or narrower reads better.)
//!
//! Colours are the scene's sRGB values, alpha as `fill-opacity` and
//! `stroke-opacity`. Widths are exact (the renderer keeps hairlines at one
//! pixel at least; a printed line has no pixels). One difference cannot be
//! written in SVG: the renderer blends translucent colours and anti-aliased
//! edges in linear light, SVG viewers in sRGB, so the faint overlays look a
//! little denser here than in the PNG.

use std::fmt::Write as _;
use std::path::Path;

use ab_glyph::FontRef;
use glam::Vec2;

use crate::draw::export::{ExportError, write_file};
use crate::draw::font;
use crate::draw::number::{fixed, without_trailing_zeros};
use crate::draw::scene::{Primitive, Rgba, Scene};

/// Printer's points per millimetre.
pub const PT_PER_MM: f64 = 72.0 / 25.4;

/// The font list text asks for: DejaVu Sans, then its metric twin and the
/// nearest common designs.
const FONT_FAMILY: &str = "'DejaVu Sans', 'Bitstream Vera Sans', Verdana, sans-serif";

/// A number as SVG writes it: three decimals at most (a thousandth of a
/// point), no trailing zeros, no negative zero.
struct N(f64);

impl std::fmt::Display for N {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = if self.0.is_finite() { self.0 } else { 0.0 };
        f.write_str(without_trailing_zeros(&fixed(v, 3)))
    }
}

/// `#rrggbb` of an sRGB colour.
fn hex(c: Rgba) -> String {
    let b = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}", b(c[0]), b(c[1]), b(c[2]))
}

/// Greater than zero (NaN is not).
fn positive(x: f64) -> bool {
    x > 0.0
}

fn alpha(c: Rgba) -> f32 {
    c[3].clamp(0.0, 1.0)
}

/// ` fill="…"` and, when translucent, ` fill-opacity="…"`.
fn fill(c: Rgba) -> String {
    match alpha(c) {
        a if a <= 0.0 => r#" fill="none""#.to_owned(),
        a if a >= 1.0 => format!(r#" fill="{}""#, hex(c)),
        a => format!(r#" fill="{}" fill-opacity="{}""#, hex(c), N(a.into())),
    }
}

/// ` stroke="…" stroke-width="…"` and, when translucent, ` stroke-opacity="…"`.
fn stroke(c: Rgba, width: f64) -> String {
    let mut s = format!(r#" stroke="{}" stroke-width="{}""#, hex(c), N(width));
    if alpha(c) < 1.0 {
        let _ = write!(s, r#" stroke-opacity="{}""#, N(alpha(c).into()));
    }
    s
}

/// Text as XML character data: markup characters escaped, characters XML
/// cannot hold dropped.
fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&apos;"),
            '\t' | '\n' | '\r' => s.push(' '),
            c if c.is_control() || c == '\u{FFFE}' || c == '\u{FFFF}' => {}
            c => s.push(c),
        }
    }
    s
}

/// World to document coordinates: the scene's view onto `[0, W] × [0, H]`
/// pt, y down.
#[derive(Debug, Clone, Copy)]
struct Map {
    min_x: f64,
    max_y: f64,
    kx: f64,
    ky: f64,
}

impl Map {
    fn new(scene: &Scene, size_pt: [f64; 2]) -> Map {
        let span = scene.view.size();
        let k = |size: f64, s: f32| size / f64::from(s).max(f64::from(f32::MIN_POSITIVE));
        Map {
            min_x: scene.view.min.x.into(),
            max_y: scene.view.max.y.into(),
            kx: k(size_pt[0], span.x),
            ky: k(size_pt[1], span.y),
        }
    }

    fn pt(&self, p: Vec2) -> [f64; 2] {
        [
            (f64::from(p.x) - self.min_x) * self.kx,
            (self.max_y - f64::from(p.y)) * self.ky,
        ]
    }

    /// A length (width, radius): the horizontal scale, like the renderer.
    fn len(&self, l: f32) -> f64 {
        f64::from(l) * self.kx
    }
}

/// Segments waiting to be written as one line or path.
#[derive(Debug)]
struct Chain {
    points: Vec<Vec2>,
    width: f32,
    color: Rgba,
}

/// The document being written.
struct Writer<'a> {
    out: String,
    map: Map,
    font: FontRef<'a>,
    chain: Option<Chain>,
}

impl Writer<'_> {
    /// Extends the current chain with the segment a–b, or starts a new one.
    fn segment(&mut self, a: Vec2, b: Vec2, width: f32, color: Rgba) {
        if let Some(c) = &mut self.chain
            && c.width == width
            && c.color == color
            && c.points.last() == Some(&a)
        {
            c.points.push(b);
            return;
        }
        self.flush();
        self.chain = Some(Chain {
            points: vec![a, b],
            width,
            color,
        });
    }

    fn flush(&mut self) {
        let Some(c) = self.chain.take() else {
            return;
        };
        if !positive(c.width.into()) || alpha(c.color) <= 0.0 {
            return;
        }
        let w = self.map.len(c.width);
        let p: Vec<[f64; 2]> = c.points.iter().map(|&p| self.map.pt(p)).collect();
        let out = &mut self.out;
        if p.iter().all(|q| *q == p[0]) {
            // A zero-length segment draws its round caps: a dot.
            let _ = writeln!(
                out,
                r#"<circle cx="{}" cy="{}" r="{}"{}/>"#,
                N(p[0][0]),
                N(p[0][1]),
                N(w / 2.0),
                fill(c.color)
            );
        } else if p.len() == 2 {
            let _ = writeln!(
                out,
                r#"<line x1="{}" y1="{}" x2="{}" y2="{}"{}/>"#,
                N(p[0][0]),
                N(p[0][1]),
                N(p[1][0]),
                N(p[1][1]),
                stroke(c.color, w)
            );
        } else {
            let _ = write!(out, r#"<path d="M{} {}L"#, N(p[0][0]), N(p[0][1]));
            for (i, q) in p[1..].iter().enumerate() {
                let sep = if i == 0 { "" } else { " " };
                let _ = write!(out, "{sep}{} {}", N(q[0]), N(q[1]));
            }
            let _ = writeln!(out, r#"" fill="none"{}/>"#, stroke(c.color, w));
        }
    }

    fn disc(&mut self, center: Vec2, radius: f32, fill_c: Rgba, stroke_c: Rgba, sw: f32) {
        let [cx, cy] = self.map.pt(center);
        let r = self.map.len(radius);
        if !positive(r) {
            return;
        }
        let sw = if sw > 0.0 && alpha(stroke_c) > 0.0 {
            self.map.len(sw).min(r)
        } else {
            0.0
        };
        let out = &mut self.out;
        let circle = |out: &mut String, r: f64, paint: &str| {
            let _ = writeln!(
                out,
                r#"<circle cx="{}" cy="{}" r="{}"{paint}/>"#,
                N(cx),
                N(cy),
                N(r)
            );
        };
        if sw <= 0.0 {
            if alpha(fill_c) > 0.0 {
                circle(out, r, &fill(fill_c));
            }
        } else if alpha(stroke_c) >= 1.0 || alpha(fill_c) <= 0.0 {
            // The stroke covers the fill's rim: one circle, its stroke
            // centred half a width inside the edge.
            circle(out, r - sw / 2.0, &(fill(fill_c) + &stroke(stroke_c, sw)));
        } else {
            // Translucent outline: fill and ring side by side, as the
            // renderer composes them, not one over the other.
            if r - sw > 0.0 {
                circle(out, r - sw, &fill(fill_c));
            }
            circle(
                out,
                r - sw / 2.0,
                &(r#" fill="none""#.to_owned() + &stroke(stroke_c, sw)),
            );
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn rounded_box(
        &mut self,
        center: Vec2,
        half: Vec2,
        angle: f32,
        corner: f32,
        fill_c: Rgba,
        stroke_c: Rgba,
        sw: f32,
    ) {
        let [cx, cy] = self.map.pt(center);
        let (hx, hy) = (self.map.len(half.x), self.map.len(half.y));
        if !(positive(hx) && positive(hy)) {
            return;
        }
        let corner = self.map.len(corner).clamp(0.0, hx.min(hy));
        let sw = if sw > 0.0 && alpha(stroke_c) > 0.0 {
            self.map.len(sw).min(hx.min(hy))
        } else {
            0.0
        };
        // y flips between world and document, so the rotation does too.
        let deg = -f64::from(angle).to_degrees();
        let rotated = deg.abs() > 1e-9;
        let out = &mut self.out;
        let rect = |out: &mut String, inset: f64, paint: &str| {
            let (w, h) = (hx - inset, hy - inset);
            let rx = (corner - inset).max(0.0);
            let (x, y) = if rotated { (-w, -h) } else { (cx - w, cy - h) };
            let _ = write!(
                out,
                r#"<rect x="{}" y="{}" width="{}" height="{}""#,
                N(x),
                N(y),
                N(2.0 * w),
                N(2.0 * h)
            );
            if rx > 0.0 {
                let _ = write!(out, r#" rx="{}""#, N(rx));
            } else if inset > 0.0 {
                let _ = write!(out, r#" stroke-linejoin="miter""#);
            }
            if rotated {
                let _ = write!(
                    out,
                    r#" transform="translate({} {}) rotate({})""#,
                    N(cx),
                    N(cy),
                    N(deg)
                );
            }
            let _ = writeln!(out, "{paint}/>");
        };
        if sw <= 0.0 {
            if alpha(fill_c) > 0.0 {
                rect(out, 0.0, &fill(fill_c));
            }
        } else if alpha(stroke_c) >= 1.0 || alpha(fill_c) <= 0.0 {
            rect(out, sw / 2.0, &(fill(fill_c) + &stroke(stroke_c, sw)));
        } else {
            if sw < hx.min(hy) {
                rect(out, sw, &fill(fill_c));
            }
            rect(
                out,
                sw / 2.0,
                &(r#" fill="none""#.to_owned() + &stroke(stroke_c, sw)),
            );
        }
    }

    fn text(&mut self, pos: Vec2, text: &str, size: f32, color: Rgba, anchor: [f32; 2]) {
        let size = f64::from(size) * self.map.ky;
        if text.is_empty() || !positive(size) || alpha(color) <= 0.0 {
            return;
        }
        let [w, h] = font::measure(&self.font, text, size as f32).map(f64::from);
        let [ax, ay] = self.map.pt(pos);
        let left = ax - f64::from(anchor[0]) * w;
        let baseline =
            ay - f64::from(anchor[1]) * h + f64::from(font::ascent_per_size(&self.font)) * size;
        let (x, text_anchor) = match anchor[0] {
            0.5 => (left + w / 2.0, r#" text-anchor="middle""#),
            1.0 => (left + w, r#" text-anchor="end""#),
            _ => (left, ""),
        };
        let em = size * f64::from(font::em_per_size(&self.font));
        let _ = write!(
            self.out,
            r#"<text x="{}" y="{}" font-size="{}"{text_anchor}"#,
            N(x),
            N(baseline),
            N(em)
        );
        let _ = writeln!(self.out, "{}>{}</text>", fill(color), escape(text));
    }
}

/// The scene as an SVG document `size_mm` wide and high: the viewBox is
/// the page in points, onto which `scene.view` maps (y flipped). Sizes
/// that are not positive and finite count as 1 mm.
pub fn to_svg(scene: &Scene, size_mm: [f64; 2]) -> String {
    let mm = size_mm.map(|s| if s.is_finite() && s > 0.0 { s } else { 1.0 });
    let size_pt = mm.map(|s| s * PT_PER_MM);
    let mut w = Writer {
        out: String::with_capacity(64 * scene.primitives.len() + 512),
        map: Map::new(scene, size_pt),
        font: font::font(),
        chain: None,
    };
    let _ = writeln!(
        w.out,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{}mm" height="{}mm" viewBox="0 0 {} {}">"#,
        N(mm[0]),
        N(mm[1]),
        N(size_pt[0]),
        N(size_pt[1])
    );
    if let Some(bg) = scene.background {
        let _ = writeln!(
            w.out,
            r#"<rect x="0" y="0" width="{}" height="{}"{}/>"#,
            N(size_pt[0]),
            N(size_pt[1]),
            fill(bg)
        );
    }
    let _ = writeln!(
        w.out,
        r#"<g stroke-linecap="round" stroke-linejoin="round">"#
    );
    let mut texts = Vec::new();
    for prim in &scene.primitives {
        match prim {
            Primitive::Segment { a, b, width, color } => w.segment(*a, *b, *width, *color),
            // Text is drawn after every shape and breaks no chain.
            Primitive::Text { .. } => texts.push(prim),
            other => {
                w.flush();
                match other {
                    Primitive::Disc {
                        center,
                        radius,
                        fill,
                        stroke,
                        stroke_width,
                    } => w.disc(*center, *radius, *fill, *stroke, *stroke_width),
                    Primitive::RoundedBox {
                        center,
                        half,
                        angle,
                        corner,
                        fill,
                        stroke,
                        stroke_width,
                    } => w.rounded_box(
                        *center,
                        *half,
                        *angle,
                        *corner,
                        *fill,
                        *stroke,
                        *stroke_width,
                    ),
                    Primitive::Segment { .. } | Primitive::Text { .. } => {}
                }
            }
        }
    }
    w.flush();
    let _ = writeln!(w.out, "</g>");
    if !texts.is_empty() {
        let _ = writeln!(
            w.out,
            r#"<g font-family="{FONT_FAMILY}" xml:space="preserve">"#
        );
        for t in texts {
            if let Primitive::Text {
                pos,
                text,
                size,
                color,
                anchor,
            } = t
            {
                w.text(*pos, text, *size, *color, *anchor);
            }
        }
        let _ = writeln!(w.out, "</g>");
    }
    let _ = writeln!(w.out, "</svg>");
    w.out
}

/// Writes [`to_svg`]'s document to `path`, atomically (the file appears
/// complete or not at all).
pub fn write_svg(path: &Path, scene: &Scene, size_mm: [f64; 2]) -> Result<(), ExportError> {
    write_file(path, to_svg(scene, size_mm).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draw::scene::Rect;

    const INK: Rgba = [0.0, 0.0, 0.0, 1.0];
    const BLUE: Rgba = [0.0, 0.0, 1.0, 1.0];

    /// A 100 × 50 world onto a page of 100 × 50 pt.
    fn scene(primitives: Vec<Primitive>) -> Scene {
        Scene {
            view: Rect {
                min: Vec2::new(-50.0, 0.0),
                max: Vec2::new(50.0, 50.0),
            },
            background: Some([1.0, 1.0, 1.0, 1.0]),
            primitives,
        }
    }

    const PAGE_MM: [f64; 2] = [100.0 / PT_PER_MM, 50.0 / PT_PER_MM];

    fn seg(a: [f32; 2], b: [f32; 2], color: Rgba) -> Primitive {
        Primitive::Segment {
            a: Vec2::from(a),
            b: Vec2::from(b),
            width: 2.0,
            color,
        }
    }

    fn elements<'a>(doc: &'a str, tag: &str) -> Vec<&'a str> {
        doc.lines().filter(|l| l.starts_with(tag)).collect()
    }

    #[test]
    fn numbers_are_short_and_plain() {
        let s = |v: f64| N(v).to_string();
        assert_eq!(s(1.0), "1");
        assert_eq!(s(2.5), "2.5");
        assert_eq!(s(1.23456), "1.235");
        assert_eq!(s(-0.0001), "0");
        assert_eq!(s(-12.0), "-12");
        assert_eq!(s(f64::NAN), "0");
    }

    #[test]
    fn text_is_escaped() {
        assert_eq!(
            escape("a<b & \"c\" > 'd'\u{7}\n"),
            "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos; "
        );
    }

    #[test]
    fn page_size_and_view_mapping() {
        let doc = to_svg(&scene(vec![seg([-50.0, 50.0], [50.0, 0.0], INK)]), PAGE_MM);
        assert!(doc.contains(r#"width="35.278mm" height="17.639mm" viewBox="0 0 100 50""#));
        // The view's top-left is the page's origin, y down.
        assert_eq!(
            elements(&doc, "<line"),
            [r##"<line x1="0" y1="0" x2="100" y2="50" stroke="#000000" stroke-width="2"/>"##]
        );
        assert!(doc.contains(r##"<rect x="0" y="0" width="100" height="50" fill="#ffffff"/>"##));
    }

    #[test]
    fn chained_segments_are_one_path() {
        let doc = to_svg(
            &scene(vec![
                seg([0.0, 0.0], [10.0, 0.0], BLUE),
                seg([10.0, 0.0], [10.0, 10.0], BLUE),
                // Text neither breaks a chain nor is drawn before shapes.
                Primitive::Text {
                    pos: Vec2::ZERO,
                    text: "k1".into(),
                    size: 5.0,
                    color: INK,
                    anchor: [0.0, 0.0],
                },
                seg([10.0, 10.0], [20.0, 10.0], BLUE),
                // Another colour, then a gap: new chains.
                seg([20.0, 10.0], [30.0, 10.0], INK),
                seg([31.0, 10.0], [40.0, 10.0], INK),
                // A zero-length segment is its round cap: a dot.
                seg([0.0, 20.0], [0.0, 20.0], INK),
            ]),
            PAGE_MM,
        );
        assert_eq!(
            elements(&doc, "<path"),
            [
                r##"<path d="M50 50L60 50 60 40 70 40" fill="none" stroke="#0000ff" stroke-width="2"/>"##
            ]
        );
        assert_eq!(elements(&doc, "<line").len(), 2);
        assert_eq!(
            elements(&doc, "<circle"),
            [r##"<circle cx="50" cy="30" r="1" fill="#000000"/>"##]
        );
        assert!(doc.find("<text").expect("text") > doc.rfind("<circle").expect("circle"));
        assert!(doc.contains(r#"<g stroke-linecap="round" stroke-linejoin="round">"#));
    }

    #[test]
    fn outlines_lie_inside_the_shape() {
        let disc = |stroke: Rgba| Primitive::Disc {
            center: Vec2::new(0.0, 25.0),
            radius: 10.0,
            fill: BLUE,
            stroke,
            stroke_width: 2.0,
        };
        let doc = to_svg(&scene(vec![disc(INK)]), PAGE_MM);
        assert_eq!(
            elements(&doc, "<circle"),
            [
                r##"<circle cx="50" cy="25" r="9" fill="#0000ff" stroke="#000000" stroke-width="2"/>"##
            ]
        );
        // A translucent outline beside the fill, not over it.
        let doc = to_svg(&scene(vec![disc([0.0, 0.0, 0.0, 0.5])]), PAGE_MM);
        assert_eq!(
            elements(&doc, "<circle"),
            [
                r##"<circle cx="50" cy="25" r="8" fill="#0000ff"/>"##,
                r##"<circle cx="50" cy="25" r="9" fill="none" stroke="#000000" stroke-width="2" stroke-opacity="0.5"/>"##
            ]
        );
        let rect = |angle: f32| Primitive::RoundedBox {
            center: Vec2::new(0.0, 25.0),
            half: Vec2::new(20.0, 10.0),
            angle,
            corner: 3.0,
            fill: [0.0, 0.0, 1.0, 0.25],
            stroke: INK,
            stroke_width: 2.0,
        };
        let doc = to_svg(&scene(vec![rect(0.0), rect(0.5)]), PAGE_MM);
        assert_eq!(
            elements(&doc, "<rect x=\"3"),
            [
                r##"<rect x="31" y="16" width="38" height="18" rx="2" fill="#0000ff" fill-opacity="0.25" stroke="#000000" stroke-width="2"/>"##
            ]
        );
        // Counter-clockwise in the world (y up) is clockwise on the page.
        assert!(
            doc.contains(r#"<rect x="-19" y="-9" width="38" height="18" rx="2" transform="translate(50 25) rotate(-28.648)""#),
            "{doc}"
        );
    }

    #[test]
    fn text_box_is_the_renderers() {
        let f = font::font();
        let (size, text) = (10.0f32, "m1 & k2");
        let h = font::measure(&f, text, size)[1];
        let doc = to_svg(
            &scene(vec![Primitive::Text {
                pos: Vec2::new(0.0, 25.0),
                text: text.into(),
                size,
                color: [0.0, 0.0, 0.0, 0.5],
                anchor: [0.5, 0.5],
            }]),
            PAGE_MM,
        );
        // Centred on (50, 25) pt: the baseline sits half the box's height
        // below the centre's top, the box's top an ascent above it.
        let baseline = 25.0 - 0.5 * h + font::ascent_per_size(&f) * size;
        let expect = format!(
            r##"<text x="50" y="{}" font-size="{}" text-anchor="middle" fill="#000000" fill-opacity="0.5">m1 &amp; k2</text>"##,
            N(baseline.into()),
            N((size * font::em_per_size(&f)).into()),
        );
        assert_eq!(elements(&doc, "<text"), [expect.as_str()]);
        assert!(doc.contains("font-family=\"'DejaVu Sans',"));
        assert!(doc.contains(r#"xml:space="preserve""#));
    }

    #[test]
    fn invisible_things_are_not_written() {
        let doc = to_svg(
            &Scene {
                background: None,
                ..scene(vec![
                    seg([0.0, 0.0], [1.0, 1.0], [0.0, 0.0, 0.0, 0.0]),
                    Primitive::Segment {
                        a: Vec2::ZERO,
                        b: Vec2::ONE,
                        width: 0.0,
                        color: INK,
                    },
                    Primitive::Text {
                        pos: Vec2::ZERO,
                        text: String::new(),
                        size: 5.0,
                        color: INK,
                        anchor: [0.0, 0.0],
                    },
                ])
            },
            PAGE_MM,
        );
        for tag in ["<rect", "<line", "<path", "<circle", "<text"] {
            assert!(!doc.contains(tag), "{tag} in {doc}");
        }
    }
}
