//! handarm: vibration of a worker's hand and arm holding a power tool.
//!
//! The folders follow the data flow, which runs one way:
//!
//! - [`physics`]: validated parameters ([`physics::params`]) → the
//!   nonlinear model and its linearisation ([`physics::model`]) → the
//!   analyses: modes ([`physics::modal`]), harmonic response
//!   ([`physics::response`]), simulation ([`physics::simulate`]), mode
//!   sweeps and the linearity check.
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

pub use physics::modal::{DampedMode, Modes, UndampedMode};
pub use physics::model::{Linear, Model};
pub use physics::params::{ParamKey, ParamValues, Params, ParamsError};
