//! `Scene::at(frame)`: the world at one frame, as plain data (ARCHITECTURE.md: One way through). A pure function of
//! the frame number: it samples every animated value at `t = frame / fps`, resolves the aim
//! constraints and composes the hierarchy — `world = parent's world × translate × rotate ×
//! scale` — in f64, converting to the renderer's f32 only at the end. [`Scene::poses`] gives the
//! same transforms in f64, for `inbetween sample`.
//!
//! `[[ik]]` chains are solved here, per frame and from the rest pose (so a frame never depends
//! on another): the hierarchy is placed, each chain is solved against it, and the hierarchy is
//! placed again with every joint turned by its solution after its own rotation.
//!
//! An aimed object (or camera) takes its origin from the hierarchy and its turning from the aim,
//! in world space ([`super::aim`]): `world = T(parent's world · translate) × R_aim × S(scale)`.
//! `along_path` differentiates the object's own `translate` by central differences (±1 ms,
//! through the parent's linear map); where the motion stops, a one-sided difference over a frame
//! either side is used, and where it does not move at all, the identity.

mod caption;
mod deform;
mod ik;
pub mod motion;

use std::borrow::Cow;

use glam::{DAffine3, DMat3, DQuat, DVec3, Vec3};

use super::aim::aim_rotation;
use super::value::{Animated, AnimatedScalar, AnimatedVec3, Component, ValueError};
use super::{
    AimSpec, CameraSpec, Diagnostic, FieldPath, LightKindSpec, MaterialSpec, ObjectPose,
    OrbitCenter, OrbitSpec, PatternKind, ProjectionSpec, RotationSpec, Scene, SceneError,
};
use crate::geometry::instance::Instance;
use crate::geometry::julia::{Julia, JuliaParams, JuliaSlice};
use crate::geometry::shape::Shape;
use crate::geometry::spheres::SphereSet;
use crate::interp::rotation_curve::Orientation;
use crate::render::camera::{Camera, CameraError, Projection};
use crate::render::frame::{Frame, RenderSettings};
use crate::render::light::Light;
use crate::render::material::{Material, Pattern};

/// The step of the central difference for `along_path`, seconds.
const PATH_STEP: f64 = 1e-3;

/// The most `[variables]` (the expression core's limit, less `t` and `frame`).
const MAX_VARS: usize = super::value::Variables::MAX_EXTRA;

/// The moment a value is sampled at: time, frame number (fractional between frames) and the
/// values of the scene's variables there.
#[derive(Clone, Copy)]
struct Instant {
    t: f64,
    frame: f64,
    vars: [f64; MAX_VARS],
    n: usize,
}

impl Instant {
    fn vars(&self) -> &[f64] {
        &self.vars[..self.n]
    }
}

/// An object's world transform and, when the chain allows, its rotation as a quaternion.
#[derive(Clone, Copy)]
struct Placed {
    world: DAffine3,
    rotation: Option<DQuat>,
}

impl Scene {
    /// The world at frame `frame` (which may lie outside the scene's range: tracks extrapolate).
    ///
    /// # Errors
    ///
    /// [`SceneError::Evaluate`] naming the frame and the value, when a value cannot be sampled
    /// there (a formula that leaves its domain), a material leaves its range, a light or
    /// camera becomes invalid (an up vector parallel to the view), or a transform is not finite.
    pub fn at(&self, frame: u64) -> Result<Frame, SceneError> {
        let s = &self.settings.render;
        self.at_aspect(frame, s.width as f32 / s.height as f32)
    }

    /// [`Scene::at`] for an image of another aspect ratio (width / height) than the scene's
    /// own resolution, as `render --resolution` asks.
    pub fn at_aspect(&self, frame: u64, aspect: f32) -> Result<Frame, SceneError> {
        self.at_shutter(frame, aspect, 0.0)
    }

