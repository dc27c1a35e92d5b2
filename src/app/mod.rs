//! The desktop explorer (the `handarm` binary, feature `gui`): any model
//! (the seed arm, a built-in network, a model file) edited live, its modes
//! and trajectories animated by the exporter's renderer, and its harmonic
//! response plotted.
//!
//! - [`state`]: the GUI-free state (editing, solving, mode tracking, the
//!   animation clock value, simulation jobs); tested without a window.
//!   [`session`]: a network's solution and session, held by [`state`]
//!   while a network is shown; [`shared`]: what the two share.
//!   [`analyses`]: the GUI-free inputs and evaluation of the exposure tab,
//!   the mode sweep and the Glove tab; [`calibration`]: those of the Fit
//!   panel and the ISO band (the fit on its own thread).
//! - [`ui`] and [`plots`] (every plot tab of the model shown, the mode
//!   sweep included), [`plot_common`] (the egui_plot adapter and the
//!   helpers every plot tab shares): the egui panels; [`hav`]: the
//!   exposure tab; [`fit_panel`]: the ISO band and the Fit tab;
//!   [`glove_panel`]: the Glove tab.
//! - [`view`]: the linkage view, the library's renderer drawing into a
//!   texture egui shows.
//! - [`window`]: the winit/wgpu event loop (and `--screenshot`);
//!   [`export`]: the Save buttons (PNG, SVG, PDF, and a GIF on a thread);
//!   [`frame_log`]: the `--frame-times` log;
//!   [`canvas`]: the window's UI picture, repainted only where egui's
//!   shapes changed.
//! - [`fonts`]: egui's fonts with DejaVu Sans behind them;
//! - [`cli`]: the command line of the binary; [`worker`]: a computation
//!   on its own thread, polled once a frame (simulations, fits, GIFs).
//!
//! Imports run one way: `window` → `canvas`, `frame_log`, `export` → `ui` →
//! `plots`, `plot_common`, `hav`, `fit_panel`, `glove_panel` → `state` →
//! `session` → `shared`, `analyses`, `calibration` → `worker` → the
//! library.

pub mod analyses;
pub mod calibration;
pub mod canvas;
pub mod cli;
pub mod export;
pub mod fit_panel;
pub mod fonts;
pub mod frame_log;
pub mod glove_panel;
pub mod hav;

pub mod plot_common;
pub mod plots;
pub mod session;
pub mod shared;
pub mod state;
pub mod ui;
pub mod view;
pub mod window;
pub mod worker;

#[cfg(test)]
mod session_tests;
#[cfg(test)]
mod tests;
