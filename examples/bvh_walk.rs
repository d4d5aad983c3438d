//! Writes `scenes/mocap_walk.bvh`, the walk cycle of `scenes/mocap.toml`: the project cannot
//! ship the CMU motion-capture database, so the motion is generated here, not captured.
//!
//! ```text
//! cargo run --release --example bvh_walk > scenes/mocap_walk.bvh
//! cargo run --release --example bvh_walk -- 10000 > /tmp/long.bvh   # a long take, for timing
//! ```
//!
//! A 17-joint figure in centimetres (CMU's habit, so the scene imports it with `scale = 0.01`),
//! facing −Z, walks one cycle of 40 frames at 30 fps: sinusoidal hip flexion, knee bend, ankle,
//! arm swing against the legs, hip bob, sway and twist. The root's channels are
//! `Xposition Yposition Zposition Zrotation Xrotation Yrotation` (CMU's order); the arms list
//! theirs as `Yrotation Xrotation Zrotation` and the legs as `Zrotation Xrotation Yrotation`,
//! so more than one rotation order is in the file. The root faces backwards (yaw 180° ± 8°),
//! and its yaw is written wrapped to (−180°, 180°] as exporters do: between frames where it
//! crosses 180° the raw channel jumps by almost 360°, which interpolating the raw Euler angles
//! turns the long way round, and slerp does not (the lecture's point on real data).

use std::f64::consts::TAU;
use std::fmt::Write as _;

/// One joint: name, parent index, offset (cm), channel line, End Site offset.
struct J {
    name: &'static str,
    parent: Option<usize>,
    offset: [f64; 3],
    channels: &'static str,
    end: Option<[f64; 3]>,
}

const ROOT: &str = "Xposition Yposition Zposition Zrotation Xrotation Yrotation";
const ZXY: &str = "Zrotation Xrotation Yrotation";
const YXZ: &str = "Yrotation Xrotation Zrotation";

fn skeleton() -> Vec<J> {
    let j = |name, parent, offset, channels, end| J {
        name,
        parent,
        offset,
        channels,
        end,
    };
    // Built facing +Z (its left on +X, feet pointing +Z); the root's yaw of 180° turns it
    // to face −Z, the way it walks.
    vec![
        j("Hips", None, [0.0, 0.0, 0.0], ROOT, None),
        j("Spine", Some(0), [0.0, 12.0, 0.0], ZXY, None),
        j("Chest", Some(1), [0.0, 15.0, 0.0], ZXY, None),
        j("Neck", Some(2), [0.0, 20.0, 0.0], ZXY, None),
        j(
            "Head",
            Some(3),
            [0.0, 8.0, 1.0],
            ZXY,
            Some([0.0, 16.0, 2.0]),
        ),
        j("LeftArm", Some(2), [17.0, 16.0, 0.0], YXZ, None),
        j("LeftForeArm", Some(5), [0.0, -28.0, 0.0], YXZ, None),
        j(
            "LeftHand",
            Some(6),
            [0.0, -25.0, 0.0],
            YXZ,
            Some([0.0, -12.0, 0.0]),
        ),
        j("RightArm", Some(2), [-17.0, 16.0, 0.0], YXZ, None),
        j("RightForeArm", Some(8), [0.0, -28.0, 0.0], YXZ, None),
        j(
            "RightHand",
            Some(9),
            [0.0, -25.0, 0.0],
            YXZ,
            Some([0.0, -12.0, 0.0]),
        ),
        j("LeftUpLeg", Some(0), [9.0, -4.0, 0.0], ZXY, None),
        j("LeftLeg", Some(11), [0.0, -42.0, 0.0], ZXY, None),
        j(
            "LeftFoot",
            Some(12),
            [0.0, -40.0, 0.0],
            ZXY,
            Some([0.0, -6.0, 14.0]),
        ),
        j("RightUpLeg", Some(0), [-9.0, -4.0, 0.0], ZXY, None),
        j("RightLeg", Some(14), [0.0, -42.0, 0.0], ZXY, None),
        j(
            "RightFoot",
            Some(15),
            [0.0, -40.0, 0.0],
            ZXY,
            Some([0.0, -6.0, 14.0]),
        ),
    ]
}

