//! Formulas of time against the lecture's reference data (tests/data/lecture_checks.json): the
//! bouncing ball `|sin(ω t + θ0)| e^(−k t)`, and a clock whose hands turn from one `seconds`
//! variable, fed through the same rotation machinery a scene uses.

use std::path::PathBuf;

use glam::{DQuat, DVec3};
use inbetween::interp::expr::{Formula, FormulaError, VectorFormula};
use inbetween::interp::rotation::angle_between;

fn lecture() -> serde_json::Value {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/lecture_checks.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn bouncing_ball_matches_numpy() {
    let data = lecture();
    let ball = &data["bouncing_ball_numpy"];
    let (omega, theta0, k) = (
        ball["omega"].as_f64().unwrap(),
        ball["theta0"].as_f64().unwrap(),
        ball["k"].as_f64().unwrap(),
    );
    // The scene writes the constants into the formula; the variable is t alone.
    let src = format!("abs(sin({omega:?}*t + {theta0:?})) * exp(-{k:?}*t)");
    let f = Formula::parse(&src, &["t"]).unwrap();
    let ts = ball["t"].as_array().unwrap();
    let ys = ball["y"].as_array().unwrap();
    assert_eq!(ts.len(), 31);
    for (t, y) in ts.iter().zip(ys) {
        let (t, y) = (t.as_f64().unwrap(), y.as_f64().unwrap());
        let got = f.try_eval(&[t]).unwrap();
        assert!((got - y).abs() <= 1e-12, "t = {t}: {got} vs {y}");
    }
    // As a translate: [0, height, 0].
    let v = VectorFormula::<3>::parse(&format!("[0, {src}, 0]"), &["t"]).unwrap();
    let p = v.eval(&[0.1]);
    assert_eq!(p[0], 0.0);
    assert!((p[1] - ys[1].as_f64().unwrap()).abs() <= 1e-12);
}

#[test]
fn clock_hands_turn_from_one_seconds_variable() {
    // Angles in degrees, clockwise seen from +z: negative about z.
    let vars = ["t", "seconds"];
    let hands =
        VectorFormula::<3>::parse("[-6*seconds, -seconds/10, -seconds/120]", &vars).unwrap();
    let rot = |deg: f64| DQuat::from_axis_angle(DVec3::Z, deg.to_radians());
    // 3:15:30 is 11730 s after 12:00:00.
    let s = 3.0 * 3600.0 + 15.0 * 60.0 + 30.0;
    let [second, minute, hour] = hands.eval(&[0.0, s]);
    // The second hand points at 6 (180°), the minute hand a little past 3, the hour hand a
    // little past 3.
    assert!(angle_between(rot(second), rot(-180.0)) < 1e-12);
    assert!(angle_between(rot(minute), rot(-(15.5 * 6.0))) < 1e-12);
    assert!(angle_between(rot(hour), rot(-(3.0 + 15.5 / 60.0) * 30.0)) < 1e-12);
    // The minute hand sweeps 360° an hour: past 180° without any key in between.
    let [_, m0, _] = hands.eval(&[0.0, 0.0]);
    let [_, m1, _] = hands.eval(&[0.0, 3600.0]);
    assert!(((m0 - m1).abs() - 360.0).abs() < 1e-9);
}

#[test]
fn bad_formulas_are_errors_not_panics() {
    for (src, needle) in [
        ("sin(t", "never closed"),
        ("speed * t", "speed"),
        ("t +", ""),
        ("", ""),
    ] {
        match Formula::parse(src, &["t"]) {
            Ok(_) => panic!("{src:?} parsed"),
            Err(e) => assert!(e.to_string().contains(needle), "{src:?}: {e}"),
        }
    }
    // A formula that parses but leaves the reals is an error at evaluation, naming the time.
    let f = Formula::parse("ln(t)", &["t"]).unwrap();
    assert!(matches!(
        f.try_eval(&[-1.0]),
        Err(FormulaError::NonFinite { .. })
    ));
    assert!(VectorFormula::<3>::parse("[t, t]", &["t"]).is_err());
}
