//! Arc-length reparametrization: moving along a curve at constant speed.
//!
//! [`ArcLength`] takes any curve only through its speed function `t -> |dP/dt|` (a position
//! curve's speed, or a rotation curve's angular speed for constant angular velocity), integrates
//! it once with Gauss-Legendre quadrature into a monotone table, and then maps a fraction `s` of
//! the total length to the curve time at which that fraction has been travelled. Evaluating the
//! curve at `time_at_fraction(s)` with `s` linear in scene time moves at constant speed. The table
//! stores, per interval, the speed at the quadrature nodes, so that the inverse map can refine its
//! table look-up with Newton steps on the exact integral of the interpolated speed: it needs no
//! callback, allocates nothing and is `Send + Sync`. Nothing here knows which kind of curve it is.
//!
//! Quadrature: 8-point Gauss-Legendre (exact for polynomials of degree 15; nodes and weights from
//! Abramowitz and Stegun, *Handbook of Mathematical Functions*, table 25.4), adaptive bisection of
//! each knot span, and barycentric Lagrange interpolation of the node values (Berrut and
//! Trefethen, "Barycentric Lagrange interpolation", SIAM Review 46(3), 2004) for partial integrals.

/// Gauss-Legendre nodes on `[-1, 1]`, ascending.
const GL_X: [f64; 8] = [
    -0.960_289_856_497_536_2,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_2,
];

/// Gauss-Legendre weights matching [`GL_X`]; they sum to 2.
const GL_W: [f64; 8] = [
    0.101_228_536_290_376_26,
    0.222_381_034_453_374_47,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_47,
    0.101_228_536_290_376_26,
];

/// Barycentric weights `1 / prod_{j != k} (x_k - x_j)` of the nodes [`GL_X`].
const BARY: [f64; 8] = barycentric_weights();

const fn barycentric_weights() -> [f64; 8] {
    let mut w = [0.0; 8];
    let mut k = 0;
    while k < 8 {
        let mut prod = 1.0;
        let mut j = 0;
        while j < 8 {
            if j != k {
                prod *= GL_X[k] - GL_X[j];
            }
            j += 1;
        }
        w[k] = 1.0 / prod;
        k += 1;
    }
    w
}

/// Equal pieces each knot span starts with, before adaptive bisection.
const INITIAL_PIECES: usize = 4;
/// Deepest bisection of an initial piece: at most 4096 sub-intervals of it, so that a speed
/// function with noise (finite differences) or a kink cannot make the table explode.
const MAX_DEPTH: u32 = 12;
/// Accepted relative error of a piece's integral and of its interpolated partial integral.
/// Far below what a visible change of speed needs, and above the noise of a speed measured by
/// finite differences (about 1e-10 relative).
const REL_TOL: f64 = 1e-10;
/// Accepted absolute error per piece, as a fraction of the (first estimate of the) total length
/// times the piece's share of the time range.
const ABS_TOL: f64 = 1e-12;

/// The speed interpolated at `z` in `[-1, 1]` from its values at the nodes [`GL_X`].
#[inline]
fn interpolate(samples: &[f64; 8], z: f64) -> f64 {
    let mut num = 0.0;
    let mut den = 0.0;
    for k in 0..8 {
        let dz = z - GL_X[k];
        if dz == 0.0 {
            return samples[k];
        }
        let w = BARY[k] / dz;
        num += w * samples[k];
        den += w;
    }
    num / den
}

/// `∫_{-1}^{z} p(y) dy` of the interpolated speed `p` (a polynomial of degree 7, so the 8-point
/// rule on `[-1, z]` is exact). At `z = 1` it equals the quadrature of the interval.
#[inline]
fn partial_integral(samples: &[f64; 8], z: f64) -> f64 {
    let half = 0.5 * (z + 1.0);
    let mut acc = 0.0;
    for k in 0..8 {
        acc += GL_W[k] * interpolate(samples, -1.0 + (GL_X[k] + 1.0) * half);
    }
    acc * half
}

/// Speed at the nodes mapped to `[a, b]`, and the integral over `[a, b]`.
fn sample_interval(speed: &impl Fn(f64) -> f64, a: f64, b: f64) -> ([f64; 8], f64) {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    let mut samples = [0.0; 8];
    let mut sum = 0.0;
    for k in 0..8 {
        let v = speed(mid + half * GL_X[k]);
        // A speed is a norm: negative, NaN or infinite values are treated as 0 so that the table
        // stays monotone and finite.
        let v = if v > 0.0 && v.is_finite() { v } else { 0.0 };
        samples[k] = v;
        sum += GL_W[k] * v;
    }
    (samples, sum * half)
}

