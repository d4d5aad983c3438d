//! The sphere tracer: against dense marching, from inside, bad rays, non-unit directions.

use super::*;

/// 2000 seeded rays from outside the bounding sphere: wherever dense marching (steps of 1e-4)
/// finds the estimate below ε, the tracer hits no farther than `threshold` beyond that first
/// crossing; and every hit lies in the bounds.
#[test]
fn sphere_tracing_never_passes_the_first_crossing() {
    let start = Instant::now();
    for (c, n, slice, seed) in [
        (THIN, 12, turned_slice(), 11),
        (DENDRITE, 20, JuliaSlice::default(), 12),
    ] {
        let j = Julia::new(JuliaParams {
            slice,
            ..params(c, n)
        })
        .unwrap();
        let bounds = j.bounds().unwrap();
        let rays = rays_at(&j, seed, 2000);
        let results: Vec<_> = rays
            .par_iter()
            .map(|r| {
                let mut cost = Cost::default();
                let traced = j.intersect(r, 0.0, INF, &mut cost);
                (
                    traced.map(|h| (h.t, r.at(h.t), h.t * r.dir.length())),
                    dense(&j, r, 1e-4),
                )
            })
            .collect();
        let (mut hits, mut worst, mut earlier) = (0, 0.0f32, 0);
        for (r, (traced, reference)) in rays.iter().zip(&results) {
            match (traced, reference) {
                (Some((_, p, d)), Some(d_ref)) => {
                    hits += 1;
                    worst = worst.max(d - d_ref);
                    // The tracer can find a dip below ε thinner than the dense step.
                    earlier += usize::from(*d < d_ref - 1e-4);
                    assert!(contains(&bounds, *p), "{p} outside {bounds:?}");
                }
                (None, Some(d_ref)) => panic!("{r:?}: missed the crossing at {d_ref}"),
                (Some((t, ..)), None) => {
                    // Not seen by the dense march: only a dip thinner than its step.
                    let p = r.at(*t);
                    assert!(contains(&bounds, p));
                    earlier += 1;
                }
                (None, None) => {}
            }
        }
        println!(
            "{c:?}, {n} iterations: {} rays, {hits} hits, worst overshoot {worst:.2e} \
             (threshold 1e-3), {earlier} hits before the dense crossing",
            rays.len()
        );
        assert!(hits > 1500, "{hits}");
        assert!(worst <= j.params().threshold, "overshoot {worst}");
    }
    println!("first crossings: {:?}", start.elapsed());
}

/// 160×120 pinhole images of the hit mask: the tracer against dense marching (steps of 1e-4
/// within 0.02 of the set), with and without the pixel-footprint ε.
#[test]
fn silhouettes_agree_with_dense_marching() {
    let start = Instant::now();
    let (w, h) = (160, 120);
    let rays: Vec<Ray> = (0..h)
        .flat_map(|y| (0..w).map(move |x| pinhole(w, h, x, y, EYE, FOV)))
        .collect();
    for (c, n, pixel_angle) in [(THIN, 12, FOV / h as f32), (DENDRITE, 20, 0.0)] {
        let j = Julia::new(JuliaParams {
            pixel_angle,
            ..params(c, n)
        })
        .unwrap();
        let bounds = j.bounds().unwrap();
        let masks: Vec<(bool, bool)> = rays
            .par_iter()
            .map(|r| {
                let traced = hit(&j, r);
                if let Some(hit) = traced {
                    assert!(contains(&bounds, r.at(hit.t)));
                }
                (traced.is_some(), dense_near(&j, r, 1e-4, 0.02).is_some())
            })
            .collect();
        let agree = masks.iter().filter(|(a, b)| a == b).count();
        let hits = masks.iter().filter(|(a, _)| *a).count();
        let share = agree as f32 / masks.len() as f32;
        println!(
            "{c:?}, {n} iterations, pixel angle {pixel_angle:.2e}: {hits} of {} pixels hit, \
             {agree} agree with the dense march ({:.3} %)",
            masks.len(),
            100.0 * share
        );
        assert!(hits > 3000, "{hits}");
        assert!(share >= 0.995, "{share}");
    }
    println!("silhouettes: {:?}", start.elapsed());
}

#[test]
fn rays_that_miss_the_bounding_sphere_cost_only_the_sphere_test() {
    let j = julia(THIN, 12);
    let mut rng = Rng(13);
    let mut cost = Cost::default();
    for _ in 0..1000 {
        // A line passing the origin at more than the radius, from either side.
        let u = rng.direction();
        let side = rng
            .direction()
            .reject_from(u)
            .normalize_or(u.any_orthonormal_vector());
        let pass = side * j.radius() * rng.range(1.001, 2.0);
        let r = Ray::new(pass - u * rng.range(-5.0, 5.0), u * rng.range(0.1, 10.0));
        assert_eq!(j.intersect(&r, 0.0, INF, &mut cost), None);
        assert!(!j.occluded(&r, 0.0, INF, &mut cost));
    }
    assert_eq!(
        cost,
        Cost {
            nodes: 0,
            primitives: 2000,
            steps: 0
        }
    );
    // Hits count their steps.
    let r = pinhole(1, 1, 0, 0, EYE, FOV);
    let mut cost = Cost::default();
    assert!(j.intersect(&r, 0.0, INF, &mut cost).is_some());
    assert!(cost.steps > 3 && cost.primitives == 1, "{cost:?}");
}

