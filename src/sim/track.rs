//! A baked body's motion: the stored states ([`Sample`]) and their C1 interpolation in time
//! ([`BodyTrack::sample`]), with the energies and momenta for tests and captions.
//!
//! Samples are at every step boundary and, at every impact, twice at the same instant: the one
//! before holds the incoming velocities, the one after the outgoing ones. Between two samples
//! with distinct times:
//! - the position is the cubic Hermite of the two positions and velocities. A free flight
//!   between them is a parabola (constant acceleration), which a cubic Hermite reproduces
//!   exactly (to rounding), and the velocity jump of a bounce falls exactly on a sample pair,
//!   so the kink is exact too;
//! - the orientation is `q₀ exp(φ(s))` with `φ` the cubic Hermite, in the rotation-vector chart
//!   at `q₀`, from `0` to `φ₁ = log(q₀⁻¹q₁)` with end tangents from the stored angular
//!   velocities: `φ'(0) = T ω_body(0)` and `φ'(1) = T J_r(φ₁)⁻¹ ω_body(1)`, where `J_r` is the
//!   right Jacobian of the exponential map (Solà, Deray & Atchuthan, "A micro Lie theory for
//!   state estimation in robotics", 2018, eq. 145). So the orientation passes through the
//!   samples with their angular velocities: C1 in time.
//!
//! Before the first sample and after the last, the first and last poses hold.

use glam::{DMat3, DQuat, DVec3};

use crate::interp::rotation::{quat_from_rotvec, rotvec_from_quat};

/// One stored state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// s.
    pub t: f64,
    /// Centre of mass, world, m.
    pub position: DVec3,
    /// `world_from_body`, unit.
    pub orientation: DQuat,
    /// World, m/s.
    pub velocity: DVec3,
    /// World, rad/s.
    pub angular_velocity: DVec3,
}

/// The baked motion of one body.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyTrack {
    /// In time order; impacts give two samples with the same `t`.
    pub samples: Vec<Sample>,
    /// kg.
    pub mass: f64,
    /// Principal moments, kg m².
    pub inertia: DVec3,
    /// The world's gravity, m/s² (for the potential energy).
    pub gravity: DVec3,
}

/// `J_r(φ)⁻¹ v` (see the module).
fn right_jacobian_inverse(phi: DVec3, v: DVec3) -> DVec3 {
    let th2 = phi.length_squared();
    let th = th2.sqrt();
    let c = if th < 1e-4 {
        1.0 / 12.0 + th2 / 720.0
    } else {
        1.0 / th2 - (1.0 + th.cos()) / (2.0 * th * th.sin())
    };
    let pv = phi.cross(v);
    v + 0.5 * pv + c * phi.cross(pv)
}

fn hermite(p0: DVec3, m0: DVec3, p1: DVec3, m1: DVec3, s: f64) -> DVec3 {
    let s2 = s * s;
    let s3 = s2 * s;
    // p0 + (p1 − p0) h01 + …: equal ends with zero tangents give p0 exactly (a body at rest
    // stays exactly where it rests).
    p0 + (p1 - p0) * (3.0 * s2 - 2.0 * s3) + m0 * (s3 - 2.0 * s2 + s) + m1 * (s3 - s2)
}

impl BodyTrack {
    /// The index of the segment `[samples[i], samples[i+1]]` holding `t`, `i` the last sample
    /// with `samples[i].t <= t`; `None` outside the samples' span.
    fn segment(&self, t: f64) -> Option<usize> {
        let i = self.samples.partition_point(|s| s.t <= t);
        if i == 0 || i >= self.samples.len() {
            None
        } else {
            Some(i - 1)
        }
    }

    /// The pose (centre of mass, `world_from_body`) at `t` (see the module), held before the
    /// first and after the last sample. Panics on an empty track (a bake never makes one).
    pub fn sample(&self, t: f64) -> (DVec3, DQuat) {
        let first = &self.samples[0];
        let last = &self.samples[self.samples.len() - 1];
        if !(t > first.t) {
            return (first.position, first.orientation);
        }
        let Some(i) = self.segment(t) else {
            return (last.position, last.orientation);
        };
        let (a, b) = (&self.samples[i], &self.samples[i + 1]);
        let span = b.t - a.t;
        let s = (t - a.t) / span;
        let position = hermite(
            a.position,
            a.velocity * span,
            b.position,
            b.velocity * span,
            s,
        );
        let mut rel = a.orientation.inverse() * b.orientation;
        if rel.w < 0.0 {
            rel = -rel;
        }
        let phi1 = rotvec_from_quat(rel);
        let m0 = (a.orientation.inverse() * a.angular_velocity) * span;
        let m1 = right_jacobian_inverse(phi1, b.orientation.inverse() * b.angular_velocity) * span;
        let phi = hermite(DVec3::ZERO, m0, phi1, m1, s);
        (
            position,
            (a.orientation * quat_from_rotvec(phi)).normalize(),
        )
    }

