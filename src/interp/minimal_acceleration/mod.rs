//! The minimal-acceleration rotation spline: the curve through every key orientation, at the
//! key times, that minimizes `∫ |α(t)|² dt` (α the body angular acceleration, twice the covariant
//! acceleration of the unit quaternion on S³), with natural ends (α = 0 at the first and last
//! key). Barr, Currin, Gabriel & Hughes (1992), "Smooth interpolation of orientations with
//! angular velocity constraints using quaternions", posed it; Ramamoorthi & Barr (1997), "Fast
//! construction of accurate quaternion splines", made it fast with a local polynomial
//! representation solved from a good starting curve.
//!
//! Construction (a Ritz method; ARCHITECTURE.md, "The interpolation core"): each segment is
//! `R_i exp(φ_i)` with `φ_i` a polynomial of degree 7 in the segment's own rotation-vector chart
//! ([`problem`]), C2 at the knots by construction; the unknowns are the body angular velocity
//! and acceleration at every knot plus two interior "bubble" terms per segment. `∫|α|²` by
//! Gauss–Legendre quadrature is minimized by Gauss–Newton, then Newton once Gauss–Newton slows
//! (banded normal equations, monotone line search), started from the C2 spline of [`super::rotation_spline`], which lies in the same
//! space: the result never bends more than the C2 spline, equals it where the keys turn about
//! one fixed axis (there the cubic is already optimal: α = φ'' along the axis), and is
//! stationary to the stated tolerance ([`STATIONARITY_TOLERANCE`]). Sampling evaluates one
//! polynomial and one exponential, like the C2 spline.
//!
//! `eval(i, 0) = key i`, `eval(i, 1) = key i + 1`; two keys give slerp (α ≡ 0).

mod banded;
pub(crate) mod problem;

use glam::{DQuat, DVec3};

use super::key_times::KeyTimes;
use super::quat::align_hemispheres;
use super::rotation::{quat_from_rotvec, rotvec_from_quat};
use super::rotation_spline::{
    EndCondition, RotationSpline, SplineError, acceleration_nonlinear_term, gauss_legendre,
    right_jacobian,
};
use banded::Banded;
use problem::{COEFFS, Problem, QUADRATURE_POINTS, chart_derivatives};

/// Interior bubble functions per segment: degree 5 + 2 = 7. Each more lowers `∫|α|²` by less
/// (the spaces are nested; `tests.rs` measures the sequence), and two already agree with three
/// to about 1e-6 relative on the reference cases.
pub const BUBBLES: usize = 2;

/// Gauss–Newton stops once the scaled gradient `|g_j| / √(H_jj E)` is below
/// [`STATIONARITY_TOLERANCE`] for every unknown, or when the predicted relative decrease of the
/// objective, `−g·δ / E`, is below this.
const DECREMENT_TOLERANCE: f64 = 1e-24;
/// Below this predicted relative decrease the objective's rounding (~1e-16 relative) hides the
/// decrease: the full Gauss–Newton step is taken without the line search.
const FULL_STEP_DECREMENT: f64 = 1e-12;
/// Gauss–Newton iteration limit.
const MAX_ITERATIONS: usize = 100;

/// The stationarity the solve guarantees: every component of the gradient of the discretized
/// objective, scaled by its Gauss–Newton curvature and the objective (`|∂E/∂x_j| / √(H_jj E)`,
/// dimensionless), is below this.
pub const STATIONARITY_TOLERANCE: f64 = 1e-9;

/// What the solve did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveReport {
    /// Gauss–Newton iterations.
    pub iterations: usize,
    /// The discretized `∫|α|²` of the starting C2 spline and of the result.
    pub start_energy: f64,
    pub energy: f64,
    /// The largest scaled gradient component `|g_j| / √(H_jj E)` at the result.
    pub stationarity: f64,
}

/// A minimal-acceleration interpolating rotation spline over keys at strictly increasing times.
#[derive(Debug, Clone, PartialEq)]
pub struct MinimalAccelerationSpline {
    times: KeyTimes,
    keys: Vec<DQuat>,
    /// `φ_i(τ) = Σ_{k=1}^{COEFFS−1} c[k−1] τ^k` on segment `i` (τ in time units).
    coeffs: Vec<[DVec3; COEFFS - 1]>,
    report: SolveReport,
}

