//! Vector curves over keys: the position, scale and colour half of the interpolation core.
//!
//! A [`VectorCurve`] is built once from key times and [`VectorKey`]s in one of the scene's
//! [`VectorMode`]s (`step | linear | catmull-rom | centripetal | hermite | bezier | bspline`).
//! Construction validates the keys and reduces every mode to one cubic polynomial per segment,
//! `p(u) = a + u (b + u (c + u d))` with `u` in `[0, 1]` over the segment, so that evaluation
//! ([`VectorCurve::eval`]) is a few multiply-adds, allocates nothing and calls nothing dynamic.
//! The curve knows its key times but not what happens outside them: extrapolation, easing and
//! the mapping of scene time to `(segment, u)` beyond [`VectorCurve::locate`]'s clamping belong
//! to the track layer. Values are generic over [`VectorValue`] (`f64`, `DVec2`, `DVec3`, `DVec4`).
//!
//! References for the modes:
//! - Catmull-Rom: E. Catmull and R. Rom, "A class of local interpolating splines", in
//!   *Computer Aided Geometric Design*, Academic Press, 1974. The non-uniform variant used here
//!   takes the tangent at key `i` as the derivative of the parabola through keys `i-1, i, i+1`
//!   at their times.
//! - Centripetal Catmull-Rom: P. J. Barry and R. N. Goldman, "A recursive evaluation algorithm
//!   for a class of Catmull-Rom splines", SIGGRAPH 1988 (the pyramid); C. Yuksel, S. Schaefer and
//!   J. Keyser, "Parameterization and applications of Catmull-Rom curves", *Computer-Aided
//!   Design* 43(7), 2011 (alpha = 0.5: no cusps and no self-intersections within a segment).
//! - Hermite: the glTF 2.0 specification, Appendix C ("Spline Interpolation", `CUBICSPLINE`).
//! - B-spline: the uniform cubic B-spline (e.g. Bartels, Beatty and Barsky, *An Introduction to
//!   Splines for use in Computer Graphics and Geometric Modeling*, 1987).

use std::fmt::{self, Debug};
use std::ops::{Add, Mul, Sub};

use glam::{DVec2, DVec3, DVec4};

use super::key_times::{KeyTimeError, KeyTimes};
use super::named::named_enum;

/// A value that a [`VectorCurve`] can interpolate: a point of a real vector space with a dot
/// product (`f64`, `DVec2`, `DVec3`, `DVec4`).
///
/// `length` is only used by [`VectorMode::Centripetal`] for its knot spacing; the default,
/// `sqrt(dot(self, self))`, overflows for components beyond about `1e154`, and such curves are
/// rejected at construction ([`CurveError::Overflow`]).
pub trait VectorValue:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + Default
    + PartialEq
    + Debug
    + Send
    + Sync
    + 'static
{
    /// The Euclidean dot product.
    fn dot(self, o: Self) -> f64;
    /// The Euclidean length, `sqrt(self . self)`.
    fn length(self) -> f64 {
        self.dot(self).sqrt()
    }
    /// `true` when every component is finite (neither NaN nor infinite).
    fn is_finite(self) -> bool;
}