    /// [`Scene::at_aspect`] with the shutter open for `shutter` of the frame interval (`[0,
    /// 1]`, as [`RenderSettings::shutter`]): the frame at its time `t`, plus the motions over
    /// `[t, t + shutter / fps]` of the instances and the camera that move in it (see
    /// [`motion`]). A closed shutter (0) gives exactly [`Scene::at_aspect`]'s frame.
    ///
    /// # Errors
    ///
    /// Those of [`Scene::at`], at the frame's time or inside the interval.
    pub fn at_shutter(&self, frame: u64, aspect: f32, shutter: f32) -> Result<Frame, SceneError> {
        let now = self.instant_at(frame)?;
        let placed = self.place_all(&now, frame)?;
        let mut instances = Vec::with_capacity(self.objects.len());
        // The object of each instance.
        let mut objects = Vec::with_capacity(self.objects.len());
        for (i, o) in self.objects.iter().enumerate() {
            let Some(shape) = o.shape else { continue };
            if !o.visible {
                continue;
            }
            // Particles live in world space; a frame without any draws nothing.
            let affine = match o.particles {
                Some(k) if self.particles[k].live(frame).is_empty() => continue,
                Some(_) => glam::Affine3A::IDENTITY,
                // Cloth particles live in world space too.
                None if o.cloth.is_some() => glam::Affine3A::IDENTITY,
                None => placed[i].world.as_affine3a(),
            };
            let inst = Instance::new(shape, o.material, affine).map_err(|e| {
                self.eval_error(&o.path, frame, &now, format!("object \"{}\": {e}", o.name))
            })?;
            if !inst.is_degenerate() {
                instances.push(inst);
                objects.push(i);
            }
        }
        let materials = self
            .materials
            .iter()
            .map(|m| self.material_at(m, &now, frame))
            .collect::<Result<Vec<_>, _>>()?;
        let lights = self
            .lights
            .iter()
            .map(|l| {
                let p = &l.path;
                let world = l.parent.map(|i| placed[i].world);
                let at =
                    |v: &AnimatedVec3, f: &str| self.sample(v, &now, frame, &p.key(f), "light");
                let light = match &l.kind {
                    LightKindSpec::Point {
                        position,
                        intensity,
                    } => Light::Point {
                        position: to_vec3(place_point(world, at(position, "position")?)),
                        intensity: to_vec3(at(intensity, "intensity")?),
                    },
                    LightKindSpec::Directional {
                        direction,
                        irradiance,
                    } => Light::Directional {
                        direction: to_vec3(at(direction, "direction")?),
                        irradiance: to_vec3(at(irradiance, "irradiance")?),
                    },
                    LightKindSpec::Sphere {
                        position,
                        radius,
                        intensity,
                    } => Light::Sphere {
                        center: to_vec3(place_point(world, at(position, "position")?)),
                        radius: self.sample(radius, &now, frame, &p.key("radius"), "light")? as f32,
                        intensity: to_vec3(at(intensity, "intensity")?),
                    },
                };
                light
                    .validated()
                    .map_err(|e| self.eval_error(p, frame, &now, format!("light: {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let camera = self.camera_at(&placed, &now, frame, aspect)?;
        let background = self.sample(
            &self.background,
            &now,
            frame,
            &FieldPath::root().key("render").key("background"),
            "background",
        )?;
        let ambient = self.sample(
            &self.ambient,
            &now,
            frame,
            &FieldPath::root().key("render").key("ambient"),
            "ambient",
        )?;
        for (v, name) in [(background, "background"), (ambient, "ambient")] {
            if v.min_element() < 0.0 {
                return Err(self.eval_error(
                    &FieldPath::root().key("render").key(name),
                    frame,
                    &now,
                    format!("`{name}` must not be negative, found {v}"),
                ));
            }
        }
        let mut world = Frame {
            instances,
            materials,
            lights,
            camera,
            background: to_vec3(background),
            ambient: to_vec3(ambient),
            motions: Vec::new(),
            camera_motion: None,
        };
        if shutter > 0.0 {
            self.add_motion(frame, aspect, f64::from(shutter), &objects, &mut world)?;
        }
        Ok(world)
    }

    /// The shapes of frame `frame`, for a picture `height` pixels high seen by `camera` (the
    /// frame's own, from [`Scene::at`]): the loaded shapes, with each Julia set rebuilt with its
    /// parameters at that frame and its surface distance set to half a pixel's footprint, and
    /// each particle system's live particles built into one sphere set (its BLAS).
    /// Borrowed when nothing moves (no Julia set, no particles): no copy per frame.
    pub fn shapes_at(
        &self,
        frame: u64,
        camera: &Camera,
        height: u32,
    ) -> Result<Cow<'_, [Shape]>, SceneError> {
        let pixel_angle = match camera.projection() {
            Projection::Perspective { fov_y_deg } => {
                2.0 * (0.5 * fov_y_deg.to_radians()).tan() / height.max(1) as f32
            }
            // Parallel rays: a pixel's footprint does not grow; the threshold alone applies.
            Projection::Orthographic { .. } => 0.0,
        };
        self.shapes_with_pixel_angle(frame, pixel_angle)
    }

    /// [`Scene::shapes_at`] with the angular size of a pixel given.
    pub(crate) fn shapes_with_pixel_angle(
        &self,
        frame: u64,
        pixel_angle: f32,
    ) -> Result<Cow<'_, [Shape]>, SceneError> {
        if self.julia.is_empty() && self.particles.is_empty() && self.cloths.is_empty() {
            return Ok(Cow::Borrowed(&self.shapes));
        }
        let now = self.instant_at(frame)?;
        let mut shapes = self.shapes.clone();
        self.deformed_shapes(frame, &now, &mut shapes)?;
        for ps in &self.particles {
            let live = ps.live(frame);
            if live.is_empty() {
                continue; // `Scene::at` leaves the object out of this frame
            }
            let spheres = live
                .iter()
                .map(|c| glam::Vec4::new(c[0], c[1], c[2], ps.radius))
                .collect();
            let set = SphereSet::new(spheres).map_err(|e| {
                self.eval_error(
                    &FieldPath::root().key("objects"),
                    frame,
                    &now,
                    format!("particles: {e}"),
                )
            })?;
            shapes[ps.shape] = Shape::Spheres(std::sync::Arc::new(set));
        }
        for j in &self.julia {
            let c = self.sample(&j.c, &now, frame, &j.path.key("c_wxyz"), "julia `c_wxyz`")?;
            let sp = j.path.key("slice");
            let w0 = self.sample(&j.w0, &now, frame, &sp.key("w0"), "julia slice `w0`")?;
            let rotation = |r: &super::value::AnimatedRotation,
                            field: &str|
             -> Result<glam::Quat, SceneError> {
                let what = format!("julia slice `{field}`");
                match r
                    .sample(now.t, now.frame, now.vars())
                    .map_err(|e| self.value_error(&sp.key(field), frame, &now, &what, e))?
                {
                    Orientation::Rotation(q) => Ok(q.as_quat().normalize()),
                    Orientation::Linear(_) => Err(self.eval_error(
                        &sp.key(field),
                        frame,
                        &now,
                        format!("{what} must be a rotation: a matrix-lerp track is not one between its keys"),
                    )),
                }
            };
            let params = JuliaParams {
                c: [c.x as f32, c.y as f32, c.z as f32, c.w as f32],
                iterations: j.iterations,
                threshold: j.threshold,
                pixel_angle,
                slice: JuliaSlice {
                    w0: w0 as f32,
                    left: rotation(&j.left, "left")?,
                    right: rotation(&j.right, "right")?,
                },
            };
            let julia = Julia::new(params)
                .map_err(|e| self.eval_error(&j.path, frame, &now, e.to_string()))?;
            shapes[j.shape] = Shape::Julia(julia);
        }
        Ok(Cow::Owned(shapes))
    }

    /// How frame `frame` is rendered with the scene's own `[render]` settings.
    pub fn render_settings(&self, frame: u64) -> RenderSettings {
        RenderSettings {
            frame: frame as i64,
            ..self.settings.render
        }
    }

    /// Every object's `world_from_object` at frame `frame`, in f64 and file order, with its
    /// rotation where it is one (see [`ObjectPose::rotation`]).
    pub fn poses(&self, frame: u64) -> Result<Vec<ObjectPose>, SceneError> {
        let now = self.instant_at(frame)?;
        let placed = self.place_all(&now, frame)?;
        Ok(self
            .objects
            .iter()
            .zip(placed)
            .map(|(o, p)| ObjectPose {
                name: o.name.clone(),
                world_from_object: p.world,
                rotation: rotation_of(&p.world.matrix3, p.rotation),
            })
            .collect())
    }

    // ---- sampling ----

    /// The instant of frame `frame`: at [`Scene::time_of`]`(frame)` seconds, with the variables
    /// sampled there.
    fn instant_at(&self, frame: u64) -> Result<Instant, SceneError> {
        self.instant(self.time_of(frame), frame as f64, frame)
    }

    fn instant(&self, t: f64, frame_f: f64, frame: u64) -> Result<Instant, SceneError> {
        let mut now = Instant {
            t,
            frame: frame_f,
            vars: [0.0; MAX_VARS],
            n: self.variables.len(),
        };
        for (i, v) in self.variables.iter().enumerate() {
            let name = &self.vars.extra()[i];
            now.vars[i] = v.sample(t, frame_f, &[]).map_err(|e| {
                self.eval_error(
                    &FieldPath::root().key("variables").key(name),
                    frame,
                    &now,
                    format!("variable `{name}`: {e}"),
                )
            })?;
        }
        Ok(now)
    }

    fn eval_error(
        &self,
        path: &FieldPath,
        frame: u64,
        now: &Instant,
        message: String,
    ) -> SceneError {
        SceneError::Evaluate(Box::new(Diagnostic::new(
            &self.file,
            &self.text,
            super::diagnostic::locate(&self.text, path),
            format!("at frame {frame} (t = {} s): {message}", now.t),
        )))
    }

    fn value_error(
        &self,
        path: &FieldPath,
        frame: u64,
        now: &Instant,
        what: &str,
        e: ValueError,
    ) -> SceneError {
        self.eval_error(path, frame, now, format!("{what}: {e}"))
    }

    /// The value of `v` at `now`; an error names the frame and points at `path`.
    fn sample<V: Component>(
        &self,
        v: &Animated<V>,
        now: &Instant,
        frame: u64,
        path: &FieldPath,
        what: &str,
    ) -> Result<V, SceneError> {
        v.sample(now.t, now.frame, now.vars())
            .map_err(|e| self.value_error(path, frame, now, what, e))
    }

    // ---- the hierarchy ----

    fn place_all(&self, now: &Instant, frame: u64) -> Result<Vec<Placed>, SceneError> {
        if self.ik.is_empty() {
            return self.place_pass(now, frame, &[]);
        }
        Ok(self.place_with_ik(now, frame)?.0)
    }

    /// Every object in evaluation order, joint `i` turned by `turns[i]` after its own rotation
    /// (`turns` empty: none).
    fn place_pass(
        &self,
        now: &Instant,
        frame: u64,
        turns: &[Option<DQuat>],
    ) -> Result<Vec<Placed>, SceneError> {
        let mut placed = vec![
            Placed {
                world: DAffine3::IDENTITY,
                rotation: Some(DQuat::IDENTITY),
            };
            self.objects.len()
        ];
        for &i in &self.order {
            let turn = turns.get(i).copied().flatten();
            placed[i] = self.place(i, &placed, now, frame, turn)?;
        }
        Ok(placed)
    }

    /// Object `i`, whose parent and aim target are already in `placed`.
    fn place(
        &self,
        i: usize,
        placed: &[Placed],
        now: &Instant,
        frame: u64,
        turn: Option<DQuat>,
    ) -> Result<Placed, SceneError> {
        let o = &self.objects[i];
        let what = format!("object \"{}\"", o.name);
        let parent = o.parent.map(|p| placed[p]).unwrap_or(Placed {
            world: DAffine3::IDENTITY,
            rotation: Some(DQuat::IDENTITY),
        });
        let translate = match &o.translate {
            Some(t) => self.sample(t, now, frame, &o.path.key("translate"), &what)?,
            None => DVec3::ZERO,
        };
        let scale = match &o.scale {
            Some(s) => self.sample(s, now, frame, &o.path.key("scale"), &what)?,
            None => DVec3::ONE,
        };
        let s = DMat3::from_diagonal(scale);
        if let Some(b) = o.body {
            // A body: its baked centre of mass and orientation (world space, no parent).
            let body = &self.bodies[b];
            let (com, q) = body.track.sample(now.t);
            // world_from_object = world_from_body · body_from_object (then the scale).
            let world_from_object = q * body.object_from_body.inverse();
            let world = DAffine3::from_mat3_translation(
                DMat3::from_quat(world_from_object) * s,
                com + q * body.origin_in_body,
            );
            return Ok(Placed {
                world,
                rotation: Some(world_from_object),
            });
        }
        let placed = match &o.rotate {
            RotationSpec::Rotation(r) => {
                let mut orientation = r
                    .sample(now.t, now.frame, now.vars())
                    .map_err(|e| self.value_error(&o.path.key("rotate"), frame, now, &what, e))?;
                // An IK joint's solved turn comes after its own (rest) rotation.
                if let Some(d) = turn {
                    orientation = match orientation {
                        Orientation::Rotation(q) => Orientation::Rotation(q * d),
                        Orientation::Linear(m) => Orientation::Linear(m * DMat3::from_quat(d)),
                    };
                }
                let local = DAffine3::from_mat3_translation(orientation.matrix() * s, translate);
                let world = parent.world * local;
                // The quaternion passes through a parent whose linear part is a rotation times
                // a uniform scale; anything else is read back from the matrix.
                let rotation = match (parent.rotation, orientation) {
                    (Some(qp), Orientation::Rotation(q))
                        if uniform_scale(&parent.world.matrix3) =>
                    {
                        Some(qp * q)
                    }
                    _ => None,
                };
                Placed { world, rotation }
            }
            RotationSpec::Aim { target, up, path } => {
                let origin = parent.world.transform_point3(translate);
                let up = self.sample(up, now, frame, &path.key("up"), &what)?;
                let forward = match target {
                    AimSpec::Point(p) => {
                        self.sample(p, now, frame, &path.key("look_at"), &what)? - origin
                    }
                    AimSpec::Object(j) => placed[*j].world.translation - origin,
                    AimSpec::AlongPath => {
                        let translate = o.translate.as_ref().expect("checked when loading");
                        parent.world.matrix3
                            * self.velocity(
                                translate,
                                now,
                                frame,
                                &o.path.key("translate"),
                                &what,
                            )?
                    }
                };
                let q = aim_rotation(forward, up);
                Placed {
                    world: DAffine3::from_mat3_translation(DMat3::from_quat(q) * s, origin),
                    rotation: Some(q),
                }
            }
        };
        if !(placed.world.matrix3.is_finite() && placed.world.translation.is_finite()) {
            return Err(self.eval_error(
                &o.path,
                frame,
                now,
                format!("{what}: its world transform is not finite"),
            ));
        }
        Ok(placed)
    }

    /// The derivative of `v` at `now`, by central differences; at a standstill, one-sided
    /// differences over a frame either side; zero when it does not move there at all.
    fn velocity(
        &self,
        v: &AnimatedVec3,
        now: &Instant,
        frame: u64,
        path: &FieldPath,
        what: &str,
    ) -> Result<DVec3, SceneError> {
        let fps = self.settings.fps;
        let at = |dt: f64| -> Result<DVec3, SceneError> {
            let t = now.t + dt;
            let then = self.instant(t, t * fps, frame)?;
            self.sample(v, &then, frame, path, what)
        };
        let central = (at(PATH_STEP)? - at(-PATH_STEP)?) / (2.0 * PATH_STEP);
        if central.length_squared() > 1e-18 {
            return Ok(central);
        }
        let here = self.sample(v, now, frame, path, what)?;
        let ahead = at(1.0 / fps)? - here;
        if ahead.length_squared() > 1e-18 {
            return Ok(ahead);
        }
        Ok(here - at(-1.0 / fps)?)
    }

    fn camera_at(
        &self,
        placed: &[Placed],
        now: &Instant,
        frame: u64,
        aspect: f32,
    ) -> Result<Camera, SceneError> {
        let c = &self.camera;
        let p = FieldPath::root().key("camera");
        let what = "camera";
        let parent = c
            .parent
            .map(|i| placed[i].world)
            .unwrap_or(DAffine3::IDENTITY);
        let position = parent.transform_point3(self.sample(
            &c.position,
            now,
            frame,
            &p.key("position"),
            what,
        )?);
        let up = self.sample(&c.up, now, frame, &p.key("up"), what)?;
        let (position, forward, up) = match &c.orbit {
            Some(o) => {
                let (position, forward) = self.orbit_at(o, placed, now, frame)?;
                (position, forward, up)
            }
            None => {
                let (forward, turned_up) =
                    self.aim_camera(c, parent, position, placed, now, frame)?;
                (position, forward, turned_up.unwrap_or(up))
            }
        };
        let projection = match &c.projection {
            ProjectionSpec::Perspective { fov_deg } => Projection::Perspective {
                fov_y_deg: self.sample(fov_deg, now, frame, &p.key("fov_deg"), what)? as f32,
            },
            ProjectionSpec::Orthographic { height } => Projection::Orthographic {
                height: self.sample(height, now, frame, &p.key("orthographic_height"), what)?
                    as f32,
            },
        };
        let target = position + forward;
        let camera = Camera::look_at(
            to_vec3(position),
            to_vec3(target),
            to_vec3(up),
            projection,
            aspect,
        )
        .map_err(|e| {
            // Point at the value to change where there is one.
            let at = match e {
                CameraError::UpParallelToView => p.key("up"),
                CameraError::BadFieldOfView(_) => p.key("fov_deg"),
                CameraError::BadHeight(_) => p.key("orthographic_height"),
                _ => p.clone(),
            };
            self.eval_error(&at, frame, now, format!("camera: {e}"))
        })?;
        if c.aperture.is_none() && c.focus_distance.is_none() {
            return Ok(camera);
        }
        let aperture = match &c.aperture {
            Some(a) => self.sample(a, now, frame, &p.key("aperture"), what)?,
            None => 0.0,
        };
        let focus = match &c.focus_distance {
            Some(f) => self.sample(f, now, frame, &p.key("focus_distance"), what)?,
            None => forward.length(),
        };
        camera
            .with_lens(aperture as f32, focus as f32)
            .map_err(|e| self.eval_error(&p, frame, now, format!("camera: {e}")))
    }

    /// Where a camera that is not on an orbit looks: its forward direction, and the up vector
    /// its rotation turns (`None` for an aim, which keeps the camera's own `up`).
    fn aim_camera(
        &self,
        c: &CameraSpec,
        parent: DAffine3,
        position: DVec3,
        placed: &[Placed],
        now: &Instant,
        frame: u64,
    ) -> Result<(DVec3, Option<DVec3>), SceneError> {
        let p = FieldPath::root().key("camera");
        let what = "camera";
        Ok(match &c.rotate {
            RotationSpec::Aim { target, .. } => {
                let forward = match target {
                    AimSpec::Point(v) => {
                        self.sample(v, now, frame, &p.key("look_at"), what)? - position
                    }
                    AimSpec::Object(j) => placed[*j].world.translation - position,
                    AimSpec::AlongPath => {
                        parent.matrix3
                            * self.velocity(&c.position, now, frame, &p.key("position"), what)?
                    }
                };
                (forward, None)
            }
            RotationSpec::Rotation(r) => {
                let m = parent.matrix3
                    * r.sample(now.t, now.frame, now.vars())
                        .map_err(|e| self.value_error(&p.key("rotate"), frame, now, what, e))?
                        .matrix();
                (m * DVec3::NEG_Z, Some(m * DVec3::Y))
            }
        })
    }

    /// An orbiting camera's position and forward direction at `frame` (see
    /// [`crate::scene::file::OrbitFile`]): the angle goes by the frame's place in the scene's
    /// range, so one turn over the range ends one frame before it would repeat the first.
    fn orbit_at(
        &self,
        o: &OrbitSpec,
        placed: &[Placed],
        now: &Instant,
        frame: u64,
    ) -> Result<(DVec3, DVec3), SceneError> {
        let p = FieldPath::root().key("camera").key("orbit");
        let what = "camera orbit";
        let center = match &o.center {
            OrbitCenter::Point(v) => self.sample(v, now, frame, &p.key("center"), what)?,
            OrbitCenter::Object(j) => placed[*j].world.translation,
        };
        let radius = self.sample(&o.radius, now, frame, &p.key("radius"), what)?;
        if !(radius > 0.0) {
            return Err(self.eval_error(
                &p.key("radius"),
                frame,
                now,
                format!("the orbit's radius must be positive, found {radius}"),
            ));
        }
        let elevation = self.sample(&o.elevation_deg, now, frame, &p.key("elevation_deg"), what)?;
        if !(elevation > -90.0 && elevation < 90.0) {
            return Err(self.eval_error(
                &p.key("elevation_deg"),
                frame,
                now,
                format!(
                    "the orbit's elevation must be strictly between -90 and 90 degrees, \
                     found {elevation}"
                ),
            ));
        }
        let range = self.settings.frames;
        let count = (range.last - range.first + 1) as f64;
        let turn = (now.frame - range.first as f64) / count;
        let azimuth = (o.start_deg + 360.0 * o.turns * turn).to_radians();
        let elevation = elevation.to_radians();
        let offset = DVec3::new(
            elevation.cos() * azimuth.sin(),
            elevation.sin(),
            elevation.cos() * azimuth.cos(),
        ) * radius;
        Ok((center + offset, -offset))
    }

    fn material_at(
        &self,
        m: &MaterialSpec,
        now: &Instant,
        frame: u64,
    ) -> Result<Material, SceneError> {
        let p = &m.path;
        let what = format!("material \"{}\"", m.name);
        let v =
            |a: &AnimatedVec3, f: &str| self.sample(a, now, frame, &p.key(f), &what).map(to_vec3);
        let s = |a: &AnimatedScalar, f: &str| {
            self.sample(a, now, frame, &p.key(f), &what)
                .map(|x| x as f32)
        };
        let material = m.assemble(v, s)?;
        material
            .validate()
            .map_err(|e| self.eval_error(p, frame, now, format!("{what}: {e}")))?;
        Ok(material)
    }
}

impl MaterialSpec {
    /// The material, when none of its values moves.
    pub(crate) fn constant_material(&self) -> Option<Material> {
        self.assemble(
            |a: &AnimatedVec3, _| a.as_constant().map(to_vec3).ok_or(()),
            |a: &AnimatedScalar, _| a.as_constant().map(|x| x as f32).ok_or(()),
        )
        .ok()
    }

    /// The material whose colours `v` and numbers `s` give (each told the field it is for).
    fn assemble<E>(
        &self,
        v: impl Fn(&AnimatedVec3, &'static str) -> Result<Vec3, E>,
        s: impl Fn(&AnimatedScalar, &'static str) -> Result<f32, E>,
    ) -> Result<Material, E> {
        let pattern = match &self.pattern {
            None => Pattern::None,
            Some(p) => {
                let (scale, other) = (s(&p.scale, "pattern")?, v(&p.other, "pattern")?);
                match p.kind {
                    PatternKind::Checker { space } => Pattern::Checker {
                        scale,
                        other,
                        space,
                    },
                    PatternKind::Stripes { space, axis } => Pattern::Stripes {
                        scale,
                        other,
                        axis,
                        space,
                    },
                    PatternKind::Grid { ref width } => Pattern::Grid {
                        scale,
                        width: s(width, "pattern")?,
                        other,
                    },
                }
            }
        };
        Ok(Material {
            albedo: v(&self.albedo, "albedo")?,
            pattern,
            specular: s(&self.specular, "specular")?,
            shininess: s(&self.shininess, "shininess")?,
            mirror: s(&self.mirror, "mirror")?,
            mirror_tint: v(&self.mirror_tint, "mirror_tint")?,
            transmission: s(&self.transmission, "transmission")?,
            ior: s(&self.ior, "ior")?,
            emission: v(&self.emission, "emission")?,
        })
    }
}

fn place_point(world: Option<DAffine3>, p: DVec3) -> DVec3 {
    world.map_or(p, |w| w.transform_point3(p))
}

fn to_vec3(v: DVec3) -> Vec3 {
    v.as_vec3()
}

/// Whether `m`'s columns are orthogonal and of one length (a rotation times a uniform scale,
/// possibly with a reflection).
fn uniform_scale(m: &DMat3) -> bool {
    let (x, y, z) = (m.x_axis, m.y_axis, m.z_axis);
    let l = x
        .length_squared()
        .max(y.length_squared())
        .max(z.length_squared());
    let tol = 1e-12 * l;
    (x.dot(y)).abs() <= tol
        && (y.dot(z)).abs() <= tol
        && (x.dot(z)).abs() <= tol
        && (x.length_squared() - l).abs() <= tol * 1e3
        && (y.length_squared() - l).abs() <= tol * 1e3
        && (z.length_squared() - l).abs() <= tol * 1e3
}

/// The rotation of `m` when `m` is a rotation times a positive scale along the axes (orthogonal
/// columns, positive determinant): `chain` (the composed quaternion, sign included) when it is
/// known, else (a uniform scale only) the quaternion of the normalized columns. `None` for
/// shear, reflection, or a matrix-lerp between its keys.
fn rotation_of(m: &DMat3, chain: Option<DQuat>) -> Option<DQuat> {
    let (x, y, z) = (m.x_axis, m.y_axis, m.z_axis);
    let (lx, ly, lz) = (x.length(), y.length(), z.length());
    if !(lx > 0.0 && ly > 0.0 && lz > 0.0 && m.is_finite()) {
        return None;
    }
    let (ux, uy, uz) = (x / lx, y / ly, z / lz);
    let tol = 1e-9;
    if ux.dot(uy).abs() > tol || uy.dot(uz).abs() > tol || ux.dot(uz).abs() > tol {
        return None;
    }
    // Without the chain's quaternion (a matrix-lerp track somewhere), only a rotation times a
    // uniform scale counts: entry-wise lerp between two rotations is not one between its keys.
    let uniform = (lx - ly).abs() <= tol * lx && (lx - lz).abs() <= tol * lx;
    if chain.is_none() && !uniform {
        return None;
    }
    let r = DMat3::from_cols(ux, uy, uz);
    if r.determinant() <= 0.0 {
        return None;
    }
    if let Some(q) = chain {
        // The chain's quaternion, unless rounding let it drift from the matrix.
        if (DMat3::from_quat(q) - r)
            .to_cols_array()
            .iter()
            .all(|d| d.abs() < 1e-9)
        {
            return Some(q);
        }
    }
    Some(crate::interp::rotation::quat_from_mat(&r).normalize())
}
