//! Tests of the OBJ loader: files with and without normals and texcoords, several objects,
//! errors that name the file, and the line numbers of parse errors.

use super::*;
use crate::geometry::mesh::obj::line_of;

#[test]
fn obj_without_normals_or_texcoords() {
    let m = Mesh::from_obj(&data("cube_quads.obj"), false).unwrap();
    assert_eq!((m.triangle_count(), m.vertex_count()), (12, 8));
    assert!(!m.has_uvs() && !m.smooth());
    let hit = m
        .intersect(
            &ray([0.2, 3.0, 0.1], [0.0, -1.0, 0.0]),
            0.0,
            9.0,
            &mut Cost::default(),
        )
        .unwrap();
    assert!((hit.t - 2.0).abs() < 1e-6 && close(hit.normal, Vec3A::Y, 1e-6));
    // Smooth without file normals: computed (a corner's normal is the diagonal).
    let s = Mesh::from_obj(&data("cube_quads.obj"), true).unwrap();
    let hit = s
        .intersect(
            &ray([0.999, 3.0, 0.999], [0.0, -1.0, 0.0]),
            0.0,
            9.0,
            &mut Cost::default(),
        )
        .unwrap();
    assert!(hit.normal.angle_between(Vec3A::ONE.normalize()) < 0.01);
}

#[test]
fn obj_with_normals_and_texcoords_in_two_objects() {
    let m = Mesh::from_obj(&data("cube_normals_uv.obj"), true).unwrap();
    assert_eq!(m.triangle_count(), 12);
    assert_eq!(
        m.vertex_count(),
        24,
        "a vertex per face corner (its own normal)"
    );
    assert!(m.has_uvs() && m.smooth());
    let c = &mut Cost::default();
    // The file's normals are per face: exactly the face normal, even at a corner.
    let hit = m
        .intersect(&ray([0.999, 0.999, 3.0], [0.0, 0.0, -1.0]), 0.0, 9.0, c)
        .unwrap();
    assert!(close(hit.normal, Vec3A::Z, 1e-6), "{:?}", hit.normal);
    // Texcoords of the +z face: u = (x + 1) / 2, v = (y + 1) / 2.
    let hit = m
        .intersect(&ray([0.5, -0.2, 3.0], [0.0, 0.0, -1.0]), 0.0, 9.0, c)
        .unwrap();
    assert!(
        (hit.uv - Vec2::new(0.75, 0.4)).abs().max_element() < 1e-5,
        "{:?}",
        hit.uv
    );
    // The second object (the -z face) came along.
    let hit = m
        .intersect(&ray([0.5, -0.2, -3.0], [0.0, 0.0, 1.0]), 0.0, 9.0, c)
        .unwrap();
    assert!(close(hit.normal, Vec3A::NEG_Z, 1e-6));
}

#[test]
fn obj_with_normals_on_some_objects_only() {
    let m = Mesh::from_obj(&data("mixed.obj"), true).unwrap();
    assert_eq!(m.triangle_count(), 4);
    let c = &mut Cost::default();
    // The first quad's file normals lean (0, 0.6, 0.8); the second has none: computed, +z.
    let a = m
        .intersect(&ray([0.5, 0.5, 1.0], [0.0, 0.0, -1.0]), 0.0, 9.0, c)
        .unwrap();
    assert!(
        close(a.normal, Vec3A::new(0.0, 0.6, 0.8), 1e-6),
        "{:?}",
        a.normal
    );
    let b = m
        .intersect(&ray([2.5, 0.5, 1.0], [0.0, 0.0, -1.0]), 0.0, 9.0, c)
        .unwrap();
    assert!(close(b.normal, Vec3A::Z, 1e-6), "{:?}", b.normal);
    // Flat: both the geometric normal.
    let f = Mesh::from_obj(&data("mixed.obj"), false).unwrap();
    let a = f
        .intersect(&ray([0.5, 0.5, 1.0], [0.0, 0.0, -1.0]), 0.0, 9.0, c)
        .unwrap();
    assert!(close(a.normal, Vec3A::Z, 1e-6));
}

#[test]
fn obj_errors_name_the_file_and_the_problem() {
    let e = Mesh::from_obj(&data("malformed.obj"), true).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::Parse {
                line: Some(4),
                source: tobj::LoadError::PositionParseError,
                ..
            }
        ),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("malformed.obj") && msg.contains("line 4") && msg.contains("position"),
        "{msg}"
    );

    let e = Mesh::from_obj(&data("bad_index.obj"), false).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::Parse {
                source: tobj::LoadError::FaceVertexOutOfBounds,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("bad_index.obj"));

    let e = Mesh::from_obj(&data("no_faces.obj"), false).unwrap_err();
    assert!(
        matches!(&e, MeshError::InFile { source, .. } if matches!(**source, MeshError::NoTriangles)),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("no_faces.obj") && e.to_string().contains("no triangles"),
        "{e}"
    );

    let e = Mesh::from_obj(&data("does_not_exist.obj"), false).unwrap_err();
    assert!(matches!(e, MeshError::Read { .. }), "{e:?}");
    assert!(e.to_string().contains("does_not_exist.obj"), "{e}");

    let e = Mesh::from_obj(&data(""), false).unwrap_err(); // a directory
    assert!(matches!(e, MeshError::Read { .. }), "{e:?}");
}

#[test]
fn line_numbers_of_parse_errors() {
    assert_eq!(line_of(b"a\nb\nc\n", 2), 1);
    assert_eq!(line_of(b"a\nb\nc\n", 4), 2);
    assert_eq!(line_of(b"a\nb\nc", 5), 3);
    assert_eq!(line_of(b"", 0), 1);
}
