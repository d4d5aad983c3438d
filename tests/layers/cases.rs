//! The lint's own tests: the path parser on small strings, the module placement, and the rules
//! on small made-up trees (the task-1 loop between `geometry::shape` and `geometry::shapes`
//! among them).

use super::*;

fn m(path: &str) -> Vec<String> {
    path.split("::")
        .filter(|s| !s.is_empty())
        .map(String::from)
        .collect()
}

/// The resolved paths `src` refers to from `module`, joined with `::`.
fn paths(src: &str, module: &str) -> Vec<String> {
    scan(src, &m(module))
        .0
        .into_iter()
        .map(|r| r.path.join("::"))
        .collect()
}

fn tree(files: &[(&str, &str)]) -> BTreeMap<String, String> {
    files
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect()
}

#[test]
fn use_groups_nest() {
    let src = "use crate::{a::{b, c::{d, e as f}}, g, h::*};\nuse crate::i::{self, j};";
    assert_eq!(
        paths(src, "x"),
        ["a::b", "a::c::d", "a::c::e", "g", "h", "i", "i::j"]
    );
}

#[test]
fn super_and_self_resolve_against_the_module() {
    let from = "geometry::shapes::cone";
    assert_eq!(
        paths("use super::super::shape::Shape;", from),
        ["geometry::shape::Shape"]
    );
    assert_eq!(
        paths("use super::{ShapeError, finish};", from),
        ["geometry::shapes::ShapeError", "geometry::shapes::finish"]
    );
    assert_eq!(
        paths("use self::quat::Q4;", "geometry::julia"),
        ["geometry::julia::quat::Q4"]
    );
    // Leaving the top module is a crate reference.
    assert_eq!(
        paths("use super::render::Film;", "geometry"),
        ["render::Film"]
    );
    assert_eq!(paths("use super::super::super::x;", "a::b"), ["x"]);
}

#[test]
fn inline_paths_count_and_visibility_does_not() {
    let src = "pub(crate) fn f() -> X {\n    let a = crate::output::text::Anchor::Top;\n    \
               crate::interp::quat::slerp::<f64>(a)\n}\npub(super) struct S; pub(in crate::m) struct T;";
    let refs = scan(src, &m("scene::load")).0;
    let got: Vec<_> = refs.iter().map(|r| (r.line, r.path.join("::"))).collect();
    assert_eq!(
        got,
        [
            (2, "output::text::Anchor::Top".to_string()),
            (3, "interp::quat::slerp".to_string()),
            (5, "m".to_string())
        ]
    );
    // `Self::` and a path after `::` are not starts.
    assert!(paths("Self::new(); x::crate::y; a.self_::b", "q").is_empty());
}

#[test]
fn comments_and_literals_are_skipped() {
    let src = r####"
        // use crate::scene::a;
        /// [`X`]: crate::scene::b
        /* crate::scene::c /* nested crate::scene::d */ crate::scene::e */
        let s = "crate::scene::f \" crate::scene::g";
        let r = r#"crate::scene::h "quoted" crate::scene::i"#;
        let b = b"crate::scene::j"; let q = '"'; let e = '\''; let u = '\u{7f}';
        fn l<'a>(x: &'a str) -> char { '{' }
        let bc = b'"';
        use crate::ok::{Y};
    "####;
    let refs = scan(src, &m("render")).0;
    assert_eq!(refs.len(), 1, "{refs:?}");
    assert_eq!(
        (refs[0].line, refs[0].path.join("::")),
        (10, "ok::Y".into())
    );
}

#[test]
fn multi_line_groups_report_each_leaf_line() {
    let src = "use super::{\n    a,\n    b::C,\n};";
    let lines: Vec<_> = scan(src, &m("t::u")).0.iter().map(|r| r.line).collect();
    assert_eq!(lines, [2, 3]);
}

