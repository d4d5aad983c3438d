//! File types → samplers: every check of an animated value that needs no other part of the
//! scene.

use glam::{DMat3, DQuat, DVec3};

use super::animated::{FormulaValue, RotationSource, Source};
use super::error::Num;
use super::file::{
    AimFile, AimTargetFile, KeyFile, OrientationFile, RotationFile, RotationTrackFile, ScalarFile,
    TrackFile, VectorFile,
};
use super::{
    Aim, AimTarget, Animated, AnimatedRotation, AnimatedScalar, CompiledRotation, Component,
    ValueError, Variables,
};
use crate::interp::euler::EulerSeq;
use crate::interp::key_times::{KeyTimeLimits, KeyTimes};
use crate::interp::rotation::{RotationError, mat_from_rows, quat_from_rotation_matrix};
use crate::interp::rotation_curve::{self, Orientation, RotationCurve, RotationKey, RotationMode};
use crate::interp::track::{Curve, Easing, Extrapolation, Track};
use crate::interp::vector::{self, TangentSide, VectorCurve, VectorKey, VectorMode};

impl ScalarFile {
    /// Validates the scalar and builds its sampler. Formulas may use `t`, `frame` and the names
    /// of `vars`.
    pub fn compile(&self, vars: &Variables) -> Result<AnimatedScalar, ValueError> {
        match self {
            ScalarFile::Constant(x) => Ok(Animated::constant(value_of::<f64>(
                std::slice::from_ref(x),
            )?)),
            ScalarFile::Formula(src) => compile_formula(src, vars),
            ScalarFile::Track(track) => compile_track(track),
        }
    }
}

impl VectorFile {
    /// Validates the vector and builds its sampler of `V::N` components (`DVec3` or `DVec4`,
    /// usually inferred: `let c: AnimatedVec4 = file.compile(&vars)?`). Formulas may use `t`,
    /// `frame` and the names of `vars`.
    pub fn compile<V: Component>(&self, vars: &Variables) -> Result<Animated<V>, ValueError> {
        match self {
            VectorFile::Constant(c) => Ok(Animated::constant(value_of::<V>(c)?)),
            VectorFile::Formula(src) => compile_formula(src, vars),
            VectorFile::Track(track) => compile_track(track),
        }
    }
}

impl RotationFile {
    /// Validates the rotation and builds its sampler, or for an aim constraint its compiled
    /// parts (the scene layer resolves it: it needs other objects' positions).
    pub fn compile(&self, vars: &Variables) -> Result<CompiledRotation, ValueError> {
        let source = match self {
            RotationFile::Constant(form) => {
                let key = form.to_key(EulerSeq::default(), false)?;
                RotationSource::Constant(Orientation::Rotation(key_quat(&key)?))
            }
            RotationFile::Track(track) => RotationSource::Track(compile_rotation_track(track)?),
            RotationFile::Turn {
                axis_deg,
                angle_deg,
            } => {
                let axis = unit_axis(axis_deg).map_err(|e| e.in_field("axis_deg"))?;
                let angle_deg = angle_deg
                    .compile(vars)
                    .map_err(|e| e.in_field("angle_deg"))?;
                match angle_deg.as_constant() {
                    Some(a) => RotationSource::Constant(Orientation::Rotation(
                        DQuat::from_axis_angle(axis, a.to_radians()),
                    )),
                    None => RotationSource::Turn { axis, angle_deg },
                }
            }
            RotationFile::Aim(aim) => return compile_aim(aim, vars).map(CompiledRotation::Aim),
        };
        Ok(CompiledRotation::Rotation(AnimatedRotation { source }))
    }

    /// As [`RotationFile::compile`], for places where an aim constraint makes no sense (it is
    /// [`ValueError::AimNotAllowed`]).
    pub fn compile_rotation(&self, vars: &Variables) -> Result<AnimatedRotation, ValueError> {
        match self.compile(vars)? {
            CompiledRotation::Rotation(r) => Ok(r),
            CompiledRotation::Aim(_) => Err(ValueError::AimNotAllowed),
        }
    }
}

