//! Unit tests of `expr`.

use super::*;
use proptest::prelude::*;

fn f(src: &str, vars: &[&str]) -> Formula {
    Formula::parse(src, vars).unwrap_or_else(|e| panic!("{src}: {e}"))
}

fn ev(src: &str, t: f64) -> f64 {
    f(src, &["t"]).eval(&[t])
}

fn err(src: &str, vars: &[&str]) -> FormulaError {
    match Formula::parse(src, vars) {
        Ok(_) => panic!("`{src}` parsed"),
        Err(e) => e,
    }
}

fn assert_close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol * b.abs().max(1.0), "{a} vs {b}");
}

#[test]
fn formula_is_send_sync_clone() {
    fn check<T: Send + Sync + Clone + 'static>() {}
    check::<Formula>();
    check::<VectorFormula<3>>();
}

#[test]
fn bouncing_ball_matches_rust_f64_math() {
    // The lecture's bouncing ball; the reference values are numpy's, in
    // shared/reference/lecture_checks.json (`bouncing_ball_numpy`), checked by an
    // integration test. Here: against Rust's own f64 math.
    let (omega, theta0, k) = (9.42477796076938, 0.0, 0.8);
    let ball = f(
        "abs(sin(w*t + theta0)) * exp(-k*t)",
        &["t", "w", "theta0", "k"],
    );
    for i in 0..=30 {
        let t = i as f64 * 0.1;
        let want = (omega * t + theta0).sin().abs() * (-k * t).exp();
        let got = ball.eval(&[t, omega, theta0, k]);
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "t = {t}: {got} vs {want}"
        );
        // The same operations in the same order: the same bits.
        assert_eq!(got.to_bits(), want.to_bits(), "t = {t}");
        assert!(ball.try_eval(&[t, omega, theta0, k]).is_ok());
    }
    // The constants inlined, as a scene would write it.
    let inline = f("abs(sin(9.42477796076938*t)) * exp(-0.8*t)", &["t"]);
    for i in 0..=30 {
        let t = i as f64 * 0.1;
        assert_close(
            inline.eval(&[t]),
            (omega * t).sin().abs() * (-0.8 * t).exp(),
            1e-12,
        );
    }
}

#[test]
fn clock_hands_from_one_seconds_variable() {
    let vars = ["seconds"];
    let second = f("-6*seconds", &vars);
    let minute = f("-seconds/10", &vars);
    let hour = f("-seconds/120", &vars);
    for (s, want) in [
        (0.0, [0.0, 0.0, 0.0]),
        (15.0, [-90.0, -1.5, -0.125]),
        (60.0, [-360.0, -6.0, -0.5]),
        (3600.0, [-21600.0, -360.0, -30.0]),
        (43200.0, [-259200.0, -4320.0, -360.0]),
    ] {
        assert_eq!(
            [second.eval(&[s]), minute.eval(&[s]), hour.eval(&[s])],
            want,
            "{s}"
        );
    }
    let hands =
        VectorFormula::<3>::parse("[-6*seconds, -seconds/10, -seconds/120]", &vars).unwrap();
    assert_eq!(hands.eval(&[60.0]), [-360.0, -6.0, -0.5]);
    assert_eq!(hands.try_eval(&[43200.0]), Ok([-259200.0, -4320.0, -360.0]));
}

#[test]
fn values_follow_the_order_of_the_variable_list() {
    // exmex sorts variables alphabetically; the caller's order wins.
    let g = f("100*z + 10*a + m", &["z", "m", "a"]);
    assert_eq!(g.eval(&[1.0, 2.0, 3.0]), 100.0 + 30.0 + 2.0);
    // Unused variables are fine.
    let g = f("2*frame", &["t", "frame", "seconds"]);
    assert_eq!(g.eval(&[9.0, 4.0, 7.0]), 8.0);
    assert!(g.uses("frame") && !g.uses("t"));
    assert!(f("sin(pi/2) + e", &["t"]).is_constant());
    assert_eq!(g.variables(), ["t", "frame", "seconds"]);
    assert_eq!(g.source(), "2*frame");
    // Names that start like functions or constants are whole names.
    let g = f(
        "minutes + e_scale + pi2 + sinx",
        &["minutes", "e_scale", "pi2", "sinx"],
    );
    assert_eq!(g.eval(&[1.0, 2.0, 3.0, 4.0]), 10.0);
}

