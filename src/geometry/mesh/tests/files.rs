//! Writers of small STL and PLY files for the loader tests and the fuzz tests, and a temporary
//! folder for them.

use std::path::PathBuf;

use glam::Vec3;

/// `bytes` written to `name` in this process's temporary folder.
pub fn temp(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("inbetween-meshio-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// A binary STL of the triangles, its 80-byte header starting with `header` (the facet
/// normals written as zero, as many exporters do).
pub fn stl_binary(positions: &[Vec3], tris: &[[u32; 3]], header: &[u8]) -> Vec<u8> {
    let mut out = vec![b' '; 80];
    out[..header.len()].copy_from_slice(header);
    out.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        out.extend_from_slice(&[0; 12]);
        for &i in t {
            for c in positions[i as usize].to_array() {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0; 2]);
    }
    out
}

/// An ASCII STL of the triangles (coordinates printed exactly: Rust's shortest round trip).
pub fn stl_ascii(positions: &[Vec3], tris: &[[u32; 3]]) -> Vec<u8> {
    let mut s = String::from("solid test\n");
    for t in tris {
        s.push_str("  facet normal 0 0 0\n    outer loop\n");
        for &i in t {
            let p = positions[i as usize];
            s.push_str(&format!("      vertex {} {} {}\n", p.x, p.y, p.z));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid test\n");
    s.into_bytes()
}

/// A PLY of the faces (polygons of any size) in encoding `format` (`ascii`,
/// `binary_little_endian`, `binary_big_endian`): float x y z, then `extra` float properties per
/// vertex (their values from `extra_values`), uchar counts and int indices.
pub fn ply(
    format: &str,
    positions: &[Vec3],
    faces: &[Vec<u32>],
    extra: &[&str],
    extra_values: impl Fn(usize) -> Vec<f32>,
) -> Vec<u8> {
    let mut head = format!(
        "ply\nformat {format} 1.0\ncomment written by the tests\nobj_info nothing\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
        positions.len()
    );
    for e in extra {
        head.push_str(&format!("property float {e}\n"));
    }
    head.push_str(&format!(
        "element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        faces.len()
    ));
    let mut out = head.into_bytes();
    let big = format == "binary_big_endian";
    let f32b = |x: f32| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    let i32b = |x: i32| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    for (v, p) in positions.iter().enumerate() {
        let values: Vec<f32> = p.to_array().into_iter().chain(extra_values(v)).collect();
        if format == "ascii" {
            let words: Vec<String> = values.iter().map(f32::to_string).collect();
            out.extend_from_slice(format!("{}\n", words.join(" ")).as_bytes());
        } else {
            for x in values {
                out.extend_from_slice(&f32b(x));
            }
        }
    }
    for f in faces {
        if format == "ascii" {
            let words: Vec<String> = f.iter().map(u32::to_string).collect();
            out.extend_from_slice(format!("{} {}\n", f.len(), words.join(" ")).as_bytes());
        } else {
            out.push(f.len() as u8);
            for &i in f {
                out.extend_from_slice(&i32b(i as i32));
            }
        }
    }
    out
}

/// The cube `[-1, 1]³` as 8 vertices and 6 outward (counter-clockwise) quads.
pub fn cube_quads() -> (Vec<Vec3>, Vec<Vec<u32>>) {
    let (positions, _) = super::cube_parts();
    let mut quads = Vec::new();
    for axis in 0..3 {
        for side in [0u32, 1] {
            let (b1, b2) = (1 << ((axis + 1) % 3), 1 << ((axis + 2) % 3));
            let base = side << axis;
            let mut quad = vec![base, base | b1, base | b1 | b2, base | b2];
            let p = [0, 1, 2].map(|k| positions[quad[k] as usize]);
            if (p[1] - p[0]).cross(p[2] - p[0]).dot(p[0] + p[1] + p[2]) < 0.0 {
                quad.reverse();
            }
            quads.push(quad);
        }
    }
    (positions, quads)
}

/// The fans of polygons as triangles.
pub fn fans(faces: &[Vec<u32>]) -> Vec<[u32; 3]> {
    faces
        .iter()
        .flat_map(|f| (2..f.len()).map(move |i| [f[0], f[i - 1], f[i]]))
        .collect()
}
