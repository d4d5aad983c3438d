//! Deformable objects: cloth sheets and ropes as mass-spring systems (Provot, "Deformation
//! Constraints in a Mass-Spring Model to Describe Rigid Cloth Behavior", Graphics Interface
//! 1995: stretch, shear and bend springs on a particle grid), stepped either by Baraff & Witkin's
//! linearised backward Euler ("Large Steps in Cloth Simulation", SIGGRAPH 1998), solved by a
//! filtered, block-Jacobi preconditioned conjugate gradient method written here
//! ([`pcg`]), or by symplectic Euler with as many substeps as its stability limit needs
//! ([`step::symplectic_limit`]).
//!
//! - A [`Cloth`] is the description: particles (world space at t = 0, lumped masses), springs,
//!   triangles (for wind and for rendering), pins and the coefficients. [`Cloth::grid`] and
//!   [`Cloth::rope`] build the two shapes; anything else may build its own.
//! - **Pins** are particles whose motion is prescribed: they keep their place in the frame of
//!   [`Cloth::anchor`] (a function of time, `world_from_anchor`), so a flag's edge follows an
//!   animated pole. They enter the implicit solve as Baraff–Witkin's constraints (the velocity
//!   change of a pinned particle is given, the conjugate gradient filters it out).
//! - **Collisions** with static [`Collider`]s and with moving rigid bodies ([`Obstacle`]: a
//!   baked body track and its collision shape) are resolved at the end of every step: a
//!   particle closer than `thickness` to a surface is moved out along the surface normal to
//!   exactly `thickness`, its approaching normal velocity (relative to the obstacle) is removed
//!   and its tangential velocity loses Coulomb friction. There is **no self-collision**: the
//!   sheet may pass through itself.
//! - **Wind** ([`Wind`]) is a velocity field of position and time; each triangle feels the
//!   linear drag `c A ((w − v̄)·n) n` along its normal, a third to each corner.
//! - The [`bake`] steps from t = 0 to the last sample with a step that divides the sample
//!   interval, so every sample (frame) lies on a step boundary, and keeps the positions there.
//!   Everything runs on one thread in a fixed order: the bake is the same bits whatever the
//!   thread count.

pub mod bake;
pub mod pcg;
pub mod springs;
pub mod step;

#[cfg(test)]
mod tests;

use std::fmt;
use std::sync::Arc;

use glam::{DAffine3, DVec3};
use thiserror::Error;

use super::collide::{Collider, CollisionShape};
use super::track::BodyTrack;
use crate::interp::named::named_enum;

pub use springs::{Spring, SpringKind};

/// The most particles of one cloth or rope.
pub const MAX_CLOTH_PARTICLES: usize = 1_000_000;
/// The most stored particle positions of one bake (particles × samples): 24 bytes each, 1.2 GB
/// at the limit.
pub const MAX_CLOTH_SAMPLES: u64 = 50_000_000;
/// The most particle-steps of one bake (particles × steps, substeps included).
pub const MAX_CLOTH_STEPS: u64 = 20_000_000_000;
/// The conjugate gradient stops when the preconditioned residual has fallen by this factor
/// (relative to the right-hand side's), or after [`MAX_CG_ITERATIONS`].
pub const CG_TOLERANCE: f64 = 1e-6;
/// The most conjugate gradient iterations of one step.
pub const MAX_CG_ITERATIONS: usize = 2000;

named_enum! {
    /// How a cloth is stepped.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum ClothIntegrator("cloth integrator") {
        /// Baraff & Witkin 1998: one linear solve per step, stable at large steps.
        #[default]
        ImplicitEuler = "implicit-euler",
        /// Velocity first, then position: conditionally stable, `h < 2 / ω_max`.
        SymplecticEuler = "symplectic-euler",
    }
}

/// `world_from_anchor` as a function of time: where the pins' frame is.
pub type AnchorFn = Arc<dyn Fn(f64) -> DAffine3 + Send + Sync>;