impl MinimalAccelerationSpline {
    /// Builds the spline through `keys` at `times` (valid [`KeyTimes`], one per key; at least
    /// two). Keys are hemisphere-aligned; each segment turns by the rotation vector of
    /// `R_i⁻¹ R_{i+1}` (at most 180°), as in the C2 spline.
    pub fn new(times: &[f64], keys: &[DQuat]) -> Result<Self, SplineError> {
        Self::with_bubbles(times, keys, BUBBLES)
    }

    /// [`MinimalAccelerationSpline::new`] with `bubbles ≤ 3` interior terms per segment (degree
    /// 5 + `bubbles`): for measuring how the Ritz approximation converges.
    pub fn with_bubbles(
        times: &[f64],
        keys: &[DQuat],
        bubbles: usize,
    ) -> Result<Self, SplineError> {
        let Solution {
            problem,
            x,
            keys,
            times,
            report,
        } = solve(times, keys, bubbles)?;
        let stride = problem.stride();
        let coeffs = (0..problem.segments())
            .map(|i| {
                let a = problem.coefficients(i, &x[i * stride..]);
                let hi = problem.h[i];
                let mut c = [DVec3::ZERO; COEFFS - 1];
                let mut scale = 1.0;
                for k in 1..COEFFS {
                    scale /= hi;
                    c[k - 1] = a[k] * scale;
                }
                c
            })
            .collect();
        Ok(Self {
            times,
            keys,
            coeffs,
            report,
        })
    }

    /// The key times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The (hemisphere-aligned) keys.
    pub fn keys(&self) -> &[DQuat] {
        &self.keys
    }

    /// What the construction did (iterations, energies, stationarity).
    pub fn report(&self) -> SolveReport {
        self.report
    }

    /// The segment that contains `t` (clamped to the key range), found by binary search.
    pub fn segment_at(&self, t: f64) -> usize {
        let i = self.times.partition_point(|&x| x <= t);
        i.clamp(1, self.times.len() - 1) - 1
    }

    /// `φ`, `φ'`, `φ''` (time derivatives) on `segment` at fraction `u`.
    fn chart(&self, segment: usize, u: f64) -> (DVec3, DVec3, DVec3) {
        let h = self.times[segment + 1] - self.times[segment];
        let c = &self.coeffs[segment];
        let mut a = [DVec3::ZERO; COEFFS];
        a[1..].copy_from_slice(c);
        let (p, d, dd) = chart_derivatives(&a, u * h);
        (p, d, dd)
    }

    /// The orientation at fraction `u ∈ [0, 1]` of `segment` (beyond: the segment's polynomial
    /// extrapolated). `eval(i, 0) = key i`, `eval(i, 1) = key i + 1` (to rounding).
    #[inline]
    pub fn eval(&self, segment: usize, u: f64) -> DQuat {
        let tau = u * (self.times[segment + 1] - self.times[segment]);
        let c = &self.coeffs[segment];
        let mut phi = c[COEFFS - 2];
        for k in (0..COEFFS - 2).rev() {
            phi = phi * tau + c[k];
        }
        self.keys[segment] * quat_from_rotvec(phi * tau)
    }

    /// The orientation at time `t`, held at the end keys outside the key range.
    pub fn sample(&self, t: f64) -> DQuat {
        let t = t.clamp(self.times[0], self.times[self.times.len() - 1]);
        let i = self.segment_at(t);
        let u = (t - self.times[i]) / (self.times[i + 1] - self.times[i]);
        self.eval(i, u)
    }

    /// The body angular velocity (radians per unit of time) on `segment` at `u`.
    pub fn angular_velocity(&self, segment: usize, u: f64) -> DVec3 {
        let (p, d, _) = self.chart(segment, u);
        right_jacobian(p) * d
    }

