//! The sRGB transfer function of IEC 61966-2-1, the exact piecewise curve, and its inverse.

/// The sRGB transfer function (IEC 61966-2-1): linear light to the encoded value, both nominally
/// in [0, 1]. `12.92 x` up to `x = 0.0031308`, then `1.055 x^(1/2.4) - 0.055`. Values below 0
/// take the linear segment and values above 1 the power segment (no clamping); NaN gives NaN.
///
/// With the standard's constants the segments do not quite meet: at the knee the power segment
/// starts 2.6e-8 below the linear one, so the curve steps down once by that much. That is 1/300
/// of a 16-bit step and never changes an 8- or 16-bit code; the curve is kept exact rather than
/// patched.
#[inline]
pub fn srgb_encode(linear: f32) -> f32 {
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of [`srgb_encode`]: an encoded sRGB value to linear light. `s / 12.92` up to
/// `s = 0.04045`, then `((s + 0.055) / 1.055)^2.4`. No clamping; NaN gives NaN.
#[inline]
pub fn srgb_decode(encoded: f32) -> f32 {
    if encoded <= 0.040_45 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}
