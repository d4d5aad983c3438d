//! Cameras: perspective and orthographic projections, with optional thin-lens depth of field.
//!
//! Camera space is right-handed, Y up, looking down −Z (as glTF). A camera maps a point on the
//! image plane, in normalized device coordinates (`x` right and `y` up, both in `[−1, 1]` across
//! the image) plus a lens sample, to a world-space ray.

use glam::{Affine3A, Mat3A, Vec2, Vec3, Vec3A};
use thiserror::Error;

use crate::geometry::ray::Ray;

/// Why a camera could not be set up.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CameraError {
    #[error("the camera position, target and up vector must be finite")]
    NonFinite,
    #[error("the camera looks at its own position")]
    ZeroViewDirection,
    #[error("the up vector is parallel to the view direction")]
    UpParallelToView,
    #[error("the field of view must be between 0 and 180 degrees, found {0}")]
    BadFieldOfView(f32),
    #[error("the orthographic view height must be positive, found {0}")]
    BadHeight(f32),
    #[error("the aperture must be finite and non-negative and the focus distance positive")]
    BadLens,
}

/// How camera space projects onto the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// A pinhole (or thin lens) with this vertical field of view, in degrees.
    Perspective { fov_y_deg: f32 },
    /// Parallel rays; the image spans this many world units vertically.
    Orthographic { height: f32 },
}

/// A camera placed in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    world_from_camera: Affine3A,
    projection: Projection,
    /// Width over height of the image.
    aspect: f32,
    /// Half the image-plane extent at distance 1 (perspective) or in world units (orthographic).
    half_height: f32,
    /// Radius of the thin lens (0: a pinhole).
    lens_radius: f32,
    focus_distance: f32,
}

