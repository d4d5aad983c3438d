//! The animated values as the scene file writes them (serde, TOML).
//!
//! The TOML type of a value decides its form, as a serde untagged enum would: a number or an
//! array is a constant, a string a formula, a table a track (or, for rotations, one of the
//! table forms). The dispatch is written by hand rather than with `#[serde(untagged)]`, because
//! untagged enums replace every inner error with "data did not match any variant": here an
//! unknown key in a table is reported by name (every table denies unknown fields), and a table
//! that mixes forms says which keys clash.
//!
//! The file types keep what was written: numbers as `f64` (TOML integers are accepted), vectors
//! as `Vec<f64>` (the component count is checked when compiling, which knows whether 3 or 4 are
//! wanted), names (`interpolate`, `order`, `easing`, `extrapolate`) as strings, and degrees as
//! degrees. Their `compile` methods validate and convert.

use std::fmt;

use serde::Deserialize;
use serde::de::value::MapAccessDeserializer;
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};

/// An animated scalar: `1.5`, `"90 * t"`, or `{ interpolate = "linear", keys = [ { t = 0.0,
/// value = 0.0 }, ... ] }`.
#[derive(Debug, Clone, PartialEq)]
pub enum ScalarFile {
    Constant(f64),
    Formula(String),
    Track(TrackFile<f64>),
}

/// An animated vector (3 or 4 components, decided by the use): `[x, y, z]`, a formula string
/// `"[0, abs(sin(6*t + 0.3)) * exp(-0.4*t), 0]"`, or `{ interpolate = "catmull-rom", keys = [
/// { t = 0.0, value = [0, 0, 0] }, ... ] }`.
#[derive(Debug, Clone, PartialEq)]
pub enum VectorFile {
    Constant(Vec<f64>),
    Formula(String),
    Track(TrackFile<Vec<f64>>),
}

/// A keyframe track of scalars (`T = f64`) or vectors (`T = Vec<f64>`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackFile<T> {
    /// A vector mode: `step | linear | catmull-rom | centripetal | hermite | bezier | bspline`.
    pub interpolate: String,
    pub keys: Vec<KeyFile<T>>,
    /// `none | in | out | in-out` (default `none`), applied within every segment.
    pub easing: Option<String>,
    /// `hold | cycle | ping-pong` (default `hold`), before the first and after the last key.
    pub extrapolate: Option<String>,
    /// Move at constant speed between the first and the last key (default `false`).
    pub constant_speed: Option<bool>,
}

/// One key of a scalar or vector track.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeyFile<T> {
    /// Seconds.
    pub t: f64,
    pub value: T,
    /// `hermite` only: the derivative arriving at the key, value units per second.
    pub in_tangent: Option<T>,
    /// `hermite` only: the derivative leaving the key, value units per second.
    pub out_tangent: Option<T>,
    /// `bezier` only: the control point before the key (a position); automatic if absent.
    pub handle_in: Option<T>,
    /// `bezier` only: the control point after the key (a position); automatic if absent.
    pub handle_out: Option<T>,
}

/// An orientation written as one key form (a constant rotation, or one key of a track).
/// Degrees as written; vectors unchecked until compiled.
#[derive(Debug, Clone, PartialEq)]
pub enum OrientationFile {
    /// `{ euler_deg = [a, b, c], order = "zyx" }`; without `order`, the track's, else `"XYZ"`.
    Euler {
        euler_deg: Vec<f64>,
        order: Option<String>,
    },
    /// `{ axis_deg = [x, y, z], angle_deg = 45.0 }`: the axis need not be unit length.
    AxisAngle { axis_deg: Vec<f64>, angle_deg: f64 },
    /// `{ quat_wxyz = [w, x, y, z] }`: scalar first; normalized when compiled.
    Quat { quat_wxyz: Vec<f64> },
    /// `{ matrix = [[..], [..], [..]] }`: rows; a rotation, except in a `matrix-lerp` track.
    Matrix { matrix: Vec<Vec<f64>> },
}

/// One key of a rotation track: a time and an orientation form, and for `hermite` (glTF
/// `CUBICSPLINE`) the quaternion's derivatives `[w, x, y, z]` per second arriving at and
/// leaving the key.
#[derive(Debug, Clone, PartialEq)]
pub struct RotationKeyFile {
    pub t: f64,
    pub orientation: OrientationFile,
    pub in_tangent: Option<Vec<f64>>,
    pub out_tangent: Option<Vec<f64>>,
}