    /// The body angular acceleration on `segment` at `u`: `J_r(φ) φ'' + (d/dt J_r(φ)) φ'`.
    pub fn angular_acceleration(&self, segment: usize, u: f64) -> DVec3 {
        let (p, d, dd) = self.chart(segment, u);
        right_jacobian(p) * dd + acceleration_nonlinear_term(p, d)
    }

    /// `∫ |α(t)|² dt` over the whole spline by 8-point Gauss–Legendre on 16 sub-intervals of
    /// every segment: the same rule as [`RotationSpline::acceleration_energy`], so the two
    /// compare directly.
    pub fn acceleration_energy(&self) -> f64 {
        (0..self.coeffs.len())
            .map(|seg| {
                let h = self.times[seg + 1] - self.times[seg];
                gauss_legendre(0.0, 1.0, 16, |u| {
                    self.angular_acceleration(seg, u).length_squared()
                }) * h
            })
            .sum()
    }
}

/// The solved problem: its data, the unknowns at the minimum, the aligned keys.
#[derive(Debug, Clone)]
pub(crate) struct Solution {
    pub(crate) problem: Problem,
    pub(crate) x: Vec<f64>,
    pub(crate) keys: Vec<DQuat>,
    pub(crate) times: KeyTimes,
    pub(crate) report: SolveReport,
}

/// The unknowns of the C2 spline (natural ends) in `problem`'s layout: its knot ω and α and no
/// bubbles (its cubics are exactly representable).
pub(crate) fn c2_start(problem: &Problem, c2: &RotationSpline) -> Vec<f64> {
    let n = problem.segments() + 1;
    let stride = problem.stride();
    let mut x = vec![0.0; problem.len()];
    for k in 0..n {
        let (w, a) = if k + 1 < n {
            (c2.angular_velocity(k, 0.0), c2.angular_acceleration(k, 0.0))
        } else {
            (
                c2.angular_velocity(k - 1, 1.0),
                c2.angular_acceleration(k - 1, 1.0),
            )
        };
        x[k * stride..k * stride + 3].copy_from_slice(&w.to_array());
        if k > 0 && k + 1 < n {
            x[k * stride + 3..k * stride + 6].copy_from_slice(&a.to_array());
        }
    }
    x
}

/// Builds the problem for the keys and minimizes it from the C2 spline.
pub(crate) fn solve(
    times: &[f64],
    keys: &[DQuat],
    bubbles: usize,
) -> Result<Solution, SplineError> {
    let c2 = RotationSpline::new(times, keys, EndCondition::Natural)?;
    let times = KeyTimes::for_keys(times, keys.len())?;
    let mut keys = c2.keys().to_vec();
    align_hemispheres(&mut keys);
    let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let r: Vec<DVec3> = keys
        .windows(2)
        .map(|w| rotvec_from_quat(w[0].conjugate() * w[1]))
        .collect();
    let problem = Problem::new(h, r, bubbles.min(problem::MAX_BUBBLES));
    let mut x = c2_start(&problem, &c2);
    let report = gauss_newton(&problem, &mut x);
    if !(report.stationarity <= STATIONARITY_TOLERANCE) || !report.energy.is_finite() {
        return Err(SplineError::NotConverged {
            residual: report.stationarity,
        });
    }
    Ok(Solution {
        problem,
        x,
        keys,
        times,
        report,
    })
}