/// A wind velocity (world, m/s) as a function of position (world, m) and time (s).
pub type WindFn = Arc<dyn Fn(DVec3, f64) -> DVec3 + Send + Sync>;

/// The wind: a velocity field and the drag coefficient by which it pushes the sheet.
#[derive(Clone)]
pub struct Wind {
    pub velocity: WindFn,
    /// `c` of the force `c A ((w − v)·n) n` on a triangle of area `A`, N s/m³, ≥ 0.
    pub drag: f64,
}

/// A moving rigid body the cloth collides with: its baked track and its collision shape
/// (a sphere about the centre of mass, or a box along the body's axes).
#[derive(Debug, Clone)]
pub struct Obstacle {
    pub shape: CollisionShape,
    pub track: Arc<BodyTrack>,
}

impl Obstacle {
    /// The obstacle as a collider at time `t`.
    pub fn collider_at(&self, t: f64) -> Collider {
        let (centre, rotation) = self.track.sample(t);
        match self.shape {
            CollisionShape::Sphere { radius } => Collider::Sphere { centre, radius },
            CollisionShape::Box { half_extents } => Collider::Box {
                centre,
                rotation: rotation.normalize(),
                half_extents,
            },
        }
    }
}

/// A mass-spring cloth or rope and its initial state (at t = 0, at rest).
#[derive(Clone)]
pub struct Cloth {
    /// Particle positions at t = 0, world, m.
    pub positions: Vec<DVec3>,
    /// Lumped particle masses, kg, positive.
    pub masses: Vec<f64>,
    pub springs: Vec<Spring>,
    /// Counter-clockwise seen from the sheet's front; empty for a rope.
    pub triangles: Vec<[u32; 3]>,
    /// Pinned particles (each at most once).
    pub pins: Vec<u32>,
    /// The pins' frame, `world_from_anchor(t)`; `None`: the pins stay where they are.
    pub anchor: Option<AnchorFn>,
    pub integrator: ClothIntegrator,
    /// Substeps per step; `None`: 1 for the implicit integrator, the stability limit's for the
    /// symplectic one.
    pub substeps: Option<u32>,
    /// Rayleigh damping of every spring: a spring of stiffness `k` damps its elongation rate
    /// with `damping · k`, s, ≥ 0.
    pub damping: f64,
    /// Air damping `−air_damping · m · v`, 1/s, ≥ 0.
    pub air_damping: f64,
    /// The distance kept from every collider's surface, m, positive.
    pub thickness: f64,
    /// Coulomb coefficient against the colliders, ≥ 0.
    pub friction: f64,
    pub wind: Option<Wind>,
}

impl fmt::Debug for Cloth {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Cloth")
            .field("particles", &self.positions.len())
            .field("springs", &self.springs.len())
            .field("triangles", &self.triangles.len())
            .field("pins", &self.pins)
            .field("anchor", &self.anchor.is_some())
            .field("integrator", &self.integrator)
            .field("substeps", &self.substeps)
            .field("damping", &self.damping)
            .field("air_damping", &self.air_damping)
            .field("thickness", &self.thickness)
            .field("friction", &self.friction)
            .field("wind", &self.wind.as_ref().map(|w| w.drag))
            .finish()
    }
}

/// The spring stiffnesses of a cloth or rope: a sheet's in N/m (each spring of the grid gets
/// it: a square lattice of springs `k` has a membrane stiffness independent of its
/// resolution), a rope's stretch and bend in N (each segment of rest length `l` gets `k / l`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stiffness {
    pub stretch: f64,
    pub shear: f64,
    pub bend: f64,
}

