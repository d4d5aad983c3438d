//! `Scene::captions_at`: the scene's captions at one frame, filled in and placed on the picture.

use glam::Vec3A;

use super::{Instant, Scene};
use crate::output::caption::Caption;
use crate::render::camera::Camera;
use crate::scene::SceneError;
use crate::scene::caption::CaptionPlace;
use crate::scene::diagnostic::FieldPath;

impl Scene {
    /// How many `[[captions]]` the scene has.
    pub fn caption_count(&self) -> usize {
        self.captions.len()
    }

    /// The captions shown at frame `frame`, seen by `camera` (the frame's, from
    /// [`Scene::at_aspect`]): the text with the frame's numbers, and the place on the picture as
    /// fractions of its width and height. A caption outside its `frames`, or under an object
    /// that is behind the camera, is left out.
    ///
    /// # Errors
    ///
    /// [`SceneError::Evaluate`] when a caption's `offset`, or a variable its text shows, cannot
    /// be sampled at the frame.
    pub fn captions_at(&self, frame: u64, camera: &Camera) -> Result<Vec<Caption>, SceneError> {
        if self.captions.is_empty() {
            return Ok(Vec::new());
        }
        let now: Instant = self.instant_at(frame)?;
        let (placed, chains) = if self.ik.is_empty() {
            (self.place_all(&now, frame)?, Vec::new())
        } else {
            self.place_with_ik(&now, frame)?
        };
        let bodies: Vec<_> = self.bodies.iter().map(|b| b.readout(now.t)).collect();
        let mut out = Vec::with_capacity(self.captions.len());
        for (i, c) in self.captions.iter().enumerate() {
            if let Some([first, last]) = c.frames
                && (frame < first || frame > last)
            {
                continue;
            }
            let at = match &c.place {
                CaptionPlace::At(at) => *at,
                CaptionPlace::Object { object, offset } => {
                    let p = FieldPath::root().key("captions").index(i).key("offset");
                    let offset = self.sample(offset, &now, frame, &p, "caption")?;
                    let world = placed[*object].world.translation + offset;
                    let point = Vec3A::new(world.x as f32, world.y as f32, world.z as f32);
                    match camera.project(point) {
                        Some(ndc) => ((ndc.x + 1.0) / 2.0, (1.0 - ndc.y) / 2.0),
                        None => continue,
                    }
                }
            };
            out.push(Caption {
                text: c
                    .template
                    .fill_with_chains(frame, now.t, now.vars(), &bodies, &chains),
                at,
                anchor: c.anchor,
                size: c.size,
                color: c.color,
                outline: c.outline,
            });
        }
        Ok(out)
    }
}