/// A rotation track: `{ interpolate = "slerp", order = "XYZ", keys = [...], easing,
/// extrapolate, constant_speed }`.
#[derive(Debug, Clone, PartialEq)]
pub struct RotationTrackFile {
    /// A rotation mode: `step | matrix-lerp | euler | nlerp | slerp | squad | bezier | bspline |
    /// spline`.
    pub interpolate: String,
    /// The Euler sequence of the `euler` mode and the default `order` of Euler keys.
    pub order: Option<String>,
    pub keys: Vec<RotationKeyFile>,
    pub easing: Option<String>,
    pub extrapolate: Option<String>,
    pub constant_speed: Option<bool>,
}

/// An animated rotation as written.
#[derive(Debug, Clone, PartialEq)]
pub enum RotationFile {
    /// One key form on its own. `{ axis_deg, angle_deg }` with a *number* angle is this.
    Constant(OrientationFile),
    /// `interpolate` + `keys`.
    Track(RotationTrackFile),
    /// `{ axis_deg = [0, 1, 0], angle_deg = "90 * t" }`: a turn by an unbounded animated angle
    /// (a formula or a scalar track, in degrees; 720 is two turns).
    Turn {
        axis_deg: Vec<f64>,
        angle_deg: ScalarFile,
    },
    /// An aim constraint, resolved by the scene layer (it needs other objects' positions).
    Aim(AimFile),
}

/// An aim constraint: which way the object looks, and which way is up.
///
/// TODO(scene layer): which object axis points at the target (−Z, as cameras look, is the
/// natural choice) and how `along_path` takes the direction of the object's own `translate`
/// track are decided where the constraint is resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct AimFile {
    pub target: AimTargetFile,
    /// The up direction (default `[0, 1, 0]`).
    pub up: Option<VectorFile>,
}

/// What an aim constraint looks at.
#[derive(Debug, Clone, PartialEq)]
pub enum AimTargetFile {
    /// `look_at = [x, y, z]` (any animated vector): a point in the parent's space.
    Point(VectorFile),
    /// `look_at_object = "name"`: another object's origin.
    Object(String),
    /// `along_path = true`: the direction of motion.
    AlongPath,
}

// ---------------------------------------------------------------------------------------------
// Deserialization: dispatch on the TOML type.