#[test]
fn functions_and_constants_exist() {
    for name in UNARY_FUNCTIONS {
        let arg = if *name == "acosh" { 1.5 } else { 0.5 };
        let v = ev(&format!("{name}({arg})"), 0.0);
        assert!(v.is_finite(), "{name}");
    }
    assert_close(
        ev(
            "abs(-2) + signum(-3) + floor(2.7) + round(2.5) + ceil(2.1) + trunc(-2.7)",
            0.0,
        ),
        2.0 - 1.0 + 2.0 + 3.0 + 3.0 - 2.0,
        0.0,
    );
    assert_close(
        ev(
            "fract(2.25) + sqrt(16) + cbrt(27) + exp(0) + ln(e) + log(E) + log2(8) + log10(1000)",
            0.0,
        ),
        0.25 + 4.0 + 3.0 + 1.0 + 1.0 + 1.0 + 3.0 + 3.0,
        1e-15,
    );
    assert_close(
        ev(
            "sin(pi/6) + cos(PI) + tan(π/4) + asin(1) + acos(1) + atan(1)",
            0.0,
        ),
        0.5 - 1.0 + 1.0 + std::f64::consts::FRAC_PI_2 + std::f64::consts::FRAC_PI_4,
        1e-15,
    );
    assert_close(
        ev(
            "sinh(1) + cosh(1) - tanh(0) + asinh(0) + acosh(1) + atanh(0)",
            0.0,
        ),
        std::f64::consts::E,
        1e-15,
    );
    assert_close(ev("tau - TAU + τ", 0.0), std::f64::consts::TAU, 0.0);
    assert_close(
        ev("atan2(1, -1)", 0.0),
        3.0 * std::f64::consts::FRAC_PI_4,
        1e-15,
    );
    assert_eq!(ev("min(t, 2) + max(t, 2)", 5.0), 7.0);
    assert_eq!(ev("mod(t, 3)", -1.0), 2.0);
    assert_eq!(ev("mod(7.5, 2)", 0.0), 1.5);
}

#[test]
fn precedence_and_nesting() {
    let t = 0.5;
    for (src, want) in [
        ("1 + 2*3^2", 19.0),
        ("2^-1", 0.5),
        ("2^-t*3", 2f64.powf(-t) * 3.0),
        ("-t*3", -1.5),
        ("--t", t),
        ("3 - -t", 3.5),
        ("10 - 4 - 3", 3.0),
        ("10 - 4 + 3", 9.0),
        ("12 / 3 / 2", 2.0),
        ("12 / 3 * 2", 8.0),
        ("(t + 1)^2", 2.25),
        ("-(t^2)", -0.25),
        ("(-t)^2", 0.25),
        ("(2^3)^2", 64.0),
        ("2^(3^2)", 512.0),
        ("sin(t)^2 + cos(t)^2", 1.0),
        ("max(0, min(t, 1))", 0.5),
        ("max(0, min(t*4, 1))", 1.0),
        ("min(max(t, 1), max(t, 2))", 1.0),
        ("max(min(t, 1), -min(3, 2)) * 2", 1.0),
        ("atan2(sin(t), cos(t))", t),
        ("-max(1, t)", -1.0),
        ("max(1, t)^2", 1.0),
        ("2 * (3 + max(1, 2 * (t + 1)))", 12.0),
        ("1.5e1 + 2E-1 + .5 + 4.", 15.0 + 0.2 + 0.5 + 4.0),
        (" \t t \n * 2 ", 1.0),
        // exmex 0.21 alone gives t + sin(3), -t, and a parentheses error for these.
        ("sin(t + 1 + 2)", (t + 1.0 + 2.0).sin()),
        ("abs(-t * 1 * 1)", t),
        ("sin(2*3*t)", (6.0 * t).sin()),
        ("max(0, min(t, 1)) + min(max(t, 1), 2)", 1.5),
        // Left to right within a level, as Rust: (1e16 + 1) - 1e16 is 0 in f64.
        ("1e16 + 1 - 1e16", 0.0),
        ("1e16 - 1e16 + 1", 1.0),
    ] {
        assert_close(ev(src, t), want, 1e-15);
    }
    // Long formulas (past exmex's 32 on-stack nodes) still evaluate correctly.
    let long = (1..=100)
        .map(|i| format!("{i}*t"))
        .collect::<Vec<_>>()
        .join(" + ");
    assert_close(ev(&long, 2.0), 2.0 * 5050.0, 1e-15);
    let nested = format!("{}t{}", "(".repeat(2000), ")".repeat(2000));
    assert_eq!(ev(&nested, 3.0), 3.0);
}

