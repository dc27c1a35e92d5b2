//! The explorer's fonts: egui's defaults with DejaVu Sans (the font every
//! export uses, `assets/fonts`) behind each family's first font, so the
//! symbols egui's Ubuntu Light lacks (→, ≤, ², ζ…) are drawn rather than
//! shown as a missing-glyph box.

use egui::{FontData, FontDefinitions, FontFamily};

/// The name DejaVu Sans is registered under.
const DEJAVU: &str = "DejaVuSans";

/// egui's default fonts with DejaVu Sans second in every family.
pub fn definitions() -> FontDefinitions {
    let mut fonts = FontDefinitions::default();
    fonts.font_data.insert(
        DEJAVU.to_owned(),
        std::sync::Arc::new(FontData::from_static(handarm::draw::font::FONT)),
    );
    for family in [FontFamily::Proportional, FontFamily::Monospace] {
        let list = fonts.families.entry(family).or_default();
        let at = list.len().min(1);
        list.insert(at, DEJAVU.to_owned());
    }
    fonts
}

#[cfg(test)]
mod tests {
    use super::*;
    use ab_glyph::{Font, FontRef};

    /// The characters of the string literals in `text` (Rust source),
    /// outside comments.
    fn literal_chars(text: &str) -> Vec<char> {
        let mut out = Vec::new();
        for line in text.lines() {
            let code = line.trim_start();
            if code.starts_with("//") {
                continue;
            }
            let mut inside = false;
            let mut escaped = false;
            for ch in line.chars() {
                match (inside, ch) {
                    (false, '"') => inside = true,
                    (true, '\\') if !escaped => {
                        escaped = true;
                        continue;
                    }
                    (true, '"') if !escaped => inside = false,
                    (true, c) => out.push(c),
                    _ => {}
                }
                escaped = false;
            }
        }
        out
    }

    /// Every file whose strings the explorer shows: its own, the captions,
    /// the parameters' and elements' units and descriptions, the
    /// standards' messages.
    fn shown_sources() -> Vec<std::path::PathBuf> {
        fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
            for entry in std::fs::read_dir(dir).expect("source dir") {
                let path = entry.expect("entry").path();
                if path.is_dir() {
                    walk(&path, out);
                } else if path.extension().is_some_and(|x| x == "rs") {
                    out.push(path);
                }
            }
        }
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut files = Vec::new();
        for dir in ["app", "hav", "draw/figure", "draw/scene"] {
            walk(&root.join(dir), &mut files);
        }
        for f in [
            "draw/number.rs",
            "physics/params.rs",
            "physics/network/mod.rs",
            "physics/network/glove.rs",
            "physics/iso10819.rs",
            "physics/modal.rs",
        ] {
            files.push(root.join(f));
        }
        assert!(files.iter().all(|f| f.exists()), "a listed file moved");
        files
    }

    #[test]
    fn every_character_the_explorer_shows_has_a_glyph() {
        let fonts = definitions();
        let family = &fonts.families[&FontFamily::Proportional];
        let faces: Vec<(String, FontRef<'_>)> = family
            .iter()
            .map(|name| {
                let data = &fonts.font_data[name];
                let face = FontRef::try_from_slice_and_index(data.bytes(), data.index)
                    .expect("a font egui can read");
                (name.clone(), face)
            })
            .collect();
        let covered = |c: char| faces.iter().any(|(_, f)| f.glyph_id(c).0 != 0);
        let mut missing = std::collections::BTreeSet::new();
        for path in shown_sources() {
            let text = std::fs::read_to_string(&path).expect("source");
            for c in literal_chars(&text) {
                if !c.is_control() && !covered(c) {
                    missing.insert((c, path.file_name().expect("name").to_owned()));
                }
            }
        }
        assert!(missing.is_empty(), "no glyph for {missing:?}");
        // The test can fail: egui's own fonts lack the Fit summary's arrow.
        let egui_only = FontDefinitions::default();
        let first = &egui_only.families[&FontFamily::Proportional][0];
        let data = &egui_only.font_data[first];
        let face = FontRef::try_from_slice_and_index(data.bytes(), data.index).expect("font");
        assert_eq!(face.glyph_id('→').0, 0, "{first} has → after all");
    }
}
