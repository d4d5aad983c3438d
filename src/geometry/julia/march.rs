//! The sphere tracer's march, [`LANES`] rays side by side: the state of each lane's march in
//! vectors of lanes (structure of arrays), advanced by one estimate of every lane at a time with
//! lane masks in place of branches. The packet tracer (`packet.rs`) runs it on the vector
//! estimate; [`Julia::hit_point`] is the same march with one busy lane. One march, so a ray's hit
//! and step count do not depend on which lane or packet it is traced in, nor on whether it is
//! traced alone (module docs of `mod.rs`, "Tracing").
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
//! # Phases
//!
//! Each busy lane is in one phase, a lane mask each:
//! - `first`: the estimate at the chord's start. Below ε there, a ray from outside the sphere
//!   hits at once (the shell reaches the sphere); a ray from inside walks. Otherwise it traces.
//! - `walk`: out of the ε-shell in steps of ε, remembering whether a negative estimate was met
//!   (then the point where the walk leaves the shell is the hit: a ray from inside the solid).
//! - `trace`: the estimate at `probe = s + step` from the accepted point `s`.
//! - `refine`: regula falsi on `f = d − ε` over `[a, b]`, `f(a) > 0 > f(b)`; the end moved last
//!   (`moved_a`, `moved_b`) for the Illinois halving.
//!
//! An occlusion query (`any_hit`) needs no refinement: its march ends at the first bracket, with
//! the bracket's far end `b` as its hit. The refined hit lies in `(a, b]`, so it is inside
//! `(t_min, t_max)` where `b` is (`b` is below the chord's end, and `a` is at or past its start):
//! a ray is occluded exactly where the closest-hit march finds a hit, for about three estimates
//! fewer a blocked ray.
//!
//! Every lane does the same IEEE operations in the same order whatever the other lanes do (a
//! lane's result is selected from the operations of its own values), so a lane's march is one
//! ray's march, bit for bit, on any x86-64; the work that no busy lane needs (the walk and
//! refinement arithmetic while every lane traces) is skipped. Nothing here allocates, locks or
//! dispatches dynamically.

use glam::Vec3A;
use wide::f32x8;

use super::packet::{IDLE, LANES};
use super::quat::{Q4, Q8};
use super::{Julia, MAX_STEPS, SHELL_FRACTION};
use crate::geometry::ray::Ray;

/// The fraction of the largest overlapping over-relaxation `2 / (1 + g)` a step takes.
pub const RELAX: f32 = 0.9;
/// The largest over-relaxation factor (the estimate rising or flat along the ray).
pub const MAX_OMEGA: f32 = 2.0;
/// The hit is refined until its bracket is narrower than this fraction of ε.
pub const REFINE_TOLERANCE: f32 = 0.1;

/// The chord of the bounding sphere that one ray marches along, set up in f64 before its first
/// estimate (module docs of `mod.rs`, "Tracing", step 1).
#[derive(Debug, Clone, Copy)]
pub(super) struct Chord {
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
}

impl Chord {
    /// The chord of `julia`'s bounding sphere that the ray crosses within `(t_min, t_max)`, in
    /// f64; `None` for a bad ray or one that misses the sphere.
    pub(super) fn new(julia: &Julia, ray: &Ray, t_min: f32, t_max: f32) -> Option<Chord> {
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
        Some(Chord {
            base: (o + d * t0).as_vec3a(),
            u: (d / len).as_vec3a(),
            t0,
            len,
            d0: (t0 * len) as f32,
            s_end: ((t1 - t0) * len) as f32,
            t_min,
            t_max,
            from_outside: t_in > f64::from(t_min),
        })
    }

    /// The hit at `s` along the chord, if it lies within `(t_min, t_max)`.
    #[inline]
    fn hit(&self, s: f32) -> Option<(f32, Vec3A)> {
        let t = (self.t0 + f64::from(s) / self.len) as f32;
        (t > self.t_min && t < self.t_max).then(|| (t, self.base + self.u * s))
    }
}

/// All ones in a lane: the lane's bit of a mask.
const TRUE: f32 = f32::from_bits(u32::MAX);

/// Sets lane `l` of `v`.
#[inline(always)]
fn set(v: &mut f32x8, l: usize, x: f32) {
    v.as_mut_array()[l] = x;
}

/// Sets lane `l` of the mask `m`.
#[inline(always)]
fn set_mask(m: &mut f32x8, l: usize, on: bool) {
    set(m, l, if on { TRUE } else { 0.0 });
}

