use super::*;
use crate::interp::rotation::angle_between;

fn tumble() -> (Vec<f64>, Vec<DQuat>) {
    let times = vec![0.0, 0.4, 1.5, 1.9, 3.2];
    let keys = vec![
        DQuat::IDENTITY,
        DQuat::from_axis_angle(DVec3::new(1.0, 0.2, 0.0).normalize(), 0.9),
        DQuat::from_axis_angle(DVec3::new(0.0, 1.0, 0.5).normalize(), 2.0),
        -DQuat::from_axis_angle(DVec3::new(-0.3, 0.4, 1.0).normalize(), 1.2),
        DQuat::from_axis_angle(DVec3::Z, 2.8),
    ];
    (times, keys)
}

/// Keys about one fixed axis, unevenly spaced and turning back and forth.
fn single_axis() -> (Vec<f64>, Vec<DQuat>) {
    let axis = DVec3::new(0.3, -1.0, 0.4).normalize();
    let times = vec![0.0, 0.7, 1.1, 2.5, 3.0, 4.2];
    let angles = [0.0, 1.2, 0.4, 2.9, 3.6, 1.0];
    let keys = angles
        .iter()
        .map(|&a| DQuat::from_axis_angle(axis, a))
        .collect();
    (times, keys)
}

fn c2(times: &[f64], keys: &[DQuat]) -> RotationSpline {
    RotationSpline::new(times, keys, EndCondition::Natural).unwrap()
}

#[test]
fn passes_through_the_keys_and_is_c2_with_natural_ends() {
    let (times, keys) = tumble();
    let s = MinimalAccelerationSpline::new(&times, &keys).unwrap();
    for (i, &k) in keys.iter().enumerate() {
        assert!(angle_between(s.sample(times[i]), k) < 1e-9, "key {i}");
    }
    for i in 0..keys.len() - 1 {
        assert!(angle_between(s.eval(i, 0.0), keys[i]) < 1e-12);
        assert!(angle_between(s.eval(i, 1.0), keys[i + 1]) < 1e-12);
    }
    for k in 1..keys.len() - 1 {
        let (wl, wr) = (s.angular_velocity(k - 1, 1.0), s.angular_velocity(k, 0.0));
        let (al, ar) = (
            s.angular_acceleration(k - 1, 1.0),
            s.angular_acceleration(k, 0.0),
        );
        assert!((wl - wr).length() < 1e-10 * (1.0 + wl.length()), "ω at {k}");
        assert!((al - ar).length() < 1e-9 * (1.0 + al.length()), "α at {k}");
    }
    assert!(s.angular_acceleration(0, 0.0).length() < 1e-12);
    assert!(s.angular_acceleration(keys.len() - 2, 1.0).length() < 1e-10);
}

#[test]
fn derivatives_match_finite_differences() {
    let (times, keys) = tumble();
    let s = MinimalAccelerationSpline::new(&times, &keys).unwrap();
    let d = 1e-6;
    for seg in 0..4 {
        let u = 0.61;
        let h = times[seg + 1] - times[seg];
        let a = s.eval(seg, u - d / h);
        let b = s.eval(seg, u + d / h);
        let fd = 2.0 * crate::interp::quat::log(a.conjugate() * b) / (2.0 * d);
        let w = s.angular_velocity(seg, u);
        assert!((fd - w).length() < 1e-7 * (1.0 + w.length()), "{fd} vs {w}");
        let fda =
            (s.angular_velocity(seg, u + d / h) - s.angular_velocity(seg, u - d / h)) / (2.0 * d);
        let acc = s.angular_acceleration(seg, u);
        assert!((fda - acc).length() < 1e-6 * (1.0 + acc.length()));
    }
}