impl Camera {
    /// A camera at `position` looking at `target`, with `up` keeping the horizon level, for an
    /// image of the given aspect ratio (width / height).
    pub fn look_at(
        position: Vec3,
        target: Vec3,
        up: Vec3,
        projection: Projection,
        aspect: f32,
    ) -> Result<Self, CameraError> {
        if !(position.is_finite() && target.is_finite() && up.is_finite() && aspect.is_finite()) {
            return Err(CameraError::NonFinite);
        }
        let forward = target - position;
        if forward.length_squared() == 0.0 {
            return Err(CameraError::ZeroViewDirection);
        }
        let back = (-forward).normalize();
        let right = up.cross(back);
        if right.length_squared() < 1e-12 * up.length_squared().max(f32::MIN_POSITIVE) {
            return Err(CameraError::UpParallelToView);
        }
        let right = right.normalize();
        let true_up = back.cross(right);
        let world_from_camera =
            Affine3A::from_mat3_translation(glam::Mat3::from_cols(right, true_up, back), position);
        let half_height = match projection {
            Projection::Perspective { fov_y_deg } => {
                if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) {
                    return Err(CameraError::BadFieldOfView(fov_y_deg));
                }
                (0.5 * fov_y_deg.to_radians()).tan()
            }
            Projection::Orthographic { height } => {
                if !(height > 0.0 && height.is_finite()) {
                    return Err(CameraError::BadHeight(height));
                }
                0.5 * height
            }
        };
        Ok(Self {
            world_from_camera,
            projection,
            aspect: if aspect > 0.0 { aspect } else { 1.0 },
            half_height,
            lens_radius: 0.0,
            focus_distance: forward.length(),
        })
    }

    /// Thin-lens depth of field: a lens of `aperture` radius (world units) focused at
    /// `focus_distance` along the view direction. `aperture = 0` is a pinhole.
    pub fn with_lens(mut self, aperture: f32, focus_distance: f32) -> Result<Self, CameraError> {
        if !(aperture >= 0.0
            && aperture.is_finite()
            && focus_distance > 0.0
            && focus_distance.is_finite())
        {
            return Err(CameraError::BadLens);
        }
        self.lens_radius = aperture;
        self.focus_distance = focus_distance;
        Ok(self)
    }

    pub fn world_from_camera(&self) -> &Affine3A {
        &self.world_from_camera
    }

    /// The same camera (projection, aspect, lens) placed by `world_from_camera`, which must be
    /// rigid (a rotation and a translation), as a camera's motion gives: the camera at one
    /// instant of the shutter interval.
    #[inline]
    pub fn placed_at(&self, world_from_camera: Affine3A) -> Camera {
        Camera {
            world_from_camera,
            ..*self
        }
    }

    pub fn projection(&self) -> Projection {
        self.projection
    }

    pub fn position(&self) -> Vec3A {
        self.world_from_camera.translation
    }

    /// Where a world point appears on the image: normalized device coordinates (`x` right, `y`
    /// up, `[−1, 1]` across the image), the inverse of [`Camera::ray`] for a pinhole. `None`
    /// for a point that is not in front of a perspective camera (at or behind its plane).
    pub fn project(&self, world: Vec3A) -> Option<Vec2> {
        let basis = &self.world_from_camera.matrix3;
        // The basis is orthonormal: its transpose is its inverse.
        let d = world - self.world_from_camera.translation;
        let p = Vec3A::new(
            d.dot(basis.x_axis),
            d.dot(basis.y_axis),
            d.dot(basis.z_axis),
        );
        let (x, y) = match self.projection {
            Projection::Perspective { .. } => {
                if !(p.z < 0.0) {
                    return None;
                }
                (p.x / -p.z, p.y / -p.z)
            }
            Projection::Orthographic { .. } => (p.x, p.y),
        };
        let ndc = Vec2::new(x / (self.half_height * self.aspect), y / self.half_height);
        ndc.is_finite().then_some(ndc)
    }

    /// The world ray through `ndc` (`x` right, `y` up, `[−1, 1]` over the image) with lens
    /// sample `lens ∈ [0, 1)²`. The direction is unit length.
    #[inline]
    pub fn ray(&self, ndc: Vec2, lens: Vec2) -> Ray {
        let x = ndc.x * self.half_height * self.aspect;
        let y = ndc.y * self.half_height;
        let basis: &Mat3A = &self.world_from_camera.matrix3;
        match self.projection {
            Projection::Perspective { .. } => {
                let dir_cam = Vec3A::new(x, y, -1.0);
                if self.lens_radius > 0.0 {
                    // Points on the plane of focus stay sharp: aim from the lens point at the
                    // point the pinhole ray meets at the focus distance.
                    let focus = dir_cam * self.focus_distance;
                    let d = concentric_disk(lens) * self.lens_radius;
                    let origin_cam = Vec3A::new(d.x, d.y, 0.0);
                    let dir = *basis * (focus - origin_cam);
                    Ray::new(
                        self.world_from_camera.transform_point3a(origin_cam),
                        dir.normalize(),
                    )
                } else {
                    Ray::new(
                        self.world_from_camera.translation,
                        (*basis * dir_cam).normalize(),
                    )
                }
            }
            Projection::Orthographic { .. } => {
                let origin_cam = Vec3A::new(x, y, 0.0);
                Ray::new(
                    self.world_from_camera.transform_point3a(origin_cam),
                    -basis.z_axis,
                )
            }
        }
    }
}