impl VectorValue for f64 {
    #[inline]
    fn dot(self, o: Self) -> f64 {
        self * o
    }
    #[inline]
    fn length(self) -> f64 {
        self.abs()
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
}

macro_rules! impl_vector_value_for_glam {
    ($($t:ty),*) => {$(
        impl VectorValue for $t {
            #[inline]
            fn dot(self, o: Self) -> f64 {
                <$t>::dot(self, o)
            }
            #[inline]
            fn length(self) -> f64 {
                <$t>::length(self)
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
        }
    )*};
}
impl_vector_value_for_glam!(DVec2, DVec3, DVec4);

named_enum! {
    /// How a [`VectorCurve`] fills the time between its keys.
    ///
    /// The names ([`VectorMode::name`], `Display`, `FromStr`) are those of the scene file.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub enum VectorMode("vector interpolation") {
        /// `step`: the previous key's value up to (not including) the next key time, as glTF
        /// `STEP`.
        Step = "step",
        /// `linear`: straight lines between keys.
        Linear = "linear",
        /// `catmull-rom`: interpolating cubic, C1 in time; tangents from the keys' times
        /// (non-uniform).
        CatmullRom = "catmull-rom",
        /// `centripetal`: Catmull-Rom with centripetal (alpha = 0.5) knot spacing; no cusps.
        Centripetal = "centripetal",
        /// `hermite`: cubic Hermite with the keys' own tangents, as glTF `CUBICSPLINE`.
        Hermite = "hermite",
        /// `bezier`: cubic Bezier segments through the keys with explicit or automatic handles.
        Bezier = "bezier",
        /// `bspline`: uniform cubic B-spline with the keys as control points; C2, approximating.
        BSpline = "bspline",
    }
}

impl VectorMode {
    /// `true` when the curve passes through every key at its key time (all modes but
    /// [`VectorMode::BSpline`], which passes through the first and last key only).
    pub const fn interpolates_keys(self) -> bool {
        !matches!(self, VectorMode::BSpline)
    }
}

/// One key of a [`VectorCurve`]: a value and two optional extras whose meaning depends on the
/// mode.
///
/// - [`VectorMode::Hermite`]: `in_tangent` and `out_tangent` are derivatives in value units
///   **per second** (as glTF's `CUBICSPLINE` in/out tangents); the segment from key `k` to key
///   `k+1` uses key `k`'s `out_tangent` and key `k+1`'s `in_tangent`, each scaled by the segment
///   duration. A key whose in and out tangents are equal is C1 in time.
/// - [`VectorMode::Bezier`]: the same two fields are **absolute handle positions**
///   ([`VectorKey::handle_in`], the control point before the key, and
///   [`VectorKey::handle_out`], the control point after it). A missing handle is automatic:
///   one third of the non-uniform Catmull-Rom tangent, `value ± tangent * duration / 3`, so a
///   Bezier curve without handles is the [`VectorMode::CatmullRom`] curve.
/// - Every other mode ignores both fields.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct VectorKey<V> {
    /// The key's value.
    pub value: V,
    /// Hermite: incoming tangent (per second). Bezier: the handle before the key (a position).
    pub in_tangent: Option<V>,
    /// Hermite: outgoing tangent (per second). Bezier: the handle after the key (a position).
    pub out_tangent: Option<V>,
}

impl<V: Copy> VectorKey<V> {
    /// A key with a value only (tangents or handles absent).
    pub const fn new(value: V) -> Self {
        Self {
            value,
            in_tangent: None,
            out_tangent: None,
        }
    }

    /// A Hermite key with both tangents, in value units per second.
    pub const fn hermite(value: V, in_tangent: V, out_tangent: V) -> Self {
        Self {
            value,
            in_tangent: Some(in_tangent),
            out_tangent: Some(out_tangent),
        }
    }

    /// A Bezier key with optional absolute handle positions (`None`: automatic).
    pub const fn bezier(value: V, handle_in: Option<V>, handle_out: Option<V>) -> Self {
        Self {
            value,
            in_tangent: handle_in,
            out_tangent: handle_out,
        }
    }

    /// The Bezier handle before the key (the same field as `in_tangent`).
    pub const fn handle_in(&self) -> Option<V> {
        self.in_tangent
    }

    /// The Bezier handle after the key (the same field as `out_tangent`).
    pub const fn handle_out(&self) -> Option<V> {
        self.out_tangent
    }
}

/// Which of a key's two tangents (or Bezier handles) an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TangentSide {
    /// `in_tangent` / `handle_in`.
    In,
    /// `out_tangent` / `handle_out`.
    Out,
}

impl fmt::Display for TangentSide {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            TangentSide::In => "in",
            TangentSide::Out => "out",
        })
    }
}