/// The regula falsi point of each lane's `[a, b]`, or the midpoint where rounding puts it
/// outside; and the lanes with room: none where no f32 lies strictly between `a` and `b` (far
/// along a long chord, where ε is below a few ulps of `s`), so that the refinement ends there
/// instead of evaluating the same point again.
#[inline(always)]
fn falsi(a: f32x8, fa: f32x8, b: f32x8, fb: f32x8) -> (f32x8, f32x8) {
    let m = (a * fb - b * fa) / (fb - fa);
    let m = (m.simd_gt(a) & m.simd_lt(b)).select(m, f32x8::splat(0.5) * (a + b));
    (m, m.simd_gt(a) & m.simd_lt(b))
}

/// The marches of [`LANES`] rays, lane by lane (module docs).
pub(super) struct Marches {
    /// All ones for an occlusion query (module docs).
    any_hit: f32x8,
    /// Each lane's chord, for its hit.
    chords: [Option<Chord>; LANES],
    /// The quaternion of each chord's start, the image of its unit direction; idle lanes sit at
    /// [`IDLE`] with a zero direction.
    q0: Q8,
    step4: Q8,
    d0: f32x8,
    s_end: f32x8,
    from_outside: f32x8,
    /// The last accepted point along the chord, its estimate and safe radius, and the
    /// over-relaxation of the next step.
    s: f32x8,
    de: f32x8,
    r: f32x8,
    omega: f32x8,
    /// The step being tried, and where the next estimate is taken (`s + step` while tracing).
    step: f32x8,
    probe: f32x8,
    /// The walk's memory of a negative estimate.
    inside: f32x8,
    /// The refinement's bracket, and which end it moved last.
    a: f32x8,
    fa: f32x8,
    b: f32x8,
    fb: f32x8,
    moved_a: f32x8,
    moved_b: f32x8,
    /// The phases (module docs); no bit set in an idle lane.
    first: f32x8,
    walk: f32x8,
    trace: f32x8,
    refine: f32x8,
    /// Estimates evaluated (exact integers).
    steps: f32x8,
    /// A finished lane's hit: whether it has one, and where along its chord.
    hit: f32x8,
    hit_s: f32x8,
}

impl Marches {
    /// Every lane idle; with `any_hit` every march ends at its first bracket of a crossing
    /// (an occlusion query), else at the refined hit.
    pub(super) fn idle(any_hit: bool) -> Marches {
        let zero = f32x8::splat(0.0);
        let q = |x: f32| f32x8::splat(x);
        Marches {
            any_hit: if any_hit { f32x8::splat(TRUE) } else { zero },
            chords: [None; LANES],
            q0: Q8 {
                r: q(IDLE.r),
                i: q(IDLE.i),
                j: q(IDLE.j),
                k: q(IDLE.k),
            },
            step4: Q8 {
                r: zero,
                i: zero,
                j: zero,
                k: zero,
            },
            d0: zero,
            s_end: zero,
            from_outside: zero,
            s: zero,
            de: zero,
            r: zero,
            omega: zero,
            step: zero,
            probe: zero,
            inside: zero,
            a: zero,
            fa: zero,
            b: zero,
            fb: zero,
            moved_a: zero,
            moved_b: zero,
            first: zero,
            walk: zero,
            trace: zero,
            refine: zero,
            steps: zero,
            hit: zero,
            hit_s: zero,
        }
    }

    /// Starts the march of `chord` in lane `l`, which must not be busy.
    pub(super) fn start(&mut self, julia: &Julia, l: usize, chord: Chord) {
        let q0 = julia.slice.map(chord.base);
        let [ax, ay, az] = julia.slice.axes;
        let u = chord.u;
        let step4 = ax.scale(u.x).add(ay.scale(u.y)).add(az.scale(u.z));
        self.q0.set(l, q0);
        self.step4.set(l, step4);
        set(&mut self.d0, l, chord.d0);
        set(&mut self.s_end, l, chord.s_end);
        set_mask(&mut self.from_outside, l, chord.from_outside);
        for v in [&mut self.s, &mut self.de, &mut self.r, &mut self.step] {
            set(v, l, 0.0);
        }
        set(&mut self.probe, l, 0.0);
        set(&mut self.omega, l, 1.0);
        set(&mut self.steps, l, 0.0);
        set_mask(&mut self.inside, l, false);
        set_mask(&mut self.first, l, true);
        self.chords[l] = Some(chord);
    }

