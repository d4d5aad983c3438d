//! Lights and how a surface point sees them (radiometry: ARCHITECTURE.md, Conventions): a point light of intensity
//! `I` gives irradiance `I cos θ / r²`, a directional light `E cos θ`, and a spherical area light
//! of radius `R` and intensity `I` (radiance `I / (π R²)`, so that from afar it is the point light
//! of the same intensity) casts soft shadows, sampled by uniform cone sampling of its visible cap.

use glam::{Vec2, Vec3, Vec3A};
use thiserror::Error;

/// Why a light is invalid.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LightError {
    #[error("the light's {0} must be finite")]
    NonFinite(&'static str),
    #[error("the light's intensity must be non-negative")]
    Negative,
    #[error("a directional light needs a non-zero direction")]
    ZeroDirection,
    #[error("a sphere light needs a positive radius")]
    BadRadius,
}

/// A light source.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    Point {
        position: Vec3,
        intensity: Vec3,
    },
    /// Light travelling along `direction` (unit) with irradiance `irradiance` on a surface facing it.
    Directional {
        direction: Vec3,
        irradiance: Vec3,
    },
    Sphere {
        center: Vec3,
        radius: f32,
        intensity: Vec3,
    },
}

/// One sample of the light seen from a point: where to aim the shadow ray and what arrives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightSample {
    /// Unit direction from the surface point towards the light.
    pub wi: Vec3A,
    /// Distance to the sampled light point (infinite for directional light).
    pub distance: f32,
    /// Irradiance on a surface facing `wi`, before the `cos θ` of the receiving surface:
    /// `I / r²` for a point, `E` for directional, `L · Ω` (radiance times the cap's solid angle)
    /// for a sphere sample.
    pub irradiance: Vec3,
}

impl Light {
    /// Checks the values; a directional light's direction is normalized.
    pub fn validated(self) -> Result<Self, LightError> {
        match self {
            Light::Point {
                position,
                intensity,
            } => {
                if !position.is_finite() {
                    return Err(LightError::NonFinite("position"));
                }
                check_intensity(intensity)?;
                Ok(self)
            }
            Light::Directional {
                direction,
                irradiance,
            } => {
                if !direction.is_finite() {
                    return Err(LightError::NonFinite("direction"));
                }
                check_intensity(irradiance)?;
                let len = direction.length();
                if len == 0.0 {
                    return Err(LightError::ZeroDirection);
                }
                Ok(Light::Directional {
                    direction: direction / len,
                    irradiance,
                })
            }
            Light::Sphere {
                center,
                radius,
                intensity,
            } => {
                if !center.is_finite() {
                    return Err(LightError::NonFinite("position"));
                }
                if !(radius > 0.0 && radius.is_finite()) {
                    return Err(LightError::BadRadius);
                }
                check_intensity(intensity)?;
                Ok(self)
            }
        }
    }

    /// Whether the light is sampled (soft) rather than a single direction.
    pub fn is_area(&self) -> bool {
        matches!(self, Light::Sphere { .. })
    }

    /// The light as seen from `p`, for sample `u ∈ [0, 1)²` (used by area lights only). `None`
    /// when `p` is inside a sphere light.
    #[inline]
    pub fn sample(&self, p: Vec3A, u: Vec2) -> Option<LightSample> {
        match *self {
            Light::Point {
                position,
                intensity,
            } => {
                let d = Vec3A::from(position) - p;
                let r2 = d.length_squared();
                if r2 == 0.0 {
                    return None;
                }
                let r = r2.sqrt();
                Some(LightSample {
                    wi: d / r,
                    distance: r,
                    irradiance: intensity / r2,
                })
            }
            Light::Directional {
                direction,
                irradiance,
            } => Some(LightSample {
                wi: -Vec3A::from(direction),
                distance: f32::INFINITY,
                irradiance,
            }),
            Light::Sphere {
                center,
                radius,
                intensity,
            } => {
                let to_center = Vec3A::from(center) - p;
                let d2 = to_center.length_squared();
                let r2 = radius * radius;
                if d2 <= r2 {
                    return None;
                }
                let d = d2.sqrt();
                let axis = to_center / d;
                // Uniform in the cone of half-angle θmax (cos θmax = sqrt(1 − R²/d²)).
                let cos_max = (1.0 - r2 / d2).max(0.0).sqrt();
                let cos_t = 1.0 - u.x * (1.0 - cos_max);
                let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
                let phi = std::f32::consts::TAU * u.y;
                let (t1, t2) = orthonormal_basis(axis);
                let wi = (t1 * (sin_t * phi.cos()) + t2 * (sin_t * phi.sin()) + axis * cos_t)
                    .normalize();
                // Distance to the sphere along wi (near root).
                let b = wi.dot(to_center);
                let c = d2 - r2;
                let disc = (b * b - c).max(0.0);
                let distance = (b - disc.sqrt()).max(0.0);
                let solid_angle = std::f32::consts::TAU * (1.0 - cos_max);
                let radiance = intensity / (std::f32::consts::PI * r2);
                Some(LightSample {
                    wi,
                    distance,
                    irradiance: radiance * solid_angle,
                })
            }
        }
    }
}

