//! Cloths and ropes (`shape = { cloth = { size, resolution, pinned } }`,
//! `shape = { rope = { length, segments, span, radius, pinned } }`, with an optional
//! `[objects.cloth]`): checked key by key, turned into the simulation's [`Cloth`] and baked
//! once, at load, among the `[simulation]`'s gravity, static colliders and bodies
//! (ARCHITECTURE.md: Simulation). The bake keeps the particles' world positions at every frame
//! of the scene's range; [`Scene::shapes_at`](crate::scene::Scene::shapes_at) refits one mesh of
//! them per frame.
//!
//! The object's `world_from_object` at t = 0 places the sheet (or the rope); its pins then keep
//! their place in the object's frame as it moves (an animated parent, or the object's own
//! animated `translate` and `rotate`), sampled through the scene itself: the bake runs after
//! the rest of the scene is built, so a pin may ride on a baked rigid body too. The particles
//! live in world space, so the object's instance is drawn at the identity.

use std::str::FromStr;
use std::sync::Arc;

use glam::{DAffine3, DVec3};

use super::*;
use crate::geometry::mesh::deform::Deformable;
use crate::geometry::mesh::tube;
use crate::interp::expr::VectorFormula;
use crate::output::sequence::frame_time;
use crate::scene::ClothSpec;
use crate::scene::file::ClothFile;
use crate::sim::cloth::bake::{Schedule, bake};
use crate::sim::cloth::step::Surroundings;
use crate::sim::cloth::{
    Cloth, ClothError, ClothIntegrator, Obstacle, PIN_NAMES, ROPE_PIN_NAMES, Stiffness, Wind,
    grid_pin,
};
use crate::sim::collide::Collider;

/// What the cloths of a scene are baked among (after the bodies): the `[simulation]`'s step
/// and gravity, the static colliders and the bodies as moving obstacles.
#[derive(Debug, Clone, Default)]
pub(super) struct ClothWorld {
    pub step: f64,
    pub gravity: DVec3,
    pub colliders: Vec<Collider>,
    pub obstacles: Vec<Obstacle>,
}

/// The defaults of `[objects.cloth]` (and of the rope's tube).
pub struct ClothDefaults;

impl ClothDefaults {
    pub const MASS_PER_AREA: f64 = 0.2;
    pub const MASS_PER_LENGTH: f64 = 0.1;
    pub const STRETCH: f64 = 1000.0;
    pub const SHEAR: f64 = 500.0;
    /// A cloth's; a rope's default is 0 (no bend springs).
    pub const BEND: f64 = 10.0;
    pub const DAMPING: f64 = 0.001;
    pub const AIR_DAMPING: f64 = 0.1;
    pub const THICKNESS: f64 = 0.01;
    pub const FRICTION: f64 = 0.3;
    pub const WIND_DRAG: f64 = 1.0;
    pub const ROPE_RADIUS: f64 = 0.01;
}

/// What a wind formula may use.
const WIND_VARIABLES: [&str; 4] = ["t", "x", "y", "z"];

