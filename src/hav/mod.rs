//! Hand-arm vibration exposure: the standards' arithmetic (ISO 5349-1/-2,
//! the Wh weighting of ISO 8041-1), tool presets, and what a tool's
//! vibration does to the linearised arm.

pub mod exposure;
pub mod iso10068;
pub mod tools;
pub mod weighting;
