//! Colour conversions on the CPU that the renderer and the GIF palette
//! share.
//!
//! Scene colours are straight (not premultiplied) sRGB. The shaders take
//! them linear and premultiplied, blend in linear light, and the sRGB target
//! stores the result encoded again; anything that predicts the renderer's
//! pixels on the CPU (the GIF palette's anti-aliasing ramps) goes through
//! these same functions.

use crate::draw::scene::Rgba;

/// An sRGB-encoded component (0..=1) in linear light (the sRGB EOTF).
pub fn linear_from_srgb(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A linear component (0..=1, clamped) sRGB-encoded, as an sRGB target
/// stores it.
pub fn srgb_from_linear(l: f32) -> f32 {
    let l = l.clamp(0.0, 1.0);
    if l <= 0.0031308 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// A component 0..=1 as a byte, rounded.
pub fn to_u8(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// A straight sRGB colour as the shaders take it: linear, premultiplied.
pub fn premultiplied_linear(c: Rgba) -> [f32; 4] {
    let a = c[3].clamp(0.0, 1.0);
    [
        linear_from_srgb(c[0]) * a,
        linear_from_srgb(c[1]) * a,
        linear_from_srgb(c[2]) * a,
        a,
    ]
}

/// What the renderer stores for `fill` drawn with coverage `alpha` over an
/// opaque `background`: premultiplied linear source over destination
/// (`PREMULTIPLIED_ALPHA_BLENDING`), encoded to sRGB bytes.
pub fn blend_over(fill: Rgba, alpha: f32, background: Rgba) -> [u8; 3] {
    let src = premultiplied_linear([fill[0], fill[1], fill[2], fill[3] * alpha]);
    let dst = premultiplied_linear(background);
    std::array::from_fn(|i| to_u8(srgb_from_linear(src[i] + dst[i] * (1.0 - src[3]))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_inverts_decode_on_every_byte() {
        for i in 0..=255u8 {
            let c = i as f32 / 255.0;
            assert_eq!(to_u8(srgb_from_linear(linear_from_srgb(c))), i);
        }
    }

    #[test]
    fn a_half_blend_is_brighter_than_the_byte_average() {
        // Black over white at half coverage: linear 0.5 is sRGB 188, not 128.
        let grey = blend_over([0.0, 0.0, 0.0, 1.0], 0.5, [1.0; 4]);
        assert_eq!(grey, [188; 3]);
        assert_eq!(
            blend_over([0.2, 0.4, 0.6, 1.0], 1.0, [1.0; 4]),
            [51, 102, 153]
        );
        assert_eq!(blend_over([0.2, 0.4, 0.6, 1.0], 0.0, [1.0; 4]), [255; 3]);
    }
}