impl OrientationFile {
    /// The interpolation core's key for this form, in radians. `default_order` applies to an
    /// Euler form without its own `order`; `any_matrix` accepts a matrix that is not a rotation
    /// (for `matrix-lerp` tracks). Errors name the field (`euler_deg`, `order`, `axis_deg`,
    /// `angle_deg`, `quat_wxyz`, `matrix`).
    pub fn to_key(
        &self,
        default_order: EulerSeq,
        any_matrix: bool,
    ) -> Result<RotationKey, ValueError> {
        match self {
            OrientationFile::Euler { euler_deg, order } => {
                let seq = match order {
                    Some(name) => parse_order(name).map_err(|e| e.in_field("order"))?,
                    None => default_order,
                };
                let deg = value_of::<DVec3>(euler_deg).map_err(|e| e.in_field("euler_deg"))?;
                let angles = DVec3::new(deg.x.to_radians(), deg.y.to_radians(), deg.z.to_radians());
                Ok(RotationKey::Euler { seq, angles })
            }
            OrientationFile::AxisAngle {
                axis_deg,
                angle_deg,
            } => {
                let axis = unit_axis(axis_deg).map_err(|e| e.in_field("axis_deg"))?;
                let angle = value_of::<f64>(std::slice::from_ref(angle_deg))
                    .map_err(|e| e.in_field("angle_deg"))?;
                Ok(RotationKey::Quat(DQuat::from_axis_angle(
                    axis,
                    angle.to_radians(),
                )))
            }
            OrientationFile::Quat { quat_wxyz } => {
                let q = value_of::<glam::DVec4>(quat_wxyz).map_err(|e| e.in_field("quat_wxyz"))?;
                // Scale before normalizing, so that huge components do not overflow the length.
                let scale = q.abs().max_element();
                if scale == 0.0 {
                    return Err(ValueError::ZeroQuaternion.in_field("quat_wxyz"));
                }
                let q = q / scale;
                let q = DQuat::from_xyzw(q.y, q.z, q.w, q.x).normalize();
                Ok(RotationKey::Quat(q))
            }
            OrientationFile::Matrix { matrix } => {
                let m = matrix_of(matrix).map_err(|e| e.in_field("matrix"))?;
                if !any_matrix {
                    quat_from_rotation_matrix(&m)
                        .map_err(|e| from_rotation_error(e).in_field("matrix"))?;
                }
                Ok(RotationKey::Matrix(m))
            }
        }
    }
}

/// Parses an Euler `order`.
fn parse_order(name: &str) -> Result<EulerSeq, ValueError> {
    EulerSeq::parse(name).map_err(|source| ValueError::UnknownOrder { source })
}

/// `[a, b, c]` or `a` as written, for messages.
fn show(c: &[f64]) -> String {
    match c {
        [x] => format!("{}", Num(*x)),
        _ => {
            let parts: Vec<String> = c.iter().map(|x| format!("{}", Num(*x))).collect();
            format!("[{}]", parts.join(", "))
        }
    }
}

/// The value of `V::N` finite components.
fn value_of<V: Component>(c: &[f64]) -> Result<V, ValueError> {
    if c.len() != V::N {
        return Err(ValueError::ComponentCount {
            expected: V::N,
            found: c.len(),
        });
    }
    if !c.iter().all(|x| x.is_finite()) {
        return Err(ValueError::NonFinite { value: show(c) });
    }
    Ok(V::from_components(c))
}

/// A finite, non-zero axis of three components, normalized (scaled first, so that huge
/// components do not overflow the length and tiny ones do not underflow it).
fn unit_axis(c: &[f64]) -> Result<DVec3, ValueError> {
    let axis = value_of::<DVec3>(c)?;
    let scale = axis.abs().max_element();
    if scale == 0.0 {
        return Err(ValueError::ZeroAxis);
    }
    Ok((axis / scale).normalize())
}

/// A 3x3 matrix of finite numbers, from rows.
fn matrix_of(rows: &[Vec<f64>]) -> Result<DMat3, ValueError> {
    if rows.len() != 3 {
        return Err(ValueError::MatrixShape {
            found: format!("{} rows", rows.len()),
        });
    }
    let mut r = [[0.0; 3]; 3];
    for (i, row) in rows.iter().enumerate() {
        if row.len() != 3 {
            return Err(ValueError::MatrixShape {
                found: format!("row {i} with {} numbers", row.len()),
            });
        }
        if !row.iter().all(|x| x.is_finite()) {
            return Err(ValueError::NonFinite {
                value: format!("row {i}, {}", show(row)),
            });
        }
        r[i].copy_from_slice(row);
    }
    Ok(mat_from_rows(r))
}

