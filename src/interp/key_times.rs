//! [`KeyTimes`]: the times of a curve's or a track's keys, validated once.
//!
//! Every keyed type of the interpolation core ([`Track`](super::track::Track),
//! [`VectorCurve`](super::vector::VectorCurve), [`RotationCurve`](super::rotation_curve::RotationCurve),
//! [`RotationSpline`](super::rotation_spline::RotationSpline)) builds its times through
//! [`KeyTimes::new`], and the scene layer through [`KeyTimes::with_limits`] with its own bounds,
//! so the rules and their messages exist once. A `KeyTimes` is never empty, every time is
//! finite, each is later than the previous one, and the span from one key to the next is a
//! finite `f64` (so `1 / (t_{i+1} - t_i)` is finite and positive).

use std::ops::Deref;

use thiserror::Error;

/// Bounds on key times beyond the ones every `KeyTimes` satisfies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyTimeLimits {
    /// The largest `|t|` accepted, in seconds (`f64::INFINITY`: no bound but finiteness).
    pub max_abs: f64,
    /// The least time from one key to the next, in seconds (`0`: any strictly positive step).
    pub min_spacing: f64,
}

impl KeyTimeLimits {
    /// No bound beyond finite, strictly increasing times with finite steps.
    pub const NONE: Self = Self {
        max_abs: f64::INFINITY,
        min_spacing: 0.0,
    };
}

/// What is wrong with one key's time. The messages name the time (and the previous key's) but
/// not the key: [`KeyTimeError::Key`] adds the index, and the scene layer the file position.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum KeyTimeProblem {
    /// NaN or infinite.
    #[error("the key time t = {} is not finite", Num(*.time))]
    NotFinite { time: f64 },
    /// Beyond [`KeyTimeLimits::max_abs`].
    #[error("the key time t = {} is beyond the limit of ±{} s", Num(*.time), Num(*.limit))]
    OutOfRange { time: f64, limit: f64 },
    /// Not later than the previous key's time.
    #[error(
        "the key time t = {} is not after the previous key's t = {} \
         (key times must increase strictly: each key later than the previous one)",
        Num(*.time),
        Num(*.previous)
    )]
    NotIncreasing { time: f64, previous: f64 },
    /// The step from the previous key's time overflows `f64`.
    #[error(
        "the key time t = {} is too far from the previous key's t = {}: the step overflows f64",
        Num(*.time),
        Num(*.previous)
    )]
    StepOverflow { time: f64, previous: f64 },
    /// Closer to the previous key's time than [`KeyTimeLimits::min_spacing`].
    #[error(
        "the key time t = {} is only {} s after the previous key's; keys must be at least {} s \
         apart (for a jump, use `step`)",
        Num(*.time),
        Num(*.time - *.previous),
        Num(*.min_spacing)
    )]
    TooClose {
        time: f64,
        previous: f64,
        min_spacing: f64,
    },
}

/// Why key times were refused: no keys, not one time per key, or the first offending key
/// (0-based, in the order given) and what is wrong with its time.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum KeyTimeError {
    #[error("there must be at least one key")]
    NoKeys,
    /// [`KeyTimes::for_keys`] was given a different number of times than keys.
    #[error("{times} key times for {keys} keys")]
    CountMismatch { times: usize, keys: usize },
    #[error("key {index}: {problem}")]
    Key {
        index: usize,
        problem: KeyTimeProblem,
    },
}

impl KeyTimeError {
    /// The offending key, if the error is about one.
    pub fn index(&self) -> Option<usize> {
        match self {
            KeyTimeError::NoKeys | KeyTimeError::CountMismatch { .. } => None,
            KeyTimeError::Key { index, .. } => Some(*index),
        }
    }
}

/// Validated key times: at least one, finite, strictly increasing, finite steps (see the
/// module). Dereferences to the slice of times.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyTimes(Vec<f64>);

