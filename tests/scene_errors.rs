//! Bad input to the scene commands: exit code 2 with file:line:column and nothing written for
//! bad scenes and bad arguments, limits, and exit code 1 for a failed job.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

mod common;
use common::*;

/// (name, from, to, body, line text, column token, message part): see [`BAD`].
type BadScene = (Str, Str, Str, Str, Str, Option<Str>, Str);
type Str = &'static str;

/// Bad variants of `SMALL`: (name, replace this, by this, the body of an object appended when
/// not empty, the text of the line the message names, the token at its column, a part of the
/// message). The column is unchecked where the token is `None` (syntax errors at line ends).
#[rustfmt::skip]
const BAD: [BadScene; 15] = [
    ("unknown-key", "", "", "rotat = { quat_wxyz = [1, 0, 0, 0] }", "rotat =", Some("rotat"), "did you mean `rotate`"),
    ("nan", "", "", "shape = { sphere = { radius = nan } }", "radius = nan", Some("nan"), "finite"),
    ("inf", "", "", "translate = [0.0, inf, 0.0]", "inf, 0.0", Some("["), "not finite"),
    ("zero-axis", "", "", "rotate = { axis_deg = [0, 0, 0], angle_deg = 30.0 }", "axis_deg = [0, 0, 0]", Some("[0, 0, 0]"), "zero length"),
    ("key-times", "{ t = 0.25, axis_deg", "{ t = 0.0, axis_deg", "", "interpolate = \"slerp\"", Some("0.0, axis_deg"), "not after the previous"),
    ("not-a-rotation", "", "", "rotate = { matrix = [[2, 0, 0], [0, 1, 0], [0, 0, 1]] }", "matrix =", Some("[["), "not a rotation"),
    ("unknown-material", "material = \"red\"", "material = \"rde\"", "", "material = \"rde\"", Some("\"rde\""), "did you mean \"red\""),
    ("unknown-parent", "", "", "parent = \"bal\"", "parent = \"bal\"", Some("\"bal\""), "did you mean \"ball\""),
    ("parent-cycle", "name = \"ball\"", "name = \"ball\"\nparent = \"extra\"", "parent = \"ball\"", "parent = \"ball\"", Some("\"ball\""), "cycle (ball -> extra -> ball)"),
    ("negative-radius", "radius = 0.5", "radius = -0.5", "", "radius = -0.5", Some("-0.5"), "positive"),
    ("resolution", "[32, 18]", "[20000, 18]", "", "resolution =", Some("["), "outside the limits"),
    ("samples", "samples = 1", "samples = 100000", "", "samples =", Some("100000"), "1 to 65536"),
    ("missing-mesh", "", "", "shape = { mesh = { path = \"models/none.obj\" } }", "mesh =", Some("\"models"), "not found"),
    ("syntax", "", "", "shape = { sphere = { radius = 1 }", "radius = 1 }", None, "expected"),
    ("light-kind", "kind = \"point\"", "kind = \"spot\"", "", "kind = \"spot\"", Some("\"spot\""), "unknown light kind \"spot\""),
];

/// `SMALL` with `from` replaced by `to` (which must occur) and an object of body `body` appended.
fn variant(from: &str, to: &str, body: &str) -> String {
    assert!(SMALL.contains(from), "{from}");
    let mut text = SMALL.replacen(from, to, 1);
    if !body.is_empty() {
        text.push_str(&format!("\n[[objects]]\nname = \"extra\"\n{body}\n"));
    }
    text
}

