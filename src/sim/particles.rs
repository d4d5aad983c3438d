//! Particle systems: an [`Emitter`] gives birth to up to [`MAX_PARTICLES`] point masses (a
//! burst at t = 0 or a steady rate), each with a random place in the birth region and a random
//! velocity in a cone; they fall under gravity with linear drag, bounce off the static
//! [`Collider`]s with restitution and Coulomb friction, and die at the end of their lifetime.
//! [`bake`] steps them at the fixed step from t = 0 and keeps their positions at given sample
//! times (the frames), as a [`ParticleBake`].
//!
//! - **Randomness is hash-keyed**: every random number is a hash of (seed, particle, dimension)
//!   (the Murmur3 finalizer chained, as the renderer's sampler), so a particle's life does not
//!   depend on how many others there are, on the order they are stepped in, or on threads.
//! - **Motion.** Between collisions a particle moves exactly under gravity `g` and linear drag
//!   `−k v` (per unit mass): `v(τ) = v∞ + (v₀ − v∞) e^{−kτ}` with `v∞ = g / k`, and its
//!   integral (`x₀ + v₀τ + ½gτ²` when `k = 0`). Step boundaries are at `n h` exactly.
//! - **Collisions** are resolved at the end of each step (and of each partial advance to a
//!   sample time): a particle of radius `r` whose centre is within `r` of a collider
//!   ([`Collider::distance`]) is moved out along the normal; an approaching normal velocity is
//!   reversed and scaled by the restitution (and zeroed when slower than the speed gravity adds
//!   in two steps, so that resting particles stay put instead of jittering), and the tangential
//!   velocity loses `μ (1 + e) |v_n|` (Coulomb, stopping at rest). A particle can therefore pass
//!   through a collider thinner than the distance it moves in one step.
//! - **Samples.** The state at a sample time `τ` between two steps is the state of the step
//!   before advanced by `τ − t_n` on a copy: the stepping itself never depends on the sample
//!   times, so the same particles at 24 and at 30 fps follow the same paths.
//! - **Storage.** Particle `k` is born at `k / rate` (or 0) and lives for `lifetime`, so the
//!   live particles at any time are a contiguous range of ids: a sample stores the range's start
//!   and one `f32` position per live particle (12 bytes), nothing else.
//!
//! Particles do not collide with each other.

use glam::{DAffine3, DVec3};
use thiserror::Error;

use super::collide::Collider;

/// The most particles of one emitter.
pub const MAX_PARTICLES: u32 = 1_048_576;
/// The most stored particle positions of one bake (live particles summed over the samples):
/// 12 bytes each, 1.2 GB at the limit.
pub const MAX_PARTICLE_SAMPLES: u64 = 100_000_000;
/// The most particle-steps of one bake (particles born × steps they live).
pub const MAX_PARTICLE_STEPS: u64 = 2_000_000_000;

/// When particles are born.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Birth {
    /// Particle `k` at `k / rate` seconds (particles per second, positive).
    Rate(f64),
    /// All at t = 0.
    Burst,
}

/// Where particles are born, in the emitter's space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Region {
    /// At the origin.
    Point,
    /// Uniformly on the disc of `radius` about the origin in the xz-plane (as the disk shape).
    Disc { radius: f64 },
    /// Uniformly in the box `|p| ≤ half_size`.
    Box { half_size: DVec3 },
}