#[test]
fn errors_say_what_and_where() {
    let vars = ["t", "frame"];
    let e = err("sin(x)", &vars);
    assert_eq!(
        e,
        FormulaError::UnknownName {
            name: "x".into(),
            what: "name",
            column: 5,
            allowed: "allowed variables: t, frame; constants: pi, tau, e".into()
        }
    );
    assert_eq!(
        e.to_string(),
        "column 5: unknown name `x`; allowed variables: t, frame; constants: pi, tau, e"
    );
    let e = err("2 * sine(t)", &vars);
    assert!(
        e.to_string()
            .starts_with("column 5: unknown function `sine`; functions: abs, signum, sin"),
        "{e}"
    );
    let cases: &[(&str, usize, &str)] = &[
        ("2t", 2, "missing operator between `2` and `t`"),
        ("2 (t)", 3, "missing operator"),
        ("sin t", 1, "function `sin` must be followed by `(`"),
        ("sin(t", 4, "never closed"),
        ("t)", 2, "unmatched `)`"),
        ("(t))", 4, "unmatched `)`"),
        ("()", 2, "empty parentheses"),
        ("t +", 4, "the formula ends after `+`"),
        ("* t", 1, "`*` needs a value on its left"),
        ("t * / 2", 5, "`/` cannot follow `*`"),
        ("t ** 2", 4, "`**` is not an operator"),
        ("min(t)", 6, "`min` takes 2 arguments, found 1"),
        ("min(t, 1, 2)", 9, "found more"),
        ("sin(t, 1)", 6, "`sin` takes 1 argument"),
        ("t, 1", 2, "`,` outside a function call"),
        ("max(t, )", 8, "missing second argument"),
        ("-t^2", 1, "a sign before a power is ambiguous"),
        ("2 * -sin(t)^2", 5, "a sign before a power is ambiguous"),
        ("2^3^2", 4, "chained powers are ambiguous"),
        ("2^(3)^t", 6, "chained powers are ambiguous"),
        ("1e", 2, "missing operator between `1` and `e`"),
    ];
    for &(src, column, msg) in cases {
        match err(src, &vars) {
            FormulaError::Syntax { column: c, message } => {
                assert_eq!(c, column, "{src}: {message}");
                assert!(message.contains(msg), "{src}: {message}");
            }
            other => panic!("{src}: {other:?}"),
        }
    }
    assert_eq!(
        err("t % 2", &vars),
        FormulaError::UnexpectedChar {
            found: '%',
            column: 3
        }
    );
    assert_eq!(
        err("{t}", &vars),
        FormulaError::UnexpectedChar {
            found: '{',
            column: 1
        }
    );
    assert_eq!(
        err("t + α", &vars),
        FormulaError::UnexpectedChar {
            found: 'α',
            column: 5
        }
    );
    assert_eq!(
        err(" . ", &vars),
        FormulaError::UnexpectedChar {
            found: '.',
            column: 2
        }
    );
    assert_eq!(
        err("1e999", &vars),
        FormulaError::InvalidNumber {
            text: "1e999".into(),
            column: 1
        }
    );
    assert_eq!(err("", &vars), FormulaError::Empty);
    assert_eq!(err("  \n", &vars), FormulaError::Empty);
    assert!(matches!(
        err(&"1+".repeat(3000), &vars),
        FormulaError::TooLong { .. }
    ));
    // Bad variable lists.
    assert!(matches!(
        err("t", &["sin"]),
        FormulaError::InvalidVariable { .. }
    ));
    assert!(matches!(
        err("t", &["e"]),
        FormulaError::InvalidVariable { .. }
    ));
    assert!(matches!(
        err("t", &["t", "t"]),
        FormulaError::InvalidVariable { .. }
    ));
    assert!(matches!(
        err("t", &["2t"]),
        FormulaError::InvalidVariable { .. }
    ));
    assert!(matches!(
        err("t", &["a b"]),
        FormulaError::InvalidVariable { .. }
    ));
    assert!(matches!(
        err("t", &[""]),
        FormulaError::InvalidVariable { .. }
    ));
    let many: Vec<String> = (0..17).map(|i| format!("v{i}")).collect();
    let many: Vec<&str> = many.iter().map(String::as_str).collect();
    assert_eq!(
        err("v0", &many),
        FormulaError::TooManyVariables { count: 17, max: 16 }
    );
    assert!(Formula::parse("v0 + v15", &many[..16]).is_ok());
}