impl<'de> Deserialize<'de> for ScalarFile {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ScalarFile;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a number, a formula string such as \"90 * t\", or a track table \
                     { interpolate = \"linear\", keys = [ { t = 0.0, value = 0.0 }, ... ] }",
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ScalarFile, E> {
                Ok(ScalarFile::Constant(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ScalarFile, E> {
                Ok(ScalarFile::Constant(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ScalarFile, E> {
                Ok(ScalarFile::Constant(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<ScalarFile, E> {
                Ok(ScalarFile::Formula(v.to_owned()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<ScalarFile, A::Error> {
                TrackFile::deserialize(MapAccessDeserializer::new(map)).map(ScalarFile::Track)
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for VectorFile {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = VectorFile;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "an array of numbers [x, y, z], a formula string such as \
                     \"[0, sin(t), 0]\", or a track table { interpolate = \"linear\", \
                     keys = [ { t = 0.0, value = [0, 0, 0] }, ... ] }",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<VectorFile, E> {
                Ok(VectorFile::Formula(v.to_owned()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<VectorFile, A::Error> {
                let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(4).min(16));
                while let Some(x) = seq.next_element::<f64>()? {
                    out.push(x);
                }
                Ok(VectorFile::Constant(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<VectorFile, A::Error> {
                TrackFile::deserialize(MapAccessDeserializer::new(map)).map(VectorFile::Track)
            }
        }
        d.deserialize_any(V)
    }
}

/// Every key a rotation table may hold; which ones are present decides the form.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RotationTable {
    interpolate: Option<String>,
    keys: Option<Vec<RotationKeyFile>>,
    order: Option<String>,
    easing: Option<String>,
    extrapolate: Option<String>,
    constant_speed: Option<bool>,
    euler_deg: Option<Vec<f64>>,
    axis_deg: Option<Vec<f64>>,
    angle_deg: Option<ScalarFile>,
    quat_wxyz: Option<Vec<f64>>,
    matrix: Option<Vec<Vec<f64>>>,
    look_at: Option<VectorFile>,
    look_at_object: Option<String>,
    along_path: Option<bool>,
    up: Option<VectorFile>,
}

/// Every key a rotation key table may hold.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RotationKeyTable {
    t: f64,
    euler_deg: Option<Vec<f64>>,
    order: Option<String>,
    axis_deg: Option<Vec<f64>>,
    angle_deg: Option<f64>,
    quat_wxyz: Option<Vec<f64>>,
    matrix: Option<Vec<Vec<f64>>>,
    in_tangent: Option<Vec<f64>>,
    out_tangent: Option<Vec<f64>>,
}

const ORIENTATION_FORMS: &str = "`euler_deg` (with an optional `order`), `axis_deg` with \
                                 `angle_deg`, `quat_wxyz`, or `matrix`";

/// The one orientation form among the given fields (`None` when none is present).
fn orientation_form(
    euler_deg: Option<Vec<f64>>,
    order: Option<String>,
    axis_deg: Option<Vec<f64>>,
    angle_deg: Option<f64>,
    quat_wxyz: Option<Vec<f64>>,
    matrix: Option<Vec<Vec<f64>>>,
) -> Result<Option<OrientationFile>, String> {
    let present: Vec<&str> = [
        ("euler_deg", euler_deg.is_some()),
        ("axis_deg", axis_deg.is_some()),
        ("quat_wxyz", quat_wxyz.is_some()),
        ("matrix", matrix.is_some()),
    ]
    .into_iter()
    .filter_map(|(name, on)| on.then_some(name))
    .collect();
    if present.len() > 1 {
        return Err(format!(
            "an orientation is one form, but `{}` are all given; keep one of them",
            present.join("`, `")
        ));
    }
    if order.is_some() && euler_deg.is_none() {
        return Err("`order` applies to `euler_deg` only".to_owned());
    }
    let form = match (euler_deg, axis_deg, angle_deg, quat_wxyz, matrix) {
        (Some(euler_deg), ..) => Some(OrientationFile::Euler { euler_deg, order }),
        (_, Some(axis_deg), Some(angle_deg), ..) => Some(OrientationFile::AxisAngle {
            axis_deg,
            angle_deg,
        }),
        (_, Some(_), None, ..) => return Err("`axis_deg` needs `angle_deg`".to_owned()),
        (_, None, Some(_), ..) => return Err("`angle_deg` needs `axis_deg`".to_owned()),
        (.., Some(quat_wxyz), _) => Some(OrientationFile::Quat { quat_wxyz }),
        (.., Some(matrix)) => Some(OrientationFile::Matrix { matrix }),
        _ => None,
    };
    Ok(form)
}

impl TryFrom<RotationKeyTable> for RotationKeyFile {
    type Error = String;
    fn try_from(k: RotationKeyTable) -> Result<Self, String> {
        let orientation = orientation_form(
            k.euler_deg,
            k.order,
            k.axis_deg,
            k.angle_deg,
            k.quat_wxyz,
            k.matrix,
        )?
        .ok_or_else(|| format!("a key needs an orientation: {ORIENTATION_FORMS}"))?;
        Ok(RotationKeyFile {
            t: k.t,
            orientation,
            in_tangent: k.in_tangent,
            out_tangent: k.out_tangent,
        })
    }
}

/// The names of the given fields that are present, as "`a`, `b`".
fn present(fields: &[(&str, bool)]) -> Option<String> {
    let names: Vec<&str> = fields
        .iter()
        .filter_map(|&(name, on)| on.then_some(name))
        .collect();
    (!names.is_empty()).then(|| format!("`{}`", names.join("`, `")))
}

impl TryFrom<RotationTable> for RotationFile {
    type Error = String;
    fn try_from(r: RotationTable) -> Result<Self, String> {
        let is_track = r.interpolate.is_some() || r.keys.is_some();
        let aim_count = [
            r.look_at.is_some(),
            r.look_at_object.is_some(),
            r.along_path.is_some(),
        ]
        .into_iter()
        .filter(|&b| b)
        .count();
        let forms = [
            ("euler_deg", r.euler_deg.is_some()),
            ("axis_deg", r.axis_deg.is_some()),
            ("angle_deg", r.angle_deg.is_some()),
            ("quat_wxyz", r.quat_wxyz.is_some()),
            ("matrix", r.matrix.is_some()),
        ];
        let aims = [
            ("look_at", r.look_at.is_some()),
            ("look_at_object", r.look_at_object.is_some()),
            ("along_path", r.along_path.is_some()),
            ("up", r.up.is_some()),
        ];
        let options = [
            ("easing", r.easing.is_some()),
            ("extrapolate", r.extrapolate.is_some()),
            ("constant_speed", r.constant_speed.is_some()),
        ];
        if is_track {
            if let Some(names) = present(&forms) {
                return Err(format!(
                    "a rotation track (`interpolate` and `keys`) takes its orientations in \
                     `keys`, not {names} beside them"
                ));
            }
            if let Some(names) = present(&aims) {
                return Err(format!("a rotation track cannot also have {names}"));
            }
            let (Some(interpolate), Some(keys)) = (r.interpolate, r.keys) else {
                return Err("a rotation track needs both `interpolate` and `keys`".to_owned());
            };
            return Ok(RotationFile::Track(RotationTrackFile {
                interpolate,
                order: r.order,
                keys,
                easing: r.easing,
                extrapolate: r.extrapolate,
                constant_speed: r.constant_speed,
            }));
        }
        if let Some(names) = present(&options) {
            return Err(format!(
                "{names}: these options belong to a track (with `interpolate` and `keys`); for \
                 a turn, put them in the `angle_deg` track"
            ));
        }
        if aim_count == 0 && r.up.is_some() {
            return Err(
                "`up` belongs to an aim constraint (`look_at`, `look_at_object` or `along_path`)"
                    .to_owned(),
            );
        }
        if aim_count > 0 {
            if let Some(names) = present(&forms) {
                return Err(format!("an aim constraint cannot also have {names}"));
            }
            if r.order.is_some() {
                return Err("`order` applies to `euler_deg` only".to_owned());
            }
            if aim_count > 1 {
                return Err(
                    "an aim constraint is one of `look_at`, `look_at_object` or \
                     `along_path = true` (with an optional `up`)"
                        .to_owned(),
                );
            }
            let target = match (r.look_at, r.look_at_object, r.along_path) {
                (Some(p), ..) => AimTargetFile::Point(p),
                (_, Some(name), _) => AimTargetFile::Object(name),
                (.., Some(true)) => AimTargetFile::AlongPath,
                _ => {
                    return Err(
                        "`along_path = false` means no aim; leave the key out and give a \
                         rotation instead"
                            .to_owned(),
                    );
                }
            };
            return Ok(RotationFile::Aim(AimFile { target, up: r.up }));
        }
        // A turn: an axis and an animated (non-constant) angle.
        let animated_angle = !matches!(r.angle_deg, None | Some(ScalarFile::Constant(_)));
        if let (Some(axis_deg), Some(angle), true) = (&r.axis_deg, &r.angle_deg, animated_angle) {
            if let Some(names) = present(&[
                ("euler_deg", r.euler_deg.is_some()),
                ("quat_wxyz", r.quat_wxyz.is_some()),
                ("matrix", r.matrix.is_some()),
                ("order", r.order.is_some()),
            ]) {
                return Err(format!(
                    "a turn (`axis_deg`, `angle_deg`) cannot also have {names}"
                ));
            }
            return Ok(RotationFile::Turn {
                axis_deg: axis_deg.clone(),
                angle_deg: angle.clone(),
            });
        }
        let angle = match r.angle_deg {
            Some(ScalarFile::Constant(a)) => Some(a),
            // An animated angle without an axis (with one, it is a turn, handled above).
            Some(_) => return Err("`angle_deg` needs `axis_deg`".to_owned()),
            None => None,
        };
        orientation_form(
            r.euler_deg,
            r.order,
            r.axis_deg,
            angle,
            r.quat_wxyz,
            r.matrix,
        )?
        .map(RotationFile::Constant)
        .ok_or_else(|| {
            format!(
                "a rotation needs a form: {ORIENTATION_FORMS} (a constant), `interpolate` with \
                 `keys` (a track), `axis_deg` with an animated `angle_deg` (a turn), or \
                 `look_at`, `look_at_object`, `along_path` (an aim)"
            )
        })
    }
}

/// Deserializes a table into `Raw` and converts it, with a message that says what is expected
/// when the value is not a table at all.
fn table_via<'de, D, Raw, T>(d: D, expecting: &'static str) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    Raw: Deserialize<'de>,
    T: TryFrom<Raw, Error = String>,
{
    struct V<Raw, T>(&'static str, std::marker::PhantomData<(Raw, T)>);
    impl<'de, Raw: Deserialize<'de>, T: TryFrom<Raw, Error = String>> Visitor<'de> for V<Raw, T> {
        type Value = T;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str(self.0)
        }
        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
            let raw = Raw::deserialize(MapAccessDeserializer::new(map))?;
            T::try_from(raw).map_err(de::Error::custom)
        }
    }
    d.deserialize_map(V::<Raw, T>(expecting, std::marker::PhantomData))
}

impl<'de> Deserialize<'de> for RotationFile {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        table_via::<D, RotationTable, RotationFile>(
            d,
            "a rotation table: { euler_deg = [a, b, c] }, { axis_deg = [x, y, z], angle_deg = a }, \
             { quat_wxyz = [w, x, y, z] }, { matrix = [[..], [..], [..]] }, or a track \
             { interpolate = \"slerp\", keys = [...] }",
        )
    }
}

impl<'de> Deserialize<'de> for RotationKeyFile {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        table_via::<D, RotationKeyTable, RotationKeyFile>(
            d,
            "a rotation key table such as { t = 0.0, quat_wxyz = [1, 0, 0, 0] }",
        )
    }
}
