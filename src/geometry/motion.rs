//! Motion over a shutter interval: an instance's (or a camera's) placement sampled at `K ≥ 2`
//! evenly spaced instants of the interval (keys), and the placement at any instant between
//! them, for motion blur (ARCHITECTURE.md: the ray tracer, motion blur).
//!
//! Each key `M = T · R · P` is split by the polar decomposition (Higham 1986: Newton's
//! iteration `X ← (X + X⁻ᵀ) / 2`, scaled) into a translation `T`, a rotation `R` (a quaternion)
//! and a symmetric stretch `P` (the identity for rigid motion; any scale and shear otherwise),
//! as pbrt's `AnimatedTransform` does (Pharr, Jakob & Humphreys, *Physically Based Rendering*,
//! 4th ed., §3.9.6). Between two keys the rotation is slerp (the shorter way) and the stretch is
//! lerped; the translation is one of two interpolants, chosen per segment by which is closer to
//! the true placement at the segment's middle ([`Motion::fit`]):
//!
//! - **a cubic** (Hermite, with Catmull-Rom tangents: central differences of the neighbouring
//!   keys, three-point one-sided ones at the ends), exact for an object moving at constant
//!   speed or constant acceleration while it turns about its own origin (a propeller on a
//!   moving plane, a thrown ball), and fourth-order accurate on smooth paths;
//! - **the constant screw motion** joining the keys' rigid parts (the exponential of the se(3)
//!   twist of `G_k⁻¹ G_{k+1}`; Murray, Li & Sastry 1994, §2.3), whose points move on helices
//!   about the screw's axis: exact for a turn about any fixed axis, so for a child carried round
//!   by a turning parent (a clock's hand on its pivot), which a cubic only approximates.
//!
//! The caller chooses the keys (how many, checked against the true motion between them); this
//! module only interpolates them and bounds the swept volume. Evaluation ([`Motion::at`])
//! allocates nothing and costs one `sin_cos` and a few dozen multiplications.

use glam::{Affine3A, DAffine3, DMat3, DQuat, DVec3, Mat3A, Quat, Vec3A};
use thiserror::Error;

use super::intersect::Aabb;

/// Why keys cannot make a motion.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MotionError {
    #[error("a motion needs at least two keys, found {0}")]
    TooFewKeys(usize),
    #[error("key {0} of the motion is singular or not finite: it has no rotation")]
    Singular(usize),
}

/// Below this angle (radians) a segment's screw is treated as a pure translation in the series
/// expansions of its coefficients (their closed forms lose all digits there).
const SMALL_ANGLE: f32 = 1e-4;

/// Samples per segment of [`Motion::bounds`] (each with a midpoint check).
const BOUND_STEPS: usize = 16;

/// One segment, from key `k` to key `k + 1`, in f32.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    /// The rotation at the segment's start.
    q0: Quat,
    /// The translation at the segment's start.
    t0: Vec3A,
    /// The turn's unit axis in the start's body frame (any unit vector when `theta` is 0).
    axis: Vec3A,
    /// The turn over the segment, in `[0, π]`.
    theta: f32,
    /// Whether the translation follows the screw (else the cubic).
    screw: bool,
    /// Screw: the twist's translational part `v` in the start's body frame. Cubic: the
    /// translation's change over the segment, world space.
    v: Vec3A,
    /// Screw: `a × v` and `a × (a × v)`. Cubic: the tangents (per segment) at the start and
    /// the end, world space.
    av: Vec3A,
    aav: Vec3A,
    /// The stretch at the start and its change over the segment.
    p0: Mat3A,
    dp: Mat3A,
}

