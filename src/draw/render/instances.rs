//! The data the GPU reads: the uniforms and the shape instance, laid out
//! as the shaders declare them. The pipelines describe them to wgpu
//! ([`super::pipelines`]); preparing a scene fills them
//! ([`super::prepare`]).

use bytemuck::{Pod, Zeroable};

/// Uniforms shared by every pipeline. Mirrors `Globals` in the shaders.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(super) struct Globals {
    viewport_px: [f32; 2],
    _pad: [f32; 2],
}

impl Globals {
    /// The uniforms of a target of `viewport_px` pixels.
    pub(super) fn new(viewport_px: [f32; 2]) -> Globals {
        Globals {
            viewport_px,
            _pad: [0.0; 2],
        }
    }
}
const _: () = assert!(std::mem::size_of::<Globals>() == 16);

/// One shape. Mirrors `Instance` in shaders/shapes.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub(super) struct ShapeInstance {
    pub(super) p0: [f32; 2],
    pub(super) p1: [f32; 2],
    pub(super) half_size: [f32; 2],
    pub(super) radius: f32,
    pub(super) stroke_width: f32,
    pub(super) rotation: [f32; 2],
    pub(super) kind: u32,
    pub(super) _pad: u32,
    pub(super) fill: [f32; 4],
    pub(super) stroke: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<ShapeInstance>() == 80);
