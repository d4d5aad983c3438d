//! The interpolation core against reference data computed by scipy 1.17.1 / numpy 2.4.6
//! (tests/data, see tests/data/README.md): slerp, the C2 rotation spline, squad, spherical
//! Bézier, the Kim–Kim–Shin B-spline and the lecture's checks. Quaternions are compared up to
//! sign, as rotation angles between them.

use std::path::PathBuf;

use glam::{DMat3, DQuat, DVec3};
use serde_json::Value;

use inbetween::interp::minimal_acceleration::{MinimalAccelerationSpline, STATIONARITY_TOLERANCE};
use inbetween::interp::quat::{nlerp, slerp};
use inbetween::interp::rotation::{angle_between, is_rotation, mat_from_rows, matrix_lerp};
use inbetween::interp::rotation_curve::{
    RotationCurve, RotationMode, bezier_controls, kks_bspline, spherical_bezier, squad,
    squad_inner_points, squad_inner_points_uniform,
};
use inbetween::interp::rotation_spline::{EndCondition, RotationSpline};

fn load(name: &str) -> Value {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn quat(v: &Value) -> DQuat {
    let a: Vec<f64> = v.as_array().unwrap().iter().map(f).collect();
    DQuat::from_xyzw(a[1], a[2], a[3], a[0])
}

fn vec3(v: &Value) -> DVec3 {
    let a: Vec<f64> = v.as_array().unwrap().iter().map(f).collect();
    DVec3::new(a[0], a[1], a[2])
}

fn mat(v: &Value) -> DMat3 {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_array().unwrap().iter().map(f).collect())
        .collect();
    mat_from_rows([
        [rows[0][0], rows[0][1], rows[0][2]],
        [rows[1][0], rows[1][1], rows[1][2]],
        [rows[2][0], rows[2][1], rows[2][2]],
    ])
}

fn list<'a>(v: &'a Value, key: &str) -> &'a Vec<Value> {
    v[key].as_array().unwrap_or_else(|| panic!("no list {key}"))
}

/// Componentwise distance up to sign.
fn quat_dist(a: DQuat, b: DQuat) -> f64 {
    let d1 = (glam::DVec4::from(a) - glam::DVec4::from(b))
        .abs()
        .max_element();
    let d2 = (glam::DVec4::from(a) + glam::DVec4::from(b))
        .abs()
        .max_element();
    d1.min(d2)
}

#[test]
fn slerp_matches_scipy_on_every_case() {
    let data = load("slerp_cases.json");
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for case in list(&data, "cases") {
        let name = case["name"].as_str().unwrap();
        let q0 = quat(&case["q0_wxyz"]);
        let q1 = quat(&case["q1_wxyz"]);
        let total = f(&case["rotation_angle_q0_to_q1"]);
        let ambiguous = case["ambiguous"].as_bool().unwrap_or(false);
        for (t, (expected, angle)) in list(case, "t").iter().zip(
            list(case, "slerp_wxyz")
                .iter()
                .zip(list(case, "angle_from_q0")),
        ) {
            let t = f(t);
            let got = slerp(q0, q1, t);
            assert!(got.is_finite(), "{name} t={t}: NaN");
            assert!(
                (got.length() - 1.0).abs() < 1e-12,
                "{name} t={t}: norm {}",
                got.length()
            );
            // Rotation angle from q0 grows linearly: t times the total.
            let a = angle_between(q0, got);
            assert!(
                (a - f(angle)).abs() < 1e-9,
                "{name} t={t}: angle {a} vs {}",
                f(angle)
            );
            assert!((a - t * total).abs() < 1e-9, "{name} t={t}");
            if !ambiguous {
                let d = quat_dist(got, quat(expected));
                worst = worst.max(d);
                assert!(d < 1e-12, "{name} t={t}: {got} vs {}", quat(expected));
            }
            checked += 1;
        }
        // Constant angular step on a uniform grid.
        let n = case["uniform_grid_n"].as_u64().unwrap() as usize;
        for (k, step) in list(case, "uniform_step_angles").iter().enumerate() {
            let a = slerp(q0, q1, k as f64 / n as f64);
            let b = slerp(q0, q1, (k + 1) as f64 / n as f64);
            assert!(
                (angle_between(a, b) - f(step)).abs() < 1e-9,
                "{name} step {k}"
            );
            assert!(
                (angle_between(a, b) - total / n as f64).abs() < 1e-9,
                "{name} step {k}"
            );
        }
        // nlerp follows uneven steps, where the reference has them.
        if let Some(steps) = case["nlerp_step_angles_numpy"].as_array() {
            for (k, step) in steps.iter().enumerate() {
                let a = nlerp(q0, q1, k as f64 / n as f64);
                let b = nlerp(q0, q1, (k + 1) as f64 / n as f64);
                // numpy measured these as 2 arccos|dot|, which is only good to about
                // 2 sqrt(2 ε) ≈ 4e-8 near zero angle (its "identical" case shows 2.98e-8 steps
                // between equal quaternions); elsewhere its error is far below 1e-9.
                let tol = if f(step) < 1e-6 { 5e-8 } else { 1e-9 };
                assert!(
                    (angle_between(a, b) - f(step)).abs() < tol,
                    "{name} nlerp step {k}"
                );
            }
        }
    }
    assert_eq!(checked, 33 * 13);
    println!("slerp: {checked} samples, worst componentwise error {worst:.3e}");
}

