//! The free rigid body: its state, and one time step of its motion by one of three integrators
//! for the rotation, with the translation exact under constant acceleration.
//!
//! **State.** Position of the centre of mass (world, m), orientation `world_from_body` (unit
//! [`DQuat`], body axes = principal axes), linear velocity (world, m/s) and the **body-frame
//! angular momentum** `Π = I ω_body` (kg m²/s). The world angular momentum is `L = R Π` and the
//! world angular velocity `ω = R I⁻¹ Π`. Euler's equations read `Π̇ = Π × I⁻¹Π + Rᵀτ`,
//! `Ṙ = R [I⁻¹Π]×`.
//!
//! **Rotation, by [`Integrator`]:**
//! - `explicit-euler`: `Π += h Π × ω`, `q += ½ h q ω_body` (= `½ h ω q` with the world ω, the
//!   lecture's update), normalized. The energy after a step is
//!   `E + ½ h² (Π×ω)·I⁻¹(Π×ω) ≥ E`: it grows every step, whatever the step.
//! - `symplectic-euler`: the first-order symplectic splitting (Lie–Trotter) of the kinetic
//!   energy `H = Π₁²/2I₁ + Π₂²/2I₂ + Π₃²/2I₃`: the exact flows of the three terms in turn, each
//!   a rotation about one body axis (McLachlan, "Explicit Lie-Poisson integration and the Euler
//!   equations", Phys. Rev. Lett. 71, 1993; Hairer, Lubich & Wanner, "Geometric Numerical
//!   Integration", 2nd ed., §VII.5), as symplectic Euler is for `H = T(p) + V(q)`. It keeps `|L|`
//!   and the world `L` exactly and the energy within O(h) of its start, without drift.
//! - `implicit-midpoint` (the default): `Π' = Π + h Π̄ × I⁻¹Π̄`, `Π̄ = (Π + Π')/2`, solved by
//!   Newton's method to rounding, then `R' = R cay(h ω̄)` with the Cayley map
//!   `cay(W) = (I − Ŵ/2)⁻¹(I + Ŵ/2)` (Hairer, Lubich & Wanner §IV.8 and §VII.5). The midpoint
//!   rule keeps every quadratic invariant, so `|Π|` and the kinetic energy; and since the step
//!   is exactly `Π' = cay(−h ω̄) Π`, `R'Π' = RΠ`: the world angular momentum is kept too (this is
//!   the Lie–Poisson midpoint scheme of Austin, Krishnaprasad & Wang, J. Comput. Phys. 107,
//!   1993). Second order.
//!
//! External torques (world, functions of time) enter all three by Strang splitting: half a
//! kick `Π += ½h Rᵀτ(t)` before the free step and `Π += ½h R'ᵀτ(t+h)` after it (second order).
//!
//! **Translation** is the same for all three: with a constant acceleration `a` (gravity, and
//! constant forces), `x += v h + ½ a h²`, `v += a h`, exact, so a thrown ball follows the exact
//! parabola. Linear drag `c₁ v`, quadratic drag `c₂ |v| v` and forces that vary in time enter
//! through a step-averaged acceleration `ā = (a(t, v) + a(t + h, v + h a(t, v)))/2` (Heun's
//! predictor), used as the constant acceleration of the step: second order, and exact again
//! when they vanish. Nothing here allocates.

use glam::{DMat3, DQuat, DVec3};

use crate::interp::named::named_enum;

named_enum! {
    /// The integrator of a body's rotation (the translation is the same for all, see the
    /// module).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Integrator("rigid-body integrator") {
        /// The lecture's naive update: gains energy every step.
        ExplicitEuler = "explicit-euler",
        /// Lie–Trotter splitting of the kinetic energy: first order, symplectic.
        SymplecticEuler = "symplectic-euler",
        /// Implicit midpoint on the body angular momentum with a Cayley orientation update.
        #[default]
        ImplicitMidpoint = "implicit-midpoint",
    }
}

/// The state of a rigid body (see the module for the frames).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidState {
    /// The centre of mass, world, m.
    pub position: DVec3,
    /// `world_from_body`, unit; the body axes are the principal axes.
    pub orientation: DQuat,
    /// World, m/s.
    pub velocity: DVec3,
    /// The angular momentum in the body frame, `Π = I ω_body`, kg m²/s.
    pub momentum_body: DVec3,
}

