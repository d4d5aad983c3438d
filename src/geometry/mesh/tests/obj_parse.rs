//! Tests of the parallel OBJ parser: every chunking gives the serial parse's result (arrays or
//! error) on generated files with CRLF line ends, comments, negative indices, polygons,
//! missing final newlines and junk; the triangles are tobj's (the reader it replaced) on
//! valid files; errors name the line they are on.

use proptest::prelude::*;

use super::*;
use crate::geometry::mesh::obj::line_of;
use crate::geometry::mesh::obj::parse::{INVALID, NONE, ObjData, ParseError, parse_chunked};

/// The serial parse: one chunk.
fn serial(bytes: &[u8]) -> Result<ObjData, ParseError> {
    parse_chunked(bytes, bytes.len() + 1)
}

/// One generated line (without its line end).
fn line() -> impl Strategy<Value = String> {
    let coordinate = prop_oneof![
        (-1000i32..1000).prop_map(|i| format!("{}", i as f32 / 8.0)),
        any::<f32>().prop_map(|f| format!("{f}")),
        (-99999i32..99999).prop_map(|i| format!("{:.5}", i as f64 * 1e-4)),
        Just("1e3".to_owned()),
    ];
    let index = prop_oneof![
        4 => (1i64..40).prop_map(|i| i.to_string()),
        2 => (-12i64..0).prop_map(|i| i.to_string()),
        1 => Just("0".to_owned()),
        1 => Just("+3".to_owned()),
    ];
    let corner = prop_oneof![
        4 => index.clone(),
        1 => (index.clone(), index.clone()).prop_map(|(v, t)| format!("{v}/{t}")),
        1 => (index.clone(), index.clone()).prop_map(|(v, n)| format!("{v}//{n}")),
        1 => (index.clone(), index.clone(), index.clone())
            .prop_map(|(v, t, n)| format!("{v}/{t}/{n}")),
    ];
    let space = prop_oneof![Just(" "), Just("  "), Just("\t"), Just(" \t ")];
    prop_oneof![
        6 => (proptest::collection::vec(coordinate.clone(), 3..=3), space.clone())
            .prop_map(|(c, s)| format!("v{s}{}", c.join(s))),
        1 => proptest::collection::vec(coordinate.clone(), 4..=4)
            .prop_map(|c| format!("v {}", c.join(" "))),
        1 => proptest::collection::vec(coordinate.clone(), 6..=6)
            .prop_map(|c| format!("v {}", c.join(" "))),
        2 => proptest::collection::vec(coordinate.clone(), 2..=3)
            .prop_map(|c| format!("vt {}", c.join(" "))),
        2 => proptest::collection::vec(coordinate.clone(), 3..=3)
            .prop_map(|c| format!("vn {}", c.join(" "))),
        6 => (proptest::collection::vec(corner, 1..=6), space)
            .prop_map(|(c, s)| format!("f{s}{}", c.join(s))),
        1 => Just("# a comment".to_owned()),
        1 => Just("v 1 2 3 # a comment after a vertex".to_owned()),
        1 => Just(String::new()),
        1 => Just("o part".to_owned()),
        1 => Just("g group two".to_owned()),
        1 => Just("s off".to_owned()),
        1 => Just("usemtl paint".to_owned()),
        1 => Just("l 1 2".to_owned()),
        // Errors: a bad number, a short vertex, an empty face, a bad corner, four parts.
        1 => Just("v 1 two 3".to_owned()),
        1 => Just("v 1 2".to_owned()),
        1 => Just("vt 0.5".to_owned()),
        1 => Just("f".to_owned()),
        1 => Just("f 1 2 x".to_owned()),
        1 => Just("f 1/1/1/1 2 3".to_owned()),
        1 => Just("v 1 2 3 0".to_owned()),
    ]
}

/// A file of `lines`, with LF or CRLF ends, with or without a final line end.
fn file() -> impl Strategy<Value = Vec<u8>> {
    (
        proptest::collection::vec(line(), 0..60),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(lines, crlf, last)| {
            let end = if crlf { "\r\n" } else { "\n" };
            let mut text = lines.join(end);
            if last {
                text.push_str(end);
            }
            text.into_bytes()
        })
}