#[test]
fn non_finite_results_are_reported() {
    let g = f("sqrt(t - 2) + frame", &["t", "frame"]);
    let e = g.try_eval(&[0.5, 12.0]).unwrap_err();
    match &e {
        FormulaError::NonFinite { value, formula, at } => {
            assert!(value.is_nan());
            assert_eq!(formula, "sqrt(t - 2) + frame");
            assert_eq!(at, &[("t".to_owned(), 0.5), ("frame".to_owned(), 12.0)]);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        e.to_string(),
        "formula `sqrt(t - 2) + frame` gave NaN at t = 0.5, frame = 12"
    );
    assert_eq!(g.try_eval(&[3.0, 1.0]), Ok(2.0));
    let e = f("1/t", &["t"]).try_eval(&[0.0]).unwrap_err();
    assert!(e.to_string().contains("gave inf"), "{e}");
    let v = VectorFormula::<2>::parse("[t, ln(t)]", &["t"]).unwrap();
    let e = v.try_eval(&[-1.0]).unwrap_err();
    assert!(
        matches!(&e, FormulaError::Component { index: 1, .. }),
        "{e}"
    );
    assert!(
        e.to_string()
            .starts_with("component 1: formula `ln(t)` gave NaN at t = -1"),
        "{e}"
    );
}

#[test]
#[should_panic(expected = "takes 2 values (t, frame), got 1")]
fn eval_with_the_wrong_number_of_values_panics() {
    f("t", &["t", "frame"]).eval(&[1.0]);
}

#[test]
fn vector_formulas() {
    let vars = ["t"];
    let v = VectorFormula::<3>::parse("[0, abs(sin(6*t + 0.3)) * exp(-0.4*t), 0]", &vars).unwrap();
    let t = 0.7f64;
    assert_eq!(
        v.eval(&[t]),
        [0.0, (6.0 * t + 0.3).sin().abs() * (-0.4 * t).exp(), 0.0]
    );
    let v = VectorFormula::<3>::parse("  [max(t, 1), atan2(t, 1), min(2, max(t, 0))]  ", &vars)
        .unwrap();
    assert_eq!(v.eval(&[0.5]), [1.0, 0.5f64.atan2(1.0), 0.5]);
    assert!(!v.is_constant());
    assert_eq!(v.components().len(), 3);
    let c =
        VectorFormula::<4>::parse("[-0.291 + 0.05*cos(t), -0.399, 0.339, 0.437]", &vars).unwrap();
    assert_eq!(c.eval(&[0.0])[0], -0.291 + 0.05);
    assert!(
        VectorFormula::<2>::parse("[1, 2]", &[])
            .unwrap()
            .is_constant()
    );
    let e = VectorFormula::<3>::parse("[1, 2]", &vars).unwrap_err();
    assert_eq!(
        e,
        FormulaError::ComponentCount {
            expected: 3,
            found: 2
        }
    );
    assert_eq!(e.to_string(), "expected 3 components, found 2");
    assert_eq!(
        VectorFormula::<3>::parse("[]", &vars).unwrap_err(),
        FormulaError::ComponentCount {
            expected: 3,
            found: 0
        }
    );
    assert_eq!(
        VectorFormula::<2>::parse("[1, 2, 3]", &vars).unwrap_err(),
        FormulaError::ComponentCount {
            expected: 2,
            found: 3
        }
    );
    assert_eq!(
        VectorFormula::<3>::parse("1, 2, 3", &vars).unwrap_err(),
        FormulaError::MissingBrackets
    );
    assert_eq!(
        VectorFormula::<3>::parse("[1, 2, 3] + 1", &vars).unwrap_err(),
        FormulaError::MissingBrackets
    );
    // Columns count from the start of the whole text.
    let e = VectorFormula::<3>::parse("[t, 2t, 0]", &vars).unwrap_err();
    match e {
        FormulaError::Component { index: 1, source } => {
            assert_eq!(
                *source,
                syntax(
                    6,
                    "missing operator between `2` and `t` (multiplication is written out: `2*t`, not `2t`)"
                )
            );
        }
        other => panic!("{other:?}"),
    }
    let e = VectorFormula::<3>::parse("[t, , 0]", &vars).unwrap_err();
    assert_eq!(
        e,
        FormulaError::Component {
            index: 1,
            source: Box::new(FormulaError::Empty)
        }
    );
    assert_eq!(
        VectorFormula::<2>::parse("[(t, 1]", &vars).unwrap_err(),
        syntax(2, "this `(` is never closed")
    );
    assert_eq!(
        VectorFormula::<2>::parse("[t), 1]", &vars).unwrap_err(),
        syntax(3, "unmatched `)`")
    );
    let e = VectorFormula::<3>::parse("[1, [2], 3]", &vars).unwrap_err();
    assert_eq!(
        e,
        FormulaError::Component {
            index: 1,
            source: Box::new(FormulaError::UnexpectedChar {
                found: '[',
                column: 5
            })
        }
    );
}

/// Timing of one evaluation; run with
/// `cargo test --release --lib -- interp::expr::tests::eval_timing --ignored --nocapture`.
#[test]
#[ignore]
fn eval_timing() {
    let ball = f(
        "abs(sin(w*t + theta0)) * exp(-k*t)",
        &["t", "w", "theta0", "k"],
    );
    let hand = f("-seconds/10", &["seconds"]);
    let n = 1_000_000;
    for (name, g, vals) in [
        (
            "bouncing ball",
            &ball,
            vec![0.0, 9.42477796076938, 0.0, 0.8],
        ),
        ("clock hand", &hand, vec![0.0]),
    ] {
        let mut vals = vals;
        let start = std::time::Instant::now();
        let mut acc = 0.0;
        for i in 0..n {
            vals[0] = i as f64 * 1e-6;
            acc += g.eval(std::hint::black_box(&vals));
        }
        let ns = start.elapsed().as_nanos() as f64 / n as f64;
        println!("{name}: {ns:.1} ns per eval (checksum {acc})");
    }
    let start = std::time::Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        let t = std::hint::black_box(i as f64 * 1e-6);
        acc += (9.42477796076938 * t).sin().abs() * (-0.8 * t).exp();
    }
    println!(
        "native Rust: {:.1} ns (checksum {acc})",
        start.elapsed().as_nanos() as f64 / n as f64
    );
}

