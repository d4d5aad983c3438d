//! One step of a cloth: the forces (gravity, air damping, springs, wind), Baraff & Witkin's
//! linearised backward Euler, symplectic Euler, the pins and the collisions at the step's end;
//! and the symplectic integrator's stability limit.
//!
//! **Implicit Euler** (Baraff & Witkin 1998, eq. 6): with `f₀ = f(x₀, v₀)`, the step solves
//! `(M − h ∂f/∂v − h² ∂f/∂x) Δv = h (f₀ + h ∂f/∂x v₀)`, then `v₁ = v₀ + Δv`,
//! `x₁ = x₀ + h v₁`. Pinned particles get the `Δv` that lands them on their target, and the
//! filtered conjugate gradient ([`super::pcg`]) solves for the others.
//!
//! **Contacts** in the implicit step are Baraff & Witkin's constraints (§5): a particle that
//! starts the step on a collider (within its thickness and [`CONTACT_SLACK`]) or would reach
//! the thickness during the step at its present velocity (a speculative contact), and is not
//! moving away, has its normal velocity prescribed and filtered out of the solve: the
//! surface's normal velocity, less the gap to the thickness over the step, so the particle
//! lands on the thickness and is never pushed out faster than the surface moves. The contact
//! impulse is what that direction needed beyond the forces, `J = A Δv − b` (minus the solve's
//! residual). A contact that pulls (`J·n < 0`) is released and the system solved again; the
//! others get Coulomb friction from `J·n` (the tangential velocity loses up to `μ J·n / m`).
//! What still ends a step inside a collider is moved out at its end (`Stepper::collide`); with
//! speculative contacts that is rare, which matters: each such move strains the springs
//! without any velocity change, and on the drape it put in about as much energy per step as
//! the implicit step took out, so the cloth never came to rest.
//!
//! **Symplectic Euler**: `v₁ = v₀ + h M⁻¹ f(x₀, v₀)`, `x₁ = x₀ + h v₁`. For a damped
//! oscillator `ẍ = −ω² x − γ ẋ` it is stable when `h² ω² + 2 h γ < 4` (the Jury conditions of
//! its characteristic polynomial `λ² − (2 − hγ − h²ω²) λ + (1 − hγ)`), which is `h < 2/ω`
//! without damping. [`symplectic_limit`] takes the largest `ω²` of the cloth at rest, the
//! largest eigenvalue of `M^{-1/2} K M^{-1/2}` over the free particles by power iteration
//! ([`POWER_ITERATIONS`], from a fixed start: deterministic), raised by [`OMEGA_MARGIN`] for
//! the transverse stiffness stretched springs add in motion and for the iteration's
//! shortfall, and never above Gershgorin's bound (row `i`: `2 Σ k / mᵢ` over the springs at
//! particle `i`, each spring's block having norm at most `k`); with
//! `γ = damping · ω² + air_damping` (Rayleigh damping shares the stiffness's modes).

use glam::{DAffine3, DMat3, DVec3};

use super::pcg::{BlockMatrix, Filter, Pcg, Solve, residual};
use super::springs::evaluate;
use super::{CG_TOLERANCE, Cloth, ClothIntegrator, MAX_CG_ITERATIONS, Obstacle};
use crate::sim::collide::Collider;

/// A particle within `thickness × (1 + CONTACT_SLACK)` of a collider at a step's start is in
/// contact: sliding over a curved surface lifts a particle off it by `dx² / 2r`, which must not
/// break the contact (and with it the friction) every other step.
pub const CONTACT_SLACK: f64 = 0.1;

/// Power iterations of [`symplectic_limit`]'s eigenvalue estimate.
pub const POWER_ITERATIONS: usize = 300;
/// The factor on the estimated `ω_max²` (see the module).
pub const OMEGA_MARGIN: f64 = 1.1;

/// The longest stable symplectic Euler step of `cloth`, s (see the module); infinite when
/// nothing is free to oscillate.
pub fn symplectic_limit(cloth: &Cloth) -> f64 {
    let omega2 = largest_omega2(cloth);
    if !(omega2 > 0.0) {
        return f64::INFINITY;
    }
    let gamma = cloth.damping * omega2 + cloth.air_damping;
    (-gamma + (gamma * gamma + 4.0 * omega2).sqrt()) / omega2
}

