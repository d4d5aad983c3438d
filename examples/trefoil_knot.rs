//! Writes the trefoil-knot tube that `scenes/turntable.toml` turns (scenes/models/trefoil_knot.obj):
//!
//! ```text
//! cargo run --release --example trefoil_knot > scenes/models/trefoil_knot.obj
//! ```
//!
//! The same tube at any resolution, for the big-mesh measurements (ARCHITECTURE.md: the ray
//! tracer, big meshes): `ALONG AROUND` quads (`2 · ALONG · AROUND` triangles), as OBJ, binary
//! little-endian PLY (`--ply`) or a POV-Ray `mesh2` (`--pov`, the same triangles, 0-based).
//! The PLY and POV coordinates are the OBJ's decimal text read back as `f32`, so every format
//! holds bit-identical vertices:
//!
//! ```text
//! cargo run --release --example trefoil_knot -- 5000 100 > /tmp/knot_1m.obj
//! cargo run --release --example trefoil_knot -- 5000 100 --ply > /tmp/knot_1m.ply
//! cargo run --release --example trefoil_knot -- 5000 100 --pov > /tmp/knot_1m.inc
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

/// The output formats.
#[derive(Clone, Copy, PartialEq)]
enum Format {
    Obj,
    Ply,
    Pov,
}

fn usage() -> std::io::Error {
    std::io::Error::other("usage: trefoil_knot [ALONG AROUND] [--ply | --pov]")
}

fn main() -> std::io::Result<()> {
    let mut format = Format::Obj;
    let mut counts = Vec::new();
    for arg in std::env::args().skip(1) {
        match arg.as_str() {
            "--ply" => format = Format::Ply,
            "--pov" => format = Format::Pov,
            n => counts.push(n.parse::<usize>().map_err(|_| usage())?),
        }
    }
    let (along, around) = match counts[..] {
        [] => (240, 20),
        [a, b] if a >= 3 && b >= 3 => (a, b),
        _ => return Err(usage()),
    };
    let vertices = knot_vertices(along, around);
    let mut out = BufWriter::with_capacity(1 << 20, std::io::stdout().lock());
    match format {
        Format::Obj => write_obj(&mut out, along, around, &vertices)?,
        Format::Ply => write_ply(&mut out, along, around, &vertices)?,
        Format::Pov => write_pov(&mut out, along, around, &vertices)?,
    }
    out.flush()
}

/// The tube's vertices as the OBJ writes them (5 decimals).
fn knot_vertices(along: usize, around: usize) -> Vec<String> {
    const TUBE: f64 = 0.45;
    let mut vertices = Vec::with_capacity(along * around);
    for i in 0..along {
        let s = TAU * i as f64 / along as f64;
        let t = normalize(d1(s));
        let a = d2(s);
        let n = normalize(sub(a, scale(t, dot(a, t))));
        let b = cross(t, n);
        let c = curve(s);
        for j in 0..around {
            let th = TAU * j as f64 / around as f64;
            let r = [
                n[0] * th.cos() + b[0] * th.sin(),
                n[1] * th.cos() + b[1] * th.sin(),
                n[2] * th.cos() + b[2] * th.sin(),
            ];
            let p = [c[0] + TUBE * r[0], c[1] + TUBE * r[1], c[2] + TUBE * r[2]];
            vertices.push(format!("{:.5} {:.5} {:.5}", p[0], p[1], p[2]));
        }
    }
    vertices
}

/// The quads' corners (0-based), around the tube first, then along it: counter-clockwise seen
/// from outside.
fn quads(along: usize, around: usize) -> impl Iterator<Item = [usize; 4]> {
    let index = move |i: usize, j: usize| (i % along) * around + (j % around);
    (0..along).flat_map(move |i| {
        (0..around).map(move |j| {
            [
                index(i, j),
                index(i, j + 1),
                index(i + 1, j + 1),
                index(i + 1, j),
            ]
        })
    })
}

fn write_obj(
    out: &mut impl Write,
    along: usize,
    around: usize,
    vertices: &[String],
) -> std::io::Result<()> {
    writeln!(out, "# Trefoil knot tube, {along} x {around} quads.")?;
    writeln!(
        out,
        "# Written by `cargo run --release --example trefoil_knot` (inbetween)."
    )?;
    for v in vertices {
        writeln!(out, "v {v}")?;
    }
    for [a, b, c, d] in quads(along, around) {
        writeln!(out, "f {} {} {} {}", a + 1, b + 1, c + 1, d + 1)?;
    }
    Ok(())
}

/// The vertex's coordinates as a reader of the OBJ gets them.
fn as_f32(v: &str) -> [f32; 3] {
    let mut c = v.split(' ').map(|x| x.parse::<f32>().expect("a number"));
    [c.next().unwrap(), c.next().unwrap(), c.next().unwrap()]
}

fn write_ply(
    out: &mut impl Write,
    along: usize,
    around: usize,
    vertices: &[String],
) -> std::io::Result<()> {
    write!(
        out,
        "ply\nformat binary_little_endian 1.0\n\
         comment Trefoil knot tube, {along} x {around} quads (inbetween's trefoil_knot example)\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        vertices.len(),
        along * around
    )?;
    for v in vertices {
        for c in as_f32(v) {
            out.write_all(&c.to_le_bytes())?;
        }
    }
    for q in quads(along, around) {
        out.write_all(&[4])?;
        for i in q {
            out.write_all(&(i as i32).to_le_bytes())?;
        }
    }
    Ok(())
}

/// A POV-Ray `mesh2` of the same triangles (each quad split as OBJ and PLY readers fan it),
/// declared as `KNOT` for a scene to `#include`.
fn write_pov(
    out: &mut impl Write,
    along: usize,
    around: usize,
    vertices: &[String],
) -> std::io::Result<()> {
    writeln!(
        out,
        "// Trefoil knot tube, {along} x {around} quads (inbetween's trefoil_knot example)."
    )?;
    writeln!(out, "#declare KNOT = mesh2 {{")?;
    writeln!(out, "vertex_vectors {{ {},", vertices.len())?;
    for v in vertices {
        let [x, y, z] = as_f32(v);
        writeln!(out, "<{x},{y},{z}>,")?;
    }
    writeln!(out, "}}")?;
    writeln!(out, "face_indices {{ {},", 2 * along * around)?;
    for [a, b, c, d] in quads(along, around) {
        writeln!(out, "<{a},{b},{c}>,<{a},{c},{d}>,")?;
    }
    writeln!(out, "}}\n}}")?;
    Ok(())
}