#[test]
fn bends_strictly_less_than_the_c2_spline_off_one_axis() {
    let (times, keys) = tumble();
    let s = MinimalAccelerationSpline::new(&times, &keys).unwrap();
    let (e, e_c2) = (
        s.acceleration_energy(),
        c2(&times, &keys).acceleration_energy(),
    );
    println!(
        "tumble: ∫|α|² {e:.9e} vs C2 {e_c2:.9e}, ratio {:.6}, {} iterations",
        e / e_c2,
        s.report().iterations
    );
    assert!(e < e_c2 * (1.0 - 1e-4), "{e} vs {e_c2}");
    // The solver's own quadrature agrees with the fine one.
    let r = s.report();
    assert!((r.energy - e).abs() < 1e-6 * e, "{} vs {e}", r.energy);
    assert!((r.start_energy - e_c2).abs() < 1e-6 * e_c2);
}

#[test]
fn equals_the_c2_spline_about_one_axis() {
    let (times, keys) = single_axis();
    let s = MinimalAccelerationSpline::new(&times, &keys).unwrap();
    let spline = c2(&times, &keys);
    let (e, e_c2) = (s.acceleration_energy(), spline.acceleration_energy());
    println!("single axis: ∫|α|² {e:.12e} vs C2 {e_c2:.12e}");
    assert!((e - e_c2).abs() <= 1e-6 * e_c2, "{e} vs {e_c2}");
    // And the curves themselves agree.
    for i in 0..=100 {
        let t = 4.2 * i as f64 / 100.0;
        assert!(
            angle_between(s.sample(t), spline.sample(t)) < 1e-8,
            "t = {t}"
        );
    }
}

#[test]
fn two_keys_is_slerp() {
    let a = DQuat::from_axis_angle(DVec3::X, 0.2);
    let b = DQuat::from_axis_angle(DVec3::Y, 1.4);
    let s = MinimalAccelerationSpline::new(&[0.0, 2.0], &[a, b]).unwrap();
    for i in 0..=10 {
        let u = i as f64 / 10.0;
        assert!(angle_between(s.eval(0, u), crate::interp::quat::slerp(a, b, u)) < 1e-13);
    }
    assert!(s.acceleration_energy() < 1e-20);
}

/// The gradient of the discretized objective by central differences of the objective itself
/// (independent of the solver's Jacobian), scaled per unknown by the curvature and the energy:
/// `|∂E/∂x_j| / √(∂²E/∂x_j² · E)`.
fn scaled_fd_gradient(problem: &Problem, x: &[f64]) -> f64 {
    let e0 = problem.energy(x);
    let mut worst: f64 = 0.0;
    let mut y = x.to_vec();
    for j in 0..x.len() {
        if !problem.is_free(j) {
            continue;
        }
        let d = 1e-4 * (1.0 + x[j].abs());
        y[j] = x[j] + d;
        let ep = problem.energy(&y);
        y[j] = x[j] - d;
        let em = problem.energy(&y);
        y[j] = x[j];
        let grad = (ep - em) / (2.0 * d);
        let curv = (ep + em - 2.0 * e0) / (d * d);
        worst = worst.max(grad.abs() / (curv.abs() * e0).sqrt());
    }
    worst
}

#[test]
fn is_stationary_and_the_c2_spline_is_not() {
    let (times, keys) = tumble();
    let sol = solve(&times, &keys, BUBBLES).unwrap();
    let at_min = scaled_fd_gradient(&sol.problem, &sol.x);
    let start = c2_start(&sol.problem, &c2(&times, &keys));
    let at_c2 = scaled_fd_gradient(&sol.problem, &start);
    println!(
        "stationarity: solver {:.2e}, independent {at_min:.2e}; at the C2 spline {at_c2:.2e}",
        sol.report.stationarity
    );
    assert!(sol.report.stationarity <= STATIONARITY_TOLERANCE);
    // Central differences of E with d = 1e-4 carry a truncation error of about d² relative.
    assert!(at_min < 1e-6, "{at_min}");
    assert!(at_c2 > 1e-3, "{at_c2}");
}