/// From inside the bounding sphere (outside the set) the hit is the one of the same line from
/// outside; from inside the set it is where the ray leaves; and a ray leaving a hit point from
/// just above the surface, as a shadow ray does, goes back to the eye unoccluded.
#[test]
fn rays_starting_inside() {
    let j = julia(THIN, 12);
    let eps = j.params().threshold;
    let mut rng = Rng(14);
    let (mut same, mut exits) = (0, 0);
    for r in rays_at(&j, 15, 400) {
        let Some(h) = hit(&j, &r) else { continue };
        let d = r.dir.length();
        // Start halfway between the sphere and the hit.
        let (_, _, d0, _) = chord(&j, &r).unwrap();
        let t_start = 0.5 * (d0 / d + h.t);
        if j.distance_estimate(r.at(t_start)) < 2.0 * eps {
            continue;
        }
        let inner = Ray::new(r.at(t_start), r.dir);
        let h2 = hit(&j, &inner).expect("the same surface");
        let gap = (r.at(h.t) - inner.at(h2.t)).length();
        assert!(gap < 2.0 * eps, "{gap}");
        same += 1;
    }
    // Origins inside the set.
    while exits < 200 {
        let o = rng.direction() * rng.range(0.0, j.radius());
        if j.distance_estimate(o) >= 0.0 {
            continue;
        }
        let r = Ray::new(o, rng.direction() * rng.range(0.5, 2.0));
        let h = hit(&j, &r).expect("every ray leaves the set");
        let p = r.at(h.t);
        assert!(h.t > 0.0 && j.distance_estimate(p) >= eps);
        assert!(p.length() <= j.radius());
        exits += 1;
    }
    // Back to the eye from just above the surface (the integrator's offset, 2e-4 (1 + |p|∞)).
    let (mut back, mut blocked) = (0, 0);
    for y in 0..40 {
        for x in 0..40 {
            let r = pinhole(40, 40, x, y, EYE, FOV);
            let Some(h) = hit(&j, &r) else { continue };
            let p = r.at(h.t);
            let facing = if h.normal.dot(r.dir) > 0.0 {
                -h.normal
            } else {
                h.normal
            };
            let o = p + facing * (2e-4 * (1.0 + p.abs().max_element()));
            let to_eye = EYE - o;
            back += 1;
            blocked +=
                usize::from(j.occluded(&Ray::new(o, to_eye), 0.0, 0.999, &mut Cost::default()));
        }
    }
    println!(
        "inside: {same} from inside the sphere, {exits} from inside the set; {blocked} of {back} ways back to the eye blocked"
    );
    assert!(same > 250 && back > 500, "{same} {back}");
    assert!(blocked * 200 <= back, "{blocked} of {back}");
}

#[test]
fn occluded_agrees_with_intersect() {
    let j = Julia::new(JuliaParams {
        slice: turned_slice(),
        ..params(SMOOTH, 8)
    })
    .unwrap();
    let mut hits = 0;
    for r in rays_at(&j, 16, 500) {
        let h = hit(&j, &r);
        assert_eq!(j.occluded(&r, 0.0, INF, &mut Cost::default()), h.is_some());
        if let Some(h) = h {
            hits += 1;
            assert!(!j.occluded(&r, 0.0, h.t * 0.999, &mut Cost::default()));
            assert_eq!(
                j.intersect(&r, 0.0, h.t * 0.999, &mut Cost::default()),
                None
            );
            // t_min beyond the hit: the next hit, if any, is farther.
            if let Some(h2) = j.intersect(&r, h.t * 1.01, INF, &mut Cost::default()) {
                assert!(h2.t > h.t * 1.01);
            }
        }
    }
    assert!(hits > 300, "{hits}");
}