#[test]
fn test_modules_and_declarations() {
    let src = "mod a;\n#[cfg(test)]\n#[path = \"film_tests.rs\"]\nmod tests;\npub(crate) mod b;\n\
               #[cfg(not(test))] mod c;\n#[cfg(test)]\nmod inline {\n    use super::super::z;\n    \
               mod deeper { use super::w; }\n}\nuse crate::after::X;";
    let (refs, decls) = scan(src, &m("render::film"));
    let d: Vec<_> = decls
        .iter()
        .map(|d| (d.name.as_str(), d.path_attr.as_deref(), d.test))
        .collect();
    assert_eq!(
        d,
        [
            ("a", None, false),
            ("tests", Some("film_tests.rs"), true),
            ("b", None, false),
            ("c", None, false)
        ]
    );
    let r: Vec<_> = refs.iter().map(|r| (r.path.join("::"), r.test)).collect();
    assert_eq!(
        r,
        [
            ("render::z".to_string(), true),
            ("render::film::inline::w".to_string(), true),
            ("after::X".to_string(), false)
        ]
    );
}

#[test]
fn files_are_placed_by_their_declarations() {
    let sources = tree(&[
        ("src/lib.rs", "pub mod render;"),
        ("src/render/mod.rs", "pub mod film;"),
        (
            "src/render/film.rs",
            "#[cfg(test)]\n#[path = \"film_tests.rs\"]\nmod tests;",
        ),
        (
            "src/render/film_tests.rs",
            "use super::super::camera::Camera;",
        ),
        ("src/main.rs", "use crate::anything;"),
    ]);
    let files = modules(&sources);
    let t = files
        .iter()
        .find(|f| f.name == "src/render/film_tests.rs")
        .unwrap();
    assert_eq!(t.module, m("render::film::tests"));
    assert!(t.test);
    assert_eq!(t.refs[0].path, m("render::camera::Camera"));
    assert!(files.iter().all(|f| f.name != "src/main.rs"));
}

/// The geometry of before task 1: `shape.rs` both defines the interface the shapes import and
/// imports the shapes.
const LOOP: &[(&str, &str)] = &[
    ("src/lib.rs", "pub mod geometry;"),
    ("src/geometry/mod.rs", "pub mod shape;\npub mod shapes;"),
    (
        "src/geometry/shape.rs",
        "use super::shapes::{Sphere, Torus};\npub trait Intersect {}",
    ),
    (
        "src/geometry/shapes/mod.rs",
        "mod sphere;\n#[cfg(test)]\nmod tests;",
    ),
    (
        "src/geometry/shapes/sphere.rs",
        "use crate::geometry::shape::{Intersect, Ray};",
    ),
    (
        "src/geometry/shapes/tests.rs",
        "use crate::geometry::shape::Shape;",
    ),
];

#[test]
fn the_old_shape_loop_is_a_cycle() {
    let report = lint(&tree(LOOP), &[]);
    assert_eq!(
        report.errors,
        [
            "cycle in geometry: shape -> shapes -> shape",
            "  geometry: shape -> shapes: src/geometry/shape.rs:1 crate::geometry::shapes::Sphere",
            "  geometry: shape -> shapes: src/geometry/shape.rs:1 crate::geometry::shapes::Torus",
            "  geometry: shapes -> shape: src/geometry/shapes/sphere.rs:1 crate::geometry::shape::Intersect",
            "  geometry: shapes -> shape: src/geometry/shapes/sphere.rs:1 crate::geometry::shape::Ray",
        ]
    );
    // The interface in a file of its own breaks it; the shapes' tests may use `Shape`.
    let mut fixed = tree(LOOP);
    fixed.insert(
        "src/geometry/mod.rs".into(),
        "pub mod intersect;\npub mod shape;\npub mod shapes;".into(),
    );
    fixed.insert(
        "src/geometry/intersect.rs".into(),
        "pub trait Intersect {}".into(),
    );
    fixed.insert(
        "src/geometry/shapes/sphere.rs".into(),
        "use crate::geometry::intersect::Intersect;".into(),
    );
    let report = lint(&fixed, &[]);
    assert!(report.errors.is_empty(), "{:?}", report.errors);
}