impl Segment {
    /// The segment from key `(q0, t0, p0)` to key `(q1, t1, p1)`; `screw` chooses the
    /// translation's interpolant, `tangents` are the cubic's (per segment, world space).
    fn new(from: Key, to: Key, screw: bool, tangents: [DVec3; 2]) -> Segment {
        let (q0, t0, p0) = from;
        let (q1, t1, p1) = to;
        let mut dq = q0.conjugate() * q1;
        if dq.w < 0.0 {
            dq = -dq;
        }
        let xyz = DVec3::new(dq.x, dq.y, dq.z);
        let sin_half = xyz.length();
        let theta = 2.0 * sin_half.atan2(dq.w);
        let axis = if sin_half > 0.0 {
            xyz / sin_half
        } else {
            DVec3::X
        };
        let (v, av, aav) = if screw {
            // The twist: V(θa) v = d, the step in the start's body frame, with
            // V⁻¹ = I − [ω]×/2 + (1/θ² − cot(θ/2)/(2θ)) [ω]×², ω = θa.
            let d = q0.conjugate() * (t1 - t0);
            let w = axis * theta;
            let c = if theta < 1e-4 {
                1.0 / 12.0 + theta * theta / 720.0
            } else {
                1.0 / (theta * theta) - 1.0 / ((0.5 * theta).tan() * 2.0 * theta)
            };
            let v = d - 0.5 * w.cross(d) + c * w.cross(w.cross(d));
            let av = axis.cross(v);
            (v, av, axis.cross(av))
        } else {
            (t1 - t0, tangents[0], tangents[1])
        };
        Segment {
            q0: q0.as_quat(),
            t0: t0.as_vec3().into(),
            axis: axis.as_vec3().into(),
            theta: theta as f32,
            screw,
            v: v.as_vec3().into(),
            av: av.as_vec3().into(),
            aav: aav.as_vec3().into(),
            p0: p0.as_mat3().into(),
            dp: (p1 - p0).as_mat3().into(),
        }
    }

    /// The placement at `s ∈ [0, 1]` of the segment.
    #[inline]
    fn at(&self, s: f32) -> Affine3A {
        let phi = s * self.theta;
        let (sin_half, cos_half) = (0.5 * phi).sin_cos();
        let turn = Quat::from_xyzw(
            self.axis.x * sin_half,
            self.axis.y * sin_half,
            self.axis.z * sin_half,
            cos_half,
        );
        let translation = if self.screw {
            // T(s) = T₀ + R₀ V(sω)(s v), with 1 − cos φ = 2 sin²(φ/2), sin φ = 2 sin(φ/2) cos(φ/2).
            let (c1, c2) = if self.theta < SMALL_ANGLE {
                (
                    0.5 * s * s * self.theta,
                    s * s * s * self.theta * self.theta / 6.0,
                )
            } else {
                let one_minus_cos = 2.0 * sin_half * sin_half;
                let sin = 2.0 * sin_half * cos_half;
                (one_minus_cos / self.theta, s - sin / self.theta)
            };
            self.t0 + self.q0 * (self.v * s + self.av * c1 + self.aav * c2)
        } else {
            // Hermite: T₀ + s² (3 − 2s) ΔT + s (1 − s)² m₀ − s² (1 − s) m₁.
            let r = 1.0 - s;
            self.t0 + self.v * (s * s * (3.0 - 2.0 * s)) + self.av * (s * r * r)
                - self.aav * (s * s * r)
        };
        let rotation = Mat3A::from_quat(self.q0 * turn);
        let stretch = self.p0 + self.dp * s;
        Affine3A {
            matrix3: rotation * stretch,
            translation,
        }
    }
}

/// A key split into rotation, translation and stretch (f64).
type Key = (DQuat, DVec3, DMat3);

/// A placement over the shutter interval, `u ∈ [0, 1]` from its opening to its closing: keys at
/// `u = k / (K − 1)`, slerp, lerped stretch and a screw or cubic translation between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    segments: Vec<Segment>,
}

/// The largest distance, over the corners of `object`, between where `a` and `b` put them.
pub fn placement_error(a: &DAffine3, b: &DAffine3, object: &Aabb) -> f64 {
    corners(object)
        .iter()
        .map(|c| {
            let c = c.as_dvec3();
            (a.transform_point3(c) - b.transform_point3(c)).length()
        })
        .fold(0.0, f64::max)
}