fn from_rotation_error(e: RotationError) -> ValueError {
    match e {
        RotationError::ZeroAxis => ValueError::ZeroAxis,
        RotationError::NonFinite => ValueError::NonFinite {
            value: "the rotation".to_owned(),
        },
        RotationError::ZeroQuaternion => ValueError::ZeroQuaternion,
        RotationError::NotARotation {
            orthogonality_error,
            determinant,
        } => ValueError::NotARotation {
            orthogonality_error,
            determinant,
        },
    }
}

fn key_quat(key: &RotationKey) -> Result<DQuat, ValueError> {
    key.to_quat().map_err(from_rotation_error)
}

/// A formula over `t`, `frame` and the extra variables; one that uses no variable is folded
/// into a constant (and must be finite).
fn compile_formula<V: Component>(src: &str, vars: &Variables) -> Result<Animated<V>, ValueError> {
    let names = vars.name_refs();
    let components = V::parse_formula(src, &names).map_err(|source| ValueError::Formula {
        formula: src.to_owned(),
        source,
    })?;
    if components.iter().all(|f| f.is_constant()) {
        let zeros = vec![0.0; names.len()];
        let values: Vec<f64> = components.iter().map(|f| f.eval(&zeros)).collect();
        if let Some(&value) = values.iter().find(|v| !v.is_finite()) {
            return Err(ValueError::ConstantFormulaNotFinite {
                formula: src.to_owned(),
                value,
            });
        }
        return Ok(Animated::constant(V::from_components(&values)));
    }
    Ok(Animated {
        source: Source::Formula(Box::new(FormulaValue {
            source: src.to_owned(),
            components,
            extra: vars.extra().len(),
            vector: V::N > 1,
        })),
    })
}

/// The components of a key's value as written: one number, or a list.
trait Written {
    fn written(&self) -> &[f64];
}
impl Written for f64 {
    fn written(&self) -> &[f64] {
        std::slice::from_ref(self)
    }
}
impl Written for Vec<f64> {
    fn written(&self) -> &[f64] {
        self
    }
}

/// The largest key time, in seconds from zero (about 31.7 years): far beyond any animation, and
/// small enough that no span of key times, doubled (as `ping-pong` extrapolation does), or its
/// difference with any finite sample time, overflows.
pub const MAX_KEY_TIME: f64 = 1e9;

/// The least time between two keys, in seconds. Closer keys make the curves' tangents per
/// second overflow; for a jump, `step` holds a key until the next.
pub const MIN_KEY_SPACING: f64 = 1e-6;

/// Key times: at least one, finite, within [`MAX_KEY_TIME`], strictly increasing, at least
/// [`MIN_KEY_SPACING`] apart ([`KeyTimes::with_limits`]; a bad time is a
/// [`ValueError::KeyTime`] about its key).
fn key_times(times: &[f64]) -> Result<KeyTimes, ValueError> {
    let limits = KeyTimeLimits {
        max_abs: MAX_KEY_TIME,
        min_spacing: MIN_KEY_SPACING,
    };
    Ok(KeyTimes::with_limits(times, limits)?)
}

/// Evaluates the curve at a few points of every segment: keys that are degenerate for the mode
/// (a NaN somewhere in its construction) are an error now, not at some frame. Sampling checks
/// every value as well.
fn probe<C: Curve>(
    curve: &C,
    keys: usize,
    finite: impl Fn(&C::Value) -> bool,
) -> Result<(), ValueError> {
    for segment in 0..keys.saturating_sub(1).max(1) {
        for u in [0.0, 0.25, 0.5, 0.75, 1.0] {
            if !finite(&curve.eval(segment, u)) {
                return Err(ValueError::DegenerateSegment { segment });
            }
        }
    }
    Ok(())
}

