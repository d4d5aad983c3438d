//! Normals by both methods, uv, ambient occlusion; the shape under an instance in the TLAS.

use super::*;

/// The analytic normal is the gradient of the potential `2⁻ⁿ ln|z_n|` (checked against its
/// central differences in f64 at fixed n), and agrees with central differences of the
/// estimate: the two differ by the term `ε ∇ln|∇G|` of the estimate's own gradient (its level
/// set ε is offset from the potential's), small on smooth surfaces and vanishing with ε.
#[test]
fn normals_by_both_methods_agree() {
    let potential = |j: &Julia, p: glam::DVec3, n: u32| {
        let [ax, ay, az] = j.slice.axes.map(to64);
        let o = to64(j.slice.origin);
        let q = [0, 1, 2, 3].map(|k| o[k] + p.x * ax[k] + p.y * ay[k] + p.z * az[k]);
        norm64(iterate64(q, to64(j.c), n)).ln() / 2f64.powi(n as i32)
    };
    let escape_step = |j: &Julia, p: Vec3A| {
        let (mut z, mut n) = (j.slice.map(p), 0);
        while n < j.params().iterations && z.norm2() <= j.escape2 {
            z = z.square().add(j.c);
            n += 1;
        }
        n
    };
    for (c, n, threshold, limit) in [(THIN, 12, 1e-3, None), (SMOOTH, 8, 1e-4, Some(2.0))] {
        let j = Julia::new(JuliaParams {
            threshold,
            slice: turned_slice(),
            ..params(c, n)
        })
        .unwrap();
        let (mut to_potential, mut to_estimate) = (Vec::new(), Vec::new());
        for y in 0..50 {
            for x in 0..50 {
                let r = pinhole(50, 50, x, y, EYE, FOV);
                let Some(h) = hit(&j, &r) else { continue };
                let p = r.at(h.t);
                let steps = escape_step(&j, p);
                let e = 1e-5;
                let p64 = p.as_dvec3();
                let g = [glam::DVec3::X, glam::DVec3::Y, glam::DVec3::Z]
                    .map(|a| potential(&j, p64 + a * e, steps) - potential(&j, p64 - a * e, steps));
                let g = glam::DVec3::from_array(g).normalize().as_vec3a();
                to_potential.push(angle_deg(h.normal, g));
                to_estimate.push(angle_deg(
                    h.normal,
                    central_difference_normal(&j, p, 0.25 * threshold),
                ));
            }
        }
        let count = to_potential.len();
        let worst_potential = quantile(&mut to_potential, 1.0);
        let median = quantile(&mut to_estimate, 0.5);
        let p99 = quantile(&mut to_estimate, 0.99);
        let within_2 = to_estimate.iter().filter(|&&a| a < 2.0).count() as f32 / count as f32;
        println!(
            "{c:?}, ε {threshold}: {count} points; analytic vs the potential's differences: \
             worst {worst_potential:.3}°; vs the estimate's: median {median:.2}°, 99 % {p99:.2}°, \
             {:.1} % under 2°",
            100.0 * within_2
        );
        assert!(count > 800);
        assert!(worst_potential < 0.5, "{worst_potential}");
        if let Some(limit) = limit {
            assert!(
                median < 0.5 && p99 < limit && within_2 > 0.99,
                "{median} {p99} {within_2}"
            );
        } else {
            // The thin set at ε = 1e-3: most points, not the striations.
            assert!(median < 10.0, "{median}");
        }
    }
}

#[test]
fn uv_and_normals_are_well_formed() {
    let j = julia(DENDRITE, 20);
    let mut uvs = Vec::new();
    for r in rays_at(&j, 18, 500) {
        let Some(h) = hit(&j, &r) else { continue };
        assert!((h.normal.length() - 1.0).abs() < 1e-5);
        assert!(
            (0.0..=1.0).contains(&h.uv.x) && (0.0..=1.0).contains(&h.uv.y),
            "{:?}",
            h.uv
        );
        // u about +y, v from +y, of the normal.
        let n = h.normal;
        let v = n.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
        assert!((h.uv.y - v).abs() < 1e-4, "{} vs {v}", h.uv.y);
        let u = (-n.z).atan2(n.x).rem_euclid(std::f32::consts::TAU) / std::f32::consts::TAU;
        let du = (h.uv.x - u).abs();
        assert!(du.min(1.0 - du) < 1e-4, "{} vs {u}", h.uv.x);
        uvs.push(h.uv);
    }
    assert!(uvs.len() > 300);
    // The normals face the rays that found them, mostly (they point out of the set).
    let facing = rays_at(&j, 18, 500)
        .iter()
        .filter_map(|r| hit(&j, r).map(|h| h.normal.dot(r.dir) < 0.0))
        .filter(|&f| f)
        .count();
    assert!(
        facing as f32 > 0.95 * uvs.len() as f32,
        "{facing} of {}",
        uvs.len()
    );
}

