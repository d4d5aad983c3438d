//! Inverse kinematics of one serial chain: the joint rotations that bring an end effector to a
//! target point. Layer 1: glam and `interp` only; nothing of scenes (the scene hands over the
//! chain's rest geometry at a frame and applies the rotations it gets back).
//!
//! The chain, root first: `world_from_end = base · Δ₀ · link₀ · Δ₁ · link₁ ⋯ Δ_{m−1}` applied to
//! the end point `end` (in the last joint's frame). `base` is the root's frame before its solved
//! rotation (its parent's world, its translate and its rest rotation); `link_j` takes joint
//! `j + 1`'s frame (before its rotation) into joint `j`'s (its scale, the next joint's translate
//! and rest rotation); `Δ_j` is the solved rotation, a ball joint (any rotation) or a hinge about a
//! fixed axis of the joint's rest frame, optionally within limits. At `Δ = I` the chain is at
//! rest.
//!
//! Three solvers ([`IkSolver`]), each iterated from the rest pose:
//! - `jacobian-transpose`: gradient descent on `½|target − end|²`, `δθ = a Jᵀe` with Buss's step
//!   `a = ⟨e, JJᵀe⟩ / |JJᵀe|²` (the lecture's "following the steepest slope"; Buss 2004,
//!   "Introduction to inverse kinematics with Jacobian transpose, pseudoinverse and damped least
//!   squares methods");
//! - `damped-least-squares` (the default): Levenberg–Marquardt, `δθ = Jᵀ(JJᵀ + Λ)⁻¹e`, with
//!   Nakamura & Hanafusa's (1986) damping `λ² = λ₀²(1 − σ/σ₀)²` on each singular direction
//!   below `σ₀` and none above (`damped_solve`), so it is Gauss–Newton (quadratic convergence)
//!   away from singularities and stays finite at them;
//! - `ccd`: cyclic coordinate descent (Wang & Chen 1991), each joint from the end to the root
//!   turned to point the end at the target.
//!
//! Every step is clamped to [`MAX_STEP`] radians per joint (Buss's clamping), and hinge angles
//! are clamped to their limits after every step, so limits hold exactly.

use glam::{DAffine3, DMat3, DQuat, DVec3};

use crate::interp::named::named_enum;
use crate::interp::rotation::quat_from_rotvec;
use crate::sim::inertia::symmetric_eigen;

named_enum! {
    /// How a chain is solved. The names are the scene file's.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
    pub enum IkSolver("ik solver") {
        /// Gradient descent on `½|target − end|²` (the Jacobian transpose).
        JacobianTranspose = "jacobian-transpose",
        /// Levenberg–Marquardt with Nakamura's damping.
        #[default]
        DampedLeastSquares = "damped-least-squares",
        /// Cyclic coordinate descent.
        Ccd = "ccd",
    }
}

/// The largest turn of one joint in one iteration, radians.
pub const MAX_STEP: f64 = 0.5;
/// The most iterations a chain may ask for.
pub const MAX_ITERATIONS: usize = 10_000;
/// The most joints in a chain.
pub const MAX_JOINTS: usize = 64;

/// A hinge: turns about `axis` (a unit vector of the joint's rest frame) by an angle within
/// `limits` (radians, `lo ≤ hi`; none: any angle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hinge {
    pub axis: DVec3,
    pub limits: Option<(f64, f64)>,
}

/// One joint: a ball joint (`hinge: None`) or a hinge.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Joint {
    pub hinge: Option<Hinge>,
}

/// The chain's rest geometry at one instant (module docs).
#[derive(Debug, Clone, Copy)]
pub struct ChainPose<'a> {
    pub base: DAffine3,
    /// One fewer than the joints.
    pub links: &'a [DAffine3],
    pub end: DVec3,
}

/// How hard to try.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    pub solver: IkSolver,
    /// Iterations at most (a CCD iteration is one sweep over the joints).
    pub max_iterations: usize,
    /// Stop once the end is this close to the target (scene units).
    pub tolerance: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            solver: IkSolver::DampedLeastSquares,
            max_iterations: 100,
            tolerance: 1e-9,
        }
    }
}

/// The solved chain.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// `Δ_j` per joint, in the joint's rest frame (right-multiplied onto its rest rotation).
    pub rotations: Vec<DQuat>,
    /// Hinge angles (radians; 0 for ball joints).
    pub angles: Vec<f64>,
    pub iterations: usize,
    /// `|target − end|` at the solution.
    pub residual: f64,
}

