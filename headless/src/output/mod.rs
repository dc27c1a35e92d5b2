//! Tables, JSON and CSV of the analyses. The JSON shapes are documented in
//! docs/cli.md; field names carry their units.

use anyhow::Result;
use serde::Serialize;

mod frf;
mod modes;
mod simulation;

pub use frf::*;
pub use modes::*;
pub use simulation::*;

/// Writes `value` as compact JSON and a newline (pipe through `jq` to read it).
pub fn write_json(out: &mut Vec<u8>, value: &impl Serialize) -> Result<()> {
    serde_json::to_writer(&mut *out, value)?;
    out.push(b'\n');
    Ok(())
}
