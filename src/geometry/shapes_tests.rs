//! Tests of the analytic shapes: known hits along the axes, rays from inside, grazing rays against
//! analytic silhouettes and sampled references, non-unit directions, `t` limits, normals, uv,
//! bounds, bad rays, and a property test of random rays against every bounded shape.

use std::time::Instant;

use glam::{DVec3, Vec3, Vec3A};
use proptest::prelude::*;

use super::*;
use crate::geometry::shape::Shape;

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
        Shape::Mesh(_) => unreachable!(),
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
// Every shape

fn all_shapes() -> Vec<Shape> {
    let mut v = solids();
    v.push(Shape::Disk(Disk::new(1.2).unwrap()));
    v.push(Shape::Plane(
        Plane::new(Vec3::new(0.3, 1.0, -0.2), 0.25).unwrap(),
    ));
    v
}

#[test]
fn bad_rays_miss_without_panicking() {
    let nan = f32::NAN;
    let bad = [
        ray([nan, 0.0, 5.0], [0.0, 0.0, -1.0]),
        ray([0.0, 0.0, 5.0], [0.0, nan, -1.0]),
        ray([0.0, 0.0, INF], [0.0, 0.0, -1.0]),
        ray([0.0, 0.0, 5.0], [0.0, 0.0, -INF]),
        ray([0.0, 0.0, 5.0], [0.0, 0.0, 0.0]),
        ray([0.0, 0.0, 5.0], [0.0, 0.0, -1e-25]), // |d|² underflows
        ray([0.0, 0.0, 5.0], [0.0, 0.0, -1e25]),  // |d|² overflows
    ];
    for shape in all_shapes() {
        let good = ray([0.0, 0.3, 3.0], [0.01, -0.1, -1.0]); // through every shape
        assert!(hit(&shape, &good).is_some(), "{shape:?}");
        for r in &bad {
            assert_eq!(hit(&shape, r), None, "{shape:?} {r:?}");
            assert!(!shape.occluded(r, 0.0, INF, &mut Cost::default()));
        }
        assert_eq!(hit_in(&shape, &good, nan, INF), None, "{shape:?}");
        assert_eq!(hit_in(&shape, &good, 0.0, nan), None, "{shape:?}");
        assert_eq!(hit_in(&shape, &good, 0.0, 0.0), None, "{shape:?}");
        // Huge but finite rays: no panic, and any hit is finite.
        for r in [
            ray([3e38, 1.0, 0.0], [-3e38, 0.0, 1e-3]),
            ray([1.0, 1e30, 1.0], [1e-10, -1e18, 0.0]),
        ] {
            if let Some(h) = hit(&shape, &r) {
                assert!(
                    h.t.is_finite() && h.normal.is_finite() && h.uv.is_finite(),
                    "{shape:?} {h:?}"
                );
            }
        }
    }
}

#[test]
fn cost_counts_primitives_and_occluded_agrees() {
    let mut rng = Rng(7);
    for shape in all_shapes() {
        let mut cost = Cost::default();
        for _ in 0..500 {
            let o = rng.direction() * 4.0;
            let d = (rng.direction() * 0.8 - o).as_vec3a();
            let r = Ray::new(o.as_vec3a(), d);
            let h = shape.intersect(&r, 0.0, INF, &mut cost);
            assert_eq!(shape.occluded(&r, 0.0, INF, &mut cost), h.is_some());
            if let Some(h) = h {
                assert!(!shape.occluded(&r, 0.0, h.t * 0.999, &mut cost));
            }
        }
        assert!(cost.primitives >= 1000, "{shape:?}: {cost:?}");
        assert_eq!(
            cost.steps > 0,
            matches!(shape, Shape::Torus(_)),
            "{shape:?}"
        );
    }
}

/// Scaling the direction by k scales t by 1/k and keeps the hit point, the normal and the uv.
#[test]
fn non_unit_directions() {
    let mut rng = Rng(11);
    for shape in all_shapes() {
        let mut hits = 0;
        for _ in 0..300 {
            let o = rng.direction() * 4.0;
            let d = (rng.direction() * 0.9 - o).normalize();
            let base = Ray::new(o.as_vec3a(), d.as_vec3a());
            let Some(h) = hit(&shape, &base) else {
                continue;
            };
            hits += 1;
            for k in [0.01f32, 100.0] {
                let r = Ray::new(base.origin, base.dir * k);
                let hk = hit(&shape, &r).unwrap_or_else(|| panic!("{shape:?}: {r:?} lost its hit"));
                close(hk.t * k, h.t, 1e-5 * h.t.max(1.0));
                close_v(
                    r.at(hk.t),
                    base.at(h.t),
                    1e-5 * (1.0 + base.at(h.t).length()),
                );
                close_v(hk.normal, h.normal, 1e-4);
            }
        }
        assert!(hits > 50, "{shape:?}: only {hits} hits");
    }
}

/// Rays from outside to a point inside the solid always hit, before that point, on the surface;
/// rays from inside hit the far surface with the normal still outward (along the ray).
#[test]
fn no_holes_from_outside_far_surface_from_inside() {
    let mut rng = Rng(3);
    for shape in solids() {
        let s = size(&shape);
        let b = shape.bounds().unwrap();
        let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
        let mut inner = 0;
        while inner < 4000 {
            let q = DVec3::new(
                rng.range(lo.x, hi.x),
                rng.range(lo.y, hi.y),
                rng.range(lo.z, hi.z),
            );
            // Interior points, many of them close to the surface (edges, rims, the torus hole).
            let depth = sdf(&shape, q);
            if !(depth < -1e-4 * s) {
                continue;
            }
            inner += 1;
            let o = rng.direction() * 3.0 * s;
            let scale = 10f64.powf(rng.range(-1.0, 1.0));
            let r = Ray::new(o.as_vec3a(), ((q - o) * scale).as_vec3a());
            let h = hit(&shape, &r).unwrap_or_else(|| panic!("{shape:?}: a hole: {r:?} to {q}"));
            assert!(
                h.t < (1.0 / scale) as f32,
                "{shape:?}: hit after the interior point"
            );
            check_surface_hit(&shape, &r, &h);
            // From inside: the exit.
            let d = rng.direction() * scale;
            let r = Ray::new(q.as_vec3a(), d.as_vec3a());
            let h = hit(&shape, &r).unwrap_or_else(|| panic!("{shape:?}: no exit from {q}"));
            check_surface_hit(&shape, &r, &h);
            assert!(
                h.normal.as_dvec3().dot(d) > 0.0,
                "{shape:?}: exit normal {} faces the ray",
                h.normal
            );
        }
    }
}

