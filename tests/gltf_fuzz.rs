//! The glTF reader never panics and never allocates by a declared size, whatever the bytes
//! (ARCHITECTURE.md: Contracts, files and failures): a valid `.glb` and `.gltf` (the test
//! helper's) truncated, with bytes overwritten, and with numbers of the JSON replaced (by
//! huge counts, offsets and strides, negative values, `1e300`, indices out of range), and
//! node graphs with cycles. Every case reads as a mesh (`Mesh::from_file`) and as an import
//! (`import::gltf::read`): each succeeds or fails with an error naming the file.
//!
//! `GLTF_FUZZ_CASES=N` sets the case count of each property (default 128).

mod common;

use common::TempDir;
use common::gltf_writer::GltfWriter;
use proptest::prelude::*;
use serde_json::json;

use inbetween::geometry::mesh::Mesh;
use inbetween::import::gltf;

fn cases() -> u32 {
    std::env::var("GLTF_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(128)
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A small animated model: two nodes sharing a mesh, an animation of each sampler kind.
fn model() -> GltfWriter {
    let mut w = GltfWriter::new();
    let mesh = w.mesh(
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
        None,
    );
    w.push(
        "nodes",
        json!({ "name": "a", "mesh": mesh, "children": [1] }),
    );
    w.push(
        "nodes",
        json!({ "name": "b", "mesh": mesh, "scale": [1.0, 2.0, 1.0] }),
    );
    w.push("scenes", json!({ "nodes": [0] }));
    let input = w.floats(&[0.0, 1.0], "SCALAR");
    let t = w.floats(&[0.0, 0.0, 0.0, 1.0, 2.0, 3.0], "VEC3");
    let r = w.floats(
        &[
            0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0,
        ],
        "VEC4",
    );
    w.push(
        "animations",
        json!({
            "samplers": [
                { "input": input, "output": t, "interpolation": "LINEAR" },
                { "input": input, "output": r, "interpolation": "CUBICSPLINE" },
            ],
            "channels": [
                { "sampler": 0, "target": { "node": 0, "path": "translation" } },
                { "sampler": 1, "target": { "node": 1, "path": "rotation" } },
            ],
        }),
    );
    w
}

/// Reads `bytes` as `name` both ways; panics only if the reader does (or an error does not
/// name the file).
fn read_both(dir: &TempDir, name: &str, bytes: &[u8]) {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    if let Err(e) = Mesh::from_file(&path, false) {
        assert!(e.to_string().contains(name), "{e}");
    }
    if let Err(e) = gltf::read(&path) {
        assert!(e.to_string().contains(name), "{e}");
    }
}

/// Replaces the `k`-th number of the JSON text by `with`.
fn replace_number(text: &str, k: usize, with: &str) -> String {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_alphanumeric()) {
            let start = i;
            while i < b.len()
                && (b[i].is_ascii_digit() || b[i] == b'.' || b[i] == b'e' || b[i] == b'-')
            {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    if spans.is_empty() {
        return text.to_owned();
    }
    let (s, e) = spans[k % spans.len()];
    format!("{}{with}{}", &text[..s], &text[e..])
}

#[test]
fn the_model_reads() {
    let dir = TempDir::new("gltf-fuzz-ok");
    let w = model();
    std::fs::write(dir.join("m.glb"), w.glb()).unwrap();
    let data = gltf::read(&dir.join("m.glb")).unwrap();
    assert_eq!(data.nodes.len(), 2);
    assert_eq!(data.animations[0].channels.len(), 2);
    Mesh::from_file(&dir.join("m.glb"), false).unwrap();
}

#[test]
fn cycles_and_two_parents_are_errors() {
    let dir = TempDir::new("gltf-fuzz-cycle");
    for children in [json!([[1], [0]]), json!([[1], [1]]), json!([[0], []])] {
        let mut w = model();
        w.doc["nodes"][0]["children"] = children[0].clone();
        w.doc["nodes"][1]["children"] = children[1].clone();
        let path = dir.join("c.gltf");
        std::fs::write(&path, w.gltf_embedded()).unwrap();
        let e = gltf::read(&path).err().expect("a bad graph");
        assert!(e.to_string().contains("c.gltf"), "{e}");
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn truncated_or_overwritten_glbs_never_panic(cut in 0usize..2000, at in 0usize..2000, byte in any::<u8>()) {
        let dir = TempDir::new("gltf-fuzz-glb");
        let mut glb = model().glb();
        if at < glb.len() {
            glb[at] = byte;
        }
        let cut = cut.min(glb.len());
        read_both(&dir, "m.glb", &glb[..cut.max(1)]);
        read_both(&dir, "w.glb", &glb);
    }

    #[test]
    fn wrong_numbers_in_the_json_never_panic(
        k in 0usize..400,
        with in prop::sample::select(vec![
            "0", "1", "3", "-1", "5000000000", "18446744073709551615", "1e300", "255", "252",
            "253", "65536", "4294967295", "2.5", "7",
        ]),
    ) {
        let dir = TempDir::new("gltf-fuzz-json");
        let text = replace_number(&model().gltf_embedded(), k, with);
        read_both(&dir, "m.gltf", text.as_bytes());
    }
}