#[test]
fn ritz_spaces_are_nested_and_converge() {
    let (times, keys) = tumble();
    let energies: Vec<f64> = (0..=problem::MAX_BUBBLES)
        .map(|b| {
            MinimalAccelerationSpline::with_bubbles(&times, &keys, b)
                .unwrap()
                .acceleration_energy()
        })
        .collect();
    println!("∫|α|² with 0..3 bubbles: {energies:?}");
    for w in energies.windows(2) {
        assert!(w[1] <= w[0] * (1.0 + 1e-12), "{energies:?}");
    }
    let gains: Vec<f64> = energies.windows(2).map(|w| w[0] - w[1]).collect();
    assert!(gains[2] < gains[0], "{gains:?}");
    assert!(
        (energies[BUBBLES] - energies[problem::MAX_BUBBLES]).abs() < 1e-4 * energies[BUBBLES],
        "{energies:?}"
    );
}

#[test]
fn bad_input_is_an_error() {
    let q = DQuat::IDENTITY;
    assert_eq!(
        MinimalAccelerationSpline::new(&[0.0], &[q]),
        Err(SplineError::TooFewKeys(1))
    );
    assert!(MinimalAccelerationSpline::new(&[0.0, 0.0], &[q, q]).is_err());
    assert_eq!(
        MinimalAccelerationSpline::new(
            &[0.0, 1.0],
            &[q, DQuat::from_xyzw(f64::NAN, 0.0, 0.0, 1.0)]
        ),
        Err(SplineError::BadKey { index: 1 })
    );
}

/// Keys drawn at random (as `tests/properties.rs` draws them) on which Gauss–Newton alone
/// crawled: it overshot and oscillated, 100 iterations reached only 1.5e-7 (the first case), and
/// a Jacobian step of 1e-4 left a rounding floor near 1e-9 on the scaled gradient.
#[test]
fn keys_where_gauss_newton_crawled_converge() {
    let cases: [(&[f64], &[[f64; 4]]); 2] = [
        (
            &[
                0.0,
                1.8623520293208278,
                2.1061269353005434,
                2.323631775222632,
                2.7140179300959333,
            ],
            &[
                [
                    -0.7726887392485567,
                    0.3611171567832083,
                    0.42268280906470845,
                    0.3064078233930311,
                ],
                [
                    0.0232148799233744,
                    0.17178368739615354,
                    -0.9203116689390592,
                    -0.35068200140487304,
                ],
                [
                    0.17915464320932267,
                    -0.7604545403127361,
                    -0.6008420401216044,
                    0.16911933288892156,
                ],
                [
                    -0.5719064751638663,
                    0.05097108789410615,
                    -0.7973292599279003,
                    -0.18598651329427066,
                ],
                [
                    -0.20667376916288221,
                    -0.2655260537573118,
                    0.8358938647560481,
                    0.43366267395208696,
                ],
            ],
        ),
        (
            &[
                0.0,
                1.9326071072467481,
                2.1802921793937293,
                2.567532157416677,
            ],
            &[
                [
                    0.5104899241220896,
                    -0.410173211076729,
                    0.11949193771656906,
                    -0.7462436941814435,
                ],
                [
                    -0.5073477409638598,
                    0.575355108945186,
                    -0.07119319259536562,
                    0.6375706217177987,
                ],
                [
                    -0.8542971354839186,
                    -0.4114589200775543,
                    0.17643583475663863,
                    0.26409914351680874,
                ],
                [
                    0.5466678349307478,
                    0.3766020452996487,
                    -0.7355053448184988,
                    0.13548824846336657,
                ],
            ],
        ),
    ];
    for (times, keys) in cases {
        let keys: Vec<DQuat> = keys
            .iter()
            .map(|&[x, y, z, w]| DQuat::from_xyzw(x, y, z, w))
            .collect();
        let sol = solve(times, &keys, BUBBLES).unwrap();
        println!("{:?}", sol.report);
        assert!(sol.report.stationarity <= STATIONARITY_TOLERANCE);
        assert!(sol.report.iterations <= 20, "{:?}", sol.report);
        assert!(sol.report.energy < sol.report.start_energy);
        // Stationary by an independent measure too.
        assert!(scaled_fd_gradient(&sol.problem, &sol.x) < 1e-6);
    }
}
