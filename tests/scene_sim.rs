//! Rigid bodies in scenes (`[simulation]`, `[objects.body]`, `collider = true`): the bake at
//! load and `Scene::at`'s sampling of it, against the exact motion; a frame alone equals the
//! same frame of a sequence; bad input names its key.

use std::path::Path;

use glam::DVec3;
use inbetween::golden::load_image;
use inbetween::scene::Scene;

mod common;
use common::{TempDir, go, s};

fn load(text: &str) -> Scene {
    Scene::from_text(text, Path::new("sim.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn error(text: &str) -> String {
    match Scene::from_text(text, Path::new("sim.toml")) {
        Ok(_) => panic!("loaded:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// The world position of `object`'s origin at `frame`.
fn position(scene: &Scene, frame: u64, object: &str) -> DVec3 {
    let poses = scene.poses(frame).unwrap();
    poses
        .iter()
        .find(|p| p.name == object)
        .unwrap()
        .world_from_object
        .translation
}

const CAMERA: &str = "[camera]\nposition = [0, 1, 6]\nlook_at = [0, 0.5, 0]\n";

fn ball_scene(velocity: [f64; 3]) -> String {
    format!(
        "[render]\nfps = 120\nframes = [0, 600]\n{CAMERA}[simulation]\n\
         [[objects]]\nname = \"floor\"\nshape = {{ plane = {{}} }}\ncollider = true\n\
         [[objects]]\nname = \"ball\"\nshape = {{ sphere = {{ radius = 0.1 }} }}\n\
         translate = [0, 1.1, 0]\n\
         [objects.body]\nmass = 1\nrestitution = 0.8\nfriction = 0\nvelocity = {velocity:?}\n"
    )
}

#[test]
fn a_dropped_ball_falls_on_the_exact_parabola_and_comes_to_rest_on_the_floor() {
    let g: f64 = 9.81;
    for vx in [0.0, 1.5] {
        let scene = load(&ball_scene([vx, 0.0, 0.0]));
        // Until the first impact (the centre 0.1 above the floor after falling 1 m).
        let t_hit = (2.0 / g).sqrt();
        let mut worst: f64 = 0.0;
        for frame in 0..=600u64 {
            let t = frame as f64 / 120.0;
            if t >= t_hit {
                break;
            }
            let exact = DVec3::new(vx * t, 1.1 - 0.5 * g * t * t, 0.0);
            worst = worst.max((position(&scene, frame, "ball") - exact).length());
        }
        assert!(worst <= 1e-6, "vx {vx}: {worst} m off the parabola");
        // The first bounce's apex: e² of the drop height above the rest height.
        let v_up = 0.8 * (2.0 * g).sqrt();
        let t_apex = t_hit + v_up / g;
        let apex = 0.1 + v_up * v_up / (2.0 * g);
        let frame = (t_apex * 120.0).round() as u64;
        let dt = frame as f64 / 120.0 - t_apex;
        let expected = apex - 0.5 * g * dt * dt;
        let y = position(&scene, frame, "ball").y;
        assert!(
            (y - expected).abs() <= 1e-6,
            "vx {vx}: apex {y}, expected {expected}"
        );
        assert!((apex - 0.1 - 0.64).abs() < 1e-12);
        // At rest on the floor at the end: exactly the radius above it, every frame.
        for frame in 560..=600 {
            assert_eq!(
                position(&scene, frame, "ball").y,
                0.1,
                "vx {vx}, frame {frame}"
            );
        }
    }
}

#[test]
fn a_cone_body_keeps_its_origin_where_its_translate_puts_it() {
    // No gravity, no spin: the origin stays at `translate`, though the body's centre of mass
    // is a quarter of the way up.
    let scene = load(&format!(
        "{CAMERA}[render]\nframes = [0, 24]\n[simulation]\ngravity = [0, 0, 0]\n\
         [[objects]]\nname = \"cone\"\nshape = {{ cone = {{ radius = 0.5, height = 2 }} }}\n\
         translate = [1, 2, 3]\nrotate = {{ axis_deg = [1, 0, 0], angle_deg = 90 }}\n\
         body = {{ mass = 2 }}\n"
    ));
    for frame in [0, 12, 24] {
        let p = position(&scene, frame, "cone");
        assert!((p - DVec3::new(1.0, 2.0, 3.0)).length() < 1e-12, "{p}");
    }
}

#[test]
fn a_spinning_handle_flips_at_the_dzhanibekov_time_and_its_children_ride_on_it() {
    // I = (1, 2, 3), ω0 = (0, 2π, 0.02π) rad/s: the handle's y axis turns over at 1.50012 s.
    let scene = load(&format!(
        "{CAMERA}[render]\nfps = 240\nframes = [0, 480]\n[simulation]\ngravity = [0, 0, 0]\n\
         [[objects]]\nname = \"handle\"\nbody = {{ mass = 1, inertia = [1, 2, 3], \
         angular_velocity_deg = [0, 360, 3.6] }}\n\
         [[objects]]\nname = \"tip\"\nparent = \"handle\"\ntranslate = [0, 1, 0]\n"
    ));
    let tip_y = |frame: u64| position(&scene, frame, "tip").y;
    let flip = (1..=480u64).find(|&f| tip_y(f) < 0.0).unwrap();
    let t = flip as f64 / 240.0;
    assert!(
        (t - 1.500118).abs() <= 1.0 / 240.0,
        "the tip crossed at {t} s"
    );
}

#[test]
fn a_frame_alone_is_the_frame_of_the_sequence() {
    let text = ball_scene([1.0, 0.0, 0.0]);
    let whole = load(&text);
    let sequence: Vec<DVec3> = (0..=600).map(|f| position(&whole, f, "ball")).collect();
    for frame in [0u64, 55, 300, 600] {
        // A fresh load (as a shard or a single-frame render does) gives the same bits.
        let alone = load(&text);
        assert_eq!(position(&alone, frame, "ball"), sequence[frame as usize]);
    }
}

#[test]
fn bad_bodies_name_their_key() {
    let object = |rest: &str| {
        format!(
            "{CAMERA}[simulation]\n[[objects]]\nname = \"b\"\nshape = {{ sphere = {{ radius = 1 }} }}\n{rest}\n"
        )
    };
    let cases = [
        (object("body = { mass = -1 }"), "mass = -1", "positive"),
        (
            object("body = { mass = 1, inertia = [1, 0, 1] }"),
            "inertia = [1, 0, 1]",
            "positive",
        ),
        (object("body = { }"), "body = { }", "`mass`"),
        (
            object("body = { mass = 1, density = 2 }"),
            "density = 2",
            "not both",
        ),
        (
            object("body = { mass = 1, integrator = \"explicit-eulr\" }"),
            "explicit-eulr",
            "did you mean \"explicit-euler\"",
        ),
        (
            object("body = { mass = 1, restitution = 1.5 }"),
            "restitution = 1.5",
            "0 to 1",
        ),
        (
            object("translate = \"[0, t, 0]\"\nbody = { mass = 1 }"),
            "translate = ",
            "constant",
        ),
        (
            format!(
                "{CAMERA}[simulation]\n[[objects]]\nname = \"floor\"\nshape = {{ plane = {{}} }}\nbody = {{ mass = 1 }}\n"
            ),
            "plane = {}",
            "cannot be a body",
        ),
        (
            format!(
                "{CAMERA}[simulation]\n[[objects]]\nname = \"c\"\nshape = {{ cylinder = {{ radius = 1, half_height = 1 }} }}\nbody = {{ mass = 1, friction = 0.2 }}\n"
            ),
            "friction = 0.2",
            "only sphere and box bodies collide",
        ),
        (
            format!(
                "{CAMERA}[[objects]]\nname = \"b\"\nshape = {{ sphere = {{ radius = 1 }} }}\nbody = {{ mass = 1 }}\n"
            ),
            "body = { mass = 1 }",
            "no `[simulation]`",
        ),
        (
            format!("{CAMERA}[simulation]\nstep = 0.1\n"),
            "step = 0.1",
            "longer than a frame",
        ),
        (
            format!("{CAMERA}[simulation]\nengine = \"bullet\"\n"),
            "engine = ",
            "unknown engine \"bullet\"",
        ),
        (
            format!(
                "{CAMERA}[simulation]\n[[objects]]\nname = \"p\"\n[[objects]]\nname = \"b\"\nparent = \"p\"\nshape = {{ sphere = {{ radius = 1 }} }}\nbody = {{ mass = 1 }}\n"
            ),
            "parent = ",
            "cannot have a parent",
        ),
        (
            format!(
                "{CAMERA}[simulation]\n[[objects]]\nname = \"w\"\nshape = {{ box = {{ half_size = [1, 1, 1] }} }}\ntranslate = \"[0, t, 0]\"\ncollider = true\n"
            ),
            "collider = true",
            "static",
        ),
        (
            format!(
                "{CAMERA}[simulation]\n[[objects]]\nname = \"cart\"\nbody = {{ mass = 1, inertia = [1, 1, 1] }}\n[[objects]]\nname = \"w\"\nparent = \"cart\"\nshape = {{ box = {{ half_size = [1, 1, 1] }} }}\ncollider = true\n"
            ),
            "collider = true",
            "cannot ride on a body",
        ),
        (
            format!(
                "{CAMERA}[simulation]\n[[objects]]\nname = \"w\"\nshape = {{ torus = {{ major_radius = 1, minor_radius = 0.2 }} }}\ncollider = true\n"
            ),
            "collider = true",
            "cannot be a collider",
        ),
    ];
    for (text, snippet, says) in &cases {
        let e = error(text);
        assert!(e.contains(says), "expected {says:?} in:\n{e}\nfor:\n{text}");
        // The error points at the key: `sim.toml:LINE:COL: ...` on the line that holds it.
        let line = text.lines().position(|l| l.contains(snippet)).unwrap() + 1;
        assert!(
            e.starts_with(&format!("sim.toml:{line}:")),
            "expected the error at line {line} ({snippet:?}):\n{e}"
        );
    }
}

#[test]
fn a_simulated_frame_renders_the_same_alone_in_a_sequence_in_shards_and_on_any_thread_count() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/dzhanibekov.toml");
    let dir = TempDir::new("sim-purity");
    let render = |name: &str, more: &[&str]| {
        let out = dir.join(name);
        let out = format!("{}/", s(&out));
        let mut args = vec![
            scene,
            "--resolution",
            "96x54",
            "--samples",
            "1",
            "--out",
            &out,
        ];
        args.extend_from_slice(more);
        let (code, _, err) = go("render", &args);
        assert_eq!(code, 0, "{err}");
        load_image(&dir.join(name).join("frame_0108.png")).unwrap()
    };
    let alone = render("alone", &["--frames", "108", "--threads", "1"]);
    for (name, more) in [
        ("sequence", &["--frames", "100-110", "--threads", "2"][..]),
        (
            "shard",
            &["--frames", "100-110", "--shard", "1/2", "--threads", "2"][..],
        ),
    ] {
        let other = render(name, more);
        assert!(
            alone == other,
            "{name}: frame 108 differs from the frame alone"
        );
    }
}

#[test]
fn a_mesh_body_turns_about_the_centre_of_mass_of_its_volume() {
    // A 2 x 1 x 1 box mesh with a corner at the origin: its centre of mass is (1, 0.5, 0.5),
    // its principal axes the object's. Spun without gravity, that point stays where it was.
    let dir = TempDir::new("mesh-body");
    let mut obj = String::new();
    for z in [0.0, 1.0] {
        for y in [0.0, 1.0] {
            for x in [0.0, 2.0] {
                obj.push_str(&format!("v {x} {y} {z}\n"));
            }
        }
    }
    // Vertex k = 1 + x + 2y + 4z (1-based); faces wound outwards.
    for f in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        obj.push_str(&format!(
            "f {} {} {}\nf {} {} {}\n",
            f[0], f[1], f[2], f[0], f[2], f[3]
        ));
    }
    std::fs::write(dir.join("brick.obj"), obj).unwrap();
    let text = format!(
        "{CAMERA}[render]\nframes = [0, 48]\n[simulation]\ngravity = [0, 0, 0]\n\
         [[objects]]\nname = \"brick\"\nshape = {{ mesh = {{ path = \"brick.obj\" }} }}\n\
         translate = [3, 0, 0]\n\
         body = {{ density = 500, angular_velocity_deg = [30, 200, 10] }}\n"
    );
    let scene = Scene::from_text(&text, &dir.join("sim.toml")).unwrap_or_else(|e| panic!("{e}"));
    let com = DVec3::new(1.0, 0.5, 0.5);
    for frame in [0u64, 12, 24, 48] {
        let poses = scene.poses(frame).unwrap();
        let w = poses[0].world_from_object;
        let p = w.transform_point3(com);
        assert!(
            (p - DVec3::new(4.0, 0.5, 0.5)).length() < 1e-9,
            "frame {frame}: {p}"
        );
        // A rotation (no scale crept in).
        assert!((w.matrix3.determinant() - 1.0).abs() < 1e-9);
    }
    // It does turn.
    let w = scene.poses(24).unwrap()[0].world_from_object;
    assert!((w.translation - DVec3::new(3.0, 0.0, 0.0)).length() > 0.1);
}