/// Shirley & Chiu's (1997) concentric map of the unit square onto the unit disk: area-preserving
/// and continuous, so stratified lens samples stay stratified.
#[inline]
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let o = u * 2.0 - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, std::f32::consts::FRAC_PI_4 * (o.y / o.x))
    } else {
        (
            o.y,
            std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (o.x / o.y),
        )
    };
    Vec2::new(theta.cos(), theta.sin()) * r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_inverts_the_ray_through_a_point() {
        for projection in [
            Projection::Perspective { fov_y_deg: 50.0 },
            Projection::Orthographic { height: 4.0 },
        ] {
            let cam = Camera::look_at(
                Vec3::new(1.0, 2.0, 6.0),
                Vec3::new(0.0, 0.5, 0.0),
                Vec3::Y,
                projection,
                16.0 / 9.0,
            )
            .unwrap();
            for ndc in [Vec2::ZERO, Vec2::new(0.7, -0.4), Vec2::new(-1.0, 1.0)] {
                let ray = cam.ray(ndc, Vec2::splat(0.5));
                let point = ray.origin + ray.dir * 3.5;
                let back = cam.project(point).unwrap();
                assert!(
                    (back - ndc).length() < 1e-5,
                    "{projection:?}: {ndc} -> {back}"
                );
            }
        }
        let cam = Camera::look_at(
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::ZERO,
            Vec3::Y,
            Projection::Perspective { fov_y_deg: 40.0 },
            1.0,
        )
        .unwrap();
        // Behind the camera, or in its plane: nowhere on the image.
        assert_eq!(cam.project(Vec3A::new(0.0, 0.0, 6.0)), None);
        assert_eq!(cam.project(Vec3A::new(1.0, 0.0, 5.0)), None);
    }

    #[test]
    fn looks_down_minus_z_in_camera_space() {
        let cam = Camera::look_at(
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::ZERO,
            Vec3::Y,
            Projection::Perspective { fov_y_deg: 90.0 },
            2.0,
        )
        .unwrap();
        let centre = cam.ray(Vec2::ZERO, Vec2::splat(0.5));
        assert!((centre.dir - Vec3A::new(0.0, 0.0, -1.0)).length() < 1e-6);
        // 90° vertical: the top edge is 45° up; aspect 2 widens x.
        let top = cam.ray(Vec2::new(0.0, 1.0), Vec2::ZERO);
        assert!((top.dir.y - std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-6);
        let right = cam.ray(Vec2::new(1.0, 0.0), Vec2::ZERO);
        assert!((right.dir.x / -right.dir.z - 2.0).abs() < 1e-5);
    }

    #[test]
    fn orthographic_rays_are_parallel_and_span_the_height() {
        let cam = Camera::look_at(
            Vec3::new(0.0, 10.0, 0.0),
            Vec3::ZERO,
            Vec3::Z,
            Projection::Orthographic { height: 4.0 },
            1.0,
        )
        .unwrap();
        let a = cam.ray(Vec2::new(-1.0, 1.0), Vec2::ZERO);
        let b = cam.ray(Vec2::new(1.0, -1.0), Vec2::ZERO);
        assert_eq!(a.dir, b.dir);
        assert!((a.dir - Vec3A::new(0.0, -1.0, 0.0)).length() < 1e-6);
        assert!(((a.origin - b.origin).length() - (32.0f32).sqrt()).abs() < 1e-5);
    }

    #[test]
    fn thin_lens_keeps_the_focus_plane_sharp() {
        let cam = Camera::look_at(
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::Y,
            Projection::Perspective { fov_y_deg: 40.0 },
            1.5,
        )
        .unwrap()
        .with_lens(0.2, 3.0)
        .unwrap();
        let ndc = Vec2::new(0.3, -0.2);
        let pinhole = cam.with_lens(0.0, 3.0).unwrap().ray(ndc, Vec2::ZERO);
        let target = pinhole.at(3.0 / -pinhole.dir.z);
        for lens in [Vec2::new(0.1, 0.9), Vec2::new(0.8, 0.2), Vec2::splat(0.5)] {
            let r = cam.ray(ndc, lens);
            let t = (target.z - r.origin.z) / r.dir.z;
            assert!((r.at(t) - target).length() < 1e-4);
        }
    }

    #[test]
    fn bad_setups_are_errors() {
        let p = Projection::Perspective { fov_y_deg: 40.0 };
        assert_eq!(
            Camera::look_at(Vec3::ONE, Vec3::ONE, Vec3::Y, p, 1.0),
            Err(CameraError::ZeroViewDirection)
        );
        assert_eq!(
            Camera::look_at(Vec3::ZERO, Vec3::Y, Vec3::Y, p, 1.0),
            Err(CameraError::UpParallelToView)
        );
        assert_eq!(
            Camera::look_at(
                Vec3::ZERO,
                Vec3::X,
                Vec3::Y,
                Projection::Perspective { fov_y_deg: 180.0 },
                1.0
            ),
            Err(CameraError::BadFieldOfView(180.0))
        );
        assert!(
            Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Y, p, 1.0)
                .unwrap()
                .with_lens(-1.0, 1.0)
                .is_err()
        );
    }

    #[test]
    fn concentric_disk_stays_inside() {
        for i in 0..=10 {
            for j in 0..=10 {
                let d = concentric_disk(Vec2::new(i as f32 / 10.0, j as f32 / 10.0));
                assert!(d.length() <= 1.0 + 1e-6);
            }
        }
    }
}
