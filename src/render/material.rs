//! Materials: what a surface does with light. A Lambert diffuse lobe (`albedo / π`), a
//! Blinn-Phong highlight, a tinted mirror, glass (refraction with Fresnel and total internal
//! reflection), emission; and procedural patterns (checker, stripes, grid) that vary the albedo in
//! object or world space, to floor a scene or make an object's rotation visible.

use glam::{Vec2, Vec3, Vec3A};
use thiserror::Error;

use super::pattern_filter::{PatternExtent, box_square_wave3};

/// Where a pattern is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PatternSpace {
    /// Moves with the object: shows its rotation.
    #[default]
    Object,
    /// Fixed in the world: a floor.
    World,
}

/// A procedural variation of the albedo. `scale` is the size of one cell in that space's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pattern {
    None,
    /// Alternating cells of `albedo` and `other` in 3D (a checkerboard on every surface).
    Checker {
        scale: f32,
        other: Vec3,
        space: PatternSpace,
    },
    /// Bands of `other` across the `axis` (0 = x, 1 = y, 2 = z), `scale` wide.
    Stripes {
        scale: f32,
        other: Vec3,
        axis: u8,
        space: PatternSpace,
    },
    /// Lines of `other`, `width` (fraction of a cell) thick, on the surface's uv grid every
    /// `scale` in u and v.
    Grid {
        scale: f32,
        width: f32,
        other: Vec3,
    },
}

/// Why a material is invalid.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MaterialError {
    #[error("{0} must be finite and non-negative")]
    Negative(&'static str),
    #[error("{0} must be between 0 and 1")]
    NotAFraction(&'static str),
    #[error("the index of refraction must be at least 1, found {0}")]
    BadIor(f32),
    #[error("the pattern scale must be positive")]
    BadScale,
}

/// A surface's response. Weights: the mirror lobe reflects `mirror · tint`, glass transmits the
/// fraction `transmission` (split by Fresnel between reflection and refraction); the diffuse and
/// specular lobes are scaled by `1 − mirror − transmission` (clamped at 0), so that no surface
/// returns more light than it receives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub albedo: Vec3,
    pub pattern: Pattern,
    /// Blinn-Phong highlight strength (energy-normalized lobe).
    pub specular: f32,
    pub shininess: f32,
    pub mirror: f32,
    pub mirror_tint: Vec3,
    pub transmission: f32,
    pub ior: f32,
    pub emission: Vec3,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            albedo: Vec3::splat(0.8),
            pattern: Pattern::None,
            specular: 0.0,
            shininess: 32.0,
            mirror: 0.0,
            mirror_tint: Vec3::ONE,
            transmission: 0.0,
            ior: 1.5,
            emission: Vec3::ZERO,
        }
    }
}

fn non_negative(v: Vec3) -> bool {
    v.is_finite() && v.min_element() >= 0.0
}

impl Material {
    /// A Lambert surface of this albedo.
    pub fn diffuse(albedo: Vec3) -> Self {
        Self {
            albedo,
            ..Self::default()
        }
    }

    /// Checks the ranges: colours finite and non-negative, fractions in `[0, 1]`, ior ≥ 1.
    pub fn validate(&self) -> Result<(), MaterialError> {
        if !non_negative(self.albedo) {
            return Err(MaterialError::Negative("albedo"));
        }
        if !non_negative(self.emission) {
            return Err(MaterialError::Negative("emission"));
        }
        if !non_negative(self.mirror_tint) {
            return Err(MaterialError::Negative("mirror tint"));
        }
        for (name, v) in [("specular", self.specular), ("shininess", self.shininess)] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(MaterialError::Negative(name));
            }
        }
        for (name, v) in [("mirror", self.mirror), ("transmission", self.transmission)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(MaterialError::NotAFraction(name));
            }
        }
        if !(self.ior >= 1.0 && self.ior.is_finite()) {
            return Err(MaterialError::BadIor(self.ior));
        }
        match self.pattern {
            Pattern::Checker { scale, other, .. }
            | Pattern::Stripes { scale, other, .. }
            | Pattern::Grid { scale, other, .. } => {
                if !(scale > 0.0 && scale.is_finite()) {
                    return Err(MaterialError::BadScale);
                }
                if !non_negative(other) {
                    return Err(MaterialError::Negative("pattern colour"));
                }
            }
            Pattern::None => {}
        }
        Ok(())
    }

    /// Whether the albedo varies over the surface (a pattern), so that filtering it over a
    /// pixel's footprint matters.
    #[inline]
    pub fn has_pattern(&self) -> bool {
        !matches!(self.pattern, Pattern::None)
    }

    /// The weight of the diffuse and specular lobes.
    #[inline]
    pub fn surface_weight(&self) -> f32 {
        (1.0 - self.mirror - self.transmission).max(0.0)
    }

    /// The albedo at a surface point (object and world position, surface uv), its pattern
    /// averaged over the box of half-extents `extent` around the point (`pattern_filter.rs`);
    /// [`PatternExtent::POINT`] gives the pattern's value at the point.
    #[inline]
    pub fn albedo_at(&self, object: Vec3A, world: Vec3A, uv: Vec2, extent: &PatternExtent) -> Vec3 {
        let pick = |space: PatternSpace| match space {
            PatternSpace::Object => (object, extent.object),
            PatternSpace::World => (world, extent.world),
        };
        // The mix of the albedo and the other colour for a mean square wave `s` in [−1, 1]
        // (+1: all albedo), exact at ±1.
        let mix = |s: f32, other: Vec3| {
            if s == 1.0 {
                self.albedo
            } else if s == -1.0 {
                other
            } else {
                self.albedo * (0.5 + 0.5 * s) + other * (0.5 - 0.5 * s)
            }
        };
        match self.pattern {
            Pattern::None => self.albedo,
            Pattern::Checker {
                scale,
                other,
                space,
            } => {
                let (p, h) = pick(space);
                // A small bias keeps faces lying exactly on a cell boundary (a floor at y = 0)
                // on one side instead of speckled.
                let c = p / scale + Vec3A::splat(1e-4);
                let h = h / scale;
                let m = box_square_wave3(c, h);
                let s = m.x * m.y * m.z;
                mix(s, other)
            }
            Pattern::Stripes {
                scale,
                other,
                axis,
                space,
            } => {
                let (p, h) = pick(space);
                let i = usize::from(axis.min(2));
                mix(box_square_wave3(p / scale, h / scale)[i], other)
            }
            Pattern::Grid {
                scale,
                width,
                other,
            } => {
                let f = (uv / scale).fract_gl();
                let half = 0.5 * width;
                let near = |x: f32| x < half || x > 1.0 - half;
                if near(f.x) || near(f.y) {
                    other
                } else {
                    self.albedo
                }
            }
        }
    }
}