impl RigidState {
    /// A state from a world angular velocity (rad/s) and the principal moments.
    pub fn new(
        position: DVec3,
        orientation: DQuat,
        velocity: DVec3,
        angular_velocity_world: DVec3,
        inertia: DVec3,
    ) -> Self {
        let q = orientation.normalize();
        Self {
            position,
            orientation: q,
            velocity,
            momentum_body: inertia * (q.inverse() * angular_velocity_world),
        }
    }

    /// `ω_body = I⁻¹ Π`, rad/s.
    pub fn angular_velocity_body(&self, inertia: DVec3) -> DVec3 {
        self.momentum_body / inertia
    }

    /// `ω = R I⁻¹ Π`, world, rad/s.
    pub fn angular_velocity_world(&self, inertia: DVec3) -> DVec3 {
        self.orientation * (self.momentum_body / inertia)
    }

    /// `L = R Π`, world, kg m²/s (about the centre of mass).
    pub fn angular_momentum_world(&self) -> DVec3 {
        self.orientation * self.momentum_body
    }

    /// `½ m |v|² + ½ Π·I⁻¹Π`, J.
    pub fn kinetic_energy(&self, mass: f64, inertia: DVec3) -> f64 {
        0.5 * mass * self.velocity.length_squared() + self.rotational_energy(inertia)
    }

    /// `½ Π·I⁻¹Π`, J.
    pub fn rotational_energy(&self, inertia: DVec3) -> f64 {
        0.5 * self.momentum_body.dot(self.momentum_body / inertia)
    }
}

/// `q ⊗ (0, v)`: the quaternion product with a pure quaternion.
fn mul_pure(q: DQuat, v: DVec3) -> DQuat {
    q * DQuat::from_xyzw(v.x, v.y, v.z, 0.0)
}

/// The Cayley map of the rotation vector `w` as a unit quaternion: `cay(W)` is the rotation by
/// `2 atan(|w|/2)` about `w`, the quaternion `(1, w/2) / √(1 + |w/2|²)`.
pub fn cayley(w: DVec3) -> DQuat {
    let h = 0.5 * w;
    let n = (1.0 + h.length_squared()).sqrt();
    DQuat::from_xyzw(h.x / n, h.y / n, h.z / n, 1.0 / n)
}

/// The cross-product matrix `[a]×` (`[a]× b = a × b`).
pub(crate) fn skew(a: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, a.z, -a.y),
        DVec3::new(-a.z, 0.0, a.x),
        DVec3::new(a.y, -a.x, 0.0),
    )
}

/// The most Newton iterations of the implicit midpoint solve (it converges quadratically; with
/// `h|ω|` ≲ 0.1 in 3–4 iterations).
pub const MAX_NEWTON_ITERATIONS: usize = 30;

/// The implicit midpoint step of Euler's free equations: `Π'` with
/// `Π' = Π + h Π̄ × I⁻¹Π̄`, to rounding, and the midpoint body angular velocity `ω̄ = I⁻¹Π̄`.
pub fn midpoint_momentum(pi: DVec3, inertia: DVec3, h: f64) -> (DVec3, DVec3) {
    let inv = inertia.recip();
    // Start from the explicit step.
    let mut x = pi + h * pi.cross(pi * inv);
    let mut last = f64::INFINITY;
    for _ in 0..MAX_NEWTON_ITERATIONS {
        let m = 0.5 * (pi + x);
        let w = m * inv;
        let f = x - pi - h * m.cross(w);
        // d/dm (m × I⁻¹m) = −[w]× + [m]× I⁻¹, and dm/dx = ½.
        let j = DMat3::IDENTITY - (0.5 * h) * (skew(m) * DMat3::from_diagonal(inv) - skew(w));
        let delta = j.inverse() * f;
        let size = delta.length();
        x -= delta;
        // Converged to rounding, or no longer improving (rounding noise).
        if size <= 1e-16 * x.length() || size >= last {
            break;
        }
        last = size;
    }
    (x, 0.5 * (pi + x) * inv)
}