#[test]
fn longer_cycles_are_found() {
    let sources = tree(&[
        ("src/lib.rs", "mod interp;"),
        ("src/interp/mod.rs", "mod a; mod b; mod c; mod d;"),
        ("src/interp/a.rs", "use super::b::X;"),
        ("src/interp/b.rs", "use super::c::X;"),
        ("src/interp/c.rs", "use super::a::X; use super::d::Y;"),
        ("src/interp/d.rs", "use super::Item;"),
    ]);
    let report = lint(&sources, &[]);
    assert_eq!(report.errors[0], "cycle in interp: a -> b -> c -> a");
    assert_eq!(report.errors.len(), 4);
}

#[test]
fn imports_go_down_the_layers() {
    let sources = tree(&[
        (
            "src/lib.rs",
            "pub mod render; pub mod scene; pub mod golden; pub mod cli;",
        ),
        (
            "src/render/mod.rs",
            "use crate::geometry::Ray;\nuse crate::scene::Scene;",
        ),
        ("src/scene/mod.rs", "use crate::render::Frame;"),
        (
            "src/golden/mod.rs",
            "use crate::{scene::Scene, pipeline::Job};",
        ),
        ("src/cli/mod.rs", "use crate::golden::check;"),
    ]);
    let report = lint(&sources, &[]);
    assert_eq!(
        report.errors,
        [
            "src/render/mod.rs:2: render (layer 2) imports crate::scene::Scene, in layer 3: a module \
         imports only from layers below it or from itself"
        ]
    );
    // `pipeline` need not exist, but when it does it sits below `golden`.
    let mut with = sources.clone();
    with.insert("src/pipeline/mod.rs".into(), "use crate::golden::X;".into());
    let report = lint(&with, &[]);
    assert_eq!(report.errors.len(), 2, "{:?}", report.errors);
    assert!(report.errors[0].starts_with(
        "src/pipeline/mod.rs:1: pipeline (layer 4) imports crate::golden::X, in layer 5"
    ));
}

#[test]
fn one_layer_one_direction_and_the_allow_list() {
    let sources = tree(&[
        (
            "src/lib.rs",
            "pub mod output; pub mod scene; pub mod extra;",
        ),
        ("src/output/mod.rs", "pub mod caption;"),
        (
            "src/output/caption.rs",
            "use crate::scene::caption::Caption;",
        ),
        (
            "src/scene/mod.rs",
            "use crate::output::sequence::frame_time;\nuse crate::output::text::Anchor;",
        ),
        ("src/extra/mod.rs", ""),
    ]);
    let report = lint(&sources, &[]);
    assert_eq!(
        report.errors,
        [
            "src/extra: top module `extra` is in no layer; add it to LAYERS in tests/layers.rs",
            "src/output/caption.rs:1: output -> crate::scene::caption::Caption: output and scene share \
         layer 3 and import each other (scene -> output at src/scene/mod.rs:1 and 1 more); \
         same-layer modules may depend one way only",
        ]
    );
    let report = lint(&sources, &[("src/output/caption.rs", "scene::caption")]);
    assert_eq!(report.errors.len(), 1);
    assert_eq!(report.notes.len(), 1);
    assert!(
        report.notes[0].starts_with(
            "src/output/caption.rs:1: output -> crate::scene::caption::Caption: allowed"
        )
    );
    // An entry that matches nothing must be deleted; a prefix of a name is not a match.
    let report = lint(&sources, &[("src/output/caption.rs", "scene::capt")]);
    assert!(report.errors.iter().any(|e| {
        e.contains("KNOWN_EDGES entry (src/output/caption.rs, scene::capt) matches nothing")
    }));
}
