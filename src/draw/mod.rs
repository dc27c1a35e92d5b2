//! From analyses to pictures, grouped by stage.
//!
//! - Scenes and figures (no GPU, no files): what a frame shows ([`shown`]:
//!   a pose of a mode ([`animate`]) or a run, what is behind it, its
//!   caption) becomes a
//!   scene of plain primitives in world units ([`scene`] for the seed
//!   arm's linkage, [`net_scene`] for any network's, [`plot`] for line
//!   plots); [`figure`], [`net_figure`] and [`glove_figure`] build every
//!   figure of a report at its printed size, [`captions`] their captions,
//!   [`table`] the tables, [`number`] the digits; [`font`] holds the text
//!   metrics every backend shares, [`colour`] the sRGB ↔ linear
//!   conversions and blends (the renderer's and the GIF palette's).
//! - GPU rendering: [`render`].
//! - Vector writers: [`vector`] (SVG, PDF).
//! - Files: [`export`] (atomic files, PNG, GIF); [`movie`], the frame loop
//!   of every raster export.

pub mod animate;
pub mod captions;
pub mod colour;
pub mod export;
pub mod figure;
pub mod font;
pub mod glove_figure;
pub mod movie;
pub mod net_figure;
pub mod net_scene;
pub mod number;
pub mod plot;
pub mod render;
pub mod scene;
pub mod shown;
pub mod table;
pub mod vector;