    /// Ends lane `l`'s march: its hit `(t, object point)` and its step count; the lane is idle
    /// until [`Marches::start`].
    pub(super) fn finish(&mut self, l: usize) -> (Option<(f32, Vec3A)>, u32) {
        let chord = self.chords[l].take();
        let hit = self.hit.as_array()[l] != 0.0;
        let s = self.hit_s.as_array()[l];
        let steps = self.steps.as_array()[l] as u32;
        self.q0.set(l, IDLE);
        self.step4.set(l, Q4::default());
        set(&mut self.probe, l, 0.0);
        set_mask(&mut self.hit, l, false);
        (chord.filter(|_| hit).and_then(|c| c.hit(s)), steps)
    }

    /// Whether any lane is marching.
    #[inline]
    pub(super) fn busy(&self) -> bool {
        self.chords.iter().any(Option::is_some)
    }

    /// The quaternions of the next estimates: `q0 + step4 · probe` (the start itself first, as
    /// `probe` is 0 there; [`IDLE`] in idle lanes).
    #[inline(always)]
    pub(super) fn points(&self) -> Q8 {
        let p = self.probe;
        Q8 {
            r: self.q0.r + self.step4.r * p,
            i: self.q0.i + self.step4.i * p,
            j: self.q0.j + self.step4.j * p,
            k: self.q0.k + self.step4.k * p,
        }
    }