/// Random and deliberately grazing lines (shifted so that they pass within ±0.5% of the size
/// of the surface) against the sampled reference: hit exactly when the reference goes inside,
/// away from a band of 1e-4 × size; the hit where the reference first crosses.
#[test]
fn grazing_rays_match_the_reference() {
    let mut rng = Rng(5);
    for shape in solids() {
        let s = size(&shape);
        let (mut hits, mut misses, mut banded, mut worst) = (0, 0, 0, 0.0f64);
        for i in 0..6000 {
            let o = rng.direction() * rng.range(2.5, 4.0) * s;
            let target = rng.direction() * rng.range(0.0, 1.2) * s;
            let dir = (target - o) * 10f64.powf(rng.range(-1.0, 1.0));
            let t_end = 2.0 * o.length() / dir.length();
            let mut r = Ray::new(o.as_vec3a(), dir.as_vec3a());
            if i % 2 == 0 {
                // Shift the line so that its closest pass is at ±0.5% of the size.
                let d64 = r.dir.as_dvec3();
                let (tm, m) =
                    golden_min(|t| sdf(&shape, r.origin.as_dvec3() + d64 * t), 0.0, t_end);
                let q = r.origin.as_dvec3() + d64 * tm;
                let e = 1e-6 * s;
                let g = DVec3::new(
                    sdf(&shape, q + DVec3::X * e) - sdf(&shape, q - DVec3::X * e),
                    sdf(&shape, q + DVec3::Y * e) - sdf(&shape, q - DVec3::Y * e),
                    sdf(&shape, q + DVec3::Z * e) - sdf(&shape, q - DVec3::Z * e),
                );
                let g = g.reject_from(d64).normalize_or_zero();
                let shift = -m + rng.range(-5e-3, 5e-3) * s;
                r.origin = (r.origin.as_dvec3() + g * shift).as_vec3a();
            }
            let o64 = r.origin.as_dvec3();
            if sdf(&shape, o64) <= 0.0 {
                continue;
            }
            let (depth, cross) = reference(&shape, o64, r.dir.as_dvec3(), t_end);
            let got = hit(&shape, &r);
            if depth.abs() < 1e-4 * s {
                banded += 1;
                if let Some(h) = got {
                    check_surface_hit(&shape, &r, &h);
                }
                continue;
            }
            match (depth < 0.0, got) {
                (true, Some(h)) => {
                    hits += 1;
                    check_surface_hit(&shape, &r, &h);
                    let err = (f64::from(h.t) - cross.unwrap()).abs() * r.dir.as_dvec3().length();
                    worst = worst.max(err / s);
                }
                (false, None) => misses += 1,
                (true, None) => panic!("{shape:?}: missed {r:?}, which goes {depth} deep"),
                (false, Some(h)) => {
                    panic!("{shape:?}: false hit {h:?} for {r:?}, which passes at {depth}")
                }
            }
        }
        assert!(
            hits > 1000 && misses > 1000,
            "{shape:?}: {hits} hits, {misses} misses, {banded} in the band"
        );
        println!(
            "{shape:?}: {hits} hits, {misses} misses, {banded} in the band, crossing off by {worst:.1e} × size"
        );
        // f32 shapes: the foot of the perpendicular, o + t d, is itself rounded to ~1e-7 |o|,
        // which moves a grazing crossing along the ray by up to ~1e-5 × size.
        assert!(
            worst < 5e-5,
            "{shape:?}: first crossing off by {worst} × size"
        );
    }
}

/// Whatever the ray, `t_min` and `t_max` are strict and the nearest hit inside them is returned.
#[test]
fn limits_select_the_right_root() {
    let mut rng = Rng(9);
    for shape in solids() {
        let s = size(&shape);
        let mut checked = 0;
        for _ in 0..2000 {
            let o = rng.direction() * 3.0 * s;
            let d = (rng.direction() * 0.8 * s - o).as_vec3a();
            let r = Ray::new(o.as_vec3a(), d);
            let Some(first) = hit(&shape, &r) else {
                continue;
            };
            checked += 1;
            assert_eq!(
                hit_in(&shape, &r, 0.0, first.t),
                None,
                "{shape:?}: t_max is strict"
            );
            assert_eq!(hit_in(&shape, &r, 0.0, first.t * (1.0 - 1e-5)), None);
            for (t_min, t_max) in [
                (0.0, first.t * (1.0 + 1e-5)),
                (-5.0, INF),
                (first.t * 0.5, INF),
            ] {
                let again =
                    hit_in(&shape, &r, t_min, t_max).unwrap_or_else(|| panic!("{shape:?}: lost"));
                close(again.t, first.t, 1e-6 * first.t);
                close_v(again.normal, first.normal, 1e-5);
            }
            // Skipping the first surface (t_min just above it) finds the exit, farther on; only
            // a line that barely touches the solid (an edge, a tangent) may have none.
            let just_after = f32::from_bits(first.t.to_bits() + 1);
            let Some(second) = hit_in(&shape, &r, just_after, INF) else {
                let beyond = at64(&r, first.t * (1.0 + 1e-4));
                assert!(
                    sdf(&shape, beyond) > -1e-6 * s,
                    "{shape:?}: entered {r:?} and never left"
                );
                continue;
            };
            assert!(second.t > first.t);
            check_surface_hit(&shape, &r, &second);
            assert!(
                second.normal.dot(r.dir) > -1e-3,
                "{shape:?}: the exit faces away from the ray"
            );
        }
        assert!(checked > 300, "{shape:?}");
    }
}

