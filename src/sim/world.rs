//! What a simulation is given: the [`World`] (fixed step, gravity, static colliders, bodies),
//! each [`Body`] with its mass, inertia, integrator, initial state, contact coefficients, drag
//! and extra forces; the limits, and the typed errors of bad input ([`SimError`]).

use std::fmt;
use std::sync::Arc;

use glam::{DQuat, DVec3};
use thiserror::Error;

use super::collide::{Collider, ColliderError, CollisionShape};
use super::rigid::Integrator;

/// The largest step, s (a simulation step longer than this is a mistake, not a choice).
pub const MAX_STEP: f64 = 0.1;
/// The most body-steps of one bake (bodies × steps): about 110 bytes of track each, so about
/// 1.1 GB at the limit.
pub const MAX_BODY_STEPS: u64 = 10_000_000;
/// The most impacts resolved inside one step of one body; further impacts in that step are
/// resolved at its end, inelastically.
pub const MAX_IMPACTS_PER_STEP: usize = 8;

/// A force or a torque (world, N or N m) as a function of time (s).
pub type TimeFn = Arc<dyn Fn(f64) -> DVec3 + Send + Sync>;

/// A dynamic rigid body and its initial state (at t = 0).
#[derive(Clone)]
pub struct Body {
    /// What it collides with the colliders by; `None`: it flies through them.
    pub shape: Option<CollisionShape>,
    /// kg, positive.
    pub mass: f64,
    /// Principal moments about the centre of mass along the body axes, kg m², positive.
    pub inertia: DVec3,
    /// The rotation integrator.
    pub integrator: Integrator,
    /// The centre of mass at t = 0, world, m.
    pub position: DVec3,
    /// `world_from_body` at t = 0 (normalized on use).
    pub orientation: DQuat,
    /// At t = 0, world, m/s.
    pub velocity: DVec3,
    /// At t = 0, world, rad/s.
    pub angular_velocity: DVec3,
    /// Against the colliders, in [0, 1].
    pub restitution: f64,
    /// Coulomb coefficient against the colliders, ≥ 0.
    pub friction: f64,
    /// `c₁` of the drag force `−c₁ v`, N s/m, ≥ 0.
    pub linear_drag: f64,
    /// `c₂` of the drag force `−c₂ |v| v`, N s²/m², ≥ 0.
    pub quadratic_drag: f64,
    /// An extra force through the centre of mass, world, N.
    pub force: Option<TimeFn>,
    /// An extra torque, world, N m.
    pub torque: Option<TimeFn>,
}

impl fmt::Debug for Body {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Body")
            .field("shape", &self.shape)
            .field("mass", &self.mass)
            .field("inertia", &self.inertia)
            .field("integrator", &self.integrator)
            .field("position", &self.position)
            .field("orientation", &self.orientation)
            .field("velocity", &self.velocity)
            .field("angular_velocity", &self.angular_velocity)
            .field("restitution", &self.restitution)
            .field("friction", &self.friction)
            .field("linear_drag", &self.linear_drag)
            .field("quadratic_drag", &self.quadratic_drag)
            .field("force", &self.force.is_some())
            .field("torque", &self.torque.is_some())
            .finish()
    }
}

impl Body {
    /// A body at rest at the origin with the default integrator, no collision shape,
    /// restitution 0.5, friction 0.5, no drag, no extra force.
    pub fn new(mass: f64, inertia: DVec3) -> Body {
        Body {
            shape: None,
            mass,
            inertia,
            integrator: Integrator::default(),
            position: DVec3::ZERO,
            orientation: DQuat::IDENTITY,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::ZERO,
            restitution: 0.5,
            friction: 0.5,
            linear_drag: 0.0,
            quadratic_drag: 0.0,
            force: None,
            torque: None,
        }
    }

