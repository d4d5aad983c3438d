//! Cloth and ropes in scenes (issue 16), through the shipped scenes and the command line: the
//! catenary against its equation, the drape's stability at one implicit step per frame and its
//! collisions (read back with `sample --vertices`), symplectic Euler refused with too few
//! substeps, a frame alone equal to the frame of a sequence on 1 and 2 threads, and bad input
//! that names its key and writes nothing.

use std::path::{Path, PathBuf};

use inbetween::pipeline;
use inbetween::scene::Scene;

mod common;
use common::{TempDir, go, names, s};

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

/// `sample --vertices` of `object` at `frames`: its world-space vertices, per frame.
fn sampled_vertices(scene: &Path, object: &str, frames: &str) -> Vec<Vec<[f64; 3]>> {
    let (code, out, err) = go(
        "sample --vertices --format json --object",
        &[object, "--frames", frames, s(scene)],
    );
    assert_eq!(code, 0, "{err}");
    let rows: serde_json::Value = serde_json::from_str(&out).unwrap();
    rows.as_array()
        .unwrap()
        .iter()
        .map(|row| {
            row["vertices"]
                .as_array()
                .expect("a deformable object's row has vertices")
                .iter()
                .map(|v| {
                    let v = v.as_array().unwrap();
                    [0, 1, 2].map(|k| v[k].as_f64().unwrap())
                })
                .collect()
        })
        .collect()
}

