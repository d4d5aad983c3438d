//! Tracks: keyframed values over time. A [`Track`] owns the key times, a curve through the keys
//! (vector or rotation, chosen at run time), easing within each segment, what happens before the
//! first and after the last key, and optionally a reparametrization for constant speed.
//!
//! Sampling finds the segment by binary search, so it costs `O(log n)` in the number of keys.
//! STEP holds the previous key (the glTF rule). A turntable is an axis and an unbounded angle
//! track ([`AxisAngleTrack`]): `0° → 720°` is two full turns, although every shortest-path slerp
//! between two orientations stays below 180°.

use glam::{DQuat, DVec3};

use super::key_times::{KeyTimeError, KeyTimes};
use super::named::named_enum;
use super::reparam::ArcLength;
use super::rotation::angle_between;
use super::rotation_curve::{Orientation, RotationCurve};
use super::vector::{VectorCurve, VectorValue};

/// A curve that a track can sample: a value per segment and fraction of the segment.
pub trait Curve {
    type Value: Copy;
    /// The value on segment `segment` (key `segment` to key `segment + 1`) at `u ∈ [0, 1]`; for
    /// a curve of one key, that key whatever the arguments.
    fn eval(&self, segment: usize, u: f64) -> Self::Value;
    /// How fast the value moves at `(segment, u)`, per unit of `u` (length of the derivative for
    /// vectors, angular speed for rotations): what arc-length reparametrization integrates.
    fn speed(&self, segment: usize, u: f64) -> f64;
}

impl<V: VectorValue> Curve for VectorCurve<V> {
    type Value = V;
    #[inline]
    fn eval(&self, segment: usize, u: f64) -> V {
        VectorCurve::eval(self, segment, u)
    }
    fn speed(&self, segment: usize, u: f64) -> f64 {
        let times = self.times();
        if times.len() < 2 {
            return 0.0;
        }
        // eval_derivative is per second; per unit of u it is that times the segment duration.
        self.eval_derivative(segment, u).length() * (times[segment + 1] - times[segment])
    }
}

impl Curve for RotationCurve {
    type Value = Orientation;
    #[inline]
    fn eval(&self, segment: usize, u: f64) -> Orientation {
        RotationCurve::eval(self, segment, u)
    }
    fn speed(&self, segment: usize, u: f64) -> f64 {
        // Central differences of the rotation angle (one-sided at the segment ends).
        let h = 1e-6;
        let (a, b) = ((u - h).max(0.0), (u + h).min(1.0));
        match (self.eval(segment, a), self.eval(segment, b)) {
            (Orientation::Rotation(p), Orientation::Rotation(q)) => angle_between(p, q) / (b - a),
            (p, q) => {
                let d = q.matrix() - p.matrix();
                d.to_cols_array().iter().map(|x| x * x).sum::<f64>().sqrt() / (b - a)
            }
        }
    }
}

named_enum! {
    /// Easing of the fraction `u` within every segment.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Easing("easing") {
        /// `u` as is.
        #[default]
        None = "none",
        /// Starts slowly: `u²`.
        In = "in",
        /// Ends slowly: `1 − (1 − u)²`.
        Out = "out",
        /// Starts and ends slowly (smoothstep): `3u² − 2u³`; the curve stops at every key.
        InOut = "in-out",
    }
}

impl Easing {
    /// `ease(0) = 0`, `ease(1) = 1`, monotone on `[0, 1]`.
    #[inline]
    pub fn apply(self, u: f64) -> f64 {
        match self {
            Easing::None => u,
            Easing::In => u * u,
            Easing::Out => 1.0 - (1.0 - u) * (1.0 - u),
            Easing::InOut => u * u * (3.0 - 2.0 * u),
        }
    }
}

named_enum! {
    /// What a track does outside its key range.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Extrapolation("extrapolation") {
        /// Hold the first (or last) key's value.
        #[default]
        Hold = "hold",
        /// Repeat the keyed range: the value at `t + duration` is the value at `t`.
        Cycle = "cycle",
        /// Repeat it forwards and backwards alternately.
        PingPong = "ping-pong",
    }
}

/// Keyed values over time: times, a curve, easing, extrapolation, optional constant speed.
#[derive(Debug, Clone)]
pub struct Track<C> {
    times: KeyTimes,
    curve: C,
    easing: Easing,
    before: Extrapolation,
    after: Extrapolation,
    constant_speed: Option<ArcLength>,
}

impl<C: Curve> Track<C> {
    /// A track over `curve`, whose keys are at `times` (valid [`KeyTimes`], as many as the curve
    /// has keys: the curve was built on the same times).
    pub fn new(times: &[f64], curve: C) -> Result<Self, KeyTimeError> {
        Ok(Self {
            times: KeyTimes::new(times)?,
            curve,
            easing: Easing::None,
            before: Extrapolation::Hold,
            after: Extrapolation::Hold,
            constant_speed: None,
        })
    }

    /// Eases the fraction within every segment.
    pub fn with_easing(mut self, easing: Easing) -> Self {
        self.easing = easing;
        self.rebuild_reparam();
        self
    }