/// Easing, extrapolation and constant speed of a track.
fn track_options<C: Curve>(
    track: Track<C>,
    easing: Option<&str>,
    extrapolate: Option<&str>,
    constant_speed: Option<bool>,
) -> Result<Track<C>, ValueError> {
    let easing: Easing = match easing {
        Some(name) => name
            .parse()
            .map_err(|e| ValueError::from(e).in_field("easing"))?,
        None => Easing::None,
    };
    let extrapolate: Extrapolation = match extrapolate {
        Some(name) => name
            .parse()
            .map_err(|e| ValueError::from(e).in_field("extrapolate"))?,
        None => Extrapolation::Hold,
    };
    let constant_speed = constant_speed.unwrap_or(false);
    if constant_speed && easing != Easing::None {
        return Err(ValueError::ConflictingOptions(
            "`constant_speed = true` moves evenly from the first key to the last, which undoes \
             `easing`; keep one of them",
        ));
    }
    Ok(track
        .with_easing(easing)
        .with_extrapolation(extrapolate, extrapolate)
        .with_constant_speed(constant_speed))
}

/// The key's optional tangent or handle: absent, or of `V::N` finite components, and only in
/// the mode that uses it.
fn extra_field<T: Written, V: Component>(
    value: &Option<T>,
    field: &'static str,
    used_by: VectorMode,
    mode: VectorMode,
) -> Result<Option<V>, ValueError> {
    match value {
        None => Ok(None),
        Some(_) if mode != used_by => Err(ValueError::UnusedField {
            field,
            used_by: used_by.name(),
            mode: mode.name(),
        }),
        Some(v) => value_of::<V>(v.written())
            .map(Some)
            .map_err(|e| e.in_field(field)),
    }
}

fn vector_key<T: Written, V: Component>(
    k: &KeyFile<T>,
    mode: VectorMode,
) -> Result<VectorKey<V>, ValueError> {
    let value = value_of::<V>(k.value.written()).map_err(|e| e.in_field("value"))?;
    let in_tangent = extra_field(&k.in_tangent, "in_tangent", VectorMode::Hermite, mode)?;
    let out_tangent = extra_field(&k.out_tangent, "out_tangent", VectorMode::Hermite, mode)?;
    let handle_in = extra_field(&k.handle_in, "handle_in", VectorMode::Bezier, mode)?;
    let handle_out = extra_field(&k.handle_out, "handle_out", VectorMode::Bezier, mode)?;
    Ok(match mode {
        VectorMode::Hermite => VectorKey {
            value,
            in_tangent,
            out_tangent,
        },
        VectorMode::Bezier => VectorKey::bezier(value, handle_in, handle_out),
        _ => VectorKey::new(value),
    })
}

fn compile_track<T: Written, V: Component>(file: &TrackFile<T>) -> Result<Animated<V>, ValueError> {
    let mode: VectorMode = file
        .interpolate
        .parse()
        .map_err(|e| ValueError::from(e).in_field("interpolate"))?;
    let times: Vec<f64> = file.keys.iter().map(|k| k.t).collect();
    let times = key_times(&times)?;
    let keys: Vec<VectorKey<V>> = file
        .keys
        .iter()
        .enumerate()
        .map(|(index, k)| vector_key(k, mode).map_err(|e| e.at_key(index)))
        .collect::<Result<_, _>>()?;
    if mode == VectorMode::Hermite
        && keys.len() > 1
        && keys
            .iter()
            .all(|k| k.in_tangent.is_none() && k.out_tangent.is_none())
    {
        return Err(ValueError::HermiteWithoutTangents);
    }
    let curve = VectorCurve::new(mode, &times, &keys).map_err(|e| match e {
        vector::CurveError::MissingTangent { index, side } => {
            ValueError::MissingTangent { side }.at_key(index)
        }
        vector::CurveError::Times(e) => e.into(),
        e => ValueError::VectorCurve(e),
    })?;
    probe(&curve, keys.len(), |v: &V| v.is_finite())?;
    let track = track_options(
        Track::new(&times, curve)?,
        file.easing.as_deref(),
        file.extrapolate.as_deref(),
        file.constant_speed,
    )?;
    Ok(Animated {
        source: Source::Track(track),
    })
}