#[test]
fn bounds_contain_every_hit() {
    let mut rng = Rng(13);
    let extra = [Shape::Disk(Disk::new(1.2).unwrap())];
    for shape in solids().iter().chain(&extra) {
        let b = shape.bounds().unwrap();
        let mut hits = 0;
        for i in 0..20_000 {
            let o = rng.direction() * rng.range(0.0, 5.0);
            let aim = if i % 2 == 0 {
                rng.direction() * rng.range(0.0, 1.3) - o
            } else {
                rng.direction()
            };
            let d = aim * 10f64.powf(rng.range(-2.0, 2.0));
            let r = Ray::new(o.as_vec3a(), d.as_vec3a());
            if let Some(h) = hit(shape, &r) {
                hits += 1;
                assert!(
                    b.contains_point(r.at(h.t)),
                    "{shape:?}: {} outside {b:?}",
                    r.at(h.t)
                );
            }
        }
        assert!(hits > 2000, "{shape:?}: {hits} hits");
    }
    // Tight: the exact boxes, grown by the padding only.
    let exact = [
        (-Vec3A::splat(1.5), Vec3A::splat(1.5)),
        (-Vec3A::new(1.0, 0.5, 2.0), Vec3A::new(1.0, 0.5, 2.0)),
        (-Vec3A::new(0.7, 1.1, 0.7), Vec3A::new(0.7, 1.1, 0.7)),
        (Vec3A::new(-0.8, 0.0, -0.8), Vec3A::new(0.8, 1.6, 0.8)),
        (-Vec3A::new(1.3, 0.3, 1.3), Vec3A::new(1.3, 0.3, 1.3)),
        (Vec3A::new(-1.2, 0.0, -1.2), Vec3A::new(1.2, 0.0, 1.2)),
    ];
    for (shape, (min, max)) in solids().iter().chain(&extra).zip(exact) {
        let b = shape.bounds().unwrap();
        let pad = 0.5 * (max - min).max_element() * BOUNDS_PAD;
        close_v(b.min, min - Vec3A::splat(pad), 1e-7);
        close_v(b.max, max + Vec3A::splat(pad), 1e-7);
        assert!(
            b.min.cmplt(min).all() && b.max.cmpgt(max).all(),
            "{shape:?}"
        );
    }
    assert_eq!(Plane::new(Vec3::Y, 0.0).unwrap().bounds(), None);
}

// ------------------------------------------------------------------------------------------------
// Sphere

#[test]
fn sphere_axes_inside_and_uv() {
    let s = Sphere::new(2.0).unwrap();
    for axis in [
        Vec3A::X,
        Vec3A::Y,
        Vec3A::Z,
        -Vec3A::X,
        -Vec3A::Y,
        -Vec3A::Z,
    ] {
        let h = hit(&s, &Ray::new(axis * 10.0, -axis)).unwrap();
        close(h.t, 8.0, 1e-5);
        close_v(h.normal, axis, 1e-6);
        // From the centre: the far surface, normal outward (along the ray), not flipped.
        let h = hit(&s, &Ray::new(Vec3A::ZERO, axis * 0.5)).unwrap();
        close(h.t, 4.0, 1e-5);
        close_v(h.normal, axis, 1e-6);
    }
    let uv = |o: [f32; 3], d: [f32; 3]| hit(&s, &ray(o, d)).unwrap().uv;
    close(uv([5.0, 0.0, 0.0], [-1.0, 0.0, 0.0]).y, 0.5, 1e-6); // the equator
    close(uv([5.0, 0.0, 0.0], [-1.0, 0.0, 0.0]).x, 0.0, 1e-6); // φ = 0 on +x
    close(uv([0.0, 0.0, -5.0], [0.0, 0.0, 1.0]).x, 0.25, 1e-6); // a quarter turn on -z
    close(uv([-5.0, 0.0, 0.0], [1.0, 0.0, 0.0]).x, 0.5, 1e-6);
    close(uv([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]).x, 0.75, 1e-6);
    close(uv([0.0, 5.0, 0.0], [0.0, -1.0, 0.0]).y, 1.0, 1e-6); // north pole
    close(uv([0.0, -5.0, 0.0], [0.0, 1.0, 0.0]).y, 0.0, 1e-6); // south pole
    let v45 = uv([5.0, 5.0, 0.0], [-1.0, -1.0, 0.0]).y;
    close(v45, 0.75, 1e-5); // latitude 45°
}

#[test]
fn sphere_tangent_and_near_tangent_rays() {
    let s = Sphere::new(1.0).unwrap();
    for k in 0..2000 {
        let angle = k as f32 * 0.0031;
        let (sin, cos) = angle.sin_cos();
        let side = Vec3A::new(cos, sin, 0.0);
        let o = side + Vec3A::Z * 10.0; // exactly tangent (to rounding)
        if let Some(h) = hit(&s, &Ray::new(o, -Vec3A::Z)) {
            assert!(
                h.t.is_finite() && h.normal.is_finite() && (h.normal.length() - 1.0).abs() < 1e-5
            );
            close(h.t, 10.0, 1e-2);
        }
        assert_eq!(
            hit(&s, &Ray::new(side * 1.0002 + Vec3A::Z * 10.0, -Vec3A::Z)),
            None
        );
        let h = hit(&s, &Ray::new(side * 0.9998 + Vec3A::Z * 10.0, -Vec3A::Z)).unwrap();
        let expected = 10.0 - (1.0f64 - 0.9998f64.powi(2)).sqrt();
        close(h.t, expected as f32, 1e-4);
    }
    // A far origin keeps its precision (the discriminant from the distance to the centre).
    let h = hit(&s, &ray([0.0, 0.3, 1e4], [0.0, 0.0, -1.0])).unwrap();
    close(h.t, 1e4 - (1.0f32 - 0.09).sqrt(), 2e-3);
    let miss = hit(&s, &ray([0.0, 1.001, 1e4], [0.0, 0.0, -1.0]));
    assert_eq!(miss, None);
}

