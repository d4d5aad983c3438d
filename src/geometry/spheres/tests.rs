//! Tests of the sphere sets: the BVH walk against a brute-force loop over the same spheres with
//! [`Sphere`]'s own test, the leaf-order permutation, validation, and the cloud files (CSV with
//! header and comments, ASCII and binary PLY of both byte orders, errors naming the line).

use std::io::Write;

use glam::{Vec3A, Vec4};

use super::{SphereSet, SpheresError, SpheresFileError};
use crate::geometry::intersect::{Cost, Intersect};
use crate::geometry::ray::Ray;
use crate::geometry::shapes::Sphere;

/// A small deterministic generator (xorshift).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }
}

fn cloud(n: usize, seed: u64) -> Vec<Vec4> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            Vec4::new(
                rng.range(-5.0, 5.0),
                rng.range(-5.0, 5.0),
                rng.range(-5.0, 5.0),
                rng.range(0.02, 0.4),
            )
        })
        .collect()
}

/// The closest hit by testing every sphere with `Sphere` itself.
fn brute(spheres: &[Vec4], ray: &Ray, t_max: f32) -> Option<(f32, Vec3A)> {
    let mut best: Option<(f32, Vec3A)> = None;
    for s in spheres {
        let c = Vec3A::from(s.truncate());
        let local = Ray::new(ray.origin - c, ray.dir);
        let limit = best.map_or(t_max, |b| b.0);
        if let Some(h) =
            Sphere::new(s.w)
                .unwrap()
                .intersect(&local, 1e-4, limit, &mut Cost::default())
        {
            best = Some((h.t, h.normal));
        }
    }
    best
}

#[test]
fn the_walk_finds_what_a_loop_over_every_sphere_finds() {
    let spheres = cloud(3000, 7);
    let set = SphereSet::new(spheres.clone()).unwrap();
    assert_eq!(set.len(), 3000);
    let mut rng = Rng(99);
    let mut hits = 0;
    for _ in 0..2000 {
        let origin = Vec3A::new(
            rng.range(-9.0, 9.0),
            rng.range(-9.0, 9.0),
            rng.range(-9.0, 9.0),
        );
        let target = Vec3A::new(
            rng.range(-4.0, 4.0),
            rng.range(-4.0, 4.0),
            rng.range(-4.0, 4.0),
        );
        // Directions of any length.
        let ray = Ray::new(origin, (target - origin) * rng.range(0.1, 3.0));
        let mut cost = Cost::default();
        let got = set.intersect(&ray, 1e-4, f32::INFINITY, &mut cost);
        let want = brute(&spheres, &ray, f32::INFINITY);
        match (got, want) {
            (Some(g), Some((t, n))) => {
                hits += 1;
                assert_eq!(g.t, t, "{ray:?}");
                assert!((g.normal - n).length() < 1e-5, "{:?} {n:?}", g.normal);
                assert!(set.occluded(&ray, 1e-4, f32::INFINITY, &mut Cost::default()));
                assert!(!set.occluded(&ray, 1e-4, t * 0.999_99, &mut Cost::default()));
            }
            (None, None) => {
                assert!(!set.occluded(&ray, 1e-4, f32::INFINITY, &mut Cost::default()));
            }
            other => panic!("{ray:?}: {other:?}"),
        }
        assert!(cost.nodes > 0);
    }
    assert!(hits > 500, "{hits}");
}

#[test]
fn leaf_order_holds_every_sphere_once() {
    let spheres = cloud(1000, 3);
    let set = SphereSet::new(spheres.clone()).unwrap();
    let key = |s: &Vec4| s.to_array().map(f32::to_bits);
    let mut a: Vec<_> = spheres.iter().map(key).collect();
    let mut b: Vec<_> = set.spheres().iter().map(key).collect();
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b);
    // One sphere works too.
    let one = SphereSet::new(vec![Vec4::new(0.0, 0.0, -3.0, 1.0)]).unwrap();
    let h = one
        .intersect(
            &Ray::new(Vec3A::ZERO, Vec3A::NEG_Z),
            0.0,
            f32::INFINITY,
            &mut Cost::default(),
        )
        .unwrap();
    assert!((h.t - 2.0).abs() < 1e-6 && (h.normal - Vec3A::Z).length() < 1e-6);
}