/// Mirror reflection of direction `d` about unit normal `n`.
#[inline]
pub fn reflect(d: Vec3A, n: Vec3A) -> Vec3A {
    d - n * (2.0 * d.dot(n))
}

/// Refraction of unit direction `d` through a surface with unit normal `n` facing the incoming
/// side, with `eta = n_incident / n_transmitted`; `None` on total internal reflection.
#[inline]
pub fn refract(d: Vec3A, n: Vec3A, eta: f32) -> Option<Vec3A> {
    let cos_i = -d.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t > 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(d * eta + n * (eta * cos_i - cos_t))
}

/// The exact Fresnel reflectance of unpolarized light at a dielectric interface: incidence cosine
/// `cos_i` (positive) on the side with index ratio `eta = n_incident / n_transmitted`. 1 on total
/// internal reflection.
#[inline]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (rs * rs + rp * rp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snell_and_fresnel() {
        // 30° incidence from air into glass: sin t = sin 30° / 1.5.
        let n = Vec3A::Y;
        let d = Vec3A::new(0.5, -(0.75f32).sqrt(), 0.0);
        let t = refract(d, n, 1.0 / 1.5).unwrap();
        assert!((t.length() - 1.0).abs() < 1e-6);
        assert!((t.x - 0.5 / 1.5).abs() < 1e-6);
        // Total internal reflection from inside at a grazing angle.
        let grazing = Vec3A::new(0.9, -(1.0f32 - 0.81).sqrt(), 0.0);
        assert!(refract(grazing, n, 1.5).is_none());
        assert_eq!(fresnel_dielectric(0.1, 1.5), 1.0);
        // Normal incidence: ((n1 - n2) / (n1 + n2))² = 0.04 for glass.
        assert!((fresnel_dielectric(1.0, 1.0 / 1.5) - 0.04).abs() < 1e-6);
        assert!((reflect(d, n) - Vec3A::new(0.5, (0.75f32).sqrt(), 0.0)).length() < 1e-6);
    }

    #[test]
    fn checker_alternates_and_validation_catches_bad_values() {
        let m = Material {
            pattern: Pattern::Checker {
                scale: 1.0,
                other: Vec3::ZERO,
                space: PatternSpace::World,
            },
            ..Material::diffuse(Vec3::ONE)
        };
        let a = m.albedo_at(
            Vec3A::ZERO,
            Vec3A::new(0.5, 0.0, 0.5),
            Vec2::ZERO,
            &PatternExtent::POINT,
        );
        let b = m.albedo_at(
            Vec3A::ZERO,
            Vec3A::new(1.5, 0.0, 0.5),
            Vec2::ZERO,
            &PatternExtent::POINT,
        );
        assert_ne!(a, b);
        assert!(m.validate().is_ok());
        assert!(Material { ior: 0.5, ..m }.validate().is_err());
        assert!(Material { mirror: 1.5, ..m }.validate().is_err());
        assert!(
            Material {
                albedo: Vec3::splat(f32::NAN),
                ..m
            }
            .validate()
            .is_err()
        );
    }
}