/// A particle system: how many, how big, born where, when and how fast, and how they bounce.
#[derive(Debug, Clone, PartialEq)]
pub struct Emitter {
    /// Particles born in all (1 to [`MAX_PARTICLES`]).
    pub count: u32,
    /// m, positive: what they collide by.
    pub radius: f64,
    /// Keys every random number.
    pub seed: u64,
    pub birth: Birth,
    /// s, positive; `f64::INFINITY` for particles that never die.
    pub lifetime: f64,
    pub region: Region,
    /// Places the birth region and the velocity cone (static).
    pub world_from_emitter: DAffine3,
    /// The cone's axis, emitter space, non-zero (normalized after the transform).
    pub direction: DVec3,
    /// The cone's half-angle, radians, in `[0, π]`.
    pub spread: f64,
    /// The birth speed range, m/s, `0 ≤ min ≤ max`.
    pub speed: [f64; 2],
    /// `k` of the drag acceleration `−k v`, 1/s, ≥ 0.
    pub drag: f64,
    /// Against the colliders, in `[0, 1]`.
    pub restitution: f64,
    /// Coulomb coefficient against the colliders, ≥ 0.
    pub friction: f64,
}

/// Why a particle system cannot be baked. `field` names the emitter's field (as the scene file
/// spells it: `count`, `radius`, `rate`, `lifetime`, `shape`, `direction`, `spread_deg`,
/// `speed`, `drag`, `restitution`, `friction`), so a caller can point at its key.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParticleError {
    #[error("{message}")]
    Field {
        field: &'static str,
        message: String,
    },
    #[error("the simulation step must be positive and finite, got {0} s")]
    Step(f64),
    #[error("the sample times must be finite, non-negative and increasing")]
    Times,
    #[error(
        "the bake would store {samples} particle positions (live particles summed over the \
         frames), over the limit of {MAX_PARTICLE_SAMPLES}; use fewer particles, a shorter \
         lifetime or fewer frames"
    )]
    TooManySamples { samples: u64 },
    #[error(
        "the bake needs {steps} particle-steps, over the limit of {MAX_PARTICLE_STEPS}; use \
         fewer particles, a shorter lifetime or a longer step"
    )]
    TooManySteps { steps: u64 },
}

impl ParticleError {
    /// The emitter field the error is about, if it is about one.
    pub fn field(&self) -> Option<&'static str> {
        match self {
            ParticleError::Field { field, .. } => Some(field),
            _ => None,
        }
    }
}

fn field(field: &'static str, message: String) -> ParticleError {
    ParticleError::Field { field, message }
}

impl Emitter {
    /// Checks every number (see the fields' contracts).
    pub fn validate(&self) -> Result<(), ParticleError> {
        if !(1..=MAX_PARTICLES).contains(&self.count) {
            return Err(field(
                "count",
                format!(
                    "the particle count must be from 1 to {MAX_PARTICLES}, found {}",
                    self.count
                ),
            ));
        }
        if !(self.radius > 0.0 && self.radius.is_finite()) {
            return Err(field(
                "radius",
                format!(
                    "the radius must be positive and finite, found {}",
                    self.radius
                ),
            ));
        }
        if let Birth::Rate(r) = self.birth
            && !(r > 0.0 && r.is_finite())
        {
            return Err(field(
                "rate",
                format!("the rate must be a positive number of particles per second, found {r}"),
            ));
        }
        if !(self.lifetime > 0.0) {
            return Err(field(
                "lifetime",
                format!("the lifetime must be positive, found {} s", self.lifetime),
            ));
        }
        match self.region {
            Region::Point => {}
            Region::Disc { radius } if radius >= 0.0 && radius.is_finite() => {}
            Region::Box { half_size }
                if half_size.is_finite() && half_size.min_element() >= 0.0 => {}
            _ => {
                return Err(field(
                    "shape",
                    "the birth region's size must be finite and not negative".into(),
                ));
            }
        }
        if !self.world_from_emitter.is_finite() {
            return Err(field(
                "shape",
                "the emitter's placement is not finite".into(),
            ));
        }
        let d = self.world_from_emitter.matrix3 * self.direction;
        if !(d.is_finite() && d.length_squared() > 0.0) {
            return Err(field(
                "direction",
                format!(
                    "the direction must be finite and non-zero, found {}",
                    self.direction
                ),
            ));
        }
        if !(0.0..=std::f64::consts::PI).contains(&self.spread) {
            return Err(field(
                "spread_deg",
                format!(
                    "the spread must be from 0 to 180 degrees, found {}",
                    self.spread.to_degrees()
                ),
            ));
        }
        let [lo, hi] = self.speed;
        if !(lo >= 0.0 && lo <= hi && hi.is_finite()) {
            return Err(field(
                "speed",
                format!(
                    "the speed range must be [min, max] with 0 ≤ min ≤ max, found [{lo}, {hi}]"
                ),
            ));
        }
        if !(self.drag >= 0.0 && self.drag.is_finite()) {
            return Err(field(
                "drag",
                format!(
                    "the drag must be finite and not negative, found {}",
                    self.drag
                ),
            ));
        }
        if !(0.0..=1.0).contains(&self.restitution) {
            return Err(field(
                "restitution",
                format!(
                    "the restitution must be from 0 to 1, found {}",
                    self.restitution
                ),
            ));
        }
        if !(self.friction >= 0.0 && self.friction.is_finite()) {
            return Err(field(
                "friction",
                format!(
                    "the friction must be finite and not negative, found {}",
                    self.friction
                ),
            ));
        }
        Ok(())
    }

