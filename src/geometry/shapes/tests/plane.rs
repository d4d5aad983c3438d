//! Tests of the flat shapes: the plane (both sides, uv, parallel rays, tilted) and the disk.

use super::*;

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