/// Why a [`VectorCurve`] could not be built. Key indices are 0-based, in the order given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CurveError {
    /// No keys, not one time per key, or a bad key time.
    #[error(transparent)]
    Times(#[from] KeyTimeError),
    /// A key value has a NaN or infinite component.
    #[error("key {index}: value {value} is not finite")]
    NonFiniteValue {
        /// The key.
        index: usize,
        /// The value, formatted with `Debug`.
        value: String,
    },
    /// A tangent or Bezier handle has a NaN or infinite component.
    #[error("key {index}: {side} tangent/handle {value} is not finite")]
    NonFiniteTangent {
        /// The key.
        index: usize,
        /// Which one.
        side: TangentSide,
        /// The tangent, formatted with `Debug`.
        value: String,
    },
    /// A Hermite key between the first and the last lacks a tangent.
    #[error(
        "key {index}: hermite interpolation needs an {side} tangent here \
         (only the first key's in tangent and the last key's out tangent may be omitted)"
    )]
    MissingTangent {
        /// The key.
        index: usize,
        /// Which one.
        side: TangentSide,
    },
    /// The keys are so large that a segment's polynomial overflows `f64`.
    #[error("segment {segment} (keys {segment} to {next}): its coefficients overflow f64", next = segment + 1)]
    Overflow {
        /// The segment (from key `segment` to key `segment + 1`).
        segment: usize,
    },
}

/// One segment in power form, `a + u (b + u (c + u d))`, plus its exact end value and
/// `1 / duration`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment<V> {
    a: V,
    b: V,
    c: V,
    d: V,
    /// The value at `u = 1`, returned exactly (the next key for interpolating modes, the next
    /// segment's `a` for the B-spline), so that both segments agree at a key to the last bit.
    end: V,
    inv_h: f64,
}

impl<V: VectorValue> Segment<V> {
    fn constant(p: V) -> Self {
        let z = V::default();
        Self {
            a: p,
            b: z,
            c: z,
            d: z,
            end: p,
            inv_h: 0.0,
        }
    }

    fn is_finite(&self) -> bool {
        self.a.is_finite()
            && self.b.is_finite()
            && self.c.is_finite()
            && self.d.is_finite()
            && self.end.is_finite()
    }
}

/// Power-form coefficients of the cubic Hermite segment from `p0` to `p1` with end derivatives
/// `dp0`, `dp1` with respect to `u` (that is, tangents already multiplied by the duration).
fn hermite_segment<V: VectorValue>(p0: V, p1: V, dp0: V, dp1: V, inv_h: f64) -> Segment<V> {
    Segment {
        a: p0,
        b: dp0,
        c: (p1 - p0) * 3.0 - dp0 * 2.0 - dp1,
        d: (p0 - p1) * 2.0 + dp0 + dp1,
        end: p1,
        inv_h,
    }
}

/// Power-form coefficients of the cubic Bezier segment with control points `p0, p1, p2, p3`.
fn bezier_segment<V: VectorValue>(p0: V, p1: V, p2: V, p3: V, inv_h: f64) -> Segment<V> {
    Segment {
        a: p0,
        b: (p1 - p0) * 3.0,
        c: (p0 - p1 * 2.0 + p2) * 3.0,
        d: (p3 - p0) + (p1 - p2) * 3.0,
        end: p3,
        inv_h,
    }
}

/// `v / d`, or zero when `d` is zero: the limit of the centripetal terms `dP / |dP|^0.5` as two
/// consecutive values coincide.
fn ratio_or_zero<V: VectorValue>(v: V, num: f64, d: f64) -> V {
    if d == 0.0 {
        V::default()
    } else {
        v * (num / d)
    }
}

