//! The compiled samplers: [`Animated<V>`] for scalars and vectors, [`AnimatedRotation`], and the
//! aim constraints that the scene layer resolves ([`CompiledRotation::Aim`]).

use glam::{DQuat, DVec3, DVec4};

use super::ValueError;
use crate::interp::expr::{Formula, FormulaError, MAX_VARIABLES, VectorFormula};
use crate::interp::rotation_curve::{Orientation, RotationCurve};
use crate::interp::track::Track;
use crate::interp::vector::{VectorCurve, VectorValue};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f64 {}
    impl Sealed for glam::DVec3 {}
    impl Sealed for glam::DVec4 {}
}

/// A value type an [`Animated`] can hold: `f64`, `DVec3` or `DVec4`.
pub trait Component: VectorValue + sealed::Sealed {
    /// The number of components (1, 3 or 4).
    const N: usize;
    /// The value of `N` components.
    fn from_components(c: &[f64]) -> Self;
    /// Parses the formula text of one value: a scalar formula, or `[f1, ..., fN]`.
    #[doc(hidden)]
    fn parse_formula(src: &str, names: &[&str]) -> Result<Vec<Formula>, FormulaError>;
}

impl Component for f64 {
    const N: usize = 1;
    fn from_components(c: &[f64]) -> Self {
        c[0]
    }
    fn parse_formula(src: &str, names: &[&str]) -> Result<Vec<Formula>, FormulaError> {
        Ok(vec![Formula::parse(src, names)?])
    }
}

impl Component for DVec3 {
    const N: usize = 3;
    fn from_components(c: &[f64]) -> Self {
        DVec3::new(c[0], c[1], c[2])
    }
    fn parse_formula(src: &str, names: &[&str]) -> Result<Vec<Formula>, FormulaError> {
        Ok(VectorFormula::<3>::parse(src, names)?.components().to_vec())
    }
}

impl Component for DVec4 {
    const N: usize = 4;
    fn from_components(c: &[f64]) -> Self {
        DVec4::new(c[0], c[1], c[2], c[3])
    }
    fn parse_formula(src: &str, names: &[&str]) -> Result<Vec<Formula>, FormulaError> {
        Ok(VectorFormula::<4>::parse(src, names)?.components().to_vec())
    }
}

/// A compiled formula value: the text (for messages) and one formula per component, all over
/// `t`, `frame` and `extra` more variables.
#[derive(Debug, Clone)]
pub(super) struct FormulaValue {
    pub(super) source: String,
    pub(super) components: Vec<Formula>,
    pub(super) extra: usize,
    pub(super) vector: bool,
}

impl FormulaValue {
    /// The value at `(t, frame, vars)`; non-finite components are errors naming the time.
    #[inline]
    fn eval<V: Component>(&self, t: f64, frame: f64, vars: &[f64]) -> Result<V, ValueError> {
        if vars.len() != self.extra {
            return Err(ValueError::VariableCount {
                expected: self.extra,
                found: vars.len(),
            });
        }
        let mut args = [0.0; MAX_VARIABLES];
        args[0] = t;
        args[1] = frame;
        args[2..2 + vars.len()].copy_from_slice(vars);
        let args = &args[..2 + vars.len()];
        let mut out = [0.0; 4];
        for (i, f) in self.components.iter().enumerate() {
            let value = f.eval(args);
            if !value.is_finite() {
                return Err(ValueError::NonFiniteSample {
                    formula: self.source.clone(),
                    component: self.vector.then_some(i),
                    value,
                    t,
                    frame,
                });
            }
            out[i] = value;
        }
        Ok(V::from_components(&out[..V::N]))
    }
}

#[derive(Debug, Clone)]
pub(super) enum Source<V> {
    Constant(V),
    Formula(Box<FormulaValue>),
    Track(Track<VectorCurve<V>>),
}