/// In [0, 1]; 1 on the ball (c = 0, in `c_zero_is_the_unit_ball`); in the folds of a fractal
/// the estimate along the normal grows slower than the probe distance.
#[test]
fn ambient_occlusion_darkens_creases() {
    let j = julia(THIN, 12);
    let shape = Shape::Julia(j.clone());
    let mut values = Vec::new();
    for y in 0..40 {
        for x in 0..40 {
            let r = pinhole(40, 40, x, y, EYE, FOV);
            let Some(h) = hit(&j, &r) else { continue };
            let p = r.at(h.t);
            let ao = j.ambient_occlusion(p, h.normal);
            assert!((0.0..=1.0).contains(&ao), "{ao}");
            assert_eq!(shape.ambient_occlusion(p, h.normal), ao);
            values.push(ao);
        }
    }
    let n = values.len() as f32;
    let mean = values.iter().sum::<f32>() / n;
    let dark = values.iter().filter(|&&a| a < 0.5).count() as f32 / n;
    let open = values.iter().filter(|&&a| a > 0.9).count() as f32 / n;
    println!(
        "ambient occlusion: mean {mean:.3}, {:.1} % under 0.5, {:.1} % over 0.9",
        100.0 * dark,
        100.0 * open
    );
    assert!(mean > 0.3 && mean < 0.95, "{mean}");
    assert!(dark > 0.02 && open > 0.1, "{dark} {open}");
    // Other shapes: no occlusion of their own.
    let sphere = Shape::Sphere(Sphere::new(1.0).unwrap());
    assert_eq!(sphere.ambient_occlusion(Vec3A::X, Vec3A::X), 1.0);
}

/// Through the TLAS, scaled, turned and moved: the world hit is the object hit carried over,
/// with the same t (object rays are not renormalized).
#[test]
fn instanced_in_the_tlas() {
    let j = julia(SMOOTH, 8);
    let shapes = vec![
        Shape::Julia(j.clone()),
        Shape::Sphere(Sphere::new(0.5).unwrap()),
    ];
    let world_from_object = Affine3A::from_scale_rotation_translation(
        Vec3::new(2.0, 2.0, 0.5),
        Quat::from_rotation_y(0.6),
        Vec3::new(1.0, -0.5, 0.0),
    );
    let instances = vec![
        Instance::new(0, 0, world_from_object).unwrap(),
        Instance::new(1, 0, Affine3A::from_translation(Vec3::new(-6.0, 0.0, 0.0))).unwrap(),
    ];
    let accel = Accel::build(&shapes, &instances);
    assert!(matches!(accel.shape_of(0), Some(Shape::Julia(_))));
    assert!(matches!(accel.shape_of(1), Some(Shape::Sphere(_))));
    assert!(accel.shape_of(2).is_none());
    let world_bounds = instances[0].world_bounds(&j.bounds().unwrap());
    let mut hits = 0;
    let mut rng = Rng(19);
    for _ in 0..300 {
        let target = Vec3A::new(1.0, -0.5, 0.0) + rng.direction() * 1.5;
        let o = Vec3A::new(1.0, -0.5, 6.0) + rng.direction();
        let r = Ray::new(o, target - o);
        let object_ray = instances[0].ray_to_object(&r);
        let direct = hit(&j, &object_ray);
        let world = accel.closest_hit(&r, 0.0, INF, &mut Cost::default());
        assert_eq!(world.is_some(), direct.is_some());
        if let (Some(w), Some(d)) = (world, direct) {
            hits += 1;
            assert_eq!(w.t, d.t);
            assert_eq!(w.instance, 0);
            let p = r.at(w.t);
            assert!((instances[0].point_to_world(object_ray.at(d.t)) - p).length() < 1e-4);
            assert!(contains(&world_bounds, p));
            let n = instances[0].normal_to_world(d.normal);
            assert!((w.normal - n).length() < 1e-6, "{} vs {n}", w.normal);
        }
    }
    assert!(hits > 100, "{hits}");
}
