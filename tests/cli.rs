//! The binary, run as a user runs it: output formats, exit codes and error messages.

use std::process::Command;

fn inbetween(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn interp_json_shows_the_lecture_example() {
    let (code, out, err) = inbetween(&[
        "interp",
        "--mode",
        "slerp,nlerp,matrix-lerp",
        "--steps",
        "4",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<serde_json::Value> = serde_json::from_str(&out).unwrap();
    assert_eq!(rows.len(), 3 * 5);
    let at = |mode: &str, t: f64| {
        rows.iter()
            .find(|r| r["mode"] == mode && (r["t"].as_f64().unwrap() - t).abs() < 1e-12)
            .unwrap()
            .clone()
    };
    // Slerp advances 30° a second, nlerp does not, both end at 120° about (1, 1, 1).
    assert!((at("slerp", 1.0)["angle_deg"].as_f64().unwrap() - 30.0).abs() < 1e-9);
    assert!((at("nlerp", 1.0)["angle_deg"].as_f64().unwrap() - 30.0).abs() > 1.0);
    let end: Vec<f64> = at("slerp", 4.0)["quat_wxyz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for c in end {
        assert!((c - 0.5).abs() < 1e-12);
    }
    // Matrix lerp is no rotation halfway: no quaternion, determinant 1/4.
    let mid = at("matrix-lerp", 2.0);
    assert!(mid["quat_wxyz"].is_null());
    assert!((mid["det"].as_f64().unwrap() - 0.25).abs() < 1e-12);
    // At its keys it is one.
    assert!(!at("matrix-lerp", 0.0)["quat_wxyz"].is_null());
}

#[test]
fn interp_takes_keys_in_every_form() {
    let (code, out, err) = inbetween(&[
        "interp",
        "--mode",
        "all",
        "--steps",
        "2",
        "--format",
        "csv",
        "--key",
        "0:euler=0,0,0:order=zyx",
        "--key",
        "1:axis=0,1,0:angle=90",
        "--key",
        "2:quat=1,0,0,0",
    ]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines[0].starts_with("mode,t,qw,qx,qy,qz"));
    // A header, then every rotation mode (eleven, with glTF's hermite) at three instants.
    assert_eq!(lines.len(), 1 + 11 * 3);
}

#[test]
fn bad_input_is_exit_code_2_with_a_message() {
    for (args, needle) in [
        (
            vec!["interp", "--mode", "lerp"],
            "unknown rotation interpolation \"lerp\"",
        ),
        (
            vec!["interp", "--key", "x:quat=1,0,0,0"],
            "the time is not a finite number",
        ),
        (vec!["interp", "--key", "0:quat=0,0,0,0"], "zero length"),
        (
            vec!["interp", "--key", "0:axis=1,0:angle=3"],
            "axis takes 3 numbers",
        ),
        (vec!["interp", "--order", "XXY"], "--order"),
        (
            vec![
                "interp",
                "--key",
                "0:quat=1,0,0,0",
                "--key",
                "0:quat=1,0,0,0",
            ],
            "later than the previous",
        ),
        (vec!["interp", "--steps", "0"], "--steps"),
    ] {
        let (code, out, err) = inbetween(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// The built-in scene with every debug layer, into a folder that does not exist yet: what the
/// retired `demo` command did, now through `render` and its one pipeline.
#[test]
fn render_writes_the_built_in_scene_with_aovs_and_stats() {
    let dir = std::env::temp_dir().join(format!("inbetween-cli-aov-{}", std::process::id()));
    let out = dir.join("nested/lecture");
    let (code, stdout, err) = inbetween(&[
        "render",
        "--frames",
        "24",
        "--out",
        out.to_str().unwrap(),
        "--resolution",
        "64x36",
        "--samples",
        "1",
        "--format",
        "png,exr",
        "--aov",
        "normal,cost",
        "--stats",
        "--threads",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("Mrays/s"), "{stdout}");
    let film = inbetween::output::image::read_exr(&out.join("frame_0024.exr")).unwrap();
    assert_eq!((film.width(), film.height()), (64, 36));
    assert!(film.layer("normal").is_some() && film.layer("cost").is_some());
    assert!(film.layer("depth").is_none());
    let png = inbetween::output::image::read_png(&out.join("frame_0024.png")).unwrap();
    assert_eq!((png.width(), png.height()), (64, 36));
    let cost = inbetween::output::image::read_png(&out.join("frame_0024.cost.png")).unwrap();
    assert_eq!((cost.width(), cost.height()), (64, 36));
    assert!(!out.join("frame_0024.depth.png").exists());
    // No temporary files are left beside the frames.
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
    std::fs::remove_dir_all(&dir).ok();
}

/// The completion scripts come from the command line's own definition: bash accepts the
/// script (`bash -n`), and every script names the commands and a command's flags.
#[test]
fn completions_are_scripts_that_name_the_commands_and_flags() {
    let dir = std::env::temp_dir().join(format!("inbetween-cli-complete-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for shell in ["bash", "zsh", "fish", "powershell", "elvish"] {
        let (code, out, err) = inbetween(&["completions", shell]);
        assert_eq!(code, 0, "{shell}: {err}");
        for word in ["render", "turntable", "golden", "skip-existing", "aov"] {
            assert!(out.contains(word), "{shell}: no {word}");
        }
        if shell == "bash" {
            let path = dir.join("inbetween.bash");
            std::fs::write(&path, &out).unwrap();
            let check = Command::new("bash").arg("-n").arg(&path).output();
            if let Ok(check) = check {
                assert!(
                    check.status.success(),
                    "bash -n: {}",
                    String::from_utf8_lossy(&check.stderr)
                );
            }
        }
    }
    let (code, _, err) = inbetween(&["completions", "tcsh"]);
    assert_eq!(code, 2, "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The man page is roff that `man` renders (when `man` is installed), with a section for each
/// command and its flags.
#[test]
fn the_man_page_renders_and_documents_every_command() {
    let (code, page, err) = inbetween(&["man"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        page.starts_with(".ie") || page.starts_with(".TH"),
        "{}",
        &page[..80]
    );
    for section in [
        "INBETWEEN RENDER",
        "INBETWEEN GOLDEN CHECK",
        "INBETWEEN TURNTABLE",
    ] {
        assert!(page.contains(section), "no section {section}");
    }
    // No text line that roff would take for a request.
    for line in page.lines() {
        if let Some(rest) = line.strip_prefix('.') {
            let request = rest.split_whitespace().next().unwrap_or("");
            assert!(
                !request.is_empty()
                    && request
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || "\\\"'".contains(c)),
                "not a roff request: {line}"
            );
        }
    }
    let dir = std::env::temp_dir().join(format!("inbetween-cli-man-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("inbetween.1");
    std::fs::write(&path, &page).unwrap();
    let rendered = Command::new("man")
        .args(["-l", "-P", "cat"])
        .arg(&path)
        .env("MANWIDTH", "100")
        .env("LC_ALL", "C")
        .output();
    match rendered {
        Ok(r) => {
            assert!(
                r.status.success(),
                "man -l: {}",
                String::from_utf8_lossy(&r.stderr)
            );
            let text = String::from_utf8_lossy(&r.stdout);
            assert!(text.contains("--skip-existing"), "{text}");
            assert!(text.contains("inbetween render"), "{text}");
        }
        // No man on this machine: the roff check above stands alone.
        Err(e) => eprintln!("man not run: {e}"),
    }
    std::fs::remove_dir_all(&dir).ok();
}
