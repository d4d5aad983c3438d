//! Euler angles: the twelve axis sequences (six Tait-Bryan `XYZ XZY YXZ YZX ZXY ZYX`, six proper
//! Euler `XYX XZX YXY YZY ZXZ ZYZ`), each intrinsic or extrinsic, named exactly as scipy names
//! them; conversion to and from quaternions and rotation matrices on scipy's canonical branch,
//! with gimbal-lock detection; and the lecture's Euler interpolation (a lerp of the three angles).
//!
//! Conventions (ARCHITECTURE.md): angles are radians; rotations are active and act on column
//! vectors, `R_x(t) = [[1, 0, 0], [0, cos t, -sin t], [0, sin t, cos t]]`. An upper-case sequence
//! is *intrinsic* (each rotation about the axes as already rotated, the moving frame):
//! `"XYZ"` with angles `(a, b, c)` is `R = R_x(a) R_y(b) R_z(c)`. A lower-case sequence is
//! *extrinsic* (each rotation about the fixed world axes): `"xyz"` with `(a, b, c)` is
//! `R = R_z(c) R_y(b) R_x(a)`. Hence intrinsic `"XYZ"` with `(a, b, c)` is the same rotation as
//! extrinsic `"zyx"` with `(c, b, a)` ([`EulerSeq::reversed`]). The angles are always listed in
//! the order of the letters of the sequence.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::fmt;
use std::str::FromStr;

use glam::{DMat3, DQuat, DVec3};
use thiserror::Error;

/// How close (radians) the middle angle must come to its singular value (0 or π for proper
/// Euler sequences, ±π/2 for Tait-Bryan ones) for [`euler_from_quat`] to report gimbal lock;
/// scipy's threshold.
pub const GIMBAL_LOCK_TOLERANCE: f64 = 1e-7;

/// One of the three coordinate axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    /// 0, 1, 2 for X, Y, Z.
    pub const fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The unit vector along the axis.
    pub const fn unit(self) -> DVec3 {
        match self {
            Axis::X => DVec3::X,
            Axis::Y => DVec3::Y,
            Axis::Z => DVec3::Z,
        }
    }

    /// The letter of the axis, upper case (`'X'`) or lower case (`'x'`).
    pub const fn letter(self, upper: bool) -> char {
        match (self, upper) {
            (Axis::X, true) => 'X',
            (Axis::Y, true) => 'Y',
            (Axis::Z, true) => 'Z',
            (Axis::X, false) => 'x',
            (Axis::Y, false) => 'y',
            (Axis::Z, false) => 'z',
        }
    }

    /// The axis of a letter and whether the letter is upper case; `None` for any other character.
    pub const fn from_letter(c: char) -> Option<(Axis, bool)> {
        match c {
            'X' => Some((Axis::X, true)),
            'Y' => Some((Axis::Y, true)),
            'Z' => Some((Axis::Z, true)),
            'x' => Some((Axis::X, false)),
            'y' => Some((Axis::Y, false)),
            'z' => Some((Axis::Z, false)),
            _ => None,
        }
    }
}

/// Why a string is not an Euler sequence name.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum EulerError {
    #[error(
        "{name:?}: expected 3 letters (X, Y, Z for intrinsic or x, y, z for extrinsic), got {len}"
    )]
    WrongLength { name: String, len: usize },
    #[error(
        "{name:?}: {found:?} is not an axis; expected X, Y, Z (intrinsic) or x, y, z (extrinsic)"
    )]
    NotAnAxis { name: String, found: char },
    #[error(
        "{name:?}: mixed case; write all upper case (intrinsic, about the moving axes) or all lower case (extrinsic, about the fixed axes)"
    )]
    MixedCase { name: String },
    #[error("{name:?}: two consecutive axes are the same")]
    RepeatedAxis { name: String },
}