/// A curve through (or, for the B-spline, near) keys at strictly increasing times, reduced to one
/// cubic polynomial per segment at construction.
///
/// Segment `i` runs from key `i` at `times[i]` to key `i + 1` at `times[i + 1]`; its local
/// parameter is `u = (t - times[i]) / (times[i + 1] - times[i])`. With `n` keys there are
/// `n - 1` segments; a single-key curve is constant and has no segment, but `eval(0, u)`
/// still answers its value (see [`VectorCurve::eval`]).
///
/// What holds, per mode (`p_i` the key values, `t_i` their times):
/// - every mode but `bspline` passes through every key: `eval(i, 0) == p_i` and
///   `eval(i, 1) == p_{i+1}` exactly;
/// - `step` is piecewise constant (`p_i` for `u` in `[0, 1)`, `p_{i+1}` at `u = 1`);
///   `linear` is C0;
/// - `catmull-rom` is C1 in time, also for uneven key times: the tangent at an interior key is
///   the derivative at `t_i` of the parabola through `(t_{i-1}, p_{i-1})`, `(t_i, p_i)`,
///   `(t_{i+1}, p_{i+1})`; at the first and last key it is the one-sided difference
///   `(p_1 - p_0) / (t_1 - t_0)` (resp. at the end), so two keys give a straight line;
/// - `centripetal` is the Barry-Goldman curve with knots `s_{i+1} = s_i + |p_{i+1} - p_i|^0.5`,
///   each segment mapped linearly onto its time interval. It is C1 with respect to the knot
///   parameter `s` and G1 in time: the direction of the velocity is continuous at keys, its
///   magnitude jumps by the ratio of `(s_{i+1} - s_i) / (t_{i+1} - t_i)` on the two sides (use
///   `reparam::ArcLength` for constant speed). By Yuksel et al. (2011) a segment has no cusp and
///   no self-intersection. The end segments use the chord as end tangent (a reflected phantom
///   key). Two consecutive equal values give a constant segment and a zero velocity at both
///   keys (the limit of the pyramid as the two keys merge), never NaN;
/// - `hermite` (glTF `CUBICSPLINE`) on segment `i` with `h = t_{i+1} - t_i`:
///   `p(u) = (2u³-3u²+1) p_i + (u³-2u²+u) h m_i + (-2u³+3u²) p_{i+1} + (u³-u²) h m_{i+1}` with
///   `m_i` key `i`'s out tangent and `m_{i+1}` key `i+1`'s in tangent (per second). It is C1 in
///   time at keys whose in and out tangents are equal. Interior keys need both tangents; the
///   first key's in tangent and the last key's out tangent are never used; a missing first out
///   or last in tangent defaults to the one-sided difference of the `catmull-rom` mode;
/// - `bezier`: control points `p_i`, `handle_out_i`, `handle_in_{i+1}`, `p_{i+1}`; missing
///   handles are automatic (see [`VectorKey`]), which gives exactly the `catmull-rom` curve;
/// - `bspline`: the uniform cubic B-spline with the keys as control points and the phantom
///   controls `p_{-1} = 2 p_0 - p_1`, `p_n = 2 p_{n-1} - p_{n-2}`, segment `i` drawn by
///   `p_{i-1} .. p_{i+2}` over `[t_i, t_{i+1}]`. It passes through the first and the last key
///   only (interior keys pull the curve but are not reached). It is C2 in `u` across segments,
///   hence C2 in time when the key times are evenly spaced; with uneven key times the time
///   derivative jumps by the ratio of the neighbouring durations.
#[derive(Clone, Debug, PartialEq)]
pub struct VectorCurve<V> {
    mode: VectorMode,
    times: KeyTimes,
    values: Vec<V>,
    segments: Vec<Segment<V>>,
}

