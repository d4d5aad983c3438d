//! Tests of the PLY mesh loader: the three encodings give the same triangles (polygons as
//! fans), vertex normals shade smooth meshes, texture coordinates, the note for vertex
//! colours, and each error with its line or record.

use super::files::{cube_quads, fans, ply, temp};
use super::stl::sorted_triangles;
use super::*;
use crate::geometry::mesh::ply::parse;

const FORMATS: [&str; 3] = ["ascii", "binary_little_endian", "binary_big_endian"];

#[test]
fn every_encoding_gives_the_cube_as_fans() {
    let (p, quads) = cube_quads();
    let want = sorted_triangles(
        &Mesh::from_triangles(p.clone(), fans(&quads), None, None, false).unwrap(),
    );
    for f in FORMATS {
        let bytes = ply(f, &p, &quads, &[], |_| vec![]);
        let parsed = parse(&bytes).unwrap();
        assert_eq!(parsed.indices, fans(&quads), "{f}");
        assert_eq!(parsed.positions, p, "{f}");
        let loaded = Mesh::from_file(&temp(&format!("cube_{f}.PLY"), &bytes), false).unwrap();
        assert!(loaded.notes.is_empty(), "{f}: {:?}", loaded.notes);
        assert_eq!(loaded.mesh.vertex_count(), 8);
        assert_eq!(sorted_triangles(&loaded.mesh), want, "{f}");
    }
}

#[test]
fn file_normals_shade_smooth_meshes_and_uvs_are_read() {
    let (p, quads) = cube_quads();
    for f in FORMATS {
        // Every normal +Y: a smooth hit anywhere has it.
        let bytes = ply(f, &p, &quads, &["nx", "ny", "nz", "u", "v"], |i| {
            vec![0.0, 1.0, 0.0, i as f32 / 8.0, 0.5]
        });
        let m = Mesh::from_file(&temp(&format!("normals_{f}.ply"), &bytes), true)
            .unwrap()
            .mesh;
        assert!(m.smooth() && m.has_uvs(), "{f}");
        let hit = m
            .intersect(
                &ray([3.0, 0.2, 0.1], [-1.0, 0.0, 0.0]),
                0.0,
                9.0,
                &mut Cost::default(),
            )
            .unwrap();
        assert!(close(hit.normal, Vec3A::Y, 1e-6), "{f}: {:?}", hit.normal);
        // Flat: the face's normal, the file's ignored.
        let flat = Mesh::from_file(&temp(&format!("flat_{f}.ply"), &bytes), false)
            .unwrap()
            .mesh;
        let hit = flat
            .intersect(
                &ray([3.0, 0.2, 0.1], [-1.0, 0.0, 0.0]),
                0.0,
                9.0,
                &mut Cost::default(),
            )
            .unwrap();
        assert!(close(hit.normal, Vec3A::X, 1e-6), "{f}: {:?}", hit.normal);
    }
}

#[test]
fn vertex_colours_are_noted_not_used() {
    let (p, quads) = cube_quads();
    for f in FORMATS {
        let bytes = ply(f, &p, &quads, &["red", "green", "blue"], |_| {
            vec![1.0, 0.5, 0.0]
        });
        let path = temp(&format!("colours_{f}.ply"), &bytes);
        let loaded = Mesh::from_file(&path, false).unwrap();
        assert_eq!(loaded.notes.len(), 1, "{f}");
        assert!(
            loaded.notes[0].contains("vertex colours are ignored")
                && loaded.notes[0].contains(&*path.to_string_lossy()),
            "{}",
            loaded.notes[0]
        );
        assert_eq!(loaded.mesh.triangle_count(), 12);
    }
}

#[test]
fn mesh_errors_name_the_line_or_the_record() {
    let (p, quads) = cube_quads();
    let mut bad_index = quads.clone();
    bad_index[3][2] = 8;
    let mut short_face = quads.clone();
    short_face[1] = vec![0, 1];
    let mut nan = p.clone();
    nan[2].y = f32::NAN;
    // The ASCII header has 11 lines: vertex i is line 12 + i, face k line 20 + k.
    let cases: [(&str, Vec<u8>, &str, &str); 4] = [
        (
            "index",
            ply("ascii", &p, &bad_index, &[], |_| vec![]),
            "line 23",
            "vertex index 8 is not one of the 8",
        ),
        (
            "short",
            ply("ascii", &p, &short_face, &[], |_| vec![]),
            "line 21",
            "a face of 2 vertices",
        ),
        (
            "nan",
            ply("ascii", &nan, &quads, &[], |_| vec![]),
            "line 14",
            "not finite",
        ),
        (
            "bin",
            ply("binary_big_endian", &p, &bad_index, &[], |_| vec![]),
            "face 3",
            "vertex index 8",
        ),
    ];
    for (name, bytes, at, text) in cases {
        let e = Mesh::from_file(&temp(&format!("bad_{name}.ply"), &bytes), false)
            .err()
            .unwrap();
        assert!(matches!(e, MeshError::Ply { .. }), "{name}: {e}");
        let e = e.to_string();
        assert!(
            e.contains(&format!("bad_{name}.ply")) && e.contains(at) && e.contains(text),
            "{name}: {e}"
        );
    }
    // Zero faces, no face element, no vertex element, no z.
    let none = ply("binary_little_endian", &p, &[], &[], |_| vec![]);
    let e = Mesh::from_file(&temp("no_faces.ply", &none), false)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("no_faces.ply") && e.contains("no triangles"),
        "{e}"
    );
    let points = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
                   property float z\nend_header\n0 0 0\n";
    let e = Mesh::from_file(&temp("points.ply", points), false)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("no triangles"), "{e}");
    let e = parse(b"ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("no `vertex` element"), "{e}");
    let e = parse(b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nend_header\n")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("needs x, y and z"), "{e}");
}

#[test]
fn any_count_and_index_types_and_other_list_names() {
    // ushort counts, uint8 indices, the list named `vertex_index`, a junk element first.
    let text = b"ply\nformat ascii 1.0\nelement junk 1\nproperty list int float w\n\
                 element vertex 3\nproperty double x\nproperty double y\nproperty double z\n\
                 element face 1\nproperty uchar flags\nproperty list ushort uint8 vertex_index\n\
                 end_header\n2 0.5 0.25\n0 0 0\n1 0 0\n0 1 0\n7 3 0 1 2\n";
    let m = parse(text).unwrap();
    assert_eq!(m.indices, [[0, 1, 2]]);
    assert_eq!(m.positions[1], Vec3::X);
}
