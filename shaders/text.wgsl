// Text: one quad per glyph, sampling coverage from the glyph atlas that
// ab_glyph rasterises on the CPU. Quads sit on whole pixels, so nearest
// sampling reproduces the rasterised coverage exactly.

struct Globals {
    viewport_px: vec2<f32>,
    _pad: vec2<f32>,
};
@group(0) @binding(0) var<uniform> globals: Globals;
@group(1) @binding(0) var atlas: texture_2d<f32>;
@group(1) @binding(1) var atlas_sampler: sampler;

// Mirrors `GlyphInstance` in src/draw/render/text.rs.
struct Instance {
    @location(0) rect_px: vec4<f32>,
    @location(1) uv: vec4<f32>,
    @location(2) color: vec4<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) @interpolate(flat) color: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, inst: Instance) -> VsOut {
    let corner = vec2<f32>(f32(vi & 1u), f32((vi >> 1u) & 1u));
    let px = inst.rect_px.xy + corner * inst.rect_px.zw;
    var out: VsOut;
    out.clip = vec4<f32>(px.x / globals.viewport_px.x * 2.0 - 1.0, 1.0 - px.y / globals.viewport_px.y * 2.0, 0.0, 1.0);
    out.uv = mix(inst.uv.xy, inst.uv.zw, corner);
    out.color = inst.color;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let coverage = textureSample(atlas, atlas_sampler, in.uv).r;
    if coverage <= 0.0 {
        discard;
    }
    return in.color * coverage;
}
