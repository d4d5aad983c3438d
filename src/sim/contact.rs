//! Contact impulses between a dynamic body and the static colliders: restitution on the normal
//! velocity and Coulomb friction on the tangential velocity of the contact point, and the
//! projection that keeps a resting body on the surface.
//!
//! **One contact (a sphere).** The normal velocity `vₙ < 0` becomes `−e vₙ` (Newton's law of
//! restitution), applied to the centre's velocity directly (a sphere's contact point lies on its
//! normal through the centre, so the normal impulse turns nothing). The friction impulse `J_t`
//! is the one that stops the slip of the contact point `u = v + ω × r` (the solution of
//! `K J = −u` with the contact's inverse mass matrix `K = I/m − [r]× I_w⁻¹ [r]×`, Mirtich,
//! "Impulse-based Dynamic Simulation of Rigid Body Systems", PhD thesis, Berkeley 1996, §3),
//! projected on the tangent plane and clamped to the Coulomb cone `|J_t| ≤ μ Jₙ`.
//!
//! **Several contacts (a box's vertices).** Projected Gauss–Seidel on accumulated impulses
//! (Catto, "Iterative Dynamics with Temporal Coherence", GDC 2005): each contact's normal
//! impulse is clamped to stay non-negative in total and aims at `−e vₙ⁰` (its approach speed
//! before any impulse), its friction impulse at zero slip within `μ Jₙ`; [`PGS_ITERATIONS`]
//! sweeps.
//!
//! **Resting.** A contact whose outgoing normal speed `e|vₙ|` would be below `rest_speed` (what
//! the acceleration adds towards the surface in one step) gets `e = 0`: the body stays on the
//! surface. At the end of each step, every feature found inside a collider (by the step's
//! acceleration) gets an `e = 0` impulse with friction, and the body is moved out along the
//! normal of its deepest feature ([`project_out`]): for a sphere on a plane this puts the centre
//! exactly at `r` above it (`y − (y − r)` is exact in floating point when `y` and `r` are within
//! a factor 2, Sterbenz's lemma), with zero normal velocity, so it neither sinks nor jitters,
//! and friction acts as a force of at most `μ m |aₙ|`, decelerating the slip.

use glam::{DQuat, DVec3};

use super::collide::{Collider, CollisionShape};

/// Gauss–Seidel sweeps over a box's contacts.
pub const PGS_ITERATIONS: usize = 16;

/// A contact: a feature of the body within the slop of a collider.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Contact {
    /// From the centre of mass to the contact point, world.
    pub r: DVec3,
    /// Outward normal of the collider.
    pub normal: DVec3,
}

/// The dynamic state the impulses change, and the body's constants.
pub(crate) struct Dynamics<'a> {
    pub velocity: &'a mut DVec3,
    pub momentum_body: &'a mut DVec3,
    pub orientation: DQuat,
    pub mass: f64,
    pub inertia: DVec3,
}

impl Dynamics<'_> {
    fn omega(&self) -> DVec3 {
        self.orientation * (*self.momentum_body / self.inertia)
    }

    /// `I_w⁻¹ v`.
    fn inv_inertia(&self, v: DVec3) -> DVec3 {
        self.orientation * ((self.orientation.inverse() * v) / self.inertia)
    }

    /// The velocity change of the point at `r` per unit impulse `p`: `K p`.
    fn response(&self, r: DVec3, p: DVec3) -> DVec3 {
        p / self.mass + self.inv_inertia(r.cross(p)).cross(r)
    }

    fn apply(&mut self, r: DVec3, p: DVec3) {
        *self.velocity += p / self.mass;
        *self.momentum_body += self.orientation.inverse() * r.cross(p);
    }

    fn point_velocity(&self, r: DVec3) -> DVec3 {
        *self.velocity + self.omega().cross(r)
    }

    /// The impulse that stops the tangential slip `u` at `r` (the solution of `K J = −u` on
    /// the tangent plane).
    fn sticking(&self, r: DVec3, n: DVec3, u: DVec3) -> DVec3 {
        let k = glam::DMat3::from_cols(
            self.response(r, DVec3::X),
            self.response(r, DVec3::Y),
            self.response(r, DVec3::Z),
        );
        let j = k.inverse() * (-u);
        j - j.dot(n) * n
    }
}

