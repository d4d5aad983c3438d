//! Tests of the analytic shapes: known hits along the axes, rays from inside, grazing rays against
//! analytic silhouettes and sampled references, non-unit directions, `t` limits, normals, uv,
//! bounds, bad rays, and a property test of random rays against every bounded shape.
//!
//! Here: the helpers, construction and the angles (and the ignored timing); in `tests/`, the
//! tests every shape must pass with the property test, and those of each shape.

use std::time::Instant;

use glam::{DVec3, Vec3, Vec3A};
use proptest::prelude::*;

use super::*;
use crate::geometry::intersect::{Cost, Intersect};
use crate::geometry::shape::Shape;

mod cone;
mod cuboid;
mod cylinder;
mod every_shape;
mod plane;
mod sphere;
mod torus;

// ------------------------------------------------------------------------------------------------
// Helpers

const INF: f32 = f32::INFINITY;

fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
    Ray::new(Vec3A::from(o), Vec3A::from(d))
}

fn hit(shape: &impl Intersect, r: &Ray) -> Option<SurfaceHit> {
    shape.intersect(r, 0.0, INF, &mut Cost::default())
}

fn hit_in(shape: &impl Intersect, r: &Ray, t_min: f32, t_max: f32) -> Option<SurfaceHit> {
    shape.intersect(r, t_min, t_max, &mut Cost::default())
}

#[track_caller]
fn close(a: f32, b: f32, tol: f32) {
    assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
}

#[track_caller]
fn close_v(a: Vec3A, b: Vec3A, tol: f32) {
    assert!((a - b).abs().max_element() <= tol, "{a} vs {b} (tol {tol})");
}

/// splitmix64: a deterministic, dependency-free generator for the dense ray fans.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
    fn direction(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(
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
}

fn shape_sphere() -> Sphere {
    Sphere::new(1.5).unwrap()
}
fn shape_cuboid() -> Cuboid {
    Cuboid::new(Vec3::new(1.0, 0.5, 2.0)).unwrap()
}
fn shape_cylinder() -> Cylinder {
    Cylinder::new(0.7, 1.1).unwrap()
}
fn shape_cone() -> Cone {
    Cone::new(0.8, 1.6).unwrap()
}
fn shape_torus() -> Torus {
    Torus::new(1.0, 0.3).unwrap()
}

fn solids() -> Vec<Shape> {
    vec![
        Shape::Sphere(shape_sphere()),
        Shape::Cuboid(shape_cuboid()),
        Shape::Cylinder(shape_cylinder()),
        Shape::Cone(shape_cone()),
        Shape::Torus(shape_torus()),
    ]
}

fn rho(p: DVec3) -> f64 {
    (p.x * p.x + p.z * p.z).sqrt()
}

/// A signed distance (or a bound of it, exact on the surface) in f64: negative inside.
fn sdf(shape: &Shape, p: DVec3) -> f64 {
    match shape {
        Shape::Sphere(s) => p.length() - f64::from(s.radius),
        Shape::Cuboid(c) => (p.abs() - c.half_size.as_dvec3()).max_element(),
        Shape::Plane(pl) => pl.normal.as_dvec3().dot(p) - f64::from(pl.offset),
        Shape::Disk(d) => p.y.abs().max(rho(p) - f64::from(d.radius)),
        Shape::Cylinder(c) => {
            (rho(p) - f64::from(c.radius)).max(p.y.abs() - f64::from(c.half_height))
        }
        Shape::Cone(c) => {
            let (r, h) = (f64::from(c.radius), f64::from(c.height));
            let side = (rho(p) - r / h * (h - p.y)) * h / (r * r + h * h).sqrt();
            side.max(-p.y)
        }
        Shape::Torus(t) => {
            let (big, small) = (f64::from(t.major_radius), f64::from(t.minor_radius));
            ((rho(p) - big).powi(2) + p.y * p.y).sqrt() - small
        }
        Shape::Julia(_) | Shape::Mesh(_) | Shape::Spheres(_) => unreachable!(),
    }
}

/// A point inside the solid from which the surface point `p` is seen on its outer side: for the
/// convex shapes a fixed interior point, for the torus the nearest point of the tube's core.
fn inner_point(shape: &Shape, p: DVec3) -> DVec3 {
    match shape {
        Shape::Cone(c) => DVec3::new(0.0, f64::from(c.height) / 4.0, 0.0),
        Shape::Torus(t) => DVec3::new(p.x, 0.0, p.z) * (f64::from(t.major_radius) / rho(p)),
        _ => DVec3::ZERO,
    }
}

fn size(shape: &Shape) -> f64 {
    let b = shape.bounds().unwrap();
    f64::from((b.max - b.min).max_element()) * 0.5
}

fn convex(shape: &Shape) -> bool {
    !matches!(shape, Shape::Torus(_))
}

/// Golden-section minimum of `f` on `[a, b]` (exact for unimodal `f`): `(t, f(t))`.
fn golden_min(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..120 {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - g * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let t = 0.5 * (a + b);
    (t, f(t))
}

/// The zero of `f` in `[a, b]` with `f(a) > 0 ≥ f(b)`, by bisection.
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(m) > 0.0 { a = m } else { b = m }
    }
    0.5 * (a + b)
}

