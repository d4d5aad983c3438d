//! The interpolation core: every way the lecture interpolates an orientation or a position.
//!
//! f64 throughout; the renderer converts to f32 when it builds a frame. This module depends on
//! glam and the expression crate only, and knows nothing of scenes, files or rendering.

pub mod euler;
pub mod expr;
pub mod key_times;
pub mod minimal_acceleration;
pub mod named;
pub mod quat;
pub mod reparam;
pub mod rotation;
pub mod rotation_curve;
pub mod rotation_spline;
pub mod track;
pub mod vector;