/// Valid files: vertices first (so no index is out of range), faces of plain or `v/vt/vn`
/// corners, absolute and relative, LF ends, no comment after a statement (tobj refuses those).
fn valid_file() -> impl Strategy<Value = (Vec<u8>, bool)> {
    let vertex = (-64i32..64, -64i32..64, -64i32..64)
        .prop_map(|(x, y, z)| format!("v {} {} {}", x as f32 / 4.0, y as f32 / 8.0, z as f32));
    (
        proptest::collection::vec(vertex, 3..30),
        proptest::collection::vec(
            proptest::collection::vec((0usize..1000, any::<bool>()), 3..7),
            1..30,
        ),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(vertices, faces, attributes, last)| {
            let n = vertices.len();
            let mut lines = vertices;
            if attributes {
                for k in 0..n {
                    lines.push(format!("vt {} {}", k as f32 / 8.0, 1.0 - k as f32 / 16.0));
                    lines.push(format!("vn 0 {} 1", k as f32 / 4.0));
                }
            }
            for (i, face) in faces.iter().enumerate() {
                if i % 7 == 3 {
                    lines.push(format!("o object{i}"));
                }
                let corners: Vec<String> = face
                    .iter()
                    .map(|&(v, relative)| {
                        let v = v % n;
                        let index = if relative {
                            format!("-{}", n - v)
                        } else {
                            format!("{}", v + 1)
                        };
                        if attributes {
                            format!("{index}/{index}/{index}")
                        } else {
                            index
                        }
                    })
                    .collect();
                lines.push(format!("f {}", corners.join(" ")));
            }
            let mut text = lines.join("\n");
            if last {
                text.push('\n');
            }
            (text.into_bytes(), attributes)
        })
}

proptest! {
    #[test]
    fn every_chunking_parses_as_the_serial_parse(bytes in file(), chunks in proptest::collection::vec(1usize..64, 1..4)) {
        let one = serial(&bytes);
        for chunk in chunks {
            prop_assert_eq!(&parse_chunked(&bytes, chunk), &one, "chunks of {}", chunk);
        }
        // Chunks of one byte: every line its own chunk, every boundary mid-line moved.
        prop_assert_eq!(&parse_chunked(&bytes, 1), &one);
    }

    #[test]
    fn valid_files_give_tobj_s_triangles((bytes, attributes) in valid_file(), chunk in 1usize..200) {
        let (models, _) = tobj::load_obj_buf(&mut &bytes[..], &tobj::GPU_LOAD_OPTIONS, |_| {
            Err(tobj::LoadError::GenericFailure)
        })
        .unwrap();
        let mut theirs = Vec::new();
        for m in &models {
            let m = &m.mesh;
            for t in m.indices.chunks_exact(3) {
                theirs.push(t.iter().map(|&i| {
                    let i = i as usize;
                    let p = &m.positions[3 * i..3 * i + 3];
                    let uv = if m.texcoords.is_empty() { vec![] } else { m.texcoords[2 * i..2 * i + 2].to_vec() };
                    let n = if m.normals.is_empty() { vec![] } else { m.normals[3 * i..3 * i + 3].to_vec() };
                    [p.to_vec(), uv, n].concat().iter().map(|f| f.to_bits()).collect::<Vec<u32>>()
                }).collect::<Vec<_>>());
            }
        }
        let data = parse_chunked(&bytes, chunk).unwrap();
        let ours: Vec<Vec<Vec<u32>>> = data.triangles.iter().enumerate().map(|(t, tri)| {
            (0..3).map(|k| {
                let mut c = data.positions[tri[k] as usize].to_array().to_vec();
                if attributes {
                    let [vt, vn] = data.attributes[t][k];
                    c.extend(data.texcoords[vt as usize].to_array());
                    c.extend(data.normals[vn as usize].to_array());
                }
                c.iter().map(|f| f.to_bits()).collect()
            }).collect()
        }).collect();
        prop_assert_eq!(ours, theirs);
    }

    #[test]
    fn an_error_names_its_own_line(
        before in proptest::collection::vec(prop_oneof![Just("v 0 0 0"), Just("# c"), Just(""), Just("f 1 1 1")], 0..40),
        bad in prop_oneof![Just("v 0 zero 0"), Just("f 1 2 q"), Just("vn 1 1"), Just("f 1 2 99999")],
        after in proptest::collection::vec(prop_oneof![Just("v 0 0 0"), Just("f 1 2 x")], 0..10),
        crlf in any::<bool>(),
        chunk in 1usize..100,
    ) {
        // A vertex first, so `f 1 1 1` before the bad line is in range.
        let mut lines = vec!["v 1 1 1"];
        lines.extend(&before);
        lines.push(bad);
        // A syntax error after a range error comes first (as in tobj, which checks ranges last).
        let range_error = bad.ends_with("99999");
        lines.extend(after.iter().filter(|l| !(range_error && l.ends_with('x'))));
        let text = lines.join(if crlf { "\r\n" } else { "\n" });
        let e = parse_chunked(text.as_bytes(), chunk).unwrap_err();
        prop_assert_eq!(line_of(text.as_bytes(), e.line_end), before.len() + 2, "{:?}", e);
    }
}