/// Body angular velocity and acceleration of the spline at time t.
fn spline_at(s: &RotationSpline, t: f64) -> (DQuat, DVec3, DVec3) {
    let times = s.times();
    let i = s.segment_at(t);
    let u = (t - times[i]) / (times[i + 1] - times[i]);
    (
        s.eval(i, u),
        s.angular_velocity(i, u),
        s.angular_acceleration(i, u),
    )
}

#[test]
fn c2_spline_with_chord_ends_reproduces_scipy_rotation_spline() {
    let data = load("spline_cases.json");
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for case in list(&data, "cases") {
        let name = case["name"].as_str().unwrap();
        let times: Vec<f64> = list(case, "key_times").iter().map(f).collect();
        let keys: Vec<DQuat> = list(case, "key_quat_wxyz").iter().map(quat).collect();
        let s = RotationSpline::new(&times, &keys, EndCondition::Chord).unwrap();
        // scipy solves the knot rates by a fixed point of at most 10 iterations to a tolerance of
        // 1e-9; where the keys turn far (two of the four cases) it stops short, and its own
        // angular acceleration then jumps at the knots (the file records the one-sided limits).
        // Our spline is solved to rounding error (its jumps are checked below and in the next
        // test), so it can differ from scipy's by up to scipy's own defect, and no more.
        let scipy_defect = list(case, "interior_knot_continuity")
            .iter()
            .map(|k| f(&k["accel_jump"]).max(f(&k["rate_jump"])))
            .fold(0.0f64, f64::max);
        let samples = list(case, "sample_times");
        assert_eq!(samples.len(), 50);
        let mut case_worst = (0.0f64, 0.0f64, 0.0f64);
        for (k, t) in samples.iter().enumerate() {
            let t = f(t);
            let (q, w, a) = spline_at(&s, t);
            let eq = quat_dist(q, quat(&case["quat_wxyz"][k]));
            let expected_rate = vec3(&case["angular_rate"][k]);
            let expected_acc = vec3(&case["angular_acceleration"][k]);
            let ew = (w - expected_rate).length();
            let ea = (a - expected_acc).length();
            case_worst = (
                case_worst.0.max(eq),
                case_worst.1.max(ew),
                case_worst.2.max(ea),
            );
            assert!(
                eq < 1e-9 + scipy_defect,
                "{name} t={t}: quaternion off by {eq}"
            );
            assert!(
                ew < 1e-9 * (1.0 + expected_rate.length()) + scipy_defect,
                "{name} t={t}: angular rate off by {ew}"
            );
            assert!(
                ea < 1e-9 * (1.0 + expected_acc.length()) + scipy_defect,
                "{name} t={t}: angular acceleration off by {ea}"
            );
        }
        // Where scipy did converge, the two agree to scipy's tolerance outright.
        if scipy_defect < 1e-11 {
            assert!(
                case_worst.0 < 1e-9 && case_worst.1 < 1e-9 && case_worst.2 < 1e-9,
                "{name}: {case_worst:?}"
            );
        }
        for (i, k) in list(case, "interior_knot_continuity").iter().enumerate() {
            let (al, ar) = (
                s.angular_acceleration(i, 1.0),
                s.angular_acceleration(i + 1, 0.0),
            );
            println!(
                "{name} knot {}: scipy's α jump {:.1e}, ours {:.1e}",
                i + 1,
                f(&k["accel_jump"]),
                (al - ar).length()
            );
        }
        println!(
            "{name}: vs scipy worst quat {:.1e}, rate {:.1e}, accel {:.1e} (scipy's own defect {scipy_defect:.1e})",
            case_worst.0, case_worst.1, case_worst.2
        );
        worst = (
            worst.0.max(case_worst.0),
            worst.1.max(case_worst.1),
            worst.2.max(case_worst.2),
        );
    }
    println!(
        "scipy RotationSpline reproduced: worst quat {:.2e}, rate {:.2e}, accel {:.2e}",
        worst.0, worst.1, worst.2
    );
}