/// The catenary parameter `a` of a chain of length `length` over `span`: `2a sinh(S/2a) = L`,
/// by bisection on `ln a`.
fn catenary_parameter(span: f64, length: f64) -> f64 {
    let excess = |a: f64| 2.0 * a * (span / (2.0 * a)).sinh() - length;
    let (mut lo, mut hi) = (1e-3 * span, 1e3 * span);
    for _ in 0..200 {
        let mid = (lo * hi).sqrt();
        if excess(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * hi).sqrt()
}

#[test]
fn the_catenary_scene_s_rope_rests_within_one_percent_of_the_span_from_its_equation() {
    let scene = shipped("catenary.toml");
    let v = sampled_vertices(&scene, "rope", "119").remove(0);
    assert_eq!(v.len(), 61);
    // Pinned at (-1, 1.5, 0) and (1, 1.5, 0), 2.6 m long.
    let (span, length, x0, y0) = (2.0, 2.6, -1.0, 1.5);
    assert_eq!(v[0], [x0, y0, 0.0]);
    assert_eq!(v[60], [x0 + span, y0, 0.0]);
    let a = catenary_parameter(span, length);
    let y = |x: f64| a * ((x - 0.5 * span) / a).cosh() - a * (0.5 * span / a).cosh();
    let curve: Vec<[f64; 2]> = (0..=20_000)
        .map(|k| {
            let x = span * k as f64 / 20_000.0;
            [x, y(x)]
        })
        .collect();
    let mut worst = 0.0f64;
    for p in &v {
        let (px, py) = (p[0] - x0, p[1] - y0);
        let d = curve
            .iter()
            .map(|c| ((c[0] - px).powi(2) + (c[1] - py).powi(2) + p[2] * p[2]).sqrt())
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(d);
    }
    eprintln!(
        "catenary: worst distance {:.3e} m = {:.3} % of the span",
        worst,
        100.0 * worst / span
    );
    assert!(worst < 0.01 * span, "{worst} m from the catenary");
    // The lowest point is the catenary's sag, not the V's start.
    let low = v.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    assert!((y0 - low - (a * (1.0 / a).cosh() - a)).abs() < 0.01 * span);
}

#[test]
fn the_drape_stays_outside_its_colliders_and_settles() {
    let scene = shipped("drape.toml");
    let thickness = 0.01;
    let (centre, radius) = ([0.0, 0.45, 0.0], 0.45);
    let frames = sampled_vertices(&scene, "sheet", "12,20,40,71");
    assert_eq!(frames.len(), 4);
    for (v, frame) in frames.iter().zip([12, 20, 40, 71]) {
        assert_eq!(v.len(), 1681);
        for p in v {
            let d = ((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2) + p[2].powi(2)).sqrt()
                - radius;
            // Within 1 % of the thickness (plus rounding of the sphere's radius).
            assert!(
                d >= 0.99 * thickness - 1e-12,
                "frame {frame}: {d} inside the ball"
            );
            assert!(
                p[1] >= 0.99 * thickness,
                "frame {frame}: {} below the floor",
                p[1]
            );
        }
    }
    // At the end the sheet covers the ball: its highest particle sits on the ball's top, its
    // corners on the floor (a corner a fold curls up may stand a few millimetres above it).
    let v = &frames[3];
    let top = v.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
    assert!((top - (0.9 + thickness)).abs() < 0.01, "{top}");
    for corner in [0, 40, 1640, 1680] {
        assert!(v[corner][1] < thickness + 0.01, "{:?}", v[corner]);
    }
}

#[test]
fn the_implicit_drape_at_one_step_per_frame_is_stable_and_symplectic_euler_needs_substeps() {
    let text = std::fs::read_to_string(shipped("drape.toml")).unwrap();
    let scene = Scene::from_text(&text, &shipped("drape.toml")).unwrap();
    let frames = 72;
    let mut speeds = Vec::new();
    let mut previous: Option<Vec<glam::DVec3>> = None;
    for f in 0..frames {
        let v = scene.vertices(f)[0].1.to_vec();
        if let Some(p) = &previous {
            let fastest = v
                .iter()
                .zip(p)
                .map(|(a, b)| a.distance(*b) * 24.0)
                .fold(0.0, f64::max);
            speeds.push(fastest);
        }
        previous = Some(v);
    }
    // No particle (by its displacement over a frame) faster than a free fall from the sheet's
    // start to the floor: √(2 g 1.4) = 5.2 m/s.
    let bound = (2.0 * 9.81 * 1.4f64).sqrt();
    let fastest = speeds.iter().cloned().fold(0.0, f64::max);
    assert!(fastest < bound, "{fastest} m/s");
    // Decaying: the last second's fastest particle is under a fifth of the fall's.
    let tail = speeds[speeds.len() - 24..]
        .iter()
        .cloned()
        .fold(0.0, f64::max);
    assert!(tail < 0.2 * fastest, "{tail} m/s in the last second");
    eprintln!("drape: fastest {fastest:.3} m/s, last second {tail:.2e} m/s");

    // Symplectic Euler with 5 substeps per frame is refused at load, naming the key and the
    // count it needs.
    let dir = TempDir::new("cloth-symplectic");
    let bad = text.replace(
        "integrator = \"implicit-euler\"",
        "integrator = \"symplectic-euler\"\nsubsteps = 5",
    );
    let file = dir.write("drape.toml", &bad);
    let (code, _, err) = go("check", &[s(&file)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("substeps = 5"), "{err}");
    assert!(
        err.contains("symplectic Euler is unstable with 5 substeps"),
        "{err}"
    );
    assert!(err.contains("needs at least"), "{err}");
    // Without `substeps` it takes what it needs and says so.
    let auto = text.replace(
        "integrator = \"implicit-euler\"",
        "integrator = \"symplectic-euler\"",
    );
    let file = dir.write(
        "auto.toml",
        &auto.replace("frames = [0, 71]", "frames = [0, 5]"),
    );
    let (code, out, err) = go("check", &[s(&file)]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("symplectic Euler takes"), "{out}");
    eprintln!("{out}");
}

#[test]
fn a_cloth_frame_alone_is_the_frame_of_a_sequence_on_one_and_two_threads() {
    let path = shipped("flag.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("frames = [0, 95]", "frames = [0, 30]");
    let scene = Scene::from_text(&text, &path).unwrap();
    let mut settings = scene.render_settings(30);
    settings.width = 160;
    settings.height = 90;
    settings.samples = 1;
    let render = |scene: &Scene, threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let e = pipeline::evaluate(scene, 30, &settings).unwrap();
            let (film, _) =
                inbetween::render::renderer::render(&e.shapes, &e.world, &settings).unwrap();
            film.pixels().to_vec()
        })
    };
    let one = render(&scene, 1);
    // A fresh load (the bake again) on two threads gives the same pixels...
    let two = render(&Scene::from_text(&text, &path).unwrap(), 2);
    assert_eq!(one, two);
    // ...and so does a scene that only goes to frame 30 but starts there: the bake always
    // runs from t = 0.
    let alone = Scene::from_text(
        &text.replace("frames = [0, 30]", "frames = [30, 30]"),
        &path,
    )
    .unwrap();
    assert_eq!(alone.vertices(30)[0].1, scene.vertices(30)[0].1);
    assert_eq!(render(&alone, 2), one);
    // The flag moved: its free corner is not where it started, its pins are on the pole.
    assert_ne!(scene.vertices(30)[0].1, scene.vertices(0)[0].1);
}

const CLOTH: &str = r#"
[camera]
position = [0, 1, 5]
look_at = [0, 1, 0]
[simulation]
[[objects]]
name = "sheet"
shape = { cloth = { size = [1.0, 1.0], resolution = [8, 8], pinned = ["top-left"] } }
translate = [0, 1.5, 0]
[objects.cloth]
stretch = 500.0
"#;

