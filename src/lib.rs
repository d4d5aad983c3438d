//! inbetween: an offline CPU ray tracer for animation sequences.
//!
//! ```text
//! scene.toml ──load──▶ Scene ──at(t)──▶ Frame ──build──▶ Accel ──render──▶ Film ──write──▶ PNG / EXR / movie
//! ```
//!
//! This release holds the first layer, the interpolation core ([`interp`]): every rotation
//! representation and interpolant of the classic lecture on orientation interpolation, position
//! curves, keyframe tracks and formulas of time. The command-line front end lives in [`cli`].
//! See ARCHITECTURE.md for the layers, the conventions and the decisions behind them.

pub mod cli;
pub mod interp;
