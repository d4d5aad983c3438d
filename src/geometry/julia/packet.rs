//! Packets: the distance estimate and the sphere tracer of [`Julia::hit_point`] run on
//! [`LANES`] rays at once, each lane computing exactly what the scalar code computes.
//!
//! One estimate is ten or so quaternion squarings, each waiting on the one before: a single ray
//! is bound by the latency of that chain (about 15 cycles a squaring), not by the arithmetic
//! units. Eight independent rays (neighbouring pixels, or their shadow rays) fill the units
//! instead: the iteration runs lane-wise on [`wide::f32x8`] (two SSE registers on baseline
//! x86-64, one AVX register where the build enables AVX; the same IEEE operations either way),
//! the control flow of the march stays scalar per lane. A lane whose orbit has escaped keeps its
//! values (a blend under the lane mask) while the others iterate; the loop stops when every lane
//! has escaped or the iteration limit is reached.
//!
//! # Bit for bit the scalar march
//!
//! Every lane performs the scalar code's operations in the scalar code's order, without fused
//! multiply-adds: `z² + c` as `((r r − i i) − j j) − k k + c_r` and `(2 r) i + c_i`, `|z|²` as
//! `((r r + i i) + j j) + k k`, `|z'|² ← |z'|² (4 |z|²)`. The end of the estimate (the logarithm,
//! the level of the iteration limit) is the scalar code's own function
//! ([`Julia::finish_estimate`]), called per lane, after the quotient and the square root taken
//! lane-wise (IEEE operations, the same in either form). The march is the scalar march's state machine,
//! one step per estimate. So a lane returns the scalar [`Julia::hit_point`]'s hit, `t` and point
//! to the bit, and the same step count (tested: `tests/packet.rs`), whatever the CPU.
//!
//! Nothing here allocates, locks or dispatches dynamically.

use glam::Vec3A;
use wide::f32x8;

use super::quat::Q4;
use super::{Julia, MAX_STEPS, SHELL_FRACTION};
use crate::geometry::intersect::Cost;
use crate::geometry::ray::Ray;

/// Rays per packet.
pub const LANES: usize = 8;

/// Where an idle lane evaluates: far outside every escape radius, so its orbit has escaped
/// before the first squaring.
pub(super) const IDLE: Q4 = Q4::new(1e15, 0.0, 0.0, 0.0);

/// One ray of a packet: `(ray, t_min, t_max)`, or `None` for an idle lane.
pub type Query = Option<(Ray, f32, f32)>;

/// The march of one ray along its chord of the bounding sphere: what [`Julia::hit_point`] sets
/// up before its first estimate, and where it is.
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
    /// Distance marched along the chord, estimates evaluated, and the phase.
    s: f32,
    steps: u32,
    phase: Phase,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// The estimate at the chord's start.
    First,
    /// Walking out of the ε-shell in steps of ε; whether a negative estimate was met.
    Walk { inside: bool },
    /// Sphere tracing.
    Trace,
}

/// What one estimate did to a march.
enum Next {
    /// Evaluate again at the march's new `s`.
    Evaluate,
    /// The march is over: the hit as `(t, object point)`, or none.
    Done(Option<(f32, Vec3A)>),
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
            steps: 0,
            phase: Phase::First,
        })
    }

    /// The quaternion of the next estimate.
    #[inline(always)]
    fn point(&self) -> Q4 {
        match self.phase {
            Phase::First => self.q0,
            _ => self.q0.add(self.step4.scale(self.s)),
        }
    }

    /// The hit at `s` along the chord, if it lies within `(t_min, t_max)`.
    #[inline]
    fn hit(&self, s: f32) -> Option<(f32, Vec3A)> {
        let t = (self.t0 + f64::from(s) / self.len) as f32;
        (t > self.t_min && t < self.t_max).then(|| (t, self.base + self.u * s))
    }

    /// A step of ε out of the shell (phase 3 of the scalar march).
    #[inline]
    fn walk(&mut self, julia: &Julia) -> Next {
        self.s += julia.epsilon(self.d0 + self.s);
        if self.s >= self.s_end || self.steps >= MAX_STEPS {
            return Next::Done(None);
        }
        Next::Evaluate
    }

    /// A sphere-tracing step from the estimate `de` (phase 2 of the scalar march).
    #[inline]
    fn trace(&mut self, julia: &Julia, de: f32) -> Next {
        self.s += de - SHELL_FRACTION * julia.epsilon(self.d0 + self.s);
        if !(self.s < self.s_end) || self.steps >= MAX_STEPS {
            return Next::Done(None);
        }
        self.phase = Phase::Trace;
        Next::Evaluate
    }

    /// Takes the estimate `de` at [`March::point`] and moves on, as the scalar march does.
    #[inline]
    fn advance(&mut self, julia: &Julia, de: f32) -> Next {
        self.steps += 1;
        let eps = julia.epsilon(self.d0 + self.s);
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
                    self.trace(julia, de)
                }
            }
            Phase::Walk { inside } => {
                let inside = inside || de < 0.0;
                if de >= eps {
                    if inside {
                        return Next::Done(self.hit(self.s));
                    }
                    self.trace(julia, de)
                } else {
                    self.phase = Phase::Walk { inside };
                    self.walk(julia)
                }
            }
            Phase::Trace => {
                if de < eps {
                    Next::Done(self.hit(self.s))
                } else {
                    self.trace(julia, de)
                }
            }
        }
    }
}