    /// Checks every number; `index` names the body in the error.
    pub fn validate(&self, index: usize) -> Result<(), SimError> {
        let bad = |what: &'static str, value: f64| SimError::Body { index, what, value };
        let positive = |what, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(bad(what, v))
            }
        };
        let non_negative = |what, v: f64| {
            if v >= 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(bad(what, v))
            }
        };
        let finite = |what, v: DVec3| {
            let worst = v.to_array().into_iter().find(|x| !x.is_finite());
            match worst {
                Some(x) => Err(bad(what, x)),
                None => Ok(()),
            }
        };
        positive("mass (kg, positive)", self.mass)?;
        positive("inertia x (kg m², positive)", self.inertia.x)?;
        positive("inertia y (kg m², positive)", self.inertia.y)?;
        positive("inertia z (kg m², positive)", self.inertia.z)?;
        finite("position", self.position)?;
        finite("velocity", self.velocity)?;
        finite("angular velocity", self.angular_velocity)?;
        let q = self.orientation;
        let len = q.length();
        if !q.is_finite() || !(len > 0.0) {
            return Err(bad("orientation (a non-zero quaternion)", len));
        }
        if !(0.0..=1.0).contains(&self.restitution) {
            return Err(bad("restitution (in [0, 1])", self.restitution));
        }
        non_negative("friction (≥ 0)", self.friction)?;
        non_negative("linear drag (≥ 0)", self.linear_drag)?;
        non_negative("quadratic drag (≥ 0)", self.quadratic_drag)?;
        match self.shape {
            Some(CollisionShape::Sphere { radius }) => positive("sphere radius", radius),
            Some(CollisionShape::Box { half_extents: h }) => {
                positive("box half extent x", h.x)?;
                positive("box half extent y", h.y)?;
                positive("box half extent z", h.z)
            }
            None => Ok(()),
        }
    }
}

/// A simulation: fixed step, gravity, static colliders and dynamic bodies. Bodies do not collide
/// with each other.
#[derive(Debug, Clone)]
pub struct World {
    /// s, positive, at most [`MAX_STEP`].
    pub step: f64,
    /// m/s².
    pub gravity: DVec3,
    pub colliders: Vec<Collider>,
    pub bodies: Vec<Body>,
}

impl World {
    /// An empty world with the scene defaults: step 1/240 s, gravity (0, −9.81, 0).
    pub fn new() -> World {
        World {
            step: 1.0 / 240.0,
            gravity: DVec3::new(0.0, -9.81, 0.0),
            colliders: Vec::new(),
            bodies: Vec::new(),
        }
    }

    /// Checks the step, gravity, colliders and bodies, and the size of a bake to `t_end`;
    /// returns the number of steps.
    pub fn validate(&self, t_end: f64) -> Result<u64, SimError> {
        if !(self.step > 0.0) || !self.step.is_finite() {
            return Err(SimError::Step(self.step));
        }
        if self.step > MAX_STEP {
            return Err(SimError::StepTooLarge(self.step));
        }
        if !self.gravity.is_finite() {
            return Err(SimError::Gravity);
        }
        if !(t_end >= 0.0) || !t_end.is_finite() {
            return Err(SimError::EndTime(t_end));
        }
        for (k, c) in self.colliders.iter().enumerate() {
            c.validate(k)?;
        }
        for (k, b) in self.bodies.iter().enumerate() {
            b.validate(k)?;
        }
        let steps = (t_end / self.step).ceil();
        let total = steps * self.bodies.len() as f64;
        if total > MAX_BODY_STEPS as f64 {
            return Err(SimError::TooManySteps {
                steps: total,
                limit: MAX_BODY_STEPS,
            });
        }
        Ok(steps as u64)
    }
}

impl Default for World {
    fn default() -> Self {
        World::new()
    }
}

/// Why a simulation cannot run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    #[error("the simulation step must be positive and finite, got {0} s")]
    Step(f64),
    #[error("the simulation step {0} s exceeds the limit of {MAX_STEP} s")]
    StepTooLarge(f64),
    #[error("the gravity must be finite")]
    Gravity,
    #[error("the end time must be non-negative and finite, got {0} s")]
    EndTime(f64),
    #[error(
        "the bake needs {steps} body-steps (bodies × steps), over the limit of {limit}; use a longer step or a shorter sequence"
    )]
    TooManySteps { steps: f64, limit: u64 },
    #[error("body {index}: bad {what}: {value}")]
    Body {
        index: usize,
        what: &'static str,
        value: f64,
    },
    #[error(transparent)]
    Collider(#[from] ColliderError),
}
