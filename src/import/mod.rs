//! Files of other tools read into plain data (layer 3, beside `scene/` and `output/`): BVH
//! motion capture ([`bvh`]: the parser; [`bvh_pose`]: its channels composed into each joint's
//! local transform) and glTF 2.0 scenes ([`gltf`]: nodes, meshes' materials, cameras,
//! lights and animation channels, over the reader of `crate::geometry::gltf`). Nothing here knows the scene file: the scene layer turns this data into
//! objects and keyframe tracks (`[[imports]]`, `scene::import`), so `scene/` imports `import/`
//! and never the reverse (ARCHITECTURE.md: Layers).

pub mod bvh;
pub mod bvh_pose;
pub mod gltf;
