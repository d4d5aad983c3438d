//! One model written as OBJ, binary and ASCII STL, PLY in its three encodings and glTF (a
//! data URI, an external buffer, a GLB, under a two-node hierarchy), rendered
//! through `inbetween render` as a user renders it: every frame has the same pixels (flat
//! shading, the same triangles in the same order, coordinates exact in every encoding). A PLY
//! with vertex colours renders the same and prints a note; `turntable` takes STL, PLY and glTF.

mod common;
use common::*;

/// An irregular, closed tetrahedron with a concave-free outline, coordinates exact in binary
/// and decimal; faces counter-clockwise from outside.
const VERTICES: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.5, 0.0, 0.25],
    [0.25, 0.0, 1.0],
    [0.5, 2.0, 0.375],
];
const FACES: [[u32; 3]; 4] = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];

fn obj() -> String {
    let mut s = String::new();
    for v in VERTICES {
        s.push_str(&format!("v {} {} {}\n", v[0], v[1], v[2]));
    }
    for f in FACES {
        s.push_str(&format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1));
    }
    s
}

fn stl_binary() -> Vec<u8> {
    // A header that begins with "solid", as some exporters write: the size decides.
    let mut out = b"solid but binary".to_vec();
    out.resize(80, b' ');
    out.extend_from_slice(&(FACES.len() as u32).to_le_bytes());
    for f in FACES {
        out.extend_from_slice(&[0; 12]);
        for i in f {
            for c in VERTICES[i as usize] {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0; 2]);
    }
    out
}

