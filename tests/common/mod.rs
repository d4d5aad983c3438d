//! Helpers shared by the scene command tests: a temporary folder, running the binary, file
//! listings and comparisons, a small scene, the TOML blocks of a markdown text.
#![allow(dead_code)]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};

pub mod gltf_writer;

pub const BIN: &str = env!("CARGO_BIN_EXE_inbetween");

/// A fresh folder under the temporary folder, removed when dropped.
pub struct TempDir(PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> TempDir {
        static N: AtomicUsize = AtomicUsize::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let name = format!("inbetween-scene-cli-{}-{tag}-{n}", std::process::id());
        let dir = std::env::temp_dir().join(name);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }

    pub fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs the binary (in `cwd` if given) with the words of `words` and then `more` as arguments.
pub fn go_in(cwd: Option<&Path>, words: &str, more: &[&str]) -> (i32, String, String) {
    let mut c = Command::new(BIN);
    c.args(words.split_whitespace()).args(more);
    if let Some(d) = cwd {
        c.current_dir(d);
    }
    finish(spawn(&mut c))
}

pub fn go(words: &str, more: &[&str]) -> (i32, String, String) {
    go_in(None, words, more)
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

pub fn lecture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lecture.toml")
}

/// The names in `dir` that do not start with a dot (temporary files do), sorted.
pub fn names(dir: &Path) -> BTreeSet<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return BTreeSet::new();
    };
    let names = entries.map(|e| e.unwrap().file_name().to_string_lossy().into_owned());
    names.filter(|n| !n.starts_with('.')).collect()
}

pub fn frame_names(frames: &[u64], ext: &str) -> BTreeSet<String> {
    let name = |f: &u64| format!("frame_{f:04}.{ext}");
    frames.iter().map(name).collect()
}

/// `a` and `b` hold the same names, and their files are equal byte for byte.
pub fn assert_same_files(a: &Path, b: &Path) {
    assert_eq!(names(a), names(b));
    assert!(!names(a).is_empty());
    for n in names(a) {
        let same = std::fs::read(a.join(&n)).unwrap() == std::fs::read(b.join(&n)).unwrap();
        assert!(same, "{n} differs between {a:?} and {b:?}");
    }
}

/// A scene of 7 frames at 32x18, one sample, with a bouncing ball and a slerping box.
pub const SMALL: &str = r#"[render]
resolution = [32, 18]
fps = 24
frames = [0, 6]
samples = 1
max_depth = 2
output = "out/frame_####.png"
background = [0.5, 0.6, 0.8]

[camera]
position = [0.0, 1.0, 5.0]
look_at = [0.0, 0.0, 0.0]

[[lights]]
kind = "point"
position = [3.0, 5.0, 3.0]
intensity = [50.0, 50.0, 50.0]

[materials.red]
albedo = [0.8, 0.2, 0.1]

[[objects]]
name = "ball"
shape = { sphere = { radius = 0.5 } }
material = "red"
translate = "[0, abs(sin(3*t)), 0]"

[[objects]]
name = "box"
shape = { box = { half_size = [0.4, 0.3, 0.2] } }
translate = [1.2, 0.0, 0.0]
rotate = { interpolate = "slerp", keys = [ { t = 0.0, quat_wxyz = [1, 0, 0, 0] }, { t = 0.25, axis_deg = [0, 1, 1], angle_deg = 120.0 } ] }
"#;

/// The scene's hash as `check` prints it.
pub fn check_hash(scene: &Path) -> String {
    let (code, out, err) = go("check", &[s(scene)]);
    assert_eq!(code, 0, "{err}");
    let line = out.lines().find(|l| l.trim_start().starts_with("hash"));
    line.unwrap().split_whitespace().nth(1).unwrap().to_owned()
}

/// Starts `c` with its output piped.
pub fn spawn(c: &mut Command) -> Child {
    let c = c.stdout(Stdio::piped()).stderr(Stdio::piped());
    c.spawn().unwrap()
}

/// Waits for `child`: its exit code, output and error output.
pub fn finish(child: Child) -> (i32, String, String) {
    let out = child.wait_with_output().unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    let code = out.status.code().unwrap_or(-1);
    (code, text(&out.stdout), text(&out.stderr))
}

/// The ```toml blocks of a markdown text (of the section whose `## ` heading contains
/// `section`, or of the whole text).
pub fn toml_blocks(markdown: &str, section: Option<&str>) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut in_section = section.is_none();
    let mut block: Option<String> = None;
    for line in markdown.lines() {
        if let Some(b) = &mut block {
            if line.trim_start().starts_with("```") {
                blocks.push(block.take().unwrap());
            } else {
                b.push_str(line);
                b.push('\n');
            }
            continue;
        }
        if let (Some(s), Some(heading)) = (section, line.strip_prefix("## ")) {
            in_section = heading.contains(s);
            continue;
        }
        if in_section && line.trim_start().starts_with("```toml") {
            block = Some(String::new());
        }
    }
    assert!(block.is_none(), "an unterminated ```toml block");
    blocks
}

/// Whether this build lacks an engine the scene `text` asks for (`[simulation] engine =
/// "rapier"` without the cargo feature `rapier`): such a shipped scene cannot load here, and
/// the tests over every shipped scene check its error instead.
pub fn needs_a_missing_engine(text: &str) -> bool {
    let engine = toml::from_str::<toml::Table>(text).ok().and_then(|t| {
        t.get("simulation")?
            .get("engine")?
            .as_str()
            .map(str::to_owned)
    });
    cfg!(not(feature = "rapier")) && engine.as_deref() == Some("rapier")
}

/// The error a build without the cargo feature `rapier` gives for `engine = "rapier"`.
pub const NO_RAPIER: &str = "this build has no rapier engine (cargo feature `rapier`";
