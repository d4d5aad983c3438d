//! Rigid bodies and static colliders (`[objects.body]`, `collider = true`, `[simulation]`):
//! checked key by key, turned into the simulation's [`World`] and baked once, at load, from
//! t = 0 to the last frame (ARCHITECTURE.md: Simulation). `Scene::at` then samples the baked
//! tracks, so a frame stays a pure function of its time.
//!
//! A body's `translate` and `rotate` are its state at t = 0 (constants); its frame is the
//! object's own axes, with the origin at the centre of mass (a cone's is a quarter of the way
//! up), so the object's origin rides at a fixed offset from the baked centre of mass. A
//! collider is an object whose placement (and its parents') does not move.

use std::sync::Arc;

use glam::{DAffine3, DMat3, DQuat};

use crate::geometry::mesh::Mesh;

use super::cloth::ClothWorld;
use super::*;
use crate::interp::rotation_curve::Orientation;
use crate::scene::file::{BodyFile, ENGINES, SimulationFile};
use crate::scene::value::AnimatedScalar;
use crate::scene::{BodySpec, ParticleSpec};
use crate::sim::cloth::Obstacle;
use crate::sim::collide::{Collider, CollisionShape};
use crate::sim::inertia::{Solid, mesh_properties, mesh_volume};
use crate::sim::rapier::ContactShape;
#[cfg(feature = "rapier")]
use crate::sim::rapier::RapierError;
use crate::sim::rigid::Integrator;
use crate::sim::world::{Body, MAX_STEP, SimError, TimeFn, World};

/// The step of a `[simulation]` that does not say, s.
pub const DEFAULT_STEP: f64 = 1.0 / 240.0;
/// The gravity of a `[simulation]` that does not say, m/s².
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, -9.81, 0.0];

/// Which engine moves the bodies (`[simulation] engine`, [`ENGINES`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Engine {
    /// Our integrators, each body alone against the static colliders.
    Inbetween,
    /// rapier3d: contacts between bodies too ([`crate::sim::rapier`]).
    #[cfg(feature = "rapier")]
    Rapier,
}

impl Engine {
    /// The engine's name in the scene file.
    fn name(self) -> &'static str {
        match self {
            Engine::Inbetween => ENGINES[0],
            #[cfg(feature = "rapier")]
            Engine::Rapier => ENGINES[1],
        }
    }

    /// Whether rapier moves the bodies (never in a build without the feature).
    fn is_rapier(self) -> bool {
        match self {
            Engine::Inbetween => false,
            #[cfg(feature = "rapier")]
            Engine::Rapier => true,
        }
    }
}

/// The error of `engine = "rapier"` in a build without it.
#[cfg(not(feature = "rapier"))]
const NO_RAPIER: &str = "this build has no rapier engine (cargo feature `rapier`, on by default): \
     build with the default features, or use engine \"inbetween\"";

/// What the objects' shapes are as solids: sizes in object units, before the scale.
fn solid_of(shape: &ShapeFile) -> Option<Solid> {
    Some(match *shape {
        ShapeFile::Sphere { radius } => Solid::Sphere { radius },
        ShapeFile::Box { half_size } => Solid::Box {
            half_extents: DVec3::from_array(half_size),
        },
        ShapeFile::Cylinder {
            radius,
            half_height,
        } => Solid::Cylinder {
            radius,
            half_height,
        },
        ShapeFile::Cone { radius, height } => Solid::Cone { radius, height },
        ShapeFile::Torus {
            major_radius,
            minor_radius,
        } => Solid::Torus {
            major: major_radius,
            minor: minor_radius,
        },
        _ => return None,
    })
}

