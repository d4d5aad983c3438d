//! The cloth bake: steps a [`Cloth`] from t = 0 and keeps its particle positions at evenly
//! spaced sample times (a scene's frames), with the kinetic energy and the fastest particle's
//! speed there.
//!
//! The step is the largest `interval / n` (`n` a whole number) not longer than the simulation's
//! step, so every sample lies on a step boundary: a sample is the simulated state itself, never
//! an interpolation between two (which could cut into a collider). Symplectic Euler splits each
//! step into the substeps its stability limit needs ([`super::step::symplectic_limit`]); a
//! cloth that asks for fewer is refused before anything runs ([`ClothError::Unstable`]).

use glam::DVec3;

use super::step::{ClothState, Stepper, Surroundings, symplectic_limit};
use super::{Cloth, ClothError, ClothIntegrator, MAX_CLOTH_SAMPLES, MAX_CLOTH_STEPS};

/// The baked positions of a cloth at its samples.
#[derive(Debug, Clone, PartialEq)]
pub struct ClothBake {
    /// Particles per sample.
    pub particles: usize,
    /// Sample `k`'s positions are `positions[k * particles .. (k + 1) * particles]`.
    pub positions: Vec<DVec3>,
    /// `½ Σ m |v|²` at each sample, J.
    pub kinetic_energy: Vec<f64>,
    /// The fastest particle's speed at each sample, m/s.
    pub max_speed: Vec<f64>,
    /// The step used, s (the interval divided by a whole number).
    pub step: f64,
    /// Substeps per step.
    pub substeps: u32,
    /// The largest conjugate gradient iteration count of any step (0 for symplectic Euler).
    pub max_cg_iterations: usize,
    /// The largest final relative residual of any conjugate gradient solve.
    pub max_cg_residual: f64,
}

impl ClothBake {
    /// The number of samples.
    pub fn len(&self) -> usize {
        self.kinetic_energy.len()
    }

    /// Whether there is no sample.
    pub fn is_empty(&self) -> bool {
        self.kinetic_energy.is_empty()
    }

    /// Sample `k`'s particle positions (world, m); the last sample past the end.
    pub fn sample(&self, k: usize) -> &[DVec3] {
        let k = k.min(self.len().saturating_sub(1));
        &self.positions[k * self.particles..(k + 1) * self.particles]
    }
}

/// How often and for how long to bake: samples at `(first + k) · interval` for
/// `k = 0 .. count`, stepping from t = 0 at most `step` at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// The simulation's longest step, s.
    pub step: f64,
    /// Between samples, s (a frame).
    pub interval: f64,
    /// The first sample's index (a frame number).
    pub first: u64,
    pub count: usize,
}

impl Schedule {
    /// Steps per sample interval.
    pub fn steps_per_interval(&self) -> u64 {
        (self.interval / self.step * (1.0 - 1e-12)).ceil().max(1.0) as u64
    }
}

/// The symplectic substeps `cloth` needs at step `h` (1 for the implicit integrator).
pub fn substeps_needed(cloth: &Cloth, h: f64) -> u64 {
    match cloth.integrator {
        ClothIntegrator::ImplicitEuler => 1,
        ClothIntegrator::SymplecticEuler => {
            let limit = symplectic_limit(cloth);
            (h / limit).ceil().max(1.0) as u64
        }
    }
}

/// Bakes `cloth` among `around` on `schedule` (see the module).
pub fn bake(
    cloth: &Cloth,
    around: Surroundings<'_>,
    schedule: Schedule,
) -> Result<ClothBake, ClothError> {
    cloth.validate()?;
    let Schedule {
        step,
        interval,
        first,
        count,
    } = schedule;
    if !(step > 0.0 && step.is_finite()) {
        return Err(ClothError::Step(step));
    }
    if !(interval > 0.0 && interval.is_finite()) {
        return Err(ClothError::Times);
    }
    let n = cloth.positions.len();
    let samples = n as u64 * count as u64;
    if samples > MAX_CLOTH_SAMPLES {
        return Err(ClothError::TooManySamples { samples });
    }
    let per_interval = schedule.steps_per_interval();
    let h = interval / per_interval as f64;
    let needed = substeps_needed(cloth, h);
    let substeps = match cloth.substeps {
        Some(given) if (given as u64) < needed => {
            return Err(ClothError::Unstable {
                given,
                needed,
                step: h / given as f64,
                limit: symplectic_limit(cloth),
            });
        }
        Some(given) => given as u64,
        None => needed,
    };
    let last = first + count as u64;
    let steps = (n as u64)
        .saturating_mul(last.saturating_mul(per_interval))
        .saturating_mul(substeps);
    if steps > MAX_CLOTH_STEPS {
        return Err(ClothError::TooManySteps { steps });
    }
    let substeps = substeps as u32;
    let mut stepper = Stepper::new(cloth, around);
    let mut state = stepper.initial();
    let mut out = ClothBake {
        particles: n,
        positions: Vec::with_capacity(samples as usize),
        kinetic_energy: Vec::with_capacity(count),
        max_speed: Vec::with_capacity(count),
        step: h,
        substeps,
        max_cg_iterations: 0,
        max_cg_residual: 0.0,
    };
    let record = |out: &mut ClothBake, state: &ClothState| {
        out.positions.extend_from_slice(&state.x);
        out.kinetic_energy.push(state.kinetic_energy(&cloth.masses));
        out.max_speed.push(state.max_speed());
    };
    let sub = per_interval * substeps as u64;
    let hs = interval / sub as f64;
    for frame in 0..last {
        if frame >= first {
            record(&mut out, &state);
        }
        if frame + 1 == last {
            break;
        }
        for k in 1..=sub {
            let t_end = (frame as f64 + k as f64 / sub as f64) * interval;
            stepper.step(&mut state, hs, t_end);
        }
        if !state.x.iter().chain(&state.v).all(|p| p.is_finite()) {
            return Err(ClothError::NonFinite { t: state.t });
        }
    }
    out.max_cg_iterations = stepper.max_iterations;
    out.max_cg_residual = stepper.max_residual;
    Ok(out)
}
