//! Tests of the cylinder: side, caps, rays from inside, parallel and tangent rays.

use super::*;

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