#[inline]
fn check_time(t: f64, frame: f64) -> Result<(), ValueError> {
    if t.is_finite() && frame.is_finite() {
        Ok(())
    } else {
        Err(ValueError::NonFiniteTimeArgument { t, frame })
    }
}

/// A compiled animated scalar or vector: a constant, a formula of `t`, `frame` and the
/// caller's variables, or a keyframe track.
#[derive(Debug, Clone)]
pub struct Animated<V> {
    pub(super) source: Source<V>,
}

/// An animated `f64` (intensities, angles, radii, ...).
pub type AnimatedScalar = Animated<f64>;
/// An animated 3-vector (translate, scale, colours, positions).
pub type AnimatedVec3 = Animated<DVec3>;
/// An animated 4-vector (the Julia set's `c_wxyz`).
pub type AnimatedVec4 = Animated<DVec4>;

impl<V: Component> Animated<V> {
    /// A constant value (the caller checks it is finite).
    pub fn constant(value: V) -> Self {
        Self {
            source: Source::Constant(value),
        }
    }

    /// The value at time `t` (seconds) and frame `frame`, with `vars` the values of the extra
    /// [`Variables`](super::Variables) the value was compiled with, in their order.
    ///
    /// A constant answers at once, whatever the arguments. A track answers through
    /// [`Track::sample`] (binary search over the keys). A formula checks that `vars` has as
    /// many values as there were extra names ([`ValueError::VariableCount`]) and that every
    /// component is finite ([`ValueError::NonFiniteSample`], naming the time). Non-finite `t`
    /// or `frame` is [`ValueError::NonFiniteTimeArgument`]. Allocates nothing on success.
    #[inline]
    pub fn sample(&self, t: f64, frame: f64, vars: &[f64]) -> Result<V, ValueError> {
        match &self.source {
            Source::Constant(v) => Ok(*v),
            Source::Track(track) => {
                check_time(t, frame)?;
                let v = track.sample(t);
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(ValueError::NonFiniteTrack { t })
                }
            }
            Source::Formula(f) => {
                check_time(t, frame)?;
                f.eval(t, frame, vars)
            }
        }
    }

    /// `true` when the value never changes: a constant (a formula that uses no variable is
    /// folded into one when compiled), or a track of a single key.
    pub fn is_constant(&self) -> bool {
        match &self.source {
            Source::Constant(_) => true,
            Source::Formula(_) => false,
            Source::Track(track) => track.times().len() == 1,
        }
    }

    /// The value, if it was compiled as a constant (a single-key track is not one).
    pub fn as_constant(&self) -> Option<V> {
        match &self.source {
            Source::Constant(v) => Some(*v),
            _ => None,
        }
    }

    /// The key times of a track, `None` for a constant or a formula.
    pub fn key_times(&self) -> Option<&[f64]> {
        self.track().map(Track::times)
    }

    /// The track, if the value is one.
    pub fn track(&self) -> Option<&Track<VectorCurve<V>>> {
        match &self.source {
            Source::Track(track) => Some(track),
            _ => None,
        }
    }

    /// The formula text, if the value is a formula.
    pub fn formula(&self) -> Option<&str> {
        match &self.source {
            Source::Formula(f) => Some(&f.source),
            _ => None,
        }
    }
}

#[derive(Debug, Clone)]
pub(super) enum RotationSource {
    Constant(Orientation),
    Track(Track<RotationCurve>),
    /// A turn: the axis (unit length) and the angle in degrees.
    Turn {
        axis: DVec3,
        angle_deg: AnimatedScalar,
    },
}

/// A compiled animated rotation: a constant, a rotation track (any [`RotationMode`]), or a turn
/// about a fixed axis by an animated, unbounded angle.
///
/// [`RotationMode`]: crate::interp::rotation_curve::RotationMode
#[derive(Debug, Clone)]
pub struct AnimatedRotation {
    pub(super) source: RotationSource,
}