impl Motion {
    /// The motion through `keys`, placed at `u = k / (keys.len() − 1)`, fitted to `middles`
    /// (the true placement at the middle of each segment, `keys.len() − 1` of them): each
    /// segment takes the translation interpolant (screw or cubic) that puts `object`'s corners
    /// closer to the middle's. Returns the motion and its error: the largest distance of a
    /// corner from its true place at a middle ([`placement_error`]). Consecutive keys are joined
    /// the shorter way round (a segment turns by at most a half turn), so the caller refines
    /// the keys until the error is small.
    ///
    /// # Errors
    ///
    /// [`MotionError::TooFewKeys`] for fewer than two keys (or `middles` of another length),
    /// [`MotionError::Singular`] for a key whose linear part is singular or not finite (it has
    /// no polar decomposition).
    pub fn fit(
        keys: &[DAffine3],
        middles: &[DAffine3],
        object: &Aabb,
    ) -> Result<(Motion, f64), MotionError> {
        if keys.len() < 2 || middles.len() + 1 != keys.len() {
            return Err(MotionError::TooFewKeys(keys.len()));
        }
        let mut parts: Vec<Key> = Vec::with_capacity(keys.len());
        for (k, m) in keys.iter().enumerate() {
            if !m.translation.is_finite() {
                return Err(MotionError::Singular(k));
            }
            let (r, p) = polar(&m.matrix3).ok_or(MotionError::Singular(k))?;
            parts.push((DQuat::from_mat3(&r).normalize(), m.translation, p));
        }
        // Catmull-Rom tangents of the translations, per segment.
        let t: Vec<DVec3> = parts.iter().map(|p| p.1).collect();
        let n = t.len() - 1;
        let tangent = |j: usize| match (j, n) {
            (_, 1) => t[1] - t[0],
            (0, _) => (4.0 * t[1] - 3.0 * t[0] - t[2]) * 0.5,
            (j, n) if j == n => (3.0 * t[n] - 4.0 * t[n - 1] + t[n - 2]) * 0.5,
            (j, _) => (t[j + 1] - t[j - 1]) * 0.5,
        };
        let mut error = 0.0f64;
        let segments = parts
            .windows(2)
            .zip(middles)
            .enumerate()
            .map(|(k, (w, middle))| {
                let tangents = [tangent(k), tangent(k + 1)];
                let [cubic, screw] = [false, true].map(|screw| {
                    let seg = Segment::new(w[0], w[1], screw, tangents);
                    let e = placement_error(&seg.at(0.5).as_daffine3(), middle, object);
                    (seg, e)
                });
                let (seg, e) = if screw.1 < cubic.1 { screw } else { cubic };
                error = error.max(e);
                seg
            })
            .collect();
        Ok((Motion { segments }, error))
    }

    /// The number of segments (keys − 1).
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// The placement at `u ∈ [0, 1]` (clamped): the first key at 0, the last at 1, each key at
    /// its `u` (to f32 rounding).
    #[inline]
    pub fn at(&self, u: f32) -> Affine3A {
        let n = self.segments.len();
        let x = u.clamp(0.0, 1.0) * n as f32;
        let k = (x as usize).min(n - 1);
        self.segments[k].at(x - k as f32)
    }

