//! STUB (lead's local placeholder until helper B's module lands)
#![allow(missing_docs)]
use crate::draw::export::ExportError;
use crate::draw::scene::Scene;
pub fn to_pdf(_scene: &Scene, _size_mm: [f64; 2]) -> Result<Vec<u8>, ExportError> {
    Ok(Vec::new())
}
pub fn write_pdf(
    _path: &std::path::Path,
    _scene: &Scene,
    _size_mm: [f64; 2],
) -> Result<(), ExportError> {
    Ok(())
}
