//! Contacts between bodies (`[simulation] engine = "rapier"`): the rapier bake against what
//! must happen (a box rests on a floor at its half height, a stack stays up, a pile settles),
//! its determinism (bit-identical reruns, 1 and 2 threads, a frame alone equals the frame of a
//! sequence), and the keys an engine does not honour, which are errors naming the key. In a
//! build without the cargo feature `rapier`, `engine = "rapier"` is an error that says so.

use std::path::Path;

use inbetween::scene::Scene;

mod common;

fn load(text: &str) -> Result<Scene, String> {
    Scene::from_text(text, Path::new("sim.toml")).map_err(|e| e.to_string())
}

const CAMERA: &str = "[camera]\nposition = [0, 1, 6]\nlook_at = [0, 0.5, 0]\n";

/// The error of `text`, checked to point at the line holding `snippet`.
fn error_at(text: &str, snippet: &str) -> String {
    let e = match load(text) {
        Ok(_) => panic!("loaded:\n{text}"),
        Err(e) => e,
    };
    let line = text.lines().position(|l| l.contains(snippet)).unwrap() + 1;
    assert!(
        e.starts_with(&format!("sim.toml:{line}:")),
        "expected the error at line {line} ({snippet:?}):\n{e}"
    );
    e
}

#[test]
fn keys_our_engine_does_not_know_name_the_engine_key() {
    // Reachable in every build: a misspelt engine, with the names this build knows.
    let e = error_at(
        &format!("{CAMERA}[simulation]\nengine = \"rapeir\"\n"),
        "engine = ",
    );
    assert!(e.contains("did you mean \"rapier\""), "{e}");
    assert!(e.contains("\"inbetween\", \"rapier\""), "{e}");
}

#[cfg(not(feature = "rapier"))]
#[test]
fn a_build_without_the_feature_says_it_has_no_rapier_engine() {
    let text = format!(
        "{CAMERA}[simulation]\nengine = \"rapier\"\n[[objects]]\nname = \"b\"\n\
         shape = {{ box = {{ half_size = [1, 1, 1] }} }}\nbody = {{ mass = 1 }}\n"
    );
    let e = error_at(&text, "engine = ");
    assert!(
        e.contains("this build has no rapier engine (cargo feature `rapier`"),
        "{e}"
    );
}

#[cfg(feature = "rapier")]
mod rapier {
    use super::*;

    use glam::{DQuat, DVec3};
    use inbetween::sim::collide::Collider;
    use inbetween::sim::rapier::{ALLOWED_LINEAR_ERROR, ContactShape, bake};
    use inbetween::sim::track::BodyTrack;
    use inbetween::sim::world::{Body, World};

    use super::common::{TempDir, go, s};

    fn scene(text: &str) -> Scene {
        load(text).unwrap_or_else(|e| panic!("{e}\n{text}"))
    }

    /// The world position of `object`'s origin at `frame`, and its rotation.
    fn pose(scene: &Scene, frame: u64, object: &str) -> (DVec3, DQuat) {
        let poses = scene.poses(frame).unwrap();
        let p = poses.iter().find(|p| p.name == object).unwrap();
        (p.world_from_object.translation, p.rotation.unwrap())
    }

    fn box_body(half: DVec3, position: DVec3) -> (Body, Option<ContactShape>) {
        let mass = 8.0 * half.x * half.y * half.z * 500.0;
        let h2 = half * half;
        let inertia = DVec3::new(h2.y + h2.z, h2.x + h2.z, h2.x + h2.y) * (mass / 3.0);
        let mut b = Body::new(mass, inertia);
        b.position = position;
        b.friction = 0.6;
        b.restitution = 0.1;
        (b, Some(ContactShape::Cuboid { half_extents: half }))
    }

    fn floor_world(
        bodies: Vec<(Body, Option<ContactShape>)>,
    ) -> (World, Vec<Option<ContactShape>>) {
        let mut world = World::new();
        world
            .colliders
            .push(Collider::plane(DVec3::ZERO, DVec3::Y).unwrap());
        let (bodies, shapes) = bodies.into_iter().unzip();
        world.bodies = bodies;
        (world, shapes)
    }

    fn total_kinetic_energy(tracks: &[BodyTrack]) -> f64 {
        tracks
            .iter()
            .map(|t| t.kinetic_energy(t.samples.len() - 1))
            .sum()
    }