    /// Takes the estimates `de` at [`Marches::points`] and moves every busy lane on; returns the
    /// lanes whose march is over (bit `l` for lane `l`), whose hits [`Marches::finish`] reads.
    #[inline(always)]
    pub(super) fn advance(&mut self, julia: &Julia, de: f32x8) -> u32 {
        let splat = f32x8::splat;
        let (zero, one) = (splat(0.0), splat(1.0));
        let threshold = splat(julia.params.threshold);
        let half_pixel = splat(julia.half_pixel);
        // ε at a distance from the ray's origin (`Julia::epsilon`; no NaN reaches it).
        let epsilon = |d: f32x8| threshold.fast_max(half_pixel * d);
        let max_steps = splat(MAX_STEPS as f32);
        let shell = splat(SHELL_FRACTION);

        let busy = self.first | self.walk | self.trace | self.refine;
        self.steps += busy & one;
        let out_of_steps = self.steps.simd_ge(max_steps);
        let eps = epsilon(self.d0 + self.probe);
        let low = de.simd_lt(eps);

        // What each lane does next: done (with its hit at `hit_s` where `hit`), accept `probe`
        // and step from it, step again from `s` with ω = 1, walk on, or refine a bracket.
        let mut done = zero;
        let mut hit = zero;
        let mut hit_s = zero;
        let mut accept = zero;
        let mut retry = zero;
        let mut walk_on = zero;
        // Trace lanes (nearly every lane nearly always).
        let r_new = de - shell * eps;
        let covered = self.step.simd_le(self.r + r_new.fast_max(zero));
        let entered = self.trace & low & covered;
        let overlap = self.trace & !low & (self.r + r_new).simd_ge(self.step);
        let g = (self.de - de) / self.step;
        let relaxed = (splat(RELAX * 2.0) / (one + g))
            .fast_max(one)
            .fast_min(splat(MAX_OMEGA));
        let omega = g.simd_gt(zero).select(relaxed, splat(MAX_OMEGA));
        accept |= overlap;
        retry |= self.trace & !entered & !overlap;
        if (self.first | self.walk).any() {
            // First and walking lanes.
            let first_low = self.first & low;
            done |= first_low & self.from_outside;
            hit |= first_low & self.from_outside;
            let starts_walk = first_low & !self.from_outside;
            let inside = self.inside | ((self.walk | starts_walk) & de.simd_lt(zero));
            let walk_out = self.walk & !low;
            done |= walk_out & inside;
            hit |= walk_out & inside;
            hit_s = (walk_out & inside).select(self.probe, hit_s);
            accept |= (self.first & !low) | (walk_out & !inside);
            walk_on |= starts_walk | (self.walk & low);
            self.inside = inside;
        }
        if (entered | self.refine).any() {
            // Lanes entering the shell start the bracket [s, probe]; refining lanes move the
            // end on the side of f's sign, halving the other end's f when the same end moves
            // twice in a row (Illinois).
            let f = de - eps;
            let neg = self.refine & f.simd_lt(zero);
            let pos = self.refine & !f.simd_lt(zero);
            let half = splat(0.5);
            let fa_moved = (neg & self.moved_b).select(self.fa * half, self.fa);
            let fb_moved = (pos & self.moved_a).select(self.fb * half, self.fb);
            let fa_start = self.de - epsilon(self.d0 + self.s);
            let a = entered.select(self.s, pos.select(self.probe, self.a));
            let fa = entered.select(fa_start, pos.select(f, fa_moved));
            let b = (entered | neg).select(self.probe, self.b);
            let fb = (entered | neg).select(f, fb_moved);
            self.moved_a = pos;
            self.moved_b = neg;
            let bracket = entered | self.refine;
            // The bracket is narrow enough, or out of steps: the hit is b.
            let narrow = (b - a).simd_le(splat(REFINE_TOLERANCE) * epsilon(self.d0 + b));
            let (m, room) = falsi(a, fa, b, fb);
            let ends = bracket & (narrow | out_of_steps | !room | self.any_hit);
            done |= ends;
            hit |= ends;
            hit_s = ends.select(b, hit_s);
            self.a = a;
            self.fa = fa;
            self.b = b;
            self.fb = fb;
            self.probe = (bracket & !ends).select(m, self.probe);
            self.refine = bracket & !ends;
        }
        // Accepted lanes: `probe` becomes the point to trace from, with ω from the slope (trace
        // lanes) or kept (the first point of a trace).
        self.s = accept.select(self.probe, self.s);
        self.r = accept.select(r_new, self.r);
        self.omega = overlap.select(omega, retry.select(one, self.omega));
        self.de = accept.select(de, self.de);
        // Walking lanes: a step of ε.
        let walked = self.probe + eps;
        let walk_ends = walk_on & (walked.simd_ge(self.s_end) | out_of_steps);
        done |= walk_ends;
        self.probe = walk_on.select(walked, self.probe);
        self.walk = walk_on & !walk_ends;
        // Stepping lanes (accepted or retrying): ω r, or r where that leaves the chord.
        let stepping = accept | retry;
        let relaxed_step = self.omega * self.r;
        let past = !(self.s + relaxed_step).simd_lt(self.s_end);
        self.omega = (stepping & past).select(one, self.omega);
        let step = past.select(self.r, relaxed_step);
        let off_chord = !(self.s + step).simd_lt(self.s_end);
        let step_ends = stepping & (off_chord | out_of_steps);
        done |= step_ends;
        self.step = stepping.select(step, self.step);
        self.probe = (stepping & !step_ends).select(self.s + step, self.probe);
        self.trace = stepping & !step_ends;
        self.first = zero;
        // Done lanes leave every phase.
        self.walk &= !done;
        self.refine &= !done;
        self.trace &= !done;
        self.hit = hit & done;
        self.hit_s = hit_s;
        done.to_bitmask()
    }
}

#[cfg(test)]
mod tests {
    use super::{f32x8, falsi};

    /// `falsi` on one bracket (every lane the same).
    fn one(a: f32, fa: f32, b: f32, fb: f32) -> Option<f32> {
        let s = f32x8::splat;
        let (m, room) = falsi(s(a), s(fa), s(b), s(fb));
        let (m, room) = (m.to_array(), room.to_bitmask());
        assert!(room == 0 || room == 0xff);
        assert!(m.iter().all(|x| x.to_bits() == m[0].to_bits()));
        (room != 0).then_some(m[0])
    }

    #[test]
    fn falsi_stays_strictly_inside_its_bracket_or_says_there_is_no_room() {
        // The secant root of f(s) = 1 - s on [0, 4].
        assert_eq!(one(0.0, 1.0, 4.0, -3.0), Some(1.0));
        // Rounding outside the bracket falls back to the midpoint.
        assert_eq!(one(1.0, 1e-30, 2.0, -1.0), Some(1.5));
        // Adjacent floats (a long chord, ε below an ulp): no point strictly between them.
        let a = 64.0f32;
        let b = f32::from_bits(a.to_bits() + 1);
        assert_eq!(one(a, 1e-3, b, -1e-3), None);
        // Two ulps apart: the one float between them.
        let c = f32::from_bits(a.to_bits() + 2);
        assert_eq!(one(a, 1e-3, c, -1e-3), Some(b));
    }
}