#[test]
fn bad_cloth_names_its_key_and_writes_nothing() {
    let cases: Vec<(String, &str, &str)> = vec![
        (
            CLOTH.replace("pinned = [\"top-left\"]", "pinned = [\"top-left\", [8, 0]]"),
            "pin [8, 0] is outside the 8 × 8 grid",
            "pinned",
        ),
        (
            CLOTH.replace("stretch = 500.0", "stretch = 0.0"),
            "`stretch` must be positive, got 0",
            "stretch = 0.0",
        ),
        (
            CLOTH.replace("stretch = 500.0", "shear = -3.0"),
            "`shear` must be positive, got -3",
            "shear = -3.0",
        ),
        (
            CLOTH.replace("resolution = [8, 8]", "resolution = [1, 1]"),
            "a sheet needs at least 2 × 2 particles, got 1 × 1",
            "resolution",
        ),
        (
            CLOTH.replace("[simulation]\n", ""),
            "is a cloth, but the scene has no `[simulation]` table",
            "shape = { cloth",
        ),
        (
            CLOTH.replace("pinned = [\"top-left\"]", "pinned = [\"top-lef\"]"),
            "did you mean \"top-left\"?",
            "pinned",
        ),
    ];
    for (text, message, snippet) in cases {
        let dir = TempDir::new("cloth-bad");
        let file = dir.write("bad.toml", &text);
        let out = dir.join("out");
        let (code, _, err) = go(
            "render --resolution 32x18 --samples 1 --frames 0 --out",
            &[s(&out.join("f_####.png")), s(&file)],
        );
        assert_eq!(code, 2, "{text}\n{err}");
        assert!(err.contains(message), "expected {message:?}:\n{err}");
        let line = text.lines().position(|l| l.contains(snippet)).unwrap() + 1;
        assert!(
            err.contains(&format!("bad.toml:{line}:")),
            "expected line {line}:\n{err}"
        );
        assert!(
            !out.exists() || names(&out).is_empty(),
            "wrote {:?}",
            names(&out)
        );
    }
}

#[test]
fn sample_prints_vertices_only_for_deformable_objects_and_only_as_json() {
    let dir = TempDir::new("cloth-sample");
    let file = dir.write(
        "c.toml",
        &format!(
            "[render]\nframes = [0, 5]\n{CLOTH}[[objects]]\nname = \"ball\"\nshape = {{ sphere = {{ radius = 0.2 }} }}\n"
        ),
    );
    let (code, out, err) = go("sample --vertices --frames 3", &[s(&file)]);
    assert_eq!(code, 0, "{err}");
    let rows: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["vertices"].as_array().unwrap().len(), 64);
    assert!(rows[1].get("vertices").is_none());
    // The pinned corner stays at (-0.5, 2.0, 0).
    assert_eq!(rows[0]["vertices"][0], serde_json::json!([-0.5, 2.0, 0.0]));
    let (code, _, err) = go("sample --vertices --format csv", &[s(&file)]);
    assert_eq!(code, 2);
    assert!(err.contains("--vertices: only with --format json"), "{err}");
}