/// Eight quaternions, one per lane, component by component.
#[derive(Clone, Copy)]
struct Q8 {
    r: f32x8,
    i: f32x8,
    j: f32x8,
    k: f32x8,
}

impl Q8 {
    #[inline(always)]
    fn gather(q: &[Q4; LANES]) -> Q8 {
        Q8 {
            r: f32x8::from_array(q.map(|q| q.r)),
            i: f32x8::from_array(q.map(|q| q.i)),
            j: f32x8::from_array(q.map(|q| q.j)),
            k: f32x8::from_array(q.map(|q| q.k)),
        }
    }

    /// `|q|²` in [`Q4::norm2`]'s order.
    #[inline(always)]
    fn norm2(&self) -> f32x8 {
        self.r * self.r + self.i * self.i + self.j * self.j + self.k * self.k
    }
}

impl Julia {
    /// The estimate at eight quaternions, lane for lane the scalar [`Julia::estimate`], for the
    /// lanes whose bit is set in `busy` (0 for the others).
    #[inline]
    pub(super) fn estimate_packet(&self, q: &[Q4; LANES], busy: u8) -> [f32; LANES] {
        let n_max = self.params.iterations;
        let c = self.c;
        let (cr, ci, cj, ck) = (
            f32x8::splat(c.r),
            f32x8::splat(c.i),
            f32x8::splat(c.j),
            f32x8::splat(c.k),
        );
        let escape2 = f32x8::splat(self.escape2);
        let (two, four, one) = (f32x8::splat(2.0), f32x8::splat(4.0), f32x8::splat(1.0));
        let mut z = Q8::gather(q);
        let mut m2 = z.norm2();
        let mut dz2 = one;
        let mut n = f32x8::splat(0.0);
        // Lanes still iterating: all ones where |z|² ≤ E² (false for NaN, as in the scalar test).
        let mut active = m2.simd_le(escape2);
        for _ in 0..n_max {
            if !active.any() {
                break;
            }
            dz2 = active.select(dz2 * (four * m2), dz2);
            // Escaped lanes go on squaring (their z is not read again): only |z|², |z'|² and n
            // are kept from the step at which each escaped.
            let r2 = two * z.r;
            z = Q8 {
                r: z.r * z.r - z.i * z.i - z.j * z.j - z.k * z.k + cr,
                i: r2 * z.i + ci,
                j: r2 * z.j + cj,
                k: r2 * z.k + ck,
            };
            m2 = active.select(z.norm2(), m2);
            n += active & one;
            active &= m2.simd_le(escape2);
        }
        // The quotient and the square root lane-wise (IEEE, as the scalar code's).
        let root = (m2 / dz2).sqrt().to_array();
        let (m2, n) = (m2.to_array(), n.to_array());
        // Idle lanes (bit l of `busy` clear) skip the logarithm.
        std::array::from_fn(|l| {
            if busy >> l & 1 == 1 {
                self.finish_estimate(m2[l], root[l], n[l] as u32)
            } else {
                0.0
            }
        })
    }

    /// The nearest hit of each of `N` queries as `(t, object point)`, lane for lane what
    /// [`Julia::hit_point`] returns (module docs), adding each query's steps to its `cost`.
    ///
    /// The queries are marched [`LANES`] at a time; a lane whose march ends takes the next query
    /// not yet started, so that the lanes stay busy until the last few marches.
    pub fn hit_points_packet<const N: usize>(
        &self,
        queries: &[Query; N],
        costs: &mut [Cost; N],
    ) -> [Option<(f32, Vec3A)>; N] {
        let mut out = [None; N];
        let mut pending = queries.iter().enumerate().filter_map(|(k, q)| {
            q.and_then(|(ray, t0, t1)| Some((k, March::new(self, &ray, t0, t1)?)))
        });
        let mut lanes: [Option<(usize, March)>; LANES] = [None; LANES];
        let mut points = [IDLE; LANES];
        loop {
            let mut busy = 0u8;
            for (l, (p, lane)) in points.iter_mut().zip(&mut lanes).enumerate() {
                if lane.is_none() {
                    *lane = pending.next();
                }
                *p = match lane {
                    Some((_, m)) => {
                        busy |= 1 << l;
                        m.point()
                    }
                    None => IDLE,
                };
            }
            if busy == 0 {
                return out;
            }
            let des = self.estimate_packet(&points, busy);
            for (lane, de) in lanes.iter_mut().zip(des) {
                let Some((k, m)) = lane.as_mut() else {
                    continue;
                };
                if let Next::Done(hit) = m.advance(self, de) {
                    costs[*k].steps += m.steps;
                    out[*k] = hit;
                    *lane = None;
                }
            }
        }
    }
}