/// Why a cloth cannot be built or baked. `field` names the coefficient as the scene file
/// spells it, so a caller can point at its key.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ClothError {
    #[error("{message}")]
    Field {
        field: &'static str,
        message: String,
    },
    #[error("the simulation step must be positive and finite, got {0} s")]
    Step(f64),
    #[error("the sample times must be finite, non-negative and evenly spaced")]
    Times,
    #[error(
        "symplectic Euler is unstable with {given} substeps of {step:.3e} s: the stability \
         limit 2/ω_max (with damping) is {limit:.3e} s, so it needs at least {needed} substeps \
         per step"
    )]
    Unstable {
        given: u32,
        needed: u64,
        step: f64,
        limit: f64,
    },
    #[error(
        "the bake would store {samples} particle positions (particles × frames), over the limit \
         of {MAX_CLOTH_SAMPLES}; use a coarser cloth or fewer frames"
    )]
    TooManySamples { samples: u64 },
    #[error(
        "the bake needs {steps} particle-steps (particles × steps × substeps), over the limit of \
         {MAX_CLOTH_STEPS}; use a coarser cloth, a longer step or the implicit integrator"
    )]
    TooManySteps { steps: u64 },
    #[error("the simulation became non-finite at t = {t} s")]
    NonFinite { t: f64 },
}

impl ClothError {
    /// The field the error is about, if it is about one.
    pub fn field(&self) -> Option<&'static str> {
        match self {
            ClothError::Field { field, .. } => Some(field),
            ClothError::Unstable { .. } => Some("substeps"),
            _ => None,
        }
    }

    fn field_error(field: &'static str, message: String) -> ClothError {
        ClothError::Field { field, message }
    }
}

/// A sheet's corner and edge names, as `pinned` lists them: the corners of the grid seen from
/// its front (+z in object space), `(i, j)` with `i` to the right and `j` down from the top.
pub const PIN_NAMES: [&str; 8] = [
    "top-left",
    "top-right",
    "bottom-left",
    "bottom-right",
    "top",
    "bottom",
    "left",
    "right",
];

/// A rope's end names, as `pinned` lists them.
pub const ROPE_PIN_NAMES: [&str; 2] = ["start", "end"];

/// The grid cells `(i, j)` a sheet's pin name stands for (`None` for an unknown name).
pub fn grid_pin(name: &str, nx: u32, ny: u32) -> Option<Vec<[u32; 2]>> {
    let (r, b) = (nx - 1, ny - 1);
    Some(match name {
        "top-left" => vec![[0, 0]],
        "top-right" => vec![[r, 0]],
        "bottom-left" => vec![[0, b]],
        "bottom-right" => vec![[r, b]],
        "top" => (0..nx).map(|i| [i, 0]).collect(),
        "bottom" => (0..nx).map(|i| [i, b]).collect(),
        "left" => (0..ny).map(|j| [0, j]).collect(),
        "right" => (0..ny).map(|j| [r, j]).collect(),
        _ => return None,
    })
}