/// The smallest signed distance of `points` from the box of `half` half extents at `centre`,
/// turned by `rotation` (negative inside).
fn distance_from_box(
    points: &[[f64; 3]],
    centre: glam::DVec3,
    rotation: glam::DQuat,
    half: glam::DVec3,
) -> f64 {
    points
        .iter()
        .map(|p| {
            let local = rotation.inverse() * (glam::DVec3::from_array(*p) - centre);
            let q = local.abs() - half;
            if q.max_element() > 0.0 {
                q.max(glam::DVec3::ZERO).length()
            } else {
                q.max_element()
            }
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_sheet_dropped_on_a_turned_box_stays_outside_it() {
    let dir = TempDir::new("cloth-box");
    let file = dir.write(
        "box.toml",
        r#"
[render]
frames = [0, 47]
fps = 24
[camera]
position = [0, 2, 4]
look_at = [0, 0.3, 0]
[simulation]
[[objects]]
name = "floor"
shape = { plane = { normal = [0.0, 1.0, 0.0] } }
collider = true
[[objects]]
name = "crate"
shape = { box = { half_size = [0.35, 0.3, 0.25] } }
translate = [0.0, 0.3, 0.0]
rotate = { axis_deg = [0.0, 1.0, 0.0], angle_deg = 30.0 }
collider = true
[[objects]]
name = "sheet"
shape = { cloth = { size = [1.4, 1.4], resolution = [21, 21] } }
translate = [0.0, 1.0, 0.0]
rotate = { axis_deg = [1.0, 0.0, 0.0], angle_deg = -90.0 }
[objects.cloth]
stretch = 1000.0
thickness = 0.01
"#,
    );
    let frames: Vec<String> = (0..48).map(|f| f.to_string()).collect();
    let all = sampled_vertices(&file, "sheet", &frames.join(","));
    let rotation = glam::DQuat::from_axis_angle(glam::DVec3::Y, 30f64.to_radians());
    let (centre, half) = (
        glam::DVec3::new(0.0, 0.3, 0.0),
        glam::DVec3::new(0.35, 0.3, 0.25),
    );
    let thickness = 0.01;
    let mut lowest_top = f64::INFINITY;
    for (frame, v) in all.iter().enumerate() {
        // No vertex nearer the box than the thickness, by more than 1 % of it.
        let d = distance_from_box(v, centre, rotation, half);
        assert!(
            d >= 0.99 * thickness,
            "frame {frame}: a vertex {d} m from the box"
        );
        for p in v {
            assert!(
                p[1] >= 0.99 * thickness,
                "frame {frame}: {p:?} below the floor"
            );
        }
        lowest_top = lowest_top.min(v[10 + 21 * 10][1]);
    }
    // And the box did hold the sheet: its middle rests on the top face.
    assert!(
        (lowest_top - (0.6 + thickness)).abs() < 0.02,
        "{lowest_top}"
    );
}

#[test]
fn a_thrown_ball_body_pushes_through_a_hanging_curtain_without_cutting_it() {
    let dir = TempDir::new("cloth-ball");
    let file = dir.write(
        "ball.toml",
        r#"
[render]
frames = [0, 23]
fps = 24
[camera]
position = [3, 1, 3]
look_at = [0, 1, 0]
[simulation]
gravity = [0.0, 0.0, 0.0]
[[objects]]
name = "curtain"
shape = { cloth = { size = [1.2, 1.2], resolution = [17, 17], pinned = ["top"] } }
translate = [0.0, 1.0, 0.0]
[objects.cloth]
stretch = 800.0
thickness = 0.01
[[objects]]
name = "ball"
shape = { sphere = { radius = 0.2 } }
translate = [0.0, 1.0, -1.0]
[objects.body]
mass = 5.0
velocity = [0.0, 0.0, 2.0]
"#,
    );
    let (code, out, err) = go(
        "sample --format json --object ball --frames 0-23",
        &[s(&file)],
    );
    assert_eq!(code, 0, "{err}");
    let rows: serde_json::Value = serde_json::from_str(&out).unwrap();
    let centres: Vec<glam::DVec3> = rows
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let t = r["position"].as_array().expect("a position");
            glam::DVec3::new(
                t[0].as_f64().unwrap(),
                t[1].as_f64().unwrap(),
                t[2].as_f64().unwrap(),
            )
        })
        .collect();
    let frames: Vec<String> = (0..24).map(|f| f.to_string()).collect();
    let all = sampled_vertices(&file, "curtain", &frames.join(","));
    let mut pushed: f64 = 0.0;
    for (frame, (v, c)) in all.iter().zip(&centres).enumerate() {
        for p in v {
            let d = glam::DVec3::from_array(*p).distance(*c) - 0.2;
            assert!(
                d >= 0.99 * 0.01 - 1e-9,
                "frame {frame}: a vertex {d} m from the ball"
            );
            pushed = pushed.max(p[2]);
        }
    }
    // The ball reached the curtain and carried it along.
    assert!(centres[23].z > 0.3, "{:?}", centres[23]);
    assert!(pushed > 0.2, "{pushed}");
}

#[test]
fn a_solve_that_stops_at_its_iteration_limit_is_reported() {
    let dir = TempDir::new("cloth-stiff");
    // Springs far stiffer than the particles are heavy: the conjugate gradient cannot reach its
    // tolerance within its iteration limit.
    let stiff = dir.write(
        "stiff.toml",
        &format!("[render]\nframes = [0, 2]\n{CLOTH}")
            .replace("resolution = [8, 8]", "resolution = [30, 30]")
            .replace("stretch = 500.0", "stretch = 1.0e7\nmass_per_area = 0.001"),
    );
    let (code, out, err) = go("check", &[s(&stiff)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("conjugate gradient stopped at its limit of 2000 iterations"),
        "{out}"
    );
    // A cloth that converges says nothing of it.
    let fine = dir.write("fine.toml", &format!("[render]\nframes = [0, 2]\n{CLOTH}"));
    let (code, out, err) = go("check", &[s(&fine)]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("conjugate gradient"), "{out}");
}