impl AnimatedRotation {
    /// A constant orientation.
    pub fn constant(orientation: Orientation) -> Self {
        Self {
            source: RotationSource::Constant(orientation),
        }
    }

    /// The identity rotation.
    pub fn identity() -> Self {
        Self::constant(Orientation::Rotation(DQuat::IDENTITY))
    }

    /// The orientation at time `t` and frame `frame` (`vars` as for [`Animated::sample`]).
    ///
    /// Every form answers a unit quaternion ([`Orientation::Rotation`]) except a `matrix-lerp`
    /// track, which answers the interpolated matrix ([`Orientation::Linear`]), a rotation at the
    /// keys only. A turn's angle may be any number of degrees (720 is two turns).
    #[inline]
    pub fn sample(&self, t: f64, frame: f64, vars: &[f64]) -> Result<Orientation, ValueError> {
        match &self.source {
            RotationSource::Constant(o) => Ok(*o),
            RotationSource::Track(track) => {
                check_time(t, frame)?;
                let o = track.sample(t);
                let finite = match o {
                    Orientation::Rotation(q) => q.is_finite(),
                    Orientation::Linear(m) => m.is_finite(),
                };
                if finite {
                    Ok(o)
                } else {
                    Err(ValueError::NonFiniteTrack { t })
                }
            }
            RotationSource::Turn { axis, angle_deg } => {
                let degrees = angle_deg.sample(t, frame, vars)?;
                Ok(Orientation::Rotation(DQuat::from_axis_angle(
                    *axis,
                    degrees.to_radians(),
                )))
            }
        }
    }

    /// `true` when the orientation never changes (a constant or a single-key track).
    pub fn is_constant(&self) -> bool {
        match &self.source {
            RotationSource::Constant(_) => true,
            RotationSource::Track(track) => track.times().len() == 1,
            RotationSource::Turn { angle_deg, .. } => angle_deg.is_constant(),
        }
    }

    /// The key times of a rotation track, or of a turn's angle track; `None` otherwise.
    pub fn key_times(&self) -> Option<&[f64]> {
        match &self.source {
            RotationSource::Constant(_) => None,
            RotationSource::Track(track) => Some(track.times()),
            RotationSource::Turn { angle_deg, .. } => angle_deg.key_times(),
        }
    }

    /// The rotation track, if the value is one.
    pub fn track(&self) -> Option<&Track<RotationCurve>> {
        match &self.source {
            RotationSource::Track(track) => Some(track),
            _ => None,
        }
    }

    /// The unit axis and the angle (in degrees, as written) of a turn.
    pub fn turn(&self) -> Option<(DVec3, &AnimatedScalar)> {
        match &self.source {
            RotationSource::Turn { axis, angle_deg } => Some((*axis, angle_deg)),
            _ => None,
        }
    }
}

/// What a rotation value compiles to: a rotation, or an aim constraint that needs other
/// objects' positions (or the object's own path) and is resolved by the scene layer.
#[derive(Debug, Clone)]
pub enum CompiledRotation {
    Rotation(AnimatedRotation),
    Aim(Aim),
}

/// A compiled aim constraint.
///
/// TODO(scene layer): resolve it per frame into a rotation: which object axis points at the
/// target (−Z, as cameras look, is the natural choice), what happens when the direction is
/// parallel to `up`, and how `along_path` differentiates the object's own `translate`.
#[derive(Debug, Clone)]
pub struct Aim {
    pub target: AimTarget,
    /// The up direction, `[0, 1, 0]` unless the file says otherwise.
    pub up: AnimatedVec3,
}

/// What an aim constraint looks at.
#[derive(Debug, Clone)]
pub enum AimTarget {
    /// A point (in the parent's space).
    Point(AnimatedVec3),
    /// Another object's origin, by name (checked by the scene loader).
    Object(String),
    /// The direction of the object's own motion.
    AlongPath,
}
