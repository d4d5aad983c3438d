//! Files of other tools read into plain data (layer 3, beside `scene/` and `output/`): BVH
//! motion capture ([`bvh`]: the parser; [`bvh_pose`]: its channels composed into each joint's
//! local transform). Nothing here knows the scene file: the scene layer turns this data into
//! objects and keyframe tracks (`[[imports]]`, `scene::import`), so `scene/` imports `import/`
//! and never the reverse (ARCHITECTURE.md: Layers).

pub mod bvh;
pub mod bvh_pose;
