//! Geometry: rays, shapes intersected in object space, instances with affine transforms (and
//! their motion over a shutter interval), and
//! the two-level acceleration structure over them. Nothing here knows about materials, lights
//! or files (ARCHITECTURE.md, layer 1).

pub mod accel;
pub mod gltf;
pub mod instance;
pub mod intersect;
pub mod julia;
pub mod mesh;
pub mod motion;
pub mod ply;
pub mod ray;
pub mod shape;
pub mod shapes;
pub mod spheres;
