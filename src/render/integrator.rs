//! The Whitted-style integrator (Whitted 1980): at each hit, direct light from every light with a
//! shadow ray, a Blinn-Phong highlight, optional ambient occlusion (traced, and the hit shape's
//! own estimate, which the Julia set takes from its distance estimate), and recursive mirror
//! reflection and Fresnel-weighted refraction up to a maximum depth. Radiometry as DESIGN §3:
//! Lambert is `albedo / π`, so a point light of intensity `I` makes outgoing radiance
//! `albedo / π · I cos θ / r²`.
//!
//! Shadow and secondary rays leave the surface from a point pushed off along the normal by an
//! epsilon scaled to the point's magnitude (float error grows with it), on the side the ray
//! leaves to: no acne, no visible gap.

use glam::{Vec2, Vec3, Vec3A};

use super::differential::{Footprint, RayDifferential};
use super::dims;
use super::frame::{Frame, RenderSettings};
use super::light::{LightSample, orthonormal_basis};
use super::material::{Material, fresnel_dielectric, reflect, refract};
use super::pattern_filter::PatternExtent;
use super::sampler::SampleKey;
use crate::geometry::accel::{Accel, Hit, PACKET};
use crate::geometry::intersect::{Cost, Intersect};
use crate::geometry::julia::Query;
use crate::geometry::ray::Ray;

/// Relative size of the offset of secondary ray origins.
const OFFSET_SCALE: f32 = 2e-4;

/// The origin of a ray leaving `p` to the side of `n` (unit): `p + n ε (1 + |p|∞)`.
#[inline]
pub fn offset_origin(p: Vec3A, n: Vec3A) -> Vec3A {
    p + n * (OFFSET_SCALE * (1.0 + p.abs().max_element()))
}

/// Counts of rays traced, by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RayCounts {
    pub primary: u64,
    pub shadow: u64,
    pub secondary: u64,
}

impl RayCounts {
    pub fn total(&self) -> u64 {
        self.primary + self.shadow + self.secondary
    }

    pub fn add(&mut self, o: &RayCounts) {
        self.primary += o.primary;
        self.shadow += o.shadow;
        self.secondary += o.secondary;
    }
}

/// What the first hit of a primary ray was, for the debug outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstHit {
    pub normal: Vec3A,
    pub depth: f32,
    pub albedo: Vec3,
    pub instance: u32,
}

/// Everything a ray needs to know about the frame.
pub struct Integrator<'a> {
    pub accel: &'a Accel<'a>,
    pub frame: &'a Frame,
    pub settings: &'a RenderSettings,
}

/// One camera sample's path: where its random numbers come from (the pixel's key and the
/// sample's index; [`dims`] says which dimension each decision reads) and the counters its rays
/// add to. The renderer makes one per sample; every bounce of the path shares it.
pub struct PathState<'a> {
    pub key: &'a SampleKey,
    pub sample: u32,
    /// The sample's instant as a fraction of the shutter interval (`[0, 1)`; 0 with the
    /// shutter closed): every ray of the path sees moving instances there.
    pub time: f32,
    /// Intersection work, summed over the pixel's samples (the cost AOV).
    pub cost: &'a mut Cost,
    /// Rays traced, by kind.
    pub counts: &'a mut RayCounts,
}

/// The surface a ray hit: the hit, the world point, its material and albedo there, and the
/// ray's footprint there when it carries a differential.
struct Surface<'a> {
    hit: &'a Hit,
    p: Vec3A,
    material: &'a Material,
    albedo: Vec3,
    footprint: Option<Footprint>,
}