/// `solid` scaled by `s` (uniform, except a box, which may stretch along its axes).
fn scaled(solid: Solid, s: DVec3) -> Solid {
    match solid {
        Solid::Sphere { radius } => Solid::Sphere {
            radius: radius * s.x,
        },
        Solid::Box { half_extents } => Solid::Box {
            half_extents: half_extents * s,
        },
        Solid::Cylinder {
            radius,
            half_height,
        } => Solid::Cylinder {
            radius: radius * s.x,
            half_height: half_height * s.x,
        },
        Solid::Cone { radius, height } => Solid::Cone {
            radius: radius * s.x,
            height: height * s.x,
        },
        Solid::Torus { major, minor } => Solid::Torus {
            major: major * s.x,
            minor: minor * s.x,
        },
    }
}

/// What a body's animated force and torque are sampled with: the scene's variable names and
/// values, and the frames per second (`frame = t * fps`).
#[derive(Clone, Copy)]
struct Clock<'a> {
    vars: &'a Variables,
    variables: &'a [AnimatedScalar],
    fps: f64,
}

/// A mesh's kept triangles as one surface for its volume integrals, scaled: vertices welded
/// where their positions are equal (an OBJ gives each position/normal/texcoord combination a
/// vertex of its own, which would leave the surface open at every seam).
fn welded(mesh: &Mesh, scale: DVec3) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    let mut vertices = Vec::new();
    let triangles = mesh
        .triangles()
        .iter()
        .map(|t| {
            t.map(|v| {
                let key = [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
                *index.entry(key).or_insert_with(|| {
                    vertices.push(DVec3::new(v.x as f64, v.y as f64, v.z as f64) * scale);
                    (vertices.len() - 1) as u32
                })
            })
        })
        .collect();
    (vertices, triangles)
}