// ------------------------------------------------------------------------------------------------
// Cuboid

#[test]
fn cuboid_faces_uv_inside_and_parallel() {
    let c = Cuboid::new(Vec3::new(1.0, 2.0, 3.0)).unwrap();
    let h = Vec3A::new(1.0, 2.0, 3.0);
    for axis in [
        Vec3A::X,
        Vec3A::Y,
        Vec3A::Z,
        -Vec3A::X,
        -Vec3A::Y,
        -Vec3A::Z,
    ] {
        let extent = (axis * h).abs().max_element();
        let hit_out = hit(&c, &Ray::new(axis * 10.0, -axis * 2.0)).unwrap();
        close(hit_out.t, (10.0 - extent) / 2.0, 1e-6);
        assert_eq!(hit_out.normal, axis);
        let hit_in = hit(&c, &Ray::new(Vec3A::ZERO, axis)).unwrap();
        close(hit_in.t, extent, 1e-6);
        assert_eq!(hit_in.normal, axis, "from inside: the far face, outward");
    }
    // uv on the +x face: (y, z) mapped to [0, 1].
    let uv = hit(&c, &ray([5.0, 1.0, -1.5], [-1.0, 0.0, 0.0]))
        .unwrap()
        .uv;
    close(uv.x, 0.75, 1e-6);
    close(uv.y, 0.25, 1e-6);
    // On the -y face: (z, x).
    let uv = hit(&c, &ray([0.5, -5.0, 3.0 * 0.8], [0.0, 1.0, 0.0]))
        .unwrap()
        .uv;
    close(uv.x, 0.9, 1e-6);
    close(uv.y, 0.75, 1e-6);
    // On the +z face: (x, y).
    let uv = hit(&c, &ray([-1.0, 0.0, 5.0], [0.0, 0.0, -1.0]))
        .unwrap()
        .uv;
    close(uv.x, 0.0, 1e-6);
    close(uv.y, 0.5, 1e-6);
    // Parallel to the top face: above misses, just below hits the side, in its plane no NaN.
    assert_eq!(hit(&c, &ray([5.0, 2.001, 0.0], [-1.0, 0.0, 0.0])), None);
    let below = hit(&c, &ray([5.0, 1.999, 0.0], [-1.0, 0.0, 0.0])).unwrap();
    close(below.t, 4.0, 1e-6);
    assert_eq!(below.normal, Vec3A::X);
    if let Some(h) = hit(&c, &ray([5.0, 2.0, 0.0], [-1.0, 0.0, 0.0])) {
        assert!(h.t.is_finite() && h.normal.is_finite());
    }
    // Through an edge and a corner diagonal.
    let corner = hit(&c, &ray([2.0, 3.0, 4.0], [-1.0, -1.0, -1.0])).unwrap();
    close(corner.t, 1.0, 1e-6);
    assert_eq!(corner.normal.length(), 1.0);
}

// ------------------------------------------------------------------------------------------------
// Plane

#[test]
fn plane_hits_both_sides_uv_and_parallel() {
    let floor = Plane::new(Vec3::Y, 1.0).unwrap();
    let from_above = hit(&floor, &ray([2.0, 5.0, 3.0], [0.0, -2.0, 0.0])).unwrap();
    close(from_above.t, 2.0, 1e-6);
    assert_eq!(from_above.normal, Vec3A::Y);
    close(from_above.uv.x, 2.0, 1e-6); // (x, -z) for the floor: not wrapped
    close(from_above.uv.y, -3.0, 1e-6);
    let from_below = hit(&floor, &ray([0.0, -3.0, 0.0], [0.0, 0.5, 0.0])).unwrap();
    close(from_below.t, 8.0, 1e-6);
    assert_eq!(from_below.normal, Vec3A::Y, "not flipped towards the ray");
    assert_eq!(
        hit(&floor, &ray([0.0, 5.0, 0.0], [1.0, 0.0, 0.0])),
        None,
        "parallel"
    );
    assert_eq!(
        hit(&floor, &ray([0.0, 1.0, 0.0], [1.0, 0.0, 0.0])),
        None,
        "in the plane"
    );
    assert_eq!(
        hit(&floor, &ray([0.0, 5.0, 0.0], [0.0, 1.0, 0.0])),
        None,
        "behind"
    );
    assert_eq!(
        hit_in(&floor, &ray([0.0, 5.0, 0.0], [0.0, -1.0, 0.0]), 0.0, 4.0),
        None
    );
    // A tilted plane: hits satisfy n·p = offset, uv are coordinates in the plane's basis.
    let n = Vec3::new(1.0, 2.0, -2.0) / 3.0;
    let p = Plane::new(n * 7.0, -0.5).unwrap();
    let (e1, e2) = p.basis();
    assert!(e1.cross(e2).abs_diff_eq(n, 1e-6) && e1.dot(e2).abs() < 1e-6);
    let mut rng = Rng(17);
    for _ in 0..1000 {
        let r = Ray::new(
            (rng.direction() * 5.0).as_vec3a(),
            (rng.direction() * 3.0).as_vec3a(),
        );
        if let Some(h) = hit(&p, &r) {
            let q = Vec3::from(r.at(h.t));
            close(n.dot(q), -0.5, 1e-6 * (1.0 + q.length()));
            close_v(h.normal, n.into(), 1e-6);
            close_v(
                (n * -0.5 + e1 * h.uv.x + e2 * h.uv.y).into(),
                q.into(),
                1e-6 * (1.0 + q.length()),
            );
        }
    }
}

// ------------------------------------------------------------------------------------------------
// Disk