/// The solver's state: a rotation per joint and a hinge angle.
struct State<'a> {
    joints: &'a [Joint],
    pose: &'a ChainPose<'a>,
    rot: Vec<DQuat>,
    angle: Vec<f64>,
    /// `world_from_joint_j` after its rotation.
    frames: Vec<DAffine3>,
    /// The end point in joint `j`'s frame (after its rotation).
    local_end: Vec<DVec3>,
}

impl<'a> State<'a> {
    fn new(joints: &'a [Joint], pose: &'a ChainPose<'a>) -> Self {
        let m = joints.len();
        let mut s = Self {
            joints,
            pose,
            rot: vec![DQuat::IDENTITY; m],
            angle: vec![0.0; m],
            frames: vec![DAffine3::IDENTITY; m],
            local_end: vec![DVec3::ZERO; m],
        };
        s.forward();
        s
    }

    /// Forward kinematics: the frames and the end point in each; returns the end in world.
    fn forward(&mut self) -> DVec3 {
        let m = self.joints.len();
        let mut f = self.pose.base;
        for j in 0..m {
            if j > 0 {
                f *= self.pose.links[j - 1];
            }
            f *= DAffine3::from_quat(self.rot[j]);
            self.frames[j] = f;
        }
        let mut v = self.pose.end;
        for j in (0..m).rev() {
            self.local_end[j] = v;
            if j > 0 {
                v = self.pose.links[j - 1].transform_point3(self.rot[j] * v);
            }
        }
        self.end()
    }

    fn end(&self) -> DVec3 {
        let m = self.joints.len();
        self.frames[m - 1].transform_point3(self.local_end[m - 1])
    }

    /// Degrees of freedom of joint `j` (3 for a ball, 1 for a hinge).
    fn dofs(&self, j: usize) -> usize {
        if self.joints[j].hinge.is_some() { 1 } else { 3 }
    }

    /// The Jacobian's columns (world-space end velocity per unit of each joint's turn).
    fn jacobian(&self, cols: &mut Vec<DVec3>) {
        cols.clear();
        for (j, joint) in self.joints.iter().enumerate() {
            let (l, v) = (self.frames[j].matrix3, self.local_end[j]);
            match joint.hinge {
                Some(h) => cols.push(l * h.axis.cross(v)),
                None => cols.extend([DVec3::X, DVec3::Y, DVec3::Z].map(|e| l * e.cross(v))),
            }
        }
    }

    /// Applies a step (one value per degree of freedom), clamped to [`MAX_STEP`] per joint.
    fn apply(&mut self, step: &[f64]) {
        let mut scale: f64 = 1.0;
        let mut k = 0;
        for j in 0..self.joints.len() {
            let n = self.dofs(j);
            let len = step[k..k + n].iter().map(|x| x * x).sum::<f64>().sqrt();
            if len > MAX_STEP {
                scale = scale.min(MAX_STEP / len);
            }
            k += n;
        }
        let mut k = 0;
        for j in 0..self.joints.len() {
            match self.joints[j].hinge {
                Some(_) => {
                    self.turn_hinge(j, step[k] * scale);
                    k += 1;
                }
                None => {
                    let w = DVec3::new(step[k], step[k + 1], step[k + 2]) * scale;
                    self.rot[j] = (self.rot[j] * quat_from_rotvec(w)).normalize();
                    k += 3;
                }
            }
        }
    }

    /// Turns hinge `j` by `delta`, within its limits.
    fn turn_hinge(&mut self, j: usize, delta: f64) {
        let h = self.joints[j].hinge.expect("a hinge");
        let mut a = self.angle[j] + delta;
        if let Some((lo, hi)) = h.limits {
            a = a.clamp(lo, hi);
        }
        self.angle[j] = a;
        self.rot[j] = DQuat::from_axis_angle(h.axis, a);
    }

    /// A length scale of the chain: the sum of its links' and end's distances.
    fn reach(&self) -> f64 {
        self.pose
            .links
            .iter()
            .map(|l| l.translation.length())
            .sum::<f64>()
            + self.pose.end.length()
    }
}

