//! Tests of the Julia set. Here: the helpers (rays, dense marching, f64 quaternions); in
//! `tests/`: the quaternion arithmetic and the derivative recurrence against direct expansion and
//! finite differences (`quat.rs`); the slice map, the constructor, the bounding ball and the
//! estimate of the unit ball, `c = 0` (`set.rs`); the sphere tracer against dense marching (first
//! crossings and silhouettes), rays from inside, bad rays, non-unit directions (`tracer.rs`);
//! normals by both methods, uv, ambient occlusion and the shape under an instance in the TLAS
//! (`shading.rs`); the packet tracer against the scalar one, bit for bit (`packet.rs`).

use std::time::Instant;

use glam::{Affine3A, Quat, Vec3, Vec3A};
use rayon::prelude::*;

use super::quat::{Q4, SliceMap};
use super::*;
use crate::geometry::accel::Accel;
use crate::geometry::instance::Instance;
use crate::geometry::shape::Shape;
use crate::geometry::shapes::Sphere;

const INF: f32 = f32::INFINITY;

mod packet;
mod quat;
mod set;
mod shading;
mod tracer;

// ------------------------------------------------------------------------------------------------
// Helpers

/// splitmix64, as the other shapes' tests.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, a: f32, b: f32) -> f32 {
        a + (b - a) * self.unit()
    }
    fn direction(&mut self) -> Vec3A {
        loop {
            let v = Vec3A::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let l = v.length_squared();
            if l > 1e-4 && l <= 1.0 {
                return v / l.sqrt();
            }
        }
    }
    fn quat(&mut self, scale: f32) -> Q4 {
        Q4::new(
            self.range(-scale, scale),
            self.range(-scale, scale),
            self.range(-scale, scale),
            self.range(-scale, scale),
        )
    }
}

/// A thin, sheet-like set (one of Crane's examples).
const THIN: [f32; 4] = [-0.125, -0.256, 0.847, 0.0895];
/// A smooth, blobby set.
const SMOOTH: [f32; 4] = [-0.2, 0.6, 0.2, 0.2];
/// A branching set with filaments.
const DENDRITE: [f32; 4] = [-0.2, 0.8, 0.0, 0.0];

fn params(c: [f32; 4], iterations: u32) -> JuliaParams {
    JuliaParams {
        c,
        iterations,
        threshold: 1e-3,
        pixel_angle: 0.0,
        slice: JuliaSlice::default(),
    }
}

fn julia(c: [f32; 4], iterations: u32) -> Julia {
    Julia::new(params(c, iterations)).unwrap()
}

/// A slice turned through the fourth dimension and moved off the origin.
fn turned_slice() -> JuliaSlice {
    JuliaSlice {
        w0: 0.15,
        left: Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
        right: Quat::from_axis_angle(Vec3::new(-2.0, 1.0, 0.5).normalize(), 0.4),
    }
}

fn hit(j: &Julia, r: &Ray) -> Option<SurfaceHit> {
    j.intersect(r, 0.0, INF, &mut Cost::default())
}

/// The ray through pixel `(x, y)` of a `w × h` pinhole camera at `eye` looking at the origin,
/// with vertical field of view `fov` (radians).
fn pinhole(w: u32, h: u32, x: u32, y: u32, eye: Vec3A, fov: f32) -> Ray {
    let tan = (0.5 * fov).tan();
    let px = ((x as f32 + 0.5) / w as f32 * 2.0 - 1.0) * tan * (w as f32 / h as f32);
    let py = (1.0 - (y as f32 + 0.5) / h as f32 * 2.0) * tan;
    let f = (-eye).normalize();
    let r = f.cross(Vec3A::Y).normalize();
    let up = r.cross(f);
    Ray::new(eye, f + r * px + up * py)
}

const EYE: Vec3A = Vec3A::new(0.3, 0.8, 3.2);
const FOV: f32 = 0.75;

/// Rays from outside the bounding sphere towards a point inside it, with directions of assorted
/// lengths.
fn rays_at(j: &Julia, seed: u64, count: usize) -> Vec<Ray> {
    let mut rng = Rng(seed);
    (0..count)
        .map(|_| {
            let o = rng.direction() * j.radius() * rng.range(1.2, 2.5);
            let target = rng.direction() * j.radius() * 0.7 * rng.unit().sqrt();
            Ray::new(o, (target - o) * rng.range(0.2, 3.0))
        })
        .collect()
}

/// The chord of the bounding sphere as the tracer takes it: the entry point (or the origin when
/// inside), the unit direction, the entry's distance from the origin and the chord's length.
fn chord(j: &Julia, ray: &Ray) -> Option<(Vec3A, Vec3A, f32, f32)> {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let len = d.length();
    let t_mid = -o.dot(d) / (len * len);
    let m2 = (o + d * t_mid).length_squared();
    let r = f64::from(j.radius());
    if !(m2 < r * r) {
        return None;
    }
    let half = (r * r - m2).sqrt() / len;
    let t_in = (t_mid - half).max(0.0);
    let length = ((t_mid + half - t_in) * len) as f32;
    Some((
        (o + d * t_in).as_vec3a(),
        (d / len).as_vec3a(),
        (t_in * len) as f32,
        length,
    ))
}

/// Dense marching in steps of `step` from the sphere: the distance from the ray's origin of the
/// first point where the estimate falls below the tracer's ε.
fn dense(j: &Julia, ray: &Ray, step: f32) -> Option<f32> {
    let (base, u, d0, length) = chord(j, ray)?;
    let n = (length / step).ceil() as u32;
    (0..=n).find_map(|i| {
        let s = (i as f32 * step).min(length);
        (j.distance_estimate(base + u * s) < j.epsilon(d0 + s)).then_some(d0 + s)
    })
}

/// Dense marching for whole images: steps of `step` wherever the estimate is below `near`, and a
/// quarter of the estimate (four times as careful as the tracer) farther out, where Hart's
/// estimate is reliable; the first point below ε.
fn dense_near(j: &Julia, ray: &Ray, step: f32, near: f32) -> Option<f32> {
    let (base, u, d0, length) = chord(j, ray)?;
    let mut s = 0.0f32;
    loop {
        let de = j.distance_estimate(base + u * s.min(length));
        if de < j.epsilon(d0 + s) {
            return Some(d0 + s.min(length));
        }
        if s >= length {
            return None;
        }
        s += if de < near { step } else { 0.25 * de };
    }
}

fn angle_deg(a: Vec3A, b: Vec3A) -> f32 {
    a.dot(b).clamp(-1.0, 1.0).acos().to_degrees()
}

fn quantile(v: &mut [f32], q: f32) -> f32 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[((v.len() - 1) as f32 * q).round() as usize]
}

fn contains(b: &Aabb, p: Vec3A) -> bool {
    p.cmpge(b.min).all() && p.cmple(b.max).all()
}

/// f64 quaternions `[r, i, j, k]` for the finite-difference references.
type D4 = [f64; 4];

fn mul64(a: D4, b: D4) -> D4 {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

fn to64(q: Q4) -> D4 {
    [q.r, q.i, q.j, q.k].map(f64::from)
}

fn iterate64(q: D4, c: D4, n: u32) -> D4 {
    let mut z = q;
    for _ in 0..n {
        z = mul64(z, z);
        for k in 0..4 {
            z[k] += c[k];
        }
    }
    z
}

fn norm64(q: D4) -> f64 {
    q.iter().map(|v| v * v).sum::<f64>().sqrt()
}
