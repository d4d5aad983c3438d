//! Tests of the sphere: axes, inside, uv, tangent and near-tangent rays.

use super::*;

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