#[test]
fn bad_scenes_are_exit_2_at_file_line_column_and_write_nothing() {
    for (name, from, to, body, line_text, col_token, needle) in BAD {
        let dir = TempDir::new("bad");
        let file = format!("{name}.toml");
        let text = variant(from, to, body);
        dir.write(&file, &text);
        let line_no = text.lines().position(|l| l.contains(line_text)).unwrap() + 1;
        let line = text.lines().nth(line_no - 1).unwrap();
        let place = match col_token {
            Some(tok) => format!("{file}:{line_no}:{}: ", line.find(tok).unwrap() + 1),
            None => format!("{file}:{line_no}:"),
        };
        let explicit = dir.join("explicit");
        for (words, more) in [
            ("check", vec![]),
            ("render", vec![]),
            ("render --out", vec![s(&explicit)]),
            ("sample", vec![]),
        ] {
            let args = [&more[..], &[file.as_str()]].concat();
            let (code, out, err) = go_in(Some(dir.path()), words, &args);
            assert_eq!(code, 2, "{name} {words}: {out}{err}");
            assert!(err.contains(&place), "{name} {words}: no {place} in {err}");
            assert!(err.contains(needle), "{name} {words}: no {needle} in {err}");
            assert!(!err.contains("panicked"), "{err}");
        }
        let left = names(dir.path());
        assert_eq!(left, BTreeSet::from([file.clone()]), "{name} wrote files");
    }
    // The matrix that is not a rotation is a fine key of a matrix-lerp track.
    let dir = TempDir::new("matrix-lerp");
    let body = "rotate = { interpolate = \"matrix-lerp\", keys = [ { t = 0.0, matrix = [[2, 0, 0], \
                [0, 1, 0], [0, 0, 1]] }, { t = 0.25, quat_wxyz = [1, 0, 0, 0] } ] }";
    let scene = dir.write("ok.toml", &variant("", "", body));
    let (code, _, err) = go("check", &[s(&scene)]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn bad_arguments_are_exit_2_and_write_nothing() {
    let dir = TempDir::new("args");
    dir.write("small.toml", SMALL);
    for (words, needle) in [
        ("render missing.toml", "missing.toml"),
        ("check missing.toml", "missing.toml"),
        ("render small.toml --frames x", "--frames"),
        ("render small.toml --frames 3-1", "backwards"),
        ("render small.toml --frames 7", "the scene's range 0-6"),
        ("render small.toml --frames 5-9 --out o", "outside"),
        ("sample small.toml --frames 99", "outside"),
        ("render small.toml --shard 3/3", "--shard"),
        ("render small.toml --shard 1 --out o", "--shard"),
        ("render small.toml --format jpg", "unknown format \"jpg\""),
    ] {
        let (code, stdout, err) = go_in(Some(dir.path()), words, &[]);
        assert_eq!(code, 2, "{words}: {stdout}{err}");
        assert!(err.contains(needle), "{words}: {err}");
    }
    assert_eq!(names(dir.path()), BTreeSet::from(["small.toml".to_owned()]));
}

/// Runs the binary for at most `secs` seconds: its exit code, or `None` if it was still running
/// (and was killed).
fn exit_within(cwd: &Path, args: &str, secs: u64) -> Option<i32> {
    let mut c = Command::new(BIN);
    let mut child = spawn(c.current_dir(cwd).args(args.split(' ')));
    let deadline = Instant::now() + Duration::from_secs(secs);
    while Instant::now() < deadline {
        if child.try_wait().unwrap().is_some() {
            return Some(finish(child).0);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    None
}

/// A scene's frame range of 2^64 frames is bad input (exit 2: limits are explicit, ARCHITECTURE.md, Contracts, files and failures),
/// not a panic or a job that never ends.
#[test]
fn a_huge_frame_range_is_bad_input() {
    let dir = TempDir::new("huge");
    let text = SMALL.replace("frames = [0, 6]", "frames = [0, 18446744073709551615]");
    dir.write("huge.toml", &text);
    for args in [
        "render huge.toml --out o",
        "sample huge.toml",
        "check huge.toml",
    ] {
        assert_eq!(exit_within(dir.path(), args, 10), Some(2), "{args}");
    }
}

#[test]
fn a_failed_job_is_exit_1() {
    let dir = TempDir::new("fail");
    let scene = dir.write("small.toml", SMALL);
    let file = dir.write("plain-file", "not a folder");
    let pattern = file.join("sub/frame_####.png");
    let (code, out, err) = go("render --frames 0", &[s(&scene), "--out", s(&pattern)]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("cannot create the output folder"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder");
}

/// A caption whose offset leaves its formula's domain at frame 8 fails `check` and `render`
/// before anything is rendered, naming the frame and the caption.
#[test]
fn a_caption_that_fails_at_a_frame_fails_check_and_render() {
    let dir = TempDir::new("caption-eval");
    let scene = dir.write(
        "c.toml",
        "[render]\nresolution = [32, 18]\nfps = 10\nframes = [0, 9]\nsamples = 1\n\
         [camera]\nposition = [0, 0, 5]\n\
         [[objects]]\nname = \"a\"\nshape = { sphere = { radius = 1 } }\n\
         [[captions]]\ntext = \"a\"\nobject = \"a\"\noffset = \"[0, sqrt(0.75 - t), 0]\"\n",
    );
    let (code, _, err) = go("check", &[s(&scene)]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("frame 8") && err.contains("c.toml:14:"),
        "{err}"
    );
    let out = dir.join("out");
    let (code, _, err) = go("render", &[s(&scene), "--out", s(&out)]);
    assert_eq!(code, 2, "{err}");
    assert!(!out.exists(), "nothing is rendered");
}