impl Loader<'_> {
    /// Bakes every cloth and rope of `scene` (built but for them) among `world`, sets each such
    /// object's `cloth` index and records the symplectic integrator's substeps in the notes.
    pub(super) fn cloths(
        &self,
        file: &SceneFile,
        scene: &mut Scene,
        world: &ClothWorld,
    ) -> Result<()> {
        let root = FieldPath::root();
        let base = Arc::new(scene.clone());
        for (i, o) in file.objects.iter().enumerate() {
            let p = root.key("objects").index(i);
            let shape = match &o.shape {
                Some(s @ (ShapeFile::Cloth { .. } | ShapeFile::Rope { .. })) => s,
                _ => {
                    if o.cloth.is_some() {
                        return Err(self.error(
                            &p.key("cloth"),
                            format!(
                                "object \"{}\" has an `[objects.cloth]`, but its shape is not \
                                 `cloth` or `rope`",
                                o.name
                            ),
                        ));
                    }
                    continue;
                }
            };
            let kind = shape.kind();
            for (key, used) in [
                ("body", o.body.is_some()),
                ("collider", o.collider == Some(true)),
                ("emitter", o.emitter.is_some()),
            ] {
                if used {
                    return Err(self.error(
                        &p.key(key),
                        format!("object \"{}\": a {kind} cannot have a `{key}`", o.name),
                    ));
                }
            }
            let spec = self.cloth(i, o, shape, &p, &base, world, scene)?;
            scene.objects[i].cloth = Some(scene.cloths.len());
            scene.cloths.push(spec);
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn cloth(
        &self,
        i: usize,
        o: &ObjectFile,
        shape: &ShapeFile,
        p: &FieldPath,
        base: &Arc<Scene>,
        world: &ClothWorld,
        scene: &mut Scene,
    ) -> Result<ClothSpec> {
        let c = o.cloth.clone().unwrap_or_default();
        let cp = p.key("cloth");
        let kind = shape.kind();
        let sp = p.key("shape").key(kind);
        let name = &o.name;
        let err =
            |path: &FieldPath, msg: String| self.error(path, format!("{kind} \"{name}\": {msg}"));
        let world_from_object = base.world_at_time(i, 0.0)?;
        let map = |e: ClothError| self.cloth_error(e, kind, name, p, &c);
        let (mut cloth, tube_radius) = match shape {
            ShapeFile::Cloth {
                size,
                resolution,
                pinned,
            } => {
                if c.mass_per_length.is_some() {
                    return Err(err(
                        &cp.key("mass_per_length"),
                        "a cloth takes `mass_per_area` (kg/m²), not `mass_per_length`".into(),
                    ));
                }
                let stiffness = Stiffness {
                    stretch: c.stretch.unwrap_or(ClothDefaults::STRETCH),
                    shear: c.shear.unwrap_or(ClothDefaults::SHEAR),
                    bend: c.bend.unwrap_or(ClothDefaults::BEND),
                };
                let mut cloth = Cloth::grid(
                    *size,
                    *resolution,
                    c.mass_per_area.unwrap_or(ClothDefaults::MASS_PER_AREA),
                    stiffness,
                    world_from_object,
                )
                .map_err(map)?;
                cloth.pins =
                    self.grid_pins(pinned.as_deref(), *resolution, &sp.key("pinned"), &err)?;
                (cloth, None)
            }
            ShapeFile::Rope {
                length,
                segments,
                span,
                radius,
                pinned,
            } => {
                for (key, used) in [
                    ("mass_per_area", c.mass_per_area.is_some()),
                    ("shear", c.shear.is_some()),
                ] {
                    if used {
                        return Err(err(
                            &cp.key(key),
                            format!(
                                "a rope has no `{key}` (it takes `mass_per_length`, `stretch` and `bend`)"
                            ),
                        ));
                    }
                }
                let radius = radius.unwrap_or(ClothDefaults::ROPE_RADIUS);
                if !(radius > 0.0 && radius.is_finite()) {
                    return Err(err(
                        &sp.key("radius"),
                        format!("`radius` must be positive, got {radius}"),
                    ));
                }
                let stiffness = Stiffness {
                    stretch: c.stretch.unwrap_or(ClothDefaults::STRETCH),
                    shear: 0.0,
                    bend: c.bend.unwrap_or(0.0),
                };
                let mut cloth = Cloth::rope(
                    *length,
                    *segments,
                    *span,
                    c.mass_per_length.unwrap_or(ClothDefaults::MASS_PER_LENGTH),
                    stiffness,
                    world_from_object,
                )
                .map_err(map)?;
                cloth.pins =
                    self.rope_pins(pinned.as_deref(), *segments, &sp.key("pinned"), &err)?;
                (cloth, Some(radius as f32))
            }
            _ => unreachable!("only cloths and ropes come here"),
        };
        cloth.integrator = match &c.integrator {
            None => ClothIntegrator::default(),
            Some(n) => ClothIntegrator::from_str(n).map_err(|e| {
                let mut msg = e.to_string();
                if let Some(d) = did_you_mean(n, ClothIntegrator::NAMES) {
                    msg.push_str(&format!("; did you mean \"{d}\"?"));
                }
                err(&cp.key("integrator"), msg)
            })?,
        };
        cloth.substeps = c.substeps;
        cloth.damping = c.damping.unwrap_or(ClothDefaults::DAMPING);
        cloth.air_damping = c.air_damping.unwrap_or(ClothDefaults::AIR_DAMPING);
        cloth.thickness = c.thickness.unwrap_or(ClothDefaults::THICKNESS);
        cloth.friction = c.friction.unwrap_or(ClothDefaults::FRICTION);
        cloth.wind = match &c.wind {
            None => {
                if c.wind_drag.is_some() {
                    return Err(err(
                        &cp.key("wind_drag"),
                        "`wind_drag` without a `wind`".into(),
                    ));
                }
                None
            }
            Some(w) => Some(Wind {
                velocity: self.wind(w, &cp.key("wind"), &err)?,
                drag: c.wind_drag.unwrap_or(ClothDefaults::WIND_DRAG),
            }),
        };
        // Pins ride on the object's frame when it moves.
        if !cloth.pins.is_empty() && self.static_world(i, &scene.objects).is_none() {
            let placed = base.clone();
            cloth.anchor = Some(Arc::new(move |t| {
                placed
                    .world_at_time(i, t)
                    .unwrap_or(DAffine3::from_translation(DVec3::NAN))
            }));
        }
        cloth.validate().map_err(map)?;
        let settings = &scene.settings;
        let schedule = Schedule {
            step: world.step,
            interval: frame_time(1, settings.fps),
            first: settings.frames.first,
            count: (settings.frames.last - settings.frames.first + 1) as usize,
        };
        let around = Surroundings {
            gravity: world.gravity,
            colliders: &world.colliders,
            obstacles: &world.obstacles,
        };
        let baked = bake(&cloth, around, schedule).map_err(map)?;
        if baked.max_cg_iterations >= crate::sim::cloth::MAX_CG_ITERATIONS {
            scene.notes.push(format!(
                "{kind} \"{name}\": the implicit step's conjugate gradient stopped at its limit of \
                 {} iterations short of its tolerance {:.0e} (worst relative residual {:.1e}): \
                 the bake is less accurate than asked; fewer particles or softer springs converge",
                crate::sim::cloth::MAX_CG_ITERATIONS,
                crate::sim::cloth::CG_TOLERANCE,
                baked.max_cg_residual
            ));
        }
        if cloth.integrator == ClothIntegrator::SymplecticEuler {
            scene.notes.push(format!(
                "{kind} \"{name}\": symplectic Euler takes {} substeps of {:.3e} s per step of \
                 {:.3e} s (its stability limit 2/ω_max, with damping, is {:.3e} s)",
                baked.substeps,
                baked.step / baked.substeps as f64,
                baked.step,
                crate::sim::cloth::step::symplectic_limit(&cloth)
            ));
        }
        let (rest, indices) = match tube_radius {
            None => (
                cloth.positions.iter().map(|v| v.as_vec3()).collect(),
                cloth.triangles.clone(),
            ),
            Some(r) => (
                tube::vertices(&cloth.positions, r),
                tube::indices(cloth.positions.len()),
            ),
        };
        let mesh =
            Deformable::new(&rest, indices).map_err(|e| err(&p.key("shape"), e.to_string()))?;
        Ok(ClothSpec {
            shape: scene.objects[i].shape.expect("a cloth object has a shape") as usize,
            first_frame: settings.frames.first,
            bake: Arc::new(baked),
            mesh: Arc::new(mesh),
            tube: tube_radius,
        })
    }

    /// A sheet's `pinned`: names of corners and edges, or `[i, j]` grid indices.
    fn grid_pins(
        &self,
        pinned: Option<&[toml::Value]>,
        [nx, ny]: [u32; 2],
        p: &FieldPath,
        err: &dyn Fn(&FieldPath, String) -> SceneError,
    ) -> Result<Vec<u32>> {
        let mut out = Vec::new();
        for (k, v) in pinned.unwrap_or_default().iter().enumerate() {
            let here = p.index(k);
            let cells = match v {
                toml::Value::String(s) => grid_pin(s, nx.max(1), ny.max(1)).ok_or_else(|| {
                    let mut msg = format!(
                        "unknown pin \"{s}\"; expected one of {} or a grid index [i, j]",
                        PIN_NAMES.map(|n| format!("\"{n}\"")).join(", ")
                    );
                    if let Some(d) = did_you_mean(s, PIN_NAMES) {
                        msg.push_str(&format!("; did you mean \"{d}\"?"));
                    }
                    err(&here, msg)
                })?,
                toml::Value::Array(a) => {
                    let ij: Vec<i64> = a.iter().filter_map(|x| x.as_integer()).collect();
                    if a.len() != 2 || ij.len() != 2 {
                        return Err(err(&here, "a grid pin is two integers [i, j]".into()));
                    }
                    if ij[0] < 0 || ij[1] < 0 || ij[0] >= nx as i64 || ij[1] >= ny as i64 {
                        return Err(err(
                            &here,
                            format!(
                                "pin [{}, {}] is outside the {nx} × {ny} grid (0 ≤ i < {nx}, \
                                 0 ≤ j < {ny})",
                                ij[0], ij[1]
                            ),
                        ));
                    }
                    vec![[ij[0] as u32, ij[1] as u32]]
                }
                _ => {
                    return Err(err(
                        &here,
                        "a pin is a corner or edge name or a grid index [i, j]".into(),
                    ));
                }
            };
            out.extend(cells.iter().map(|[i, j]| i + nx * j));
        }
        out.sort_unstable();
        out.dedup();
        Ok(out)
    }

    /// A rope's `pinned`: `"start"`, `"end"` or particle indices.
    fn rope_pins(
        &self,
        pinned: Option<&[toml::Value]>,
        segments: u32,
        p: &FieldPath,
        err: &dyn Fn(&FieldPath, String) -> SceneError,
    ) -> Result<Vec<u32>> {
        let mut out = Vec::new();
        for (k, v) in pinned.unwrap_or_default().iter().enumerate() {
            let here = p.index(k);
            let index = match v {
                toml::Value::String(s) if s == "start" => 0,
                toml::Value::String(s) if s == "end" => segments,
                toml::Value::Integer(n) if *n >= 0 && *n <= segments as i64 => *n as u32,
                toml::Value::Integer(n) => {
                    return Err(err(
                        &here,
                        format!(
                            "pin {n} is outside the rope's {} particles (0 to {segments})",
                            segments as u64 + 1
                        ),
                    ));
                }
                _ => {
                    return Err(err(
                        &here,
                        format!(
                            "a rope's pin is {} or a particle index",
                            ROPE_PIN_NAMES.map(|n| format!("\"{n}\"")).join(" or ")
                        ),
                    ));
                }
            };
            out.push(index);
        }
        out.sort_unstable();
        out.dedup();
        Ok(out)
    }

    /// `wind`: `[x, y, z]` m/s, or a formula string of `x`, `y`, `z` and `t`.
    fn wind(
        &self,
        w: &toml::Value,
        p: &FieldPath,
        err: &dyn Fn(&FieldPath, String) -> SceneError,
    ) -> Result<crate::sim::cloth::WindFn> {
        match w {
            toml::Value::Array(a) => {
                let v: Vec<f64> = a
                    .iter()
                    .filter_map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)))
                    .collect();
                if a.len() != 3 || v.len() != 3 || !v.iter().all(|x| x.is_finite()) {
                    return Err(err(
                        p,
                        "`wind` is three finite numbers [x, y, z] or a formula".into(),
                    ));
                }
                let v = DVec3::new(v[0], v[1], v[2]);
                Ok(Arc::new(move |_, _| v))
            }
            toml::Value::String(s) => {
                let f = VectorFormula::<3>::parse(s, &WIND_VARIABLES)
                    .map_err(|e| err(p, format!("`wind`: {e}")))?;
                Ok(Arc::new(move |x: DVec3, t: f64| {
                    DVec3::from_array(f.eval(&[t, x.x, x.y, x.z]))
                }))
            }
            _ => Err(err(
                p,
                "`wind` is [x, y, z] or a formula string of x, y, z and t".into(),
            )),
        }
    }

    /// A cloth error at the key it is about.
    fn cloth_error(
        &self,
        e: ClothError,
        kind: &str,
        name: &str,
        p: &FieldPath,
        c: &ClothFile,
    ) -> SceneError {
        let shape_keys = ["size", "resolution", "pinned", "length", "segments", "span"];
        let path = match (&e, e.field()) {
            (ClothError::Unstable { .. }, _) if c.substeps.is_none() => {
                p.key("cloth").key("integrator")
            }
            (_, Some(f)) if shape_keys.contains(&f) => p.key("shape").key(kind).key(f),
            (_, Some(f)) => p.key("cloth").key(f),
            (ClothError::Step(_), None) => FieldPath::root().key("simulation").key("step"),
            (ClothError::TooManySamples { .. } | ClothError::TooManySteps { .. }, None) => {
                p.key("shape")
            }
            _ => p.key("cloth"),
        };
        self.error(&path, format!("{kind} \"{name}\": {e}"))
    }
}
