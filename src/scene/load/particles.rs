//! Particle systems (`shape = { particles = { count, radius, seed } }` with an
//! `[objects.emitter]`): checked key by key, turned into the simulation's [`Emitter`] and baked
//! once, at load, against the `[simulation]`'s gravity and colliders (ARCHITECTURE.md:
//! Simulation). The bake keeps the live particles' world-space centres at every frame of the
//! scene's range; [`Scene::shapes_at`](crate::scene::Scene::shapes_at) builds one sphere set of
//! them per frame.
//!
//! The emitter object's placement (constants, as a collider's) places the birth region and the
//! velocity cone; the particles themselves live in world space, so the object's instance is
//! drawn at the identity and its scale does not change their radius.

use std::sync::Arc;

use glam::DAffine3;

use super::*;
use crate::output::sequence::frame_time;
use crate::scene::ParticleSpec;
use crate::scene::file::{EmitterFile, EmitterShapeFile};
use crate::sim::collide::Collider;
use crate::sim::particles::{Birth, Emitter, MAX_PARTICLES, ParticleError, Region, bake};

/// The restitution of an emitter that does not say.
pub const DEFAULT_PARTICLE_RESTITUTION: f64 = 0.5;
/// The friction of an emitter that does not say.
pub const DEFAULT_PARTICLE_FRICTION: f64 = 0.5;

impl Loader<'_> {
    /// Every particle system of the scene, baked with `step`, `gravity` and `colliders`; sets
    /// each particle object's `particles` index.
    pub(super) fn particles(
        &self,
        file: &SceneFile,
        objects: &mut [ObjectSpec],
        settings: &SceneSettings,
        world: (f64, DVec3, &[Collider]),
    ) -> Result<Vec<ParticleSpec>> {
        let root = FieldPath::root();
        let mut out = Vec::new();
        for (i, o) in file.objects.iter().enumerate() {
            let p = root.key("objects").index(i);
            let particles = match &o.shape {
                Some(ShapeFile::Particles {
                    count,
                    radius,
                    seed,
                }) => Some((*count, *radius, seed.unwrap_or(0))),
                _ => None,
            };
            let (shape, emitter) = match (particles, &o.emitter) {
                (None, None) => continue,
                (None, Some(_)) => {
                    return Err(self.error(
                        &p.key("emitter"),
                        format!(
                            "object \"{}\" has an `emitter`, but its shape is not \
                             `particles` (shape = {{ particles = {{ count, radius }} }})",
                            o.name
                        ),
                    ));
                }
                (Some(_), None) => {
                    return Err(self.error(
                        &p.key("shape"),
                        format!(
                            "object \"{}\" is a particle system without an `[objects.emitter]` \
                             (where, when and how fast its particles are born)",
                            o.name
                        ),
                    ));
                }
                (Some(s), Some(e)) => (s, e),
            };
            let emitter = self.emitter(i, o, shape, emitter, objects, &p)?;
            let first = settings.frames.first;
            let times: Vec<f64> = (first..=settings.frames.last)
                .map(|f| frame_time(f, settings.fps))
                .collect();
            let (step, gravity, colliders) = world;
            let baked = bake(&emitter, step, gravity, colliders, &times)
                .map_err(|e| self.particle_error(e, &p))?;
            objects[i].particles = Some(out.len());
            out.push(ParticleSpec {
                shape: objects[i].shape.expect("a particles object has a shape") as usize,
                radius: emitter.radius as f32,
                first_frame: first,
                bake: Arc::new(baked),
            });
        }
        Ok(out)
    }

    /// The emitter of object `i`: its file keys with their defaults, placed by the object.
    fn emitter(
        &self,
        i: usize,
        o: &ObjectFile,
        (count, radius, seed): (u64, f64, u64),
        e: &EmitterFile,
        objects: &[ObjectSpec],
        p: &FieldPath,
    ) -> Result<Emitter> {
        let ep = p.key("emitter");
        let sp = p.key("shape").key("particles");
        let name = &o.name;
        let err = |path: &FieldPath, msg: String| {
            self.error(path, format!("particles \"{name}\": {msg}"))
        };
        if count == 0 || count > MAX_PARTICLES as u64 {
            return Err(err(
                &sp.key("count"),
                format!("`count` must be from 1 to {MAX_PARTICLES}, found {count}"),
            ));
        }
        if o.body.is_some() || o.collider == Some(true) {
            let key = if o.body.is_some() { "body" } else { "collider" };
            return Err(err(
                &p.key(key),
                format!("a particle system cannot be a `{key}`"),
            ));
        }
        let world_from_emitter: DAffine3 = self.static_world(i, objects).ok_or_else(|| {
            err(
                &p.key("translate"),
                "an emitter is static: its translate, rotate and scale (and its parents') must be \
                 constants"
                    .into(),
            )
        })?;
        let birth = match (e.rate, e.burst) {
            (Some(_), Some(_)) => {
                return Err(err(
                    &ep.key("burst"),
                    "give `rate` or `burst`, not both".into(),
                ));
            }
            (Some(r), None) => Birth::Rate(r),
            (None, Some(true)) => Birth::Burst,
            (None, Some(false)) | (None, None) => {
                return Err(err(
                    &ep,
                    "an emitter needs `rate` (particles per second) or `burst = true` (all at \
                     t = 0)"
                        .into(),
                ));
            }
        };
        let region = match &e.shape {
            None | Some(EmitterShapeFile::Point {}) => Region::Point,
            Some(EmitterShapeFile::Disc { radius }) => Region::Disc { radius: *radius },
            Some(EmitterShapeFile::Box { half_size }) => Region::Box {
                half_size: DVec3::from_array(*half_size),
            },
        };
        let emitter = Emitter {
            count: count as u32,
            radius,
            seed,
            birth,
            lifetime: e.lifetime.unwrap_or(f64::INFINITY),
            region,
            world_from_emitter,
            direction: DVec3::from_array(e.direction.unwrap_or([0.0, 1.0, 0.0])),
            spread: e.spread_deg.unwrap_or(0.0).to_radians(),
            speed: e.speed.unwrap_or([1.0, 1.0]),
            drag: e.drag.unwrap_or(0.0),
            restitution: e.restitution.unwrap_or(DEFAULT_PARTICLE_RESTITUTION),
            friction: e.friction.unwrap_or(DEFAULT_PARTICLE_FRICTION),
        };
        emitter.validate().map_err(|e| self.particle_error(e, p))?;
        Ok(emitter)
    }

    /// A particle error at the key it is about.
    fn particle_error(&self, e: ParticleError, p: &FieldPath) -> SceneError {
        let path = match e.field() {
            Some(f @ ("count" | "radius")) => p.key("shape").key("particles").key(f),
            Some(f) => p.key("emitter").key(f),
            None => match e {
                ParticleError::Step(_) => FieldPath::root().key("simulation").key("step"),
                _ => p.key("shape").key("particles").key("count"),
            },
        };
        self.error(&path, format!("particles: {e}"))
    }
}
