//! Tests every shape must pass: bad rays, cost counts, non-unit directions, no holes, grazing
//! rays against the sampled reference, `t` limits, bounds, and the property test of random rays.

use super::*;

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