impl Integrator<'_> {
    /// The hit shape's own estimate of how open its surface is at the hit (the Julia set's
    /// distance-estimated occlusion; 1 for every other shape), asked in object space with the
    /// outward normal: the world normal goes back through the transpose of the linear part
    /// (the inverse of the inverse transpose that took it to world space).
    #[inline]
    fn shape_occlusion(&self, hit: &Hit, time: f32) -> f32 {
        let Some(shape) = self.accel.shape_of(hit.instance) else {
            return 1.0;
        };
        let inst = &self.frame.instances[hit.instance as usize];
        if inst.motion().is_some() {
            return self.moving_shape_occlusion(hit, time);
        }
        let normal =
            (inst.world_from_object().matrix3.transpose() * hit.normal).normalize_or_zero();
        shape.ambient_occlusion(hit.object_point, normal)
    }

    /// [`Self::shape_occlusion`] of a moving instance, placed at `time`: out of line.
    #[inline(never)]
    fn moving_shape_occlusion(&self, hit: &Hit, time: f32) -> f32 {
        let (Some(shape), Some(inst)) = (
            self.accel.shape_of(hit.instance),
            self.accel.instance_at(hit.instance, time),
        ) else {
            return 1.0;
        };
        let normal =
            (inst.world_from_object().matrix3.transpose() * hit.normal).normalize_or_zero();
        shape.ambient_occlusion(hit.object_point, normal)
    }

    /// Radiance along a primary ray with its differential (`None`: patterns are point-sampled);
    /// `first` receives the first hit (for the AOVs), `None` when nothing was hit (alpha).
    #[inline]
    pub fn primary(
        &self,
        ray: &Ray,
        diff: Option<&RayDifferential>,
        path: &mut PathState<'_>,
        first: &mut Option<FirstHit>,
    ) -> Vec3 {
        path.counts.primary += 1;
        self.radiance(ray, diff, 0, path, Some(first))
    }

    fn radiance(
        &self,
        ray: &Ray,
        diff: Option<&RayDifferential>,
        depth: u32,
        path: &mut PathState<'_>,
        first: Option<&mut Option<FirstHit>>,
    ) -> Vec3 {
        let hit = self
            .accel
            .closest_hit_at(ray, 0.0, f32::INFINITY, path.time, path.cost);
        self.radiance_of(ray, diff, hit.as_ref(), depth, path, first, None)
    }

    /// Radiance along `ray` given its closest hit; `blocked` holds the shadow rays' answers of
    /// the hit's lights when a packet has traced them already (bit `i` for light `i < 64`).
    #[allow(clippy::too_many_arguments)]
    fn radiance_of(
        &self,
        ray: &Ray,
        diff: Option<&RayDifferential>,
        hit: Option<&Hit>,
        depth: u32,
        path: &mut PathState<'_>,
        first: Option<&mut Option<FirstHit>>,
        blocked: Option<u64>,
    ) -> Vec3 {
        let Some(hit) = hit else {
            return self.frame.background;
        };
        let surface = self.surface(ray, hit, diff);
        if let Some(first) = first {
            *first = Some(FirstHit {
                normal: hit.normal,
                depth: hit.t * ray.dir.length(),
                albedo: surface.albedo,
                instance: hit.instance,
            });
        }
        self.shade(ray, diff, &surface, depth, path, blocked)
    }

    /// The hit's world point, material, footprint (from the ray's differential) and albedo,
    /// the albedo's pattern averaged over the footprint's box.
    #[inline]
    fn surface<'h>(
        &'h self,
        ray: &Ray,
        hit: &'h Hit,
        diff: Option<&RayDifferential>,
    ) -> Surface<'h> {
        let inst = &self.frame.instances[hit.instance as usize];
        let material = &self.frame.materials[inst.material as usize];
        let p = ray.at(hit.t);
        let footprint = diff.and_then(|d| d.footprint(p, hit.normal));
        let extent = match &footprint {
            Some(f) => {
                let to_object = &inst.object_from_world().matrix3;
                let object = Footprint {
                    dp_dx: *to_object * f.dp_dx,
                    dp_dy: *to_object * f.dp_dy,
                };
                PatternExtent {
                    object: object.half_extent(),
                    world: f.half_extent(),
                }
            }
            None => PatternExtent::POINT,
        };
        let albedo = material.albedo_at(hit.object_point, p, hit.uv, &extent);
        Surface {
            hit,
            p,
            material,
            albedo,
            footprint,
        }
    }

    /// The side of the surface a ray along `d` (unit) arrives on.
    #[inline]
    fn facing(n: Vec3A, d: Vec3A) -> Vec3A {
        if n.dot(d) > 0.0 { -n } else { n }
    }

    /// The shadow ray from the surface point `p` (leaving from `origin`, on the `facing` side)
    /// towards light `li`, with its `t_max`, the light's sample and `cos θ`; `None` when the
    /// light cannot reach the point (no sample, or from behind) and no ray is traced.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn shadow_ray(
        &self,
        key: &SampleKey,
        sample: u32,
        depth: u32,
        li: usize,
        p: Vec3A,
        origin: Vec3A,
        facing: Vec3A,
    ) -> Option<(Ray, f32, LightSample, f32)> {
        let light = &self.frame.lights[li];
        let u = if light.is_area() {
            key.uniform2(sample, dims::light(depth, li as u32))
        } else {
            Vec2::ZERO
        };
        let s = light.sample(p, u)?;
        let cos = facing.dot(s.wi);
        if cos <= 0.0 {
            return None;
        }
        let t_max = if s.distance.is_finite() {
            s.distance * (1.0 - 1e-4)
        } else {
            f32::INFINITY
        };
        Some((Ray::new(origin, s.wi), t_max, s, cos))
    }

    /// Radiance along up to [`PACKET`] primary rays at once (`None` rays are idle lanes, left
    /// black): their closest hits and their shadow rays towards every light are traced as
    /// packets ([`Accel::closest_hit_packet`], [`Accel::occluded_packet`]), the rest of each
    /// path (shading, ambient occlusion rays, reflection and refraction) one ray at a time.
    /// Lane for lane the same radiance, first hit, counts and random numbers as [`Self::primary`]
    /// (only the cost's node and primitive counts may differ).
    pub fn primary_packet(
        &self,
        rays: &[Option<Ray>; PACKET],
        diffs: &[Option<RayDifferential>; PACKET],
        paths: &mut [PathState<'_>; PACKET],
        first: &mut [Option<FirstHit>; PACKET],
    ) -> [Vec3; PACKET] {
        let mut costs = [Cost::default(); PACKET];
        let hits = self.accel.closest_hit_packet(rays, &mut costs);
        // The shadow rays of the hits, light by light (bit i of a lane for light i < 64).
        let mut blocked = [0u64; PACKET];
        let lights = self.frame.lights.len();
        let lights = if lights <= 64 { lights } else { 0 };
        for li in 0..lights {
            let mut queries: [Query; PACKET] = [None; PACKET];
            for l in 0..PACKET {
                let (Some(ray), Some(hit)) = (&rays[l], &hits[l]) else {
                    continue;
                };
                let surface = self.surface(ray, hit, None);
                if !(surface.material.surface_weight() > 0.0) {
                    continue;
                }
                let facing = Self::facing(hit.normal, ray.dir.normalize());
                let origin = offset_origin(surface.p, facing);
                let key = paths[l].key;
                queries[l] = self
                    .shadow_ray(key, paths[l].sample, 0, li, surface.p, origin, facing)
                    .map(|(shadow, t_max, ..)| (shadow, 0.0, t_max));
            }
            if queries.iter().all(Option::is_none) {
                continue;
            }
            let answers = self.accel.occluded_packet(&queries, &mut costs);
            for l in 0..PACKET {
                blocked[l] |= u64::from(answers[l]) << li;
            }
        }
        std::array::from_fn(|l| {
            let Some(ray) = &rays[l] else {
                return Vec3::ZERO;
            };
            let path = &mut paths[l];
            *path.cost += costs[l];
            path.counts.primary += 1;
            let known = (self.frame.lights.len() <= 64).then_some(blocked[l]);
            let diff = diffs[l].as_ref();
            self.radiance_of(
                ray,
                diff,
                hits[l].as_ref(),
                0,
                path,
                Some(&mut first[l]),
                known,
            )
        })
    }

    fn shade(
        &self,
        ray: &Ray,
        diff: Option<&RayDifferential>,
        surface: &Surface<'_>,
        depth: u32,
        path: &mut PathState<'_>,
        blocked: Option<u64>,
    ) -> Vec3 {
        let Surface {
            hit,
            p,
            material,
            albedo,
            footprint,
        } = *surface;
        let key = path.key;
        let sample = path.sample;
        let d = ray.dir.normalize();
        let n = hit.normal;
        // The side of the surface the ray arrives on.
        let facing = Self::facing(n, d);
        let mut color = material.emission;

        let weight = material.surface_weight();
        if weight > 0.0 {
            let origin = offset_origin(p, facing);
            let mut direct = Vec3::ZERO;
            for li in 0..self.frame.lights.len() {
                let Some((shadow, t_max, s, cos)) =
                    self.shadow_ray(key, sample, depth, li, p, origin, facing)
                else {
                    continue;
                };
                path.counts.shadow += 1;
                let occluded = match blocked {
                    Some(mask) => mask >> li & 1 == 1,
                    None => self
                        .accel
                        .occluded_at(&shadow, 0.0, t_max, path.time, path.cost),
                };
                if occluded {
                    continue;
                }
                let e = s.irradiance * cos;
                direct += albedo * (e * std::f32::consts::FRAC_1_PI);
                if material.specular > 0.0 {
                    let h = (s.wi - d).normalize_or_zero();
                    let n_h = facing.dot(h).max(0.0);
                    let norm = (material.shininess + 8.0) / (8.0 * std::f32::consts::PI);
                    direct += e * (material.specular * norm * n_h.powf(material.shininess));
                }
            }
            let ambient = self.frame.ambient;
            if ambient != Vec3::ZERO {
                let visible = match self.settings.ambient_occlusion {
                    Some(ao) => {
                        let mut open = 0u32;
                        let (t1, t2) = orthonormal_basis(facing);
                        for k in 0..ao.samples {
                            let u = key.uniform2(sample, dims::ambient_occlusion(depth, k));
                            let u = Vec2::new((u.x + k as f32) / ao.samples as f32, u.y);
                            // Cosine-weighted hemisphere (Malley's method).
                            let r = u.x.sqrt();
                            let phi = std::f32::consts::TAU * u.y;
                            let z = (1.0 - u.x).max(0.0).sqrt();
                            let w = t1 * (r * phi.cos()) + t2 * (r * phi.sin()) + facing * z;
                            path.counts.shadow += 1;
                            if !self.accel.occluded_at(
                                &Ray::new(origin, w),
                                0.0,
                                ao.distance,
                                path.time,
                                path.cost,
                            ) {
                                open += 1;
                            }
                        }
                        open as f32 / ao.samples as f32
                    }
                    None => 1.0,
                };
                direct += albedo * ambient * (visible * self.shape_occlusion(hit, path.time));
            }
            color += direct * weight;
        }

        if depth < self.settings.max_depth {
            // The differentials of the reflected and refracted rays, about the facing normal.
            let carried = diff.zip(footprint.as_ref());
            let reflected = carried.map(|(diff, f)| diff.reflected(p, f, facing));
            let mut trace = |origin: Vec3A, dir: Vec3A, diff: Option<&RayDifferential>| {
                path.counts.secondary += 1;
                self.radiance(&Ray::new(origin, dir), diff, depth + 1, path, None)
            };
            if material.mirror > 0.0 {
                let l = trace(
                    offset_origin(p, facing),
                    reflect(d, facing),
                    reflected.as_ref(),
                );
                color += l * material.mirror_tint * material.mirror;
            }
            if material.transmission > 0.0 {
                let entering = n.dot(d) < 0.0;
                let eta = if entering {
                    1.0 / material.ior
                } else {
                    material.ior
                };
                let f = fresnel_dielectric(-d.dot(facing), eta);
                let mut l = trace(
                    offset_origin(p, facing),
                    reflect(d, facing),
                    reflected.as_ref(),
                ) * f;
                if f < 1.0
                    && let Some(t) = refract(d, facing, eta)
                {
                    let refracted =
                        carried.and_then(|(diff, fp)| diff.refracted(p, fp, facing, eta));
                    l += trace(offset_origin(p, -facing), t, refracted.as_ref()) * (1.0 - f);
                }
                color += l * material.transmission;
            }
        }
        color
    }
}

