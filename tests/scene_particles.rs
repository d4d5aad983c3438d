//! Particles and point clouds in scenes (`shape = { particles = ... }` with `[objects.emitter]`,
//! `shape = { spheres = { path } }`): the bake at load, one sphere set per frame, a frame alone
//! equal to the frame of a sequence and the same on 1 and 2 threads, `sample` printing the
//! emitter, and bad input naming its key.

use std::path::Path;

use inbetween::geometry::shape::Shape;
use inbetween::pipeline;
use inbetween::scene::Scene;

fn load_at(text: &str, path: &Path) -> Scene {
    Scene::from_text(text, path).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn load(text: &str) -> Scene {
    load_at(text, Path::new("particles.toml"))
}

fn error(text: &str) -> String {
    match Scene::from_text(text, Path::new("particles.toml")) {
        Ok(_) => panic!("loaded:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const CAMERA: &str = "[camera]\nposition = [0, 1.5, 6]\nlook_at = [0, 0.8, 0]\n";

fn fountain(emitter: &str, particles: &str) -> String {
    format!(
        "[render]\nresolution = [64, 36]\nfps = 24\nframes = [0, 48]\nsamples = 1\n{CAMERA}\
         [simulation]\n\
         [[objects]]\nname = \"floor\"\nshape = {{ plane = {{}} }}\ncollider = true\n\
         [[objects]]\nname = \"spray\"\nshape = {{ particles = {{ {particles} }} }}\n\
         translate = [0, 0.2, 0]\n\
         [objects.emitter]\n{emitter}\n"
    )
}

const EMITTER: &str = "rate = 400\nlifetime = 1.5\nshape = { disc = { radius = 0.05 } }\n\
                       spread_deg = 20\nspeed = [3, 4]\nrestitution = 0.5\nfriction = 0.2";
const PARTICLES: &str = "count = 600, radius = 0.03, seed = 3";

fn spheres_of(scene: &Scene, frame: u64) -> usize {
    let world = scene.at(frame).unwrap();
    let shapes = scene.shapes_at(frame, &world.camera, 36).unwrap();
    shapes
        .iter()
        .map(|s| match s {
            Shape::Spheres(set) if world.instances.len() == 2 => set.len(),
            _ => 0,
        })
        .sum()
}

#[test]
fn each_frame_draws_its_live_particles_as_one_sphere_set() {
    let scene = load(&fountain(EMITTER, PARTICLES));
    // At frame 24 (t = 1 s) the particles born at 0 .. 1 s are alive: 401.
    assert_eq!(spheres_of(&scene, 24), 401);
    // At frame 48 (t = 2 s): born after 0.5 s, up to particle 599 (born at 1.4975 s).
    assert_eq!(spheres_of(&scene, 48), 600 - 201);
    // Frame 0: one particle.
    assert_eq!(spheres_of(&scene, 0), 1);
    // The emitter prints as any object, where its translate puts it.
    let poses = scene.poses(10).unwrap();
    let spray = poses.iter().find(|p| p.name == "spray").unwrap();
    assert_eq!(spray.world_from_object.translation.y, 0.2);
}

#[test]
fn a_frame_alone_is_the_frame_of_the_sequence_on_any_thread_count() {
    let text = fountain(EMITTER, PARTICLES);
    let scene = load(&text);
    let settings = scene.render_settings(30);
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
    // A fresh load (the bake again) on two threads.
    let two = render(&load(&text), 2);
    assert_eq!(one, two);
}

#[test]
fn a_point_cloud_file_is_read_relative_to_the_scene() {
    let dir = std::env::temp_dir().join(format!("inbetween-cloud-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("data")).unwrap();
    std::fs::write(
        dir.join("data/cloud.csv"),
        "x,y,z,radius\n0,0.5,0,0.5\n1,0.2,0,0.2\n# three\n-1,0.3,0\n",
    )
    .unwrap();
    let text = format!(
        "{CAMERA}[[objects]]\nname = \"cloud\"\n\
         shape = {{ spheres = {{ path = \"data/cloud.csv\", radius = 0.3 }} }}\n"
    );
    let scene = load_at(&text, &dir.join("scene.toml"));
    let Shape::Spheres(set) = &scene.shapes()[0] else {
        panic!("not a sphere set")
    };
    assert_eq!(set.len(), 3);
    // Without the default radius, the line of three fields is an error naming file and line.
    let text = text.replace(", radius = 0.3", "");
    let e = Scene::from_text(&text, &dir.join("scene.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cloud.csv:5: expected 4"), "{e}");
    assert!(e.contains("scene.toml:6:"), "{e}");
}

#[test]
fn bad_particles_name_their_key() {
    let no_sim = fountain(EMITTER, PARTICLES).replace("[simulation]\n", "");
    let no_sim = no_sim.replace("collider = true\n", "");
    let cases: Vec<(String, &str)> = vec![
        (
            fountain(EMITTER, "count = 2000000, radius = 0.03"),
            "`count` must be from 1 to 1048576",
        ),
        (
            fountain(
                &EMITTER.replace("lifetime = 1.5", "lifetime = -1"),
                PARTICLES,
            ),
            "lifetime must be positive",
        ),
        (no_sim, "has a `shape`, but the scene has no `[simulation]`"),
        (
            fountain(&format!("{EMITTER}\nburst = true"), PARTICLES),
            "give `rate` or `burst`, not both",
        ),
        (
            fountain(&EMITTER.replace("rate = 400", ""), PARTICLES),
            "needs `rate`",
        ),
        (
            fountain(
                &EMITTER.replace("spread_deg = 20", "spread_deg = 200"),
                PARTICLES,
            ),
            "spread must be from 0 to 180",
        ),
        (
            fountain(
                &EMITTER.replace("speed = [3, 4]", "speed = [4, 3]"),
                PARTICLES,
            ),
            "speed range",
        ),
        (fountain(EMITTER, "count = 10, radius = 0"), "radius"),
        (
            format!(
                "{CAMERA}[simulation]\n[[objects]]\nname = \"a\"\nshape = {{ sphere = {{ radius = 1 }} }}\n\
                 [objects.emitter]\nburst = true\n"
            ),
            "has an `emitter`, but its shape is not `particles`",
        ),
        (
            format!(
                "{CAMERA}[simulation]\n[[objects]]\nname = \"a\"\n\
                 shape = {{ particles = {{ count = 5, radius = 0.1 }} }}\n"
            ),
            "without an `[objects.emitter]`",
        ),
        (
            fountain(EMITTER, PARTICLES)
                .replace("translate = [0, 0.2, 0]", "translate = \"[0, t, 0]\""),
            "an emitter is static",
        ),
        (
            format!(
                "{CAMERA}[[objects]]\nname = \"a\"\nshape = {{ spheres = {{ path = \"nowhere.csv\" }} }}\n"
            ),
            "sphere file nowhere.csv not found",
        ),
    ];
    for (text, want) in cases {
        let e = error(&text);
        assert!(e.contains(want), "wanted {want:?} in:\n{e}");
        assert!(e.contains("particles.toml:"), "no place in:\n{e}");
    }
}