// ---- property tests: no input makes parse panic ----

fn token_soup() -> impl Strategy<Value = String> {
    let atoms = prop::sample::select(vec![
        "t", "frame", "x", "1", "2.5", ".5", "4.", "1e3", "1e", "e", "pi", "π", "(", ")", ",", "+",
        "-", "*", "/", "^", "**", " ", "sin", "atan2", "min", "max", "mod", "abs", "exp", "log2",
        "[", "]", "{", "}", "0", "9", ".", "E", "sinh", "_", "é", "😀",
    ]);
    prop::collection::vec(atoms, 0..40).prop_map(|v| v.concat())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn parse_never_panics_on_arbitrary_text(s in any::<String>()) {
        let _ = Formula::parse(&s, &["t", "frame"]);
        let _ = VectorFormula::<3>::parse(&s, &["t", "frame"]);
        let _ = VectorFormula::<3>::parse(&format!("[{s}]"), &["t"]);
    }

    #[test]
    fn parse_never_panics_on_token_soup(s in token_soup(), t in -10.0f64..10.0) {
        if let Ok(g) = Formula::parse(&s, &["t", "frame"]) {
            let _ = g.eval(&[t, 3.0]);
            let _ = g.try_eval(&[t, 3.0]);
        }
        let _ = VectorFormula::<2>::parse(&format!("[{s}, {s}]"), &["t", "frame"]);
    }
}