    /// Every number of every sample, as bits.
    fn bits(tracks: &[BodyTrack]) -> Vec<u64> {
        let mut out = Vec::new();
        for t in tracks {
            for s in &t.samples {
                out.push(s.t.to_bits());
                for v in [s.position, s.velocity, s.angular_velocity] {
                    out.extend(v.to_array().map(f64::to_bits));
                }
                out.extend(s.orientation.to_array().map(f64::to_bits));
            }
        }
        out
    }

    /// A hashed value in [0, 1) (splitmix64, as the shipped box pile's constants).
    fn u(k: u64, d: u64) -> f64 {
        let mut x = (k * 16 + d).wrapping_add(0x9E37_79B9_7F4A_7C15);
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        x ^= x >> 31;
        (x >> 11) as f64 / (1u64 << 53) as f64
    }

    /// 27 boxes in three hashed 3 x 3 layers above the floor, turned and spinning.
    fn pile() -> (World, Vec<Option<ContactShape>>) {
        let bodies = (0..27u64)
            .map(|k| {
                let half = DVec3::new(u(k, 0), u(k, 1), u(k, 2)) * 0.09 + 0.07;
                let (layer, cell) = (k / 9, k % 9);
                let p = DVec3::new(
                    (cell % 3) as f64 * 0.65 - 0.65,
                    0.5 + 0.65 * layer as f64,
                    (cell / 3) as f64 * 0.65 - 0.65,
                );
                let (mut b, shape) = box_body(half, p);
                b.orientation = DQuat::from_axis_angle(
                    DVec3::new(u(k, 3) - 0.5, u(k, 4) - 0.5, u(k, 5) - 0.5).normalize(),
                    6.0 * u(k, 6),
                );
                b.angular_velocity = DVec3::new(u(k, 7), u(k, 8), u(k, 9)) - 0.5;
                (b, shape)
            })
            .collect();
        floor_world(bodies)
    }

    #[test]
    fn a_box_dropped_on_a_floor_comes_to_rest_at_its_half_height() {
        // Through the scene: half height 0.2 m, dropped from 1 m with a slight tilt. rapier
        // lets a resting box sink by up to its allowed linear error (5 mm), never more, and
        // its contacts never hold it above the floor by more than its prediction distance.
        let text = format!(
            "{CAMERA}[render]\nfps = 24\nframes = [0, 96]\n[simulation]\nengine = \"rapier\"\n\
             [[objects]]\nname = \"floor\"\nshape = {{ plane = {{}} }}\ncollider = true\n\
             [[objects]]\nname = \"box\"\nshape = {{ box = {{ half_size = [0.3, 0.2, 0.25] }} }}\n\
             translate = [0, 1.2, 0]\nrotate = {{ axis_deg = [1, 0, 0], angle_deg = 4 }}\n\
             body = {{ density = 500, restitution = 0.3, friction = 0.5 }}\n"
        );
        let scene = scene(&text);
        for frame in 72..=96 {
            let (p, q) = pose(&scene, frame, "box");
            let sink = 0.2 - p.y;
            assert!(
                (-1e-4..=ALLOWED_LINEAR_ERROR + 1e-4).contains(&sink),
                "frame {frame}: the box's centre at {} m, half height 0.2 m",
                p.y
            );
            // Flat on the floor: its y axis vertical to a thousandth of a radian.
            let up = q * DVec3::Y;
            assert!(up.y > 1.0 - 5e-7, "frame {frame}: up {up}");
            // It may tip over an edge on landing, but not travel further than its half depth.
            assert!(p.x.abs() < 0.05 && p.z.abs() < 0.25, "frame {frame}: {p}");
        }
        // And still: the last second's frames agree to a tenth of a millimetre.
        let (a, _) = pose(&scene, 72, "box");
        let (b, _) = pose(&scene, 96, "box");
        assert!((a - b).length() < 1e-4, "{a} {b}");
    }

    #[test]
    fn a_stack_of_boxes_stays_up() {
        // Five 0.5 m cubes stacked exactly, no jitter: after 4 s the top one is where it was
        // (less the stack's settling: at most the allowed error per contact), still.
        let bodies = (0..5)
            .map(|k| {
                box_body(
                    DVec3::splat(0.25),
                    DVec3::new(0.0, 0.25 + 0.5 * k as f64, 0.0),
                )
            })
            .collect();
        let (world, shapes) = floor_world(bodies);
        let tracks = bake(&world, &shapes, 4.0).unwrap();
        let top = tracks[4].samples.last().unwrap();
        let drop = 2.25 - top.position.y;
        assert!(
            (-1e-4..=5.0 * ALLOWED_LINEAR_ERROR).contains(&drop),
            "the top box sank {drop} m"
        );
        // rapier's stacks creep a little sideways (1.6 mm here), far from toppling (0.25 m).
        assert!(
            top.position.with_y(0.0).length() < 1e-2,
            "the top box slid to {}",
            top.position
        );
        let energy = total_kinetic_energy(&tracks);
        assert!(energy < 1e-6, "kinetic energy {energy} J at the end");
    }