/// Collects the features within `slop` of a collider (or inside it) into `out`.
pub(crate) fn gather(
    shape: &CollisionShape,
    colliders: &[Collider],
    position: DVec3,
    orientation: DQuat,
    slop: f64,
    out: &mut Vec<Contact>,
) {
    out.clear();
    let (features, radius, count) = shape.features();
    for col in colliders {
        for f in &features[..count] {
            let r = orientation * *f;
            let (d, n) = col.distance(position + r);
            let depth = d - radius;
            if depth <= slop {
                out.push(Contact {
                    r: r - radius * n,
                    normal: n,
                });
            }
        }
    }
}

/// Applies the impulses of the contacts (see the module): restitution `e` unless the outgoing
/// normal speed would be below the rest speed `max(0, −a·n) h` (what the acceleration `a` adds
/// towards the surface in one step `h`), friction `mu`. Returns whether any contact approached.
pub(crate) fn resolve(
    dynamics: &mut Dynamics,
    shape: &CollisionShape,
    contacts: &[Contact],
    e: f64,
    mu: f64,
    accel: DVec3,
    h: f64,
) -> bool {
    let target = |vn: f64, n: DVec3| {
        let rest_speed = (-accel.dot(n)).max(0.0) * h;
        if e * -vn < rest_speed { 0.0 } else { -e * vn }
    };
    if let (CollisionShape::Sphere { .. }, [c]) = (shape, contacts) {
        let vn = dynamics.velocity.dot(c.normal);
        if vn >= 0.0 {
            return false;
        }
        let dv = target(vn, c.normal) - vn;
        *dynamics.velocity += dv * c.normal;
        if mu > 0.0 {
            let v = dynamics.point_velocity(c.r);
            let u = v - v.dot(c.normal) * c.normal;
            if u != DVec3::ZERO {
                let mut j = dynamics.sticking(c.r, c.normal, u);
                let limit = mu * dynamics.mass * dv;
                let len = j.length();
                if len > limit {
                    j *= limit / len;
                }
                dynamics.apply(c.r, j);
            }
        }
        return true;
    }
    // Several contacts (or a sphere touching several colliders): projected Gauss–Seidel.
    let mut approached = false;
    let mut state = [(0.0f64, DVec3::ZERO, 0.0f64); 64];
    let n = contacts.len().min(state.len());
    for (k, c) in contacts[..n].iter().enumerate() {
        let vn = dynamics.point_velocity(c.r).dot(c.normal);
        approached |= vn < 0.0;
        state[k] = (
            0.0,
            DVec3::ZERO,
            if vn < 0.0 { target(vn, c.normal) } else { 0.0 },
        );
    }
    if !approached {
        return false;
    }
    for _ in 0..PGS_ITERATIONS {
        for (k, c) in contacts[..n].iter().enumerate() {
            let (jn, jt, goal) = state[k];
            let vn = dynamics.point_velocity(c.r).dot(c.normal);
            let kn = dynamics.response(c.r, c.normal).dot(c.normal);
            let new_jn = (jn + (goal - vn) / kn).max(0.0);
            dynamics.apply(c.r, (new_jn - jn) * c.normal);
            let mut new_jt = jt;
            if mu > 0.0 {
                let v = dynamics.point_velocity(c.r);
                let u = v - v.dot(c.normal) * c.normal;
                if u != DVec3::ZERO {
                    new_jt = jt + dynamics.sticking(c.r, c.normal, u);
                    let limit = mu * new_jn;
                    let len = new_jt.length();
                    if len > limit {
                        new_jt *= limit / len;
                    }
                }
                dynamics.apply(c.r, new_jt - jt);
            }
            state[k] = (new_jn, new_jt, goal);
        }
    }
    true
}

/// Moves the body out of every collider along the normal of its deepest feature (a few passes
/// for bodies between several colliders). Returns the total displacement.
pub(crate) fn project_out(
    shape: &CollisionShape,
    colliders: &[Collider],
    position: &mut DVec3,
    orientation: DQuat,
) -> DVec3 {
    let (features, radius, count) = shape.features();
    let start = *position;
    for _ in 0..4 {
        let mut deepest = (0.0, DVec3::ZERO);
        for col in colliders {
            for f in &features[..count] {
                let (d, n) = col.distance(*position + orientation * *f);
                if d - radius < deepest.0 {
                    deepest = (d - radius, n);
                }
            }
        }
        if deepest.0 >= 0.0 {
            break;
        }
        *position -= deepest.0 * deepest.1;
    }
    *position - start
}
