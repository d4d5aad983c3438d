//! Rotation curves through keyframes: every orientation interpolant of the lecture behind one
//! type, [`RotationCurve`], selected at run time by [`RotationMode`] and evaluated per segment
//! without dynamic dispatch.
//!
//! - `step`, `nlerp`, `slerp` (Shoemake 1985), and the deliberately wrong `matrix-lerp` and
//!   `euler` (lerp of matrix entries / of Euler angles), kept so that scenes can show them;
//! - `squad` (Shoemake 1987) and the spherical Bézier curve (Shoemake 1985, de Casteljau with
//!   slerp), both C1 *in time* even where keys are unevenly spaced: the inner control points are
//!   placed from a tangent per unit of time, which reduces exactly to Shoemake's formulas when the
//!   keys are evenly spaced (the plain formulas make the angular velocity jump at every key whose
//!   neighbouring intervals differ);
//! - `bspline`: the cumulative cubic B-spline on unit quaternions (Kim, Kim & Shin 1995), C2 and
//!   approximating;
//! - `spline`: the C2 interpolating spline of [`super::rotation_spline`];
//! - `minimal-acceleration`: the interpolating curve of least `∫|α|²` of
//!   [`super::minimal_acceleration`] (Ramamoorthi & Barr 1997);
//! - `hermite`: glTF 2.0's `CUBICSPLINE` for rotations (Appendix C): the cubic Hermite spline
//!   of the four quaternion components with explicit tangents, normalized.
//!
//! Keys are hemisphere-aligned before any curve is built, so no segment takes the long way round
//! by accident; except `hermite`, whose keys and tangents are used as given (as glTF says).

use glam::{DMat3, DQuat, DVec3, DVec4};
use thiserror::Error;

use super::euler::{EulerSeq, euler_from_quat, euler_lerp, euler_to_quat};
use super::key_times::{KeyTimeError, KeyTimes};
use super::minimal_acceleration::MinimalAccelerationSpline;
use super::named::named_enum;
use super::quat::{SlerpArc, align_hemispheres, exp, log, nlerp, slerp_unchecked};
use super::rotation::{RotationError, matrix_lerp, quat_from_rotation_matrix};
use super::rotation_spline::{EndCondition, RotationSpline, SplineError};
use super::vector::{VectorCurve, VectorKey, VectorMode};

named_enum! {
    /// How a rotation track interpolates between its keys. The names are the scene file's.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub enum RotationMode("rotation interpolation") {
        /// Hold each key until the next (glTF STEP).
        Step = "step",
        /// Entry-wise lerp of the rotation matrices: not a rotation in between (the lecture's
        /// point).
        MatrixLerp = "matrix-lerp",
        /// Lerp of the three Euler angles of one sequence.
        Euler = "euler",
        /// Normalized lerp of quaternions: the slerp path at uneven speed.
        Nlerp = "nlerp",
        /// Spherical linear interpolation: constant angular speed within each segment.
        Slerp = "slerp",
        /// Shoemake's spherical quadrangle interpolation, C1.
        Squad = "squad",
        /// Spherical cubic Bézier through the keys (Shoemake's control points), C1.
        Bezier = "bezier",
        /// Cumulative cubic B-spline (Kim, Kim & Shin 1995): C2, passes through the first and
        /// last key only.
        BSpline = "bspline",
        /// The C2 interpolating spline: through every key, continuous angular velocity and
        /// acceleration.
        Spline = "spline",
        /// Through every key with the least `∫|α|²` (Barr et al. 1992, Ramamoorthi & Barr
        /// 1997): C2, natural ends, never bending more than `spline`.
        MinimalAcceleration = "minimal-acceleration",
        /// Cubic Hermite of the quaternion's four components with the keys' own tangents (per
        /// second), normalized: glTF `CUBICSPLINE` (built by [`RotationCurve::hermite`]).
        Hermite = "hermite",
    }
}

impl RotationMode {
    /// Whether the curve passes through every key.
    pub fn interpolates(self) -> bool {
        self != RotationMode::BSpline
    }
}

/// One key orientation, in the form the user wrote it.
///
/// The form matters for two modes: `euler` interpolates the angles as written when the key is
/// given in the track's sequence (so 0° → 270° turns three quarters, not a quarter back), and
/// `matrix-lerp` accepts any matrix, rotation or not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RotationKey {
    Quat(DQuat),
    Euler { seq: EulerSeq, angles: DVec3 },
    Matrix(DMat3),
}