#[test]
fn c2_spline_interpolates_is_c2_and_bends_less_than_scipy() {
    let data = load("spline_cases.json");
    for case in list(&data, "cases") {
        let name = case["name"].as_str().unwrap();
        let times: Vec<f64> = list(case, "key_times").iter().map(f).collect();
        let keys: Vec<DQuat> = list(case, "key_quat_wxyz").iter().map(quat).collect();
        let natural = RotationSpline::new(&times, &keys, EndCondition::Natural).unwrap();
        let chord = RotationSpline::new(&times, &keys, EndCondition::Chord).unwrap();
        // Through every key to 1e-9.
        for (i, (&t, &k)) in times.iter().zip(&keys).enumerate() {
            let (q, _, _) = spline_at(&natural, t);
            assert!(
                angle_between(q, k) < 1e-9,
                "{name}: key {i} missed by {}",
                angle_between(q, k)
            );
        }
        // Angular velocity and acceleration continuous at the interior keys.
        let mut jumps = (0.0f64, 0.0f64);
        for i in 1..times.len() - 1 {
            let (wl, wr) = (
                natural.angular_velocity(i - 1, 1.0),
                natural.angular_velocity(i, 0.0),
            );
            let (al, ar) = (
                natural.angular_acceleration(i - 1, 1.0),
                natural.angular_acceleration(i, 0.0),
            );
            jumps = (
                jumps.0.max((wl - wr).length()),
                jumps.1.max((al - ar).length()),
            );
            assert!(
                (wl - wr).length() < 1e-12 * (1.0 + wl.length()),
                "{name}: ω jumps at key {i}"
            );
            assert!(
                (al - ar).length() < 1e-10 * (1.0 + al.length()),
                "{name}: α jumps at key {i}"
            );
        }
        // The bending energy ∫|α|² dt, against scipy's own curve measured the same way, and
        // against the trapezoid rule on scipy's 50 samples.
        let e_natural = natural.acceleration_energy();
        let e_scipy = chord.acceleration_energy();
        let samples: Vec<f64> = list(case, "sample_times").iter().map(f).collect();
        let acc: Vec<f64> = list(case, "angular_acceleration")
            .iter()
            .map(|a| vec3(a).length_squared())
            .collect();
        let e_scipy_samples: f64 = samples
            .windows(2)
            .zip(acc.windows(2))
            .map(|(t, a)| 0.5 * (t[1] - t[0]) * (a[0] + a[1]))
            .sum();
        println!(
            "{name}: ∫|α|² natural {e_natural:.6e}, scipy {e_scipy:.6e} (trapezoid on scipy's samples {e_scipy_samples:.6e}), ratio {:.4}; jumps ω {:.1e} α {:.1e}",
            e_natural / e_scipy,
            jumps.0,
            jumps.1
        );
        assert!(
            e_natural <= e_scipy,
            "{name}: natural spline bends more than scipy's"
        );
        assert!(
            (e_scipy_samples - e_scipy).abs() < 0.1 * e_scipy,
            "{name}: quadrature disagrees"
        );
    }
}