/// The arc-length table of a curve over `[t0, t1]`, built from its speed.
///
/// Identities (up to the quadrature tolerance, about `1e-10` relative): `length_at_time(t0) = 0`,
/// `length_at_time(t1) = total_length()`, `length_at_time(time_at_fraction(s)) = s *
/// total_length()`; `time_at_fraction(0) == t0` and `time_at_fraction(1) == t1` exactly.
#[derive(Clone, Debug, PartialEq)]
pub struct ArcLength {
    t0: f64,
    t1: f64,
    /// Interval boundaries, `times[0] = t0`, last `= t1` (two entries for a degenerate range).
    times: Vec<f64>,
    /// Cumulative length at each boundary, `cum[0] = 0`, non-decreasing.
    cum: Vec<f64>,
    /// Speed at the Gauss-Legendre nodes of each interval (one entry fewer than `times`; empty
    /// for a degenerate range).
    samples: Vec<[f64; 8]>,
}

impl ArcLength {
    /// Integrates `speed` over `[t0, t1]`.
    ///
    /// `knots` are the times where the speed may be non-smooth (a spline's key times); each span
    /// between consecutive knots is integrated on its own, in four pieces that are bisected
    /// adaptively until the 8-point rule and its interpolated partial integral agree with the
    /// two halves' to about `1e-10` (at most 12 levels deep, which also resolves a kink such as
    /// the speed of a 1-D curve that turns around). Knots outside `(t0, t1)`, non-finite or
    /// repeated ones are ignored; they need not be sorted.
    ///
    /// `speed(t)` is called only for `t` in `[t0, t1]` and should be finite and `>= 0`; other
    /// values are taken as 0. If `t0` or `t1` is not finite or `t1 <= t0`, the table is
    /// empty, the total length is 0 and [`ArcLength::time_at_fraction`] is linear.
    pub fn new(t0: f64, t1: f64, knots: &[f64], speed: impl Fn(f64) -> f64) -> Self {
        if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
            return Self {
                t0,
                t1,
                times: vec![t0, t1],
                cum: vec![0.0, 0.0],
                samples: Vec::new(),
            };
        }
        let mut breaks: Vec<f64> = knots
            .iter()
            .copied()
            .filter(|&k| k > t0 && k < t1)
            .collect();
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        breaks.insert(0, t0);
        breaks.push(t1);

        // Initial pieces and a first estimate of the total for the absolute tolerance.
        let mut pieces = Vec::with_capacity((breaks.len() - 1) * INITIAL_PIECES);
        for w in breaks.windows(2) {
            let (a, b) = (w[0], w[1]);
            for p in 0..INITIAL_PIECES {
                let pa = if p == 0 {
                    a
                } else {
                    a + (b - a) * (p as f64 / INITIAL_PIECES as f64)
                };
                let pb = if p + 1 == INITIAL_PIECES {
                    b
                } else {
                    a + (b - a) * ((p + 1) as f64 / INITIAL_PIECES as f64)
                };
                if pb > pa {
                    let (s, i) = sample_interval(&speed, pa, pb);
                    pieces.push((pa, pb, s, i));
                }
            }
        }
        let estimate: f64 = pieces.iter().map(|p| p.3).sum();
        let abs_per_time = ABS_TOL * estimate / (t1 - t0);

