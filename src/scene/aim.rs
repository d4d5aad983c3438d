//! Aim constraints (the lecture's "no notion of favoured direction, e.g. up for a camera"): the
//! rotation that points an object's −Z axis (the way a camera looks) along a direction while its
//! +Y axis leans towards a favoured up vector, so the horizon stays level.
//!
//! The aim is the camera's `look_at` construction: `back = −forward`, `right = up × back`,
//! `true_up = back × right`, the rotation's columns `(right, true_up, back)`. It is defined in
//! world space: an aimed object keeps its parent's placement of its origin but not the parent's
//! turning, which is what a camera or an aeroplane following a path wants.

use glam::{DMat3, DQuat, DVec3};

/// Below this squared length a direction counts as zero.
const TINY: f64 = 1e-24;

/// The rotation whose −Z axis points along `forward` and whose +Y axis is as close to `up` as
/// that allows (`R · (−Z) = forward / |forward|`, `R · Y` in the plane of `forward` and `up`,
/// on `up`'s side).
///
/// Degenerate cases, deterministic so that frames never depend on each other: a zero `forward`
/// gives the identity; an `up` parallel to `forward` (looking straight up or down) is replaced
/// by the world axis least aligned with `forward` (−Z when looking along ±Y, so that a camera
/// looking down has the image's top towards −Z).
pub fn aim_rotation(forward: DVec3, up: DVec3) -> DQuat {
    if forward.length_squared() < TINY {
        return DQuat::IDENTITY;
    }
    let back = -forward.normalize();
    let mut right = up.cross(back);
    if right.length_squared() < 1e-18 * up.length_squared().max(f64::MIN_POSITIVE) {
        let fallback = if back.y.abs() >= back.x.abs().max(back.z.abs()) {
            DVec3::NEG_Z * back.y.signum()
        } else {
            DVec3::Y
        };
        right = fallback.cross(back);
    }
    let right = right.normalize();
    let true_up = back.cross(right);
    DQuat::from_mat3(&DMat3::from_cols(right, true_up, back)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn looks_down_minus_z_with_y_up() {
        let q = aim_rotation(DVec3::new(0.0, 0.0, -3.0), DVec3::Y);
        assert!(q.abs_diff_eq(DQuat::IDENTITY, 1e-15) || q.abs_diff_eq(-DQuat::IDENTITY, 1e-15));
    }

    #[test]
    fn forward_is_met_and_the_horizon_stays_level() {
        for f in [
            DVec3::new(1.0, 0.3, 0.0),
            DVec3::new(-2.0, -1.0, 5.0),
            DVec3::new(0.1, 0.0, 0.2),
        ] {
            let q = aim_rotation(f, DVec3::Y);
            assert!(close(q * DVec3::NEG_Z, f.normalize()), "{f}");
            // Level: the object's x axis stays horizontal, its y axis leans up.
            assert!((q * DVec3::X).y.abs() < 1e-12);
            assert!((q * DVec3::Y).y > 0.0);
        }
    }

    #[test]
    fn straight_up_and_down_do_not_fail() {
        for f in [DVec3::Y, DVec3::NEG_Y, DVec3::new(0.0, -5.0, 0.0)] {
            let q = aim_rotation(f, DVec3::Y);
            assert!(q.is_finite());
            assert!(close(q * DVec3::NEG_Z, f.normalize()));
        }
        assert_eq!(aim_rotation(DVec3::ZERO, DVec3::Y), DQuat::IDENTITY);
    }
}