impl RotationKey {
    /// The key as a unit quaternion (a matrix must be a rotation).
    pub fn to_quat(&self) -> Result<DQuat, RotationError> {
        match *self {
            RotationKey::Quat(q) => {
                if !q.is_finite() {
                    return Err(RotationError::NonFinite);
                }
                let len = q.length();
                if len == 0.0 {
                    return Err(RotationError::ZeroQuaternion);
                }
                Ok(q / len)
            }
            RotationKey::Euler { seq, angles } => {
                if !angles.is_finite() {
                    return Err(RotationError::NonFinite);
                }
                Ok(euler_to_quat(seq, angles))
            }
            RotationKey::Matrix(m) => quat_from_rotation_matrix(&m),
        }
    }

    /// The key as a matrix (any matrix for a matrix key).
    pub fn to_matrix(&self) -> Result<DMat3, RotationError> {
        match *self {
            RotationKey::Matrix(m) if m.is_finite() => Ok(m),
            RotationKey::Matrix(_) => Err(RotationError::NonFinite),
            _ => Ok(DMat3::from_quat(self.to_quat()?)),
        }
    }

    /// The key's Euler angles in `seq`: as written when the key is in that sequence, otherwise
    /// scipy's canonical branch of its rotation.
    pub fn to_euler(&self, seq: EulerSeq) -> Result<DVec3, RotationError> {
        match *self {
            RotationKey::Euler { seq: s, angles } if s == seq => {
                if angles.is_finite() {
                    Ok(angles)
                } else {
                    Err(RotationError::NonFinite)
                }
            }
            _ => Ok(euler_from_quat(seq, self.to_quat()?).angles),
        }
    }
}

/// The value of a rotation curve: a rotation, or for `matrix-lerp` a general linear map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Orientation {
    Rotation(DQuat),
    /// A 3x3 matrix that need not be a rotation (entry-wise matrix interpolation).
    Linear(DMat3),
}

impl Orientation {
    /// The 3x3 matrix of the orientation.
    pub fn matrix(&self) -> DMat3 {
        match *self {
            Orientation::Rotation(q) => DMat3::from_quat(q),
            Orientation::Linear(m) => m,
        }
    }

    /// The rotation, or `None` for a linear map.
    pub fn quat(&self) -> Option<DQuat> {
        match *self {
            Orientation::Rotation(q) => Some(q),
            Orientation::Linear(_) => None,
        }
    }
}

