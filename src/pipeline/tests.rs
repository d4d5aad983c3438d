use std::path::Path;
use std::sync::atomic::AtomicBool;

use super::*;

const SCENE: &str = r#"
[render]
resolution = [64, 36]
frames = [0, 9]
samples = 2
[camera]
position = [0, 1, 5]
look_at = [0, 0, 0]
[[lights]]
kind = "point"
position = [3, 5, 4]
intensity = [60, 60, 60]
[[objects]]
name = "ball"
shape = { sphere = { radius = 0.8 } }
translate = "[0.3 * t, 0, 0]"
[[captions]]
text = "{frame}"
at = [0.1, 0.1]
"#;

fn scene() -> Scene {
    Scene::from_text(SCENE, Path::new("p.toml")).unwrap()
}

#[test]
fn overrides_replace_size_and_samples_and_preview_quarters_them() {
    let base = scene().render_settings(0);
    assert_eq!((base.width, base.height, base.samples), (64, 36, 2));
    assert_eq!(Overrides::default().apply(base), Ok(base));
    let o = Overrides {
        resolution: Some((320, 180)),
        samples: Some(8),
        ..Overrides::default()
    };
    let s = o.apply(base).unwrap();
    assert_eq!((s.width, s.height, s.samples), (320, 180, 8));
    assert_eq!((s.max_depth, s.seed), (base.max_depth, base.seed));
    let p = Overrides { preview: true, ..o }.apply(base).unwrap();
    assert_eq!((p.width, p.height, p.samples), (80, 45, 1));
    let tiny = Overrides {
        resolution: Some((3, 2)),
        preview: true,
        ..Overrides::default()
    };
    assert_eq!(tiny.apply(base).map(|s| (s.width, s.height)), Ok((1, 1)));
}

#[test]
fn overrides_out_of_limits_name_their_flag() {
    let base = scene().render_settings(0);
    let bad = |o: Overrides| o.apply(base).unwrap_err().field().and_then(flag_of);
    let samples = Overrides {
        samples: Some(0),
        ..Overrides::default()
    };
    assert_eq!(bad(samples), Some("--samples"));
    let size = Overrides {
        resolution: Some((20_000, 10)),
        ..Overrides::default()
    };
    assert_eq!(bad(size), Some("--resolution"));
}

#[test]
fn a_rendered_frame_carries_its_settings_captions_and_provenance() {
    let scene = scene();
    let settings = scene.render_settings(0);
    let cancel = AtomicBool::new(false);
    let a = render_frame(&scene, "p.toml", 4, &settings, &cancel).unwrap();
    assert_eq!(a.frame, 4);
    assert_eq!(a.settings.frame, 4);
    assert_eq!(a.metadata.get(provenance::FRAME_KEY), Some("4"));
    assert_eq!(a.metadata.get("inbetween:scene"), Some("p.toml"));
    // The same frame again: the same pixels; another frame (the ball moved, the caption
    // changed): others.
    let b = render_frame(&scene, "p.toml", 4, &settings, &cancel).unwrap();
    assert_eq!(a.film.pixels(), b.film.pixels());
    let c = render_frame(&scene, "p.toml", 9, &settings, &cancel).unwrap();
    assert_ne!(a.film.pixels(), c.film.pixels());
    // The caption is burned in: the film differs from the bare render in the caption's corner.
    let evaluated = evaluate(&scene, 4, &a.settings).unwrap();
    assert_eq!(evaluated.captions.len(), 1);
    let (bare, _) =
        crate::render::renderer::render(&evaluated.shapes, &evaluated.world, &a.settings).unwrap();
    assert_ne!(bare.pixels(), a.film.pixels());
}

#[test]
fn a_set_flag_interrupts_and_a_bad_value_is_a_scene_error() {
    let scene = scene();
    let settings = scene.render_settings(0);
    let set = AtomicBool::new(true);
    assert!(matches!(
        render_frame(&scene, "p.toml", 0, &settings, &set),
        Err(FrameError::Interrupted)
    ));
    let text = SCENE.replace("\"[0.3 * t, 0, 0]\"", "\"[sqrt(0.2 - t), 0, 0]\"");
    let bad = Scene::from_text(&text, Path::new("p.toml")).unwrap();
    assert!(evaluate_all(&bad, &[0], &settings).is_ok());
    assert!(matches!(
        evaluate_all(&bad, &[0, 5], &settings),
        Err(SceneError::Evaluate(_))
    ));
    assert!(matches!(
        render_frame(&bad, "p.toml", 5, &settings, &AtomicBool::new(false)),
        Err(FrameError::Scene(_))
    ));
}

#[test]
fn frame_files_put_aov_pictures_beside_the_png() {
    let pattern = OutputPattern::parse("out/x/f_####.png").unwrap();
    let both = Formats {
        png: true,
        exr: true,
    };
    let aovs = Aovs {
        depth: true,
        cost: true,
        ..Aovs::default()
    };
    let files = FrameFiles::new(&pattern, 7, both, &aovs);
    let paths: Vec<String> = files.paths().map(|p| p.display().to_string()).collect();
    assert_eq!(
        paths,
        [
            "out/x/f_0007.png",
            "out/x/f_0007.exr",
            "out/x/f_0007.depth.png",
            "out/x/f_0007.cost.png"
        ]
    );
    // Without a PNG there are no pictures (the EXR holds the layers).
    let exr_only = Formats {
        png: false,
        exr: true,
    };
    let files = FrameFiles::new(&pattern, 7, exr_only, &aovs);
    assert_eq!(files.paths().count(), 1);
}