    /// When particle `k` is born, s.
    pub fn birth_time(&self, k: u32) -> f64 {
        match self.birth {
            Birth::Rate(r) => k as f64 / r,
            Birth::Burst => 0.0,
        }
    }

    /// The live particles at `t`, `lo..hi` (contiguous: births and deaths come in id order).
    pub fn live_range(&self, t: f64) -> (u32, u32) {
        let hi = partition(self.count, |k| self.birth_time(k) <= t);
        let lo = partition(hi, |k| self.birth_time(k) + self.lifetime <= t);
        (lo, hi)
    }

    /// Particle `k`'s state at its birth: position and velocity, world space.
    pub fn birth_state(&self, k: u32) -> (DVec3, DVec3) {
        let u = |dim: u32| uniform(self.seed, k, dim);
        let local = match self.region {
            Region::Point => DVec3::ZERO,
            Region::Disc { radius } => {
                let r = radius * u(0).sqrt();
                let phi = std::f64::consts::TAU * u(1);
                DVec3::new(r * phi.cos(), 0.0, -r * phi.sin())
            }
            Region::Box { half_size } => {
                DVec3::new(2.0 * u(0) - 1.0, 2.0 * u(1) - 1.0, 2.0 * u(2) - 1.0) * half_size
            }
        };
        let position = self.world_from_emitter.transform_point3(local);
        let axis = (self.world_from_emitter.matrix3 * self.direction).normalize();
        // Uniform over the spherical cap of half-angle `spread` about the axis.
        let cos_theta = 1.0 - u(3) * (1.0 - self.spread.cos());
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        let phi = std::f64::consts::TAU * u(4);
        let (b1, b2) = axis.any_orthonormal_pair();
        let dir = axis * cos_theta + (b1 * phi.cos() + b2 * phi.sin()) * sin_theta;
        let [lo, hi] = self.speed;
        let speed = lo + (hi - lo) * u(5);
        (position, dir * speed)
    }
}

/// The first `k < n` for which `pred` fails, `pred` true then false over `0..n`.
fn partition(n: u32, pred: impl Fn(u32) -> bool) -> u32 {
    let (mut lo, mut hi) = (0u32, n);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if pred(mid) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}

#[inline]
fn fmix32(mut h: u32) -> u32 {
    h ^= h >> 16;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^= h >> 16;
    h
}

#[inline]
fn combine(h: u32, v: u32) -> u32 {
    fmix32(h ^ v.wrapping_mul(0x9e37_79b9).wrapping_add(0x7f4a_7c15))
}

