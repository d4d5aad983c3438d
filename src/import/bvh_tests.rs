//! The BVH parser on small files: the hierarchy, End Sites, motion rows, and each kind of bad
//! input as its typed error with the line.

use glam::{DQuat, DVec3};

use super::*;
use crate::import::bvh_pose::{euler_deg, euler_sequence, local_rotation, local_translation};
use crate::interp::euler::EulerSeq;

const TWO_JOINTS: &str = "HIERARCHY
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
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 90 0 0 0 0 0
4 5 6 0 90 0 10 20 30
";

fn kind(text: &str) -> (usize, BvhErrorKind) {
    let e = parse(text).unwrap_err();
    (e.line, e.kind)
}

#[test]
fn hierarchy_channels_end_sites_and_rows() {
    let b = parse(TWO_JOINTS).unwrap();
    assert_eq!(b.joints.len(), 2);
    assert_eq!(b.joints[1].name, "Chest");
    assert_eq!(b.joints[1].parent, Some(0));
    assert_eq!(b.joints[1].offset, DVec3::new(0.0, 10.0, 0.0));
    assert_eq!(b.joints[1].first_channel, 6);
    assert_eq!(b.joints[1].end_site, Some(DVec3::new(0.0, 5.0, 0.0)));
    assert_eq!(b.joints[0].end_site, None);
    assert_eq!(b.channel_count, 9);
    assert_eq!(b.frame_count(), 2);
    assert!((b.frame_time - 0.0333333).abs() < 1e-15);
    assert_eq!(b.joint_values(1, 1), &[10.0, 20.0, 30.0]);
    assert_eq!(b.joints[2 - 1].line, 6);
}

#[test]
fn zxy_channels_at_90_0_0_turn_x_to_y() {
    let b = parse(TWO_JOINTS).unwrap();
    let q = local_rotation(&b.joints[0], b.joint_values(0, 0));
    assert!((q * DVec3::X - DVec3::Y).length() < 1e-12);
    // (0, 90, 0) in Z X Y is a quarter turn about X: +Y to +Z.
    let q = local_rotation(&b.joints[0], b.joint_values(0, 1));
    assert!((q * DVec3::Y - DVec3::Z).length() < 1e-12);
}

#[test]
fn listed_order_is_intrinsic_composition() {
    let b = parse(TWO_JOINTS).unwrap();
    let (a, bb, c) = (10f64.to_radians(), 20f64.to_radians(), 30f64.to_radians());
    let want = DQuat::from_rotation_z(a) * DQuat::from_rotation_x(bb) * DQuat::from_rotation_y(c);
    let q = local_rotation(&b.joints[1], b.joint_values(1, 1));
    assert!(q.dot(want).abs() > 1.0 - 1e-14);
    // The same as the scipy sequence "ZXY" (intrinsic) at the listed angles.
    let seq = euler_sequence(&b.joints[1]).unwrap().unwrap();
    assert_eq!(seq, EulerSeq::parse("ZXY").unwrap());
    assert_eq!(
        euler_deg(&b.joints[1], b.joint_values(1, 1)),
        [10.0, 20.0, 30.0]
    );
    let e = crate::interp::euler::euler_to_quat(seq, DVec3::new(a, bb, c));
    assert!(e.dot(want).abs() > 1.0 - 1e-14);
}

#[test]
fn position_channels_move_the_root() {
    let b = parse(TWO_JOINTS).unwrap();
    assert_eq!(
        local_translation(&b.joints[0], b.joint_values(0, 1), 1.0),
        DVec3::new(4.0, 5.0, 6.0)
    );
    assert_eq!(
        local_translation(&b.joints[1], b.joint_values(1, 1), 0.01),
        DVec3::new(0.0, 0.1, 0.0)
    );
}

#[test]
fn fewer_rotation_channels_pad_the_sequence() {
    let text = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 2 Yrotation Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 1\n5 6\n";
    let b = parse(text).unwrap();
    let seq = euler_sequence(&b.joints[0]).unwrap().unwrap();
    assert_eq!(seq, EulerSeq::parse("YXZ").unwrap());
    assert_eq!(euler_deg(&b.joints[0], b.row(0)), [5.0, 6.0, 0.0]);
    let twice = text.replace("Yrotation Xrotation", "Xrotation Xrotation");
    let b = parse(&twice).unwrap();
    assert!(euler_sequence(&b.joints[0]).is_err());
}

#[test]
fn braces_against_names_and_lower_case_keywords() {
    let text = "hierarchy\nroot Hips{\noffset 0 0 0\nchannels 1 XROTATION\n}\nmotion\nframes: 1\nframe time: 0.5\n7\n";
    let b = parse(text).unwrap();
    assert_eq!(b.joints[0].name, "Hips");
    assert_eq!(b.row(0), &[7.0]);
}