/// The minimal-acceleration spline on scipy's four RotationSpline cases: through the keys, C2,
/// and bending strictly less than both the C2 spline with natural ends and scipy's own curve
/// (the C2 spline with chord ends reproduces it; the trapezoid on scipy's 50 samples agrees).
#[test]
fn minimal_acceleration_bends_less_than_the_c2_spline_and_scipy() {
    let data = load("spline_cases.json");
    let mut single_axis_cases = 0;
    for case in list(&data, "cases") {
        let name = case["name"].as_str().unwrap();
        let times: Vec<f64> = list(case, "key_times").iter().map(f).collect();
        let keys: Vec<DQuat> = list(case, "key_quat_wxyz").iter().map(quat).collect();
        let min = MinimalAccelerationSpline::new(&times, &keys).unwrap();
        for (i, (&t, &k)) in times.iter().zip(&keys).enumerate() {
            let seg = min.segment_at(t);
            let u = (t - times[seg]) / (times[seg + 1] - times[seg]);
            assert!(angle_between(min.eval(seg, u), k) < 1e-9, "{name}: key {i}");
        }
        for i in 1..times.len() - 1 {
            let (wl, wr) = (
                min.angular_velocity(i - 1, 1.0),
                min.angular_velocity(i, 0.0),
            );
            let (al, ar) = (
                min.angular_acceleration(i - 1, 1.0),
                min.angular_acceleration(i, 0.0),
            );
            assert!(
                (wl - wr).length() < 1e-9 * (1.0 + wl.length()),
                "{name}: ω at {i}"
            );
            assert!(
                (al - ar).length() < 1e-9 * (1.0 + al.length()),
                "{name}: α at {i}"
            );
        }
        let e = min.acceleration_energy();
        let e_c2 = RotationSpline::new(&times, &keys, EndCondition::Natural)
            .unwrap()
            .acceleration_energy();
        let e_scipy = RotationSpline::new(&times, &keys, EndCondition::Chord)
            .unwrap()
            .acceleration_energy();
        let r = min.report();
        println!(
            "{name}: ∫|α|² minimal {e:.6e}, C2 natural {e_c2:.6e} (ratio {:.4}), scipy {e_scipy:.6e} (ratio {:.4}); {} iterations, stationarity {:.1e}",
            e / e_c2,
            e / e_scipy,
            r.iterations,
            r.stationarity
        );
        // Keys about one fixed axis (the rotation vectors from the first key all parallel):
        // the C2 spline is already optimal there, elsewhere strictly beaten.
        let logs: Vec<DVec3> = keys
            .iter()
            .map(|k| inbetween::interp::quat::log(keys[0].conjugate() * *k))
            .collect();
        let axis =
            logs.iter().copied().fold(
                DVec3::ZERO,
                |a, l| if l.length() > a.length() { l } else { a },
            );
        let single_axis = logs
            .iter()
            .all(|l| l.cross(axis).length() < 1e-9 * (1.0 + l.length()));
        if single_axis {
            single_axis_cases += 1;
            assert!((e - e_c2).abs() <= 1e-6 * e_c2, "{name}: {e} vs C2 {e_c2}");
        } else {
            assert!(e < e_c2 * (1.0 - 1e-6), "{name}: {e} vs C2 {e_c2}");
        }
        assert!(e < e_scipy, "{name}: {e} vs scipy {e_scipy}");
        assert!(r.stationarity <= STATIONARITY_TOLERANCE);
    }
    assert_eq!(
        single_axis_cases, 1,
        "the reference has one single-axis case"
    );
}

fn uniform_times(n: usize) -> Vec<f64> {
    (0..n).map(|i| i as f64).collect()
}

/// Evaluates per-segment curve data at a global parameter u with one unit per segment.
fn at_global<T>(segments: &[T], u: f64, eval: impl Fn(&T, f64) -> DQuat) -> DQuat {
    let i = (u.floor() as usize).min(segments.len() - 1);
    eval(&segments[i], u - i as f64)
}

#[test]
fn squad_matches_shoemake_reference() {
    let data = load("quat_curves_numpy.json");
    let keys: Vec<DQuat> = list(&data, "keys_wxyz").iter().map(quat).collect();
    let s = squad_inner_points_uniform(&keys);
    for (got, expected) in s.iter().zip(list(&data["squad"], "inner_points_wxyz")) {
        assert!(quat_dist(*got, quat(expected)) < 1e-12);
    }
    let times = uniform_times(keys.len());
    let inner = squad_inner_points(&times, &keys);
    let segments: Vec<usize> = (0..keys.len() - 1).collect();
    let mut worst: f64 = 0.0;
    for (u, expected) in list(&data["squad"], "u")
        .iter()
        .zip(list(&data["squad"], "wxyz"))
    {
        let q = at_global(&segments, f(u), |&i, v| {
            squad(keys[i], keys[i + 1], inner[i][0], inner[i][1], v)
        });
        worst = worst.max(quat_dist(q, quat(expected)));
        // The track mode is the same curve.
        let c = RotationCurve::from_quats(RotationMode::Squad, &times, &keys).unwrap();
        let i = (f(u).floor() as usize).min(keys.len() - 2);
        let qc = c.eval(i, f(u) - i as f64).quat().unwrap();
        assert!(quat_dist(qc, q) < 1e-15);
    }
    assert!(worst < 1e-12, "squad off by {worst}");
}