    #[test]
    fn a_pile_of_boxes_settles() {
        let (world, shapes) = pile();
        let tracks = bake(&world, &shapes, 5.0).unwrap();
        // They did fall and touch: the potential energy released is large.
        let released: f64 = tracks
            .iter()
            .map(|t| t.potential_energy(0) - t.potential_energy(t.samples.len() - 1))
            .sum();
        assert!(released > 50.0, "{released} J released");
        // Bodies collide with each other: some box ends up resting on another (its centre
        // higher than its largest half size allows on the floor alone).
        let on_top = tracks
            .iter()
            .zip(&shapes)
            .filter(|(t, s)| {
                let Some(ContactShape::Cuboid { half_extents }) = s else {
                    return false;
                };
                t.samples.last().unwrap().position.y > half_extents.length() + 0.01
            })
            .count();
        assert!(on_top >= 1, "no box rests on another");
        // Nothing fell through the floor.
        for (k, t) in tracks.iter().enumerate() {
            let y = t.samples.last().unwrap().position.y;
            assert!(y > 0.07 - ALLOWED_LINEAR_ERROR, "box {k} at y = {y}");
        }
        let energy = total_kinetic_energy(&tracks);
        assert!(
            energy < 1e-4 * released,
            "kinetic energy {energy} J at the end, of {released} J released"
        );
    }

