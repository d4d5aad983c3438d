//! Animated values (DESIGN.md §4): every value of a scene that can move is a constant, a
//! keyframe track, or a formula of `t`. One mechanism serves transforms, the camera, lights,
//! material colours and the Julia set's parameters.
//!
//! Two halves:
//! - the **file types** ([`ScalarFile`], [`VectorFile`], [`RotationFile`], in [`mod@file`]) are
//!   what serde reads from the TOML text, as written: numbers, degrees, names as strings;
//! - their `compile` methods validate them (names, key times, component counts, finite numbers,
//!   rotation matrices, formulas) into **samplers** ([`AnimatedScalar`], [`AnimatedVec3`],
//!   [`AnimatedVec4`], [`AnimatedRotation`]) whose `sample(t, frame, vars)` costs nothing for a
//!   constant, one binary search for a track (through [`crate::interp::track::Track`]) and one
//!   evaluation for a formula, and allocates nothing.
//!
//! The TOML forms:
//!
//! ```toml
//! # scalars
//! specular = 0.3
//! specular = "0.3 + 0.2 * sin(t)"
//! specular = { interpolate = "linear", easing = "in-out", extrapolate = "ping-pong",
//!              constant_speed = false, keys = [ { t = 0, value = 0 }, { t = 2, value = 1 } ] }
//! # vectors (3 or 4 components, as the use requires)
//! translate = [0.0, 1.0, 0.0]
//! translate = "[0, abs(sin(6*t + 0.3)) * exp(-0.4*t), 0]"
//! translate = { interpolate = "hermite", keys = [
//!     { t = 0.0, value = [0, 0, 0], out_tangent = [1, 0, 0] },
//!     { t = 1.0, value = [1, 0, 0], in_tangent = [0, 1, 0] } ] }   # bezier: handle_in, handle_out
//! # rotations
//! rotate = { euler_deg = [10.0, 20.0, 30.0], order = "zyx" }
//! rotate = { axis_deg = [0.0, 1.0, 0.0], angle_deg = 45.0 }
//! rotate = { quat_wxyz = [1.0, 0.0, 0.0, 0.0] }
//! rotate = { matrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]] }
//! rotate = { interpolate = "slerp", order = "XYZ", keys = [
//!     { t = 0.0, quat_wxyz = [1, 0, 0, 0] },
//!     { t = 1.0, axis_deg = [1, 0, 0], angle_deg = 90.0 },
//!     { t = 2.0, euler_deg = [0, 90, 0], order = "ZYX" },
//!     { t = 3.0, matrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]] } ] }
//! rotate = { axis_deg = [0.0, 1.0, 0.0], angle_deg = "90 * t" }     # a turn: 720 is two turns
//! rotate = { look_at = [0, 1, 0], up = [0, 1, 0] }                  # aims, resolved by the scene
//! rotate = { look_at_object = "ball" }
//! rotate = { along_path = true }
//! ```
//!
//! (Inline tables over several lines are TOML 1.1, which the `toml` crate reads.)
//!
//! What compiling checks, each error naming the key (index) and the field where it is one
//! ([`ValueError::key_index`], [`ValueError::fields`]): mode, easing, extrapolation and Euler
//! order names (listing the valid ones); key times finite, within ±[`MAX_KEY_TIME`], strictly
//! increasing and at least [`MIN_KEY_SPACING`] apart; every number finite; component counts;
//! axes and quaternions non-zero (both are normalized); matrices 3x3 and rotations, except in a
//! `matrix-lerp` track; formulas that parse and name only known variables; Hermite keys with
//! tangents; no field the mode would ignore (`in_tangent` on a `linear` track, `handle_in` on a
//! `hermite` one); not both `easing` and `constant_speed` (constant speed undoes the easing);
//! and that the curve is finite on every segment (keys that are degenerate for a mode are an
//! error now, not a NaN at some frame). The form of a rotation table (which keys go together)
//! is checked when reading it, so that the TOML error points at the table.
//!
//! Formulas see `t` (seconds) and `frame`, then the caller's own variables ([`Variables`]), whose
//! values `sample` takes in the same order. A formula that gives NaN or an infinity is an error
//! naming the time ([`ValueError::NonFiniteSample`]), never a NaN in a frame.
//!
//! A scalar and a vector compile the same way: `ScalarFile::compile(&vars)` gives an
//! [`AnimatedScalar`], `VectorFile::compile::<DVec3>(&vars)` an [`AnimatedVec3`].
//!
//! ```
//! use glam::DVec3;
//! use inbetween::scene::value::{AnimatedVec3, Variables, VectorFile};
//!
//! #[derive(serde::Deserialize)]
//! struct Object {
//!     translate: VectorFile,
//! }
//! let o: Object = toml::from_str(r#"translate = "[0, abs(sin(6*t + 0.3)) * exp(-0.4*t), 0]""#)
//!     .unwrap();
//! let translate: AnimatedVec3 = o.translate.compile(&Variables::default()).unwrap();
//! let p = translate.sample(0.5, 12.0, &[]).unwrap();
//! assert_eq!(p, DVec3::new(0.0, (3.0f64 + 0.3).sin().abs() * (-0.2f64).exp(), 0.0));
//! ```

