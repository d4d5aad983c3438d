//! Tests of the cone: side, base, apex, rays from inside and along a generator.

use super::*;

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
