//! `render` run as a user runs it (ARCHITECTURE.md: Contracts, the command line; Contracts, files and failures): which frame files it writes for each
//! `--frames`, `--out` and `--format`, the provenance in their metadata, shards and thread
//! counts that give the same bytes, resuming after `kill -9` and stopping on Ctrl-C,
//! `--preview`, the built-in scene, and `check`'s summary. Every test works in a fresh folder
//! under the system's temporary folder, removed at the end.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

use inbetween::output::image::{read_exr_metadata, read_png, read_png_metadata, verify_image};

mod common;
use common::*;

#[test]
fn frames_out_and_formats_pick_the_files() {
    let dir = TempDir::new("frames");
    let scene = dir.write("small.toml", SMALL);
    let cases: [(&str, &[u64]); 4] = [
        ("4", &[4]),
        ("1-3", &[1, 2, 3]),
        ("0-6:3", &[0, 3, 6]),
        ("5,0-1,5", &[0, 1, 5]),
    ];
    for (i, (spec, frames)) in cases.into_iter().enumerate() {
        let out = dir.join(&format!("seq{i}"));
        let pattern = out.join("frame_####.png");
        let (code, stdout, err) = go("render --frames", &[spec, s(&scene), "--out", s(&pattern)]);
        assert_eq!(code, 0, "{spec}: {err}");
        assert_eq!(names(&out), frame_names(frames, "png"), "{spec}: {stdout}");
        let summary = format!("{} frames rendered", frames.len());
        assert!(stdout.contains(&summary), "{stdout}");
    }
    // A folder: FOLDER/frame_####.png.
    let folder = dir.join("folder");
    let (code, _, err) = go("render --frames 2", &[s(&scene), "--out", s(&folder)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(names(&folder), frame_names(&[2], "png"));
    // Formats: exr alone, and both beside each other.
    for (format, exts) in [("exr", vec!["exr"]), ("png,exr", vec!["exr", "png"])] {
        let out = dir.join(&format.replace(',', "-"));
        let pattern = out.join("frame_####.png");
        let more = [s(&scene), "--out", s(&pattern), "--format", format];
        let (code, _, err) = go("render --frames 0-1", &more);
        assert_eq!(code, 0, "{err}");
        let want: BTreeSet<String> = exts.iter().flat_map(|e| frame_names(&[0, 1], e)).collect();
        assert_eq!(names(&out), want, "--format {format}");
        for n in &want {
            verify_image(&out.join(n)).unwrap();
        }
    }
}

#[test]
fn frames_carry_the_scene_hash_frame_and_version() {
    let dir = TempDir::new("meta");
    let scene = dir.write("small.toml", SMALL);
    let hash = check_hash(&scene);
    // FNV-1a of the file's bytes, as the loader documents.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in SMALL.bytes() {
        h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    assert_eq!(hash, format!("{h:016x}"));
    let out = dir.join("o");
    let pattern = out.join("frame_####.png");
    let more = [s(&scene), "--out", s(&pattern)];
    let (code, _, err) = go("render --frames 3,5 --format png,exr", &more);
    assert_eq!(code, 0, "{err}");
    for frame in [3u64, 5] {
        let png = out.join(format!("frame_{frame:04}.png"));
        let bytes = std::fs::read(&png).unwrap();
        let chunk = format!("tEXtinbetween:scene_hash\0{hash}");
        let found = bytes.windows(chunk.len()).any(|w| w == chunk.as_bytes());
        assert!(found, "no tEXt chunk with the hash in {}", png.display());
        let exr = png.with_extension("exr");
        let (png_meta, exr_meta) = (read_png_metadata(&png), read_exr_metadata(&exr));
        for meta in [png_meta.unwrap(), exr_meta.unwrap()] {
            let get = |k: &str| meta.get(k).map(str::to_owned);
            assert_eq!(get("inbetween:scene_hash"), Some(hash.clone()));
            assert_eq!(get("inbetween:frame"), Some(frame.to_string()));
            let version = env!("CARGO_PKG_VERSION").to_owned();
            assert_eq!(get("inbetween:version"), Some(version));
        }
    }
}

/// The frame numbers a render reports as written.
fn rendered_frames(stdout: &str) -> Vec<u64> {
    let lines = stdout.lines().filter(|l| l.contains("(t = "));
    let number = |l: &str| l.strip_prefix("frame ")?.split(' ').next()?.parse().ok();
    lines.map(|l| number(l).unwrap()).collect()
}

#[test]
fn shards_in_separate_processes_equal_one_process() {
    let dir = TempDir::new("shards");
    let scene = dir.write("small.toml", SMALL);
    let (whole, sharded) = (dir.join("whole"), dir.join("sharded"));
    let (code, _, err) = go("render", &[s(&scene), "--out", s(&whole)]);
    assert_eq!(code, 0, "{err}");
    let shard = |i: usize| {
        let mut c = Command::new(BIN);
        c.args(format!("render --shard {i}/3 --out").split(' '));
        spawn(c.args([s(&sharded), s(&scene)]))
    };
    let children: Vec<Child> = (0..3).map(shard).collect();
    let mut blocks = Vec::new();
    for c in children {
        let (code, out, err) = finish(c);
        assert_eq!(code, 0, "{err}");
        blocks.push(rendered_frames(&out));
    }
    // Contiguous blocks of 3, 2 and 2 frames; each frame exactly once.
    assert_eq!(blocks, [vec![0, 1, 2], vec![3, 4], vec![5, 6]]);
    assert_eq!(names(&whole), frame_names(&[0, 1, 2, 3, 4, 5, 6], "png"));
    assert_same_files(&whole, &sharded);
}

#[test]
fn one_and_two_threads_give_the_same_bytes() {
    let dir = TempDir::new("threads");
    let (a, b) = (dir.join("one"), dir.join("two"));
    for (out, threads) in [(&a, "1"), (&b, "2")] {
        let words = "render --frames 0-40:20 --resolution 96x54 --samples 2 --threads";
        let (code, stdout, err) = go(words, &[threads, s(&lecture()), "--out", s(out)]);
        assert_eq!(code, 0, "{err}");
        assert!(stdout.contains(&format!("{threads} threads")), "{stdout}");
    }
    assert_eq!(names(&a), frame_names(&[0, 20, 40], "png"));
    assert_same_files(&a, &b);
}

/// A render of the lecture scene slow enough (about 0.1 s a frame) to be stopped midway.
fn slow_render(out: &Path, frames: &str, extra: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.args(["render", s(&lecture()), "--frames", frames, "--out", s(out)])
        .args("--resolution 854x480 --samples 1 --threads 1".split(' '))
        .args(extra);
    c
}

/// Waits until `dir` holds at least `n` frame files (failing if the child ends or 60 s pass).
fn wait_for_frames(child: &mut Child, dir: &Path, n: usize) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while names(dir).len() < n {
        let running = child.try_wait().unwrap().is_none();
        assert!(running, "the render ended early");
        assert!(Instant::now() < deadline, "no frames after 60 s");
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn a_killed_render_resumes_to_the_same_bytes() {
    let dir = TempDir::new("resume");
    let (killed, reference) = (dir.join("killed"), dir.join("reference"));
    let whole = spawn(&mut slow_render(&reference, "0-11", &[]));
    let mut child = spawn(&mut slow_render(&killed, "0-11", &[]));
    wait_for_frames(&mut child, &killed, 2);
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let after_kill = names(&killed);
    let n = after_kill.len();
    assert!((2..12).contains(&n), "{after_kill:?}");
    for n in &after_kill {
        assert!(n.starts_with("frame_"), "{n}");
        verify_image(&killed.join(n)).unwrap_or_else(|e| panic!("{n} after kill -9: {e}"));
    }
    let mut rerun = slow_render(&killed, "0-11", &["--skip-existing"]);
    let (code, stdout, err) = finish(spawn(&mut rerun));
    assert_eq!(code, 0, "{err}");
    let skipped = stdout.lines().filter(|l| l.ends_with("exists, skipped"));
    assert_eq!(skipped.count(), n, "{stdout}");
    let summary = format!("{} frames rendered, {n} skipped", 12 - n);
    assert!(stdout.contains(&summary), "{stdout}");
    assert_eq!(finish(whole).0, 0);
    let all: Vec<u64> = (0..12).collect();
    assert_eq!(names(&reference), frame_names(&all, "png"));
    assert_same_files(&reference, &killed);
}

#[test]
fn ctrl_c_stops_with_130_and_complete_frames() {
    let dir = TempDir::new("sigint");
    let out = dir.join("o");
    let mut child = spawn(&mut slow_render(&out, "0-23", &[]));
    wait_for_frames(&mut child, &out, 1);
    let pid = child.id().to_string();
    let kill = Command::new("kill").args(["-INT", &pid]).status();
    assert!(kill.unwrap().success());
    let (code, _, err) = finish(child);
    assert_eq!(code, 130, "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let left = names(&out);
    assert!(!left.is_empty() && left.len() < 24, "{left:?}");
    for n in &left {
        verify_image(&out.join(n)).unwrap();
    }
}

#[test]
fn preview_is_a_quarter_of_each_side() {
    let dir = TempDir::new("preview");
    let scene = dir.write("small.toml", SMALL);
    let out = dir.join("o");
    for (res, want) in [("--resolution 128x72", (32, 18)), ("", (8, 4))] {
        let words = format!("render --frames 1 --preview {res}");
        let (code, _, err) = go(&words, &[s(&scene), "--out", s(&out)]);
        assert_eq!(code, 0, "{err}");
        let film = read_png(&out.join("frame_0001.png")).unwrap();
        assert_eq!((film.width(), film.height()), want, "{res:?}");
    }
}

#[test]
fn check_prints_the_summary() {
    let dir = TempDir::new("check");
    let scene = dir.write("small.toml", SMALL);
    let (code, out, err) = go("check", &[s(&scene)]);
    assert_eq!(code, 0, "{err}");
    for needle in [
        "small.toml: ok",
        "frames     0-6 (7 frames at 24 fps",
        "objects    2: ball, box",
        "lights     1",
        "materials  1: red",
        "captions   0",
    ] {
        assert!(out.contains(needle), "{needle} not in {out}");
    }
    let (code, out, err) = go("check", &[s(&lecture())]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("frames     0-59 (60 frames"), "{out}");
    let objects = "objects    8: floor, matrix-lerp, euler, slerp";
    assert!(
        out.contains(objects) && out.contains("lights     2") && out.contains("captions   4"),
        "{out}"
    );
}

#[test]
fn render_without_a_scene_renders_the_lecture_scene() {
    let dir = TempDir::new("default");
    let words = "render --frames 0 --resolution 32x18 --samples 1";
    let (code, _, err) = go_in(Some(dir.path()), words, &[]);
    assert_eq!(code, 0, "{err}");
    let frame = dir.join("out/lecture/frame_0000.png");
    let film = read_png(&frame).unwrap();
    assert_eq!((film.width(), film.height()), (32, 18));
    assert_eq!(names(&dir.join("out/lecture")), frame_names(&[0], "png"));
    let hash = read_png_metadata(&frame)
        .unwrap()
        .get("inbetween:scene_hash")
        .map(str::to_owned);
    assert_eq!(hash, Some(check_hash(&lecture())));
}