#[test]
fn disk_hits_uv_and_edges() {
    let d = Disk::new(2.0).unwrap();
    let h = hit(&d, &ray([1.0, 3.0, 0.0], [0.0, -1.0, 0.0])).unwrap();
    close(h.t, 3.0, 1e-6);
    assert_eq!(h.normal, Vec3A::Y);
    close(h.uv.x, 0.5, 1e-6);
    close(h.uv.y, 0.0, 1e-6);
    let h = hit(&d, &ray([0.0, -1.0, -1.5], [0.0, 4.0, 0.0])).unwrap();
    close(h.t, 0.25, 1e-6);
    assert_eq!(h.normal, Vec3A::Y, "from below: still +y");
    close(h.uv.x, 0.75, 1e-6);
    close(h.uv.y, 0.25, 1e-6);
    assert_eq!(hit(&d, &ray([2.01, 1.0, 0.0], [0.0, -1.0, 0.0])), None);
    assert_eq!(
        hit(&d, &ray([0.0, 0.0, 5.0], [0.0, 0.0, -1.0])),
        None,
        "in its plane"
    );
    assert_eq!(
        hit(&d, &ray([0.0, 1.0, 5.0], [0.0, 0.0, -1.0])),
        None,
        "parallel"
    );
    // A fan across the rim: hit exactly inside the circle.
    let mut rng = Rng(19);
    for _ in 0..5000 {
        let (x, z) = (rng.range(-2.2, 2.2), rng.range(-2.2, 2.2));
        let o = DVec3::new(0.3, 2.0, -0.4);
        let dir = DVec3::new(x, 0.0, z) - o;
        let r = Ray::new(o.as_vec3a(), dir.as_vec3a());
        let margin = 2.0 - (x * x + z * z).sqrt();
        if margin.abs() > 1e-5 {
            assert_eq!(hit(&d, &r).is_some(), margin > 0.0, "({x}, {z})");
        }
    }
}

// ------------------------------------------------------------------------------------------------
// Cylinder

#[test]
fn cylinder_side_caps_inside_and_parallel() {
    let c = Cylinder::new(1.0, 2.0).unwrap();
    let side = hit(&c, &ray([5.0, 0.5, 0.0], [-1.0, 0.0, 0.0])).unwrap();
    close(side.t, 4.0, 1e-6);
    close_v(side.normal, Vec3A::X, 1e-6);
    close(side.uv.x, 0.0, 1e-6);
    close(side.uv.y, 0.625, 1e-6);
    let side = hit(&c, &ray([0.0, -1.0, -5.0], [0.0, 0.0, 0.5])).unwrap();
    close(side.t, 8.0, 1e-5);
    close_v(side.normal, -Vec3A::Z, 1e-6);
    close(side.uv.x, 0.25, 1e-6);
    close(side.uv.y, 0.25, 1e-6);
    let top = hit(&c, &ray([0.5, 10.0, 0.0], [0.0, -1.0, 0.0])).unwrap();
    close(top.t, 8.0, 1e-6);
    assert_eq!(top.normal, Vec3A::Y);
    close(top.uv.x, 0.5, 1e-6);
    let bottom = hit(&c, &ray([0.0, -10.0, 0.5], [0.0, 1.0, 0.0])).unwrap();
    close(bottom.t, 8.0, 1e-6);
    assert_eq!(bottom.normal, -Vec3A::Y);
    close(bottom.uv.y, 0.75, 1e-6);
    // From inside: the far surface, outward.
    assert_eq!(
        hit(&c, &ray([0.0; 3], [0.0, 1.0, 0.0])).unwrap().normal,
        Vec3A::Y
    );
    close(
        hit(&c, &ray([0.0; 3], [0.0, 1.0, 0.0])).unwrap().t,
        2.0,
        1e-6,
    );
    let out = hit(&c, &ray([0.0; 3], [0.0, 0.0, 1.0])).unwrap();
    close(out.t, 1.0, 1e-6);
    close_v(out.normal, Vec3A::Z, 1e-6);
    // Parallel to the caps above the top; parallel to the axis outside the radius.
    assert_eq!(hit(&c, &ray([5.0, 2.001, 0.0], [-1.0, 0.0, 0.0])), None);
    assert_eq!(hit(&c, &ray([1.001, 10.0, 0.0], [0.0, -1.0, 0.0])), None);
    let inside_axis = hit(&c, &ray([0.999, 10.0, 0.0], [0.0, -1.0, 0.0])).unwrap();
    assert_eq!(inside_axis.normal, Vec3A::Y);
    // Tangent to the side: hit or miss, never NaN.
    if let Some(h) = hit(&c, &ray([1.0, 0.0, 5.0], [0.0, 0.0, -1.0])) {
        assert!(h.t.is_finite() && h.normal.is_finite());
    }
}

// ------------------------------------------------------------------------------------------------
// Cone