/// A uniform number in `[0, 1)` keyed by (seed, particle, dimension): 53 bits from two hashes.
fn uniform(seed: u64, particle: u32, dimension: u32) -> f64 {
    let h = combine(0x1b87_3593, seed as u32);
    let h = combine(h, (seed >> 32) as u32);
    let h = combine(h, particle);
    let hi = combine(h, 2 * dimension);
    let lo = combine(h, 2 * dimension + 1);
    let bits = ((hi as u64) << 21) ^ (lo as u64 >> 11);
    bits as f64 * (1.0 / (1u64 << 53) as f64)
}

/// One particle's state, world space.
#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    x: DVec3,
    v: DVec3,
}

/// What every advance needs: the physics and the colliders.
struct Physics<'a> {
    gravity: DVec3,
    drag: f64,
    radius: f64,
    restitution: f64,
    friction: f64,
    /// Normal speeds below this do not bounce (gravity's gain over two steps).
    rest_speed: f64,
    colliders: &'a [Collider],
}

impl Physics<'_> {
    /// The state `tau` seconds later: exact flight, then the collisions at its end.
    #[inline]
    fn advance(&self, s: State, tau: f64) -> State {
        let g = self.gravity;
        let (mut x, mut v) = if self.drag == 0.0 {
            (s.x + s.v * tau + 0.5 * g * tau * tau, s.v + g * tau)
        } else {
            let k = self.drag;
            let v_inf = g / k;
            let decay = (-k * tau).exp();
            // (1 − e^{−kτ}) / k without cancellation for small kτ.
            let gain = -(-k * tau).exp_m1() / k;
            (
                s.x + v_inf * tau + (s.v - v_inf) * gain,
                v_inf + (s.v - v_inf) * decay,
            )
        };
        for c in self.colliders {
            let (d, n) = c.distance(x);
            if d >= self.radius {
                continue;
            }
            x += n * (self.radius - d);
            let vn = v.dot(n);
            if vn < 0.0 {
                let vt = v - n * vn;
                let e = if -vn < self.rest_speed {
                    0.0
                } else {
                    self.restitution
                };
                let t_len = vt.length();
                let slow = self.friction * (1.0 + e) * -vn;
                let vt = if t_len > slow {
                    vt * (1.0 - slow / t_len)
                } else {
                    DVec3::ZERO
                };
                v = vt - n * (e * vn);
            }
        }
        State { x, v }
    }
}

/// A baked particle system: the live particles' positions at each sample time.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleBake {
    times: Vec<f64>,
    /// Per sample: the id of its first live particle.
    first: Vec<u32>,
    /// Per sample `k`, its positions are `positions[offsets[k]..offsets[k + 1]]`.
    offsets: Vec<usize>,
    positions: Vec<[f32; 3]>,
}

impl ParticleBake {
    /// The number of sample times.
    pub fn sample_count(&self) -> usize {
        self.times.len()
    }

    /// The time of sample `k`, s.
    pub fn time(&self, k: usize) -> f64 {
        self.times[k]
    }

    /// The live particles at sample `k` (clamped to the last): the id of the first, and the
    /// world-space centres of all, in id order.
    pub fn live(&self, k: usize) -> (u32, &[[f32; 3]]) {
        let k = k.min(self.times.len() - 1);
        (
            self.first[k],
            &self.positions[self.offsets[k]..self.offsets[k + 1]],
        )
    }

    /// Bytes held by the stored samples.
    pub fn memory_bytes(&self) -> usize {
        self.positions.capacity() * 12
            + self.offsets.capacity() * 8
            + self.first.capacity() * 4
            + self.times.capacity() * 8
    }
}

