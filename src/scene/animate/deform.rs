//! The deformable objects of a frame: each cloth's or rope's mesh refit to its baked
//! particles ([`crate::geometry::mesh::deform`]), and the placement of any object at any time,
//! which a cloth's pins follow during the bake.

use std::sync::Arc;

use glam::DAffine3;

use super::Instant;
use crate::geometry::shape::Shape;
use crate::scene::{FieldPath, Scene, SceneError};

impl Scene {
    /// Fills each cloth's shape slot of `shapes` with its mesh at frame `frame`.
    pub(super) fn deformed_shapes(
        &self,
        frame: u64,
        now: &Instant,
        shapes: &mut [Shape],
    ) -> Result<(), SceneError> {
        for c in &self.cloths {
            let mesh = c.mesh.refit(&c.mesh_vertices(frame)).map_err(|e| {
                self.eval_error(
                    &FieldPath::root().key("objects"),
                    frame,
                    now,
                    format!("cloth: {e}"),
                )
            })?;
            shapes[c.shape] = Shape::Mesh(Arc::new(mesh));
        }
        Ok(())
    }

    /// Object `object`'s `world_from_object` at time `t` (seconds, not necessarily a
    /// frame's): where a cloth's pins are during its bake.
    pub(crate) fn world_at_time(&self, object: usize, t: f64) -> Result<DAffine3, SceneError> {
        let frame_f = t * self.settings.fps;
        let frame = frame_f.max(0.0).floor() as u64;
        let now = self.instant(t, frame_f, frame)?;
        Ok(self.place_all(&now, frame)?[object].world)
    }
}