fn compile_rotation_track(file: &RotationTrackFile) -> Result<Track<RotationCurve>, ValueError> {
    let mode: RotationMode = file
        .interpolate
        .parse()
        .map_err(|e| ValueError::from(e).in_field("interpolate"))?;
    let seq = match &file.order {
        Some(name) => parse_order(name).map_err(|e| e.in_field("order"))?,
        None => EulerSeq::default(),
    };
    let times: Vec<f64> = file.keys.iter().map(|k| k.t).collect();
    let times = key_times(&times)?;
    let any_matrix = mode == RotationMode::MatrixLerp;
    let keys: Vec<RotationKey> = file
        .keys
        .iter()
        .enumerate()
        .map(|(index, k)| {
            k.orientation
                .to_key(seq, any_matrix)
                .map_err(|e| e.at_key(index))
        })
        .collect::<Result<_, _>>()?;
    let tangent =
        |v: &Option<Vec<f64>>, field: &'static str| -> Result<Option<DQuat>, ValueError> {
            match v {
                None => Ok(None),
                Some(_) if mode != RotationMode::Hermite => Err(ValueError::UnusedField {
                    field,
                    used_by: RotationMode::Hermite.name(),
                    mode: mode.name(),
                }),
                Some(v) => {
                    let w = value_of::<glam::DVec4>(v).map_err(|e| e.in_field(field))?;
                    Ok(Some(DQuat::from_xyzw(w.y, w.z, w.w, w.x)))
                }
            }
        };
    let mut tangents = Vec::with_capacity(file.keys.len());
    for (index, k) in file.keys.iter().enumerate() {
        let a = tangent(&k.in_tangent, "in_tangent").map_err(|e| e.at_key(index))?;
        let b = tangent(&k.out_tangent, "out_tangent").map_err(|e| e.at_key(index))?;
        tangents.push((a, b));
    }
    let built = if mode == RotationMode::Hermite {
        let n = keys.len();
        // A track with no tangent at all has zero tangents; one with some needs them all.
        let has_tangents = tangents.iter().any(|(a, b)| a.is_some() || b.is_some());
        let mut hk = Vec::with_capacity(n);
        for (index, (k, (a, b))) in file.keys.iter().zip(&tangents).enumerate() {
            // The value as written (glTF normalizes only after the sum).
            let q = match &k.orientation {
                OrientationFile::Quat { quat_wxyz } => {
                    let w = value_of::<glam::DVec4>(quat_wxyz)
                        .map_err(|e| e.in_field("quat_wxyz").at_key(index))?;
                    DQuat::from_xyzw(w.y, w.z, w.w, w.x)
                }
                _ => keys[index]
                    .to_quat()
                    .map_err(|e| from_rotation_error(e).at_key(index))?,
            };
            // The first key's in-tangent and the last key's out-tangent are never used.
            let zero = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
            let missing = |side| ValueError::MissingTangent { side }.at_key(index);
            let a = match a {
                Some(a) => *a,
                None if index > 0 && has_tangents => return Err(missing(TangentSide::In)),
                None => zero,
            };
            let b = match b {
                Some(b) => *b,
                None if index + 1 < n && has_tangents => return Err(missing(TangentSide::Out)),
                None => zero,
            };
            hk.push((q, a, b));
        }
        RotationCurve::hermite(&times, &hk)
    } else {
        RotationCurve::new(mode, &times, &keys, seq)
    };
    let curve = built.map_err(|e| match e {
        rotation_curve::CurveError::BadKey { index, source } => {
            from_rotation_error(source).at_key(index)
        }
        rotation_curve::CurveError::Times(e) => e.into(),
        e => ValueError::RotationCurve(e),
    })?;
    probe(&curve, keys.len(), |o: &Orientation| match o {
        Orientation::Rotation(q) => q.is_finite(),
        Orientation::Linear(m) => m.is_finite(),
    })?;
    track_options(
        Track::new(&times, curve)?,
        file.easing.as_deref(),
        file.extrapolate.as_deref(),
        file.constant_speed,
    )
}

fn compile_aim(aim: &AimFile, vars: &Variables) -> Result<Aim, ValueError> {
    let target = match &aim.target {
        AimTargetFile::Point(p) => {
            AimTarget::Point(p.compile(vars).map_err(|e| e.in_field("look_at"))?)
        }
        AimTargetFile::Object(name) => {
            if name.trim().is_empty() {
                return Err(ValueError::EmptyObjectName.in_field("look_at_object"));
            }
            AimTarget::Object(name.clone())
        }
        AimTargetFile::AlongPath => AimTarget::AlongPath,
    };
    let up = match &aim.up {
        Some(up) => {
            let up: Animated<DVec3> = up.compile(vars).map_err(|e| e.in_field("up"))?;
            if up.as_constant() == Some(DVec3::ZERO) {
                return Err(ValueError::ZeroVector.in_field("up"));
            }
            up
        }
        None => Animated::constant(DVec3::Y),
    };
    Ok(Aim { target, up })
}