/// Solves the chain for `target` from the rest pose. Never fails and never returns a
/// non-finite rotation: a step that would is not taken.
///
/// Preconditions: `pose.links.len() + 1 == joints.len()`, at least one joint, hinge axes unit,
/// limits ordered, settings within their limits (the loader checks them).
pub fn solve(
    joints: &[Joint],
    pose: &ChainPose,
    target: DVec3,
    settings: &IkSettings,
) -> IkSolution {
    assert!(!joints.is_empty() && pose.links.len() + 1 == joints.len());
    let mut s = State::new(joints, pose);
    let reach = s.reach().max(1e-300);
    let dofs: usize = (0..joints.len()).map(|j| s.dofs(j)).sum();
    let mut cols = Vec::with_capacity(dofs);
    let mut step = vec![0.0; dofs];
    let mut end = s.end();
    let mut iterations = 0;
    while iterations < settings.max_iterations {
        let e = target - end;
        if !(e.length() > settings.tolerance) {
            break;
        }
        let saved = (s.rot.clone(), s.angle.clone());
        match settings.solver {
            IkSolver::Ccd => ccd_sweep(&mut s, target),
            IkSolver::JacobianTranspose | IkSolver::DampedLeastSquares => {
                s.jacobian(&mut cols);
                let jjt = cols.iter().fold(DMat3::ZERO, |acc, c| acc + outer(*c, *c));
                let y = if settings.solver == IkSolver::DampedLeastSquares {
                    damped_solve(&jjt, e, reach)
                } else {
                    let je = jjt * e;
                    let denom = je.length_squared();
                    if denom > 0.0 {
                        e * (e.dot(je) / denom)
                    } else {
                        e
                    }
                };
                for (x, c) in step.iter_mut().zip(&cols) {
                    *x = c.dot(y);
                }
                if step.iter().all(|x| x.is_finite()) {
                    s.apply(&step);
                }
            }
        }
        let new_end = s.forward();
        iterations += 1;
        if !new_end.is_finite() || s.rot.iter().any(|q| !q.is_finite()) {
            (s.rot, s.angle) = saved;
            end = s.forward();
            break;
        }
        end = new_end;
    }
    IkSolution {
        residual: (target - end).length(),
        rotations: s.rot,
        angles: s.angle,
        iterations,
    }
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// The damped least-squares solve `y = (JJᵀ + Λ)⁻¹ e`, with the damping chosen per singular
/// direction of `JJᵀ = Σ σᵢ² uᵢuᵢᵀ`: Nakamura & Hanafusa's (1986) form `λᵢ² = λ₀² (1 − σᵢ/σ₀)²`
/// below `σ₀`, none above (so away from singularities the step is Gauss–Newton's, which converges
/// quadratically), applied to each small singular value rather than to the manipulability
/// `√det(JJᵀ)`, which vanishes for every chain with fewer than three independent directions (a
/// planar arm) and would damp it everywhere (Chiaverini 1997's selective filtering). The error
/// is clamped to `D_max` first (Buss & Kim 2005). `σ₀ = reach / 10`, `λ₀ = reach / 2`,
/// `D_max = reach / 4`: near a stretched chain, the bending mode then shrinks monotonically
/// (the damped step's gain on it, about `|e| / (reach λ₀²)`, stays below one).
fn damped_solve(jjt: &DMat3, e: DVec3, reach: f64) -> DVec3 {
    let d_max = 0.25 * reach;
    let e = if e.length() > d_max {
        e * (d_max / e.length())
    } else {
        e
    };
    let (sigma0, lambda0) = (0.1 * reach, 0.5 * reach);
    let (mu, u) = symmetric_eigen(jjt);
    let mut y = DVec3::ZERO;
    for i in 0..3 {
        let ui = u.col(i);
        let sigma = mu[i].max(0.0).sqrt();
        let damping = if sigma < sigma0 {
            let k = 1.0 - sigma / sigma0;
            lambda0 * lambda0 * k * k
        } else {
            0.0
        };
        let denom = mu[i].max(0.0) + damping;
        if denom > 0.0 {
            y += ui * (ui.dot(e) / denom);
        }
    }
    y
}

/// One CCD sweep, last joint first: each joint turned so the end points at the target as
/// nearly as its freedom allows (a hinge within its plane and limits). Not clamped: each turn
/// is the exact optimum for that one joint.
fn ccd_sweep(s: &mut State, target: DVec3) {
    for j in (0..s.joints.len()).rev() {
        s.forward();
        let u = s.local_end[j];
        let w = s.frames[j].inverse().transform_point3(target);
        match s.joints[j].hinge {
            Some(h) => {
                let up = u - h.axis * h.axis.dot(u);
                let wp = w - h.axis * h.axis.dot(w);
                if up.length_squared() > 0.0 && wp.length_squared() > 0.0 {
                    let angle = h.axis.dot(up.cross(wp)).atan2(up.dot(wp));
                    s.turn_hinge(j, angle);
                }
            }
            None => {
                if u.length_squared() > 0.0 && w.length_squared() > 0.0 {
                    let q = DQuat::from_rotation_arc(u.normalize(), w.normalize());
                    s.rot[j] = (s.rot[j] * q).normalize();
                }
            }
        }
    }
}

#[cfg(test)]
mod tests;