/// The reference along `o + t d`, `t ∈ [0, t_end]`, from an origin outside the solid: the minimum
/// signed distance reached (how deep the ray goes in, or how far it passes) and the first
/// crossing into the solid. Convex solids: golden section (the distance along a line is convex);
/// the torus: 4000 samples with each local minimum refined.
fn reference(shape: &Shape, o: DVec3, d: DVec3, t_end: f64) -> (f64, Option<f64>) {
    let f = |t: f64| sdf(shape, o + d * t);
    assert!(f(0.0) > 0.0, "the reference wants an origin outside");
    if convex(shape) {
        let (t, m) = golden_min(f, 0.0, t_end);
        return (m, (m < 0.0).then(|| bisect(f, 0.0, t)));
    }
    const N: usize = 4000;
    let step = t_end / N as f64;
    let mut best = f64::INFINITY;
    let mut first = None;
    let (mut prev, mut cur) = (f(0.0), f(step));
    for i in 1..N {
        let next = f(step * (i + 1) as f64);
        let ti = step * i as f64;
        best = best.min(cur);
        if first.is_none() && cur < 0.0 {
            first = Some(bisect(f, ti - step, ti));
        }
        if cur <= prev && cur <= next {
            let (tm, m) = golden_min(f, ti - step, ti + step);
            best = best.min(m);
            if first.is_none() && m < 0.0 {
                first = Some(bisect(f, ti - step, tm));
            }
        }
        (prev, cur) = (cur, next);
    }
    (best, first)
}

fn at64(r: &Ray, t: f32) -> DVec3 {
    r.origin.as_dvec3() + r.dir.as_dvec3() * f64::from(t)
}

/// Checks a hit against the shape's surface: on it, inside the bounds, unit outward normal, uv in
/// the unit square.
#[track_caller]
fn check_surface_hit(shape: &Shape, r: &Ray, h: &SurfaceHit) {
    let p = at64(r, h.t);
    let s = size(shape);
    assert!(
        sdf(shape, p).abs() <= 1e-5 * s,
        "{shape:?}: {r:?} hit {p} off the surface by {}",
        sdf(shape, p)
    );
    assert!(
        shape.bounds().unwrap().contains_point(r.at(h.t)),
        "{shape:?}: {p} outside the bounds"
    );
    assert!(
        (h.normal.length() - 1.0).abs() < 1e-5,
        "{shape:?}: normal {} not unit",
        h.normal
    );
    if let Shape::Disk(_) = shape {
        assert_eq!(h.normal, Vec3A::Y);
    } else {
        let out = (p - inner_point(shape, p)).normalize();
        assert!(
            h.normal.as_dvec3().dot(out) > 1e-3,
            "{shape:?}: normal {} at {p} not outward",
            h.normal
        );
    }
    assert!(
        h.uv.cmpge(Vec2::ZERO).all() && h.uv.cmple(Vec2::ONE).all(),
        "{shape:?}: uv {}",
        h.uv
    );
}

// ------------------------------------------------------------------------------------------------
// Construction

#[test]
fn constructors_validate() {
    for bad in [0.0, -1.0, f32::NAN, INF, -INF, 1e-7, 2e6] {
        assert!(Sphere::new(bad).is_err(), "{bad}");
        assert!(Disk::new(bad).is_err(), "{bad}");
        assert!(
            Cylinder::new(bad, 1.0).is_err() && Cylinder::new(1.0, bad).is_err(),
            "{bad}"
        );
        assert!(
            Cone::new(bad, 1.0).is_err() && Cone::new(1.0, bad).is_err(),
            "{bad}"
        );
        assert!(
            Torus::new(bad, 0.5).is_err() && Torus::new(2.0, bad).is_err(),
            "{bad}"
        );
        assert!(Cuboid::new(Vec3::new(1.0, bad, 1.0)).is_err(), "{bad}");
    }
    assert_eq!(
        Sphere::new(-2.0),
        Err(ShapeError::NotPositive {
            shape: "sphere",
            param: "radius",
            value: -2.0
        })
    );
    assert!(matches!(
        Sphere::new(f32::NAN),
        Err(ShapeError::NonFinite { .. })
    ));
    assert!(matches!(
        Sphere::new(1e9),
        Err(ShapeError::OutOfRange { .. })
    ));
    // Ring tori only.
    assert_eq!(
        Torus::new(1.0, 1.0),
        Err(ShapeError::SelfIntersecting {
            major: 1.0,
            minor: 1.0
        })
    );
    assert!(Torus::new(1.0, 1.5).is_err());
    assert!(Torus::new(1.0, 0.999).is_ok());
    // Planes: the normal is normalized, the offset is along the unit normal.
    let p = Plane::new(Vec3::new(0.0, 2.0, 0.0), 1.0).unwrap();
    assert_eq!((p.normal, p.offset), (Vec3::Y, 1.0));
    assert!(Plane::new(Vec3::ZERO, 0.0).is_err());
    assert!(Plane::new(Vec3::new(f32::NAN, 1.0, 0.0), 0.0).is_err());
    assert!(Plane::new(Vec3::Y, INF).is_err());
    let msg = Torus::new(1.0, 2.0).unwrap_err().to_string();
    assert!(
        msg.contains("minor radius 2") && msg.contains("spindle"),
        "{msg}"
    );
    assert!(
        Sphere::new(0.0)
            .unwrap_err()
            .to_string()
            .contains("sphere: radius must be positive")
    );
}