    /// World bounds of `object` (object-space bounds) over the whole interval: every placement
    /// [`Motion::at`] can give maps `object` inside them.
    ///
    /// The corners are placed at [`BOUND_STEPS`] + 1 instants per segment; between two
    /// instants a corner leaves the chord joining them by at most its distance at the middle
    /// instant for a circular arc (a helix projects onto one), and the box is grown by twice
    /// the largest such distance, a margin for the stretch's part of the path. A test checks
    /// the bound at random instants of random motions.
    pub fn bounds(&self, object: &Aabb) -> Aabb {
        let corners = corners(object);
        let place = |m: &Affine3A| corners.map(|c| m.transform_point3a(c));
        let mut out = Aabb::empty();
        let mut sagitta = 0.0f32;
        for seg in &self.segments {
            let mut prev = place(&seg.at(0.0));
            for p in prev {
                out.extend(p);
            }
            for i in 1..=BOUND_STEPS {
                let cur = place(&seg.at(i as f32 / BOUND_STEPS as f32));
                let mid = place(&seg.at((i as f32 - 0.5) / BOUND_STEPS as f32));
                for c in 0..8 {
                    out.extend(cur[c]);
                    out.extend(mid[c]);
                    sagitta = sagitta.max((mid[c] - 0.5 * (prev[c] + cur[c])).length());
                }
                prev = cur;
            }
        }
        let grow = Vec3A::splat(2.0 * sagitta);
        Aabb::new(out.min - grow, out.max + grow)
    }
}

/// The eight corners of `b`.
pub fn corners(b: &Aabb) -> [Vec3A; 8] {
    std::array::from_fn(|i| {
        Vec3A::new(
            if i & 1 == 0 { b.min.x } else { b.max.x },
            if i & 2 == 0 { b.min.y } else { b.max.y },
            if i & 4 == 0 { b.min.z } else { b.max.z },
        )
    })
}

/// The Frobenius norm.
fn frobenius(m: &DMat3) -> f64 {
    (m.x_axis.length_squared() + m.y_axis.length_squared() + m.z_axis.length_squared()).sqrt()
}