/// `ω_max²` of the cloth at rest with [`OMEGA_MARGIN`], capped by Gershgorin's bound.
pub fn largest_omega2(cloth: &Cloth) -> f64 {
    let n = cloth.positions.len();
    let mut pinned = vec![false; n];
    for &p in &cloth.pins {
        pinned[p as usize] = true;
    }
    let mut row = vec![0.0; n];
    for s in &cloth.springs {
        row[s.a as usize] += 2.0 * s.k;
        row[s.b as usize] += 2.0 * s.k;
    }
    let gershgorin = (0..n)
        .filter(|&i| !pinned[i])
        .map(|i| row[i] / cloth.masses[i])
        .fold(0.0, f64::max);
    if !(gershgorin > 0.0) {
        return 0.0;
    }
    // The springs' blocks at rest (no transverse term), and M^{-1/2}.
    let x = &cloth.positions;
    let blocks: Vec<DMat3> = cloth
        .springs
        .iter()
        .map(|s| {
            evaluate(
                s,
                x[s.a as usize],
                x[s.b as usize],
                DVec3::ZERO,
                DVec3::ZERO,
                0.0,
            )
            .1
        })
        .collect();
    let scale: Vec<f64> = cloth.masses.iter().map(|m| 1.0 / m.sqrt()).collect();
    // A fixed start with every mode in it (a scrambled sequence, not symmetric).
    let mut y: Vec<DVec3> = (0..n)
        .map(|i| {
            let f = |k: u64| {
                let h = (i as u64 * 3 + k + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                (h >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            if pinned[i] {
                DVec3::ZERO
            } else {
                DVec3::new(f(0), f(1), f(2))
            }
        })
        .collect();
    let mut z = vec![DVec3::ZERO; n];
    let mut lambda = 0.0;
    for _ in 0..POWER_ITERATIONS {
        let norm = y.iter().map(|v| v.length_squared()).sum::<f64>().sqrt();
        if !(norm > 0.0) {
            break;
        }
        for v in y.iter_mut() {
            *v /= norm;
        }
        z.iter_mut().for_each(|v| *v = DVec3::ZERO);
        for (s, k) in cloth.springs.iter().zip(&blocks) {
            let (a, b) = (s.a as usize, s.b as usize);
            let f = *k * (scale[a] * y[a] - scale[b] * y[b]);
            z[a] += f;
            z[b] -= f;
        }
        for i in 0..n {
            z[i] = if pinned[i] {
                DVec3::ZERO
            } else {
                scale[i] * z[i]
            };
        }
        lambda = y.iter().zip(&z).map(|(a, b)| a.dot(*b)).sum::<f64>();
        std::mem::swap(&mut y, &mut z);
    }
    (OMEGA_MARGIN * lambda).min(gershgorin)
}

/// The state of a cloth at time `t`.
#[derive(Debug, Clone, PartialEq)]
pub struct ClothState {
    pub t: f64,
    /// Positions, world, m.
    pub x: Vec<DVec3>,
    /// Velocities, world, m/s.
    pub v: Vec<DVec3>,
}

impl ClothState {
    /// `½ Σ m |v|²`, J.
    pub fn kinetic_energy(&self, masses: &[f64]) -> f64 {
        self.v
            .iter()
            .zip(masses)
            .map(|(v, m)| 0.5 * m * v.length_squared())
            .sum()
    }

    /// The fastest particle's speed, m/s.
    pub fn max_speed(&self) -> f64 {
        self.v.iter().map(|v| v.length()).fold(0.0, f64::max)
    }
}

/// What a cloth moves among: gravity, static colliders and moving obstacles.
#[derive(Debug, Clone, Copy)]
pub struct Surroundings<'a> {
    /// m/s², world.
    pub gravity: DVec3,
    pub colliders: &'a [Collider],
    pub obstacles: &'a [Obstacle],
}

/// Steps one cloth; holds every buffer a step needs, so stepping allocates nothing.
pub struct Stepper<'a> {
    cloth: &'a Cloth,
    around: Surroundings<'a>,
    pinned: Vec<bool>,
    /// This step's constraints, and each contact's normal and surface velocity.
    filters: Vec<Filter>,
    contacts: Vec<Option<(DVec3, DVec3)>>,
    /// Each pin's position in the anchor's frame (or in the world without an anchor).
    pin_local: Vec<DVec3>,
    force: Vec<DVec3>,
    rhs: Vec<DVec3>,
    dv: Vec<DVec3>,
    matrix: BlockMatrix,
    /// Each spring's `h² K + h C` of the current step.
    pcg: Pcg,
    /// The obstacles as colliders at the step's start and end.
    before: Vec<Collider>,
    after: Vec<Collider>,
    /// The largest number of conjugate gradient iterations of any step so far.
    pub max_iterations: usize,
    /// The largest final relative residual of any step so far.
    pub max_residual: f64,
}

impl<'a> Stepper<'a> {
    /// A stepper of `cloth` (validated) among `around`.
    pub fn new(cloth: &'a Cloth, around: Surroundings<'a>) -> Stepper<'a> {
        let n = cloth.positions.len();
        let mut pinned = vec![false; n];
        for &p in &cloth.pins {
            pinned[p as usize] = true;
        }
        let anchor_from_world = cloth
            .anchor
            .as_ref()
            .map(|a| a(0.0).inverse())
            .unwrap_or(DAffine3::IDENTITY);
        let pin_local = cloth
            .pins
            .iter()
            .map(|&p| anchor_from_world.transform_point3(cloth.positions[p as usize]))
            .collect();
        Stepper {
            cloth,
            around,
            filters: vec![Filter::Free; n],
            contacts: vec![None; n],
            pinned,
            pin_local,
            force: vec![DVec3::ZERO; n],
            rhs: vec![DVec3::ZERO; n],
            dv: vec![DVec3::ZERO; n],
            matrix: BlockMatrix {
                diagonal: vec![DMat3::ZERO; n],
                pairs: cloth.springs.iter().map(|s| (s.a, s.b)).collect(),
                off: vec![DMat3::ZERO; cloth.springs.len()],
            },
            pcg: Pcg::new(n),
            before: Vec::with_capacity(around.obstacles.len()),
            after: Vec::with_capacity(around.obstacles.len()),
            max_iterations: 0,
            max_residual: 0.0,
        }
    }

    /// The state at t = 0: the cloth's positions, at rest.
    pub fn initial(&self) -> ClothState {
        ClothState {
            t: 0.0,
            x: self.cloth.positions.clone(),
            v: vec![DVec3::ZERO; self.cloth.positions.len()],
        }
    }

    /// Advances `state` by `h` seconds to `t_end` (given rather than summed, so that step
    /// boundaries are exact), with the cloth's integrator.
    pub fn step(&mut self, state: &mut ClothState, h: f64, t_end: f64) {
        match self.cloth.integrator {
            ClothIntegrator::ImplicitEuler => self.implicit(state, h, t_end),
            ClothIntegrator::SymplecticEuler => self.symplectic(state, h, t_end),
        }
        self.collide(state, h, t_end);
        state.t = t_end;
    }

    /// Where pin `k` is at `t`.
    fn pin_target(&self, k: usize, t: f64) -> DVec3 {
        match &self.cloth.anchor {
            Some(a) => a(t).transform_point3(self.pin_local[k]),
            None => self.pin_local[k],
        }
    }

    /// `self.force = f(x, v, t)`; with `jacobian`, also the step's matrix
    /// `M (1 + h air) + h C + h² K` into `self.matrix` and `−h K v` added to the force.
    fn forces(&mut self, state: &ClothState, jacobian: Option<f64>) {
        let c = self.cloth;
        let g = self.around.gravity;
        for i in 0..c.positions.len() {
            let m = c.masses[i];
            self.force[i] = m * g - c.air_damping * m * state.v[i];
            if let Some(h) = jacobian {
                self.matrix.diagonal[i] =
                    DMat3::from_diagonal(DVec3::splat(m * (1.0 + h * c.air_damping)));
            }
        }
        for (si, s) in c.springs.iter().enumerate() {
            let (a, b) = (s.a as usize, s.b as usize);
            let (f, k, d) = evaluate(s, state.x[a], state.x[b], state.v[a], state.v[b], c.damping);
            self.force[a] += f;
            self.force[b] -= f;
            if let Some(h) = jacobian {
                let block = h * h * k + h * d;
                self.matrix.diagonal[a] += block;
                self.matrix.diagonal[b] += block;
                self.matrix.off[si] = -block;
                // f₀ + h ∂f/∂x v₀, with ∂f/∂x = −K.
                let kv = h * (k * (state.v[a] - state.v[b]));
                self.force[a] -= kv;
                self.force[b] += kv;
            }
        }
        if let Some(w) = &c.wind {
            for tri in &c.triangles {
                let [a, b, d] = tri.map(|i| i as usize);
                let cross = (state.x[b] - state.x[a]).cross(state.x[d] - state.x[a]);
                let len = cross.length();
                if !(len > 0.0) {
                    continue;
                }
                let n = cross / len;
                let area = 0.5 * len;
                let centre = (state.x[a] + state.x[b] + state.x[d]) / 3.0;
                let v = (state.v[a] + state.v[b] + state.v[d]) / 3.0;
                let wind = (w.velocity)(centre, state.t);
                let f = (w.drag * area * (wind - v).dot(n) / 3.0) * n;
                for i in [a, b, d] {
                    self.force[i] += f;
                }
            }
        }
    }

    fn implicit(&mut self, state: &mut ClothState, h: f64, t_end: f64) {
        self.forces(state, Some(h));
        for i in 0..state.x.len() {
            self.rhs[i] = h * self.force[i];
            self.dv[i] = DVec3::ZERO;
            self.filters[i] = Filter::Free;
        }
        for k in 0..self.cloth.pins.len() {
            let p = self.cloth.pins[k] as usize;
            let target = self.pin_target(k, t_end);
            self.dv[p] = (target - state.x[p]) / h - state.v[p];
            self.filters[p] = Filter::Fixed;
        }
        self.find_contacts(state, h, t_end);
        for i in 0..state.x.len() {
            if let Some((n, surface)) = self.contacts[i] {
                self.filters[i] = Filter::Normal(n);
                self.dv[i] = (surface - state.v[i]).dot(n) * n;
            }
        }
        self.solve();
        // Release the contacts that pull, then solve again. The constraint's impulse is what the
        // prescribed direction needed beyond the forces: `A Δv = b + J`, so `J = −(b − A Δv)`.
        residual(&self.matrix, &self.rhs, &self.dv, &mut self.force);
        let mut released = false;
        for i in 0..state.x.len() {
            if let Some((n, _)) = self.contacts[i]
                && -self.force[i].dot(n) < 0.0
            {
                self.contacts[i] = None;
                self.filters[i] = Filter::Free;
                released = true;
            }
        }
        if released {
            self.solve();
            residual(&self.matrix, &self.rhs, &self.dv, &mut self.force);
        }
        let mu = self.cloth.friction;
        for i in 0..state.x.len() {
            state.v[i] += self.dv[i];
            if let Some((n, surface)) = self.contacts[i] {
                // Coulomb friction from the contact impulse J·n = −r·n.
                let impulse = (-self.force[i].dot(n)).max(0.0);
                let rel = state.v[i] - surface;
                let tangent = rel - rel.dot(n) * n;
                let len = tangent.length();
                let loss = mu * impulse / self.cloth.masses[i];
                state.v[i] -= if len > loss {
                    tangent * (loss / len)
                } else {
                    tangent
                };
            }
            state.x[i] += h * state.v[i];
        }
        self.land_pins(state, h, t_end);
    }

    fn solve(&mut self) {
        let Solve {
            iterations,
            relative_residual,
        } = self.pcg.solve(
            &self.matrix,
            &self.rhs,
            &self.filters,
            &mut self.dv,
            CG_TOLERANCE,
            MAX_CG_ITERATIONS,
        );
        self.max_iterations = self.max_iterations.max(iterations);
        self.max_residual = self.max_residual.max(relative_residual);
    }

    /// The free particles that start the step ending at `t_end` on a collider (within the
    /// thickness, up to rounding) and do not move away from it: their normal and the
    /// surface's velocity (the first such collider of each).
    fn find_contacts(&mut self, state: &ClothState, h: f64, t_end: f64) {
        let around = self.around;
        self.before.clear();
        self.after.clear();
        for o in around.obstacles {
            self.before.push(o.collider_at(t_end - h));
            self.after.push(o.collider_at(t_end));
        }
        let reach = self.cloth.thickness * (1.0 + CONTACT_SLACK);
        let th = self.cloth.thickness;
        for i in 0..state.x.len() {
            self.contacts[i] = None;
            if self.pinned[i] {
                continue;
            }
            let (x, v) = (state.x[i], state.v[i]);
            let touching = |c: &Collider, surface: DVec3| {
                let (d, n) = c.distance(x);
                let vn = (v - surface).dot(n);
                // Touching, or reaching the thickness within the step (speculative): the
                // normal velocity is prescribed to close the gap exactly, never to open it.
                let gap = d - th;
                (vn <= 0.0 && (d <= reach || gap + h * vn <= 0.0))
                    .then_some((n, surface - n * (gap.max(0.0) / h)))
            };
            let mut found = around
                .colliders
                .iter()
                .find_map(|c| touching(c, DVec3::ZERO));
            if found.is_none() {
                found = self
                    .before
                    .iter()
                    .zip(&self.after)
                    .find_map(|(b, a)| touching(b, (centre(a) - centre(b)) / h));
            }
            self.contacts[i] = found;
        }
    }

    fn symplectic(&mut self, state: &mut ClothState, h: f64, t_end: f64) {
        self.forces(state, None);
        for i in 0..state.x.len() {
            if !self.pinned[i] {
                state.v[i] += (h / self.cloth.masses[i]) * self.force[i];
                state.x[i] += h * state.v[i];
            }
        }
        self.land_pins(state, h, t_end);
    }

    /// Puts every pin exactly on its target at `t_end`, with the velocity that got it there.
    fn land_pins(&mut self, state: &mut ClothState, h: f64, t_end: f64) {
        for k in 0..self.cloth.pins.len() {
            let p = self.cloth.pins[k] as usize;
            let target = self.pin_target(k, t_end);
            let start = state.x[p] - h * state.v[p];
            state.v[p] = (target - start) / h;
            state.x[p] = target;
        }
    }

    /// Moves every free particle closer than the thickness to a collider out to the
    /// thickness, removes its approaching normal velocity relative to the collider and applies
    /// Coulomb friction to the rest (two passes, for particles between two colliders).
    fn collide(&mut self, state: &mut ClothState, h: f64, t_end: f64) {
        let around = self.around;
        if around.colliders.is_empty() && around.obstacles.is_empty() {
            return;
        }
        self.before.clear();
        self.after.clear();
        for o in around.obstacles {
            self.before.push(o.collider_at(t_end - h));
            self.after.push(o.collider_at(t_end));
        }
        let (th, mu) = (self.cloth.thickness, self.cloth.friction);
        for _pass in 0..2 {
            for i in 0..state.x.len() {
                if self.pinned[i] {
                    continue;
                }
                for c in around.colliders {
                    resolve(&mut state.x[i], &mut state.v[i], c, DVec3::ZERO, th, mu);
                }
                for (before, after) in self.before.iter().zip(&self.after) {
                    let surface = (centre(after) - centre(before)) / h;
                    resolve(&mut state.x[i], &mut state.v[i], after, surface, th, mu);
                }
            }
        }
    }
}

/// The centre of a sphere or box collider (the origin for the others, which do not move).
fn centre(c: &Collider) -> DVec3 {
    match c {
        Collider::Sphere { centre, .. } | Collider::Box { centre, .. } => *centre,
        _ => DVec3::ZERO,
    }
}

/// One particle against one collider moving at `surface` velocity (see `Stepper::collide`).
#[inline]
fn resolve(
    x: &mut DVec3,
    v: &mut DVec3,
    c: &Collider,
    surface: DVec3,
    thickness: f64,
    friction: f64,
) {
    let (d, n) = c.distance(*x);
    if !(d < thickness) {
        return;
    }
    *x += (thickness - d) * n;
    let rel = *v - surface;
    let vn = rel.dot(n);
    if vn < 0.0 {
        let tangent = rel - vn * n;
        let len = tangent.length();
        let loss = friction * -vn;
        let tangent = if len > loss {
            tangent * (1.0 - loss / len)
        } else {
            DVec3::ZERO
        };
        *v = surface + tangent;
    }
}