/// Why a rotation curve could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CurveError {
    /// No keys, not one time per key, or a bad key time.
    #[error(transparent)]
    Times(#[from] KeyTimeError),
    #[error("key {index}: {source}")]
    BadKey {
        index: usize,
        #[source]
        source: RotationError,
    },
    #[error(transparent)]
    Spline(#[from] SplineError),
    /// A `hermite` curve built without its tangents, or with bad ones.
    #[error("hermite: {0}")]
    Hermite(#[from] super::vector::CurveError),
    #[error("a hermite rotation curve needs the keys' tangents (RotationCurve::hermite)")]
    HermiteWithoutTangents,
}

#[derive(Debug, Clone, PartialEq)]
enum Data {
    Step(Vec<DQuat>),
    MatrixLerp(Vec<DMat3>),
    Euler {
        seq: EulerSeq,
        angles: Vec<DVec3>,
    },
    Nlerp(Vec<DQuat>),
    Slerp(Vec<SlerpArc>, DQuat),
    /// Keys and, per segment `i`, the inner points `a_i` (after key i) and `b_{i+1}` (before
    /// key i+1).
    Squad {
        keys: Vec<DQuat>,
        inner: Vec<[DQuat; 2]>,
    },
    /// Per segment, the four de Casteljau control points.
    Bezier(Vec<[DQuat; 4]>),
    /// Per segment, the first control point and the three logs of consecutive controls.
    BSpline(Vec<(DQuat, [DVec3; 3])>),
    Spline(RotationSpline),
    MinimalAcceleration(MinimalAccelerationSpline),
    /// The components `(x, y, z, w)` as a Hermite vector curve; normalized when evaluated.
    Hermite(VectorCurve<DVec4>),
}

/// A rotation curve over keys at strictly increasing times. Segment `i` runs from key `i` to key
/// `i + 1`; [`RotationCurve::eval`] takes the segment and the fraction `u ∈ [0, 1]` within it
/// (the track finds both from the time).
#[derive(Debug, Clone, PartialEq)]
pub struct RotationCurve {
    mode: RotationMode,
    data: Data,
}

/// The tangent at every key in log coordinates, per unit of time: the chord average
/// `(L_{i−1} + L_i) / (h_{i−1} + h_i)` of the neighbouring keys' logs (`L_{i−1} = log(q_{i−1}⁻¹
/// q_i)`, `L_i = log(q_i⁻¹ q_{i+1})`), the non-uniform Catmull-Rom rule of finite differences.
/// At the ends the key is treated as duplicated (`L_{−1} = 0`, `h_{−1} = h_0`), as Shoemake does.
///
/// Chosen over the derivative of the parabola through the three keys, which is second-order
/// accurate but overshoots with very uneven spacing: with the chord average, squad's inner points
/// satisfy `|log(q_i⁻¹ a_i)| = |L_{i−1} h_i − L_i h_{i−1}| / (2 (h_{i−1} + h_i)) ≤ max |L| / 2 ≤ π/4`
/// whatever the spacing, so they never wrap around (which would break C1).
fn key_tangents(h: &[f64], l: &[DVec3]) -> Vec<DVec3> {
    let n = l.len() + 1;
    (0..n)
        .map(|i| {
            let (l_prev, h_prev) = if i == 0 {
                (DVec3::ZERO, h[0])
            } else {
                (l[i - 1], h[i - 1])
            };
            let (l_next, h_next) = if i == n - 1 {
                (DVec3::ZERO, h[n - 2])
            } else {
                (l[i], h[i])
            };
            (l_prev + l_next) / (h_prev + h_next)
        })
        .collect()
}

/// `q_i⁻¹ q_{i+1}` logs and the segment durations of aligned keys.
fn segment_logs(times: &[f64], keys: &[DQuat]) -> (Vec<f64>, Vec<DVec3>) {
    let h = times.windows(2).map(|w| w[1] - w[0]).collect();
    let l = keys
        .windows(2)
        .map(|w| log(w[0].conjugate() * w[1]))
        .collect();
    (h, l)
}

/// Squad's inner points for keys at the given times: per segment `[a_i, b_{i+1}]` with
/// `a_i = q_i exp((Ω_i h_i − L_i)/2)` and `b_{i+1} = q_{i+1} exp((L_i − Ω_{i+1} h_i)/2)`, where
/// `Ω` are the tangents per unit of time. Squad leaves `q_i` with log-velocity `L_i + 2 log(q_i⁻¹
/// a_i)` per unit of `u`, so this makes the velocity per unit of *time* equal to `Ω_i` on both
/// sides of every key. For evenly spaced keys it is exactly Shoemake's
/// `s_i = q_i exp(−(log(q_i⁻¹ q_{i+1}) + log(q_i⁻¹ q_{i−1}))/4)`.
pub fn squad_inner_points(times: &[f64], keys: &[DQuat]) -> Vec<[DQuat; 2]> {
    if keys.len() < 2 {
        return Vec::new();
    }
    let (h, l) = segment_logs(times, keys);
    let omega = key_tangents(&h, &l);
    (0..keys.len() - 1)
        .map(|i| {
            let a = keys[i] * exp((omega[i] * h[i] - l[i]) * 0.5);
            let b = keys[i + 1] * exp((l[i] - omega[i + 1] * h[i]) * 0.5);
            [a, b]
        })
        .collect()
}

/// Shoemake's squad inner points for the plain formula, which ignores key times:
/// `s_i = q_i exp(−(log(q_i⁻¹ q_{i+1}) + log(q_i⁻¹ q_{i−1}))/4)`, end keys duplicated. Kept to
/// show what goes wrong with unevenly spaced keys (the angular velocity jumps at the keys).
pub fn squad_inner_points_uniform(keys: &[DQuat]) -> Vec<DQuat> {
    let n = keys.len();
    (0..n)
        .map(|i| {
            let prev = keys[i.saturating_sub(1)];
            let next = keys[(i + 1).min(n - 1)];
            let inv = keys[i].conjugate();
            keys[i] * exp(-(log(inv * next) + log(inv * prev)) * 0.25)
        })
        .collect()
}

/// Shoemake's squad: `slerp(slerp(q0, q1, u), slerp(a, b, u), 2u(1 − u))`.
///
/// `squad(q0, q1, a, b, 0) = q0`, `… 1) = q1`; the inner points `a`, `b` set the tangents.
#[inline]
pub fn squad(q0: DQuat, q1: DQuat, a: DQuat, b: DQuat, u: f64) -> DQuat {
    slerp_unchecked(
        slerp_unchecked(q0, q1, u),
        slerp_unchecked(a, b, u),
        2.0 * u * (1.0 - u),
    )
}

/// De Casteljau's construction with slerp: the spherical cubic Bézier curve with controls
/// `p0 … p3` at `u` (Shoemake 1985). `u = 0` gives `p0`, `u = 1` gives `p3`.
#[inline]
pub fn spherical_bezier(p: &[DQuat; 4], u: f64) -> DQuat {
    let a = slerp_unchecked(p[0], p[1], u);
    let b = slerp_unchecked(p[1], p[2], u);
    let c = slerp_unchecked(p[2], p[3], u);
    let d = slerp_unchecked(a, b, u);
    let e = slerp_unchecked(b, c, u);
    slerp_unchecked(d, e, u)
}

/// Shoemake's (1985) `Double(p, q) = 2 (p·q) q − p`: `p` reflected through `q`.
fn double(p: DQuat, q: DQuat) -> DQuat {
    q * (2.0 * p.dot(q)) - p
}

/// Shoemake's `Bisect(p, q) = (p + q) / |p + q|`.
fn bisect(p: DQuat, q: DQuat) -> DQuat {
    (p + q).normalize()
}

/// Per segment, the spherical Bézier controls `[q_i, a_i, b_{i+1}, q_{i+1}]`.
///
/// Shoemake's (1985) outgoing control `a_i = slerp(q_i, Bisect(Double(q_{i−1}, q_i), q_{i+1}),
/// ⅓)`, with end keys duplicated, gives the tangent direction `T_i = log(q_i⁻¹ a_i)`. For evenly
/// spaced keys `b_i = Double(a_i, q_i)`, Shoemake's rule; for uneven spacing the two controls
/// around key `i` are `q_i exp(±T_i h / h̄)` with `h` the adjacent interval and `h̄` the mean of the
/// two, so the angular velocity per unit of time is continuous.
pub fn bezier_controls(times: &[f64], keys: &[DQuat]) -> Vec<[DQuat; 4]> {
    let n = keys.len();
    if n < 2 {
        return Vec::new();
    }
    let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let tangent: Vec<DVec3> = (0..n)
        .map(|i| {
            let prev = keys[i.saturating_sub(1)];
            let next = keys[(i + 1).min(n - 1)];
            let reflected = double(prev, keys[i]);
            if (reflected + next).length_squared() < 1e-24 {
                // Bisect of opposite points is undefined (the path doubles back through the
                // key): take the chord-average tangent, `(L_{i−1} + L_i) / 6` per unit of u,
                // which is what Shoemake's construction approximates elsewhere.
                let inv = keys[i].conjugate();
                return (log(inv * next) - log(inv * prev)) / 6.0;
            }
            let target = bisect(reflected, next);
            let a = slerp_unchecked(keys[i], target, 1.0 / 3.0);
            log(keys[i].conjugate() * a)
        })
        .collect();
    let mean = |i: usize| {
        let before = if i == 0 { h[0] } else { h[i - 1] };
        let after = if i == n - 1 { h[n - 2] } else { h[i] };
        0.5 * (before + after)
    };
    (0..n - 1)
        .map(|i| {
            let a = keys[i] * exp(tangent[i] * (h[i] / mean(i)));
            let b = keys[i + 1] * exp(-tangent[i + 1] * (h[i] / mean(i + 1)));
            [keys[i], a, b, keys[i + 1]]
        })
        .collect()
}

/// The cumulative cubic B-spline basis `B̃1, B̃2, B̃3` of Kim, Kim & Shin (1995) at `u ∈ [0, 1]`.
#[inline]
fn cumulative_basis(u: f64) -> [f64; 3] {
    let u2 = u * u;
    let u3 = u2 * u;
    [
        (5.0 + 3.0 * u - 3.0 * u2 + u3) / 6.0,
        (1.0 + 3.0 * u + 3.0 * u2 - 2.0 * u3) / 6.0,
        u3 / 6.0,
    ]
}

/// One segment of the Kim–Kim–Shin cumulative B-spline with controls `c0 … c3`:
/// `c0 Π_{j=1..3} exp(B̃_j(u) log(c_{j−1}⁻¹ c_j))`. C2 across segments, through no control point.
pub fn kks_bspline(c: &[DQuat; 4], u: f64) -> DQuat {
    let w = [
        log(c[0].conjugate() * c[1]),
        log(c[1].conjugate() * c[2]),
        log(c[2].conjugate() * c[3]),
    ];
    kks_eval(c[0], &w, u)
}

#[inline]
fn kks_eval(c0: DQuat, w: &[DVec3; 3], u: f64) -> DQuat {
    let b = cumulative_basis(u);
    c0 * exp(w[0] * b[0]) * exp(w[1] * b[1]) * exp(w[2] * b[2])
}

impl RotationCurve {
    /// Builds the curve of `mode` through `keys` at `times` (valid [`KeyTimes`], one per key).
    /// `seq` is the Euler sequence of the `euler` mode (ignored otherwise).
    ///
    /// A single key gives a constant curve. Matrix keys must be rotations except in
    /// `matrix-lerp`.
    pub fn new(
        mode: RotationMode,
        times: &[f64],
        keys: &[RotationKey],
        seq: EulerSeq,
    ) -> Result<Self, CurveError> {
        let times = &KeyTimes::for_keys(times, keys.len())?;
        let data = match mode {
            RotationMode::MatrixLerp => Data::MatrixLerp(
                keys.iter()
                    .enumerate()
                    .map(|(index, k)| {
                        k.to_matrix()
                            .map_err(|source| CurveError::BadKey { index, source })
                    })
                    .collect::<Result<_, _>>()?,
            ),
            RotationMode::Euler => Data::Euler {
                seq,
                angles: keys
                    .iter()
                    .enumerate()
                    .map(|(index, k)| {
                        k.to_euler(seq)
                            .map_err(|source| CurveError::BadKey { index, source })
                    })
                    .collect::<Result<_, _>>()?,
            },
            _ => {
                let mut q: Vec<DQuat> = keys
                    .iter()
                    .enumerate()
                    .map(|(index, k)| {
                        k.to_quat()
                            .map_err(|source| CurveError::BadKey { index, source })
                    })
                    .collect::<Result<_, _>>()?;
                align_hemispheres(&mut q);
                Self::quaternion_data(mode, times, q)?
            }
        };
        Ok(Self { mode, data })
    }

    /// glTF `CUBICSPLINE` for rotations (glTF 2.0 Appendix C): on segment `i` with
    /// `h = t_{i+1} − t_i`, `q(u) = normalize((2u³−3u²+1) q_i + (u³−2u²+u) h b_i + (−2u³+3u²)
    /// q_{i+1} + (u³−u²) h a_{i+1})` with `b_i` key `i`'s out-tangent and `a_{i+1}` key `i+1`'s
    /// in-tangent, per second, component by component. The keys `(value, in, out)` are used as
    /// given: no normalization and no hemisphere alignment before the sum. `u = 0` gives
    /// `q_i / |q_i|`.
    ///
    /// # Errors
    ///
    /// Bad key times, a non-finite value or tangent, or a zero key.
    pub fn hermite(times: &[f64], keys: &[(DQuat, DQuat, DQuat)]) -> Result<Self, CurveError> {
        let v = |q: DQuat| DVec4::new(q.x, q.y, q.z, q.w);
        if let Some(index) = keys.iter().position(|k| k.0.length_squared() == 0.0) {
            return Err(CurveError::BadKey {
                index,
                source: RotationError::ZeroQuaternion,
            });
        }
        let vk: Vec<VectorKey<DVec4>> = keys
            .iter()
            .map(|&(q, a, b)| VectorKey::hermite(v(q), v(a), v(b)))
            .collect();
        Ok(Self {
            mode: RotationMode::Hermite,
            data: Data::Hermite(VectorCurve::new(VectorMode::Hermite, times, &vk)?),
        })
    }

    /// Builds the curve from unit quaternion keys.
    pub fn from_quats(
        mode: RotationMode,
        times: &[f64],
        keys: &[DQuat],
    ) -> Result<Self, CurveError> {
        let keys: Vec<RotationKey> = keys.iter().map(|&q| RotationKey::Quat(q)).collect();
        Self::new(mode, times, &keys, EulerSeq::default())
    }

    fn quaternion_data(
        mode: RotationMode,
        times: &[f64],
        q: Vec<DQuat>,
    ) -> Result<Data, CurveError> {
        let n = q.len();
        Ok(match mode {
            RotationMode::Step => Data::Step(q),
            RotationMode::Nlerp => Data::Nlerp(q),
            RotationMode::Slerp => {
                let last = q[n - 1];
                Data::Slerp(
                    q.windows(2).map(|w| SlerpArc::new(w[0], w[1])).collect(),
                    last,
                )
            }
            RotationMode::Squad => Data::Squad {
                inner: squad_inner_points(times, &q),
                keys: q,
            },
            RotationMode::Bezier => {
                if n == 1 {
                    Data::Step(q)
                } else {
                    Data::Bezier(bezier_controls(times, &q))
                }
            }
            RotationMode::BSpline => {
                if n == 1 {
                    return Ok(Data::Step(q));
                }
                // Phantom controls reflected through the end keys, so the curve starts at the
                // first key and ends at the last.
                let first = q[0] * (q[1].conjugate() * q[0]);
                let last = q[n - 1] * (q[n - 2].conjugate() * q[n - 1]);
                let mut c = Vec::with_capacity(n + 2);
                c.push(first);
                c.extend_from_slice(&q);
                c.push(last);
                align_hemispheres(&mut c);
                Data::BSpline(
                    c.windows(4)
                        .map(|w| {
                            (
                                w[0],
                                [
                                    log(w[0].conjugate() * w[1]),
                                    log(w[1].conjugate() * w[2]),
                                    log(w[2].conjugate() * w[3]),
                                ],
                            )
                        })
                        .collect(),
                )
            }
            RotationMode::Spline => {
                if n == 1 {
                    Data::Step(q)
                } else {
                    Data::Spline(RotationSpline::new(times, &q, EndCondition::Natural)?)
                }
            }
            RotationMode::MinimalAcceleration => {
                if n == 1 {
                    Data::Step(q)
                } else {
                    Data::MinimalAcceleration(MinimalAccelerationSpline::new(times, &q)?)
                }
            }
            // Without tangents: zero tangents (the keys used as given, unaligned).
            RotationMode::Hermite => {
                let z = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
                let keys: Vec<(DQuat, DQuat, DQuat)> = q.iter().map(|&k| (k, z, z)).collect();
                return Ok(Self::hermite(times, &keys)?.data);
            }
            RotationMode::MatrixLerp | RotationMode::Euler => unreachable!("handled by the caller"),
        })
    }

    /// The interpolation mode.
    pub fn mode(&self) -> RotationMode {
        self.mode
    }

    /// The orientation on segment `segment` (key `segment` to key `segment + 1`) at `u ∈ [0, 1]`.
    ///
    /// `u = 0` gives key `segment` and `u = 1` key `segment + 1` for every mode but `bspline`
    /// (which passes through the first and last key only). A curve of one key is constant: any
    /// segment and `u` give that key. Precondition: `segment + 1 < key count` unless the curve
    /// has a single key.
    #[inline]
    pub fn eval(&self, segment: usize, u: f64) -> Orientation {
        let q = match &self.data {
            Data::Step(q) => {
                if q.len() == 1 {
                    q[0]
                } else if u >= 1.0 {
                    q[segment + 1]
                } else {
                    q[segment]
                }
            }
            Data::MatrixLerp(m) => {
                return Orientation::Linear(if m.len() == 1 {
                    m[0]
                } else {
                    matrix_lerp(&m[segment], &m[segment + 1], u)
                });
            }
            Data::Euler { seq, angles } => {
                let a = if angles.len() == 1 {
                    angles[0]
                } else {
                    euler_lerp(angles[segment], angles[segment + 1], u)
                };
                euler_to_quat(*seq, a)
            }
            Data::Nlerp(q) => {
                if q.len() == 1 {
                    q[0]
                } else {
                    nlerp(q[segment], q[segment + 1], u)
                }
            }
            Data::Slerp(arcs, last) => match arcs.get(segment) {
                Some(arc) => arc.eval(u),
                None => *last,
            },
            Data::Squad { keys, inner } => match inner.get(segment) {
                Some([a, b]) => squad(keys[segment], keys[segment + 1], *a, *b, u),
                None => keys[0],
            },
            Data::Bezier(c) => spherical_bezier(&c[segment], u),
            Data::BSpline(c) => {
                let (c0, w) = &c[segment];
                kks_eval(*c0, w, u)
            }
            Data::Spline(s) => s.eval(segment, u),
            Data::MinimalAcceleration(s) => s.eval(segment, u),
            Data::Hermite(c) => {
                let v = c.eval(segment, u);
                let len = v.length();
                if len > 0.0 {
                    DQuat::from_vec4(v / len)
                } else {
                    DQuat::IDENTITY
                }
            }
        };
        Orientation::Rotation(q)
    }
}

#[cfg(test)]
mod tests;
