//! STUB (lead's local placeholder until helper B's module lands)
#![allow(missing_docs)]
use crate::draw::export::ExportError;
use crate::draw::scene::Scene;
use std::path::Path;
pub fn to_svg(_scene: &Scene, _size_mm: [f64; 2]) -> String {
    String::new()
}
pub fn write_svg(_path: &Path, _scene: &Scene, _size_mm: [f64; 2]) -> Result<(), ExportError> {
    Ok(())
}
