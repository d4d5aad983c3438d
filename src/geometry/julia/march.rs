//! The sphere tracer's march along one ray, as a state machine that takes one estimate at a
//! time: [`Julia::hit_point`] runs it on the scalar estimate, the packet tracer (`packet.rs`) runs
//! [`LANES`](super::LANES) of them on the vector estimate. One march, so the two agree bit for bit
//! by construction (module docs of `mod.rs`, "Tracing").
//!
//! The trace phase is over-relaxed sphere tracing (Keinert, Schäfer, Korndörfer, Ganse &
//! Stamminger, "Enhanced sphere tracing", STAG 2014) on the safe radius `r = d − 0.95 ε`: a step
//! of `ω r` from the accepted point, kept only when the two safe spheres (the accepted point's and
//! the new point's) overlap, `r + r' ≥ ω r`, so every point passed over is covered as in plain
//! sphere tracing; otherwise the march returns to the accepted point and steps `r`. `ω` follows
//! the estimate's slope along the ray, `g = (d − d') / step`: along a linear estimate the spheres
//! overlap exactly while `ω ≤ 2 / (1 + g)`, and the march takes [`RELAX`] of that (at most
//! [`MAX_OMEGA`]). The hit is then the first crossing of `d = ε` between the last covered point and
//! the first point inside the shell, refined by Illinois regula falsi to within
//! [`REFINE_TOLERANCE`] `· ε`.
//!
//! Nothing here allocates, locks or dispatches dynamically.

use glam::Vec3A;

use super::quat::Q4;
use super::{Julia, MAX_STEPS, SHELL_FRACTION};
use crate::geometry::ray::Ray;

/// The fraction of the largest overlapping over-relaxation `2 / (1 + g)` a step takes.
pub const RELAX: f32 = 0.9;
/// The largest over-relaxation factor (the estimate rising or flat along the ray).
pub const MAX_OMEGA: f32 = 2.0;
/// The hit is refined until its bracket is narrower than this fraction of ε.
pub const REFINE_TOLERANCE: f32 = 0.1;

/// The march of one ray along its chord of the bounding sphere: what the tracer sets up before
/// its first estimate, and where it is.
#[derive(Debug, Clone, Copy)]
pub(super) struct March {
    /// The quaternion of the chord's start and the image of the unit direction.
    q0: Q4,
    step4: Q4,
    /// The chord's start in object space and the unit direction.
    base: Vec3A,
    u: Vec3A,
    /// The ray parameter of the start, the direction's length.
    t0: f64,
    len: f64,
    /// The start's distance from the ray origin and the chord's length (object units).
    d0: f32,
    s_end: f32,
    t_min: f32,
    t_max: f32,
    /// Whether the ray enters the sphere within `(t_min, t_max)` (else it starts inside).
    from_outside: bool,
    /// The last accepted point along the chord, its estimate and safe radius, and the
    /// over-relaxation of the next step.
    s: f32,
    de: f32,
    r: f32,
    omega: f32,
    /// The step being tried, and where the next estimate is taken (`s + step` while tracing).
    step: f32,
    probe: f32,
    /// Estimates evaluated, and the phase.
    pub(super) steps: u32,
    phase: Phase,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// The estimate at the chord's start.
    First,
    /// Walking out of the ε-shell in steps of ε; whether a negative estimate was met.
    Walk { inside: bool },
    /// Over-relaxed sphere tracing: the estimate at `probe = s + ω r`.
    Trace,
    /// Regula falsi on `f = d − ε` over `[a, b]`, `f(a) > 0 > f(b)`; `side` is the end moved
    /// last (−1 for `b`, 1 for `a`, 0 none), for the Illinois halving.
    Refine {
        a: f32,
        fa: f32,
        b: f32,
        fb: f32,
        side: i8,
    },
}

/// What one estimate did to a march.
pub(super) enum Next {
    /// Evaluate again at [`March::point`].
    Evaluate,
    /// The march is over: the hit as `(t, object point)`, or none.
    Done(Option<(f32, Vec3A)>),
}

