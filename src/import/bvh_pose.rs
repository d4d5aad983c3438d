//! A BVH joint's channels composed into its local transform, as the format intends:
//! `parent_from_joint = T(OFFSET + position channels) · R`, where `R` is the product of the
//! rotation channels **in the order they are listed**, intrinsic (each turn about the axes the
//! previous ones moved): `Zrotation Xrotation Yrotation` at `(a, b, c)` degrees is
//! `R = R_z(a) R_x(b) R_y(c)`, the scipy sequence `"ZXY"` at `(a, b, c)`.
//!
//! For interpolating the raw angles (`interpolate = "euler"`), [`euler_sequence`] names the
//! joint's rotation channels as an intrinsic [`EulerSeq`], padding fewer than three channels
//! with zero turns about the missing axes.

use glam::{DQuat, DVec3};
use thiserror::Error;

use super::bvh::{Channel, Joint};
use crate::interp::euler::{Axis, EulerSeq};

/// Why a joint's rotation channels are not one Euler sequence.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum EulerChannelsError {
    #[error("joint \"{joint}\" has {count} rotation channels; an Euler sequence has at most 3")]
    TooMany { joint: String, count: usize },
    #[error("joint \"{joint}\" turns twice in a row about {axis:?}; an Euler sequence cannot")]
    Repeated { joint: String, axis: Axis },
}

fn unit(axis: Axis) -> DVec3 {
    match axis {
        Axis::X => DVec3::X,
        Axis::Y => DVec3::Y,
        Axis::Z => DVec3::Z,
    }
}

/// The joint's origin in its parent's frame at one frame: `OFFSET` plus its position channels,
/// all times `scale`. `values` are the joint's own channel values, in its channel order.
pub fn local_translation(joint: &Joint, values: &[f64], scale: f64) -> DVec3 {
    let mut p = joint.offset;
    for (c, v) in joint.channels.iter().zip(values) {
        if let Channel::Position(a) = c {
            p += unit(*a) * *v;
        }
    }
    p * scale
}

/// The joint's rotation at one frame: its rotation channels (degrees) composed intrinsically in
/// the listed order, `q = q_1 q_2 … q_n`; the identity without rotation channels.
pub fn local_rotation(joint: &Joint, values: &[f64]) -> DQuat {
    let mut q = DQuat::IDENTITY;
    for (c, v) in joint.channels.iter().zip(values) {
        if let Channel::Rotation(a) = c {
            q *= DQuat::from_axis_angle(unit(*a), v.to_radians());
        }
    }
    q
}

/// Whether the joint has any rotation channel.
pub fn has_rotation(joint: &Joint) -> bool {
    joint
        .channels
        .iter()
        .any(|c| matches!(c, Channel::Rotation(_)))
}

/// Whether the joint has any position channel.
pub fn has_position(joint: &Joint) -> bool {
    joint
        .channels
        .iter()
        .any(|c| matches!(c, Channel::Position(_)))
}

/// The joint's rotation channels as an intrinsic Euler sequence whose angles are the channel
/// values in listed order (then zeros for padded axes): `None` without rotation channels.
///
/// # Errors
///
/// More than three rotation channels, or two in a row about one axis.
pub fn euler_sequence(joint: &Joint) -> Result<Option<EulerSeq>, EulerChannelsError> {
    let axes: Vec<Axis> = joint
        .channels
        .iter()
        .filter_map(|c| match c {
            Channel::Rotation(a) => Some(*a),
            Channel::Position(_) => None,
        })
        .collect();
    if axes.is_empty() {
        return Ok(None);
    }
    if axes.len() > 3 {
        return Err(EulerChannelsError::TooMany {
            joint: joint.name.clone(),
            count: axes.len(),
        });
    }
    if let Some(w) = axes.windows(2).find(|w| w[0] == w[1]) {
        return Err(EulerChannelsError::Repeated {
            joint: joint.name.clone(),
            axis: w[0],
        });
    }
    let mut seq = axes.clone();
    while seq.len() < 3 {
        // The first axis not yet used: the padding turns by zero, so any valid choice is exact.
        let next = [Axis::X, Axis::Y, Axis::Z]
            .into_iter()
            .find(|a| !seq.contains(a))
            .unwrap_or(Axis::X);
        seq.push(next);
    }
    Ok(Some(EulerSeq {
        axes: [seq[0], seq[1], seq[2]],
        intrinsic: true,
    }))
}

/// The joint's rotation channel values (degrees) in listed order, padded with zeros to three:
/// the angles of [`euler_sequence`]. Extra channels beyond three are ignored (the sequence
/// refuses them).
pub fn euler_deg(joint: &Joint, values: &[f64]) -> [f64; 3] {
    let mut out = [0.0; 3];
    let rot = joint
        .channels
        .iter()
        .zip(values)
        .filter(|(c, _)| matches!(c, Channel::Rotation(_)))
        .map(|(_, v)| *v);
    for (o, v) in out.iter_mut().zip(rot) {
        *o = v;
    }
    out
}