impl KeyTimes {
    /// Checks `times` with no bounds beyond the invariants.
    pub fn new(times: &[f64]) -> Result<Self, KeyTimeError> {
        Self::with_limits(times, KeyTimeLimits::NONE)
    }

    /// Checks that there are keys, one time per key (`keys` of them), and the times
    /// ([`KeyTimes::new`]), in this order.
    pub fn for_keys(times: &[f64], keys: usize) -> Result<Self, KeyTimeError> {
        if keys == 0 {
            return Err(KeyTimeError::NoKeys);
        }
        if times.len() != keys {
            return Err(KeyTimeError::CountMismatch {
                times: times.len(),
                keys,
            });
        }
        Self::new(times)
    }

    /// Checks `times` and, per key in order, `limits`. The first key that breaks a rule is
    /// reported, with the first rule it breaks in this order: finite, within `max_abs`, later
    /// than the previous key, a finite step, at least `min_spacing` after the previous key.
    pub fn with_limits(times: &[f64], limits: KeyTimeLimits) -> Result<Self, KeyTimeError> {
        if times.is_empty() {
            return Err(KeyTimeError::NoKeys);
        }
        for (index, &time) in times.iter().enumerate() {
            let problem = Self::problem(time, index.checked_sub(1).map(|i| times[i]), limits);
            if let Some(problem) = problem {
                return Err(KeyTimeError::Key { index, problem });
            }
        }
        Ok(Self(times.to_vec()))
    }

    fn problem(time: f64, previous: Option<f64>, limits: KeyTimeLimits) -> Option<KeyTimeProblem> {
        if !time.is_finite() {
            return Some(KeyTimeProblem::NotFinite { time });
        }
        if time.abs() > limits.max_abs {
            return Some(KeyTimeProblem::OutOfRange {
                time,
                limit: limits.max_abs,
            });
        }
        let previous = previous?;
        if time <= previous {
            return Some(KeyTimeProblem::NotIncreasing { time, previous });
        }
        if !(time - previous).is_finite() {
            return Some(KeyTimeProblem::StepOverflow { time, previous });
        }
        if time - previous < limits.min_spacing {
            return Some(KeyTimeProblem::TooClose {
                time,
                previous,
                min_spacing: limits.min_spacing,
            });
        }
        None
    }

    /// The times.
    pub fn as_slice(&self) -> &[f64] {
        &self.0
    }

    /// The first key's time.
    pub fn first(&self) -> f64 {
        self.0[0]
    }

    /// The last key's time.
    pub fn last(&self) -> f64 {
        self.0[self.0.len() - 1]
    }
}

impl Deref for KeyTimes {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.0
    }
}

