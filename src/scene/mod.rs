//! The scene layer: the scene file's description of a moving world (objects, camera, lights,
//! materials and how each of them moves), turned into a plain
//! [`Frame`](crate::render::frame::Frame) per instant through the interpolation core. Every
//! value that can move is an *animated value*: a constant, a keyframe track, or a formula of `t`
//! (DESIGN.md §4).
//!
//! So far this module holds the animated values ([`value`]): their TOML forms, the compilation
//! that validates them into samplers, and the samplers themselves. The schema of the whole file,
//! the loader (which attaches file positions to errors) and `Scene::at(t)` follow.

pub mod value;
