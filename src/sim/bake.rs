//! The bake: every body of a [`World`] stepped at the fixed step from t = 0 to the end, its
//! states kept as a [`BodyTrack`].
//!
//! One step of one body, `[t, t + h]`:
//! 1. the step's acceleration `ā` (gravity, drag, the extra force: [`super::rigid`]) and the
//!    tentative state at the step's end (translation exact under `ā`, rotation by the body's
//!    integrator, torques Strang-split);
//! 2. the first impact inside the step ([`super::collide`]): if there is one at `τ`, the body is
//!    advanced to `t + τ` (the same integrators, over `τ`), moved out of the collider by the
//!    rounding it may have entered, a sample with the incoming velocities is stored, the contact
//!    impulses are applied ([`super::contact`]), a sample with the outgoing velocities is
//!    stored, and the rest of the step starts again at 1 (at most [`MAX_IMPACTS_PER_STEP`]
//!    times; then the step completes and its end resolves what remains, inelastically);
//! 3. at the step's end, features found inside a collider get an `e = 0` impulse with friction
//!    and the body is moved out along the normal (resting contact: no sinking, no jitter);
//! 4. a body that rests (contacts at the end of the step) slower than [`SLEEP_SPEED`] for
//!    [`SLEEP_TIME`], with no extra force or torque, sleeps: its velocities become zero and it
//!    stays.
//!
//! The bake is sequential and deterministic: the same world gives bit-identical tracks, and
//! bodies are independent (they do not collide with each other), so baking them in any order or
//! on any number of threads would give the same tracks. Step boundaries are at `k h` exactly
//! (computed, not accumulated). Nothing allocates per step beyond the tracks' growth.

use glam::DVec3;

use super::collide::{Sweep, first_impact};
use super::contact::{Contact, Dynamics, gather, project_out, resolve};
use super::rigid::{RigidState, rotate, translate};
use super::track::{BodyTrack, Sample};
use super::world::{Body, MAX_IMPACTS_PER_STEP, SimError, World};

/// Below this speed (m/s, of the centre and of the bounding sphere's rim) a resting body counts
/// as still.
pub const SLEEP_SPEED: f64 = 1e-3;
/// How long (s) a resting body must stay still before it sleeps.
pub const SLEEP_TIME: f64 = 0.25;

/// The contact slop, m per m of the body's bounding radius (at least 1 m): features nearer
/// than this to a collider count as touching it.
pub const SLOP: f64 = 1e-9;

impl World {
    /// Bakes every body from t = 0 to `t_end` (the last sample is at the first step boundary at
    /// or after `t_end`). Errors: the world's and bodies' validation ([`World::validate`]).
    pub fn bake(&self, t_end: f64) -> Result<Vec<BodyTrack>, SimError> {
        let steps = self.validate(t_end)?;
        Ok(self
            .bodies
            .iter()
            .map(|b| bake_body(self, b, steps))
            .collect())
    }
}

/// Bakes `world` to `t_end`; the same as [`World::bake`].
pub fn bake(world: &World, t_end: f64) -> Result<Vec<BodyTrack>, SimError> {
    world.bake(t_end)
}

fn sample(t: f64, s: &RigidState, inertia: DVec3) -> Sample {
    Sample {
        t,
        position: s.position,
        orientation: s.orientation,
        velocity: s.velocity,
        angular_velocity: s.angular_velocity_world(inertia),
    }
}

/// The step-averaged acceleration over `[t, t + h]` from velocity `v` (see [`super::rigid`]).
fn acceleration(body: &Body, gravity: DVec3, t: f64, h: f64, v: DVec3) -> DVec3 {
    if body.linear_drag == 0.0 && body.quadratic_drag == 0.0 && body.force.is_none() {
        return gravity;
    }
    let a = |t: f64, v: DVec3| {
        let f = body.force.as_ref().map_or(DVec3::ZERO, |f| f(t));
        gravity + (f - body.linear_drag * v - body.quadratic_drag * v.length() * v) / body.mass
    };
    let a0 = a(t, v);
    let a1 = a(t + h, v + h * a0);
    0.5 * (a0 + a1)
}

fn torque(body: &Body, t: f64) -> DVec3 {
    body.torque.as_ref().map_or(DVec3::ZERO, |f| f(t))
}

/// The state after `h` from `s` at `t` under the constant acceleration `a`.
fn advance(body: &Body, s: &RigidState, t: f64, h: f64, a: DVec3) -> RigidState {
    let (position, velocity) = translate(s.position, s.velocity, a, h);
    let (orientation, momentum_body) = rotate(
        body.integrator,
        body.inertia,
        s.orientation,
        s.momentum_body,
        h,
        torque(body, t),
        torque(body, t + h),
    );
    RigidState {
        position,
        orientation,
        velocity,
        momentum_body,
    }
}

