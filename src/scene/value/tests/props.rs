//! Property tests: whatever the text, reading, compiling and sampling give a value or an error,
//! never a panic, and a value is never NaN.

use proptest::prelude::*;

use super::*;

const TIMES: [f64; 8] = [-3.0, 0.0, 0.25, 1.0, 2.5, 1e6, -1e300, f64::MAX];

fn finite_orientation(o: &Orientation) -> bool {
    match o {
        Orientation::Rotation(q) => q.is_finite(),
        Orientation::Linear(m) => m.is_finite(),
    }
}

/// A sample is a finite value, or an error that is not the interpolation core's fault (a
/// track that validated must never give a non-finite value).
fn check_sample<T: std::fmt::Debug>(
    value: &str,
    t: f64,
    sample: Result<T, ValueError>,
    finite: impl Fn(&T) -> bool,
) {
    match sample {
        Ok(v) => assert!(finite(&v), "`{value}` at {t}: {v:?}"),
        Err(e) => assert!(
            !matches!(e, ValueError::NonFiniteTrack { .. }),
            "`{value}` at {t}: {e}"
        ),
    }
}

/// Reads `x = <value>` as every kind of value, compiles what reads, samples what compiles.
fn exercise(value: &str) {
    let vars = Variables::new(&["speed"]).unwrap();
    let extra = [1.5];
    if let Some(s) = parse::<ScalarFile>(value)
        .ok()
        .and_then(|s| s.compile(&vars).ok())
    {
        for t in TIMES {
            check_sample(value, t, s.sample(t, t * 24.0, &extra), |v| v.is_finite());
        }
    }
    if let Ok(v) = parse::<VectorFile>(value) {
        if let Ok(v) = v.compile::<DVec3>(&vars) {
            for t in TIMES {
                check_sample(value, t, v.sample(t, t * 24.0, &extra), |x| x.is_finite());
            }
        }
        if let Ok(v) = v.compile::<DVec4>(&vars) {
            for t in TIMES {
                check_sample(value, t, v.sample(t, t * 24.0, &extra), |x| x.is_finite());
            }
        }
    }
    if let Some(CompiledRotation::Rotation(r)) = parse::<RotationFile>(value)
        .ok()
        .and_then(|r| r.compile(&vars).ok())
    {
        for t in TIMES {
            check_sample(value, t, r.sample(t, t * 24.0, &extra), finite_orientation);
        }
    }
}

/// A TOML string literal of `s`.
fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_owned()).to_string()
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_owned()),
        Just("1".to_owned()),
        Just("-1".to_owned()),
        Just("0.5".to_owned()),
        Just("90".to_owned()),
        Just("1e308".to_owned()),
        Just("1e9".to_owned()),
        Just("-1e9".to_owned()),
        Just("-1e308".to_owned()),
        Just("1e-320".to_owned()),
        Just("nan".to_owned()),
        Just("inf".to_owned()),
        Just("-inf".to_owned()),
        (-1000i32..1000).prop_map(|i| i.to_string()),
        (-10.0f64..10.0).prop_map(|x| format!("{x:?}")),
    ]
}

fn word() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("slerp"),
        Just("linear"),
        Just("hermite"),
        Just("bezier"),
        Just("matrix-lerp"),
        Just("euler"),
        Just("spline"),
        Just("bspline"),
        Just("squad"),
        Just("step"),
        Just("XYZ"),
        Just("zxz"),
        Just("in-out"),
        Just("cycle"),
        Just("ping-pong"),
        Just("90 * t"),
        Just("[t, 0, 0]"),
        Just("[sin(t), cos(t), 0, 1]"),
        Just("ln(t)"),
        Just("speed * frame"),
        Just("1/0"),
        Just(""),
    ]
    .prop_map(toml_string)
}

fn key_name() -> impl Strategy<Value = &'static str> {
    prop_oneof![
        Just("t"),
        Just("value"),
        Just("interpolate"),
        Just("keys"),
        Just("order"),
        Just("easing"),
        Just("extrapolate"),
        Just("constant_speed"),
        Just("euler_deg"),
        Just("axis_deg"),
        Just("angle_deg"),
        Just("quat_wxyz"),
        Just("matrix"),
        Just("look_at"),
        Just("look_at_object"),
        Just("along_path"),
        Just("up"),
        Just("in_tangent"),
        Just("out_tangent"),
        Just("handle_in"),
        Just("handle_out"),
        Just("bogus"),
    ]
}