/// The angle wrapped to (−180, 180], as exporters write it.
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// The channel values of one frame, joint after joint in the channel orders above.
fn row(i: usize, n: usize) -> Vec<f64> {
    let p = TAU * i as f64 / n as f64;
    let (s, c) = p.sin_cos();
    let stride = 130.0; // cm per cycle
    let mut v = Vec::new();
    // Hips: position, then Z X Y rotation (sway, pitch, yaw wrapped).
    let forward = -stride * i as f64 / n as f64; // walking towards −Z
    v.extend([0.0, 92.0 + 2.5 * (2.0 * p).cos(), forward]);
    v.extend([3.0 * s, 4.0, wrap(180.0 + 8.0 * s)]);
    // Spine, chest, neck, head: counter-twist, a slight lean.
    v.extend([0.0, 2.0, -4.0 * s]);
    v.extend([-1.5 * s, 1.0, -4.0 * s]);
    v.extend([0.0, -3.0, 0.0]);
    v.extend([0.0, -2.0, 3.0 * s]);
    // Arms (Y X Z): swing against the legs, elbows bent, hands relaxed.
    for side in [1.0, -1.0] {
        let swing = 22.0 * s * side;
        v.extend([0.0, swing, 6.0 * side]);
        v.extend([0.0, -(15.0 + 10.0 * (0.5 - 0.5 * s * side)), 0.0]);
        v.extend([0.0, -5.0, 0.0]);
    }
    // Legs (Z X Y): hip flexion (−X swings the foot forward), knee bends back, ankle.
    for side in [1.0, -1.0] {
        let phase = s * side;
        let knee = 5.0 + 30.0 * (0.5 + 0.5 * (p + side * 1.2).sin()).powi(2);
        v.extend([2.0 * side, -25.0 * phase, 0.0]);
        v.extend([0.0, knee, 0.0]);
        v.extend([0.0, -10.0 * c * side + 5.0, 0.0]);
    }
    v
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(40);
    let joints = skeleton();
    let mut out = String::new();
    out.push_str("HIERARCHY\n");
    // Write the tree depth first: each joint's children follow it, indented, inside its braces.
    fn write(out: &mut String, joints: &[J], k: usize, depth: usize) {
        let pad = "  ".repeat(depth);
        let j = &joints[k];
        let kw = if j.parent.is_none() { "ROOT" } else { "JOINT" };
        let count = j.channels.split_whitespace().count();
        let [x, y, z] = j.offset;
        let _ = writeln!(out, "{pad}{kw} {}\n{pad}{{", j.name);
        let _ = writeln!(out, "{pad}  OFFSET {x:.4} {y:.4} {z:.4}");
        let _ = writeln!(out, "{pad}  CHANNELS {count} {}", j.channels);
        for c in (0..joints.len()).filter(|&c| joints[c].parent == Some(k)) {
            write(out, joints, c, depth + 1);
        }
        if let Some([x, y, z]) = j.end {
            let _ = writeln!(
                out,
                "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET {x:.4} {y:.4} {z:.4}\n{pad}  }}"
            );
        }
        let _ = writeln!(out, "{pad}}}");
    }
    write(&mut out, &joints, 0, 0);
    let _ = writeln!(out, "MOTION\nFrames: {n}\nFrame Time: 0.0333333");
    for i in 0..n {
        let r: Vec<String> = row(i % 40, 40)
            .iter()
            .enumerate()
            .map(|(k, v)| {
                // The root walks on through repeated cycles.
                let v = if k == 2 {
                    v - 130.0 * (i / 40) as f64
                } else {
                    *v
                };
                format!("{v:.4}")
            })
            .collect();
        out.push_str(&r.join(" "));
        out.push('\n');
    }
    print!("{out}");
}