fn check_intensity(v: Vec3) -> Result<(), LightError> {
    if !v.is_finite() {
        return Err(LightError::NonFinite("intensity"));
    }
    if v.min_element() < 0.0 {
        return Err(LightError::Negative);
    }
    Ok(())
}

/// Two unit vectors completing `n` (unit) to a right-handed orthonormal basis (Duff et al. 2017).
#[inline]
pub fn orthonormal_basis(n: Vec3A) -> (Vec3A, Vec3A) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3A::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3A::new(b, sign + n.y * n.y * a, -n.y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_light_falls_off_with_the_square() {
        let l = Light::Point {
            position: Vec3::new(0.0, 2.0, 0.0),
            intensity: Vec3::splat(8.0),
        };
        let s = l.sample(Vec3A::ZERO, Vec2::ZERO).unwrap();
        assert_eq!(s.wi, Vec3A::Y);
        assert_eq!(s.distance, 2.0);
        assert_eq!(s.irradiance, Vec3::splat(2.0));
    }

    #[test]
    fn sphere_light_from_afar_is_the_point_light() {
        let sphere = Light::Sphere {
            center: Vec3::new(0.0, 50.0, 0.0),
            radius: 0.5,
            intensity: Vec3::splat(100.0),
        };
        let point = Light::Point {
            position: Vec3::new(0.0, 50.0, 0.0),
            intensity: Vec3::splat(100.0),
        };
        let p = point.sample(Vec3A::ZERO, Vec2::ZERO).unwrap();
        // The mean of cos-weighted samples equals the point light's irradiance.
        let n = 64;
        let mut e = 0.0;
        for i in 0..n {
            for j in 0..n {
                let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let s = sphere.sample(Vec3A::ZERO, u).unwrap();
                assert!(s.distance > 49.0 && s.distance < 50.0);
                e += s.irradiance.x * s.wi.y;
            }
        }
        e /= (n * n) as f32;
        assert!(
            (e - p.irradiance.x).abs() < 1e-3 * p.irradiance.x,
            "{e} vs {}",
            p.irradiance.x
        );
        assert!(
            sphere
                .sample(Vec3A::new(0.0, 50.2, 0.0), Vec2::ZERO)
                .is_none()
        );
    }

    #[test]
    fn validation() {
        assert!(
            Light::Directional {
                direction: Vec3::ZERO,
                irradiance: Vec3::ONE
            }
            .validated()
            .is_err()
        );
        assert!(
            Light::Point {
                position: Vec3::ZERO,
                intensity: Vec3::splat(-1.0)
            }
            .validated()
            .is_err()
        );
        assert!(
            Light::Sphere {
                center: Vec3::ZERO,
                radius: 0.0,
                intensity: Vec3::ONE
            }
            .validated()
            .is_err()
        );
        let d = Light::Directional {
            direction: Vec3::new(0.0, -2.0, 0.0),
            irradiance: Vec3::ONE,
        }
        .validated()
        .unwrap();
        assert_eq!(
            d,
            Light::Directional {
                direction: Vec3::new(0.0, -1.0, 0.0),
                irradiance: Vec3::ONE
            }
        );
    }

    #[test]
    fn basis_is_orthonormal() {
        for n in [
            Vec3A::Z,
            -Vec3A::Z,
            Vec3A::new(0.3, -0.5, 0.81).normalize(),
            Vec3A::X,
        ] {
            let (a, b) = orthonormal_basis(n);
            assert!(a.dot(b).abs() < 1e-6 && a.dot(n).abs() < 1e-6 && b.dot(n).abs() < 1e-6);
            assert!((a.length() - 1.0).abs() < 1e-6 && (b.length() - 1.0).abs() < 1e-6);
        }
    }
}
