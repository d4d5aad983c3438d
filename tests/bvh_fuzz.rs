//! The BVH parser never panics, whatever the bytes (ARCHITECTURE.md: Contracts, files and
//! failures): random bytes (as lossy UTF-8, as `read` sees them), BVH-like noise, and valid
//! files mutated by deleting a byte range, duplicating, swapping or dropping lines, replacing a
//! number (by `nan`, `inf`, `-1`, `0`, `1e300`, a huge count, a word), inserting a keyword, or
//! truncating. Each text parses or fails with a line the text has; a text that parses is posed
//! at every joint and frame without panicking, and its rows hold exactly the declared values.
//!
//! `BVH_FUZZ_CASES=N` sets the case count of each property (default 256).

use proptest::prelude::*;

use inbetween::import::bvh::{self, Bvh};
use inbetween::import::bvh_pose::{euler_deg, euler_sequence, local_rotation, local_translation};

const SMALL: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
  JOINT Leg
  {
    OFFSET 2 -10 0
    CHANNELS 2 Xrotation Yrotation
  }
}
MOTION
Frames: 3
Frame Time: 0.0333333
1 2 3 90 0 0 0 0 0 5 5
4 5 6 0 90 0 10 20 30 5 5
4 5 6 0 90 0 10 20 30 -5 1e2
";

const WALK: &str = include_str!("../scenes/mocap_walk.bvh");

const SEEDS: [&str; 2] = [SMALL, WALK];

fn cases() -> u32 {
    std::env::var("BVH_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(256)
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Parses `text`; on success poses every joint at every frame, on failure checks the line.
fn exercise(text: &str) -> Result<(), TestCaseError> {
    match bvh::parse(text) {
        Ok(b) => pose_all(&b),
        Err(e) => {
            let lines = text.lines().count().max(1);
            prop_assert!(
                e.line >= 1 && e.line <= lines,
                "line {} of {lines}: {e}",
                e.line
            );
            prop_assert!(!e.to_string().is_empty());
            Ok(())
        }
    }
}

fn pose_all(b: &Bvh) -> Result<(), TestCaseError> {
    prop_assert!(b.frame_count() >= 1);
    prop_assert!(b.frame_time > 0.0 && b.frame_time.is_finite());
    prop_assert_eq!(b.motion.len(), b.frame_count() * b.channel_count);
    for (j, joint) in b.joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            prop_assert!(p < j);
        }
        let _ = euler_sequence(joint);
        for f in 0..b.frame_count() {
            let v = b.joint_values(j, f);
            let q = local_rotation(joint, v);
            prop_assert!((q.length() - 1.0).abs() < 1e-9);
            prop_assert!(local_translation(joint, v, 0.01).is_finite());
            let _ = euler_deg(joint, v);
        }
    }
    Ok(())
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Duplicate(usize),
    Swap(usize, usize),
    Drop(usize),
    Number(usize, &'static str),
    Insert(usize, &'static str),
    Truncate(usize),
}

const NUMBERS: [&str; 10] = [
    "nan",
    "inf",
    "-1",
    "0",
    "1e300",
    "99999999999",
    "x",
    "",
    "1.5.2",
    "-0",
];
const WORDS: [&str; 10] = [
    "{",
    "}",
    "JOINT J",
    "End Site",
    "CHANNELS 3 Xrotation",
    "MOTION",
    "ROOT R",
    "OFFSET 1 2",
    "Frames: 2",
    "Frame Time: 0",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(a, n)| Mutation::Delete(a, n)),
        any::<usize>().prop_map(Mutation::Duplicate),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::Swap(a, b)),
        any::<usize>().prop_map(Mutation::Drop),
        (any::<usize>(), prop::sample::select(&NUMBERS[..]))
            .prop_map(|(a, s)| Mutation::Number(a, s)),
        (any::<usize>(), prop::sample::select(&WORDS[..]))
            .prop_map(|(a, s)| Mutation::Insert(a, s)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

/// Byte offsets of the numbers of `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let s = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b".eE-+".contains(&b[i])) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

fn apply(text: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let n = lines.len().max(1);
    let char_at = |a: usize| {
        let mut k = a % (text.len() + 1);
        while !text.is_char_boundary(k) {
            k -= 1;
        }
        k
    };
    match *m {
        Mutation::Delete(a, len) => {
            let s = char_at(a);
            let e = char_at(s + len).max(s);
            format!("{}{}", &text[..s], &text[e..])
        }
        Mutation::Duplicate(a) => {
            let mut l = lines.clone();
            if !l.is_empty() {
                l.insert(a % n, lines[a % n]);
            }
            l.join("\n")
        }
        Mutation::Swap(a, b) => {
            let mut l = lines.clone();
            if !l.is_empty() {
                l.swap(a % n, b % n);
            }
            l.join("\n")
        }
        Mutation::Drop(a) => {
            let mut l = lines.clone();
            if !l.is_empty() {
                l.remove(a % n);
            }
            l.join("\n")
        }
        Mutation::Number(a, s) => {
            let nums = numbers(text);
            if nums.is_empty() {
                return text.to_owned();
            }
            let (x, y) = nums[a % nums.len()];
            format!("{}{}{}", &text[..x], s, &text[y..])
        }
        Mutation::Insert(a, s) => {
            let mut l = lines.clone();
            l.insert(a % (l.len() + 1), s);
            l.join("\n")
        }
        Mutation::Truncate(a) => text[..char_at(a)].to_owned(),
    }
}

#[test]
fn the_seeds_parse() {
    for s in SEEDS {
        pose_all(&bvh::parse(s).unwrap()).unwrap();
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        exercise(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn bvh_like_noise_never_panics(
        text in "(HIERARCHY|ROOT [a-z]{1,3}|JOINT [a-z]{1,3}|End Site|OFFSET|CHANNELS [0-9]|[XYZ](position|rotation)|MOTION|Frames:|Frame Time:|[-0-9.e]{1,5}|[{}\n ]){0,60}"
    ) {
        exercise(&text)?;
    }

    #[test]
    fn mutated_files_never_panic(
        seed in prop::sample::select(&SEEDS[..]),
        mutations in prop::collection::vec(mutation(), 1..5),
    ) {
        let mut text = seed.to_owned();
        for m in &mutations {
            text = apply(&text, m);
        }
        exercise(&text)?;
    }
}

/// Speed: a 10,000-frame take of the walk (17 joints, 54 channels, 4 MB) parses in
/// milliseconds (69 ms measured in a release build; the bound leaves room for slow CI).
#[test]
fn a_ten_thousand_frame_take_parses_in_milliseconds() {
    let cut = WALK.find("MOTION").unwrap();
    let rows: Vec<&str> = WALK[cut..].lines().skip(3).collect();
    let mut text = WALK[..cut].to_owned();
    text.push_str("MOTION\nFrames: 10000\nFrame Time: 0.0333333\n");
    for i in 0..10_000 {
        text.push_str(rows[i % rows.len()]);
        text.push('\n');
    }
    let start = std::time::Instant::now();
    let b = bvh::parse(&text).unwrap();
    let took = start.elapsed();
    eprintln!(
        "parsed {} frames x {} channels ({} bytes) in {:.1} ms",
        b.frame_count(),
        b.channel_count,
        text.len(),
        took.as_secs_f64() * 1e3
    );
    assert_eq!(b.frame_count(), 10_000);
    assert!(took.as_secs_f64() < 2.0, "{took:?}");
}