#[test]
fn bad_inputs_are_typed_errors_with_lines() {
    let t = TWO_JOINTS;
    // A missing closing brace.
    let cut = t.replace("    }\n  }\n}\n", "    }\n  }\n");
    assert!(matches!(
        kind(&cut).1,
        BvhErrorKind::Expected { .. } | BvhErrorKind::UnclosedBrace
    ));
    let unclosed = &t[..t.find("MOTION").unwrap()].replace("}\n}\n", "}\n");
    assert_eq!(kind(unclosed).1, BvhErrorKind::UnclosedBrace);
    // CHANNELS count wrong.
    let c = t.replace("CHANNELS 3 Zrotation", "CHANNELS 4 Zrotation");
    assert_eq!(
        kind(&c),
        (
            9,
            BvhErrorKind::ChannelCount {
                declared: 4,
                listed: 3
            }
        )
    );
    assert!(matches!(
        kind(&t.replace(
            "Zrotation Xrotation Yrotation\n    End",
            "Zrotation Xrot Yrotation\n    End"
        ))
        .1,
        BvhErrorKind::UnknownChannel(_)
    ));
    // Non-numeric and non-finite values.
    assert_eq!(
        kind(&t.replace("4 5 6 0 90", "4 five 6 0 90")),
        (20, BvhErrorKind::NotANumber("five".into()))
    );
    assert!(matches!(
        kind(&t.replace("OFFSET 0 10 0", "OFFSET 0 inf 0")).1,
        BvhErrorKind::NotFinite(_)
    ));
    assert!(matches!(
        kind(&t.replace("1 2 3 90", "NaN 2 3 90")).1,
        BvhErrorKind::NotFinite(_)
    ));
    // Frame count mismatch, both ways.
    assert_eq!(
        kind(&t.replace("Frames: 2", "Frames: 3")).1,
        BvhErrorKind::FrameCount {
            declared: 3,
            found: 2
        }
    );
    assert_eq!(
        kind(&t.replace("Frames: 2", "Frames: 1")).1,
        BvhErrorKind::FrameCount {
            declared: 1,
            found: 2
        }
    );
    assert!(matches!(
        kind(&t.replace("Frames: 2", "Frames: 99999999999999999999")).1,
        BvhErrorKind::Expected { .. }
    ));
    assert_eq!(
        kind(&t.replace("Frames: 2", "Frames: 0")).1,
        BvhErrorKind::NoFrames(0)
    );
    // Zero or negative frame time.
    assert_eq!(
        kind(&t.replace("0.0333333", "0")).1,
        BvhErrorKind::FrameTime(0.0)
    );
    assert_eq!(
        kind(&t.replace("0.0333333", "-1")).1,
        BvhErrorKind::FrameTime(-1.0)
    );
    // Rows too long or too short.
    assert_eq!(
        kind(&t.replace("10 20 30", "10 20 30 40")),
        (
            20,
            BvhErrorKind::RowLength {
                row: 1,
                found: 10,
                expected: 9
            }
        )
    );
    assert_eq!(
        kind(&t.replace("10 20 30", "10 20")).1,
        BvhErrorKind::RowLength {
            row: 1,
            found: 8,
            expected: 9
        }
    );
    // Structure.
    assert!(matches!(kind("").1, BvhErrorKind::Expected { .. }));
    assert!(matches!(
        kind("HIERARCHY\nMOTION\n").1,
        BvhErrorKind::Expected { .. }
    ));
    assert_eq!(kind("HIERARCHY\nROOT\n{\n").1, BvhErrorKind::NoName);
    assert!(matches!(
        kind("HIERARCHY\nJOINT A\n{\n").1,
        BvhErrorKind::Expected { .. }
    ));
    let two_ends = t.replace(
        "      OFFSET 0 5 0\n    }\n",
        "      OFFSET 0 5 0\n    }\n    End Site\n    {\n      OFFSET 1 1 1\n    }\n",
    );
    assert_eq!(kind(&two_ends).1, BvhErrorKind::TwoEndSites);
    let many = format!(
        "HIERARCHY\nROOT A\n{{\nOFFSET 0 0 0\nCHANNELS 65 {}\n}}\n",
        "Xrotation ".repeat(65)
    );
    assert_eq!(kind(&many).1, BvhErrorKind::TooManyChannels(65));
}

#[test]
fn errors_name_the_file_and_line() {
    let dir = std::env::temp_dir().join(format!("inbetween-bvh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.bvh");
    std::fs::write(&path, TWO_JOINTS.replace("Frames: 2", "Frames: 3")).unwrap();
    let msg = read(&path).unwrap_err().to_string();
    assert!(msg.contains("bad.bvh:20: Frames says 3"), "{msg}");
    assert!(read(&dir.join("missing.bvh")).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn deep_nesting_does_not_recurse() {
    let n = 3000;
    let mut t = String::from("HIERARCHY\n");
    for i in 0..n {
        t.push_str(if i == 0 {
            "ROOT j0\n{\nOFFSET 0 0 0\n"
        } else {
            ""
        });
        if i > 0 {
            t.push_str(&format!("JOINT j{i}\n{{\nOFFSET 0 1 0\n"));
        }
    }
    t.push_str(&"}\n".repeat(n));
    t.push_str("MOTION\nFrames: 1\nFrame Time: 1\n\n");
    // No channels: the row is empty, and an empty line is not a row.
    assert!(matches!(
        kind(&t).1,
        BvhErrorKind::FrameCount {
            declared: 1,
            found: 0
        }
    ));
}