#[test]
fn spherical_bezier_matches_shoemake_reference() {
    let data = load("quat_curves_numpy.json");
    let keys: Vec<DQuat> = list(&data, "keys_wxyz").iter().map(quat).collect();
    let controls = bezier_controls(&uniform_times(keys.len()), &keys);
    // The reference documents Shoemake's rule for interior keys; its end segments follow an end
    // rule its meta does not state (duplicated end keys, which squad uses, do not reproduce
    // them), so only the interior segments are compared. Their continuity is checked in the
    // unit tests of rotation_curve.
    let interior = 1.0..=(keys.len() - 2) as f64;
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for (u, expected) in list(&data["spherical_bezier"], "u")
        .iter()
        .zip(list(&data["spherical_bezier"], "wxyz"))
    {
        if !interior.contains(&f(u)) {
            continue;
        }
        let q = at_global(&controls, f(u), spherical_bezier);
        worst = worst.max(quat_dist(q, quat(expected)));
        checked += 1;
    }
    assert_eq!(checked, 25);
    assert!(worst < 1e-12, "spherical Bézier off by {worst}");
}

#[test]
fn kks_bspline_matches_reference() {
    let data = load("quat_curves_numpy.json");
    let keys: Vec<DQuat> = list(&data, "keys_wxyz").iter().map(quat).collect();
    let segments: Vec<[DQuat; 4]> = keys.windows(4).map(|w| [w[0], w[1], w[2], w[3]]).collect();
    let mut worst: f64 = 0.0;
    for (s, expected) in list(&data["kks_bspline"], "s")
        .iter()
        .zip(list(&data["kks_bspline"], "wxyz"))
    {
        let q = at_global(&segments, f(s), kks_bspline);
        assert!((q.length() - 1.0).abs() < 1e-14);
        worst = worst.max(quat_dist(q, quat(expected)));
    }
    assert!(worst < 1e-12, "B-spline off by {worst}");
}

#[test]
fn lecture_checks_hold() {
    let data = load("lecture_checks.json");
    // Entry-wise matrix lerp is not a rotation.
    let m = &data["entrywise_matrix_lerp"];
    let a = mat(&m["A"]);
    let b = mat(&m["B_Rx90"]);
    let got = matrix_lerp(&a, &b, f(&m["t"]));
    assert!(
        (got - mat(&m["M"]))
            .abs()
            .to_cols_array()
            .iter()
            .all(|x| *x < 1e-15)
    );
    assert!(
        ((got * got.transpose()) - mat(&m["M_Mt"]))
            .abs()
            .to_cols_array()
            .iter()
            .all(|x| *x < 1e-15)
    );
    assert!((got.determinant() - f(&m["det_M"])).abs() < 1e-15);
    assert!(!is_rotation(&got, 1e-6));
    assert!(!m["is_orthonormal"].as_bool().unwrap());

    // Composition order: Ry90 · Rz90 (z first, then the fixed y) is 120° about (1, 1, 1).
    let rz = DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2);
    let ry = DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2);
    for (key, product) in data["rz90_then_ry90"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| (k.clone(), v))
    {
        let q = if key.starts_with("Ry90 @ Rz90") {
            ry * rz
        } else {
            rz * ry
        };
        let expected = mat(&product["matrix"]);
        assert!(
            (DMat3::from_quat(q) - expected)
                .abs()
                .to_cols_array()
                .iter()
                .all(|x| *x < 1e-15),
            "{key}"
        );
        let (axis, angle) = inbetween::interp::rotation::axis_angle_from_quat(q);
        assert!(
            (angle.to_degrees() - f(&product["angle_deg"])).abs() < 1e-12,
            "{key}"
        );
        assert!((axis - vec3(&product["axis"])).length() < 1e-12, "{key}");
        let about_111 = (axis - DVec3::ONE.normalize()).length() < 1e-12
            && (angle.to_degrees() - 120.0).abs() < 1e-9;
        assert_eq!(
            about_111,
            product["equals_120deg_about_111"].as_bool().unwrap(),
            "{key}"
        );
    }

    // The Hamilton product, in the lecture's form.
    let qc = &data["quaternion_check"];
    let p =
        inbetween::interp::quat::hamilton_product(quat(&qc["q_y90_wxyz"]), quat(&qc["q_z90_wxyz"]));
    assert!(quat_dist(p, quat(&qc["q_y90_times_q_z90_wxyz"])) < 1e-15);
    assert!(quat_dist(p, quat(&qc["expected_wxyz"])) < 1e-15);
}