/// An Euler axis sequence, scipy style: three axes, consecutive ones different, and whether the
/// rotations are intrinsic (about the moving axes, written upper case, `R = R_a0 R_a1 R_a2`) or
/// extrinsic (about the fixed axes, written lower case, `R = R_a2 R_a1 R_a0`).
///
/// Build one with [`EulerSeq::parse`] / [`str::parse`], or take it from [`EulerSeq::ALL`]. The
/// fields are public; a hand-built sequence with two equal consecutive axes is not a valid
/// sequence ([`EulerSeq::is_valid`]) and the `euler_from_*` functions return NaN angles for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct EulerSeq {
    pub axes: [Axis; 3],
    pub intrinsic: bool,
}

const fn seq(a: Axis, b: Axis, c: Axis, intrinsic: bool) -> EulerSeq {
    EulerSeq {
        axes: [a, b, c],
        intrinsic,
    }
}

impl EulerSeq {
    /// All 24 sequences, in the order `XYZ xyz XZY xzy YXZ yxz YZX yzx ZXY zxy ZYX zyx` (the six
    /// Tait-Bryan ones), then `XYX xyx XZX xzx YXY yxy YZY yzy ZXZ zxz ZYZ zyz` (proper Euler).
    pub const ALL: [EulerSeq; 24] = {
        use Axis::{X, Y, Z};
        [
            seq(X, Y, Z, true),
            seq(X, Y, Z, false),
            seq(X, Z, Y, true),
            seq(X, Z, Y, false),
            seq(Y, X, Z, true),
            seq(Y, X, Z, false),
            seq(Y, Z, X, true),
            seq(Y, Z, X, false),
            seq(Z, X, Y, true),
            seq(Z, X, Y, false),
            seq(Z, Y, X, true),
            seq(Z, Y, X, false),
            seq(X, Y, X, true),
            seq(X, Y, X, false),
            seq(X, Z, X, true),
            seq(X, Z, X, false),
            seq(Y, X, Y, true),
            seq(Y, X, Y, false),
            seq(Y, Z, Y, true),
            seq(Y, Z, Y, false),
            seq(Z, X, Z, true),
            seq(Z, X, Z, false),
            seq(Z, Y, Z, true),
            seq(Z, Y, Z, false),
        ]
    };

    /// Parses a scipy sequence name: exactly three letters from `X Y Z` (intrinsic) or from
    /// `x y z` (extrinsic), not mixed, no two consecutive letters equal. No whitespace is trimmed.
    ///
    /// # Errors
    ///
    /// [`EulerError`] naming the input: not three characters, a character that is not an axis
    /// letter, mixed case, or two equal consecutive axes (e.g. `"XXY"`).
    pub fn parse(name: &str) -> Result<EulerSeq, EulerError> {
        let len = name.chars().count();
        if len != 3 {
            return Err(EulerError::WrongLength {
                name: name.to_owned(),
                len,
            });
        }
        let mut axes = [Axis::X; 3];
        let mut cases = [false; 3];
        for (k, c) in name.chars().enumerate() {
            let Some((axis, upper)) = Axis::from_letter(c) else {
                return Err(EulerError::NotAnAxis {
                    name: name.to_owned(),
                    found: c,
                });
            };
            axes[k] = axis;
            cases[k] = upper;
        }
        if cases[0] != cases[1] || cases[1] != cases[2] {
            return Err(EulerError::MixedCase {
                name: name.to_owned(),
            });
        }
        let seq = EulerSeq {
            axes,
            intrinsic: cases[0],
        };
        if !seq.is_valid() {
            return Err(EulerError::RepeatedAxis {
                name: name.to_owned(),
            });
        }
        Ok(seq)
    }

    /// Whether no two consecutive axes are equal (always true for a parsed sequence).
    pub const fn is_valid(&self) -> bool {
        self.axes[0].index() != self.axes[1].index() && self.axes[1].index() != self.axes[2].index()
    }

    /// Whether this is a proper Euler sequence (first and last axis equal, e.g. `"ZXZ"`); the
    /// middle angle is then in `[0, π]` on the canonical branch.
    pub const fn is_proper(&self) -> bool {
        self.axes[0].index() == self.axes[2].index()
    }