impl<V: VectorValue> VectorCurve<V> {
    /// Validates the keys and precomputes the segments.
    ///
    /// Preconditions, each reported as a [`CurveError`] naming the key: valid [`KeyTimes`],
    /// one per key (at least one key), finite values, finite
    /// tangents/handles (checked in `hermite` and `bezier` mode only; the other modes ignore
    /// them), and in `hermite` mode both tangents on interior keys.
    pub fn new(mode: VectorMode, times: &[f64], keys: &[VectorKey<V>]) -> Result<Self, CurveError> {
        let times = KeyTimes::for_keys(times, keys.len())?;
        let uses_tangents = matches!(mode, VectorMode::Hermite | VectorMode::Bezier);
        for (index, key) in keys.iter().enumerate() {
            if !key.value.is_finite() {
                return Err(CurveError::NonFiniteValue {
                    index,
                    value: format!("{:?}", key.value),
                });
            }
            if uses_tangents {
                for (side, tangent) in [
                    (TangentSide::In, key.in_tangent),
                    (TangentSide::Out, key.out_tangent),
                ] {
                    match tangent {
                        Some(v) if !v.is_finite() => {
                            return Err(CurveError::NonFiniteTangent {
                                index,
                                side,
                                value: format!("{v:?}"),
                            });
                        }
                        _ => {}
                    }
                }
            }
        }
        let n = keys.len();
        if mode == VectorMode::Hermite {
            for (index, key) in keys.iter().enumerate() {
                if index > 0 && index + 1 < n && key.in_tangent.is_none() {
                    return Err(CurveError::MissingTangent {
                        index,
                        side: TangentSide::In,
                    });
                }
                if index > 0 && index + 1 < n && key.out_tangent.is_none() {
                    return Err(CurveError::MissingTangent {
                        index,
                        side: TangentSide::Out,
                    });
                }
            }
        }

        let values: Vec<V> = keys.iter().map(|k| k.value).collect();
        let segments = if n == 1 {
            vec![Segment::constant(values[0])]
        } else {
            build_segments(mode, &times, &values, keys)
        };
        if let Some(segment) = segments
            .iter()
            .position(|s| !s.is_finite() || !s.inv_h.is_finite())
        {
            return Err(CurveError::Overflow { segment });
        }
        Ok(Self {
            mode,
            times,
            values,
            segments,
        })
    }

    /// The value on `segment` at local parameter `u`.
    ///
    /// `u = 0` is the segment's first key time and gives exactly `p_segment` (for `bspline`, the
    /// curve point there); `u = 1` gives exactly the value at the next key time, which is also
    /// `eval(segment + 1, 0)`. `u` outside `[0, 1]` extrapolates the segment's cubic (`step`
    /// holds: `p_segment` below 1, `p_{segment+1}` from 1 on); NaN gives NaN. A single-key curve
    /// answers its value for `segment == 0`.
    ///
    /// Panics if `segment >= max(segment_count(), 1)`.
    #[inline]
    pub fn eval(&self, segment: usize, u: f64) -> V {
        let s = &self.segments[segment];
        if u == 1.0 || (u > 1.0 && self.mode == VectorMode::Step) {
            return s.end;
        }
        s.a + (s.b + (s.c + s.d * u) * u) * u
    }

    /// The time derivative (value units per second) on `segment` at local parameter `u`:
    /// `dp/du / (t_{segment+1} - t_segment)`. Zero for `step` and for a single-key curve.
    ///
    /// Panics if `segment >= max(segment_count(), 1)`.
    #[inline]
    pub fn eval_derivative(&self, segment: usize, u: f64) -> V {
        let s = &self.segments[segment];
        (s.b + (s.c * 2.0 + s.d * (3.0 * u)) * u) * s.inv_h
    }