fn dynamics<'a>(body: &Body, s: &'a mut RigidState) -> Dynamics<'a> {
    Dynamics {
        velocity: &mut s.velocity,
        momentum_body: &mut s.momentum_body,
        orientation: s.orientation,
        mass: body.mass,
        inertia: body.inertia,
    }
}

fn bake_body(world: &World, body: &Body, steps: u64) -> BodyTrack {
    let h = world.step;
    let inertia = body.inertia;
    let mut state = RigidState::new(
        body.position,
        body.orientation,
        body.velocity,
        body.angular_velocity,
        inertia,
    );
    let mut samples = Vec::with_capacity(steps as usize + 1);
    samples.push(sample(0.0, &state, inertia));
    let colliders = &world.colliders[..];
    let shape = body.shape.filter(|_| !colliders.is_empty());
    let slop = shape.map_or(0.0, |s| SLOP * s.bounding_radius().max(1.0));
    let mut contacts: Vec<Contact> = Vec::with_capacity(16);
    let mut scratch: Vec<u8> = Vec::with_capacity(colliders.len());
    let free = body.force.is_none() && body.torque.is_none();
    let mut still = 0.0;
    let mut asleep = false;
    for k in 0..steps {
        let t1 = (k + 1) as f64 * h;
        let mut t = k as f64 * h;
        let mut impacts = 0;
        let mut accel = world.gravity;
        while !asleep && t < t1 {
            let rem = t1 - t;
            accel = acceleration(body, world.gravity, t, rem, state.velocity);
            let end = advance(body, &state, t, rem, accel);
            let Some(shape) = shape.as_ref() else {
                state = end;
                break;
            };
            let sweep = Sweep {
                x0: state.position,
                v0: state.velocity,
                a: accel,
                q0: state.orientation,
                q1: end.orientation,
                length: rem,
            };
            let omega = state.angular_velocity_world(inertia);
            let found = first_impact(
                shape,
                colliders,
                &sweep,
                omega,
                slop,
                accel.length() * h,
                &mut scratch,
            );
            let Some(tau) = found.filter(|_| impacts < MAX_IMPACTS_PER_STEP) else {
                state = end;
                break;
            };
            impacts += 1;
            let mut at = if tau >= rem {
                end
            } else if tau == 0.0 {
                state
            } else {
                advance(body, &state, t, tau, accel)
            };
            let t_hit = if tau >= rem { t1 } else { t + tau };
            project_out(shape, colliders, &mut at.position, at.orientation);
            gather(
                shape,
                colliders,
                at.position,
                at.orientation,
                slop,
                &mut contacts,
            );
            let before = at;
            let hit = resolve(
                &mut dynamics(body, &mut at),
                shape,
                &contacts,
                body.restitution,
                body.friction,
                accel,
                h,
            );
            if !hit && tau == 0.0 {
                // Nothing approached after all: finish the step freely.
                state = end;
                break;
            }
            if tau > 0.0 || samples.last().is_none_or(|s| s.t < t_hit) {
                samples.push(sample(t_hit, &before, inertia));
            }
            samples.push(sample(t_hit, &at, inertia));
            state = at;
            t = t_hit;
        }
        // The step's end: resting contacts.
        let mut resting = false;
        if let (Some(shape), false) = (shape.as_ref(), asleep) {
            gather(
                shape,
                colliders,
                state.position,
                state.orientation,
                slop,
                &mut contacts,
            );
            if !contacts.is_empty() {
                resting = true;
                resolve(
                    &mut dynamics(body, &mut state),
                    shape,
                    &contacts,
                    0.0,
                    body.friction,
                    accel,
                    h,
                );
                project_out(shape, colliders, &mut state.position, state.orientation);
            }
            let rim = state.angular_velocity_world(inertia).length() * shape.bounding_radius();
            if resting && free && state.velocity.length() < SLEEP_SPEED && rim < SLEEP_SPEED {
                still += h;
                if still >= SLEEP_TIME {
                    asleep = true;
                    state.velocity = DVec3::ZERO;
                    state.momentum_body = DVec3::ZERO;
                }
            } else {
                still = 0.0;
            }
        }
        let s = sample(t1, &state, inertia);
        match samples.last_mut() {
            // An impact exactly at the step's end already stored this instant: its outgoing
            // sample becomes the step's end.
            Some(last) if last.t == t1 => *last = s,
            _ => samples.push(s),
        }
    }
    BodyTrack {
        samples,
        mass: body.mass,
        inertia,
        gravity: world.gravity,
    }
}
