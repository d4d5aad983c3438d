//! Tests of the mesh module: known hits on a cube, normals on an icosphere, watertightness, the OBJ
//! loader, and (ignored) the 1M-triangle build and throughput measurement.
//!
//! Here: the generators, validation and normals; in `tests/`, traversal (the cube, watertightness
//! and the 1M-triangle measurement) and the OBJ loader.

use std::collections::HashMap;
use std::path::PathBuf;

use glam::{Vec2, Vec3, Vec3A};

use super::{Mesh, MeshError};
use crate::geometry::intersect::{Cost, Intersect};
use crate::geometry::ray::Ray;

mod files;
mod fuzz;
mod obj;
mod obj_parse;
mod ply;
mod stl;
mod traverse;

// ---------------------------------------------------------------- generators

/// The cube `[-1, 1]³` as 8 vertices and 12 outward (counter-clockwise) triangles.
fn cube_parts() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let positions: Vec<Vec3> = (0..8)
        .map(|i| {
            let c = |bit: u32| if i & bit != 0 { 1.0 } else { -1.0 };
            Vec3::new(c(1), c(2), c(4))
        })
        .collect();
    let mut tris = Vec::new();
    for axis in 0..3 {
        for side in [0u32, 1] {
            // The face's corners in cyclic order: the other two axes' bits (0,0) (1,0) (1,1) (0,1).
            let (b1, b2) = (1 << ((axis + 1) % 3), 1 << ((axis + 2) % 3));
            let base = side << axis;
            let quad = [base, base | b1, base | b1 | b2, base | b2];
            for mut t in [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]] {
                let p = t.map(|i| positions[i as usize]);
                let n = (p[1] - p[0]).cross(p[2] - p[0]);
                if n.dot(p[0] + p[1] + p[2]) < 0.0 {
                    t.swap(1, 2);
                }
                tris.push(t);
            }
        }
    }
    (positions, tris)
}

fn cube(smooth: bool) -> Mesh {
    let (p, t) = cube_parts();
    Mesh::from_triangles(p, t, None, None, smooth).unwrap()
}

