//! Tests of the torus against analytic roots and silhouettes and the sampled reference:
//! from above, in the equatorial plane, along z, tangent lines, limits, roots and uv.

use super::*;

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
