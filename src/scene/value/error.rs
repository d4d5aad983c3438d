//! [`ValueError`]: why an animated value could not be compiled or sampled.

use thiserror::Error;

use crate::interp::euler::EulerError;
use crate::interp::expr::FormulaError;
pub(super) use crate::interp::key_times::Num;
use crate::interp::key_times::{KeyTimeError, KeyTimeProblem};
use crate::interp::named::UnknownName;
use crate::interp::rotation_curve;
use crate::interp::vector::{self, TangentSide};

/// Why an animated value could not be compiled, or a sample could not be taken.
///
/// Messages name no file position: the scene loader attaches those. To find the place, an error
/// about one key of a track is wrapped in [`ValueError::Key`] (its 0-based index in `keys`), and
/// an error about one field of a table in [`ValueError::Field`] (its name, e.g. `"in_tangent"`
/// or `"angle_deg"`); [`ValueError::key_index`] and [`ValueError::fields`] read them back, and
/// [`ValueError::innermost`] the error underneath.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ValueError {
    /// An error about key `index` (0-based) of a track.
    #[error("key {index}: {source}")]
    Key {
        index: usize,
        #[source]
        source: Box<ValueError>,
    },
    /// An error about one field of a table.
    #[error("{field}: {source}")]
    Field {
        field: &'static str,
        #[source]
        source: Box<ValueError>,
    },

    // ---- names ----
    /// An unknown `interpolate` (vector or rotation mode), `easing` or `extrapolate` name; its
    /// `what` says which, its message lists the allowed names.
    #[error(transparent)]
    UnknownName(#[from] UnknownName),
    /// An `order` that is not one of the 24 Euler sequences.
    #[error(
        "unknown Euler order: {source}; expected e.g. \"XYZ\" (intrinsic, about the moving axes) \
         or \"xyz\" (extrinsic, about the fixed axes)"
    )]
    UnknownOrder {
        #[source]
        source: EulerError,
    },

    // ---- keys ----
    /// `keys = []`.
    #[error("a track needs at least one key; `keys` is empty")]
    NoKeys,
    /// A key's time is unusable (not finite, beyond [`MAX_KEY_TIME`](super::MAX_KEY_TIME),
    /// not after the previous key's or closer to it than
    /// [`MIN_KEY_SPACING`](super::MIN_KEY_SPACING)): wrapped in [`ValueError::Key`].
    #[error(transparent)]
    KeyTime(KeyTimeProblem),
    /// The curve through the keys is not finite on a segment: keys degenerate for the mode.
    #[error(
        "between key {segment} and key {next} the curve is not finite: the keys are degenerate \
         for this interpolation (such as half turns back and forth); add a key in between or \
         choose another `interpolate`",
        next = segment + 1
    )]
    DegenerateSegment { segment: usize },
    /// A key carries a field that the track's mode does not use (and would silently ignore).
    #[error("`{field}` is only used by {used_by} tracks, and this track is `{mode}`")]
    UnusedField {
        field: &'static str,
        used_by: &'static str,
        mode: &'static str,
    },
    /// A Hermite track of two or more keys without any tangent.
    #[error(
        "a hermite track needs tangents: give its keys `in_tangent` and `out_tangent` (value \
         units per second), or use `catmull-rom` for automatic tangents"
    )]
    HermiteWithoutTangents,
    /// An interior key of a Hermite track lacks a tangent.
    #[error(
        "a hermite track needs `{side}_tangent` on this key (only the first key's `in_tangent` \
         and the last key's `out_tangent` may be left out)"
    )]
    MissingTangent { side: TangentSide },
    /// Two track options that contradict each other.
    #[error("{0}")]
    ConflictingOptions(&'static str),

    // ---- numbers ----
    /// A NaN or infinite number.
    #[error("{value} is not finite (NaN and infinities are not allowed)")]
    NonFinite { value: String },
    /// A vector with the wrong number of components.
    #[error("expected {expected} numbers, found {found}")]
    ComponentCount { expected: usize, found: usize },
    /// A `matrix` that is not 3 rows of 3 numbers.
    #[error("a matrix is 3 rows of 3 numbers, [[a, b, c], [d, e, f], [g, h, i]]; found {found}")]
    MatrixShape { found: String },
    /// An axis of zero length.
    #[error("the axis has zero length; a rotation axis needs a direction")]
    ZeroAxis,
    /// `quat_wxyz = [0, 0, 0, 0]`.
    #[error("the quaternion is zero; a rotation quaternion needs a length (it is normalized)")]
    ZeroQuaternion,
    /// A vector that must have a direction (an aim's `up`) is zero.
    #[error("the vector has zero length; it needs a direction")]
    ZeroVector,
    /// A matrix that is not a rotation where one is required.
    #[error(
        "the matrix is not a rotation (largest entry of |M Mᵀ - I| = {orthogonality_error:.3e}, \
         det = {determinant:.6}); only a `matrix-lerp` track accepts any matrix"
    )]
    NotARotation {
        orthogonality_error: f64,
        determinant: f64,
    },

    // ---- rotations ----
    /// An aim constraint where only a rotation value is allowed.
    #[error(
        "an aim constraint (`look_at`, `look_at_object`, `along_path`) is not allowed here; \
         give a rotation"
    )]
    AimNotAllowed,
    /// `look_at_object = ""`.
    #[error("`look_at_object` needs the name of an object")]
    EmptyObjectName,

    // ---- formulas ----
    /// A formula that does not parse or names something unknown; the column counts from the
    /// formula's first character.
    #[error("formula `{formula}`: {source}")]
    Formula {
        formula: String,
        #[source]
        source: FormulaError,
    },
    /// A formula that uses no variable and whose value is not finite (`"1/0"`).
    #[error("formula `{formula}` is constant and gives {value}, which is not finite")]
    ConstantFormulaNotFinite { formula: String, value: f64 },
    /// The user variable names are unusable (reserved, repeated, too many, not identifiers).
    #[error("scene variables: {0}")]
    Variables(FormulaError),

    // ---- sampling ----
    /// A formula gave NaN or an infinity at a time (never a NaN in a frame).
    #[error(
        "formula `{formula}` gave {value}{} at t = {} s (frame {})",
        component_note(*.component),
        Num(*.t),
        Num(*.frame)
    )]
    NonFiniteSample {
        formula: String,
        /// The 0-based component of a vector formula.
        component: Option<usize>,
        value: f64,
        t: f64,
        frame: f64,
    },
    /// A track gave a non-finite value (validation should make this impossible: a bug).
    #[error(
        "the track gave a non-finite value at t = {} s (a bug of the interpolation core)",
        Num(*.t)
    )]
    NonFiniteTrack { t: f64 },
    /// `sample` was called with a non-finite time or frame.
    #[error("cannot sample at t = {t}, frame = {frame}: both must be finite")]
    NonFiniteTimeArgument { t: f64, frame: f64 },
    /// `sample` was called with a different number of variable values than the value was
    /// compiled with (a programming error of the caller).
    #[error("{found} variable values given, but the value was compiled with {expected} variables")]
    VariableCount { expected: usize, found: usize },

    // ---- from the interpolation core (should not happen after validation) ----
    /// A vector curve could not be built (e.g. keys so large that a cubic overflows).
    #[error(transparent)]
    VectorCurve(#[from] vector::CurveError),
    /// A rotation curve could not be built.
    #[error(transparent)]
    RotationCurve(#[from] rotation_curve::CurveError),
    /// Key times that are not one per key (a bug of the caller: the loader reads them from the
    /// keys).
    #[error(transparent)]
    KeyTimes(KeyTimeError),
}

/// No keys is [`ValueError::NoKeys`]; a bad time is [`ValueError::KeyTime`] about its key.
impl From<KeyTimeError> for ValueError {
    fn from(e: KeyTimeError) -> Self {
        match e {
            KeyTimeError::NoKeys => ValueError::NoKeys,
            KeyTimeError::Key { index, problem } => ValueError::KeyTime(problem).at_key(index),
            e @ KeyTimeError::CountMismatch { .. } => ValueError::KeyTimes(e),
        }
    }
}

fn component_note(component: Option<usize>) -> String {
    match component {
        Some(i) => format!(" in component {i}"),
        None => String::new(),
    }
}

impl ValueError {
    /// Wraps the error as one about key `index` of a track.
    pub fn at_key(self, index: usize) -> Self {
        ValueError::Key {
            index,
            source: Box::new(self),
        }
    }

    /// Wraps the error as one about the field `field` of a table.
    pub fn in_field(self, field: &'static str) -> Self {
        ValueError::Field {
            field,
            source: Box::new(self),
        }
    }

    /// The index of the (outermost) key the error is about, if any (for a degenerate segment,
    /// its first key).
    pub fn key_index(&self) -> Option<usize> {
        match self {
            ValueError::Key { index, .. } => Some(*index),
            ValueError::DegenerateSegment { segment } => Some(*segment),
            ValueError::Field { source, .. } => source.key_index(),
            _ => None,
        }
    }

    /// The field names the error is about, outermost first (e.g. `["angle_deg"]` for a bad
    /// turn angle; `["value"]` for key 2's value of a track, whose key index
    /// [`ValueError::key_index`] gives).
    pub fn fields(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        let mut e = self;
        loop {
            match e {
                ValueError::Key { source, .. } => e = source,
                ValueError::Field { field, source } => {
                    out.push(*field);
                    e = source;
                }
                _ => return out,
            }
        }
    }

    /// The error underneath every [`ValueError::Key`] and [`ValueError::Field`] wrapper.
    pub fn innermost(&self) -> &ValueError {
        match self {
            ValueError::Key { source, .. } | ValueError::Field { source, .. } => source.innermost(),
            e => e,
        }
    }
}
