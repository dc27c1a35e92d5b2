//! The vector writers: a scene as SVG ([`svg`]: true vector, text as
//! `<text>` in the bundled font's metrics) and as PDF ([`pdf`]: that SVG
//! converted, the font embedded).

pub mod pdf;
pub mod svg;