/// Small TOML values: numbers, words, booleans, arrays and inline tables of the keys above.
fn toml_value() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        3 => number(),
        3 => word(),
        1 => any::<bool>().prop_map(|b| b.to_string()),
        3 => prop::collection::vec(number(), 0..6).prop_map(|v| format!("[{}]", v.join(", "))),
    ];
    leaf.prop_recursive(3, 48, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..5).prop_map(|v| format!("[{}]", v.join(", "))),
            prop::collection::btree_map(key_name(), inner, 0..7).prop_map(|m| {
                let fields: Vec<String> =
                    m.into_iter().map(|(k, v)| format!("{k} = {v}")).collect();
                format!("{{ {} }}", fields.join(", "))
            }),
        ]
    })
}

/// Mostly ordinary numbers, now and then an extreme or a non-finite one.
fn mostly_plain_number() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (-360.0f64..360.0).prop_map(|x| format!("{x:?}")),
        2 => (-3i32..4).prop_map(|i| i.to_string()),
        1 => number(),
    ]
}

fn numbers(n: std::ops::Range<usize>) -> impl Strategy<Value = String> {
    prop::collection::vec(mostly_plain_number(), n).prop_map(|v| format!("[{}]", v.join(", ")))
}

/// Euler orders, mostly valid.
fn order() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => prop::sample::select(crate::interp::euler::EulerSeq::ALL.to_vec())
            .prop_map(|s| toml_string(&s.to_string())),
        1 => word(),
    ]
}

/// The orientation fields of a rotation key (or constant).
fn orientation_fields() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => numbers(4..5).prop_map(|q| format!("quat_wxyz = {q}")),
        3 => (numbers(3..4), prop::option::weighted(0.3, order()))
            .prop_map(|(e, o)| match o {
                Some(o) => format!("euler_deg = {e}, order = {o}"),
                None => format!("euler_deg = {e}"),
            }),
        3 => (numbers(3..4), mostly_plain_number())
            .prop_map(|(a, x)| format!("axis_deg = {a}, angle_deg = {x}")),
        1 => prop::collection::vec(numbers(3..4), 3..4)
            .prop_map(|rows| format!("matrix = [{}]", rows.join(", "))),
        1 => Just("matrix = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]".to_owned()),
        1 => toml_value().prop_map(|v| format!("quat_wxyz = {v}")),
    ]
}

/// Key times: mostly increasing by index, now and then anything.
fn key_time(index: usize) -> impl Strategy<Value = String> {
    prop_oneof![
        20 => (0.01f64..2.0).prop_map(move |d| format!("{:?}", 2.0 * index as f64 + d)),
        1 => number(),
    ]
}

fn rotation_mode() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => prop::sample::select(RotationMode::ALL.to_vec()).prop_map(|m| toml_string(m.name())),
        1 => word(),
    ]
}

fn vector_mode() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => prop::sample::select(VectorMode::ALL.to_vec()).prop_map(|m| toml_string(m.name())),
        1 => word(),
    ]
}

/// Options of a track, each present or not.
fn options() -> impl Strategy<Value = String> {
    (
        prop::option::weighted(
            0.3,
            prop::sample::select(vec!["none", "in", "out", "in-out", "bad"]),
        ),
        prop::option::weighted(
            0.3,
            prop::sample::select(vec!["hold", "cycle", "ping-pong", "bad"]),
        ),
        prop::option::weighted(0.3, any::<bool>()),
        prop::option::weighted(0.3, order()),
    )
        .prop_map(|(e, x, c, o)| {
            let mut out = String::new();
            if let Some(e) = e {
                out += &format!(", easing = \"{e}\"");
            }
            if let Some(x) = x {
                out += &format!(", extrapolate = \"{x}\"");
            }
            if let Some(c) = c {
                out += &format!(", constant_speed = {c}");
            }
            if let Some(o) = o {
                out += &format!(", order = {o}");
            }
            out
        })
}