#[test]
fn edge_cases_of_the_grammar() {
    let d = serial(b"v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nv 1 1 0 # corner\r\nf -4 -3 -2 -1").unwrap();
    assert_eq!(d.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert!(d.attributes.is_empty(), "no corner names an attribute");
    // `w` divides; the colour is ignored; `1///` has no attributes; `0` refers to nothing.
    let d = serial(b"v 2 4 6 2\nv 1 2 3 0.5 0.5 0.5\nv 0 0 1\nf 1/// 2 3\nf 0 1 2\n");
    assert_eq!(
        d.as_ref().map_err(|e| e.kind),
        Err(tobj::LoadError::FaceVertexOutOfBounds)
    );
    let d = serial(b"v 2 4 6 2\nv 1 2 3 0.5 0.5 0.5\nv 0 0 1\nf 1/// 2 3\n").unwrap();
    assert_eq!(d.positions[0], Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(d.triangles, vec![[0, 1, 2]]);
    // Points and lines are dropped; a texcoord index past the texcoords is an error only when
    // the file has texcoords.
    let d = serial(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1\nf 1 2\nf 1/7 2/7 3/7\n").unwrap();
    assert_eq!(d.triangles.len(), 1);
    assert_eq!(d.attributes, vec![[[6, NONE]; 3]]);
    let e = serial(b"vt 0 0\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2/1 3/7\n").unwrap_err();
    assert_eq!(e.kind, tobj::LoadError::FaceTexCoordOutOfBounds);
    // A relative index before the first vertex.
    let e = serial(b"v 0 0 0\nf -1 -2 -1\n").unwrap_err();
    assert_eq!(e.kind, tobj::LoadError::FaceVertexOutOfBounds);
    assert_eq!(INVALID, u32::MAX - 1);
    // Syntax errors by kind.
    for (text, kind) in [
        (&b"v 1 2\n"[..], tobj::LoadError::PositionParseError),
        (b"v 1 2 3 4 5\n", tobj::LoadError::ColorParseError),
        (b"v 1 2 3 0\n", tobj::LoadError::ScalingByZeroError),
        (b"vn 1 2\n", tobj::LoadError::NormalParseError),
        (b"f\n", tobj::LoadError::InvalidPolygon),
        (b"f 1 2 3/4/5/6\n", tobj::LoadError::FaceParseError),
        (
            b"f 1 2 99999999999999999999\n",
            tobj::LoadError::FaceParseError,
        ),
    ] {
        assert_eq!(
            serial(text).unwrap_err().kind,
            kind,
            "{}",
            String::from_utf8_lossy(text)
        );
    }
    // An empty file and a file of comments parse to nothing.
    assert_eq!(serial(b"").unwrap(), ObjData::default());
    assert_eq!(serial(b"# nothing\n\n").unwrap(), ObjData::default());
}

#[test]
fn a_relative_index_reaches_into_earlier_chunks() {
    let mut text = String::new();
    for i in 0..50 {
        text.push_str(&format!("v {i} 0 0\n"));
    }
    text.push_str("f -50 -25 -1\n");
    for chunk in [1, 10, 100, 1000, 10_000] {
        let d = parse_chunked(text.as_bytes(), chunk).unwrap();
        assert_eq!(d.triangles, vec![[0, 25, 49]], "chunks of {chunk}");
    }
}
