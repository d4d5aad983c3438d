//! The README's scene is a real scene: it loads, every frame evaluates, and it renders.

use std::path::Path;

use inbetween::render::frame::RenderSettings;
use inbetween::render::renderer::render;
use inbetween::scene::Scene;

fn readme_scene() -> String {
    let readme = include_str!("../README.md");
    let start = readme.find("```toml\n").expect("the README shows a scene") + "```toml\n".len();
    let end = start + readme[start..].find("```").expect("the block ends");
    readme[start..end].to_owned()
}

#[test]
fn the_readme_scene_loads_evaluates_and_renders() {
    let text = readme_scene();
    let scene = Scene::from_text(&text, Path::new("README.md")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.settings().frames.frame_count(), 48);
    assert_eq!(scene.object_count(), 3);
    for f in 0..=47 {
        scene.at(f).unwrap();
    }
    // The box rides on the turning table: at t = 1 s the table has turned 90 degrees, so the box
    // (1.5 along the table's x) is at z = -1.5.
    let poses = scene.poses(24).unwrap();
    let b = poses.iter().find(|p| p.name == "box").unwrap();
    assert!(
        (b.world_from_object.translation.z + 1.5).abs() < 1e-12,
        "{:?}",
        b.world_from_object
    );
    let frame = scene.at(24).unwrap();
    let settings = RenderSettings {
        width: 64,
        height: 36,
        ..scene.render_settings(24)
    };
    let (film, _) = render(scene.shapes(), &frame, &settings).unwrap();
    assert!(film.first_non_finite().is_none());
}

/// The README's second block (a caption and a camera orbit) is real too: put in place of the
/// scene's camera, it loads, circles, and shows its caption under the box.
#[test]
fn the_readme_caption_and_orbit_work_in_its_scene() {
    let readme = include_str!("../README.md");
    let blocks: Vec<&str> = readme
        .split("```toml\n")
        .skip(1)
        .map(|b| &b[..b.find("```").unwrap()])
        .collect();
    assert!(blocks.len() >= 2, "the README shows a caption and an orbit");
    let fragment = blocks[1];
    assert!(
        fragment.contains("[[captions]]") && fragment.contains("orbit"),
        "{fragment}"
    );
    let scene = readme_scene();
    let start = scene.find("[camera]").unwrap();
    let end = start + scene[start..].find("\n\n").unwrap();
    let text = format!("{}{}\n{fragment}", &scene[..start], &scene[end..]);
    let scene =
        Scene::from_text(&text, Path::new("README.md")).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let (a, b) = (scene.at(0).unwrap(), scene.at(12).unwrap());
    assert_ne!(
        a.camera.position(),
        b.camera.position(),
        "the camera circles"
    );
    let captions = scene.captions_at(0, &a.camera).unwrap();
    assert_eq!(captions.len(), 1);
    assert_eq!(captions[0].text, "slerp");
    let (x, y) = captions[0].at;
    assert!(
        (0.0..=1.0).contains(&x) && (0.0..=1.0).contains(&y),
        "{x} {y}"
    );
}