// ---- differential test: exmex (behind the rewriting) against a direct evaluation ----

#[derive(Clone, Debug)]
enum Node {
    Num(f64),
    Var,
    Neg(Box<Node>),
    Bin(u8, Box<Node>, Box<Node>),
    Pow(Box<Node>, u8),
    Call(&'static str, Box<Node>),
    Call2(&'static str, Box<Node>, Box<Node>),
}

/// Exact trees (integers, `+ - *`, signs, `abs min max`, depth 4: every intermediate is an
/// integer below 2^53, so any evaluation order gives the same bits) or general ones.
fn node(exact: bool) -> impl Strategy<Value = Node> {
    let leaf = prop_oneof![(0u8..10).prop_map(|n| Node::Num(n as f64)), Just(Node::Var)];
    let depth = if exact { 4 } else { 5 };
    leaf.prop_recursive(depth, 40, 2, move |inner| {
        let ops: Vec<u8> = if exact {
            vec![b'+', b'-', b'*']
        } else {
            vec![b'+', b'-', b'*', b'/']
        };
        let calls: Vec<&'static str> = if exact {
            vec!["abs"]
        } else {
            vec!["sin", "cos", "abs", "atan"]
        };
        let pow_max = if exact { 1 } else { 4 };
        // Exponent 0 means no power.
        prop_oneof![
            inner.clone().prop_map(|n| Node::Neg(Box::new(n))),
            (prop::sample::select(ops), inner.clone(), inner.clone())
                .prop_map(|(o, a, b)| Node::Bin(o, Box::new(a), Box::new(b))),
            (inner.clone(), 0u8..pow_max).prop_map(|(a, k)| if k == 0 {
                a
            } else {
                Node::Pow(Box::new(a), k)
            }),
            (prop::sample::select(calls), inner.clone())
                .prop_map(|(c, a)| Node::Call(c, Box::new(a))),
            (
                prop::sample::select(vec!["min", "max"]),
                inner.clone(),
                inner
            )
                .prop_map(|(c, a, b)| Node::Call2(c, Box::new(a), Box::new(b))),
        ]
    })
}

/// The value and a bound on its absolute rounding error (running error analysis with one
/// `EPSILON` per operation and per libm call); `None` when a division is ill-conditioned.
fn value(n: &Node, t: f64) -> Option<(f64, f64)> {
    const U: f64 = f64::EPSILON;
    Some(match n {
        Node::Num(v) => (*v, 0.0),
        Node::Var => (t, 0.0),
        Node::Neg(a) => {
            let (a, ea) = value(a, t)?;
            (-a, ea)
        }
        Node::Bin(op, a, b) => {
            let (a, ea) = value(a, t)?;
            let (b, eb) = value(b, t)?;
            let (r, e) = match op {
                b'+' => (a + b, ea + eb),
                b'-' => (a - b, ea + eb),
                b'*' => (a * b, ea * b.abs() + eb * a.abs() + ea * eb),
                _ => {
                    if b.abs() <= 2.0 * eb || b == 0.0 {
                        return None;
                    }
                    let r = a / b;
                    (r, (ea + r.abs() * eb) / (b.abs() - eb))
                }
            };
            (r, e + U * r.abs())
        }
        Node::Pow(a, k) => {
            let (a, ea) = value(a, t)?;
            let r = a.powf(*k as f64);
            let bound = (a.abs() + ea).powi(*k as i32) - a.abs().powi(*k as i32);
            (r, bound + 2.0 * U * r.abs())
        }
        Node::Call(c, a) => {
            let (a, ea) = value(a, t)?;
            match *c {
                "sin" => (a.sin(), ea + U),
                "cos" => (a.cos(), ea + U),
                "atan" => (a.atan(), ea + U),
                _ => (a.abs(), ea),
            }
        }
        Node::Call2(c, a, b) => {
            let (a, ea) = value(a, t)?;
            let (b, eb) = value(b, t)?;
            (if *c == "min" { a.min(b) } else { a.max(b) }, ea.max(eb))
        }
    })
}

/// (text, precedence): 1 for `+ -`, 2 for `* /`, 3 for `^`, 4 for atoms, and 0 for a signed
/// term, which takes parentheses as a left operand and as the base of `^`.
fn render(n: &Node) -> (String, u8) {
    let paren = |s: String| format!("({s})");
    match n {
        Node::Num(v) => (format!("{v}"), 4),
        Node::Var => ("t".into(), 4),
        Node::Neg(a) => {
            let (s, p) = render(a);
            (format!("-{}", if p >= 4 { s } else { paren(s) }), 0)
        }
        Node::Bin(op, a, b) => {
            let prec = if matches!(op, b'+' | b'-') { 1 } else { 2 };
            let (sa, pa) = render(a);
            let (sb, pb) = render(b);
            let left = if pa < prec { paren(sa) } else { sa };
            // The right operand of the same level is parenthesized (`a - (b - c)`); a signed
            // right operand is written as is (`a * -b`).
            let right = if pb != 0 && pb <= prec { paren(sb) } else { sb };
            (format!("{left} {} {right}", *op as char), prec)
        }
        Node::Pow(a, k) => {
            let (sa, pa) = render(a);
            (format!("{}^{k}", if pa >= 4 { sa } else { paren(sa) }), 3)
        }
        Node::Call(c, a) => (format!("{c}({})", render(a).0), 4),
        Node::Call2(c, a, b) => (format!("{c}({}, {})", render(a).0, render(b).0), 4),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn exact_arithmetic_matches_direct_evaluation(n in node(true), t in -5i32..5) {
        let (src, _) = render(&n);
        let g = Formula::parse(&src, &["t"]).map_err(|e| TestCaseError::fail(format!("{src}: {e}")))?;
        let t = t as f64;
        let (want, _) = value(&n, t).unwrap();
        prop_assert_eq!(g.eval(&[t]), want, "{}", src);
    }

    #[test]
    fn arithmetic_and_functions_match_direct_evaluation(n in node(false), t in -3.0f64..3.0) {
        let (src, _) = render(&n);
        let g = Formula::parse(&src, &["t"]).map_err(|e| TestCaseError::fail(format!("{src}: {e}")))?;
        let got = g.eval(&[t]);
        if let Some((want, bound)) = value(&n, t)
            && want.is_finite() && bound.is_finite() {
                // Both evaluations are within `bound` of the exact value.
                prop_assert!((got - want).abs() <= 2.0 * bound + 1e-300, "{}: {} vs {} (bound {})", src, got, want, bound);
            }
    }
}