#[test]
fn cone_side_base_apex_and_inside() {
    let c = Cone::new(1.0, 2.0).unwrap();
    // The side at y = 1 has radius 0.5; the normal (h, r, 0)/|..| = (2, 1, 0)/√5 on +x.
    let side = hit(&c, &ray([5.0, 1.0, 0.0], [-1.0, 0.0, 0.0])).unwrap();
    close(side.t, 4.5, 1e-6);
    close_v(side.normal, Vec3A::new(2.0, 1.0, 0.0) / 5f32.sqrt(), 1e-6);
    close(side.uv.x, 0.0, 1e-6);
    close(side.uv.y, 0.5, 1e-6);
    let side = hit(&c, &ray([0.0, 0.5, -5.0], [0.0, 0.0, 2.0])).unwrap();
    close(side.t, (5.0 - 0.75) / 2.0, 1e-6);
    close_v(side.normal, Vec3A::new(0.0, 1.0, -2.0) / 5f32.sqrt(), 1e-6);
    close(side.uv.x, 0.25, 1e-6);
    // The base from below.
    let base = hit(&c, &ray([0.5, -3.0, 0.0], [0.0, 1.0, 0.0])).unwrap();
    close(base.t, 3.0, 1e-6);
    assert_eq!(base.normal, -Vec3A::Y);
    close(base.uv.x, 0.5, 1e-6);
    // Along the axis from below: the base; from above: the apex, with a finite normal.
    let up = hit(&c, &ray([0.0, -1.0, 0.0], [0.0, 1.0, 0.0])).unwrap();
    close(up.t, 1.0, 1e-6);
    assert_eq!(up.normal, -Vec3A::Y);
    let down = hit(&c, &ray([0.0, 5.0, 0.0], [0.0, -1.0, 0.0])).unwrap();
    close(down.t, 3.0, 1e-5);
    assert!(down.normal.is_finite() && (down.normal.length() - 1.0).abs() < 1e-6);
    // From above onto the side: normal has a positive y.
    let top = hit(&c, &ray([0.25, 5.0, 0.0], [0.0, -1.0, 0.0])).unwrap();
    close(top.t, 3.5, 1e-5);
    close_v(top.normal, Vec3A::new(2.0, 1.0, 0.0) / 5f32.sqrt(), 1e-6);
    // From inside, the side and the base.
    let inside = ray([0.0, 0.5, 0.0], [1.0, 0.0, 0.0]);
    close(hit(&c, &inside).unwrap().t, 0.75, 1e-6);
    let inside = ray([0.2, 0.5, 0.0], [0.0, -1.0, 0.0]);
    assert_eq!(hit(&c, &inside).unwrap().normal, -Vec3A::Y);
    close(hit(&c, &inside).unwrap().t, 0.5, 1e-6);
    // Parallel to a generator (A = 0 in the quadratic), from outside into the side.
    // (1, -2) runs along the generator x = (2 - y) / 2; this line crosses the opposite one at
    // (-0.5, 1), runs inside, and leaves through the base at the centre.
    let along = ray([-1.0, 2.0, 0.0], [1.0, -2.0, 0.0]);
    let h = hit(&c, &along).unwrap();
    close(h.t, 0.5, 1e-6);
    close_v(h.normal, Vec3A::new(-2.0, 1.0, 0.0) / 5f32.sqrt(), 1e-6);
    let exit = hit_in(&c, &along, 0.6, INF).unwrap();
    close(exit.t, 1.0, 1e-6);
    assert_eq!(exit.normal, -Vec3A::Y);
    let outside_parallel = ray([2.0, 1.0, 0.0], [-1.0, 2.0, 0.0]); // parallel, outside
    assert_eq!(hit(&c, &outside_parallel), None);
    // Steep lines through the apex (the quadratic's discriminant is zero, up to rounding) enter
    // through the base and leave at the apex.
    let mut rng = Rng(43);
    for _ in 0..5000 {
        let o = Vec3A::new(
            rng.range(-0.5, 0.5) as f32,
            -1.0,
            rng.range(-0.5, 0.5) as f32,
        );
        let r = Ray::new(o, Vec3A::new(0.0, 2.0, 0.0) - o);
        let h = hit(&c, &r).unwrap_or_else(|| panic!("{r:?} missed"));
        close(h.t, 1.0 / 3.0, 1e-6);
        assert_eq!(h.normal, -Vec3A::Y);
        let apex = hit_in(&c, &r, 0.5, INF).unwrap_or_else(|| panic!("{r:?} did not leave"));
        close(apex.t, 1.0, 1e-5);
        assert!(apex.normal.is_finite() && (apex.normal.length() - 1.0).abs() < 1e-6);
    }
    // Parallel to the base just above it hits the side; just below misses.
    assert!(hit(&c, &ray([5.0, 1e-3, 0.0], [-1.0, 0.0, 0.0])).is_some());
    assert_eq!(hit(&c, &ray([5.0, -1e-3, 0.0], [-1.0, 0.0, 0.0])), None);
    assert_eq!(hit(&c, &ray([5.0, 2.001, 0.0], [-1.0, 0.0, 0.0])), None);
}

// ------------------------------------------------------------------------------------------------
// Torus

const BIG: f64 = 1.0;
const SMALL: f64 = 0.3;
const BAND: f64 = 1e-4;

/// Rays along -y from above: a hit exactly when R - r < ρ < R + r, at the analytic height.
#[test]
fn torus_from_above_matches_the_annulus() {
    let t = shape_torus();
    let mut rng = Rng(23);
    let (mut n, mut hits, mut worst) = (0, 0, 0.0f64);
    for i in 0..40_000 {
        // Half the rays within 2e-3 of the two silhouette circles, half anywhere.
        let rho_target = match i % 4 {
            0 => BIG - SMALL + rng.range(-2e-3, 2e-3),
            1 => BIG + SMALL + rng.range(-2e-3, 2e-3),
            _ => rng.range(0.0, BIG + SMALL + 0.1),
        };
        let phi = rng.range(0.0, std::f64::consts::TAU);
        let (x, z) = (
            (rho_target * phi.cos()) as f32,
            (rho_target * phi.sin()) as f32,
        );
        let r = ray([x, 2.0, z], [0.0, -0.7, 0.0]);
        let rho = rho(DVec3::new(x.into(), 0.0, z.into()));
        let margin = SMALL - (rho - BIG).abs();
        let got = hit(&t, &r);
        if margin.abs() < BAND {
            continue;
        }
        n += 1;
        assert_eq!(got.is_some(), margin > 0.0, "ρ = {rho}: {got:?}");
        if let Some(h) = got {
            hits += 1;
            let expected = (2.0 - (SMALL * SMALL - (rho - BIG).powi(2)).sqrt()) / 0.7;
            worst = worst.max((f64::from(h.t) - expected).abs());
            let p = r.at(h.t);
            let tube = Vec3A::new(p.x, 0.0, p.z) * (BIG as f32 / (p.x * p.x + p.z * p.z).sqrt());
            close_v(h.normal, (p - tube) / SMALL as f32, 1e-4);
        }
    }
    assert!(n > 35_000 && hits > 15_000, "{n} rays, {hits} hits");
    println!(
        "torus from above: {n} rays outside the band, {hits} hits, t off by at most {worst:.1e}"
    );
    assert!(worst < 2e-5, "t off by {worst}");
}

