//! The project's golden-image tests, inside the test command: every shipped scene has golden
//! frames (its first and one from the middle) that the golden check renders and compares; and
//! a deliberately changed scene (a light moved) fails, with a report that names the frame and
//! the pixel. On failure the test prints the report's path.

use std::path::{Path, PathBuf};

use inbetween::golden::Verdict;
use inbetween::golden::check::{FrameOutcome, check};
use inbetween::golden::manifest::Manifest;
use inbetween::golden::report::write_report;
use inbetween::scene::Scene;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

mod common;

/// The shipped manifest; in a build that cannot load some of its scenes (`engine = "rapier"`
/// without the cargo feature), a copy without their tests (its scenes by absolute path, their
/// goldens copied beside it) in `scratch`.
fn manifest(scratch: &Path) -> Manifest {
    let path = root().join("golden/manifest.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut table: toml::Table = toml::from_str(&text).unwrap();
    let tests = table["test"].as_array().unwrap().clone();
    let scene_of = |t: &toml::Value| root().join("golden").join(t["scene"].as_str().unwrap());
    let needs = |t: &toml::Value| {
        common::needs_a_missing_engine(&std::fs::read_to_string(scene_of(t)).unwrap())
    };
    if !tests.iter().any(needs) {
        return Manifest::load(&path).unwrap_or_else(|e| panic!("{e}"));
    }
    let mut kept = Vec::new();
    for mut t in tests.into_iter().filter(|t| !needs(t)) {
        let name = t["name"].as_str().unwrap().to_owned();
        let scene = scene_of(&t).canonicalize().unwrap();
        t["scene"] = toml::Value::String(scene.to_str().unwrap().to_owned());
        let goldens = scratch.join("golden").join(&name);
        std::fs::create_dir_all(&goldens).unwrap();
        for e in std::fs::read_dir(root().join("golden").join(&name)).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), goldens.join(e.file_name())).unwrap();
        }
        kept.push(t);
    }
    table.insert("test".into(), toml::Value::Array(kept));
    let copy = scratch.join("golden/manifest.toml");
    std::fs::write(&copy, toml::to_string(&table).unwrap()).unwrap();
    Manifest::load(&copy).unwrap_or_else(|e| panic!("{e}"))
}