    /// Whether this is a Tait-Bryan sequence (three different axes, e.g. `"XYZ"`); the middle
    /// angle is then in `[-π/2, π/2]` on the canonical branch.
    pub const fn is_tait_bryan(&self) -> bool {
        !self.is_proper()
    }

    /// Whether `angles` lie on scipy's canonical branch for this sequence: every angle in
    /// `[−π, π]`, the middle one in `[0, π]` for proper Euler sequences and in `[−π/2, π/2]` for
    /// Tait-Bryan ones. [`euler_from_quat`] and [`euler_from_mat`] always answer on it.
    pub fn is_canonical(&self, angles: DVec3) -> bool {
        use std::f64::consts::{FRAC_PI_2, PI};
        let middle_ok = if self.is_proper() {
            (0.0..=PI).contains(&angles.y)
        } else {
            (-FRAC_PI_2..=FRAC_PI_2).contains(&angles.y)
        };
        middle_ok && angles.to_array().iter().all(|a| (-PI..=PI).contains(a))
    }

    /// The same rotations described the other way round: the axes reversed and intrinsic and
    /// extrinsic swapped. With the angles reversed too it is the same rotation:
    /// `euler_to_quat(s, (a, b, c)) == euler_to_quat(s.reversed(), (c, b, a))`, e.g. intrinsic
    /// `"XYZ"` (a, b, c) is extrinsic `"zyx"` (c, b, a).
    pub const fn reversed(self) -> EulerSeq {
        EulerSeq {
            axes: [self.axes[2], self.axes[1], self.axes[0]],
            intrinsic: !self.intrinsic,
        }
    }

    /// The scipy name's letters: upper case if intrinsic, lower case if extrinsic.
    pub const fn letters(&self) -> [char; 3] {
        [
            self.axes[0].letter(self.intrinsic),
            self.axes[1].letter(self.intrinsic),
            self.axes[2].letter(self.intrinsic),
        ]
    }
}

impl Default for EulerSeq {
    /// Intrinsic `"XYZ"`, the scene file's default order (DESIGN.md §4).
    fn default() -> Self {
        EulerSeq::ALL[0]
    }
}

impl FromStr for EulerSeq {
    type Err = EulerError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        EulerSeq::parse(s)
    }
}

impl fmt::Display for EulerSeq {
    /// The scipy name, e.g. `XYZ` or `zxz`; parsing it gives the sequence back.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c] = self.letters();
        write!(f, "{a}{b}{c}")
    }
}

/// The rotation by `angle` radians about one coordinate axis.
fn elementary_quat(axis: Axis, angle: f64) -> DQuat {
    let (s, c) = (0.5 * angle).sin_cos();
    let mut v = [0.0; 3];
    v[axis.index()] = s;
    DQuat::from_xyzw(v[0], v[1], v[2], c)
}

/// The rotation of the Euler angles `angles` (radians, in the order of the letters of `seq`).
///
/// Intrinsic: `q = q_a0 q_a1 q_a2`; extrinsic: `q = q_a2 q_a1 q_a0` (as scipy's `from_euler`
/// composes them). Any angles are accepted, not only the canonical ranges; the result is unit
/// length for finite angles and NaN for non-finite ones. Its sign is not canonicalized.
pub fn euler_to_quat(seq: EulerSeq, angles: DVec3) -> DQuat {
    let [a0, a1, a2] = seq.axes;
    let q0 = elementary_quat(a0, angles.x);
    let q1 = elementary_quat(a1, angles.y);
    let q2 = elementary_quat(a2, angles.z);
    if seq.intrinsic {
        (q0 * q1) * q2
    } else {
        q2 * (q1 * q0)
    }
}

/// The rotation matrix of the Euler angles `angles` (radians, in the order of the letters of
/// `seq`): intrinsic `R = R_a0 R_a1 R_a2`, extrinsic `R = R_a2 R_a1 R_a0`. The matrix of
/// [`euler_to_quat`].
pub fn euler_to_mat(seq: EulerSeq, angles: DVec3) -> DMat3 {
    DMat3::from_quat(euler_to_quat(seq, angles))
}