impl Cloth {
    /// A rectangular sheet of `nx × ny` particles (`nx, ny ≥ 2`), `size = [w, h]` m, in its
    /// object's xy-plane centred on the origin, facing +z, placed in the world by
    /// `world_from_object` (its rest lengths are the placed ones). Particle `(i, j)` is
    /// `i + nx j`, at `x = −w/2 + w i/(nx−1)`, `y = h/2 − h j/(ny−1)` (row 0 at the top). Masses
    /// are lumped: each vertex gets a quarter of every adjacent cell's mass, `mass_per_area`
    /// kg/m² in all. Springs: stretch between neighbours in a row or column, shear along both
    /// diagonals of every cell, bend between every second particle of a row or column
    /// (Provot 1995). Each cell is cut along its diagonal from top-left to bottom-right.
    /// The coefficients other than the geometry take defaults to be set by the caller: no
    /// pins, the implicit integrator, no damping, a thickness of 1 cm, no friction, no wind.
    pub fn grid(
        size: [f64; 2],
        resolution: [u32; 2],
        mass_per_area: f64,
        stiffness: Stiffness,
        world_from_object: DAffine3,
    ) -> Result<Cloth, ClothError> {
        let [w, h] = size;
        let [nx, ny] = resolution;
        for (v, what) in [(w, "width"), (h, "height")] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(ClothError::field_error(
                    "size",
                    format!("the {what} must be positive, got {v}"),
                ));
            }
        }
        if nx < 2 || ny < 2 {
            return Err(ClothError::field_error(
                "resolution",
                format!("a sheet needs at least 2 × 2 particles, got {nx} × {ny}"),
            ));
        }
        let count = nx as u64 * ny as u64;
        if count > MAX_CLOTH_PARTICLES as u64 {
            return Err(ClothError::field_error(
                "resolution",
                format!("{nx} × {ny} particles is over the limit of {MAX_CLOTH_PARTICLES}"),
            ));
        }
        positive("mass_per_area", mass_per_area)?;
        stiffness.validate(true)?;
        let id = |i: u32, j: u32| i + nx * j;
        let (dx, dy) = (w / (nx - 1) as f64, h / (ny - 1) as f64);
        let mut positions = Vec::with_capacity(count as usize);
        for j in 0..ny {
            for i in 0..nx {
                let local = DVec3::new(-0.5 * w + dx * i as f64, 0.5 * h - dy * j as f64, 0.0);
                positions.push(world_from_object.transform_point3(local));
            }
        }
        let cell_mass = mass_per_area * dx * dy * scale_area(&world_from_object);
        let mut masses = vec![0.0; count as usize];
        let mut triangles = Vec::with_capacity(2 * ((nx - 1) * (ny - 1)) as usize);
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1));
                for v in [a, b, c, d] {
                    masses[v as usize] += 0.25 * cell_mass;
                }
                // Counter-clockwise seen from +z: y goes down with j.
                triangles.push([a, c, d]);
                triangles.push([a, d, b]);
            }
        }
        let mut springs = Vec::new();
        let mut add = |a: u32, b: u32, k: f64, kind: SpringKind| {
            let rest = positions[a as usize].distance(positions[b as usize]);
            springs.push(Spring {
                a,
                b,
                rest,
                k,
                kind,
            });
        };
        for j in 0..ny {
            for i in 0..nx {
                if i + 1 < nx {
                    add(
                        id(i, j),
                        id(i + 1, j),
                        stiffness.stretch,
                        SpringKind::Stretch,
                    );
                }
                if j + 1 < ny {
                    add(
                        id(i, j),
                        id(i, j + 1),
                        stiffness.stretch,
                        SpringKind::Stretch,
                    );
                }
                if i + 1 < nx && j + 1 < ny {
                    add(
                        id(i, j),
                        id(i + 1, j + 1),
                        stiffness.shear,
                        SpringKind::Shear,
                    );
                    add(
                        id(i + 1, j),
                        id(i, j + 1),
                        stiffness.shear,
                        SpringKind::Shear,
                    );
                }
                if i + 2 < nx && stiffness.bend > 0.0 {
                    add(id(i, j), id(i + 2, j), stiffness.bend, SpringKind::Bend);
                }
                if j + 2 < ny && stiffness.bend > 0.0 {
                    add(id(i, j), id(i, j + 2), stiffness.bend, SpringKind::Bend);
                }
            }
        }
        Ok(Cloth::with_geometry(positions, masses, springs, triangles))
    }

    /// A rope of `segments` equal segments (≥ 1) and rest length `length` m from its object's
    /// origin towards `(span, 0, 0)` (object space; `span ≤ length`, default `length`), placed
    /// by `world_from_object` (a rigid placement: rest lengths are not scaled). A slack rope
    /// (`span < length`) starts as a symmetric V below the line between its ends, in the
    /// object's xy-plane. Masses: `mass_per_length` kg/m, half of each segment to either end.
    /// Springs: stretch between neighbours (`k = stretch / l` for segments of rest length `l`:
    /// `stretch` is the axial stiffness EA, N) and, when `bend > 0`, between every second
    /// particle (`k = bend / 2l`, rest `2l`).
    pub fn rope(
        length: f64,
        segments: u32,
        span: Option<f64>,
        mass_per_length: f64,
        stiffness: Stiffness,
        world_from_object: DAffine3,
    ) -> Result<Cloth, ClothError> {
        positive("length", length)?;
        if segments == 0 || segments as usize >= MAX_CLOTH_PARTICLES {
            return Err(ClothError::field_error(
                "segments",
                format!(
                    "a rope needs from 1 to {} segments, got {segments}",
                    MAX_CLOTH_PARTICLES - 1
                ),
            ));
        }
        let span = span.unwrap_or(length);
        if !(span > 0.0 && span <= length) {
            return Err(ClothError::field_error(
                "span",
                format!("the span must be positive and at most the length {length}, got {span}"),
            ));
        }
        positive("mass_per_length", mass_per_length)?;
        stiffness.validate(false)?;
        let n = segments as usize;
        let l = length / n as f64;
        let depth = (0.25 * (length * length - span * span)).max(0.0).sqrt();
        let positions: Vec<DVec3> = (0..=n)
            .map(|i| {
                let s = i as f64 / n as f64;
                let x = s * span;
                let y = -depth * (1.0 - (2.0 * s - 1.0).abs());
                world_from_object.transform_point3(DVec3::new(x, y, 0.0))
            })
            .collect();
        let mut masses = vec![0.0; n + 1];
        for i in 0..n {
            masses[i] += 0.5 * mass_per_length * l;
            masses[i + 1] += 0.5 * mass_per_length * l;
        }
        let mut springs = Vec::new();
        for i in 0..n as u32 {
            springs.push(Spring {
                a: i,
                b: i + 1,
                rest: l,
                k: stiffness.stretch / l,
                kind: SpringKind::Stretch,
            });
        }
        if stiffness.bend > 0.0 {
            for i in 0..n.saturating_sub(1) as u32 {
                springs.push(Spring {
                    a: i,
                    b: i + 2,
                    rest: 2.0 * l,
                    k: stiffness.bend / (2.0 * l),
                    kind: SpringKind::Bend,
                });
            }
        }
        Ok(Cloth::with_geometry(positions, masses, springs, Vec::new()))
    }

    fn with_geometry(
        positions: Vec<DVec3>,
        masses: Vec<f64>,
        springs: Vec<Spring>,
        triangles: Vec<[u32; 3]>,
    ) -> Cloth {
        Cloth {
            positions,
            masses,
            springs,
            triangles,
            pins: Vec::new(),
            anchor: None,
            integrator: ClothIntegrator::default(),
            substeps: None,
            damping: 0.0,
            air_damping: 0.0,
            thickness: 0.01,
            friction: 0.0,
            wind: None,
        }
    }

    /// Checks the coefficients and the pins.
    pub fn validate(&self) -> Result<(), ClothError> {
        non_negative("damping", self.damping)?;
        non_negative("air_damping", self.air_damping)?;
        positive("thickness", self.thickness)?;
        non_negative("friction", self.friction)?;
        if let Some(w) = &self.wind {
            non_negative("wind_drag", w.drag)?;
        }
        if self.substeps == Some(0) {
            return Err(ClothError::field_error(
                "substeps",
                "`substeps` must be at least 1".into(),
            ));
        }
        let n = self.positions.len();
        let mut seen = vec![false; n];
        for &p in &self.pins {
            let Some(s) = seen.get_mut(p as usize) else {
                return Err(ClothError::field_error(
                    "pinned",
                    format!("pin {p} is outside the {n} particles"),
                ));
            };
            *s = true;
        }
        Ok(())
    }
}

impl Stiffness {
    fn validate(&self, sheet: bool) -> Result<(), ClothError> {
        positive("stretch", self.stretch)?;
        if sheet {
            positive("shear", self.shear)?;
        }
        non_negative("bend", self.bend)
    }
}

/// The factor by which `world_from_object` scales areas in the object's xy-plane.
fn scale_area(world_from_object: &DAffine3) -> f64 {
    let m = world_from_object.matrix3;
    m.x_axis.cross(m.y_axis).length()
}

fn positive(field: &'static str, v: f64) -> Result<(), ClothError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ClothError::field_error(
            field,
            format!("`{field}` must be positive, got {v}"),
        ))
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<(), ClothError> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ClothError::field_error(
            field,
            format!("`{field}` must not be negative, got {v}"),
        ))
    }
}