    #[test]
    fn the_rapier_bake_is_bit_identical_across_runs_and_thread_counts() {
        let (world, shapes) = pile();
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| bits(&bake(&world, &shapes, 2.0).unwrap()))
        };
        let one = run(1);
        assert!(one == run(1), "two runs differ");
        assert!(one == run(2), "1 and 2 threads differ");
        // Through the scene loader: the shipped pile, loaded twice and on 1 and 2 threads.
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/box_pile.toml");
        let text = std::fs::read_to_string(path).unwrap();
        let poses = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let scene = pool.install(|| scene(&text));
            let mut out = Vec::new();
            for frame in [0, 30, 60, 119] {
                for p in scene.poses(frame).unwrap() {
                    out.extend(p.world_from_object.to_cols_array().map(f64::to_bits));
                }
            }
            out
        };
        let a = poses(1);
        assert!(a == poses(1), "two loads differ");
        assert!(a == poses(2), "1 and 2 threads differ");
    }

    #[test]
    fn a_rapier_frame_renders_the_same_alone_in_a_sequence_and_on_any_thread_count() {
        let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/box_pile.toml");
        let dir = TempDir::new("rapier-purity");
        let render = |name: &str, more: &[&str]| {
            let out = format!("{}/", s(&dir.join(name)));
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
            std::fs::read(dir.join(name).join("frame_0030.png")).unwrap()
        };
        let alone = render("alone", &["--frames", "30", "--threads", "1"]);
        for (name, more) in [
            ("sequence", &["--frames", "28-31", "--threads", "2"][..]),
            ("one-thread", &["--frames", "28-31", "--threads", "1"][..]),
        ] {
            assert!(
                alone == render(name, more),
                "{name}: frame 30 differs from the frame alone"
            );
        }
    }

    #[test]
    fn keys_an_engine_does_not_honour_are_errors_naming_the_key() {
        let rapier = |body: &str, shape: &str| {
            format!(
                "{CAMERA}[simulation]\nengine = \"rapier\"\n[[objects]]\nname = \"b\"\n\
                 shape = {{ {shape} }}\nbody = {{ {body} }}\n"
            )
        };
        let cube = "box = { half_size = [1, 1, 1] }";
        let e = error_at(
            &rapier("mass = 1, integrator = \"explicit-euler\"", cube),
            "integrator",
        );
        assert!(
            e.contains("`integrator` is not honoured by engine \"rapier\""),
            "{e}"
        );
        // A torus has no rapier collider: friction on it would do nothing.
        let torus = "torus = { major_radius = 1, minor_radius = 0.2 }";
        let e = error_at(&rapier("mass = 1, friction = 0.3", torus), "friction");
        assert!(e.contains("would have no effect on this torus"), "{e}");
        // What rapier does honour loads: a cylinder, a cone, drag, a force and a torque.
        for shape in [
            cube,
            "cylinder = { radius = 0.5, half_height = 1 }",
            "cone = { radius = 0.5, height = 1 }",
        ] {
            scene(&rapier(
                "mass = 1, friction = 0.3, restitution = 0.2, linear_drag = 0.1, \
                 quadratic_drag = 0.01, force = \"[0, 0, sin(t)]\", torque = [0, 0.1, 0]",
                shape,
            ));
        }
        // Our own engine keeps its rule: a cylinder does not collide there.
        let e = error_at(
            &rapier(
                "mass = 1, friction = 0.3",
                "cylinder = { radius = 0.5, half_height = 1 }",
            )
            .replace("engine = \"rapier\"", "engine = \"inbetween\""),
            "friction",
        );
        assert!(e.contains("only sphere and box bodies collide"), "{e}");
    }

    /// A 2 x 1 x 1 brick as OBJ text, a corner at the origin, faces wound outwards.
    fn brick_obj() -> String {
        let mut obj = String::new();
        for z in [0.0, 1.0] {
            for y in [0.0, 1.0] {
                for x in [0.0, 2.0] {
                    obj.push_str(&format!("v {x} {y} {z}\n"));
                }
            }
        }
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
        obj
    }

    #[test]
    fn a_mesh_body_rests_by_its_hull_on_a_mesh_floor() {
        // The brick (a mesh body: its hull in its principal frame, centred at (1, 0.5, 0.5))
        // dropped flat onto a floor that is itself a mesh (a static triangle mesh of the same
        // brick, scaled flat and wide): its corner, the object's origin, comes to rest on it.
        let dir = TempDir::new("rapier-mesh");
        std::fs::write(dir.join("brick.obj"), brick_obj()).unwrap();
        let text = format!(
            "{CAMERA}[render]\nframes = [0, 72]\n[simulation]\nengine = \"rapier\"\n\
             [[objects]]\nname = \"floor\"\nshape = {{ mesh = {{ path = \"brick.obj\" }} }}\n\
             translate = [-4, -0.1, -4]\nscale = [4, 0.1, 8]\ncollider = true\n\
             [[objects]]\nname = \"brick\"\nshape = {{ mesh = {{ path = \"brick.obj\" }} }}\n\
             translate = [0, 0.4, 0]\nbody = {{ density = 300, restitution = 0 }}\n"
        );
        let scene =
            Scene::from_text(&text, &dir.join("sim.toml")).unwrap_or_else(|e| panic!("{e}"));
        for frame in [60, 72] {
            let (p, q) = pose(&scene, frame, "brick");
            assert!(
                (-1e-4..=ALLOWED_LINEAR_ERROR + 1e-4).contains(&-p.y),
                "frame {frame}: the brick's corner at {p}"
            );
            assert!((q * DVec3::Y).y > 1.0 - 1e-6, "frame {frame}: turned {q}");
            // Its landing on the triangles shifts it a little (8 mm here), not across the floor.
            assert!(p.with_y(0.0).length() < 0.02, "frame {frame}: slid to {p}");
        }
    }

    #[test]
    fn a_cone_and_a_cylinder_rest_on_the_floor_on_their_bases() {
        // The cone's base is its object origin; the cylinder's is half its height below it.
        // Restitution 0: with rapier's cylinder contacts a flat landing that bounces (e = 0.5
        // from 0.3 m) tips the cylinder over, an artefact of its per-point contact solve.
        let text = format!(
            "{CAMERA}[render]\nframes = [0, 72]\n[simulation]\nengine = \"rapier\"\n\
             [[objects]]\nname = \"floor\"\nshape = {{ plane = {{}} }}\ncollider = true\n\
             [[objects]]\nname = \"cone\"\nshape = {{ cone = {{ radius = 0.4, height = 0.8 }} }}\n\
             translate = [-1, 0.3, 0]\nbody = {{ density = 300, restitution = 0 }}\n\
             [[objects]]\nname = \"can\"\nshape = {{ cylinder = {{ radius = 0.3, half_height = 0.4 }} }}\n\
             translate = [1, 0.7, 0]\nbody = {{ density = 300, restitution = 0 }}\n"
        );
        let scene = scene(&text);
        let (cone, _) = pose(&scene, 72, "cone");
        let (can, _) = pose(&scene, 72, "can");
        let near = |y: f64, rest: f64| (-1e-4..=ALLOWED_LINEAR_ERROR + 1e-4).contains(&(rest - y));
        assert!(near(cone.y, 0.0), "the cone's base at {}", cone.y);
        assert!(near(can.y, 0.4), "the can's centre at {}", can.y);
    }
}