/// Rays along -z in the plane y = 0: from outside the first hit is the outer equator; from the
/// centre line (z = 0) the inner equator (grazing as |x| → R - r) or, inside the tube, the outer.
#[test]
fn torus_in_the_equatorial_plane_matches_the_analytic_roots() {
    let t = shape_torus();
    let (inner, outer) = (BIG - SMALL, BIG + SMALL);
    let mut rng = Rng(29);
    let mut checked = 0;
    for i in 0..40_000 {
        let x = match i % 3 {
            0 => (outer + rng.range(-2e-3, 2e-3)) * if i % 2 == 0 { 1.0 } else { -1.0 },
            1 => (inner + rng.range(-2e-3, 2e-3)) * if i % 2 == 0 { 1.0 } else { -1.0 },
            _ => rng.range(-outer - 0.1, outer + 0.1),
        } as f32;
        let ax = f64::from(x).abs();
        if (ax - inner).abs() < BAND || (ax - outer).abs() < BAND {
            continue;
        }
        checked += 1;
        // From z = 3.
        let from_far = hit(&t, &ray([x, 0.0, 3.0], [0.0, 0.0, -1.0]));
        if ax < outer {
            let h = from_far.unwrap_or_else(|| panic!("x = {x}: missed"));
            let z = (outer * outer - ax * ax).sqrt();
            close(h.t, (3.0 - z) as f32, 1e-5);
            close_v(h.normal, Vec3A::new(x, 0.0, z as f32) / outer as f32, 1e-4);
        } else {
            assert_eq!(from_far, None, "x = {x}");
        }
        // From z = 0.
        let from_mid = hit(&t, &ray([x, 0.0, 0.0], [0.0, 0.0, -2.0]));
        if ax < inner {
            let h = from_mid.unwrap_or_else(|| panic!("x = {x}: missed the inner equator"));
            let z = (inner * inner - ax * ax).sqrt();
            close(h.t, (z / 2.0) as f32, 1e-5);
            // On the inner equator the normal points at the axis.
            close_v(
                h.normal,
                -Vec3A::new(x, 0.0, -z as f32) / inner as f32,
                1e-4,
            );
        } else if ax < outer {
            let h = from_mid.unwrap_or_else(|| panic!("x = {x}: no exit from the tube"));
            let z = (outer * outer - ax * ax).sqrt();
            close(h.t, (z / 2.0) as f32, 1e-5);
            close_v(h.normal, Vec3A::new(x, 0.0, -z as f32) / outer as f32, 1e-4);
            assert!(
                h.normal.z < 0.0 || ax > outer - 1e-3,
                "outward along the ray"
            );
        } else {
            assert_eq!(from_mid, None, "x = {x}");
        }
    }
    assert!(checked > 37_000, "{checked}");
}

/// Seen along -z, the torus covers the stadium: within r of the segment from (-R, 0) to (R, 0).
#[test]
fn torus_silhouette_along_z_is_the_stadium() {
    let t = shape_torus();
    let mut rng = Rng(31);
    let (mut checked, mut hits) = (0, 0);
    for i in 0..40_000 {
        let sign = if rng.unit() < 0.5 { 1.0 } else { -1.0 };
        let (x, y) = if i % 2 == 0 {
            // Near the silhouette: a point of the stadium's boundary, pushed in or out along
            // its normal (nx, ny).
            let (px, py, nx, ny) = if rng.unit() < 0.5 {
                (rng.range(-BIG, BIG), sign * SMALL, 0.0, sign)
            } else {
                let a = rng.range(-0.5 * std::f64::consts::PI, 0.5 * std::f64::consts::PI);
                let (nx, ny) = (sign * a.cos(), a.sin());
                (sign * BIG + SMALL * nx, SMALL * ny, nx, ny)
            };
            let push = rng.range(-2e-3, 2e-3);
            (px + nx * push, py + ny * push)
        } else {
            (rng.range(-1.4, 1.4), rng.range(-0.4, 0.4))
        };
        let (x, y) = (x as f32, y as f32);
        let (fx, fy) = (f64::from(x), f64::from(y));
        let margin = SMALL - ((fx.abs() - BIG).max(0.0).powi(2) + fy * fy).sqrt();
        if margin.abs() < BAND {
            continue;
        }
        checked += 1;
        let r = ray([x, y, 4.0], [0.0, 0.0, -1.5]);
        let got = hit(&t, &r);
        assert_eq!(
            got.is_some(),
            margin > 0.0,
            "({x}, {y}): margin {margin}, {got:?}"
        );
        if let Some(h) = got {
            hits += 1;
            let p = at64(&r, h.t);
            assert!(sdf(&Shape::Torus(t), p).abs() < 1e-6, "{p}");
        }
    }
    assert!(checked > 39_000 && hits > 15_000, "{checked} {hits}");
}

/// Lines tangent to random points of the surface, pushed off along the normal by up to ±1e-2:
/// compared with the sampled reference. This covers the saddle region inside the hole, where a
/// tangent line touches the surface and goes on to cross it.
#[test]
fn torus_tangent_lines_match_the_reference() {
    let t = shape_torus();
    let shape = Shape::Torus(t);
    let mut rng = Rng(37);
    let (mut hits, mut misses) = (0, 0);
    for _ in 0..8000 {
        let (phi, theta) = (
            rng.range(0.0, std::f64::consts::TAU),
            rng.range(0.0, std::f64::consts::TAU),
        );
        let radial = DVec3::new(phi.cos(), 0.0, -phi.sin());
        let normal = radial * theta.cos() + DVec3::Y * theta.sin();
        let p = radial * BIG + normal * SMALL;
        let tangent = rng.direction().reject_from(normal).normalize();
        let offset = rng.range(-1e-2, 1e-2);
        let o = p + normal * offset - tangent * 3.0;
        let r = Ray::new(o.as_vec3a(), (tangent * rng.range(0.1, 10.0)).as_vec3a());
        if sdf(&shape, r.origin.as_dvec3()) <= 0.0 {
            continue;
        }
        let (depth, cross) = reference(
            &shape,
            r.origin.as_dvec3(),
            r.dir.as_dvec3(),
            6.0 / r.dir.length() as f64,
        );
        let got = hit(&t, &r);
        if depth.abs() < BAND {
            continue;
        }
        match (depth < 0.0, got) {
            (true, Some(h)) => {
                hits += 1;
                check_surface_hit(&shape, &r, &h);
                let err = (f64::from(h.t) - cross.unwrap()).abs() * f64::from(r.dir.length());
                assert!(err < 1e-5, "first crossing off by {err}: {r:?}");
            }
            (false, None) => misses += 1,
            (true, None) => panic!("missed {r:?}, {depth} deep"),
            (false, Some(h)) => panic!("false hit {h:?} for {r:?}, passing at {depth}"),
        }
    }
    println!("torus tangent lines: {hits} hits, {misses} misses outside the band");
    assert!(hits > 2000 && misses > 2000, "{hits} {misses}");
}