/// A unit icosphere: the icosahedron subdivided `levels` times, vertices on the sphere.
fn icosphere_parts(levels: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let g = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, g, 0.0),
        (1.0, g, 0.0),
        (-1.0, -g, 0.0),
        (1.0, -g, 0.0),
        (0.0, -1.0, g),
        (0.0, 1.0, g),
        (0.0, -1.0, -g),
        (0.0, 1.0, -g),
        (g, 0.0, -1.0),
        (g, 0.0, 1.0),
        (-g, 0.0, -1.0),
        (-g, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(tris.len() * 4);
        for [a, b, c] in tris {
            let mut m = |i: u32, j: u32| {
                *mid.entry((i.min(j), i.max(j))).or_insert_with(|| {
                    positions.push((positions[i as usize] + positions[j as usize]).normalize());
                    positions.len() as u32 - 1
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    (positions, tris)
}

/// A torus in the xz-plane around y, `2 · nu · nv` triangles, no seam vertices.
fn torus_parts(nu: u32, nv: u32, major: f32, minor: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut positions = Vec::with_capacity((nu * nv) as usize);
    for i in 0..nu {
        let u = i as f32 / nu as f32 * std::f32::consts::TAU;
        for j in 0..nv {
            let v = j as f32 / nv as f32 * std::f32::consts::TAU;
            let ring = major + minor * v.cos();
            positions.push(Vec3::new(ring * u.cos(), minor * v.sin(), ring * u.sin()));
        }
    }
    let id = |i: u32, j: u32| (i % nu) * nv + (j % nv);
    let mut tris = Vec::with_capacity((2 * nu * nv) as usize);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            tris.push([a, c, b]);
            tris.push([a, d, c]);
        }
    }
    (positions, tris)
}

fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
    Ray::new(Vec3A::from_array(o), Vec3A::from_array(d))
}

/// A small deterministic generator (SplitMix64) for ray sets.
struct Rng(u64);
impl Rng {
    fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }
    fn sym(&mut self) -> f32 {
        2.0 * self.next_f32() - 1.0
    }
    fn unit(&mut self) -> Vec3A {
        loop {
            let v = Vec3A::new(self.sym(), self.sym(), self.sym());
            if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/meshes")
        .join(name)
}

fn close(a: Vec3A, b: Vec3A, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

// ---------------------------------------------------------------- validation

#[test]
fn degenerate_triangles_are_dropped_and_counted() {
    let (mut p, mut t) = cube_parts();
    p.push(Vec3::new(0.5, 0.5, 0.5));
    p.push(Vec3::new(2.0, 2.0, 2.0)); // collinear with vertex 0 (-1,-1,-1) and the one above
    t.push([0, 0, 1]);
    t.push([0, 8, 9]);
    let m = Mesh::from_triangles(p, t, None, None, true).unwrap();
    assert_eq!(
        (m.triangle_count(), m.degenerate_count(), m.vertex_count()),
        (12, 2, 10)
    );
    let hit = m.intersect(
        &ray([3.0, 0.3, 0.2], [-1.0, 0.0, 0.0]),
        0.0,
        9.0,
        &mut Cost::default(),
    );
    assert_eq!(hit.unwrap().t, 2.0);
}

#[test]
fn invalid_input_is_an_error() {
    let (p, t) = cube_parts();
    let build = |p: Vec<Vec3>, t: Vec<[u32; 3]>| Mesh::from_triangles(p, t, None, None, false);

    let mut bad = t.clone();
    bad[3] = [0, 1, 8];
    let e = build(p.clone(), bad).unwrap_err();
    assert!(
        matches!(
            e,
            MeshError::IndexOutOfRange {
                triangle: 3,
                index: 8,
                vertex_count: 8
            }
        ),
        "{e}"
    );

    let mut nan = p.clone();
    nan[5].y = f32::NAN;
    assert!(matches!(
        build(nan, t.clone()),
        Err(MeshError::NonFinite { vertex: 5, .. })
    ));

    let mut far = p.clone();
    far[2].x = 1e30;
    assert!(matches!(
        build(far, t.clone()),
        Err(MeshError::CoordinateTooLarge { vertex: 2 })
    ));

    assert!(matches!(
        build(p.clone(), Vec::new()),
        Err(MeshError::NoTriangles)
    ));
    let e = build(p.clone(), vec![[0, 1, 1], [2, 2, 2]]).unwrap_err();
    assert!(matches!(e, MeshError::AllDegenerate { degenerate: 2 }));
    assert_eq!(e.to_string(), "all 2 triangles of the mesh have zero area");

    let e =
        Mesh::from_triangles(p.clone(), t.clone(), Some(vec![Vec3::X; 7]), None, true).unwrap_err();
    assert!(matches!(
        e,
        MeshError::AttributeCount {
            attribute: "normals",
            len: 7,
            vertex_count: 8
        }
    ));
    let e = Mesh::from_triangles(p.clone(), t.clone(), None, Some(vec![Vec2::ZERO; 9]), true)
        .unwrap_err();
    assert!(matches!(
        e,
        MeshError::AttributeCount {
            attribute: "texcoords",
            ..
        }
    ));
    let mut uv = vec![Vec2::ZERO; 8];
    uv[1].x = f32::INFINITY;
    let e = Mesh::from_triangles(p, t, None, Some(uv), true).unwrap_err();
    assert!(matches!(
        e,
        MeshError::NonFinite {
            vertex: 1,
            attribute: "texcoords"
        }
    ));
}

// ---------------------------------------------------------------- normals

#[test]
fn icosphere_smooth_normals_are_radial_flat_ones_are_facets() {
    let (p, t) = icosphere_parts(3);
    for tri in &t {
        let v = tri.map(|i| p[i as usize]);
        assert!(
            (v[1] - v[0]).cross(v[2] - v[0]).dot(v[0] + v[1] + v[2]) > 0.0,
            "outward winding"
        );
    }
    let smooth = Mesh::from_triangles(p.clone(), t.clone(), None, None, true).unwrap();
    let flat = Mesh::from_triangles(p.clone(), t.clone(), None, None, false).unwrap();
    let given = Mesh::from_triangles(
        p.clone(),
        t,
        Some(p.iter().map(|v| *v * 3.0).collect()),
        None,
        true,
    )
    .unwrap();
    let mut rng = Rng(11);
    let (mut smooth_err, mut flat_err) = (0.0f32, 0.0f32);
    for _ in 0..2000 {
        let dir = rng.unit();
        let o = -dir * 3.0 + (rng.unit() * 0.5).reject_from(dir);
        let r = Ray::new(o, dir);
        let c = &mut Cost::default();
        let s = smooth.intersect(&r, 0.0, f32::INFINITY, c).unwrap();
        let f = flat.intersect(&r, 0.0, f32::INFINITY, c).unwrap();
        let g = given.intersect(&r, 0.0, f32::INFINITY, c).unwrap();
        assert_eq!(s.t, f.t);
        let radial = r.at(s.t).normalize();
        assert!((s.normal.length() - 1.0).abs() < 1e-5 && (f.normal.length() - 1.0).abs() < 1e-5);
        smooth_err = smooth_err.max(s.normal.angle_between(radial));
        flat_err = flat_err.max(f.normal.angle_between(radial));
        // Radial vertex normals interpolated: nearly radial at the hit.
        assert!(g.normal.angle_between(radial) < 0.01);
    }
    // Facets of a level-3 icosphere span up to ~9 degrees: flat normals are off by about half that.
    assert!(
        smooth_err < 0.01,
        "smooth normals off radial by {smooth_err} rad"
    );
    assert!(
        flat_err > 0.03 && flat_err < 0.12,
        "flat normals off radial by {flat_err} rad"
    );
    println!(
        "icosphere level 3: smooth normals within {smooth_err:.4} rad of radial, flat {flat_err:.4}"
    );
}

#[test]
fn smooth_normals_weld_vertices_split_at_a_seam() {
    // The cube's +z face with its own 4 vertices (as a texcoord seam would split them) keeps the
    // same vertex normals as the fully shared cube.
    let (mut p, mut t) = cube_parts();
    let shared = Mesh::from_triangles(p.clone(), t.clone(), None, None, true).unwrap();
    for tri in t.iter_mut() {
        let v = tri.map(|i| p[i as usize]);
        if v.iter().all(|v| v.z == 1.0) {
            for i in tri.iter_mut() {
                p.push(p[*i as usize]);
                *i = p.len() as u32 - 1;
            }
        }
    }
    let split = Mesh::from_triangles(p, t, None, None, true).unwrap();
    let mut rng = Rng(3);
    for _ in 0..500 {
        let r = Ray::new(
            Vec3A::new(rng.sym(), rng.sym(), 4.0),
            Vec3A::new(0.1, -0.05, -1.0),
        );
        let a = shared.intersect(&r, 0.0, f32::INFINITY, &mut Cost::default());
        let b = split.intersect(&r, 0.0, f32::INFINITY, &mut Cost::default());
        match (a, b) {
            (Some(a), Some(b)) => assert!(close(a.normal, b.normal, 1e-5)),
            (a, b) => assert_eq!(a.is_some(), b.is_some()),
        }
    }
    // At a cube corner the angle-weighted normal is the diagonal.
    let hit = shared.intersect(
        &ray([0.999, 0.999, 3.0], [0.0, 0.0, -1.0]),
        0.0,
        9.0,
        &mut Cost::default(),
    );
    assert!(hit.unwrap().normal.angle_between(Vec3A::ONE.normalize()) < 0.01);
}