/// The regula falsi point of `[a, b]`, or the midpoint when rounding puts it outside; `None`
/// when no f32 lies strictly between `a` and `b` (far along a long chord, where ε is below a few
/// ulps of `s`), so that the refinement ends instead of evaluating the same point again.
#[inline(always)]
fn falsi(a: f32, fa: f32, b: f32, fb: f32) -> Option<f32> {
    let m = (a * fb - b * fa) / (fb - fa);
    let m = if m > a && m < b { m } else { 0.5 * (a + b) };
    (m > a && m < b).then_some(m)
}

impl March {
    /// The chord of `julia`'s bounding sphere that the ray crosses within `(t_min, t_max)`, in
    /// f64; `None` for a bad ray or one that misses the sphere (module docs of `mod.rs`,
    /// "Tracing", step 1).
    pub(super) fn new(julia: &Julia, ray: &Ray, t_min: f32, t_max: f32) -> Option<March> {
        let len2 = ray.dir.length_squared();
        if !(ray.origin.is_finite() && len2.is_normal() && t_min < t_max) {
            return None;
        }
        let t_min = t_min.max(0.0);
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let len2 = d.length_squared();
        let len = len2.sqrt();
        let t_mid = -o.dot(d) / len2;
        let m2 = (o + d * t_mid).length_squared();
        let r = f64::from(julia.radius);
        if !(m2 < r * r) {
            return None;
        }
        let half = (r * r - m2).sqrt() / len;
        let t_in = t_mid - half;
        let t0 = t_in.max(f64::from(t_min));
        let t1 = (t_mid + half).min(f64::from(t_max));
        if !(t0 < t1) {
            return None;
        }
        let base = (o + d * t0).as_vec3a();
        let u = (d / len).as_vec3a();
        let [ax, ay, az] = julia.slice.axes;
        Some(March {
            q0: julia.slice.map(base),
            step4: ax.scale(u.x).add(ay.scale(u.y)).add(az.scale(u.z)),
            base,
            u,
            t0,
            len,
            d0: (t0 * len) as f32,
            s_end: ((t1 - t0) * len) as f32,
            t_min,
            t_max,
            from_outside: t_in > f64::from(t_min),
            s: 0.0,
            de: 0.0,
            r: 0.0,
            omega: 1.0,
            step: 0.0,
            probe: 0.0,
            steps: 0,
            phase: Phase::First,
        })
    }

    /// The quaternion of the next estimate.
    #[inline(always)]
    pub(super) fn point(&self) -> Q4 {
        match self.phase {
            Phase::First => self.q0,
            _ => self.q0.add(self.step4.scale(self.probe)),
        }
    }

    /// The hit at `s` along the chord, if it lies within `(t_min, t_max)`.
    #[inline]
    fn hit(&self, s: f32) -> Option<(f32, Vec3A)> {
        let t = (self.t0 + f64::from(s) / self.len) as f32;
        (t > self.t_min && t < self.t_max).then(|| (t, self.base + self.u * s))
    }

    /// `f = d − ε` at `s` along the chord.
    #[inline(always)]
    fn excess(&self, julia: &Julia, s: f32, de: f32) -> f32 {
        de - julia.epsilon(self.d0 + s)
    }

    /// A step of ε out of the shell (phase 3 of the march).
    #[inline]
    fn walk(&mut self, julia: &Julia) -> Next {
        self.probe += julia.epsilon(self.d0 + self.probe);
        if self.probe >= self.s_end || self.steps >= MAX_STEPS {
            return Next::Done(None);
        }
        Next::Evaluate
    }

    /// Accepts `probe` with its estimate `de` (outside the shell) as the point to trace from.
    #[inline]
    fn accept(&mut self, julia: &Julia, de: f32) {
        self.s = self.probe;
        self.de = de;
        self.r = de - SHELL_FRACTION * julia.epsilon(self.d0 + self.s);
    }

    /// The next trace step from the accepted point: `ω r`, or `r` where that would leave the
    /// chord.
    #[inline]
    fn step(&mut self) -> Next {
        let mut step = self.omega * self.r;
        if !(self.s + step < self.s_end) {
            self.omega = 1.0;
            step = self.r;
            if !(self.s + step < self.s_end) {
                return Next::Done(None);
            }
        }
        if self.steps >= MAX_STEPS {
            return Next::Done(None);
        }
        self.step = step;
        self.probe = self.s + step;
        self.phase = Phase::Trace;
        Next::Evaluate
    }

