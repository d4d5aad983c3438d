//! Writes the trefoil-knot tube that `scenes/turntable.toml` turns (scenes/models/trefoil_knot.obj):
//!
//! ```text
//! cargo run --release --example trefoil_knot > scenes/models/trefoil_knot.obj
//! ```
//!
//! The knot is the curve `c(s) = (sin s + 2 sin 2s, cos s - 2 cos 2s, -sin 3s)`, standing in the
//! xy-plane (y up), swept by a circle of radius 0.45 in its Frenet frame (the trefoil's
//! curvature never vanishes, so the frame is smooth and closes on itself). Quads wind
//! counter-clockwise seen from outside, as OBJ expects. Made by this project; no licence
//! beyond the repository's.

use std::f64::consts::TAU;
use std::io::{BufWriter, Write};

type V = [f64; 3];

fn curve(s: f64) -> V {
    [
        s.sin() + 2.0 * (2.0 * s).sin(),
        s.cos() - 2.0 * (2.0 * s).cos(),
        -(3.0 * s).sin(),
    ]
}

fn d1(s: f64) -> V {
    [
        s.cos() + 4.0 * (2.0 * s).cos(),
        -s.sin() + 4.0 * (2.0 * s).sin(),
        -3.0 * (3.0 * s).cos(),
    ]
}

fn d2(s: f64) -> V {
    [
        -s.sin() - 8.0 * (2.0 * s).sin(),
        -s.cos() + 8.0 * (2.0 * s).cos(),
        9.0 * (3.0 * s).sin(),
    ]
}

fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn scale(a: V, k: f64) -> V {
    [a[0] * k, a[1] * k, a[2] * k]
}

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: V) -> V {
    scale(a, 1.0 / dot(a, a).sqrt())
}

fn main() -> std::io::Result<()> {
    const ALONG: usize = 240;
    const AROUND: usize = 20;
    const TUBE: f64 = 0.45;
    let mut out = BufWriter::new(std::io::stdout().lock());
    writeln!(out, "# Trefoil knot tube, {ALONG} x {AROUND} quads.")?;
    writeln!(
        out,
        "# Written by `cargo run --release --example trefoil_knot` (inbetween)."
    )?;
    for i in 0..ALONG {
        let s = TAU * i as f64 / ALONG as f64;
        let t = normalize(d1(s));
        let a = d2(s);
        let n = normalize(sub(a, scale(t, dot(a, t))));
        let b = cross(t, n);
        let c = curve(s);
        for j in 0..AROUND {
            let th = TAU * j as f64 / AROUND as f64;
            let r = [
                n[0] * th.cos() + b[0] * th.sin(),
                n[1] * th.cos() + b[1] * th.sin(),
                n[2] * th.cos() + b[2] * th.sin(),
            ];
            let p = [c[0] + TUBE * r[0], c[1] + TUBE * r[1], c[2] + TUBE * r[2]];
            writeln!(out, "v {:.5} {:.5} {:.5}", p[0], p[1], p[2])?;
        }
    }
    let index = |i: usize, j: usize| (i % ALONG) * AROUND + (j % AROUND) + 1;
    for i in 0..ALONG {
        for j in 0..AROUND {
            // Around the tube first, then along it: counter-clockwise seen from outside.
            writeln!(
                out,
                "f {} {} {} {}",
                index(i, j),
                index(i, j + 1),
                index(i + 1, j + 1),
                index(i + 1, j)
            )?;
        }
    }
    out.flush()
}