/// Scaling the direction by k scales t by 1/k and keeps the hit point and the normal.
#[test]
fn non_unit_directions_give_the_same_hit_point() {
    let j = Julia::new(JuliaParams {
        slice: turned_slice(),
        pixel_angle: 1e-3,
        ..params(THIN, 12)
    })
    .unwrap();
    let (mut checked, mut same, mut worst) = (0, 0, 0.0f32);
    let eps = j.params().threshold;
    for r in rays_at(&j, 17, 300) {
        let Some(h) = hit(&j, &r) else { continue };
        let p = r.at(h.t);
        for k in [1e-3, 0.37, 3.0, 1e3] {
            let scaled = Ray::new(r.origin, r.dir * k);
            let h2 = hit(&j, &scaled).expect("the same line");
            let p2 = scaled.at(h2.t);
            // The direction rounds differently, and the march may then take its last step
            // into the surface (at most about ε) from elsewhere.
            let gap = (p2 - p).length();
            worst = worst.max(gap);
            assert!(gap < eps, "{k}: {p} vs {p2}");
            assert!((h2.t * k - h.t).abs() * r.dir.length() < eps);
            if gap < 1e-5 {
                same += 1;
                assert!(angle_deg(h2.normal, h.normal) < 0.1);
            }
            checked += 1;
        }
    }
    println!("non-unit directions: {same} of {checked} hit points within 1e-5, worst {worst:.1e}");
    assert!(
        checked > 800 && same * 10 > checked * 9,
        "{same} of {checked}"
    );
}

#[test]
fn degenerate_rays_miss_without_panicking() {
    let j = julia(THIN, 12);
    let nan = f32::NAN;
    let good = Ray::new(Vec3A::new(0.0, 0.1, 3.0), Vec3A::new(0.01, -0.03, -1.0));
    assert!(hit(&j, &good).is_some());
    for r in [
        Ray::new(good.origin, Vec3A::new(nan, 0.0, -1.0)),
        Ray::new(Vec3A::new(nan, 0.0, 3.0), good.dir),
        Ray::new(good.origin, Vec3A::ZERO),
        Ray::new(good.origin, Vec3A::new(0.0, 0.0, -1e-25)),
        Ray::new(good.origin, Vec3A::new(0.0, 0.0, -INF)),
        Ray::new(Vec3A::new(0.0, 0.0, INF), good.dir),
    ] {
        assert_eq!(hit(&j, &r), None, "{r:?}");
        assert!(!j.occluded(&r, 0.0, INF, &mut Cost::default()));
    }
    for (lo, hi) in [(nan, INF), (0.0, nan), (0.0, 0.0), (2.0, 1.0), (-1.0, -0.5)] {
        assert_eq!(
            j.intersect(&good, lo, hi, &mut Cost::default()),
            None,
            "{lo} {hi}"
        );
    }
    // The ray starts at t = 0 whatever t_min says.
    let from_zero = hit(&j, &good);
    assert_eq!(
        j.intersect(&good, -1.0, INF, &mut Cost::default()),
        from_zero
    );
    // Huge but finite rays.
    for r in [
        Ray::new(Vec3A::new(3e38, 0.0, 0.0), Vec3A::new(-3e38, 0.0, 1e-3)),
        Ray::new(Vec3A::new(1e30, 0.0, 0.0), Vec3A::new(-1.0, 0.0, 0.0)),
    ] {
        if let Some(h) = hit(&j, &r) {
            assert!(h.t.is_finite() && h.normal.is_finite() && h.uv.is_finite());
        }
    }
    // Estimates and normals anywhere, inside or far away, are finite.
    for p in [Vec3A::ZERO, Vec3A::splat(1e20), Vec3A::new(0.0, 0.0, 1e-30)] {
        assert!(!j.distance_estimate(p).is_nan());
        assert!(j.normal(p).is_finite());
        assert!((0.0..=1.0).contains(&j.ambient_occlusion(p, Vec3A::Y)));
    }
}

/// The over-relaxed march's hits are refined onto the crossing of `d = ε`: the hit point is in
/// the shell (`d < ε`), and a point [`REFINE_TOLERANCE`]` · ε` before it along the ray is outside
/// it (`d ≥ ε`) but for a dip that thin (at least 99 % of hits on each set).
#[test]
fn hits_are_refined_onto_the_crossing() {
    for (c, n, seed) in [(SMOOTH, 10, 21), (THIN, 12, 22), (DENDRITE, 20, 23)] {
        let j = julia(c, n);
        let eps = j.params().threshold;
        let rays = rays_at(&j, seed, 2000);
        let (mut hits, mut outside_before) = (0, 0);
        for r in &rays {
            let Some((t, p)) = j.hit_point(r, 0.0, INF, &mut Cost::default()) else {
                continue;
            };
            hits += 1;
            assert!(j.distance_estimate(p) < eps, "{r:?}: {p} not in the shell");
            let u = r.dir.normalize();
            let before = p - u * (REFINE_TOLERANCE * eps * 1.01);
            outside_before += usize::from(j.distance_estimate(before) >= eps);
            assert!(t > 0.0);
        }
        println!("{c:?}: {hits} hits, {outside_before} with the point 0.1 ε before outside");
        assert!(hits > 1000, "{hits}");
        assert!(
            outside_before * 100 >= hits * 99,
            "{outside_before} of {hits}"
        );
    }
}
