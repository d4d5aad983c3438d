//! Rendering: camera, sampler, materials, lights, the frame description, the integrator and the
//! film (ARCHITECTURE.md, layer 2). It reads a frame and writes a film; it never reads files.

pub mod camera;
pub mod differential;
pub mod dims;
pub mod film;
pub mod frame;
pub mod integrator;
pub mod light;
pub mod material;
pub mod pattern_filter;
pub mod renderer;
pub mod sampler;

#[cfg(test)]
mod packet_tests;