        let mut times = vec![t0];
        let mut cum = vec![0.0];
        let mut samples = Vec::with_capacity(pieces.len() * 2);
        let mut stack = Vec::new();
        for (a, b, s, i) in pieces {
            stack.push((a, b, s, i, 0u32));
            while let Some((a, b, s_ab, i_ab, depth)) = stack.pop() {
                let m = 0.5 * (a + b);
                let (s_am, i_am) = sample_interval(&speed, a, m);
                let (s_mb, i_mb) = sample_interval(&speed, m, b);
                let fine = i_am + i_mb;
                let tol = REL_TOL * fine + abs_per_time * (b - a);
                let interpolated_half = 0.5 * (b - a) * partial_integral(&s_ab, 0.0);
                let converged =
                    (i_ab - fine).abs() <= tol && (interpolated_half - i_am).abs() <= tol;
                if converged || depth >= MAX_DEPTH || !(m > a && m < b) {
                    for (end, s, i) in [(m, s_am, i_am), (b, s_mb, i_mb)] {
                        times.push(end);
                        cum.push(cum.last().copied().unwrap_or(0.0) + i);
                        samples.push(s);
                    }
                } else {
                    // Left half first: push it last.
                    stack.push((m, b, s_mb, i_mb, depth + 1));
                    stack.push((a, m, s_am, i_am, depth + 1));
                }
            }
        }
        // The last boundary is t1 exactly (the pieces end on it).
        debug_assert_eq!(times.last().copied(), Some(t1));
        Self {
            t0,
            t1,
            times,
            cum,
            samples,
        }
    }

    /// The integral of the speed over `[t0, t1]`; 0 for a degenerate range or a curve that does
    /// not move.
    pub fn total_length(&self) -> f64 {
        self.cum.last().copied().unwrap_or(0.0)
    }

    /// The start of the time range.
    pub fn start_time(&self) -> f64 {
        self.t0
    }

    /// The end of the time range.
    pub fn end_time(&self) -> f64 {
        self.t1
    }

    /// The number of table intervals (a measure of the work the adaptive quadrature did).
    pub fn interval_count(&self) -> usize {
        self.samples.len()
    }

    /// The length travelled from `t0` to `t`, with `t` clamped to `[t0, t1]` (NaN gives NaN).
    pub fn length_at_time(&self, t: f64) -> f64 {
        if t.is_nan() {
            return f64::NAN;
        }
        if self.samples.is_empty() || t <= self.t0 {
            return 0.0;
        }
        if t >= self.t1 {
            return self.total_length();
        }
        let j = (self.times.partition_point(|&x| x <= t) - 1).min(self.samples.len() - 1);
        let (a, b) = (self.times[j], self.times[j + 1]);
        let z = (2.0 * (t - a) / (b - a) - 1.0).clamp(-1.0, 1.0);
        self.cum[j] + 0.5 * (b - a) * partial_integral(&self.samples[j], z)
    }

    /// The time at which the fraction `s` of the total length has been travelled.
    ///
    /// `s <= 0` gives `t0` and `s >= 1` gives `t1`, exactly; NaN gives NaN. The result is
    /// non-decreasing in `s`. Where the speed is zero over an interval (the curve rests), the
    /// length does not grow there and the map jumps over it: the time answered for the resting
    /// length is the end of the rest. A curve of zero total length (or a degenerate range) maps
    /// `s` linearly, `t0 + s (t1 - t0)`.
    ///
    /// Cost: a binary search in the table and a few safeguarded Newton steps (bisection when a
    /// step leaves the bracket), each an exact integral of the interpolated speed: no
    /// allocation, no call of the speed function.
    pub fn time_at_fraction(&self, s: f64) -> f64 {
        if s.is_nan() {
            return f64::NAN;
        }
        if s <= 0.0 {
            return self.t0;
        }
        if s >= 1.0 {
            return self.t1;
        }
        let total = self.total_length();
        if !(total > 0.0) || self.samples.is_empty() {
            return self.t0 + s * (self.t1 - self.t0);
        }
        let target = s * total;
        let j = self
            .cum
            .partition_point(|&c| c <= target)
            .saturating_sub(1)
            .min(self.samples.len() - 1);
        let (a, b) = (self.times[j], self.times[j + 1]);
        let len = self.cum[j + 1] - self.cum[j];
        let r = target - self.cum[j];
        if !(len > 0.0) {
            return b;
        }
        let samples = &self.samples[j];
        let half = 0.5 * (b - a);
        let tol = 4.0 * f64::EPSILON * total;
        let (mut lo, mut hi) = (-1.0f64, 1.0f64);
        let mut z = (-1.0 + 2.0 * r / len).clamp(-1.0, 1.0);
        for _ in 0..64 {
            let f = half * partial_integral(samples, z) - r;
            if f.abs() <= tol {
                break;
            }
            if f < 0.0 {
                lo = z;
            } else {
                hi = z;
            }
            let d = half * interpolate(samples, z);
            let newton = z - f / d;
            let next = if d > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if next == z || hi - lo <= f64::EPSILON {
                break;
            }
            z = next;
        }
        (a + (z + 1.0) * half).clamp(a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interp::vector::{VectorCurve, VectorKey, VectorMode};
    use glam::DVec3;
    use proptest::prelude::*;

    /// Composite Simpson on `[a, b]` with `n` (even) panels: an independent reference.
    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let h = (b - a) / n as f64;
        let mut s = f(a) + f(b);
        for i in 1..n {
            s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    }

    #[test]
    fn gauss_legendre_rule_is_exact_to_degree_15() {
        assert!((GL_W.iter().sum::<f64>() - 2.0).abs() < 1e-15);
        for deg in 0..=15 {
            let q: f64 = (0..8).map(|k| GL_W[k] * GL_X[k].powi(deg)).sum();
            let exact = if deg % 2 == 1 {
                0.0
            } else {
                2.0 / (deg as f64 + 1.0)
            };
            assert!((q - exact).abs() < 1e-15, "degree {deg}: {q} vs {exact}");
        }
        // The interpolant reproduces a degree-7 polynomial and its integral.
        let p = |z: f64| 1.0 + z - 2.0 * z.powi(3) + 0.5 * z.powi(7);
        let s = GL_X.map(p);
        for z in [-1.0, -0.3, 0.0, 0.77, 1.0] {
            assert!((interpolate(&s, z) - p(z)).abs() < 1e-14);
            let exact = |z: f64| z + z * z / 2.0 - z.powi(4) / 2.0 + z.powi(8) / 16.0;
            assert!(
                (partial_integral(&s, z) - (exact(z) - exact(-1.0))).abs() < 1e-14,
                "{z}"
            );
        }
    }

    fn uneven_curve() -> VectorCurve<DVec3> {
        let times = [0.0, 0.4, 2.5, 2.8, 4.0];
        let values = [
            DVec3::ZERO,
            DVec3::new(3.0, 1.0, 0.0),
            DVec3::new(3.5, 1.2, 0.1),
            DVec3::new(-1.0, 4.0, 2.0),
            DVec3::new(-1.5, 4.0, -3.0),
        ];
        let keys: Vec<_> = values.iter().map(|&v| VectorKey::new(v)).collect();
        VectorCurve::new(VectorMode::CatmullRom, &times, &keys).unwrap()
    }

    #[test]
    fn constant_speed_after_reparametrization() {
        let c = uneven_curve();
        let speed = |t: f64| c.sample_derivative(t).length();
        let al = ArcLength::new(0.0, 4.0, c.times(), speed);
        let total = al.total_length();
        // Reference total, segment by segment.
        let reference: f64 = c
            .times()
            .windows(2)
            .map(|w| simpson(speed, w[0], w[1], 20_000))
            .sum();
        assert!(
            (total - reference).abs() <= 1e-11 * reference,
            "{total} vs {reference}"
        );
        // The speed really is uneven.
        let (lo, hi) = (0..=400)
            .map(|k| speed(k as f64 / 100.0))
            .fold((f64::MAX, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
        assert!(hi > 10.0 * lo, "{lo} {hi}");
        // Equal steps in s cover equal lengths.
        let n = 40;
        let ts: Vec<f64> = (0..=n)
            .map(|k| al.time_at_fraction(k as f64 / n as f64))
            .collect();
        assert_eq!(ts[0], 0.0);
        assert_eq!(ts[n], 4.0);
        for k in 0..n {
            assert!(ts[k + 1] > ts[k]);
            let (a, b) = (ts[k], ts[k + 1]);
            // Integrate piecewise between key times so that Simpson sees a smooth integrand.
            let mut cuts = vec![a];
            cuts.extend(c.times().iter().copied().filter(|&x| x > a && x < b));
            cuts.push(b);
            let len: f64 = cuts
                .windows(2)
                .map(|w| simpson(speed, w[0], w[1], 2_000))
                .sum();
            let want = total / n as f64;
            assert!(
                (len - want).abs() <= 1e-9 * want,
                "step {k}: {len} vs {want}"
            );
            // And the table's own inverse agrees.
            let s = k as f64 / n as f64;
            assert!((al.length_at_time(ts[k]) - s * total).abs() <= 1e-12 * total);
        }
        // Finite-difference speed along s is the total length (chord error O(ds^2)).
        for s in [0.05, 0.3, 0.52, 0.77, 0.95] {
            let ds = 1e-4;
            let p0 = c.sample(al.time_at_fraction(s - ds));
            let p1 = c.sample(al.time_at_fraction(s + ds));
            let v = (p1 - p0).length() / (2.0 * ds);
            assert!((v - total).abs() <= 1e-6 * total, "{s}: {v} vs {total}");
        }
    }

    #[test]
    fn endpoints_are_exact_and_out_of_range_clamps() {
        let al = ArcLength::new(1.25, 3.75, &[], |t| 1.0 + t * t);
        assert_eq!(al.time_at_fraction(0.0), 1.25);
        assert_eq!(al.time_at_fraction(1.0), 3.75);
        assert_eq!(al.time_at_fraction(-0.5), 1.25);
        assert_eq!(al.time_at_fraction(7.0), 3.75);
        assert!(al.time_at_fraction(f64::NAN).is_nan());
        let exact = |t: f64| t + t * t * t / 3.0;
        assert!(
            (al.total_length() - (exact(3.75) - exact(1.25))).abs() < 1e-13 * al.total_length()
        );
        assert_eq!(al.length_at_time(0.0), 0.0);
        assert_eq!(al.length_at_time(9.0), al.total_length());
        assert_eq!(al.start_time(), 1.25);
        assert_eq!(al.end_time(), 3.75);
    }

    #[test]
    fn zero_length_and_degenerate_ranges_map_linearly() {
        let al = ArcLength::new(2.0, 4.0, &[3.0], |_| 0.0);
        assert_eq!(al.total_length(), 0.0);
        assert_eq!(al.time_at_fraction(0.25), 2.5);
        let al = ArcLength::new(2.0, 2.0, &[], |_| 1.0);
        assert_eq!(al.total_length(), 0.0);
        assert_eq!(al.time_at_fraction(0.5), 2.0);
        let al = ArcLength::new(0.0, f64::INFINITY, &[], |_| 1.0);
        assert_eq!(al.total_length(), 0.0);
        // Negative and NaN speeds count as zero.
        let al = ArcLength::new(0.0, 1.0, &[], |t| if t < 0.5 { f64::NAN } else { -1.0 });
        assert_eq!(al.total_length(), 0.0);
    }

    #[test]
    fn a_resting_interval_is_jumped_over() {
        // Speed 0 on [0, 1], then t - 1: length (t-1)^2 / 2, total 0.5.
        let al = ArcLength::new(0.0, 2.0, &[1.0], |t| (t - 1.0).max(0.0));
        assert!((al.total_length() - 0.5).abs() < 1e-15);
        assert_eq!(al.time_at_fraction(0.0), 0.0);
        assert!((al.time_at_fraction(1e-12) - (1.0 + 1e-6)).abs() < 1e-9);
        let t = al.time_at_fraction(0.5);
        assert!((t - (1.0 + 0.5f64.sqrt())).abs() < 1e-13, "{t}");
    }

    #[test]
    fn a_kink_without_a_knot_is_resolved_adaptively() {
        // |cos t| on [0, 3] turns at pi/2: length 2 - sin 3.
        let al = ArcLength::new(0.0, 3.0, &[], |t: f64| t.cos().abs());
        let total = 2.0 - 3.0f64.sin();
        // The documented quadrature tolerance: 1e-10 relative.
        assert!(
            (al.total_length() - total).abs() < 1e-10 * total,
            "{}",
            al.total_length() - total
        );
        // Where the speed vanishes, a length error dL is a time error sqrt(2 dL): at the
        // tolerance, dL = 1e-10 total.
        let t = al.time_at_fraction(1.0 / total);
        let bound = (2.0 * 1e-10 * total).sqrt();
        assert!((t - std::f64::consts::FRAC_PI_2).abs() < bound, "{t}");
        let t = al.time_at_fraction(0.5 / total);
        // Elsewhere a length error dL is a time error dL / speed.
        let expected = 0.5f64.asin();
        assert!((t - expected).abs() < 1e-10 * total / expected.cos(), "{t}");
        assert!(al.interval_count() < 400, "{}", al.interval_count());
    }

    #[test]
    fn angular_speed_works_the_same_way() {
        // A turn whose angle is theta(t) = t^3 has angular speed 3 t^2: constant angular speed
        // means theta(time_at_fraction(s)) = s * theta(1).
        let al = ArcLength::new(0.0, 1.0, &[0.5], |t| 3.0 * t * t);
        for k in 0..=10 {
            let s = k as f64 / 10.0;
            let t = al.time_at_fraction(s);
            assert!((t.powi(3) - s).abs() < 1e-13, "{s}");
        }
    }

    proptest! {
        #[test]
        fn inverse_of_length_and_monotone(
            a in 0.1f64..3.0, b in -2.0f64..2.0, w in 0.5f64..8.0,
            s in prop::collection::vec(0.0f64..1.0, 1..20),
        ) {
            // Positive, uneven speed.
            let speed = move |t: f64| a + (w * t + b).sin() + 1.0 + t * t;
            let al = ArcLength::new(-1.0, 2.0, &[0.0, 1.0], speed);
            let total = al.total_length();
            let mut s = s;
            s.sort_by(f64::total_cmp);
            let mut last = -1.0;
            for &si in &s {
                let t = al.time_at_fraction(si);
                prop_assert!((-1.0..=2.0).contains(&t));
                prop_assert!(t >= last);
                last = t;
                prop_assert!((al.length_at_time(t) - si * total).abs() <= 1e-12 * total);
            }
        }
    }
}