impl Loader<'_> {
    /// The bodies and the particle systems of the scene, baked; sets each body object's `body`
    /// index (and each particle object's `particles`). Nothing to do (and no `[simulation]`
    /// needed) when no object has a body, particles or an emitter, or is a collider.
    pub(super) fn simulation(
        &self,
        file: &SceneFile,
        objects: &mut [ObjectSpec],
        vars: &Variables,
        variables: &[AnimatedScalar],
        settings: &SceneSettings,
        shapes: &[Shape],
    ) -> Result<(Vec<BodySpec>, Vec<ParticleSpec>, ClothWorld)> {
        let root = FieldPath::root();
        let particles = |o: &ObjectFile| matches!(o.shape, Some(ShapeFile::Particles { .. }));
        let cloth = |o: &ObjectFile| {
            matches!(
                o.shape,
                Some(ShapeFile::Cloth { .. } | ShapeFile::Rope { .. })
            )
        };
        let first_use = file.objects.iter().enumerate().find(|(_, o)| {
            o.body.is_some()
                || o.collider == Some(true)
                || particles(o)
                || o.emitter.is_some()
                || cloth(o)
                || o.cloth.is_some()
        });
        let Some(sim) = &file.simulation else {
            if let Some((i, o)) = first_use {
                let key = if o.body.is_some() {
                    "body"
                } else if o.collider == Some(true) {
                    "collider"
                } else if particles(o) || cloth(o) {
                    "shape"
                } else if o.emitter.is_some() {
                    "emitter"
                } else {
                    "cloth"
                };
                let what = if cloth(o) {
                    format!("is a {}", o.shape.as_ref().map_or("cloth", |s| s.kind()))
                } else {
                    format!("has a `{key}`")
                };
                return Err(self.error(
                    &root.key("objects").index(i).key(key),
                    format!(
                        "object \"{}\" {what}, but the scene has no `[simulation]` table \
                         (its step and gravity; `[simulation]` alone takes the defaults)",
                        o.name
                    ),
                ));
            }
            return Ok((Vec::new(), Vec::new(), ClothWorld::default()));
        };
        let sp = root.key("simulation");
        let (mut world, engine) = self.world(sim, &sp, settings)?;
        let clock = Clock {
            vars,
            variables,
            fps: settings.fps,
        };
        // Bodies first, each object marked with its body's index, so that a collider can tell
        // it does not ride on one.
        let mut plans: Vec<(usize, (DVec3, DQuat))> = Vec::new();
        // What each body collides by under rapier (unused by our own engine).
        let mut contact_shapes: Vec<Option<ContactShape>> = Vec::new();
        for (i, o) in file.objects.iter().enumerate() {
            let p = root.key("objects").index(i);
            if let Some(b) = &o.body {
                if o.collider == Some(true) {
                    return Err(self.error(
                        &p.key("collider"),
                        format!(
                            "object \"{}\" is a body and a collider: a collider is static, a \
                             body moves; keep one",
                            o.name
                        ),
                    ));
                }
                let (body, contact, origin_in_body) =
                    self.body(b, o, &objects[i], shapes, clock, engine, &p)?;
                objects[i].body = Some(plans.len());
                plans.push((i, origin_in_body));
                world.bodies.push(body);
                contact_shapes.push(contact);
            }
        }
        let mut collider_objects: Vec<usize> = Vec::new();
        for (i, o) in file.objects.iter().enumerate() {
            if o.collider == Some(true) {
                let p = root.key("objects").index(i);
                world
                    .colliders
                    .push(self.collider(i, o, objects, shapes, &p)?);
                collider_objects.push(i);
            }
        }
        let baked_particles = self.particles(
            file,
            objects,
            settings,
            (world.step, world.gravity, &world.colliders),
        )?;
        let t_end = settings.frames.last as f64 / settings.fps;
        let tracks = match engine {
            Engine::Inbetween => world
                .bake(t_end)
                .map_err(|e| self.sim_error(e, &plans, &sp))?,
            #[cfg(feature = "rapier")]
            Engine::Rapier => crate::sim::rapier::bake(&world, &contact_shapes, t_end)
                .map_err(|e| self.rapier_error(e, &plans, &collider_objects, &sp))?,
        };
        let mut out = Vec::with_capacity(tracks.len());
        for (track, &(i, origin_in_body)) in tracks.into_iter().zip(&plans) {
            let finite = track
                .samples
                .iter()
                .all(|s| s.position.is_finite() && s.orientation.is_finite());
            if !finite {
                return Err(self.error(
                    &root.key("objects").index(i).key("body"),
                    format!(
                        "object \"{}\": its simulated motion is not finite (a `force` or \
                         `torque` that is NaN or infinite at some time?)",
                        file.objects[i].name
                    ),
                ));
            }
            out.push(BodySpec {
                track: Arc::new(track),
                origin_in_body: origin_in_body.0,
                object_from_body: origin_in_body.1,
            });
        }
        // What cloth collides with: the static colliders, and the bodies that have a
        // collision shape as moving obstacles.
        let obstacles = world
            .bodies
            .iter()
            .zip(&out)
            .filter_map(|(b, spec)| {
                b.shape.map(|shape| Obstacle {
                    shape,
                    track: spec.track.clone(),
                })
            })
            .collect();
        let cloth_world = ClothWorld {
            step: world.step,
            gravity: world.gravity,
            colliders: world.colliders,
            obstacles,
        };
        Ok((out, baked_particles, cloth_world))
    }

    /// `[simulation]`: the step (at most a frame), the gravity and the engine.
    fn world(
        &self,
        s: &SimulationFile,
        p: &FieldPath,
        settings: &SceneSettings,
    ) -> Result<(World, Engine)> {
        let step = s.step.unwrap_or(DEFAULT_STEP);
        let frame = 1.0 / settings.fps;
        if !(step > 0.0 && step.is_finite()) {
            return Err(self.error(
                &p.key("step"),
                format!("the step must be a positive number of seconds, found {step}"),
            ));
        }
        if step > frame.min(MAX_STEP) {
            return Err(self.error(
                &p.key("step"),
                format!(
                    "the step {step} s is longer than a frame ({frame} s at {} fps) or than \
                     {MAX_STEP} s: the simulation would skip over frames",
                    settings.fps
                ),
            ));
        }
        let gravity = DVec3::from_array(s.gravity.unwrap_or(DEFAULT_GRAVITY));
        if !gravity.is_finite() {
            return Err(self.error(&p.key("gravity"), "the gravity must be finite"));
        }
        let engine = match s.engine.as_deref() {
            None => Engine::Inbetween,
            Some(name) if name == ENGINES[0] => Engine::Inbetween,
            #[cfg(feature = "rapier")]
            Some(name) if name == ENGINES[1] => Engine::Rapier,
            #[cfg(not(feature = "rapier"))]
            Some(name) if name == ENGINES[1] => {
                return Err(self.error(&p.key("engine"), NO_RAPIER));
            }
            Some(name) => {
                let mut msg = format!("unknown engine \"{name}\"");
                if let Some(d) = did_you_mean(name, ENGINES) {
                    msg.push_str(&format!("; did you mean \"{d}\"?"));
                }
                msg.push_str(&format!(" (expected \"{}\")", ENGINES.join("\", \"")));
                return Err(self.error(&p.key("engine"), msg));
            }
        };
        let mut world = World::new();
        world.step = step;
        world.gravity = gravity;
        Ok((world, engine))
    }

    /// The object's world transform if it, and every parent, is placed by constants.
    pub(super) fn static_world(&self, i: usize, objects: &[ObjectSpec]) -> Option<DAffine3> {
        let o = &objects[i];
        if o.body.is_some() {
            return None;
        }
        let translate = match &o.translate {
            Some(t) => t.as_constant()?,
            None => DVec3::ZERO,
        };
        let scale = match &o.scale {
            Some(s) => s.as_constant()?,
            None => DVec3::ONE,
        };
        let rotation = match &o.rotate {
            RotationSpec::Rotation(r) if r.is_constant() => match r.sample(0.0, 0.0, &[]).ok()? {
                Orientation::Rotation(q) => DMat3::from_quat(q),
                Orientation::Linear(m) => m,
            },
            _ => return None,
        };
        let local =
            DAffine3::from_mat3_translation(rotation * DMat3::from_diagonal(scale), translate);
        match o.parent {
            Some(parent) => Some(self.static_world(parent, objects)? * local),
            None => Some(local),
        }
    }

    /// `collider = true`: a plane, box, sphere or mesh whose placement does not move.
    fn collider(
        &self,
        i: usize,
        o: &ObjectFile,
        objects: &[ObjectSpec],
        shapes: &[Shape],
        p: &FieldPath,
    ) -> Result<Collider> {
        let here =
            |msg: String| self.error(&p.key("collider"), format!("object \"{}\": {msg}", o.name));
        let world = self.static_world(i, objects).ok_or_else(|| {
            here("a collider is static: its translate, rotate and scale (and its parents') must be constants, and it cannot ride on a body".into())
        })?;
        let m = world.matrix3;
        let lengths = DVec3::new(m.x_axis.length(), m.y_axis.length(), m.z_axis.length());
        let orthogonal = m.x_axis.dot(m.y_axis).abs() <= 1e-9 * lengths.x * lengths.y
            && m.y_axis.dot(m.z_axis).abs() <= 1e-9 * lengths.y * lengths.z
            && m.z_axis.dot(m.x_axis).abs() <= 1e-9 * lengths.z * lengths.x;
        let rotation = || {
            let r = DMat3::from_cols(
                m.x_axis / lengths.x,
                m.y_axis / lengths.y,
                m.z_axis / lengths.z,
            );
            DQuat::from_mat3(&r).normalize()
        };
        let collider = match &o.shape {
            Some(ShapeFile::Plane { normal, offset }) => {
                let n = DVec3::from_array(normal.unwrap_or([0.0, 1.0, 0.0])).normalize_or_zero();
                let point = world.transform_point3(n * offset.unwrap_or(0.0));
                let normal = m.inverse().transpose() * n;
                Collider::plane(point, normal)
            }
            Some(ShapeFile::Sphere { radius }) => {
                if !orthogonal
                    || (lengths.x - lengths.y).abs() > 1e-9 * lengths.x
                    || (lengths.x - lengths.z).abs() > 1e-9 * lengths.x
                {
                    return Err(here(
                        "a sphere collider needs a uniform scale (no ellipsoids)".into(),
                    ));
                }
                Ok(Collider::Sphere {
                    centre: world.translation,
                    radius: radius * lengths.x,
                })
            }
            Some(ShapeFile::Box { half_size }) => {
                if !orthogonal {
                    return Err(here(
                        "a box collider must be rotated and scaled along its own axes (no shear)"
                            .into(),
                    ));
                }
                Ok(Collider::Box {
                    centre: world.translation,
                    rotation: rotation(),
                    half_extents: DVec3::from_array(*half_size) * lengths,
                })
            }
            Some(ShapeFile::Mesh { .. }) => {
                let Some(Shape::Mesh(mesh)) = objects[i].shape.map(|s| &shapes[s as usize]) else {
                    unreachable!("a mesh shape is loaded as a mesh")
                };
                let triangles: Vec<[DVec3; 3]> = mesh
                    .triangles()
                    .iter()
                    .map(|t| t.map(|v| world.transform_point3(DVec3::from(glam::Vec3::from(v)))))
                    .collect();
                Collider::mesh(&triangles)
            }
            Some(other) => {
                return Err(here(format!(
                    "a {} cannot be a collider (planes, boxes, spheres and meshes can)",
                    other.kind()
                )));
            }
            None => return Err(here("an empty (no shape) cannot be a collider".into())),
        };
        collider.map_err(|e| here(e.to_string()))
    }

    /// `[objects.body]`: the simulation's body, what it collides by under rapier (`None` under
    /// our engine, and for a body rapier gives no collider), and the object's origin in the
    /// body's frame. Keys the `engine` does not honour are errors.
    #[allow(clippy::too_many_arguments)]
    fn body(
        &self,
        b: &BodyFile,
        o: &ObjectFile,
        spec: &ObjectSpec,
        shapes: &[Shape],
        clock: Clock,
        engine: Engine,
        p: &FieldPath,
    ) -> Result<(Body, Option<ContactShape>, (DVec3, DQuat))> {
        let bp = p.key("body");
        let name = &o.name;
        let err =
            |path: &FieldPath, msg: String| self.error(path, format!("body \"{name}\": {msg}"));
        if o.parent.is_some() {
            return Err(err(
                &p.key("parent"),
                "a body moves in world space: it cannot have a parent (its children ride on it)"
                    .into(),
            ));
        }
        let position = match &spec.translate {
            None => DVec3::ZERO,
            Some(t) => t.as_constant().ok_or_else(|| {
                err(
                    &p.key("translate"),
                    "`translate` is the body's position at t = 0: a constant [x, y, z]".into(),
                )
            })?,
        };
        let orientation = match &spec.rotate {
            RotationSpec::Rotation(r) if r.is_constant() => match r.sample(0.0, 0.0, &[]) {
                Ok(Orientation::Rotation(q)) => q,
                _ => return Err(err(&p.key("rotate"), "`rotate` must be a rotation".into())),
            },
            _ => {
                return Err(err(&p.key("rotate"), "`rotate` is the body's orientation at t = 0: a constant rotation (no track, turn or aim)".into()));
            }
        };
        let scale = match &spec.scale {
            None => DVec3::ONE,
            Some(s) => s.as_constant().ok_or_else(|| {
                err(
                    &p.key("scale"),
                    "a body's `scale` must be a constant".into(),
                )
            })?,
        };
        let uniform = scale.x == scale.y && scale.y == scale.z;
        if !(scale.min_element() > 0.0) {
            return Err(err(
                &p.key("scale"),
                format!("a body's scale must be positive, found {scale}"),
            ));
        }
        let solid = match &o.shape {
            None => None,
            Some(ShapeFile::Box { .. }) => {
                solid_of(o.shape.as_ref().unwrap()).map(|s| scaled(s, scale))
            }
            Some(
                s @ (ShapeFile::Sphere { .. }
                | ShapeFile::Cylinder { .. }
                | ShapeFile::Cone { .. }
                | ShapeFile::Torus { .. }),
            ) => {
                if !uniform {
                    return Err(err(
                        &p.key("scale"),
                        format!(
                            "a {} body needs a uniform scale (only a box may stretch), found {scale}",
                            s.kind()
                        ),
                    ));
                }
                solid_of(s).map(|solid| scaled(solid, scale))
            }
            Some(ShapeFile::Mesh { .. }) => None,
            Some(other) => {
                return Err(err(
                    &p.key("shape"),
                    format!(
                        "a {} cannot be a body (it has no finite volume and mass); planes and disks can be colliders",
                        other.kind()
                    ),
                ));
            }
        };
        // A mesh's surface, welded and scaled, for its volume integrals.
        let mesh = match (&o.shape, spec.shape.map(|k| &shapes[k as usize])) {
            (Some(ShapeFile::Mesh { .. }), Some(Shape::Mesh(m))) => Some(welded(m, scale)),
            _ => None,
        };
        let positive = |key: &str, v: f64| -> Result<f64> {
            if v > 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(err(
                    &bp.key(key),
                    format!("`{key}` must be positive and finite, found {v}"),
                ))
            }
        };
        let mass = match (b.mass, b.density) {
            (Some(_), Some(_)) => {
                return Err(err(
                    &bp.key("density"),
                    "give `mass` or `density`, not both".into(),
                ));
            }
            (Some(m), None) => positive("mass", m)?,
            (None, Some(d)) => {
                let d = positive("density", d)?;
                let volume = match (&solid, &mesh) {
                    (Some(solid), _) => solid.volume(),
                    (None, Some((v, t))) => mesh_volume(v, t),
                    (None, None) => {
                        return Err(err(
                            &bp.key("density"),
                            "an empty has no volume for `density`; give `mass` instead".into(),
                        ));
                    }
                };
                d * volume.map_err(|e| err(&bp.key("density"), e.to_string()))?
            }
            (None, None) => {
                return Err(err(
                    &bp,
                    "a body needs `mass` (kg) or `density` (kg/m³)".into(),
                ));
            }
        };
        // The body frame in object space: the centre of mass (scaled) and, for a mesh, its
        // principal axes (`object_from_body`); a solid's axes are the object's.
        let (mut com, mut axes) = (
            solid.map_or(DVec3::ZERO, |s| s.centre_of_mass()),
            DQuat::IDENTITY,
        );
        let inertia = match b.inertia {
            Some(i) => {
                for (axis, v) in ["x", "y", "z"].iter().zip(i) {
                    if !(v > 0.0 && v.is_finite()) {
                        return Err(err(
                            &bp.key("inertia"),
                            format!(
                                "each principal moment must be positive and finite, found {v} about {axis}"
                            ),
                        ));
                    }
                }
                DVec3::from_array(i)
            }
            None => match (solid, &mesh) {
                (Some(solid), _) => solid
                    .principal_moments(mass)
                    .map_err(|e| err(&bp, e.to_string()))?,
                (None, Some((v, t))) => {
                    let m = mesh_properties(v, t, mass).map_err(|e| {
                        err(&p.key("shape"), format!("the mesh's mass properties: {e}"))
                    })?;
                    com = m.centre_of_mass;
                    axes = m.axes;
                    m.principal
                }
                (None, None) => {
                    return Err(err(
                        &bp,
                        "an empty (no shape) needs `inertia` (its principal moments, kg m²)".into(),
                    ));
                }
            },
        };
        if engine.is_rapier() && b.integrator.is_some() {
            return Err(err(
                &bp.key("integrator"),
                format!(
                    "`integrator` is not honoured by engine \"{}\" (rapier integrates every body \
                     its own way); remove it, or use engine \"inbetween\"",
                    engine.name()
                ),
            ));
        }
        let integrator = match &b.integrator {
            None => Integrator::default(),
            Some(n) => n.parse::<Integrator>().map_err(|e| {
                let mut msg = e.to_string();
                if let Some(d) = did_you_mean(n, Integrator::NAMES) {
                    msg.push_str(&format!("; did you mean \"{d}\"?"));
                }
                err(&bp.key("integrator"), msg)
            })?,
        };
        let vector = |key: &str, v: Option<[f64; 3]>| -> Result<DVec3> {
            let v = DVec3::from_array(v.unwrap_or([0.0; 3]));
            if v.is_finite() {
                Ok(v)
            } else {
                Err(err(&bp.key(key), format!("`{key}` must be finite")))
            }
        };
        // What the body collides by under rapier: its shape in the body frame (the origin at
        // the centre of mass, the axes `axes` in object space).
        let contact = match (solid, &mesh) {
            _ if !engine.is_rapier() => None,
            (Some(Solid::Sphere { radius }), _) => Some(ContactShape::Ball { radius }),
            (Some(Solid::Box { half_extents }), _) => Some(ContactShape::Cuboid { half_extents }),
            (
                Some(Solid::Cylinder {
                    radius,
                    half_height,
                }),
                _,
            ) => Some(ContactShape::Cylinder {
                radius,
                half_height,
                centre: -com,
            }),
            (Some(Solid::Cone { radius, height }), _) => Some(ContactShape::Cone {
                radius,
                half_height: height / 2.0,
                centre: DVec3::new(0.0, height / 2.0, 0.0) - com,
            }),
            (None, Some((vertices, _))) => Some(ContactShape::ConvexHull {
                points: vertices
                    .iter()
                    .map(|&v| axes.inverse() * (v - com))
                    .collect(),
            }),
            // rapier has no torus; an empty has no shape.
            _ => None,
        };
        let collides = if engine.is_rapier() {
            contact.is_some()
        } else {
            matches!(
                o.shape,
                Some(ShapeFile::Sphere { .. } | ShapeFile::Box { .. })
            )
        };
        let colliding = if engine.is_rapier() {
            "under engine \"rapier\", sphere, box, cylinder, cone and mesh bodies collide"
        } else {
            "only sphere and box bodies collide"
        };
        for (key, given) in [
            ("restitution", b.restitution.is_some()),
            ("friction", b.friction.is_some()),
        ] {
            if given && !collides {
                return Err(err(
                    &bp.key(key),
                    format!(
                        "{colliding}, so `{key}` would have no effect on this {}",
                        o.shape.as_ref().map_or("empty", |s| s.kind())
                    ),
                ));
            }
        }
        let coefficient = |key: &str, v: Option<f64>, default: f64, max: f64| -> Result<f64> {
            let v = v.unwrap_or(default);
            if (0.0..=max).contains(&v) {
                Ok(v)
            } else {
                Err(err(
                    &bp.key(key),
                    format!("`{key}` must be from 0 to {max}, found {v}"),
                ))
            }
        };
        let mut body = Body::new(mass, inertia);
        body.shape = match solid {
            Some(Solid::Sphere { radius }) => Some(CollisionShape::Sphere { radius }),
            Some(Solid::Box { half_extents }) => Some(CollisionShape::Box { half_extents }),
            _ => None,
        };
        body.integrator = integrator;
        body.orientation = orientation * axes;
        body.position = position + orientation * com;
        body.velocity = vector("velocity", b.velocity)?;
        body.angular_velocity = vector("angular_velocity_deg", b.angular_velocity_deg)?
            * (std::f64::consts::PI / 180.0);
        body.restitution = coefficient("restitution", b.restitution, body.restitution, 1.0)?;
        body.friction = coefficient("friction", b.friction, body.friction, f64::MAX)?;
        body.linear_drag = coefficient("linear_drag", b.linear_drag, 0.0, f64::MAX)?;
        body.quadratic_drag = coefficient("quadratic_drag", b.quadratic_drag, 0.0, f64::MAX)?;
        body.force = self.time_fn(&b.force, clock, &bp.key("force"), "force", name)?;
        body.torque = self.time_fn(&b.torque, clock, &bp.key("torque"), "torque", name)?;
        // The object's origin and axes in the body frame.
        let object_from_body = axes;
        Ok((body, contact, (-(axes.inverse() * com), object_from_body)))
    }

    /// An animated force or torque as a function of time for the simulation: the value and
    /// the scene's `[variables]` sampled at `t` (NaN where they cannot be: the bake then fails
    /// with a clear error).
    fn time_fn(
        &self,
        v: &Option<VectorFile>,
        clock: Clock,
        path: &FieldPath,
        key: &str,
        name: &str,
    ) -> Result<Option<TimeFn>> {
        let Some(v) = v else {
            return Ok(None);
        };
        let value = self.vec3(v, clock.vars, path, &format!("body \"{name}\", `{key}`"))?;
        if let Some(c) = value.as_constant() {
            return Ok((c != DVec3::ZERO).then(|| Arc::new(move |_t: f64| c) as TimeFn));
        }
        let variables = clock.variables.to_vec();
        let fps = clock.fps;
        Ok(Some(Arc::new(move |t: f64| {
            let frame = t * fps;
            let mut values = [0.0; 16];
            for (slot, var) in values.iter_mut().zip(&variables) {
                match var.sample(t, frame, &[]) {
                    Ok(x) => *slot = x,
                    Err(_) => return DVec3::NAN,
                }
            }
            value
                .sample(t, frame, &values[..variables.len()])
                .unwrap_or(DVec3::NAN)
        })))
    }

    /// A rapier bake's error at the key it is about.
    #[cfg(feature = "rapier")]
    fn rapier_error(
        &self,
        e: RapierError,
        plans: &[(usize, (DVec3, DQuat))],
        colliders: &[usize],
        sp: &FieldPath,
    ) -> SceneError {
        let objects = FieldPath::root().key("objects");
        match e {
            RapierError::Sim(e) => self.sim_error(e, plans, sp),
            RapierError::Shape { index, .. } => match plans.get(index) {
                Some(&(i, _)) => self.error(&objects.index(i).key("shape"), e.to_string()),
                None => self.error(sp, e.to_string()),
            },
            RapierError::Mesh { index, .. } => match colliders.get(index) {
                Some(&i) => self.error(&objects.index(i).key("collider"), e.to_string()),
                None => self.error(sp, e.to_string()),
            },
            RapierError::ShapeCount { .. } => self.error(sp, e.to_string()),
        }
    }

    /// A simulation error at the key it is about.
    fn sim_error(
        &self,
        e: SimError,
        plans: &[(usize, (DVec3, DQuat))],
        sp: &FieldPath,
    ) -> SceneError {
        match &e {
            SimError::Body { index, .. } => match plans.get(*index) {
                Some(&(i, _)) => self.error(
                    &FieldPath::root().key("objects").index(i).key("body"),
                    e.to_string(),
                ),
                None => self.error(sp, e.to_string()),
            },
            SimError::TooManySteps { .. } | SimError::Step(_) | SimError::StepTooLarge(_) => {
                self.error(&sp.key("step"), e.to_string())
            }
            _ => self.error(sp, e.to_string()),
        }
    }
}