fn stl_ascii() -> String {
    let mut s = String::from("solid tetra\n");
    for f in FACES {
        s.push_str(" facet normal 0 0 0\n  outer loop\n");
        for i in f {
            let v = VERTICES[i as usize];
            s.push_str(&format!("   vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        s.push_str("  endloop\n endfacet\n");
    }
    s.push_str("endsolid tetra\n");
    s
}

/// A PLY of the model; `colours` adds uchar red, green, blue per vertex; `big` picks the
/// binary byte order (`None`: ASCII).
fn ply(big: Option<bool>, colours: bool) -> Vec<u8> {
    let format = match big {
        None => "ascii",
        Some(false) => "binary_little_endian",
        Some(true) => "binary_big_endian",
    };
    let mut head = format!(
        "ply\nformat {format} 1.0\ncomment the test's tetrahedron\nelement vertex 4\n\
         property float x\nproperty float y\nproperty float z\n"
    );
    if colours {
        head.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    head.push_str("element face 4\nproperty list uchar uint vertex_indices\nend_header\n");
    let mut out = head.into_bytes();
    for v in VERTICES {
        match big {
            None => {
                out.extend_from_slice(format!("{} {} {}", v[0], v[1], v[2]).as_bytes());
                if colours {
                    out.extend_from_slice(b" 255 128 0");
                }
                out.push(b'\n');
            }
            Some(big) => {
                for c in v {
                    out.extend_from_slice(&if big {
                        c.to_be_bytes()
                    } else {
                        c.to_le_bytes()
                    });
                }
                if colours {
                    out.extend_from_slice(&[255, 128, 0]);
                }
            }
        }
    }
    for f in FACES {
        match big {
            None => out.extend_from_slice(format!("3 {} {} {}\n", f[0], f[1], f[2]).as_bytes()),
            Some(big) => {
                out.push(3);
                for i in f {
                    out.extend_from_slice(&if big {
                        i.to_be_bytes()
                    } else {
                        i.to_le_bytes()
                    });
                }
            }
        }
    }
    out
}

/// The model as glTF: `(file name, bytes)` of a `.gltf` with a data URI, a `.gltf` with an
/// external buffer (and that buffer), and a `.glb`; the mesh on a node moved by a translation,
/// under a parent that moves it back, so the flattening composes the hierarchy exactly.
fn gltf_files() -> Vec<(String, Vec<u8>)> {
    let mut w = gltf_writer::GltfWriter::new();
    let faces: Vec<[u16; 3]> = FACES.iter().map(|f| f.map(|i| i as u16)).collect();
    let moved: Vec<[f32; 3]> = VERTICES
        .iter()
        .map(|v| [v[0] - 2.0, v[1], v[2] + 4.0])
        .collect();
    let mesh = w.mesh(&moved, &faces, None);
    w.push(
        "nodes",
        serde_json::json!({ "name": "parent", "translation": [1.0, 0.0, -4.0], "children": [1] }),
    );
    w.push(
        "nodes",
        serde_json::json!({ "name": "tetra", "mesh": mesh, "translation": [1.0, 0.0, 0.0] }),
    );
    w.push("scenes", serde_json::json!({ "nodes": [0] }));
    w.doc["scene"] = serde_json::json!(0);
    let (external, bin) = w.gltf_external("tetra%20data.bin");
    vec![
        ("tetra.gltf".into(), w.gltf_embedded().into_bytes()),
        // The buffer before the file that names it: the loop renders each file as written.
        ("tetra data.bin".into(), bin),
        ("tetra_external.gltf".into(), external.into_bytes()),
        ("tetra.GLB".into(), w.glb()),
    ]
}

fn scene(model: &str) -> String {
    format!(
        r#"[render]
resolution = [96, 64]
samples = 2
frames = [0, 0]
background = [0.1, 0.1, 0.12]

[camera]
position = [2.0, 1.6, 3.5]
look_at = [0.5, 0.8, 0.4]
fov_deg = 40.0

[[lights]]
kind = "point"
position = [3.0, 4.0, 3.0]
intensity = [30.0, 30.0, 30.0]

[materials.red]
albedo = [0.8, 0.2, 0.1]

[[objects]]
name = "model"
shape = {{ mesh = {{ path = "{model}" }} }}
material = "red"
translate = [0.0, 0.0, 0.0]

[[objects]]
name = "ground"
shape = {{ plane = {{}} }}
"#
    )
}

fn pixels(path: &std::path::Path) -> image::RgbaImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
}

#[test]
fn the_same_model_in_every_format_renders_the_same_pixels() {
    let dir = TempDir::new("mesh-formats");
    let models: Vec<(&str, Vec<u8>)> = vec![
        ("tetra.obj", obj().into_bytes()),
        ("tetra.stl", stl_binary()),
        ("tetra_ascii.STL", stl_ascii().into_bytes()),
        ("tetra_ascii.ply", ply(None, false)),
        ("tetra_le.ply", ply(Some(false), false)),
        ("tetra_be.Ply", ply(Some(true), false)),
        ("tetra_colours.ply", ply(Some(true), true)),
    ];
    let mut models: Vec<(String, Vec<u8>)> =
        models.into_iter().map(|(n, b)| (n.to_owned(), b)).collect();
    models.extend(gltf_files());
    let mut frames = Vec::new();
    for (name, bytes) in &models {
        std::fs::write(dir.join(name), bytes).unwrap();
        if name.ends_with(".bin") {
            continue;
        }
        let scene_file = dir.write(&format!("{name}.toml"), &scene(name));
        let out = dir.join(&format!("out_{name}"));
        let (code, stdout, err) = go("render", &[s(&scene_file), "--out", s(&out)]);
        assert_eq!(code, 0, "{name}: {stdout}\n{err}");
        let noted = err.contains("note: ") && err.contains("vertex colours are ignored");
        assert_eq!(noted, name.contains("colours"), "{name}: {err}");
        frames.push((name, pixels(&out.join("frame_0000.png"))));
    }
    let (first, reference) = &frames[0];
    // The model is in the picture (not all background), so the comparison means something.
    let lit = reference.pixels().filter(|p| p.0[0] > p.0[2] + 40).count();
    assert!(lit > 200, "{lit} red pixels");
    for (name, img) in &frames[1..] {
        assert_eq!(img.dimensions(), reference.dimensions());
        let differing = img
            .pixels()
            .zip(reference.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            differing, 0,
            "{name} against {first}: {differing} pixels differ"
        );
    }
}

#[test]
fn turntable_takes_stl_and_ply_and_refuses_other_extensions() {
    let dir = TempDir::new("mesh-formats-turntable");
    let mut saved = Vec::new();
    let glb = gltf_files().pop().unwrap().1;
    for (name, bytes) in [
        ("t.obj", obj().into_bytes()),
        ("t.stl", stl_binary()),
        ("t.ply", ply(Some(true), false)),
        ("t.glb", glb),
    ] {
        let model = dir.join(name);
        std::fs::write(&model, bytes).unwrap();
        let save = dir.join(&format!("{name}.toml"));
        let (code, out, err) = go("turntable", &[s(&model), "--save-scene", s(&save)]);
        assert_eq!(code, 0, "{name}: {out}\n{err}");
        let text = std::fs::read_to_string(&save).unwrap();
        assert!(text.contains(name), "{text}");
        // The framing depends on the triangles only: the scenes differ by the model's name.
        saved.push(text.replace(name, "MODEL"));
    }
    assert_eq!(saved[0], saved[1]);
    assert_eq!(saved[0], saved[2]);
    assert_eq!(saved[0], saved[3]);
    let off = dir.write("t.off", "OFF\n");
    let (code, _, err) = go(
        "turntable",
        &[s(&off), "--save-scene", s(&dir.join("x.toml"))],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(".obj, .stl, .ply, .gltf or .glb"), "{err}");
}