#[cfg(test)]
mod tests {
    use glam::{Affine3A, Quat};

    use super::*;
    use crate::geometry::instance::Instance;
    use crate::geometry::julia::{Julia, JuliaParams, JuliaSlice};
    use crate::geometry::shape::Shape;
    use crate::geometry::shapes::Sphere;
    use crate::render::camera::{Camera, Projection};

    /// Under ambient light alone, a white Lambert surface returns the ambient times the shape's
    /// own occlusion: the Julia set's distance-estimated one (asked in object space through a
    /// scaled, turned instance), 1 for a sphere.
    #[test]
    fn ambient_is_scaled_by_the_shapes_occlusion() {
        let julia = Julia::new(JuliaParams {
            c: [-0.125, -0.256, 0.847, 0.0895],
            iterations: 12,
            threshold: 1e-3,
            pixel_angle: 0.0,
            slice: JuliaSlice::default(),
        })
        .unwrap();
        let shapes = vec![
            Shape::Julia(julia.clone()),
            Shape::Sphere(Sphere::new(0.5).unwrap()),
        ];
        let world_from_object = Affine3A::from_scale_rotation_translation(
            Vec3::new(1.5, 1.0, 2.0),
            Quat::from_rotation_x(0.4),
            Vec3::ZERO,
        );
        let instances = vec![
            Instance::new(0, 0, world_from_object).unwrap(),
            Instance::new(1, 0, Affine3A::from_translation(Vec3::new(0.0, 6.0, 0.0))).unwrap(),
        ];
        let frame = Frame {
            instances,
            materials: vec![Material::diffuse(Vec3::ONE)],
            lights: Vec::new(),
            camera: Camera::look_at(
                Vec3::Z * 6.0,
                Vec3::ZERO,
                Vec3::Y,
                Projection::Perspective { fov_y_deg: 40.0 },
                1.0,
            )
            .unwrap(),
            background: Vec3::ZERO,
            ambient: Vec3::splat(0.5),
            motions: Vec::new(),
            camera_motion: None,
        };
        let settings = RenderSettings {
            max_depth: 0,
            ..RenderSettings::default()
        };
        let accel = Accel::build(&shapes, &frame.instances);
        let integrator = Integrator {
            accel: &accel,
            frame: &frame,
            settings: &settings,
        };
        let key = SampleKey::new(0, 0, 0);
        let (mut checked, mut darker) = (0, 0);
        for i in 0..400 {
            let (x, y) = ((i % 20) as f32 / 10.0 - 1.0, (i / 20) as f32 / 10.0 - 1.0);
            let ray = Ray::new(Vec3A::new(x, y, 6.0), Vec3A::new(0.0, 0.0, -1.0));
            let mut first = None;
            let color = integrator.primary(
                &ray,
                None,
                &mut PathState {
                    key: &key,
                    sample: 0,
                    time: 0.0,
                    cost: &mut Cost::default(),
                    counts: &mut RayCounts::default(),
                },
                &mut first,
            );
            let Some(hit) = accel.closest_hit(&ray, 0.0, f32::INFINITY, &mut Cost::default())
            else {
                continue;
            };
            let object_ray = frame.instances[0].ray_to_object(&ray);
            let h = julia
                .intersect(&object_ray, 0.0, f32::INFINITY, &mut Cost::default())
                .unwrap();
            let ao = julia.ambient_occlusion(object_ray.at(h.t), h.normal);
            assert_eq!(hit.instance, 0);
            assert!(
                (color - Vec3::splat(0.5 * ao)).abs().max_element() < 1e-4,
                "{color} vs {ao}"
            );
            checked += 1;
            darker += usize::from(ao < 0.9);
        }
        assert!(checked > 50 && darker > 5, "{checked} {darker}");
        // The sphere: no occlusion of its own.
        let ray = Ray::new(Vec3A::new(0.0, 6.0, 6.0), Vec3A::new(0.0, 0.0, -1.0));
        let color = integrator.primary(
            &ray,
            None,
            &mut PathState {
                key: &key,
                sample: 0,
                time: 0.0,
                cost: &mut Cost::default(),
                counts: &mut RayCounts::default(),
            },
            &mut None,
        );
        assert!(
            (color - Vec3::splat(0.5)).abs().max_element() < 1e-6,
            "{color}"
        );
    }
}
