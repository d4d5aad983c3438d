//! Fuzz-style tests of the STL and PLY readers (proptest): random bytes, and valid files
//! mutated (bytes changed, inserted, cut), never panic; whatever parses builds a mesh or is
//! refused by it, and never reserves beyond the file. The case count is proptest's default
//! (256); `PROPTEST_CASES=20000` runs a thorough pass.

use proptest::prelude::*;

use super::files::{cube_quads, fans, ply, stl_ascii, stl_binary};
use super::*;
use crate::geometry::mesh::{ply as mesh_ply, stl};

/// The valid files the mutations start from.
fn seeds() -> Vec<Vec<u8>> {
    let (p, quads) = cube_quads();
    let tris = fans(&quads);
    let mut out = vec![
        stl_binary(&p, &tris, b"solid looking header"),
        stl_ascii(&p, &tris),
    ];
    for f in ["ascii", "binary_little_endian", "binary_big_endian"] {
        out.push(ply(f, &p, &quads, &["nx", "ny", "nz", "red"], |i| {
            vec![0.0, 1.0, 0.0, i as f32]
        }));
    }
    out
}

/// Both readers on `bytes`; a parse that succeeds goes on to the mesh build.
fn read_all(bytes: &[u8]) {
    if let Ok((positions, indices)) = stl::parse(bytes) {
        assert!(
            indices
                .iter()
                .flatten()
                .all(|&i| (i as usize) < positions.len())
        );
        let _ = Mesh::from_triangles(positions, indices, None, None, false);
    }
    if let Ok(m) = mesh_ply::parse(bytes) {
        let n = m.positions.len();
        assert!(m.indices.iter().flatten().all(|&i| (i as usize) < n));
        let _ = Mesh::from_triangles(m.positions, m.indices, m.normals, m.uvs, true);
    }
}

#[derive(Debug, Clone)]
enum Edit {
    Set(usize, u8),
    Insert(usize, u8),
    Remove(usize),
    /// A digit in the header changed (counts, types).
    Digit(usize, u8),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Set(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Insert(i, b)),
        any::<usize>().prop_map(Edit::Remove),
        (any::<usize>(), b'0'..=b'9').prop_map(|(i, b)| Edit::Digit(i, b)),
    ]
}

proptest! {
    #[test]
    fn random_bytes_never_panic(
        prefix in prop_oneof![Just(&b""[..]), Just(&b"ply\n"[..]), Just(&b"solid "[..]),
                              Just(&b"ply\nformat binary_big_endian 1.0\n"[..])],
        bytes in proptest::collection::vec(any::<u8>(), 0..400),
    ) {
        let mut all = prefix.to_vec();
        all.extend_from_slice(&bytes);
        read_all(&all);
    }

    #[test]
    fn mutated_files_never_panic(
        seed in 0usize..5,
        edits in proptest::collection::vec(edit(), 1..6),
        cut in any::<Option<usize>>(),
    ) {
        let mut bytes = seeds().swap_remove(seed);
        for e in edits {
            let n = bytes.len().max(1);
            match e {
                Edit::Set(i, b) => { if !bytes.is_empty() { bytes[i % n] = b } }
                Edit::Insert(i, b) => bytes.insert(i % (bytes.len() + 1), b),
                Edit::Remove(i) => { if !bytes.is_empty() { bytes.remove(i % n); } }
                Edit::Digit(i, b) => {
                    let digits: Vec<usize> = bytes.iter().take(300).enumerate()
                        .filter(|(_, c)| c.is_ascii_digit()).map(|(k, _)| k).collect();
                    if !digits.is_empty() { bytes[digits[i % digits.len()]] = b; }
                }
            }
        }
        if let Some(c) = cut {
            bytes.truncate(c % (bytes.len() + 1));
        }
        read_all(&bytes);
    }
}

#[test]
fn the_seeds_are_valid() {
    for (k, s) in seeds().iter().enumerate() {
        let ok = if k < 2 {
            stl::parse(s).is_ok()
        } else {
            mesh_ply::parse(s).is_ok()
        };
        assert!(ok, "seed {k}");
    }
}

/// The parse time of a 1,000,000-triangle binary STL and binary PLY (a grid of 709 × 709
/// vertices, 502,681 of them), and of their ASCII forms; median of 5, parse only (the BVH build
/// is measured in `traverse`).
#[test]
#[ignore = "a measurement: cargo test --release --lib parse_time_of_a_million_triangles -- --ignored --nocapture"]
fn parse_time_of_a_million_triangles() {
    let side = 709u32;
    let positions: Vec<glam::Vec3> = (0..side * side)
        .map(|i| {
            glam::Vec3::new(
                (i % side) as f32 * 0.01,
                ((i * 7) % 13) as f32 * 0.001,
                (i / side) as f32 * 0.01,
            )
        })
        .collect();
    let mut quads = Vec::new();
    for y in 0..side - 1 {
        for x in 0..side - 1 {
            let a = y * side + x;
            quads.push(vec![a, a + side, a + side + 1, a + 1]);
        }
    }
    let mut tris = fans(&quads);
    tris.truncate(1_000_000);
    let tri_faces: Vec<Vec<u32>> = tris.iter().map(|t| t.to_vec()).collect();
    let time = |f: &dyn Fn() -> usize| {
        let mut t: Vec<f64> = (0..5)
            .map(|_| {
                let start = std::time::Instant::now();
                assert_eq!(f(), 1_000_000);
                start.elapsed().as_secs_f64()
            })
            .collect();
        t.sort_by(f64::total_cmp);
        (t[2], t[0], t[4])
    };
    let files = [
        ("binary STL", stl_binary(&positions, &tris, b"")),
        (
            "binary_little_endian PLY",
            ply(
                "binary_little_endian",
                &positions,
                &tri_faces,
                &[],
                |_| vec![],
            ),
        ),
        (
            "binary_big_endian PLY",
            ply("binary_big_endian", &positions, &tri_faces, &[], |_| vec![]),
        ),
        ("ASCII STL", stl_ascii(&positions, &tris)),
        (
            "ASCII PLY",
            ply("ascii", &positions, &tri_faces, &[], |_| vec![]),
        ),
    ];
    for (name, bytes) in &files {
        let (median, min, max) = if name.ends_with("STL") {
            time(&|| stl::parse(bytes).unwrap().1.len())
        } else {
            time(&|| mesh_ply::parse(bytes).unwrap().indices.len())
        };
        println!(
            "{name}: {:.1} MB, parse median {:.1} ms (min {:.1}, max {:.1})",
            bytes.len() as f64 / 1e6,
            1e3 * median,
            1e3 * min,
            1e3 * max
        );
    }
}