// ------------------------------------------------------------------------------------------------
// Angles

#[test]
fn polynomial_atan2_matches_the_library() {
    let mut rng = Rng(47);
    let mut worst = 0.0f64;
    for i in 0..2_000_000 {
        let scale = [1.0, 1e-4, 1e4][i % 3];
        let (y, x) = (
            rng.range(-1.0, 1.0) as f32,
            (rng.range(-1.0, 1.0) * scale) as f32,
        );
        let exact = f64::from(y).atan2(f64::from(x)) / std::f64::consts::TAU;
        worst = worst.max((f64::from(atan2_turns(y, x)) - exact).abs());
        let u = turn_about_y(x, y);
        assert!((0.0..=1.0).contains(&u), "{u}");
    }
    assert!(worst < 1e-7, "{worst}");
    // The axes and the octant boundaries exactly (to rounding).
    for (y, x, turns) in [
        (0.0, 1.0, 0.0),
        (1.0, 0.0, 0.25),
        (0.0, -1.0, 0.5),
        (-1.0, 0.0, -0.25),
        (1.0, 1.0, 0.125),
        (-2.0, -2.0, -0.375),
        (0.0, 0.0, 0.0),
    ] {
        close(atan2_turns(y, x), turns, 1e-7);
    }
    close(turn_about_y(1.0, 0.0), 0.0, 0.0);
    close(turn_about_y(0.0, -1.0), 0.25, 1e-7);
    close(turn_about_y(-1.0, -0.0), 0.5, 1e-7);
    close(turn_about_y(-1.0, 0.0), 0.5, 1e-7);
    close(turn_about_y(0.0, 1.0), 0.75, 1e-7);
}

// ------------------------------------------------------------------------------------------------
// Timing

/// `cargo test --release --lib geometry::shapes -- --ignored --nocapture`
#[test]
#[ignore]
fn time_sphere_and_torus() {
    const N: usize = 1_000_000;
    let mut rng = Rng(41);
    let rays: Vec<Ray> = (0..N)
        .map(|_| {
            let o = rng.direction() * 4.0;
            let target = DVec3::new(
                rng.range(-1.3, 1.3),
                rng.range(-0.5, 0.5),
                rng.range(-1.3, 1.3),
            );
            Ray::new(o.as_vec3a(), (target - o).as_vec3a())
        })
        .collect();
    let sphere = Sphere::new(1.3).unwrap();
    let torus = shape_torus();
    fn run(name: &str, shape: &impl Intersect, rays: &[Ray]) {
        let mut cost = Cost::default();
        let mut hits = 0usize;
        let start = Instant::now();
        for r in rays {
            if std::hint::black_box(shape.intersect(std::hint::black_box(r), 0.0, INF, &mut cost))
                .is_some()
            {
                hits += 1;
            }
        }
        let ns = start.elapsed().as_secs_f64() * 1e9 / rays.len() as f64;
        let start = Instant::now();
        let mut occ = 0usize;
        for r in rays {
            occ += usize::from(std::hint::black_box(shape.occluded(
                std::hint::black_box(r),
                0.0,
                INF,
                &mut cost,
            )));
        }
        let ns_occ = start.elapsed().as_secs_f64() * 1e9 / rays.len() as f64;
        assert_eq!(hits, occ);
        println!(
            "{name}: {ns:.1} ns per intersect, {ns_occ:.1} ns per occluded, {:.1}% hits, {:.2} steps per ray",
            100.0 * hits as f64 / rays.len() as f64,
            cost.steps as f64 / (2 * rays.len()) as f64
        );
    }
    for _ in 0..2 {
        run("sphere", &sphere, &rays);
        run("torus", &torus, &rays);
    }
}
