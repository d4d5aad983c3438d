//! Every shipped scene (`scenes/*.toml`) loads, evaluates at every frame of its range (objects,
//! camera, lights, materials and the Julia sets' parameters), and renders a small frame from the
//! middle of its sequence without a non-finite pixel.

use std::path::PathBuf;

use inbetween::render::frame::RenderSettings;
use inbetween::render::renderer::render;
use inbetween::scene::Scene;

mod common;

fn shipped_scenes() -> Vec<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes"));
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    scenes
}

#[test]
fn every_shipped_scene_loads_evaluates_and_renders() {
    let scenes = shipped_scenes();
    assert!(scenes.len() >= 3, "{scenes:?}");
    for path in scenes {
        if common::needs_a_missing_engine(&std::fs::read_to_string(&path).unwrap()) {
            let Err(e) = Scene::load(&path) else {
                panic!("{} loaded in a build without its engine", path.display());
            };
            assert!(e.to_string().contains(common::NO_RAPIER), "{e}");
            continue;
        }
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let s = scene.settings().clone();
        for f in s.frames.first..=s.frames.last {
            let frame = scene.at(f).unwrap_or_else(|e| panic!("{e}"));
            scene
                .shapes_at(f, &frame.camera, s.render.height)
                .unwrap_or_else(|e| panic!("{e}"));
        }
        let mid = (s.frames.first + s.frames.last) / 2;
        let (w, h) = (64, 36);
        let frame = scene.at_aspect(mid, w as f32 / h as f32).unwrap();
        let shapes = scene.shapes_at(mid, &frame.camera, h).unwrap();
        let settings = RenderSettings {
            width: w,
            height: h,
            samples: 1,
            ..scene.render_settings(mid)
        };
        let (film, _) = render(&shapes, &frame, &settings).unwrap();
        assert!(film.first_non_finite().is_none(), "{}", path.display());
        // Something is in view: not every pixel is the background.
        let bg = frame.background;
        let differs = (0..h).any(|y| {
            (0..w).any(|x| {
                let p = film.pixel(x, y);
                (glam::Vec3::new(p.x, p.y, p.z) - bg).abs().max_element() > 1e-3
            })
        });
        assert!(differs, "{} shows only the background", path.display());
    }
}

#[test]
fn the_julia_morph_loops_seamlessly() {
    // c(t) is periodic over the sequence: the frame after the last equals the first.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/julia_morph.toml");
    let scene = Scene::load(std::path::Path::new(path)).unwrap();
    let s = scene.settings().clone();
    let after = s.frames.last + 1;
    let a = scene.at(s.frames.first).unwrap();
    let b = scene.at(after).unwrap();
    let sa = scene
        .shapes_at(s.frames.first, &a.camera, s.render.height)
        .unwrap();
    let sb = scene.shapes_at(after, &b.camera, s.render.height).unwrap();
    let (ca, cb) = (julia_c(&sa), julia_c(&sb));
    for i in 0..4 {
        assert!((ca[i] - cb[i]).abs() < 1e-6, "{ca:?} vs {cb:?}");
    }
    // And it does move in between.
    let m = scene.at(s.frames.last / 2).unwrap();
    let sm = scene
        .shapes_at(s.frames.last / 2, &m.camera, s.render.height)
        .unwrap();
    assert!((julia_c(&sm)[0] - ca[0]).abs() > 0.1);
}

fn julia_c(shapes: &[inbetween::geometry::shape::Shape]) -> [f32; 4] {
    shapes
        .iter()
        .find_map(|s| match s {
            inbetween::geometry::shape::Shape::Julia(j) => Some(j.params().c),
            _ => None,
        })
        .expect("a Julia set")
}