#[test]
fn torus_limits_roots_and_uv() {
    let t = shape_torus();
    let r = ray([0.0, 0.0, 3.0], [0.0, 0.0, -1.0]);
    // The roots along this line: z = ±1.3, ±0.7, i.e. t = 1.7, 2.3, 3.7, 4.3.
    let at = |t_min: f32, t_max: f32| hit_in(&t, &r, t_min, t_max);
    close(at(0.0, INF).unwrap().t, 1.7, 1e-6);
    assert_eq!(at(0.0, 1.7 - 1e-4), None);
    let second = at(1.8, INF).unwrap();
    close(second.t, 2.3, 1e-6);
    close_v(second.normal, -Vec3A::Z, 1e-5); // leaving the tube into the hole
    let third = at(2.4, INF).unwrap();
    close(third.t, 3.7, 1e-6);
    close_v(third.normal, Vec3A::Z, 1e-5);
    close(at(3.8, INF).unwrap().t, 4.3, 1e-6);
    assert_eq!(at(4.4, INF), None);
    assert_eq!(at(1.8, 2.2), None);
    // Non-unit directions: t scales inversely.
    for k in [0.01f32, 100.0] {
        let rk = Ray::new(r.origin, r.dir * k);
        close(hit(&t, &rk).unwrap().t * k, 1.7, 1e-5);
        close(hit_in(&t, &rk, 1.8 / k, INF).unwrap().t * k, 2.3, 1e-5);
    }
    // A far origin.
    let far = hit(&t, &ray([0.0, 0.1, 1000.0], [0.0, 0.0, -1.0])).unwrap();
    close(far.t, 1000.0 - (1.0 + (0.09f32 - 0.01).sqrt()), 1e-3);
    // uv: (angle about y, angle about the tube).
    let uv = |o: [f32; 3], d: [f32; 3]| hit(&t, &ray(o, d)).unwrap().uv;
    let outer_x = uv([3.0, 0.0, 0.0], [-1.0, 0.0, 0.0]);
    close(outer_x.x, 0.0, 1e-6);
    close(outer_x.y, 0.0, 1e-6);
    let top = uv([0.0, 2.0, -1.0], [0.0, -1.0, 0.0]);
    close(top.x, 0.25, 1e-6);
    close(top.y, 0.25, 1e-6);
    let inner = uv([0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]);
    close(inner.x, 0.5, 1e-6);
    close(inner.y, 0.5, 1e-6);
    let bottom = uv([1.0, -2.0, 0.0], [0.0, 1.0, 0.0]);
    close(bottom.y, 0.75, 1e-6);
    // A thin torus far from unit scale.
    let thin = Torus::new(500.0, 0.01).unwrap();
    let h = hit(&thin, &ray([500.0, 10.0, 0.0], [0.0, -1.0, 0.0])).unwrap();
    close(h.t, 9.99, 1e-4);
    close_v(h.normal, Vec3A::Y, 1e-4);
    assert_eq!(
        hit(&thin, &ray([500.0105, 10.0, 0.0], [0.0, -1.0, 0.0])),
        None
    );
}

// ------------------------------------------------------------------------------------------------
// Property test

fn make_shape(kind: usize, scale: f32, aspect: f32) -> Shape {
    match kind {
        0 => Shape::Sphere(Sphere::new(scale).unwrap()),
        1 => Shape::Cuboid(
            Cuboid::new(Vec3::new(
                scale,
                aspect * scale,
                (0.2 + 1.5 * aspect) * scale,
            ))
            .unwrap(),
        ),
        2 => Shape::Disk(Disk::new(scale).unwrap()),
        3 => Shape::Cylinder(Cylinder::new(aspect * scale, scale).unwrap()),
        4 => Shape::Cone(Cone::new(scale, 2.0 * aspect * scale).unwrap()),
        _ => Shape::Torus(Torus::new(scale, 0.99 * aspect * scale).unwrap()),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// Any hit of any ray, random or aimed at the shape, is on the surface, inside the bounds,
    /// with a unit outward normal and uv in the unit square.
    #[test]
    fn random_rays_hit_the_surface_inside_the_bounds(
        kind in 0usize..6,
        scale in 0.01f32..100.0,
        aspect in 0.05f32..0.9,
        origin in prop::array::uniform3(-4.0f32..4.0),
        aim in prop::array::uniform3(-1.2f32..1.2),
        random_dir in prop::array::uniform3(-1.0f32..1.0),
        aimed in any::<bool>(),
        log_len in -2.0f32..2.0,
    ) {
        let shape = make_shape(kind, scale, aspect);
        let o = Vec3A::from(origin) * scale;
        let b = shape.bounds().unwrap();
        let target = b.center() + Vec3A::from(aim) * 0.5 * b.diagonal();
        let d = if aimed { target - o } else { Vec3A::from(random_dir) };
        prop_assume!(d.length() > 1e-3 * scale);
        let r = Ray::new(o, d.normalize() * 10f32.powf(log_len));
        if let Some(h) = hit(&shape, &r) {
            check_surface_hit(&shape, &r, &h);
        }
    }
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
