//! The PDF backend: the SVG backend's document ([`svg::to_svg`]) read by
//! usvg and written as one PDF page by svg2pdf.
//!
//! Shapes stay vector paths and text stays text: the glyphs come from the
//! bundled DejaVu Sans ([`font::FONT`], not the system's fonts), embedded
//! as a subset with a ToUnicode map, so the page renders the same in every
//! viewer and its words can be selected and searched. The page is exactly
//! `size_mm` (in points, mm / 25.4 · 72).
//!
//! Going through the SVG keeps one vector writer: whatever the SVG shows,
//! the PDF shows. svg2pdf (typst's) was chosen over writing with krilla
//! directly because it takes the SVG as it is, embeds and subsets fonts
//! itself, and needs no second mapping of the scene.

use std::path::Path;
use std::sync::Arc;

use svg2pdf::usvg;

use crate::draw::export::ExportError;
use crate::draw::font;
use crate::draw::scene::Scene;
use crate::draw::vector::svg;

/// The usvg options our documents are read with: 72 dpi (a user unit is a
/// point) and a font database holding the bundled DejaVu Sans only, which
/// also serves every generic family.
pub fn svg_options() -> usvg::Options<'static> {
    let mut options = usvg::Options {
        dpi: 72.0,
        font_family: font::FAMILY.to_owned(),
        ..usvg::Options::default()
    };
    let db = options.fontdb_mut();
    db.load_font_source(usvg::fontdb::Source::Binary(Arc::new(font::FONT)));
    db.set_sans_serif_family(font::FAMILY);
    db.set_serif_family(font::FAMILY);
    db.set_monospace_family(font::FAMILY);
    options
}

/// The scene as a one-page PDF `size_mm` wide and high (see [`svg::to_svg`]
/// for how the scene maps onto the page).
pub fn to_pdf(scene: &Scene, size_mm: [f64; 2]) -> Result<Vec<u8>, ExportError> {
    let doc = svg::to_svg(scene, size_mm);
    let tree = usvg::Tree::from_str(&doc, &svg_options())
        .map_err(|e| ExportError::Pdf(format!("the figure's SVG does not parse: {e}")))?;
    svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions { dpi: 72.0 },
    )
    .map_err(|e| ExportError::Pdf(e.to_string()))
}

/// Writes [`to_pdf`]'s document to `path`, atomically (the file appears
/// complete or not at all).
pub fn write_pdf(path: &Path, scene: &Scene, size_mm: [f64; 2]) -> Result<(), ExportError> {
    let bytes = to_pdf(scene, size_mm).map_err(|e| match e {
        ExportError::Pdf(m) => ExportError::Pdf(format!("{}: {m}", path.display())),
        other => other,
    })?;
    crate::draw::export::write_file(path, &bytes)
}
