//! From analyses to pictures: a pose ([`animate`]) becomes a scene of plain
//! primitives in world units ([`scene`] for the linkage, [`plot`] for line
//! plots), which a backend turns into pixels ([`render`], on the GPU) and
//! files ([`export`]: PNG, GIF; [`movie`]: the frame loop of every export).

pub mod animate;
pub mod captions;
pub mod export;
pub mod figure;
pub mod movie;
pub mod plot;
pub mod render;
pub mod scene;