/// The Gauss–Newton matrix `JᵀJ` (banded) and gradient `g = 2 Jᵀ res` of the discretized
/// objective at `x`, the Jacobian by five-point central differences per segment; pinned unknowns
/// get a unit row and a zero gradient. With `newton`, also half the exact Hessian of the
/// objective, `JᵀJ + Σ_q res_q ∇²res_q`: the second-order term is the Hessian of the scalar
/// `res(x₀)·res(x)` per segment, by second differences (central, truncation O(e²)); it only sets Newton's convergence rate, never where it stops.
/// Returns the objective.
fn assemble(
    problem: &Problem,
    x: &[f64],
    h: &mut Banded,
    g: &mut [f64],
    mut newton: Option<&mut Banded>,
) -> f64 {
    const R: usize = 3 * QUADRATURE_POINTS;
    let stride = problem.stride();
    let len = problem.segment_len();
    h.clear();
    if let Some(hn) = newton.as_deref_mut() {
        hn.clear();
    }
    g.fill(0.0);
    let mut energy = 0.0;
    let mut res = [0.0; R];
    let mut plus = [0.0; R];
    let mut minus = [0.0; R];
    let mut plus2 = [0.0; R];
    let mut minus2 = [0.0; R];
    let mut jac = vec![[0.0; R]; len];
    let mut local = vec![0.0; len];
    // `res(x₀)·res(x₀ ± e_j)` and the steps, for the second-order term.
    let mut f_plus = vec![0.0; len];
    let mut f_minus = vec![0.0; len];
    let mut steps = vec![0.0; len];
    let mut diag = vec![0.0; len];
    for seg in 0..problem.segments() {
        let base = seg * stride;
        local.copy_from_slice(&x[base..base + len]);
        problem.segment_residuals(seg, &local, &mut res);
        let f0 = dot(&res, &res);
        energy += f0;
        for j in 0..len {
            if !problem.is_free(base + j) {
                jac[j] = [0.0; R];
                continue;
            }
            // The five-point stencil: truncation O(e⁴) and rounding O(ε/e) balance near
            // e ≈ ε^(1/5) ≈ 7e-4, both about 1e-13 relative. (At e = 1e-4 the rounding, 1e-12,
            // set a floor near 1e-9 on the scaled gradient, where some keys could not converge.)
            let x0 = local[j];
            let e = 5e-4 * (1.0 + x0.abs());
            local[j] = x0 + e;
            problem.segment_residuals(seg, &local, &mut plus);
            local[j] = x0 - e;
            problem.segment_residuals(seg, &local, &mut minus);
            local[j] = x0 + 2.0 * e;
            problem.segment_residuals(seg, &local, &mut plus2);
            local[j] = x0 - 2.0 * e;
            problem.segment_residuals(seg, &local, &mut minus2);
            local[j] = x0;
            for q in 0..R {
                jac[j][q] = (8.0 * (plus[q] - minus[q]) - (plus2[q] - minus2[q])) / (12.0 * e);
            }
            steps[j] = e;
            f_plus[j] = dot(&res, &plus);
            f_minus[j] = dot(&res, &minus);
        }
        for a in 0..len {
            g[base + a] += 2.0 * dot(&jac[a], &res);
            for b in 0..=a {
                let v = dot(&jac[a], &jac[b]);
                if v != 0.0 {
                    h.add_lower(base + a, base + b, v);
                }
            }
        }
        let Some(hn) = newton.as_deref_mut() else {
            continue;
        };
        for a in 0..len {
            diag[a] = (f_plus[a] - 2.0 * f0 + f_minus[a]) / (steps[a] * steps[a]);
        }
        for a in 0..len {
            if !problem.is_free(base + a) {
                continue;
            }
            let ea = steps[a];
            hn.add_lower(base + a, base + a, dot(&jac[a], &jac[a]) + diag[a]);
            for b in 0..a {
                if !problem.is_free(base + b) {
                    continue;
                }
                // The second difference along (e_a, e_b) is e_a² T_aa + 2 e_a e_b T_ab + e_b² T_bb.
                let eb = steps[b];
                let (xa, xb) = (local[a], local[b]);
                local[a] = xa + ea;
                local[b] = xb + eb;
                problem.segment_residuals(seg, &local, &mut plus);
                local[a] = xa - ea;
                local[b] = xb - eb;
                problem.segment_residuals(seg, &local, &mut minus);
                local[a] = xa;
                local[b] = xb;
                let along = dot(&res, &plus) + dot(&res, &minus) - 2.0 * f0;
                let second = (along - ea * ea * diag[a] - eb * eb * diag[b]) / (2.0 * ea * eb);
                hn.add_lower(base + a, base + b, dot(&jac[a], &jac[b]) + second);
            }
        }
    }
    for j in 0..problem.len() {
        if !problem.is_free(j) {
            h.add_lower(j, j, 1.0 - h.diagonal(j));
            if let Some(hn) = newton.as_deref_mut() {
                hn.add_lower(j, j, 1.0 - hn.diagonal(j));
            }
            g[j] = 0.0;
        }
    }
    energy
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Gauss–Newton hands over to Newton once an iteration shrinks the scaled gradient by less than
/// this factor, or its step needed the line search: Gauss–Newton converges only linearly on this
/// nonzero-residual problem, and where the residual's curvature is large it overshoots and
/// crawls (a random four-key case took 100 iterations to reach 1e-7).
const NEWTON_SWITCH_RATE: f64 = 0.3;

/// Minimizes the discretized objective from `x` by Gauss–Newton, then Newton once Gauss–Newton
/// slows ([`NEWTON_SWITCH_RATE`]), each step with a monotone line search (halving), so every
/// accepted step lowers the objective. A Newton matrix that is not positive definite, or a
/// Newton step that does not descend, falls back to the Gauss–Newton step.
fn gauss_newton(problem: &Problem, x: &mut [f64]) -> SolveReport {
    let n = problem.len();
    let bandwidth = problem.segment_len() - 1;
    let mut hm = Banded::zeros(n, bandwidth);
    let mut hn = Banded::zeros(n, bandwidth);
    let mut g = vec![0.0; n];
    let mut step = vec![0.0; n];
    let mut trial = vec![0.0; n];
    let mut use_newton = false;
    let mut energy = assemble(problem, x, &mut hm, &mut g, None);
    let start_energy = energy;
    let mut iterations = 0;
    let floor = problem.energy_floor();
    let mut stationarity = scaled_gradient(&hm, &g, energy, floor);
    while iterations < MAX_ITERATIONS && energy > floor && stationarity > STATIONARITY_TOLERANCE {
        // δ = −(JᵀJ)⁻¹ Jᵀ res = −H⁻¹ g / 2 with H = JᵀJ (+ the second-order term for Newton).
        let mut solved = false;
        if use_newton {
            let mut factor = hn.clone();
            for (s, gi) in step.iter_mut().zip(&g) {
                *s = -0.5 * gi;
            }
            solved = factor.cholesky_solve(&mut step) && -dot(&g, &step) > 0.0;
        }
        if !solved {
            let mut factor = hm.clone();
            for (s, gi) in step.iter_mut().zip(&g) {
                *s = -0.5 * gi;
            }
            if !factor.cholesky_solve(&mut step) {
                break;
            }
        }
        let decrement = -dot(&g, &step);
        if !(decrement > DECREMENT_TOLERANCE * energy) {
            break;
        }
        let mut t = 1.0;
        let mut accepted = decrement < FULL_STEP_DECREMENT * energy;
        if accepted {
            for ((tr, xi), s) in trial.iter_mut().zip(x.iter()).zip(&step) {
                *tr = xi + s;
            }
        }
        for _ in 0..if accepted { 0 } else { 40 } {
            for ((tr, xi), s) in trial.iter_mut().zip(x.iter()).zip(&step) {
                *tr = xi + t * s;
            }
            let e = problem.energy(&trial);
            if e < energy {
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        if !accepted {
            break;
        }
        x.copy_from_slice(&trial);
        iterations += 1;
        let previous = stationarity;
        energy = assemble(problem, x, &mut hm, &mut g, use_newton.then_some(&mut hn));
        stationarity = scaled_gradient(&hm, &g, energy, floor);
        if !use_newton && (t < 1.0 || stationarity > NEWTON_SWITCH_RATE * previous) {
            use_newton = true;
            energy = assemble(problem, x, &mut hm, &mut g, Some(&mut hn));
        }
    }
    SolveReport {
        iterations,
        start_energy,
        energy,
        stationarity,
    }
}

/// `max_j |g_j| / √(H_jj E)` with `H = 2 JᵀJ` the Gauss–Newton Hessian (0 when E is at the
/// rounding floor: a straight curve).
fn scaled_gradient(hm: &Banded, g: &[f64], energy: f64, floor: f64) -> f64 {
    if energy <= floor {
        return 0.0;
    }
    (0..g.len())
        .map(|j| g[j].abs() / (2.0 * hm.diagonal(j) * energy).sqrt())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests;
