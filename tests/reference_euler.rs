//! Euler angles against scipy 1.17.1: `tests/data/euler_cases.json` (copied from
//! `shared/reference/`, see `tests/data/README.md`), 24 sequences × 223 cases.
//!
//! For every case: Euler → quaternion (up to sign) and Euler → matrix to 1e-12; matrix → Euler on
//! scipy's canonical branch to 1e-9 modulo 2π, with the same gimbal-lock flag; and quaternion →
//! Euler reproducing the rotation, on the canonical ranges. Run with `--nocapture` to see the
//! worst errors.

use std::collections::BTreeMap;
use std::f64::consts::TAU;

use glam::{DQuat, DVec3};
use inbetween::interp::euler::{
    EulerSeq, euler_from_mat, euler_from_quat, euler_to_mat, euler_to_quat,
};
use inbetween::interp::rotation::{angle_between, mat_from_rows, mat_to_rows};
use serde::Deserialize;

const CASES_PER_SEQUENCE: usize = 223;
const QUAT_TOL: f64 = 1e-12;
const MATRIX_TOL: f64 = 1e-12;
const ANGLE_TOL: f64 = 1e-9;
/// Matrix → Euler for the cases that are not near gimbal lock on purpose (kind
/// `near_gimbal_lock`, where the outer angles are ill-conditioned).
const ANGLE_TOL_AWAY: f64 = 1e-12;
/// Rotation error of quaternion → Euler → quaternion where no gimbal lock is flagged.
const ROUND_TRIP_TOL: f64 = 1e-12;
/// The same at a flagged lock: the third angle is zeroed although the middle angle may be up to
/// 1e-7 off its singular value; scipy's own round trip is off by up to ~8e-10 on this data (meta).
const LOCK_ROUND_TRIP_TOL: f64 = 1e-9;

#[derive(Deserialize)]
struct File {
    meta: Meta,
    sequences: BTreeMap<String, Sequence>,
}

#[derive(Deserialize)]
struct Meta {
    scipy_version: String,
    n_cases_total: usize,
}

#[derive(Deserialize)]
struct Sequence {
    intrinsic: bool,
    proper_euler: bool,
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    kind: String,
    angles: [f64; 3],
    quat_wxyz: [f64; 4],
    matrix: [[f64; 3]; 3],
    euler_from_matrix: [f64; 3],
    gimbal_lock: bool,
}

/// The largest error seen so far and where.
struct Worst {
    what: &'static str,
    err: f64,
    at: String,
}

impl Worst {
    fn new(what: &'static str) -> Self {
        Worst {
            what,
            err: 0.0,
            at: String::from("-"),
        }
    }

    fn see(&mut self, err: f64, at: impl FnOnce() -> String) {
        // NaN counts as the worst possible error.
        if err > self.err || err.is_nan() {
            self.err = err;
            self.at = at();
        }
    }

    fn report(&self, tol: Option<f64>) {
        let tol = tol.map_or_else(|| "info only".to_owned(), |t| format!("tolerance {t:.0e}"));
        println!(
            "  {:<50} {:>10.3e}  ({tol})  at {}",
            self.what, self.err, self.at
        );
    }
}

/// The difference of two angles modulo 2π, in [0, π].
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

