// Instanced anti-aliased shapes: capsules (thick segments with round caps),
// discs and rotated rounded boxes, each with an optional inner outline.
// Coordinates are target pixels, y down. Colours arrive linear and
// premultiplied; the target is sRGB, so blending happens in linear light.

struct Globals {
    viewport_px: vec2<f32>,
    _pad: vec2<f32>,
};
@group(0) @binding(0) var<uniform> globals: Globals;

// Mirrors `ShapeInstance` in src/draw/render/prepare.rs field by field.
struct Instance {
    @location(0) p0: vec2<f32>,
    @location(1) p1: vec2<f32>,
    @location(2) half_size: vec2<f32>,
    @location(3) radius: f32,
    @location(4) stroke_width: f32,
    @location(5) rotation: vec2<f32>,
    @location(6) kind: u32,
    @location(7) fill: vec4<f32>,
    @location(8) stroke: vec4<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) px: vec2<f32>,
    @location(1) @interpolate(flat) p0: vec2<f32>,
    @location(2) @interpolate(flat) p1: vec2<f32>,
    @location(3) @interpolate(flat) half_size: vec2<f32>,
    @location(4) @interpolate(flat) radius: f32,
    @location(5) @interpolate(flat) stroke_width: f32,
    @location(6) @interpolate(flat) rotation: vec2<f32>,
    @location(7) @interpolate(flat) kind: u32,
    @location(8) @interpolate(flat) fill: vec4<f32>,
    @location(9) @interpolate(flat) stroke: vec4<f32>,
};

const KIND_CAPSULE: u32 = 0u;
const KIND_DISC: u32 = 1u;
const KIND_BOX: u32 = 2u;
// Anti-aliasing margin around every shape, px.
const AA: f32 = 1.5;

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, inst: Instance) -> VsOut {
    let corner = vec2<f32>(f32(vi & 1u), f32((vi >> 1u) & 1u)) * 2.0 - 1.0;
    var px: vec2<f32>;
    if inst.kind == KIND_CAPSULE {
        var dir = inst.p1 - inst.p0;
        let len = length(dir);
        if len < 1e-4 { dir = vec2<f32>(1.0, 0.0); } else { dir = dir / len; }
        let nrm = vec2<f32>(-dir.y, dir.x);
        let ext = inst.radius + AA;
        px = 0.5 * (inst.p0 + inst.p1) + dir * corner.x * (0.5 * len + ext) + nrm * corner.y * ext;
    } else if inst.kind == KIND_DISC {
        px = inst.p0 + corner * (inst.radius + AA);
    } else {
        let c = inst.rotation.x;
        let s = inst.rotation.y;
        let local = corner * (inst.half_size + vec2<f32>(AA));
        px = inst.p0 + vec2<f32>(c * local.x - s * local.y, s * local.x + c * local.y);
    }
    var out: VsOut;
    out.clip = vec4<f32>(px.x / globals.viewport_px.x * 2.0 - 1.0, 1.0 - px.y / globals.viewport_px.y * 2.0, 0.0, 1.0);
    out.px = px;
    out.p0 = inst.p0;
    out.p1 = inst.p1;
    out.half_size = inst.half_size;
    out.radius = inst.radius;
    out.stroke_width = inst.stroke_width;
    out.rotation = inst.rotation;
    out.kind = inst.kind;
    out.fill = inst.fill;
    out.stroke = inst.stroke;
    return out;
}

fn sd_capsule(p: vec2<f32>, a: vec2<f32>, b: vec2<f32>, r: f32) -> f32 {
    let pa = p - a;
    let ba = b - a;
    let h = clamp(dot(pa, ba) / max(dot(ba, ba), 1e-6), 0.0, 1.0);
    return length(pa - ba * h) - r;
}

fn sd_round_box(p: vec2<f32>, half_size: vec2<f32>, r: f32) -> f32 {
    let q = abs(p) - half_size + vec2<f32>(r);
    return length(max(q, vec2<f32>(0.0))) + min(max(q.x, q.y), 0.0) - r;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    var d: f32;
    if in.kind == KIND_CAPSULE {
        d = sd_capsule(in.px, in.p0, in.p1, in.radius);
    } else if in.kind == KIND_DISC {
        d = length(in.px - in.p0) - in.radius;
    } else {
        let rel = in.px - in.p0;
        let c = in.rotation.x;
        let s = in.rotation.y;
        let local = vec2<f32>(c * rel.x + s * rel.y, -s * rel.x + c * rel.y);
        d = sd_round_box(local, in.half_size, in.radius);
    }
    // Coverage of a one-pixel ramp across the edge.
    let cover = clamp(0.5 - d, 0.0, 1.0);
    if cover <= 0.0 {
        discard;
    }
    var inner = cover;
    if in.stroke_width > 0.0 {
        inner = clamp(0.5 - (d + in.stroke_width), 0.0, 1.0);
    }
    return in.fill * inner + in.stroke * (cover - inner);
}