/// Steps `emitter`'s particles at the fixed `step` from t = 0 under `gravity` against
/// `colliders`, and keeps their positions at every time of `times` (finite, ≥ 0, increasing;
/// at least one). Deterministic: the same input gives the same bits.
///
/// # Errors
///
/// [`ParticleError`]: an emitter field out of its range (named), a bad step or bad times, or
/// a bake over [`MAX_PARTICLE_SAMPLES`] or [`MAX_PARTICLE_STEPS`] (checked before any work).
pub fn bake(
    emitter: &Emitter,
    step: f64,
    gravity: DVec3,
    colliders: &[Collider],
    times: &[f64],
) -> Result<ParticleBake, ParticleError> {
    emitter.validate()?;
    if !(step > 0.0 && step.is_finite()) {
        return Err(ParticleError::Step(step));
    }
    let ordered = times.windows(2).all(|w| w[0] < w[1]);
    if times.is_empty() || !ordered || !(times[0] >= 0.0) || !times[times.len() - 1].is_finite() {
        return Err(ParticleError::Times);
    }
    let t_end = times[times.len() - 1];
    // The sizes, before any work.
    let mut samples = 0u64;
    let ranges: Vec<(u32, u32)> = times.iter().map(|&t| emitter.live_range(t)).collect();
    for &(lo, hi) in &ranges {
        samples += (hi - lo) as u64;
    }
    if samples > MAX_PARTICLE_SAMPLES {
        return Err(ParticleError::TooManySamples { samples });
    }
    let steps_total = (t_end / step).ceil() as u64 + 1;
    let (_, born) = emitter.live_range(t_end);
    let life_steps = (emitter.lifetime / step).ceil().min(steps_total as f64) as u64 + 1;
    let work = born as u64 * life_steps;
    if work > MAX_PARTICLE_STEPS {
        return Err(ParticleError::TooManySteps { steps: work });
    }

    let physics = Physics {
        gravity,
        drag: emitter.drag,
        radius: emitter.radius,
        restitution: emitter.restitution,
        friction: emitter.friction,
        rest_speed: 2.0 * gravity.length() * step,
        colliders,
    };
    let mut state: Vec<State> = Vec::with_capacity(born as usize);
    let mut offsets = Vec::with_capacity(times.len() + 1);
    offsets.push(0usize);
    let mut positions: Vec<[f32; 3]> = Vec::with_capacity(samples as usize);
    let born_state = |k: u32| {
        let (x, v) = emitter.birth_state(k);
        State { x, v }
    };
    let store = |positions: &mut Vec<[f32; 3]>, s: State| {
        positions.push(s.x.as_vec3().to_array());
    };
    // `state[k]` is particle k at the current step boundary `t_n`, for every k born by then.
    let mut next_sample = 0usize;
    let mut n = 0u64;
    let mut dead = 0u32;
    loop {
        let t_n = n as f64 * step;
        let t_next = (n + 1) as f64 * step;
        // Samples in [t_n, t_next): advanced copies.
        while next_sample < times.len() && times[next_sample] < t_next {
            let tau = times[next_sample];
            let (lo, hi) = ranges[next_sample];
            for k in lo..hi {
                let s = match state.get(k as usize) {
                    Some(&s) => physics.advance(s, tau - t_n),
                    None => {
                        let b = emitter.birth_time(k);
                        physics.advance(born_state(k), tau - b)
                    }
                };
                store(&mut positions, s);
            }
            offsets.push(positions.len());
            next_sample += 1;
        }
        if next_sample == times.len() {
            break;
        }
        // The step: every live particle to t_next, then those born inside it.
        while dead < state.len() as u32 && emitter.birth_time(dead) + emitter.lifetime <= t_n {
            dead += 1;
        }
        for s in &mut state[dead as usize..] {
            *s = physics.advance(*s, step);
        }
        while (state.len() as u32) < emitter.count {
            let k = state.len() as u32;
            let b = emitter.birth_time(k);
            if b > t_next {
                break;
            }
            state.push(physics.advance(born_state(k), t_next - b));
        }
        n += 1;
    }
    let first = ranges.iter().map(|r| r.0).collect();
    Ok(ParticleBake {
        times: times.to_vec(),
        first,
        offsets,
        positions,
    })
}

#[cfg(test)]
mod tests;
