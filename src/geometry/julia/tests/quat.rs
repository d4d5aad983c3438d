//! The quaternion arithmetic and the derivative recurrence.

use super::*;

#[test]
fn product_is_hamiltons() {
    let (one, i, j, k) = (Q4::ONE, Q4::I, Q4::J, Q4::K);
    let neg = |q: Q4| q.scale(-1.0);
    assert_eq!(i.mul(i), neg(one));
    assert_eq!(j.mul(j), neg(one));
    assert_eq!(k.mul(k), neg(one));
    assert_eq!(i.mul(j), k);
    assert_eq!(j.mul(i), neg(k));
    assert_eq!(j.mul(k), i);
    assert_eq!(k.mul(i), j);
    assert_eq!(i.mul(j).mul(k), neg(one));
    // Against glam's product, converting its (x, y, z, w) order.
    let mut rng = Rng(1);
    for _ in 0..1000 {
        let (a, b) = (rng.quat(2.0), rng.quat(2.0));
        let ga = Quat::from_xyzw(a.i, a.j, a.k, a.r);
        let gb = Quat::from_xyzw(b.i, b.j, b.k, b.r);
        let expected = Q4::from_glam(ga * gb);
        let got = a.mul(b);
        for (x, y) in [
            (got.r, expected.r),
            (got.i, expected.i),
            (got.j, expected.j),
            (got.k, expected.k),
        ] {
            assert!((x - y).abs() < 1e-5, "{a:?} {b:?}: {got:?} vs {expected:?}");
        }
    }
}

#[test]
fn square_is_the_product_with_itself() {
    let mut rng = Rng(2);
    for _ in 0..1000 {
        let z = rng.quat(3.0);
        let (s, p) = (z.square(), z.mul(z));
        let diff = s.add(p.scale(-1.0)).norm2().sqrt();
        assert!(diff <= 2e-6 * z.norm2(), "{z:?}: {s:?} vs {p:?}");
        // |z²| = |z|²: the norm is multiplicative.
        assert!((s.norm2().sqrt() - z.norm2()).abs() <= 2e-6 * z.norm2());
    }
}

/// `z d + d z` is the derivative of the square: exactly the central difference of a quadratic.
#[test]
fn square_derivative_is_the_symmetric_product() {
    let mut rng = Rng(3);
    for _ in 0..1000 {
        let (z, d) = (rng.quat(2.0), rng.quat(1.0));
        let got = to64(z.square_derivative(d));
        let sym = {
            let (a, b) = (mul64(to64(z), to64(d)), mul64(to64(d), to64(z)));
            [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
        };
        let h = 1e-3;
        let (zp, zm) = (to64(z.add(d.scale(h))), to64(z.add(d.scale(-h))));
        let fd = {
            let (a, b) = (mul64(zp, zp), mul64(zm, zm));
            [0, 1, 2, 3].map(|k| (a[k] - b[k]) / (2.0 * f64::from(h)))
        };
        for k in 0..4 {
            assert!((got[k] - sym[k]).abs() < 1e-5, "{z:?} {d:?}");
            // f32 rounding of z ± h d, divided by 2h.
            assert!(
                (got[k] - fd[k]).abs() < 1e-3,
                "{z:?} {d:?}: {got:?} vs {fd:?}"
            );
        }
    }
}

/// Hart's recurrence `z' ← 2 z z'`: its norm is the estimate's running `|z'|` (tracked as a
/// scalar); in a complex slice it is the derivative of the iteration (a finite difference along
/// 1); in general it bounds the true Jacobian `δ ← z δ + δ z` (pushed along the normal's three
/// tangents), which in turn matches finite differences of the iteration along each object axis.
#[test]
fn derivative_recurrence_matches_finite_differences() {
    let mut rng = Rng(4);
    let n = 6;
    for case in 0..400 {
        let complex = case % 2 == 0;
        let mut c = rng.quat(0.5);
        let mut q = rng.quat(0.6);
        if complex {
            (c.j, c.k, q.j, q.k) = (0.0, 0.0, 0.0, 0.0);
        }
        // Quaternion recurrence and the scalar one.
        let (mut z, mut dz, mut dz2) = (q, Q4::ONE, 1.0f32);
        for _ in 0..n {
            dz2 *= 4.0 * z.norm2();
            dz = z.mul(dz).scale(2.0);
            z = z.square().add(c);
        }
        let scalar = dz2.sqrt();
        assert!(
            (dz.norm2().sqrt() - scalar).abs() <= 1e-4 * scalar,
            "{q:?}: |z'| {} vs {scalar}",
            dz.norm2().sqrt()
        );
        let (q64, c64) = (to64(q), to64(c));
        let h = 1e-6;
        let fd_along = |dir: D4| {
            let plus = iterate64([0, 1, 2, 3].map(|k| q64[k] + h * dir[k]), c64, n);
            let minus = iterate64([0, 1, 2, 3].map(|k| q64[k] - h * dir[k]), c64, n);
            [0, 1, 2, 3].map(|k| (plus[k] - minus[k]) / (2.0 * h))
        };
        if complex {
            let fd = fd_along([1.0, 0.0, 0.0, 0.0]);
            let got = to64(dz);
            for k in 0..4 {
                assert!(
                    (got[k] - fd[k]).abs() <= 1e-3 * (1.0 + norm64(fd)),
                    "{q:?} {c:?}: z' {got:?} vs {fd:?}"
                );
            }
        }
        // The Jacobian along the default slice's axes (1, i, j) by the normal's recurrence.
        for axis in [Q4::ONE, Q4::I, Q4::J] {
            let (mut z, mut d) = (q, axis);
            for _ in 0..n {
                d = z.square_derivative(d);
                z = z.square().add(c);
            }
            let fd = fd_along(to64(axis));
            let got = to64(d);
            for k in 0..4 {
                assert!(
                    (got[k] - fd[k]).abs() <= 1e-3 * (1.0 + norm64(fd)),
                    "{q:?} {c:?}: J {got:?} vs {fd:?}"
                );
            }
            assert!(norm64(got) <= f64::from(scalar) * (1.0 + 1e-4));
        }
    }
}