mod animated;
mod compile;
mod error;
pub mod file;

pub use animated::{
    Aim, AimTarget, Animated, AnimatedRotation, AnimatedScalar, AnimatedVec3, AnimatedVec4,
    CompiledRotation, Component,
};
pub use compile::{MAX_KEY_TIME, MIN_KEY_SPACING};
pub use error::ValueError;
pub use file::{
    AimFile, AimTargetFile, KeyFile, OrientationFile, RotationFile, RotationKeyFile,
    RotationTrackFile, ScalarFile, TrackFile, VectorFile,
};

use crate::interp::expr::{Formula, FormulaError, MAX_VARIABLES};

/// The variable names formulas may use: `t` (seconds) and `frame`, then the caller's own (for
/// example the scene's `[variables]` table), whose values [`Animated::sample`] takes in this
/// order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Variables {
    /// `t`, `frame`, then the extra names.
    names: Vec<String>,
}

impl Variables {
    /// The time in seconds.
    pub const TIME: &'static str = "t";
    /// The frame number (`t * fps`, fractional between frames).
    pub const FRAME: &'static str = "frame";
    /// The most extra names (the expression core takes 16 variables, two of which are built in).
    pub const MAX_EXTRA: usize = MAX_VARIABLES - 2;

    /// `t`, `frame` and `extra`. The extra names must be identifiers (ASCII letters, digits,
    /// `_`), neither built in (`t`, `frame`) nor the name of a function or constant (`sin`,
    /// `pi`, ...), each given once, at most [`Variables::MAX_EXTRA`].
    pub fn new<S: AsRef<str>>(extra: &[S]) -> Result<Self, ValueError> {
        for name in extra {
            let name = name.as_ref();
            if name == Self::TIME || name == Self::FRAME {
                return Err(ValueError::Variables(FormulaError::InvalidVariable {
                    name: name.to_owned(),
                    reason: "it is built in (`t` is the time in seconds, `frame` the frame number)",
                }));
            }
        }
        let mut names = vec![Self::TIME.to_owned(), Self::FRAME.to_owned()];
        names.extend(extra.iter().map(|s| s.as_ref().to_owned()));
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        Formula::parse("0", &refs).map_err(ValueError::Variables)?;
        Ok(Self { names })
    }

    /// The extra names, in the order `sample` takes their values.
    pub fn extra(&self) -> &[String] {
        &self.names[2..]
    }

    /// Every name: `t`, `frame`, then the extra ones.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    fn name_refs(&self) -> Vec<&str> {
        self.names.iter().map(String::as_str).collect()
    }
}

impl Default for Variables {
    /// `t` and `frame` only.
    fn default() -> Self {
        Self {
            names: vec![Self::TIME.to_owned(), Self::FRAME.to_owned()],
        }
    }
}

#[cfg(test)]
mod tests;