#[test]
fn euler_conversions_match_scipy() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/euler_cases.json");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let file: File = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
    assert_eq!(file.meta.scipy_version, "1.17.1");
    assert_eq!(file.sequences.len(), 24, "sequences in the file");

    let mut quat = Worst::new("euler -> quat (up to sign, max |component|)");
    let mut matrix = Worst::new("euler -> matrix (max |entry|)");
    let mut from_matrix = Worst::new("matrix -> euler (max angle, mod 2pi)");
    let mut from_matrix_lock = Worst::new("  of which flagged gimbal lock");
    let mut from_matrix_away = Worst::new("  of which not of kind near_gimbal_lock");
    let mut round_trip = Worst::new("quat -> euler -> quat (rotation angle)");
    let mut round_trip_lock = Worst::new("  same, at scipy's gimbal lock");
    let mut quat_vs_matrix = Worst::new("quat -> euler vs scipy matrix -> euler (mod 2pi)");
    let mut flag_mismatches = Vec::new();
    let mut range_violations = Vec::new();
    let mut quat_flag_differs = 0usize;
    let mut checked = 0usize;
    let mut locked = 0usize;

    for (name, sequence) in &file.sequences {
        let seq: EulerSeq = name.parse().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(seq.to_string(), *name);
        assert!(EulerSeq::ALL.contains(&seq), "{name}");
        assert_eq!(seq.intrinsic, sequence.intrinsic, "{name}");
        assert_eq!(seq.is_proper(), sequence.proper_euler, "{name}");
        assert_eq!(sequence.cases.len(), CASES_PER_SEQUENCE, "{name}");

        for (n, case) in sequence.cases.iter().enumerate() {
            let at = || format!("{name} #{n} ({})", case.kind);
            let angles = DVec3::from_array(case.angles);
            let [w, x, y, z] = case.quat_wxyz;
            let expected_q = DQuat::from_xyzw(x, y, z, w);
            let rows = case.matrix;
            let expected_m = mat_from_rows(rows);
            let expected_e = case.euler_from_matrix;

            // Euler -> quaternion, up to sign.
            let q = euler_to_quat(seq, angles);
            let err = |s: f64| {
                (q.to_array().iter())
                    .zip(expected_q.to_array())
                    .fold(0.0f64, |m, (a, b)| m.max((a - s * b).abs()))
            };
            quat.see(err(1.0).min(err(-1.0)), at);

            // Euler -> matrix.
            let m = euler_to_mat(seq, angles);
            let err = (mat_to_rows(&m).iter().flatten())
                .zip(rows.iter().flatten())
                .fold(0.0f64, |acc, (a, b)| acc.max((a - b).abs()));
            matrix.see(err, at);

            // Matrix -> Euler on scipy's branch, with scipy's flag.
            let e = euler_from_mat(seq, &expected_m);
            let err = (0..3)
                .map(|k| angle_diff(e.angles[k], expected_e[k]))
                .fold(0.0f64, f64::max);
            from_matrix.see(err, at);
            if case.kind != "near_gimbal_lock" {
                from_matrix_away.see(err, at);
            }
            if case.gimbal_lock {
                from_matrix_lock.see(err, at);
                locked += 1;
            }
            if e.gimbal_lock != case.gimbal_lock {
                flag_mismatches.push(at());
            }
            if !seq.is_canonical(e.angles) {
                range_violations.push(format!("{} matrix: {}", at(), e.angles));
            }

            // Quaternion -> Euler: the same rotation, on the canonical ranges.
            let e = euler_from_quat(seq, expected_q);
            let err = angle_between(euler_to_quat(seq, e.angles), expected_q);
            if e.gimbal_lock {
                round_trip_lock.see(err, at);
            } else {
                round_trip.see(err, at);
            }
            if !seq.is_canonical(e.angles) {
                range_violations.push(format!("{} quat: {}", at(), e.angles));
            }
            if e.gimbal_lock == case.gimbal_lock {
                let err = (0..3)
                    .map(|k| angle_diff(e.angles[k], expected_e[k]))
                    .fold(0.0f64, f64::max);
                quat_vs_matrix.see(err, at);
            } else {
                quat_flag_differs += 1;
            }

            checked += 1;
        }
    }

    println!("euler_cases.json: {checked} cases checked ({locked} flagged gimbal lock by scipy)");
    quat.report(Some(QUAT_TOL));
    matrix.report(Some(MATRIX_TOL));
    from_matrix.report(Some(ANGLE_TOL));
    from_matrix_lock.report(Some(ANGLE_TOL));
    from_matrix_away.report(Some(ANGLE_TOL_AWAY));
    round_trip.report(Some(ROUND_TRIP_TOL));
    round_trip_lock.report(Some(LOCK_ROUND_TRIP_TOL));
    quat_vs_matrix.report(None);
    println!(
        "  gimbal-lock flag mismatches (matrix path): {}; quat path flag differs from scipy's matrix path: {quat_flag_differs}",
        flag_mismatches.len()
    );

    assert_eq!(checked, 24 * CASES_PER_SEQUENCE);
    assert_eq!(checked, file.meta.n_cases_total);
    assert!(locked > 0, "the data has gimbal-lock cases");
    assert!(
        quat.err <= QUAT_TOL,
        "euler -> quat: {:e} at {}",
        quat.err,
        quat.at
    );
    assert!(
        matrix.err <= MATRIX_TOL,
        "euler -> matrix: {:e} at {}",
        matrix.err,
        matrix.at
    );
    assert!(
        from_matrix.err <= ANGLE_TOL,
        "matrix -> euler: {:e} at {}",
        from_matrix.err,
        from_matrix.at
    );
    assert!(
        flag_mismatches.is_empty(),
        "gimbal-lock flag differs: {flag_mismatches:?}"
    );
    assert!(
        range_violations.is_empty(),
        "outside the canonical ranges: {range_violations:?}"
    );
    assert!(
        round_trip.err <= ROUND_TRIP_TOL,
        "quat -> euler -> quat: {:e} at {}",
        round_trip.err,
        round_trip.at
    );
    assert!(
        round_trip_lock.err <= LOCK_ROUND_TRIP_TOL,
        "quat -> euler -> quat at gimbal lock: {:e} at {}",
        round_trip_lock.err,
        round_trip_lock.at
    );
}