    /// The world inertia tensor at sample `i`.
    fn world_inertia(&self, i: usize) -> DMat3 {
        let r = DMat3::from_quat(self.samples[i].orientation);
        r * DMat3::from_diagonal(self.inertia) * r.transpose()
    }

    /// The world angular momentum about the centre of mass at sample `i`, kg m²/s.
    pub fn angular_momentum(&self, i: usize) -> DVec3 {
        self.world_inertia(i) * self.samples[i].angular_velocity
    }

    /// The kinetic energy (translation and rotation) at sample `i`, J.
    pub fn kinetic_energy(&self, i: usize) -> f64 {
        let s = &self.samples[i];
        0.5 * self.mass * s.velocity.length_squared()
            + 0.5 * s.angular_velocity.dot(self.angular_momentum(i))
    }

    /// The rotational kinetic energy at sample `i`, J.
    pub fn rotational_energy(&self, i: usize) -> f64 {
        0.5 * self.samples[i]
            .angular_velocity
            .dot(self.angular_momentum(i))
    }

    /// The potential energy `−m g·x` at sample `i` (zero at the origin), J.
    pub fn potential_energy(&self, i: usize) -> f64 {
        -self.mass * self.gravity.dot(self.samples[i].position)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(samples: Vec<Sample>) -> BodyTrack {
        BodyTrack {
            samples,
            mass: 1.0,
            inertia: DVec3::ONE,
            gravity: DVec3::ZERO,
        }
    }

    #[test]
    fn hermite_reproduces_a_parabola_and_a_steady_spin() {
        let (x0, v0, a) = (
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(0.5, 4.0, -1.0),
            DVec3::new(0.0, -9.81, 0.2),
        );
        let w = DVec3::new(0.3, 2.0, -1.0);
        let state = |t: f64| Sample {
            t,
            position: x0 + v0 * t + 0.5 * a * t * t,
            orientation: quat_from_rotvec(w * t),
            velocity: v0 + a * t,
            angular_velocity: w,
        };
        let tr = track(vec![state(0.0), state(0.1), state(0.35)]);
        for k in 0..=70 {
            let t = k as f64 * 0.005;
            let (p, q) = tr.sample(t);
            assert!((p - state(t).position).length() < 1e-14, "{t}");
            // A steady spin about a fixed axis: φ is linear and J_r⁻¹ ω = ω along the axis.
            assert!(crate::interp::rotation::angle_between(q, state(t).orientation) < 1e-13);
        }
        // Held outside.
        assert_eq!(tr.sample(-1.0).0, x0);
        assert_eq!(tr.sample(9.0).0, state(0.35).position);
    }

    #[test]
    fn orientation_is_c1_through_samples() {
        // Arbitrary samples: the finite-difference angular velocity at a sample matches it.
        let s0 = Sample {
            t: 0.0,
            position: DVec3::ZERO,
            orientation: DQuat::IDENTITY,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::new(1.0, 0.0, 0.5),
        };
        let s1 = Sample {
            t: 0.2,
            orientation: quat_from_rotvec(DVec3::new(0.2, 0.3, 0.1)),
            angular_velocity: DVec3::new(0.5, 2.0, 0.0),
            ..s0
        };
        let s2 = Sample {
            t: 0.5,
            orientation: quat_from_rotvec(DVec3::new(0.1, 0.9, 0.4)),
            angular_velocity: DVec3::new(-0.5, 1.0, 1.0),
            ..s0
        };
        let tr = track(vec![s0, s1, s2]);
        let h = 1e-6;
        for s in [&s1, &s2] {
            let t = s.t - h;
            let (_, qa) = tr.sample(t - h);
            let (_, qb) = tr.sample(t + h);
            // ω_world ≈ log(qb qa⁻¹) / 2h.
            let w = rotvec_from_quat(qb * qa.inverse()) / (2.0 * h);
            // The one-sided difference is off by O(h |α|).
            assert!(
                (w - s.angular_velocity).length() < 1e-4,
                "{w} {}",
                s.angular_velocity
            );
        }
        let t = s1.t + 2.0 * h;
        let (_, qa) = tr.sample(t - h);
        let (_, qb) = tr.sample(t + h);
        let w = rotvec_from_quat(qb * qa.inverse()) / (2.0 * h);
        assert!((w - s1.angular_velocity).length() < 1e-4, "{w}");
    }
}