/// One free rotation step of length `h` (no torque): the new orientation and body momentum.
pub fn rotate_free(
    integrator: Integrator,
    inertia: DVec3,
    q: DQuat,
    pi: DVec3,
    h: f64,
) -> (DQuat, DVec3) {
    match integrator {
        Integrator::ExplicitEuler => {
            let w = pi / inertia;
            let pi1 = pi + h * pi.cross(w);
            let q1 = q + mul_pure(q, w) * (0.5 * h);
            (q1.normalize(), pi1)
        }
        Integrator::SymplecticEuler => {
            let mut q = q;
            let mut pi = pi;
            for axis in 0..3 {
                // The flow of Πᵢ²/2Iᵢ: the body turns about its axis i at the rate Πᵢ/Iᵢ, and Π
                // (in the body) turns the opposite way, so that RΠ stays.
                let e = DVec3::AXES[axis];
                let angle = pi[axis] / inertia[axis] * h;
                let turn = DQuat::from_axis_angle(e, angle);
                pi = turn.inverse() * pi;
                q *= turn;
            }
            (q.normalize(), pi)
        }
        Integrator::ImplicitMidpoint => {
            let (pi1, w) = midpoint_momentum(pi, inertia, h);
            ((q * cayley(h * w)).normalize(), pi1)
        }
    }
}

/// One rotation step with torques (world, N m) `tau0` at the start and `tau1` at the end,
/// Strang-split around [`rotate_free`].
pub fn rotate(
    integrator: Integrator,
    inertia: DVec3,
    q: DQuat,
    pi: DVec3,
    h: f64,
    tau0: DVec3,
    tau1: DVec3,
) -> (DQuat, DVec3) {
    let pi = if tau0 == DVec3::ZERO {
        pi
    } else {
        pi + q.inverse() * (0.5 * h * tau0)
    };
    let (q1, pi1) = rotate_free(integrator, inertia, q, pi, h);
    let pi1 = if tau1 == DVec3::ZERO {
        pi1
    } else {
        pi1 + q1.inverse() * (0.5 * h * tau1)
    };
    (q1, pi1)
}

/// The translation step under the constant acceleration `a`: `(x + v h + ½ a h², v + a h)`.
pub fn translate(x: DVec3, v: DVec3, a: DVec3, h: f64) -> (DVec3, DVec3) {
    (x + v * h + a * (0.5 * h * h), v + a * h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        assert_eq!(
            Integrator::NAMES,
            ["explicit-euler", "symplectic-euler", "implicit-midpoint"]
        );
        assert_eq!(Integrator::default(), Integrator::ImplicitMidpoint);
        assert_eq!(
            "symplectic-euler".parse::<Integrator>().unwrap(),
            Integrator::SymplecticEuler
        );
        assert!("rk4".parse::<Integrator>().is_err());
    }

    #[test]
    fn cayley_is_the_rotation_by_twice_atan_half() {
        let w = DVec3::new(0.3, -0.2, 0.5);
        let angle = 2.0 * (w.length() / 2.0).atan();
        let q = DQuat::from_axis_angle(w.normalize(), angle);
        assert!(crate::interp::rotation::angle_between(cayley(w), q) < 1e-15);
        // As a matrix, (I − Ŵ/2)⁻¹(I + Ŵ/2).
        let m = (DMat3::IDENTITY - 0.5 * skew(w)).inverse() * (DMat3::IDENTITY + 0.5 * skew(w));
        let qm = DMat3::from_quat(cayley(w));
        for c in 0..3 {
            assert!((m.col(c) - qm.col(c)).length() < 1e-15);
        }
    }

    #[test]
    fn midpoint_solves_its_equation_to_rounding() {
        let inertia = DVec3::new(1.0, 2.0, 3.0);
        let pi = DVec3::new(0.3, 4.0, 1.0);
        let h = 0.05;
        let (x, w) = midpoint_momentum(pi, inertia, h);
        let m = 0.5 * (pi + x);
        let r = x - pi - h * m.cross(m / inertia);
        assert!(r.length() < 1e-15 * pi.length(), "{r}");
        assert!((w - m / inertia).length() < 1e-15);
        assert!((x.length() - pi.length()).abs() < 1e-14);
    }

    #[test]
    fn translation_is_the_exact_parabola() {
        let (x0, v0, a) = (
            DVec3::new(0.0, 2.0, 0.0),
            DVec3::new(1.0, 3.0, 0.0),
            -9.81 * DVec3::Y,
        );
        let (mut x, mut v) = (x0, v0);
        let h = 1.0 / 240.0;
        for _ in 0..240 {
            (x, v) = translate(x, v, a, h);
        }
        let exact = x0 + v0 + 0.5 * a;
        assert!((x - exact).length() < 1e-13, "{}", (x - exact).length());
        assert!((v - (v0 + a)).length() < 1e-13);
    }
}