    /// What happens before the first key and after the last.
    pub fn with_extrapolation(mut self, before: Extrapolation, after: Extrapolation) -> Self {
        self.before = before;
        self.after = after;
        self
    }

    /// Reparametrizes the keyed range for constant speed (arc length; angular speed for
    /// rotations): the track still starts at the first key at the first key time and ends at the
    /// last key at the last key time, but moves evenly in between. Key times other than the
    /// first and last then no longer fall on their keys.
    pub fn with_constant_speed(mut self, on: bool) -> Self {
        self.constant_speed = None;
        if on {
            self.constant_speed = Some(self.arc_length());
        }
        self
    }

    fn rebuild_reparam(&mut self) {
        if self.constant_speed.is_some() {
            self.constant_speed = Some(self.arc_length());
        }
    }

    fn arc_length(&self) -> ArcLength {
        let (t0, t1) = (self.first_time(), self.last_time());
        ArcLength::new(t0, t1, &self.times, |t| {
            let (segment, u) = self.locate_in_range(t);
            let h = if self.times.len() > 1 {
                self.times[segment + 1] - self.times[segment]
            } else {
                1.0
            };
            // d(value)/dt = d(value)/du' · du'/du · du/dt; the easing's derivative numerically.
            let e = 1e-7;
            let (a, b) = ((u - e).max(0.0), (u + e).min(1.0));
            let du = if b > a {
                (self.easing.apply(b) - self.easing.apply(a)) / (b - a)
            } else {
                1.0
            };
            self.curve.speed(segment, self.easing.apply(u)) * du / h
        })
    }

    /// The curve.
    pub fn curve(&self) -> &C {
        &self.curve
    }

    /// The key times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    pub fn first_time(&self) -> f64 {
        self.times.first()
    }

    pub fn last_time(&self) -> f64 {
        self.times.last()
    }

    /// Maps any time into the keyed range by the extrapolation rules.
    pub fn wrap_time(&self, t: f64) -> f64 {
        let (t0, t1) = (self.first_time(), self.last_time());
        let d = t1 - t0;
        let rule = if t < t0 {
            self.before
        } else if t > t1 {
            self.after
        } else {
            return t;
        };
        if !(d > 0.0) || !t.is_finite() {
            return t.clamp(t0, t1);
        }
        match rule {
            Extrapolation::Hold => t.clamp(t0, t1),
            Extrapolation::Cycle => t0 + (t - t0).rem_euclid(d),
            Extrapolation::PingPong => {
                let p = (t - t0).rem_euclid(2.0 * d);
                if p <= d { t0 + p } else { t0 + 2.0 * d - p }
            }
        }
    }

    /// The segment and the (uneased) fraction of a time inside the keyed range.
    #[inline]
    fn locate_in_range(&self, t: f64) -> (usize, f64) {
        let n = self.times.len();
        if n == 1 {
            return (0, 0.0);
        }
        let i = self.times.partition_point(|&x| x <= t).clamp(1, n - 1) - 1;
        let (a, b) = (self.times[i], self.times[i + 1]);
        (i, ((t - a) / (b - a)).clamp(0.0, 1.0))
    }

    /// The segment and eased fraction at time `t` (after extrapolation and reparametrization).
    pub fn locate(&self, t: f64) -> (usize, f64) {
        let mut t = self.wrap_time(t);
        if let Some(arc) = &self.constant_speed {
            let (t0, t1) = (self.first_time(), self.last_time());
            t = arc.time_at_fraction((t - t0) / (t1 - t0));
        }
        let (segment, u) = self.locate_in_range(t);
        (segment, self.easing.apply(u))
    }

    /// The value at time `t` (seconds).
    #[inline]
    pub fn sample(&self, t: f64) -> C::Value {
        let (segment, u) = self.locate(t);
        self.curve.eval(segment, u)
    }
}

/// A turn about a fixed axis by an animated, unbounded angle: turntables and clock hands.
///
/// `rotation(t)` is the rotation by `angle(t)` radians about `axis`; the angle track may run
/// past 360° (two turns are 720°), which no chain of shortest-path slerps can express.
#[derive(Debug, Clone)]
pub struct AxisAngleTrack<A> {
    axis: DVec3,
    angle: A,
}

impl<A> AxisAngleTrack<A> {
    /// `axis` must be finite and non-zero; it is normalized.
    pub fn new(axis: DVec3, angle: A) -> Option<Self> {
        let len = axis.length();
        (axis.is_finite() && len > 0.0).then(|| Self {
            axis: axis / len,
            angle,
        })
    }

    pub fn axis(&self) -> DVec3 {
        self.axis
    }

    /// The rotation for an angle in radians.
    pub fn rotation(&self, angle: f64) -> DQuat {
        DQuat::from_axis_angle(self.axis, angle)
    }
}

impl<C: Curve<Value = f64>> AxisAngleTrack<Track<C>> {
    /// The rotation at time `t`.
    pub fn sample(&self, t: f64) -> DQuat {
        self.rotation(self.angle.sample(t))
    }
}

#[cfg(test)]
mod tests;