/// Euler angles on the canonical branch, as [`euler_from_quat`] returns them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerAngles {
    /// Radians, in the order of the letters of the sequence.
    pub angles: DVec3,
    /// The middle angle was within [`GIMBAL_LOCK_TOLERANCE`] of its singular value: only the
    /// sum (or difference) of the outer angles is determined, and the angle of the third letter
    /// of the sequence has been set to zero (scipy's choice, intrinsic and extrinsic alike).
    pub gimbal_lock: bool,
}

/// Wraps an angle from `[-2π, 2π]` into `[-π, π]` by one step of 2π, as scipy does.
fn wrap(angle: f64) -> f64 {
    if angle < -PI {
        angle + TAU
    } else if angle > PI {
        angle - TAU
    } else {
        angle
    }
}

/// The Euler angles of `seq` for the rotation `q`, on scipy's canonical branch, exactly as
/// scipy 1.17's `Rotation.as_euler` computes them.
///
/// The algorithm is Bernardes & Viollet's direct quaternion method (E. Bernardes, S. Viollet,
/// "Quaternion to Euler angles conversion: A direct, general and computationally efficient
/// method", PLoS ONE 17(11): e0276302, 2022, <https://doi.org/10.1371/journal.pone.0276302>),
/// written for extrinsic sequences; an intrinsic sequence is handled as the extrinsic one with
/// the axes reversed, the outer angles trading places. The quaternion's components are permuted
/// (and, for Tait-Bryan sequences, combined) into `(a, b, c, d)`; the middle angle is
/// `2 atan2(hypot(c, d), hypot(a, b))`, the outer ones follow from `atan2(b, a) ± atan2(d, c)`.
///
/// Contract:
/// - `euler_to_quat(seq, result.angles)` is the rotation `q` (up to sign; to rounding away from
///   gimbal lock, to about `GIMBAL_LOCK_TOLERANCE` times the outer angle at worst in it).
/// - All three angles are in `[-π, π]`; the middle one in `[0, π]` for proper Euler sequences
///   and in `[-π/2, π/2]` for Tait-Bryan ones.
/// - Gimbal lock is reported when the middle angle is within [`GIMBAL_LOCK_TOLERANCE`] of 0 or π
///   (proper) or of ±π/2 (Tait-Bryan); the angle of the third letter is then 0.
/// - `q` and `-q` give the same angles (up to ±π at the ends of the range). `q` need not be unit
///   length (the method is scale invariant); the zero quaternion gives zero angles. NaN
///   components give NaN angles. An invalid `seq` (equal consecutive axes) gives NaN angles.
pub fn euler_from_quat(seq: EulerSeq, q: DQuat) -> EulerAngles {
    if !seq.is_valid() {
        return EulerAngles {
            angles: DVec3::NAN,
            gimbal_lock: false,
        };
    }
    let extrinsic = !seq.intrinsic;
    // The method is for extrinsic sequences: an intrinsic one is run as its reversal.
    let ordered = if extrinsic {
        seq.axes
    } else {
        [seq.axes[2], seq.axes[1], seq.axes[0]]
    };
    let i = ordered[0].index();
    let j = ordered[1].index();
    let symmetric = i == ordered[2].index();
    // For a proper sequence, k is the axis that does not appear.
    let k = if symmetric {
        3 - i - j
    } else {
        ordered[2].index()
    };
    // Parity of the permutation (i, j, k): +1 even, -1 odd.
    let (si, sj, sk) = (i as i32, j as i32, k as i32);
    let sign = f64::from((si - sj) * (sj - sk) * (sk - si) / 2);

    let qv = [q.x, q.y, q.z, q.w];
    let (a, b, c, d) = if symmetric {
        (qv[3], qv[i], qv[j], qv[k] * sign)
    } else {
        (
            qv[3] - qv[j],
            qv[i] + qv[k] * sign,
            qv[j] + qv[3],
            qv[k] * sign - qv[i],
        )
    };

    let mut angles = [0.0f64; 3];
    angles[1] = 2.0 * c.hypot(d).atan2(a.hypot(b));
    let near_zero = angles[1].abs() <= GIMBAL_LOCK_TOLERANCE;
    let near_pi = !near_zero && (angles[1] - PI).abs() <= GIMBAL_LOCK_TOLERANCE;
    let gimbal_lock = near_zero || near_pi;

    let (first, third) = if extrinsic { (0, 2) } else { (2, 0) };
    let half_sum = b.atan2(a);
    let half_diff = d.atan2(c);
    if !gimbal_lock {
        angles[first] = half_sum - half_diff;
        angles[third] = half_sum + half_diff;
    } else {
        // Only the sum (middle angle 0) or the difference (middle angle π) of the outer angles is
        // determined; scipy puts it all in the first letter's angle and zeroes the third's.
        angles[2] = 0.0;
        angles[0] = if near_zero {
            2.0 * half_sum
        } else if extrinsic {
            -2.0 * half_diff
        } else {
            2.0 * half_diff
        };
    }
    if !symmetric {
        angles[third] *= sign;
        angles[1] -= FRAC_PI_2;
    }
    EulerAngles {
        angles: DVec3::new(wrap(angles[0]), wrap(angles[1]), wrap(angles[2])),
        gimbal_lock,
    }
}