/// A rotation track of mostly well-formed keys.
fn rotation_track() -> impl Strategy<Value = String> {
    (rotation_mode(), 0usize..6, options())
        .prop_flat_map(|(mode, n, opts)| {
            let keys: Vec<_> = (0..n)
                .map(|i| {
                    (key_time(i), orientation_fields())
                        .prop_map(|(t, f)| format!("{{ t = {t}, {f} }}"))
                })
                .collect();
            (Just(mode), keys, Just(opts))
        })
        .prop_map(|(mode, keys, opts)| {
            format!(
                "{{ interpolate = {mode}, keys = [ {} ]{opts} }}",
                keys.join(", ")
            )
        })
}

/// A scalar or vector track (of 1, 3 or 4 components) of mostly well-formed keys.
fn vector_track() -> impl Strategy<Value = String> {
    (
        vector_mode(),
        0usize..6,
        prop::sample::select(vec![1usize, 3, 4]),
        options(),
    )
        .prop_flat_map(|(mode, n, dim, opts)| {
            let value = move || {
                if dim == 1 {
                    mostly_plain_number().boxed()
                } else {
                    numbers(dim..dim + 1).boxed()
                }
            };
            let keys: Vec<_> = (0..n)
                .map(|i| {
                    (
                        key_time(i),
                        value(),
                        prop::option::weighted(0.2, value()),
                        prop::option::weighted(0.2, value()),
                        prop::option::of(prop::sample::select(vec![
                            "in_tangent",
                            "out_tangent",
                            "handle_in",
                            "handle_out",
                        ])),
                    )
                        .prop_map(|(t, v, a, b, which)| {
                            let mut k = format!("{{ t = {t}, value = {v}");
                            if let Some(a) = a {
                                k += &format!(", in_tangent = {a}, out_tangent = {a}");
                            }
                            if let (Some(b), Some(which)) = (b, which)
                                && !k.contains(which)
                            {
                                k += &format!(", {which} = {b}");
                            }
                            k + " }"
                        })
                })
                .collect();
            (Just(mode), keys, Just(opts))
        })
        .prop_map(|(mode, keys, opts)| {
            // Vector tracks take no `order`.
            let opts = opts.split(", order").next().unwrap_or("").to_owned();
            format!(
                "{{ interpolate = {mode}, keys = [ {} ]{opts} }}",
                keys.join(", ")
            )
        })
}

/// A rotation table of one of the non-track forms.
fn rotation_form() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => orientation_fields().prop_map(|f| format!("{{ {f} }}")),
        2 => (numbers(3..4), prop_oneof![word(), vector_track()])
            .prop_map(|(a, x)| format!("{{ axis_deg = {a}, angle_deg = {x} }}")),
        1 => (toml_value(), prop::option::of(numbers(3..4))).prop_map(|(p, up)| match up {
            Some(up) => format!("{{ look_at = {p}, up = {up} }}"),
            None => format!("{{ look_at = {p} }}"),
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn arbitrary_strings_as_formulas_never_panic(s in any::<String>()) {
        exercise(&toml_string(&s));
        exercise(&format!("{{ axis_deg = [0, 1, 0], angle_deg = {} }}", toml_string(&s)));
    }

    #[test]
    fn formula_like_strings_never_panic(s in "[a-z0-9tπ\\[\\]()+*/^.,\\- ]{0,40}") {
        exercise(&toml_string(&s));
        exercise(&toml_string(&format!("[{s}, t, 0]")));
        exercise(&format!("{{ look_at = {}, up = [0, 1, 0] }}", toml_string(&s)));
    }

    #[test]
    fn small_toml_values_never_panic(v in toml_value()) {
        exercise(&v);
    }

    #[test]
    fn rotation_tracks_never_panic(v in rotation_track()) {
        exercise(&v);
    }

    #[test]
    fn vector_tracks_never_panic(v in vector_track()) {
        exercise(&v);
    }

    #[test]
    fn rotation_forms_never_panic(v in rotation_form()) {
        exercise(&v);
    }

    #[test]
    fn arbitrary_toml_text_never_panics(s in "[\\[\\]{}=,.\"a-z0-9_ \n-]{0,60}") {
        exercise(&s);
    }
}
