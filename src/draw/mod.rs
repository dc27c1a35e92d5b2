//! From analyses to pictures, grouped by stage.
//!
//! - Scenes ([`scene`], no GPU, no files): what a frame shows
//!   ([`scene::shown`]: a pose of a mode ([`scene::animate`]) or a run,
//!   what is behind it, its caption) becomes a scene of plain primitives
//!   in world units ([`scene`] for the seed arm's linkage, [`scene::layout`]
//!   for any network's).
//! - Figures ([`figure`], no GPU, no files): every figure of a report at
//!   its printed size (the seed arm's, [`figure::model`] a network's,
//!   [`figure::glove`] a glove's), from line plots ([`figure::plot`]), with
//!   their captions ([`figure::captions`]) and tables ([`figure::table`]).
//! - GPU rendering: [`render`].
//! - Vector writers: [`vector`] (SVG, PDF).
//! - Files: [`export`] (atomic files, PNG, GIF, and [`export::movie`], the
//!   frame loop of every raster export).
//! - Shared by every stage: [`number`] (the one number formatter),
//!   [`font`] (the text metrics every backend shares), [`colour`] (the
//!   sRGB ↔ linear conversions and blends of the renderer and the GIF
//!   palette).

pub mod colour;
pub mod export;
pub mod figure;
pub mod font;
pub mod number;
pub mod render;
pub mod scene;
pub mod vector;