/// The Euler angles of `seq` for the rotation matrix `m`, on scipy's canonical branch, as
/// scipy's `Rotation.from_matrix(m).as_euler(seq)` computes them: the matrix is turned into a
/// quaternion by [`quat_from_mat`](super::rotation::quat_from_mat) (Shepperd's method, as scipy)
/// and then [`euler_from_quat`] applies, with the same contract.
///
/// Precondition: `m` is a rotation (orthonormal, determinant +1) to about f64 precision; a
/// matrix that is only nearly one gives the angles of a nearby rotation (project it first with
/// [`nearest_rotation`](super::rotation::nearest_rotation) if it may be far off). A non-finite
/// matrix gives NaN angles.
pub fn euler_from_mat(seq: EulerSeq, m: &DMat3) -> EulerAngles {
    euler_from_quat(seq, super::rotation::quat_from_mat(m))
}

/// The lecture's Euler interpolation: each of the three angles (of one and the same sequence)
/// interpolated linearly, `(1 - t) a + t b`.
///
/// `t = 0` gives `a` and `t = 1` gives `b` exactly (for finite angles); `t` outside `[0, 1]`
/// extrapolates. The angles are taken as given: no wrapping and no shortest path, so
/// interpolating from 170° to -170° sweeps 340°. Convert the result with [`euler_to_quat`] using
/// the sequence the keys were written in.
pub fn euler_lerp(a: DVec3, b: DVec3, t: f64) -> DVec3 {
    a * (1.0 - t) + b * t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interp::rotation::angle_between;

    /// A small deterministic generator (SplitMix64) for test angles.
    struct Rng(u64);

    impl Rng {
        fn next_f64(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 53) as f64
        }

        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next_f64()
        }
    }

    /// The difference of two angles modulo 2π, in [0, π].
    fn angle_diff(a: f64, b: f64) -> f64 {
        let d = (a - b).rem_euclid(TAU);
        d.min(TAU - d)
    }

    fn elementary_mat(axis: Axis, angle: f64) -> DMat3 {
        match axis {
            Axis::X => DMat3::from_rotation_x(angle),
            Axis::Y => DMat3::from_rotation_y(angle),
            Axis::Z => DMat3::from_rotation_z(angle),
        }
    }

    fn max_abs_diff(a: &DMat3, b: &DMat3) -> f64 {
        (*a - *b)
            .to_cols_array()
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
    }

    #[test]
    fn parse_accepts_all_24_and_display_round_trips() {
        let names = [
            "XYZ", "xyz", "XZY", "xzy", "YXZ", "yxz", "YZX", "yzx", "ZXY", "zxy", "ZYX", "zyx",
            "XYX", "xyx", "XZX", "xzx", "YXY", "yxy", "YZY", "yzy", "ZXZ", "zxz", "ZYZ", "zyz",
        ];
        for (name, seq) in names.iter().zip(EulerSeq::ALL) {
            let parsed: EulerSeq = name.parse().unwrap();
            assert_eq!(parsed, seq);
            assert_eq!(seq.to_string(), *name);
            assert_eq!(seq.intrinsic, name.chars().all(|c| c.is_ascii_uppercase()));
            assert_eq!(seq.is_proper(), name[..1] == name[2..]);
            assert_eq!(seq.is_tait_bryan(), !seq.is_proper());
            assert!(seq.is_valid());
        }
        let xyz = EulerSeq::parse("XYZ").unwrap();
        assert_eq!(EulerSeq::default(), xyz);
        assert_eq!(xyz.axes, [Axis::X, Axis::Y, Axis::Z]);
        assert!(xyz.intrinsic);
        assert_eq!(xyz.reversed().to_string(), "zyx");
        assert_eq!(xyz.reversed().reversed(), xyz);
    }

    #[test]
    fn parse_errors_are_clear() {
        let err = EulerSeq::parse("XXY").unwrap_err();
        assert_eq!(err, EulerError::RepeatedAxis { name: "XXY".into() });
        assert_eq!(
            err.to_string(),
            "\"XXY\": two consecutive axes are the same"
        );
        assert!(matches!(
            EulerSeq::parse("zyy"),
            Err(EulerError::RepeatedAxis { .. })
        ));
        // First and last equal is a proper Euler sequence, not an error.
        assert!(EulerSeq::parse("XYX").is_ok());

        let err = EulerSeq::parse("XyZ").unwrap_err();
        assert!(matches!(err, EulerError::MixedCase { .. }));
        assert!(err.to_string().contains("mixed case"), "{err}");

        for (name, len) in [("", 0), ("XY", 2), ("XYZX", 4), ("XYZ ", 4)] {
            let err = EulerSeq::parse(name).unwrap_err();
            assert_eq!(
                err,
                EulerError::WrongLength {
                    name: name.into(),
                    len
                }
            );
            assert!(err.to_string().contains("expected 3 letters"), "{err}");
        }

        let err = EulerSeq::parse("XWZ").unwrap_err();
        assert_eq!(
            err,
            EulerError::NotAnAxis {
                name: "XWZ".into(),
                found: 'W'
            }
        );
        assert!(err.to_string().contains("'W' is not an axis"), "{err}");
        // Multi-byte characters count as one letter each and never panic.
        assert!(matches!(
            EulerSeq::parse("XYé"),
            Err(EulerError::NotAnAxis { found: 'é', .. })
        ));
        assert!(matches!(
            "ééé".parse::<EulerSeq>(),
            Err(EulerError::NotAnAxis { .. })
        ));
    }

    #[test]
    fn composition_matches_elementary_matrices() {
        let mut rng = Rng(1);
        for seq in EulerSeq::ALL {
            for _ in 0..20 {
                let v = DVec3::new(
                    rng.uniform(-4.0, 4.0),
                    rng.uniform(-4.0, 4.0),
                    rng.uniform(-4.0, 4.0),
                );
                let [r0, r1, r2] = [
                    elementary_mat(seq.axes[0], v.x),
                    elementary_mat(seq.axes[1], v.y),
                    elementary_mat(seq.axes[2], v.z),
                ];
                let expected = if seq.intrinsic {
                    r0 * r1 * r2
                } else {
                    r2 * r1 * r0
                };
                assert!(
                    max_abs_diff(&euler_to_mat(seq, v), &expected) < 1e-14,
                    "{seq}"
                );
                let q = euler_to_quat(seq, v);
                assert!((q.length() - 1.0).abs() < 1e-15);
            }
        }
        // R_x(90°) takes y to z (active, counter-clockwise).
        let m = euler_to_mat(
            EulerSeq::parse("xyz").unwrap(),
            DVec3::new(FRAC_PI_2, 0.0, 0.0),
        );
        assert!((m * DVec3::Y - DVec3::Z).length() < 1e-15);
    }

    #[test]
    fn intrinsic_is_reversed_extrinsic() {
        let mut rng = Rng(2);
        let xyz: EulerSeq = "XYZ".parse().unwrap();
        let zyx: EulerSeq = "zyx".parse().unwrap();
        for _ in 0..50 {
            let (a, b, c) = (
                rng.uniform(-PI, PI),
                rng.uniform(-PI, PI),
                rng.uniform(-PI, PI),
            );
            let q1 = euler_to_quat(xyz, DVec3::new(a, b, c));
            let q2 = euler_to_quat(zyx, DVec3::new(c, b, a));
            assert!(angle_between(q1, q2) < 1e-15);
            for seq in EulerSeq::ALL {
                let q1 = euler_to_quat(seq, DVec3::new(a, b, c));
                let q2 = euler_to_quat(seq.reversed(), DVec3::new(c, b, a));
                assert!(angle_between(q1, q2) < 1e-15, "{seq}");
            }
        }
    }

    #[test]
    fn round_trips_for_all_24_sequences() {
        let mut rng = Rng(3);
        for seq in EulerSeq::ALL {
            let (lo, hi) = if seq.is_proper() {
                (0.0, PI)
            } else {
                (-FRAC_PI_2, FRAC_PI_2)
            };
            for _ in 0..500 {
                // Canonical angles away from gimbal lock come back unchanged.
                let v = DVec3::new(
                    rng.uniform(-PI, PI),
                    rng.uniform(lo + 0.01, hi - 0.01),
                    rng.uniform(-PI, PI),
                );
                let q = euler_to_quat(seq, v);
                for back in [euler_from_quat(seq, q), euler_from_quat(seq, -q)] {
                    assert!(!back.gimbal_lock);
                    assert!(seq.is_canonical(back.angles), "{seq} {}", back.angles);
                    for k in 0..3 {
                        let err = angle_diff(back.angles[k], v[k]);
                        assert!(err < 1e-12, "{seq} {v} -> {} ({err:e})", back.angles);
                    }
                }
                let from_mat = euler_from_mat(seq, &euler_to_mat(seq, v));
                for k in 0..3 {
                    assert!(angle_diff(from_mat.angles[k], v[k]) < 1e-12, "{seq} {v}");
                }
                // Any angles at all: the rotation comes back, on the canonical branch.
                let w = DVec3::new(
                    rng.uniform(-10.0, 10.0),
                    rng.uniform(-10.0, 10.0),
                    rng.uniform(-10.0, 10.0),
                );
                let q = euler_to_quat(seq, w);
                let back = euler_from_quat(seq, q);
                assert!(seq.is_canonical(back.angles), "{seq} {}", back.angles);
                let err = angle_between(euler_to_quat(seq, back.angles), q);
                let tol = if back.gimbal_lock { 1e-6 } else { 1e-12 };
                assert!(err < tol, "{seq} {w}: {err:e}");
                // Scale does not matter.
                assert_eq!(euler_from_quat(seq, q * 3.0).gimbal_lock, back.gimbal_lock);
            }
        }
    }

    #[test]
    fn gimbal_lock_is_detected_and_reproduces_the_rotation() {
        let outer = [(0.0, 0.0), (0.5, 0.7), (-2.0, 1.0), (3.0, -3.0), (PI, PI)];
        for seq in EulerSeq::ALL {
            let singular: &[f64] = if seq.is_proper() {
                &[0.0, PI]
            } else {
                &[FRAC_PI_2, -FRAC_PI_2]
            };
            for &s in singular {
                for &(a, c) in &outer {
                    // Exactly at the singularity and a little off it (inside the tolerance).
                    for offset in [0.0f64, 1e-9, 3e-8, 9e-8] {
                        let mid = if seq.is_proper() && s == 0.0 {
                            s + offset.abs()
                        } else if seq.is_proper() {
                            s - offset.abs()
                        } else {
                            s - offset.abs() * s.signum()
                        };
                        let v = DVec3::new(a, mid, c);
                        let q = euler_to_quat(seq, v);
                        let back = euler_from_quat(seq, q);
                        assert!(back.gimbal_lock, "{seq} {v}");
                        assert_eq!(back.angles.z, 0.0, "{seq} {v}");
                        assert!(seq.is_canonical(back.angles), "{seq} {}", back.angles);
                        let err = angle_between(euler_to_quat(seq, back.angles), q);
                        // Exact lock: rounding only; near it: at most offset times the moved angle.
                        let tol = 1e-15 + 2.0 * offset.abs() * (a.abs() + c.abs() + 1.0);
                        assert!(err <= tol, "{seq} {v}: {err:e}");
                        let m = euler_from_mat(seq, &DMat3::from_quat(q));
                        assert!(m.gimbal_lock && m.angles.z == 0.0, "{seq} {v}");
                    }
                }
                // Outside the tolerance there is no lock, and the angles come back.
                let mid = if seq.is_proper() {
                    if s == 0.0 { 1e-5 } else { PI - 1e-5 }
                } else {
                    s - 1e-5 * s.signum()
                };
                let v = DVec3::new(0.5, mid, 0.7);
                let back = euler_from_quat(seq, euler_to_quat(seq, v));
                assert!(!back.gimbal_lock, "{seq}");
                assert!(
                    (back.angles - v).abs().max_element() < 1e-9,
                    "{seq} {}",
                    back.angles
                );
            }
        }
    }

    #[test]
    fn identity_and_single_axis_turns() {
        for seq in EulerSeq::ALL {
            let id = euler_from_quat(seq, DQuat::IDENTITY);
            // Middle angle 0 is the singular value of a proper sequence only.
            assert_eq!(id.gimbal_lock, seq.is_proper(), "{seq}");
            assert!(id.angles.length() < 1e-15, "{seq} {}", id.angles);
            // A turn about the first axis alone is the first angle.
            let q = DQuat::from_axis_angle(seq.axes[0].unit(), 0.8);
            let back = euler_from_quat(seq, q);
            assert!(angle_between(euler_to_quat(seq, back.angles), q) < 1e-15);
            assert!((back.angles.x - 0.8).abs() < 1e-15, "{seq} {}", back.angles);
        }
    }

    #[test]
    fn no_panics_on_bad_input() {
        let bad = EulerSeq {
            axes: [Axis::X, Axis::X, Axis::X],
            intrinsic: true,
        };
        assert!(!bad.is_valid());
        assert!(euler_from_quat(bad, DQuat::IDENTITY).angles.is_nan());
        let _ = euler_to_quat(bad, DVec3::ONE);
        for seq in EulerSeq::ALL {
            let nan = euler_to_quat(seq, DVec3::new(f64::NAN, 0.0, 0.0));
            assert!(nan.is_nan());
            let back = euler_from_quat(seq, nan);
            assert!(back.angles.is_nan() && !back.gimbal_lock);
            let inf = euler_from_quat(seq, DQuat::from_xyzw(f64::INFINITY, 0.0, 0.0, 1.0));
            let _ = inf.angles;
            let zero = euler_from_quat(seq, DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0));
            assert!(zero.angles.is_finite());
            let m = euler_from_mat(seq, &DMat3::ZERO);
            let _ = m.angles;
            let m = euler_from_mat(seq, &DMat3::from_diagonal(DVec3::splat(f64::NAN)));
            assert!(m.angles.is_nan());
        }
    }

    #[test]
    fn euler_lerp_hits_its_keys_exactly() {
        let a = DVec3::new(0.1, -2.5, 3.0);
        let b = DVec3::new(-1.7, 0.3, 1e-3);
        assert_eq!(euler_lerp(a, b, 0.0), a);
        assert_eq!(euler_lerp(a, b, 1.0), b);
        let mid = euler_lerp(a, b, 0.5);
        assert!((mid - (a + b) * 0.5).length() < 1e-15);
        // No wrapping: 170° to -170° goes the long way, through 0.
        let far = euler_lerp(
            DVec3::new(170f64.to_radians(), 0.0, 0.0),
            DVec3::new(-170f64.to_radians(), 0.0, 0.0),
            0.5,
        );
        assert!(far.x.abs() < 1e-15);
    }
}