    /// The segment and local parameter of time `t`, clamped to the key range.
    ///
    /// Before the first key it answers `(0, 0)`, from the last key on `(segment_count() - 1, 1)`,
    /// at an interior key time `t_i` it answers `(i, 0)`, so that `step` gives the key itself at
    /// its time. A NaN `t` gives `(0, NaN)`. A single-key curve answers `(0, 0)`.
    pub fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.times.len();
        if n == 1 {
            return (0, 0.0);
        }
        if t.is_nan() {
            return (0, f64::NAN);
        }
        if t <= self.times[0] {
            return (0, 0.0);
        }
        if t >= self.times[n - 1] {
            return (n - 2, 1.0);
        }
        let i = self.times.partition_point(|&x| x <= t) - 1;
        let u = (t - self.times[i]) * self.segments[i].inv_h;
        (i, u.clamp(0.0, 1.0))
    }

    /// The value at time `t`, held constant outside the key range: `eval` at [`Self::locate`].
    #[inline]
    pub fn sample(&self, t: f64) -> V {
        let (segment, u) = self.locate(t);
        self.eval(segment, u)
    }

    /// The time derivative at time `t`; zero outside the key range (where `sample` holds).
    pub fn sample_derivative(&self, t: f64) -> V {
        let n = self.times.len();
        if t < self.times[0] || t > self.times[n - 1] {
            return V::default();
        }
        let (segment, u) = self.locate(t);
        self.eval_derivative(segment, u)
    }

    /// The interpolation mode.
    pub fn mode(&self) -> VectorMode {
        self.mode
    }

    /// The number of segments, `key_count() - 1` (0 for a single key).
    pub fn segment_count(&self) -> usize {
        self.times.len() - 1
    }

    /// The number of keys (at least 1).
    pub fn key_count(&self) -> usize {
        self.times.len()
    }

    /// The key times, strictly increasing.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The key values.
    pub fn values(&self) -> &[V] {
        &self.values
    }
}

/// One segment per consecutive key pair, `n >= 2`, inputs validated.
fn build_segments<V: VectorValue>(
    mode: VectorMode,
    t: &[f64],
    p: &[V],
    keys: &[VectorKey<V>],
) -> Vec<Segment<V>> {
    let n = p.len();
    let h = |i: usize| t[i + 1] - t[i];
    let inv_h = |i: usize| 1.0 / h(i);
    match mode {
        VectorMode::Step => (0..n - 1)
            .map(|i| Segment {
                end: p[i + 1],
                inv_h: inv_h(i),
                ..Segment::constant(p[i])
            })
            .collect(),
        VectorMode::Linear => (0..n - 1)
            .map(|i| Segment {
                b: p[i + 1] - p[i],
                end: p[i + 1],
                inv_h: inv_h(i),
                ..Segment::constant(p[i])
            })
            .collect(),
        VectorMode::CatmullRom => {
            let m = catmull_rom_tangents(t, p);
            (0..n - 1)
                .map(|i| hermite_segment(p[i], p[i + 1], m[i] * h(i), m[i + 1] * h(i), inv_h(i)))
                .collect()
        }
        VectorMode::Hermite => {
            let chord = |i: usize| (p[i + 1] - p[i]) * inv_h(i);
            (0..n - 1)
                .map(|i| {
                    let m0 = keys[i].out_tangent.unwrap_or_else(|| chord(i));
                    let m1 = keys[i + 1].in_tangent.unwrap_or_else(|| chord(i));
                    hermite_segment(p[i], p[i + 1], m0 * h(i), m1 * h(i), inv_h(i))
                })
                .collect()
        }
        VectorMode::Bezier => {
            let m = catmull_rom_tangents(t, p);
            (0..n - 1)
                .map(|i| {
                    let third = h(i) / 3.0;
                    let c1 = keys[i].handle_out().unwrap_or_else(|| p[i] + m[i] * third);
                    let c2 = keys[i + 1]
                        .handle_in()
                        .unwrap_or_else(|| p[i + 1] - m[i + 1] * third);
                    bezier_segment(p[i], c1, c2, p[i + 1], inv_h(i))
                })
                .collect()
        }
        VectorMode::Centripetal => (0..n - 1)
            .map(|i| centripetal_segment(p, i, inv_h(i)))
            .collect(),
        VectorMode::BSpline => {
            // Control j in -1..=n with the phantom end controls.
            let ctrl = |j: isize| -> V {
                if j < 0 {
                    p[0] * 2.0 - p[1]
                } else if j as usize >= n {
                    p[n - 1] * 2.0 - p[n - 2]
                } else {
                    p[j as usize]
                }
            };
            let mut segs: Vec<Segment<V>> = (0..n - 1)
                .map(|i| {
                    let i = i as isize;
                    let (c0, c1, c2, c3) = (ctrl(i - 1), ctrl(i), ctrl(i + 1), ctrl(i + 2));
                    let sixth = 1.0 / 6.0;
                    Segment {
                        a: (c0 + c1 * 4.0 + c2) * sixth,
                        b: (c2 - c0) * 0.5,
                        c: (c0 - c1 * 2.0 + c2) * 0.5,
                        d: (c3 - c0 + (c1 - c2) * 3.0) * sixth,
                        end: V::default(),
                        inv_h: inv_h(i as usize),
                    }
                })
                .collect();
            // The curve starts and ends exactly at the end keys; interior joins are bit-equal.
            segs[0].a = p[0];
            for i in 0..n - 2 {
                segs[i].end = segs[i + 1].a;
            }
            segs[n - 2].end = p[n - 1];
            segs
        }
    }
}

