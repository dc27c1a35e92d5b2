//! handarm: vibration of a worker's hand and arm holding a power tool.
//!
//! The folders follow the data flow, which runs one way:
//!
//! - [`physics`]: a model ([`physics::network::Network`]: a model file or a
//!   built-in, the seed arm among them) → its linearisation
//!   ([`physics::network::linear`]) → the analyses: modes
//!   ([`physics::modal::network_modes`]), harmonic response
//!   ([`physics::network::response`]), simulation
//!   ([`physics::network::dynamics`]), mode sweeps, the linearity check,
//!   fits and gloves. The seed arm's chain ([`physics::model`],
//!   [`physics::modal::ChainModes`], [`physics::response::ChainResponse`])
//!   is the fast path those analyses take for a model of its topology.
//! - [`hav`]: the standards' exposure arithmetic (ISO 5349, the Wh
//!   weighting, tool presets) and what a tool's vibration does to the arm.
//! - [`draw`]: analyses to pictures: poses ([`draw::scene::animate`]) → scenes of
//!   plain primitives ([`draw::scene`], [`draw::figure::plot`]) → pixels on the GPU
//!   ([`draw::render`]) and files ([`draw::export`], [`draw::export::movie`]).
//!
//! The desktop explorer (`src/app/`, the `handarm` binary) and the
//! command line (`headless/`) call this library. See ARCHITECTURE.md for the
//! whole map.

pub mod draw;
pub mod hav;
pub mod physics;
pub mod runtime_dir;

pub use physics::modal::{DampedMode, Modes, UndampedMode, network_modes};
pub use physics::network::Network;
pub use physics::network::linear::Linear;
pub use physics::params::{ParamKey, ParamValues, Params, ParamsError};