/// The polar decomposition `m = R P`: `R` a rotation (det +1) and `P` symmetric (positive
/// definite when `det m > 0`, negative definite when `det m < 0`, so that `R` stays a
/// rotation). Higham's (1986) scaled Newton iteration `X ← (γX + (γX)⁻ᵀ) / 2`, `γ =
/// (‖X⁻¹‖_F / ‖X‖_F)^½`, unscaled once close. `None` when `m` is singular or not finite.
fn polar(m: &DMat3) -> Option<(DMat3, DMat3)> {
    let scale = frobenius(m);
    if !(m.is_finite() && scale > 0.0 && m.determinant().abs() > 1e-12 * scale.powi(3)) {
        return None;
    }
    let mut x = *m;
    for _ in 0..64 {
        let inv_t = x.inverse().transpose();
        let (nx, ni) = (frobenius(&x), frobenius(&inv_t));
        let gamma = (ni / nx).sqrt();
        let gamma = if (gamma - 1.0).abs() > 1e-3 {
            gamma
        } else {
            1.0
        };
        let next = (x * gamma + inv_t * (1.0 / gamma)) * 0.5;
        let change = frobenius(&(next - x));
        x = next;
        if change <= 1e-15 * frobenius(&x) {
            break;
        }
    }
    if !x.is_finite() {
        return None;
    }
    let r = if x.determinant() < 0.0 { -x } else { x };
    let p = r.transpose() * *m;
    Some((r, (p + p.transpose()) * 0.5))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rnd(i: u32) -> f64 {
        let mut h = i.wrapping_mul(0x9e37_79b9) ^ 0x85eb_ca6b;
        h ^= h >> 15;
        h = h.wrapping_mul(0x2c1b_3c6d);
        h ^= h >> 12;
        (h >> 8) as f64 / 16_777_216.0
    }

    fn close(a: &Affine3A, b: &DAffine3, tol: f32) -> bool {
        let b = b.as_affine3a();
        (a.matrix3 - b.matrix3)
            .to_cols_array()
            .iter()
            .all(|d| d.abs() < tol)
            && (a.translation - b.translation).abs().max_element() < tol
    }

    #[test]
    fn the_polar_decomposition_splits_rotation_and_stretch() {
        for i in 0..200 {
            let q = DQuat::from_axis_angle(
                DVec3::new(rnd(i) - 0.5, rnd(i + 1000) - 0.5, 0.3).normalize(),
                6.0 * rnd(i + 2000),
            );
            let shear = DMat3::from_cols(
                DVec3::new(0.5 + rnd(i + 3000), 0.3 * rnd(i + 4000), 0.0),
                DVec3::new(0.0, 0.5 + rnd(i + 5000), 0.2),
                DVec3::new(0.1, 0.0, if i % 2 == 0 { 1.0 } else { -0.7 }),
            );
            let m = DMat3::from_quat(q) * shear;
            let (r, p) = polar(&m).unwrap();
            assert!((r.determinant() - 1.0).abs() < 1e-12);
            assert!(frobenius(&(r.transpose() * r - DMat3::IDENTITY)) < 1e-12);
            assert!(frobenius(&(p - p.transpose())) < 1e-12);
            assert!(frobenius(&(r * p - m)) < 1e-12 * frobenius(&m));
        }
        // A rotation times a uniform scale: P is the scale.
        let m = DMat3::from_quat(DQuat::from_rotation_y(2.0)) * 3.0;
        let (_, p) = polar(&m).unwrap();
        assert!(frobenius(&(p - DMat3::IDENTITY * 3.0)) < 1e-12);
        assert!(polar(&DMat3::from_diagonal(DVec3::new(1.0, 0.0, 1.0))).is_none());
        assert!(polar(&DMat3::from_diagonal(DVec3::new(1.0, f64::NAN, 1.0))).is_none());
    }

    /// The motion of `f` over `[0, 1]` from `k` keys, fitted to the true middles.
    fn fitted(f: &dyn Fn(f64) -> DAffine3, k: usize, object: &Aabb) -> (Motion, f64) {
        let n = (k - 1) as f64;
        let keys: Vec<DAffine3> = (0..k).map(|j| f(j as f64 / n)).collect();
        let middles: Vec<DAffine3> = (0..k - 1).map(|j| f((j as f64 + 0.5) / n)).collect();
        Motion::fit(&keys, &middles, object).unwrap()
    }

    /// The keys come back at their instants; between them a turn about a fixed axis (a child
    /// on a turning parent, sliding along the axis: a helix) is exact through the screw, a
    /// parabola (or a line) while turning about the object's own origin through the cubic, and
    /// a motion that is neither converges as the keys get denser.
    #[test]
    fn keys_are_joined_by_the_interpolant_that_fits() {
        let object = Aabb::new(Vec3A::splat(-0.5), Vec3A::splat(0.5));
        let own = DAffine3::from_scale_rotation_translation(
            DVec3::splat(1.5),
            DQuat::from_rotation_x(0.3),
            DVec3::new(2.0, 0.0, 0.5),
        );
        let helix = |u: f64| {
            DAffine3::from_translation(DVec3::new(0.0, 0.0, 3.0 * u))
                * DAffine3::from_rotation_z(170f64.to_radians() * u)
                * own
        };
        let line = |u: f64| {
            DAffine3::from_translation(DVec3::new(3.0 * u, -u - 4.9 * u * u, 0.0))
                * DAffine3::from_rotation_y(2.5 * u)
                * DAffine3::from_scale(DVec3::new(1.0, 2.0, 1.0))
        };
        for (name, f) in [
            ("helix", &helix as &dyn Fn(f64) -> DAffine3),
            ("parabola", &line),
        ] {
            for k in [2usize, 3, 5] {
                if name == "parabola" && k == 2 {
                    continue; // two keys give no curvature
                }
                let (motion, error) = fitted(f, k, &object);
                assert_eq!(motion.segment_count(), k - 1);
                assert!(error < 2e-5, "{name}, {k} keys: {error}");
                for i in 0..=40 {
                    let u = i as f64 / 40.0;
                    assert!(
                        close(&motion.at(u as f32), &f(u), 2e-5),
                        "{name} at {u}, {k} keys"
                    );
                }
            }
        }
        // A turn about a sliding pivot is neither: the error shrinks at least fourfold per
        // halving of the keys' spacing.
        let cycloid = |u: f64| {
            DAffine3::from_translation(DVec3::new(3.0 * u, 0.0, 0.0))
                * DAffine3::from_rotation_z(2.0 * u)
                * own
        };
        let errors: Vec<f64> = [2, 3, 5, 9]
            .map(|k| fitted(&cycloid, k, &object).1)
            .to_vec();
        for w in errors.windows(2) {
            assert!(w[1] < w[0] / 4.0, "{errors:?}");
        }
        // Slow turns use the series: still exact.
        let slow =
            |u: f64| DAffine3::from_rotation_z(1e-6 * u) * DAffine3::from_translation(DVec3::X);
        let (motion, _) = fitted(&slow, 2, &object);
        assert!(close(&motion.at(0.5), &slow(0.5), 1e-6));
        // Too few keys, a singular key.
        assert_eq!(
            Motion::fit(&[slow(0.0)], &[], &object),
            Err(MotionError::TooFewKeys(1))
        );
        let flat = DAffine3::from_mat3(DMat3::from_diagonal(DVec3::new(1.0, 0.0, 1.0)));
        assert_eq!(
            Motion::fit(&[slow(0.0), flat], &[flat], &object),
            Err(MotionError::Singular(1))
        );
    }

    /// The rotation is slerp and the stretch is lerped.
    #[test]
    fn rotation_is_slerp_and_stretch_is_lerped() {
        let a = DAffine3::from_scale(DVec3::new(1.0, 2.0, 1.0));
        let b = DAffine3::from_rotation_y(3.0) * DAffine3::from_scale(DVec3::new(3.0, 2.0, 1.0));
        let object = Aabb::new(Vec3A::splat(-1.0), Vec3A::splat(1.0));
        let (motion, _) = Motion::fit(&[a, b], &[a], &object).unwrap();
        let m = motion.at(0.5);
        let expect =
            DAffine3::from_rotation_y(1.5) * DAffine3::from_scale(DVec3::new(2.0, 2.0, 1.0));
        assert!(close(&m, &expect, 1e-5), "{m:?}");
    }

    /// Every placement at random instants of random motions (turns up to a half turn per
    /// segment, stretch, translation) maps the object box inside the bounds.
    #[test]
    fn bounds_hold_the_swept_box() {
        let object = Aabb::new(Vec3A::new(-0.5, -1.0, -0.2), Vec3A::new(0.7, 1.0, 0.3));
        for case in 0..60u32 {
            let r = |k: u32| rnd(case * 97 + k);
            let key = |j: u32| {
                DAffine3::from_scale_rotation_translation(
                    DVec3::new(0.5 + r(10 + j), 0.5 + r(20 + j), 0.5 + r(30 + j)),
                    DQuat::from_axis_angle(
                        DVec3::new(r(40 + j) - 0.5, r(50 + j) - 0.5, r(60 + j) - 0.5).normalize(),
                        3.0 * r(70 + j) * j as f64,
                    ),
                    DVec3::new(r(80 + j), r(90 + j), r(95 + j)) * 4.0 * j as f64,
                )
            };
            let keys: Vec<DAffine3> = (0..2 + case % 3).map(key).collect();
            // Middles of either kind: the fit then uses both interpolants.
            let middles = &keys[usize::from(case % 2 == 0)..][..keys.len() - 1];
            let (motion, _) = Motion::fit(&keys, middles, &object).unwrap();
            let bounds = motion.bounds(&object);
            for i in 0..2000u32 {
                let m = motion.at(rnd(case * 7919 + i) as f32);
                for c in corners(&object) {
                    let p = m.transform_point3a(c);
                    assert!(
                        bounds.contains_point(p),
                        "case {case}: {p} outside {bounds:?}"
                    );
                }
            }
        }
    }
}
