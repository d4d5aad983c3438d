//! Tests of the STL loader: binary (also with a header that begins with `solid`) and ASCII give
//! the same triangles as the arrays they were written from, smooth shading welds, extensions in
//! any case, and each error with its sizes, triangle or line.

use super::files::{fans, stl_ascii, stl_binary, temp};
use super::*;
use crate::geometry::mesh::MeshFormat;
use crate::geometry::mesh::stl::{StlError, parse};

/// A mesh's triangles as bit patterns, sorted (the BVH's leaf order aside).
pub fn sorted_triangles(m: &Mesh) -> Vec<[[u32; 3]; 3]> {
    let mut t: Vec<[[u32; 3]; 3]> = m
        .triangles()
        .iter()
        .map(|t| t.map(|v| v.to_array().map(f32::to_bits)))
        .collect();
    t.sort_unstable();
    t
}

#[test]
fn binary_and_ascii_stl_are_the_triangles_written() {
    let (p, t) = cube_parts();
    let want =
        sorted_triangles(&Mesh::from_triangles(p.clone(), t.clone(), None, None, false).unwrap());
    let files = [
        ("cube.stl", stl_binary(&p, &t, b"binary cube")),
        // A binary header may begin with "solid": the size decides.
        ("solid.STL", stl_binary(&p, &t, b"solid but binary")),
        ("ascii.Stl", stl_ascii(&p, &t)),
    ];
    for (name, bytes) in files {
        let loaded = Mesh::from_file(&temp(name, &bytes), false).unwrap();
        assert!(loaded.notes.is_empty());
        let m = loaded.mesh;
        assert_eq!((m.triangle_count(), m.vertex_count()), (12, 36), "{name}");
        assert!(!m.smooth());
        assert_eq!(sorted_triangles(&m), want, "{name}");
    }
}

#[test]
fn smooth_stl_welds_its_vertices() {
    let (p, t) = cube_parts();
    let m = Mesh::from_file(&temp("smooth.stl", &stl_binary(&p, &t, b"")), true)
        .unwrap()
        .mesh;
    assert_eq!((m.triangle_count(), m.vertex_count()), (12, 8));
    // A corner's shared normal is the diagonal, as for the indexed cube.
    let hit = m
        .intersect(
            &ray([0.999, 3.0, 0.999], [0.0, -1.0, 0.0]),
            0.0,
            9.0,
            &mut Cost::default(),
        )
        .unwrap();
    assert!(hit.normal.x > 0.4 && hit.normal.z > 0.4, "{:?}", hit.normal);
}

#[test]
fn ascii_loops_of_more_vertices_are_fans_and_keywords_ignore_case() {
    let text = b"SOLID q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                 vertex 1 1 0\nVERTEX 0 1 0\nendloop\nendfacet\nendsolid q\nsolid again\nendsolid\n";
    let (positions, indices) = parse(text).unwrap();
    assert_eq!(positions.len(), 4);
    assert_eq!(indices, fans(&[vec![0, 1, 2, 3]]));
}

#[test]
fn extensions_choose_the_format_in_any_case() {
    use std::path::Path;
    for (name, f) in [
        ("a.obj", Some(MeshFormat::Obj)),
        ("a.OBJ", Some(MeshFormat::Obj)),
        ("b.Stl", Some(MeshFormat::Stl)),
        ("c.PLY", Some(MeshFormat::Ply)),
        ("d.off", None),
        ("e", None),
    ] {
        assert_eq!(MeshFormat::of_path(Path::new(name)), f, "{name}");
    }
    let e = Mesh::from_file(&temp("model.off", b"OFF\n"), false)
        .err()
        .unwrap();
    assert!(matches!(e, MeshError::Extension { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("model.off") && text.contains(".obj, .stl, .ply, .gltf or .glb"),
        "{text}"
    );
}

#[test]
fn binary_errors_say_the_sizes_or_the_triangle() {
    let (p, t) = cube_parts();
    let good = stl_binary(&p, &t, b"");
    let e = parse(&good[..good.len() - 1]).unwrap_err();
    assert!(
        matches!(
            e,
            StlError::Size {
                triangles: 12,
                expected: 684,
                size: 683
            }
        ),
        "{e}"
    );
    let e = parse(b"short").unwrap_err();
    assert!(matches!(e, StlError::TooShort { size: 5 }), "{e}");
    // A count that lies (and reserves nothing).
    let mut lying = good.clone();
    lying[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(parse(&lying), Err(StlError::Size { .. })));
    let mut nan = good.clone();
    nan[84 + 50 * 5 + 12 + 4..84 + 50 * 5 + 12 + 8].copy_from_slice(&f32::NAN.to_le_bytes());
    assert!(matches!(
        parse(&nan),
        Err(StlError::NonFinite { triangle: 5 })
    ));
    // No triangles: the mesh refuses it, naming the file.
    let empty = stl_binary(&[], &[], b"");
    let e = Mesh::from_file(&temp("empty.stl", &empty), false)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("empty.stl") && e.contains("no triangles"), "{e}");
}

#[test]
fn ascii_errors_name_the_line() {
    let head = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n";
    let cases = [
        ("vertex 1 x 0\n", 6, "\"x\" is not a number"),
        ("vertex 1 1\n", 6, "found 2"),
        ("vertex 1 1 1 1\n", 6, "found more"),
        ("vertex nan 1 0\n", 6, "not finite"),
        ("vertex 1 1 inf\n", 6, "not finite"),
        ("endloop\n", 6, "loop has 2 vertices"),
        (
            "vertex 1 1 0\nendfacet\n",
            7,
            "expected `vertex` or `endloop`",
        ),
        (
            "vertex 1 1 0\nendloop\n",
            7,
            "ends inside the facet begun on line 2",
        ),
        (
            "vertex 1 1 0\nendloop\nendfacet\nfacet\nvertex 0 0 0\n",
            10,
            "expected `outer loop`",
        ),
        (
            "vertex 1 1 0\nendloop\nendfacet\nendsolid\nvertex 0 0 0\n",
            10,
            "expected `solid`",
        ),
        (
            "vertex 1 1 0\nendloop\nendfacet\nbogus\n",
            9,
            "expected `facet` or `endsolid`",
        ),
        ("vertex 1 1 0\nendloop\nwhat\n", 8, "expected `endfacet`"),
    ];
    for (tail, line, text) in cases {
        let bytes = format!("{head}{tail}");
        match parse(bytes.as_bytes()) {
            Err(StlError::Line { line: l, message }) => {
                assert_eq!(l, line, "{tail:?}: {message}");
                assert!(message.contains(text), "{tail:?}: {message}");
            }
            other => panic!("{tail:?}: {other:?}"),
        }
    }
    let e = Mesh::from_file(&temp("bad.stl", format!("{head}oops\n").as_bytes()), false)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("bad.stl") && e.contains("line 6"), "{e}");
    // `solid` alone with no facet: no triangles.
    let e = Mesh::from_file(
        &temp("none.stl", b"solid nothing\nendsolid nothing\n"),
        false,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("no triangles"), "{e}");
}