/// A number for messages: as Rust's `Display` writes it (`2`, `0.25`), but with an exponent
/// when it is very large or very small (`1e300`, not three hundred digits).
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a.is_finite() && a != 0.0 && !(1e-5..1e7).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problem(times: &[f64], limits: KeyTimeLimits) -> (usize, KeyTimeProblem) {
        match KeyTimes::with_limits(times, limits) {
            Err(KeyTimeError::Key { index, problem }) => (index, problem),
            other => panic!("{other:?}"),
        }
    }

    const SCENE: KeyTimeLimits = KeyTimeLimits {
        max_abs: 1e9,
        min_spacing: 1e-6,
    };

    #[test]
    fn valid_times_are_kept_as_given() {
        let t = KeyTimes::new(&[-1.0, 0.0, 2.5]).unwrap();
        assert_eq!(&*t, &[-1.0, 0.0, 2.5]);
        assert_eq!((t.first(), t.last()), (-1.0, 2.5));
        assert_eq!(KeyTimes::new(&[3.0]).unwrap().as_slice(), &[3.0]);
        // The least positive step is a step when no spacing is asked for.
        assert!(KeyTimes::new(&[0.0, f64::from_bits(1)]).is_ok());
        assert!(KeyTimes::with_limits(&[-1e9, 0.0, 1e-6, 1e9], SCENE).is_ok());
    }

    #[test]
    fn each_rule_names_the_first_offending_key() {
        let none = KeyTimeLimits::NONE;
        assert_eq!(KeyTimes::new(&[]), Err(KeyTimeError::NoKeys));
        assert_eq!(KeyTimeError::NoKeys.index(), None);
        let (index, p) = problem(&[0.0, f64::NAN, -1.0], none);
        assert!(index == 1 && matches!(p, KeyTimeProblem::NotFinite { time } if time.is_nan()));
        assert_eq!(
            problem(&[f64::NEG_INFINITY], none),
            (
                0,
                KeyTimeProblem::NotFinite {
                    time: f64::NEG_INFINITY
                }
            )
        );
        assert_eq!(
            problem(&[0.0, 2.0, 1.5, 1.0], none),
            (
                2,
                KeyTimeProblem::NotIncreasing {
                    time: 1.5,
                    previous: 2.0
                }
            )
        );
        assert_eq!(
            problem(&[1.0, 1.0], none),
            (
                1,
                KeyTimeProblem::NotIncreasing {
                    time: 1.0,
                    previous: 1.0
                }
            )
        );
        assert_eq!(
            problem(&[-1e308, 1e308], none),
            (
                1,
                KeyTimeProblem::StepOverflow {
                    time: 1e308,
                    previous: -1e308
                }
            )
        );
        assert_eq!(
            problem(&[0.0, 1e10], SCENE),
            (
                1,
                KeyTimeProblem::OutOfRange {
                    time: 1e10,
                    limit: 1e9
                }
            )
        );
        assert_eq!(
            problem(&[0.0, 1e-320, 4.0], SCENE),
            (
                1,
                KeyTimeProblem::TooClose {
                    time: 1e-320,
                    previous: 0.0,
                    min_spacing: 1e-6
                }
            )
        );
        let e = KeyTimes::new(&[0.0, 1.0, 1.0]).unwrap_err();
        assert_eq!(e.index(), Some(2));
        assert_eq!(KeyTimes::for_keys(&[], 0), Err(KeyTimeError::NoKeys));
        assert_eq!(KeyTimes::for_keys(&[0.0], 0), Err(KeyTimeError::NoKeys));
        assert_eq!(
            KeyTimes::for_keys(&[0.0, 1.0], 3),
            Err(KeyTimeError::CountMismatch { times: 2, keys: 3 })
        );
        assert_eq!(
            KeyTimes::for_keys(&[1.0, 0.0], 2).unwrap_err().index(),
            Some(1)
        );
        assert!(KeyTimes::for_keys(&[0.0, 1.0], 2).is_ok());
    }

    #[test]
    fn messages_name_the_key_and_the_times() {
        let message = |times: &[f64], limits| {
            KeyTimes::with_limits(times, limits)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            message(&[0.0, 2.0, 1.5], KeyTimeLimits::NONE),
            "key 2: the key time t = 1.5 is not after the previous key's t = 2 \
             (key times must increase strictly: each key later than the previous one)"
        );
        assert_eq!(
            message(&[0.0, f64::NAN], KeyTimeLimits::NONE),
            "key 1: the key time t = NaN is not finite"
        );
        assert_eq!(
            message(&[0.0, 1e10], SCENE),
            "key 1: the key time t = 1e10 is beyond the limit of ±1e9 s"
        );
        assert!(message(&[0.0, 1e-7], SCENE).contains("keys must be at least 1e-6 s apart"),);
        assert!(
            message(&[-1e308, 1e308], KeyTimeLimits::NONE)
                .contains("t = 1e308 is too far from the previous key's t = -1e308")
        );
        assert_eq!(
            KeyTimeError::NoKeys.to_string(),
            "there must be at least one key"
        );
    }
}
