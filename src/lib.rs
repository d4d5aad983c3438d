//! inbetween: an offline CPU ray tracer for animation sequences.
//!
//! ```text
//! scene.toml ──load──▶ Scene ──at(t)──▶ Frame ──build──▶ Accel ──render──▶ Film ──write──▶ PNG / EXR / movie
//! ```
//!
//! - [`interp`]: the interpolation core: every rotation representation and interpolant of the
//!   classic lecture on orientation interpolation, position curves, keyframe tracks, formulas.
//! - [`geometry`] and [`render`]: shapes (analytic, meshes, the quaternion Julia set), the
//!   two-level BVH, camera, materials, lights, the Whitted integrator, the film.
//! - [`sim`]: rigid bodies, colliders and the bake (physics on its own, beside `interp`).
//! - [`scene`]: the TOML scene file, validated with file positions, and `Scene::at(frame)`.
//! - [`output`]: PNG and EXR with provenance metadata, frame lists and shards.
//! - [`pipeline`]: one frame, one way (evaluate, render, caption, write), for every command.
//! - [`golden`]: image comparison and the golden-image checks, rendering through the pipeline.
//! - [`cli`]: the commands behind the binary.
//!
//! See ARCHITECTURE.md for the layers, the conventions and the decisions behind them.
//!
//! A turntable and a keyed tumble, sampled per frame:
//!
//! ```
//! use glam::{DQuat, DVec3};
//! use inbetween::interp::rotation_curve::{RotationCurve, RotationMode};
//! use inbetween::interp::track::Track;
//!
//! let times = [0.0, 1.0, 2.5];
//! let keys = [
//!     DQuat::IDENTITY,
//!     DQuat::from_axis_angle(DVec3::X, 1.2),
//!     DQuat::from_axis_angle(DVec3::new(0.0, 1.0, 1.0).normalize(), 2.0),
//! ];
//! let curve = RotationCurve::from_quats(RotationMode::Spline, &times, &keys).unwrap();
//! let track = Track::new(&times, curve).unwrap();
//! let fps = 24.0;
//! for frame in 0..=60 {
//!     let q = track.sample(frame as f64 / fps).quat().unwrap();
//!     assert!((q.length() - 1.0).abs() < 1e-12);
//! }
//! // The spline passes through its keys.
//! let at_key = track.sample(1.0).quat().unwrap();
//! assert!(inbetween::interp::rotation::angle_between(at_key, keys[1]) < 1e-12);
//! ```

pub mod cli;
pub mod geometry;
pub mod golden;
pub mod import;
pub mod interp;
pub mod output;
pub mod pipeline;
pub mod render;
pub mod scene;
pub mod sim;