#[test]
fn bad_spheres_are_refused_by_index() {
    assert_eq!(SphereSet::new(vec![]).unwrap_err(), SpheresError::Empty);
    let mut s = cloud(10, 1);
    s[4].w = 0.0;
    assert!(matches!(
        SphereSet::new(s.clone()),
        Err(SpheresError::BadRadius { index: 4, .. })
    ));
    s[4].w = 0.1;
    s[6].x = f32::NAN;
    assert!(matches!(
        SphereSet::new(s),
        Err(SpheresError::BadCentre { index: 6, .. })
    ));
}

#[test]
fn rays_that_cannot_be_traced_miss() {
    let set = SphereSet::new(cloud(50, 5)).unwrap();
    for ray in [
        Ray::new(Vec3A::splat(f32::NAN), Vec3A::X),
        Ray::new(Vec3A::ZERO, Vec3A::ZERO),
        Ray::new(Vec3A::ZERO, Vec3A::splat(f32::INFINITY)),
    ] {
        let mut c = Cost::default();
        assert!(set.intersect(&ray, 0.0, f32::INFINITY, &mut c).is_none());
        assert!(!set.occluded(&ray, 0.0, f32::INFINITY, &mut c));
    }
}

fn temp_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("inbetween-spheres-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::File::create(&path)
        .unwrap()
        .write_all(bytes)
        .unwrap();
    path
}

#[test]
fn csv_with_a_header_comments_and_a_default_radius() {
    let p = temp_file(
        "a.csv",
        b"x,y,z,radius\n# a comment\n\n0,0,0,0.5\n 1.5 , 2, -3 , 0.25\n",
    );
    let set = SphereSet::from_file(&p, None).unwrap();
    assert_eq!(set.len(), 2);
    let p = temp_file("b.csv", b"0,0,0\n1,1,1,0.3\n");
    let set = SphereSet::from_file(&p, Some(0.1)).unwrap();
    let mut r: Vec<f32> = set.spheres().iter().map(|s| s.w).collect();
    r.sort_by(f32::total_cmp);
    assert_eq!(r, [0.1, 0.3]);
}

#[test]
fn csv_errors_name_the_line() {
    let cases: [(&[u8], &str); 5] = [
        (
            b"0,0,0,1\n0,zero,0,1\n",
            ":2: field 2 (\"zero\") is not a number",
        ),
        (
            b"# c\n0,0,0\n",
            ":2: expected 4 (x,y,z,radius; or give a default `radius`) fields, found 3",
        ),
        (
            b"0,0,0,1,5\n",
            ":1: expected 4 (x,y,z,radius; or give a default `radius`) fields, found more",
        ),
        (b"0,0,0,1\n0,0,0,-1\n", ":2: the radius must be from"),
        (b"x,y,z,r\nx,y,z,r\n", ":2: field 1"),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let p = temp_file(&format!("bad{i}.csv"), text);
        let e = SphereSet::from_file(&p, None).unwrap_err().to_string();
        assert!(e.contains(want), "{e}");
        assert!(e.contains(&format!("bad{i}.csv")), "{e}");
    }
    let p = temp_file("empty.csv", b"# nothing\n");
    assert!(matches!(
        SphereSet::from_file(&p, None),
        Err(SpheresFileError::Spheres {
            source: SpheresError::Empty,
            ..
        })
    ));
    let p = temp_file("c.xyz", b"");
    assert!(matches!(
        SphereSet::from_file(&p, None),
        Err(SpheresFileError::Extension { .. })
    ));
}