/// A fresh folder under the temporary folder.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("inbetween-golden-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn every_shipped_scene_has_golden_frames_at_its_start_and_middle() {
    let copy = scratch("manifest");
    let m = manifest(&copy);
    let scenes: Vec<PathBuf> = std::fs::read_dir(root().join("scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    assert!(!scenes.is_empty());
    for scene_path in scenes {
        if common::needs_a_missing_engine(&std::fs::read_to_string(&scene_path).unwrap()) {
            continue;
        }
        let canon = scene_path.canonicalize().unwrap();
        let test = m
            .tests
            .iter()
            .find(|t| t.scene.canonicalize().ok().as_deref() == Some(canon.as_path()))
            .unwrap_or_else(|| {
                panic!(
                    "{} has no golden test in golden/manifest.toml",
                    scene_path.display()
                )
            });
        let scene = Scene::load(&scene_path).unwrap();
        let range = scene.settings().frames;
        assert!(test.frames.len() >= 2, "{}", test.name);
        assert!(
            test.frames.contains(&range.first),
            "{}: the first frame",
            test.name
        );
        let middle = test.frames.iter().any(|&f| {
            f > range.first
                && f >= range.first + range.frame_count() / 4
                && f <= range.last - range.frame_count() / 4
        });
        assert!(middle, "{}: a frame from the middle", test.name);
        for &f in &test.frames {
            assert!(
                test.golden_path(f).is_file(),
                "{} is missing",
                test.golden_path(f).display()
            );
        }
        assert!(test.width <= 320 && test.height <= 180);
    }
    std::fs::remove_dir_all(&copy).unwrap();
}

#[test]
fn the_golden_check_passes() {
    let work = scratch("check");
    let m = manifest(&work);
    let result = check(&m, &[], &work, &mut |_, _| {}).unwrap();
    let files = write_report(&result, &work).unwrap();
    let failing: Vec<String> = result
        .tests
        .iter()
        .flat_map(|t| {
            t.frames
                .iter()
                .filter(|f| f.verdict() == Verdict::Failure)
                .map(move |f| format!("{} frame {}: {}", t.name, f.frame, f.summary()))
        })
        .collect();
    assert!(
        failing.is_empty(),
        "golden check failed; report: {}\n{}",
        files.html.display(),
        failing.join("\n")
    );
    // No golden is stale: every scene is as it was when its goldens were blessed.
    for t in &result.tests {
        for f in &t.frames {
            assert!(
                f.stale.is_none(),
                "{} frame {}: {:?}",
                t.name,
                f.frame,
                f.stale
            );
        }
    }
    std::fs::remove_dir_all(&work).unwrap();
}

#[test]
fn a_moved_light_fails_and_the_report_names_the_frame_and_the_pixel() {
    let dir = scratch("moved");
    // The lecture test, on a copy of its scene with the key light moved, against its goldens.
    let text = std::fs::read_to_string(root().join("scenes/lecture.toml")).unwrap();
    let moved = text.replacen(
        "position = [5.0, 9.0, 7.0]",
        "position = [-5.0, 9.0, 7.0]",
        1,
    );
    assert_ne!(
        moved, text,
        "the lecture scene's key light is where this test expects it"
    );
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    std::fs::write(dir.join("scenes/lecture.toml"), moved).unwrap();
    std::fs::create_dir_all(dir.join("golden/lecture")).unwrap();
    for f in ["frame_0000.png", "frame_0030.png"] {
        std::fs::copy(
            root().join("golden/lecture").join(f),
            dir.join("golden/lecture").join(f),
        )
        .unwrap();
    }
    let manifest_text = "[[test]]\nname = \"lecture\"\nscene = \"../scenes/lecture.toml\"\nframes = \"0,30\"\nsamples = 2\n";
    std::fs::write(dir.join("golden/manifest.toml"), manifest_text).unwrap();
    let m = Manifest::load(&dir.join("golden/manifest.toml")).unwrap();
    let work = dir.join("report");
    let result = check(&m, &[], &work, &mut |_, _| {}).unwrap();
    assert_eq!(result.verdict(), Verdict::Failure);
    let frame = &result.tests[0].frames[0];
    assert_eq!(frame.frame, 0);
    let FrameOutcome::Compared(c) = &frame.outcome else {
        panic!("{}", frame.summary())
    };
    let (x, y, _) = c.max_at.expect("a worst pixel");
    assert!(
        frame
            .stale
            .as_deref()
            .is_some_and(|s| s.contains("scene file changed"))
    );
    assert!(frame.diff.as_ref().is_some_and(|p| p.is_file()));
    assert!(frame.golden_copy.as_ref().is_some_and(|p| p.is_file()));
    let files = write_report(&result, &work).unwrap();
    let html = std::fs::read_to_string(&files.html).unwrap();
    assert!(
        html.contains(&format!("at pixel ({x}, {y})")),
        "the HTML names the pixel"
    );
    assert!(html.contains("frame_0000.diff.png") && html.contains("class=\"mark\""));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&files.json).unwrap()).unwrap();
    let f0 = &json["tests"][0]["frames"][0];
    assert_eq!(f0["frame"], 0);
    assert_eq!(f0["verdict"], "FAILURE");
    assert_eq!(f0["metrics"]["max_at"]["x"], x);
    assert_eq!(f0["metrics"]["max_at"]["y"], y);
    let junit = std::fs::read_to_string(&files.junit).unwrap();
    assert!(junit.contains("name=\"frame_0000\"") && junit.contains("<failure"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_golden_command_fails_with_exit_1_and_the_report_path() {
    let dir = scratch("cli");
    let text = std::fs::read_to_string(root().join("scenes/lecture.toml")).unwrap();
    let moved = text.replacen(
        "position = [5.0, 9.0, 7.0]",
        "position = [5.0, 3.0, 7.0]",
        1,
    );
    std::fs::write(dir.join("lecture.toml"), moved).unwrap();
    std::fs::create_dir_all(dir.join("lecture")).unwrap();
    std::fs::copy(
        root().join("golden/lecture/frame_0000.png"),
        dir.join("lecture/frame_0000.png"),
    )
    .unwrap();
    std::fs::write(
        dir.join("manifest.toml"),
        "[[test]]\nname = \"lecture\"\nscene = \"lecture.toml\"\nframes = \"0\"\nsamples = 2\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(["golden", "check", "--manifest"])
        .arg(dir.join("manifest.toml"))
        .arg("--report")
        .arg(dir.join("report"))
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(out.status.code(), Some(1), "{stdout}{stderr}");
    assert!(
        stderr.contains("lecture frame 0") && stderr.contains("report.html"),
        "{stderr}"
    );
    assert!(Path::new(&dir.join("report/junit.xml")).is_file());
    // Blessing is refused under CI, whatever else is asked.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(["golden", "bless", "--force", "--manifest"])
        .arg(dir.join("manifest.toml"))
        .env("CI", "true")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("CI"));
    std::fs::remove_dir_all(&dir).unwrap();
}
