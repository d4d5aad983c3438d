//! Tests of the box: faces, uv, rays from inside, parallel rays, edges and corners.

use super::*;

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