#[test]
fn ply_ascii_and_binary() {
    let ascii =
        b"ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 2\nproperty float x\n\
property float y\nproperty float z\nproperty uchar red\nproperty float radius\nelement face 0\n\
property list uchar int vertex_indices\nend_header\n0 0 0 255 0.5\n1 2 3 7 0.25\n";
    let set = SphereSet::from_file(&temp_file("a.ply", ascii), None).unwrap();
    assert_eq!(set.len(), 2);

    let mut bin = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n\
property float y\nproperty float z\nproperty short id\nend_header\n"
        .to_vec();
    for k in 0..3 {
        bin.extend_from_slice(&(k as f64).to_le_bytes());
        bin.extend_from_slice(&(2.0f32 * k as f32).to_le_bytes());
        bin.extend_from_slice(&(-1.0f32).to_le_bytes());
        bin.extend_from_slice(&(k as i16).to_le_bytes());
    }
    let p = temp_file("b.ply", &bin);
    let e = SphereSet::from_file(&p, None).unwrap_err().to_string();
    assert!(e.contains("no `radius` or `scale`"), "{e}");
    let set = SphereSet::from_file(&p, Some(0.2)).unwrap();
    let mut xs: Vec<[f32; 4]> = set.spheres().iter().map(|s| s.to_array()).collect();
    xs.sort_by(|a, b| a[0].total_cmp(&b[0]));
    assert_eq!(
        xs,
        [
            [0.0, 0.0, -1.0, 0.2],
            [1.0, 2.0, -1.0, 0.2],
            [2.0, 4.0, -1.0, 0.2]
        ]
    );

    // A truncated binary body and a bad ASCII line are errors naming where.
    let e = SphereSet::from_file(&temp_file("c.ply", &bin[..bin.len() - 3]), Some(0.2))
        .unwrap_err()
        .to_string();
    assert!(e.contains("vertex 2 of 3"), "{e}");
    let bad = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
property float z\nproperty float scale\nend_header\n0 0 oops 1\n";
    let e = SphereSet::from_file(&temp_file("d.ply", bad), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("d.ply:9: \"oops\" is not a number"), "{e}");
}

/// The per-frame cost of a particle system's BLAS: building a set of 20,000 and of 1,000,000
/// spheres (median of 5 builds each, the spheres' copy excluded).
#[test]
#[ignore = "a measurement: cargo test --release --lib sphere_set_build_time -- --ignored --nocapture"]
fn sphere_set_build_time() {
    for n in [20_000usize, 1_000_000] {
        let spheres = cloud(n, 11);
        let mut times = Vec::new();
        let mut bytes = 0;
        for _ in 0..5 {
            let input = spheres.clone();
            let start = std::time::Instant::now();
            let set = SphereSet::new(input).unwrap();
            times.push(start.elapsed().as_secs_f64());
            bytes = set.memory_bytes();
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{n} spheres: build median {:.2} ms (min {:.2}, max {:.2}), {:.1} MB held",
            1e3 * times[2],
            1e3 * times[0],
            1e3 * times[4],
            bytes as f64 / 1e6
        );
    }
}

/// Big-endian PLY clouds, through the shared reader: a face element before the vertices is
/// skipped, and the radius comes from `scale`.
#[test]
fn ply_big_endian_with_an_element_before_the_vertices() {
    let mut bin = b"ply\nformat binary_big_endian 1.0\nelement face 1\n\
property list uchar int vertex_indices\nelement vertex 2\nproperty double x\nproperty float y\n\
property float z\nproperty float scale\nend_header\n"
        .to_vec();
    bin.push(3);
    for i in [0i32, 1, 0] {
        bin.extend_from_slice(&i.to_be_bytes());
    }
    for k in 0..2 {
        bin.extend_from_slice(&(k as f64 + 0.5).to_be_bytes());
        bin.extend_from_slice(&(-2.0f32).to_be_bytes());
        bin.extend_from_slice(&(3.0f32 * k as f32).to_be_bytes());
        bin.extend_from_slice(&(0.25f32).to_be_bytes());
    }
    let set = SphereSet::from_file(&temp_file("be.ply", &bin), None).unwrap();
    let mut xs: Vec<[f32; 4]> = set.spheres().iter().map(|s| s.to_array()).collect();
    xs.sort_by(|a, b| a[0].total_cmp(&b[0]));
    assert_eq!(xs, [[0.5, -2.0, 0.0, 0.25], [1.5, -2.0, 3.0, 0.25]]);
}