/// Non-uniform Catmull-Rom tangents (per second): the derivative of the parabola through the
/// neighbouring keys, one-sided differences at the ends. `n >= 2`.
fn catmull_rom_tangents<V: VectorValue>(t: &[f64], p: &[V]) -> Vec<V> {
    let n = p.len();
    let slope = |i: usize| (p[i + 1] - p[i]) * (1.0 / (t[i + 1] - t[i]));
    (0..n)
        .map(|i| {
            if i == 0 {
                slope(0)
            } else if i == n - 1 {
                slope(n - 2)
            } else {
                let h0 = t[i] - t[i - 1];
                let h1 = t[i + 1] - t[i];
                (slope(i - 1) * h1 + slope(i) * h0) * (1.0 / (h0 + h1))
            }
        })
        .collect()
}

/// The Barry-Goldman segment from `p[i]` to `p[i+1]` with alpha = 0.5, as a Hermite segment in
/// `u`. With `d_jk = |p_k - p_j|^0.5` the knot steps, the end derivatives with respect to `u` are
/// `d12 * [ (P1-P0)/d01 - (P2-P0)/(d01+d12) + (P2-P1)/d12 ]` and the mirrored expression at P2
/// (Yuksel et al. 2011, eq. for the tangents of the pyramid); a missing neighbour (first or last
/// segment) uses the chord `P2 - P1`, and a coincident neighbour the limit 0 of its term.
fn centripetal_segment<V: VectorValue>(p: &[V], i: usize, inv_h: f64) -> Segment<V> {
    let n = p.len();
    let (p1, p2) = (p[i], p[i + 1]);
    let d12 = (p2 - p1).length().sqrt();
    if d12 == 0.0 {
        // Coincident (or so close that the squared length underflows): a straight segment, which
        // is the limit of the pyramid and keeps both ends exact.
        return Segment {
            b: p2 - p1,
            end: p2,
            inv_h,
            ..Segment::constant(p1)
        };
    }
    let chord = p2 - p1;
    let dp1 = if i == 0 {
        chord
    } else {
        let p0 = p[i - 1];
        let d01 = (p1 - p0).length().sqrt();
        ratio_or_zero(p1 - p0, d12, d01) - (p2 - p0) * (d12 / (d01 + d12)) + chord
    };
    let dp2 = if i + 2 >= n {
        chord
    } else {
        let p3 = p[i + 2];
        let d23 = (p3 - p2).length().sqrt();
        chord - (p3 - p1) * (d12 / (d12 + d23)) + ratio_or_zero(p3 - p2, d12, d23)
    };
    hermite_segment(p1, p2, dp1, dp2, inv_h)
}

#[cfg(test)]
mod tests;