    /// Refines the bracket `[a, b]` of the hit, or ends the march with `b` once it is narrow.
    #[inline]
    fn refine(&mut self, julia: &Julia, a: f32, fa: f32, b: f32, fb: f32, side: i8) -> Next {
        if b - a <= REFINE_TOLERANCE * julia.epsilon(self.d0 + b) || self.steps >= MAX_STEPS {
            return Next::Done(self.hit(b));
        }
        let Some(m) = falsi(a, fa, b, fb) else {
            return Next::Done(self.hit(b));
        };
        self.probe = m;
        self.phase = Phase::Refine { a, fa, b, fb, side };
        Next::Evaluate
    }

    /// Takes the estimate `de` at [`March::point`] and moves on.
    #[inline(always)]
    pub(super) fn advance(&mut self, julia: &Julia, de: f32) -> Next {
        self.steps += 1;
        let eps = julia.epsilon(self.d0 + self.probe);
        match self.phase {
            Phase::First => {
                if de < eps {
                    if self.from_outside {
                        // The shell around the set reaches the sphere here.
                        return Next::Done(self.hit(0.0));
                    }
                    self.phase = Phase::Walk { inside: de < 0.0 };
                    self.walk(julia)
                } else {
                    self.accept(julia, de);
                    self.step()
                }
            }
            Phase::Walk { inside } => {
                let inside = inside || de < 0.0;
                if de >= eps {
                    if inside {
                        return Next::Done(self.hit(self.probe));
                    }
                    self.accept(julia, de);
                    self.step()
                } else {
                    self.phase = Phase::Walk { inside };
                    self.walk(julia)
                }
            }
            Phase::Trace => {
                let step = self.step;
                let r_new = de - SHELL_FRACTION * eps;
                if de < eps {
                    if step <= self.r + r_new.max(0.0) {
                        // Covered up to the shell: the hit lies in [s, probe].
                        let fa = self.excess(julia, self.s, self.de);
                        return self.refine(julia, self.s, fa, self.probe, de - eps, 0);
                    }
                } else if self.r + r_new >= step {
                    // The spheres overlap: accepted, and ω from the estimate's slope.
                    let g = (self.de - de) / step;
                    self.accept(julia, de);
                    self.omega = if g > 0.0 {
                        (RELAX * 2.0 / (1.0 + g)).clamp(1.0, MAX_OMEGA)
                    } else {
                        MAX_OMEGA
                    };
                    return self.step();
                }
                // A gap between the spheres: back to the accepted point, a plain step.
                self.omega = 1.0;
                self.step()
            }
            Phase::Refine {
                mut a,
                mut fa,
                mut b,
                mut fb,
                side,
            } => {
                let f = de - eps;
                let side = if f < 0.0 {
                    b = self.probe;
                    fb = f;
                    if side == -1 {
                        fa *= 0.5;
                    }
                    -1
                } else {
                    a = self.probe;
                    fa = f;
                    if side == 1 {
                        fb *= 0.5;
                    }
                    1
                };
                self.refine(julia, a, fa, b, fb, side)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::falsi;

    #[test]
    fn falsi_stays_strictly_inside_its_bracket_or_says_there_is_no_room() {
        // The secant root of f(s) = 1 - s on [0, 4].
        assert_eq!(falsi(0.0, 1.0, 4.0, -3.0), Some(1.0));
        // Rounding outside the bracket falls back to the midpoint.
        assert_eq!(falsi(1.0, 1e-30, 2.0, -1.0), Some(1.5));
        // Adjacent floats (a long chord, ε below an ulp): no point strictly between them.
        let a = 64.0f32;
        let b = f32::from_bits(a.to_bits() + 1);
        assert_eq!(falsi(a, 1e-3, b, -1e-3), None);
        // Two ulps apart: the one float between them.
        let c = f32::from_bits(a.to_bits() + 2);
        assert_eq!(falsi(a, 1e-3, c, -1e-3), Some(b));
    }
}
