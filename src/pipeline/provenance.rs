//! Provenance: what every frame file records of where it came from, in its metadata (PNG text
//! chunks, EXR attributes): the program and its version, the scene file and its hash, the frame
//! and its time, and the settings that change pixels. The golden checker reads the hash back to
//! warn when a scene changed since its golden was blessed.

use crate::output::image::{Metadata, MetadataError};
use crate::render::frame::RenderSettings;
use crate::scene::Scene;

/// The metadata key of the scene file's hash ([`Scene::hash_hex`]).
pub const SCENE_HASH_KEY: &str = "inbetween:scene_hash";
/// The metadata key of the frame number.
pub const FRAME_KEY: &str = "inbetween:frame";
/// The metadata key of the settings line ([`settings_line`]).
pub const SETTINGS_KEY: &str = "inbetween:settings";
/// The metadata key of the program's version.
pub const VERSION_KEY: &str = "inbetween:version";

/// The settings that decide a frame's pixels, as one line: `WxH samples=N max_depth=D seed=S
/// exposure=E`, then ` shutter=F` when the shutter is open (so frames with it closed keep
/// the line they had before there was a shutter).
pub fn settings_line(settings: &RenderSettings, exposure: f32) -> String {
    let mut line = format!(
        "{}x{} samples={} max_depth={} seed={} exposure={}",
        settings.width,
        settings.height,
        settings.samples,
        settings.max_depth,
        settings.seed,
        exposure
    );
    if settings.shutter > 0.0 {
        line.push_str(&format!(" shutter={}", settings.shutter));
    }
    line
}

/// The metadata of frame `frame` of `scene` rendered with `settings`: `Software`,
/// `inbetween:version`, `inbetween:scene` (`scene_name`, as the user named the file),
/// `inbetween:scene_hash`, `inbetween:frame`, `inbetween:time` (seconds, full precision) and
/// `inbetween:settings`.
pub fn frame_metadata(
    scene: &Scene,
    scene_name: &str,
    frame: u64,
    settings: &RenderSettings,
) -> Result<Metadata, MetadataError> {
    let version = env!("CARGO_PKG_VERSION");
    let mut meta = Metadata::new();
    meta.insert("Software", format!("inbetween {version}"))?;
    meta.insert(VERSION_KEY, version)?;
    meta.insert("inbetween:scene", scene_name)?;
    meta.insert(SCENE_HASH_KEY, scene.hash_hex())?;
    meta.insert(FRAME_KEY, frame.to_string())?;
    meta.insert("inbetween:time", format!("{:?}", scene.time_of(frame)))?;
    meta.insert(
        SETTINGS_KEY,
        settings_line(settings, scene.settings().exposure),
    )?;
    Ok(meta)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    #[test]
    fn metadata_names_the_scene_frame_and_settings() {
        let text = "[render]\nfps = 10\nframes = [0, 9]\n[camera]\nposition = [0, 0, 5]\n";
        let scene = Scene::from_text(text, Path::new("m.toml")).unwrap();
        let settings = scene.render_settings(7);
        let meta = frame_metadata(&scene, "m.toml", 7, &settings).unwrap();
        assert_eq!(meta.get(FRAME_KEY), Some("7"));
        assert_eq!(meta.get("inbetween:time"), Some("0.7"));
        assert_eq!(meta.get(SCENE_HASH_KEY), Some(scene.hash_hex().as_str()));
        assert_eq!(
            meta.get(SETTINGS_KEY),
            Some("640x360 samples=4 max_depth=5 seed=0 exposure=0")
        );
        assert_eq!(meta.get(VERSION_KEY), Some(env!("CARGO_PKG_VERSION")));
    }
}
