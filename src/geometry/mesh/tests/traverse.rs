//! Tests of traversal and the triangle test: known hits on a cube, watertightness under dense
//! grids, and (ignored) the 1M-triangle build and throughput measurement.

use std::time::Instant;

use glam::DVec3;
use obvhs::BvhBuildParams;
use rayon::prelude::*;

use super::*;

// ---------------------------------------------------------------- the cube

#[test]
fn mesh_is_send_and_sync() {
    fn shared<T: Send + Sync>() {}
    shared::<Mesh>();
    shared::<std::sync::Arc<Mesh>>();
}

#[test]
fn cube_is_built_with_its_counts_and_bounds() {
    let m = cube(false);
    assert_eq!(m.triangle_count(), 12);
    assert_eq!(m.vertex_count(), 8);
    assert_eq!(m.degenerate_count(), 0);
    assert!(!m.smooth() && !m.has_uvs());
    let b = m.bounds().unwrap();
    assert_eq!(b.min, Vec3A::splat(-1.0));
    assert_eq!(b.max, Vec3A::splat(1.0));
    assert!(format!("{m:?}").contains("triangles: 12"));
}

#[test]
fn cube_hits_each_face_from_outside_with_its_normal() {
    let m = cube(false);
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let mut n = Vec3A::ZERO;
            n[axis] = sign;
            // Off-centre, off-diagonal: the lateral offsets differ.
            let mut o = n * 3.0;
            o[(axis + 1) % 3] = 0.3;
            o[(axis + 2) % 3] = -0.55;
            let mut cost = Cost::default();
            let hit = m
                .intersect(&Ray::new(o, -n), 1e-4, f32::INFINITY, &mut cost)
                .unwrap();
            assert!(
                (hit.t - 2.0).abs() < 1e-6,
                "axis {axis} sign {sign}: t {}",
                hit.t
            );
            assert!(
                close(hit.normal, n, 1e-6),
                "normal {:?} for face {n:?}",
                hit.normal
            );
            assert!(cost.nodes >= 1 && cost.primitives >= 1, "{cost:?}");
            assert!(m.occluded(&Ray::new(o, -n), 1e-4, f32::INFINITY, &mut cost));
            // The exit face, past the entry.
            let exit = m
                .intersect(&Ray::new(o, -n), 2.5, f32::INFINITY, &mut cost)
                .unwrap();
            assert!((exit.t - 4.0).abs() < 1e-6);
            assert!(close(exit.normal, -n, 1e-6));
            // Pointing away: nothing.
            assert!(
                m.intersect(&Ray::new(o, n), 1e-4, f32::INFINITY, &mut cost)
                    .is_none()
            );
            assert!(!m.occluded(&Ray::new(o, n), 1e-4, f32::INFINITY, &mut cost));
        }
    }
}

#[test]
fn cube_from_inside_hits_the_far_face_with_the_outward_normal() {
    let m = cube(false);
    let o = [0.1, 0.2, -0.3];
    let cases = [
        ([1.0, 0.0, 0.0], 0.9, [1.0, 0.0, 0.0]),
        ([-1.0, 0.0, 0.0], 1.1, [-1.0, 0.0, 0.0]),
        ([0.0, 1.0, 0.0], 0.8, [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], 0.7, [0.0, 0.0, -1.0]),
    ];
    for (d, t, n) in cases {
        let hit = m
            .intersect(&ray(o, d), 0.0, f32::INFINITY, &mut Cost::default())
            .unwrap();
        assert!((hit.t - t).abs() < 1e-6, "{d:?}: {}", hit.t);
        assert!(close(hit.normal, Vec3A::from_array(n), 1e-6));
    }
}

#[test]
fn non_unit_directions_scale_t_inversely() {
    let m = cube(true);
    let o = Vec3A::new(4.0, 0.25, -0.4);
    let d = Vec3A::new(-1.0, 0.1, 0.05);
    let base = m
        .intersect(&Ray::new(o, d), 0.0, f32::INFINITY, &mut Cost::default())
        .unwrap();
    assert!((base.t - 3.0).abs() < 1e-5);
    for s in [1e-6f32, 1e-3, 0.5, 2.5, 1e3, 1e6] {
        let r = Ray::new(o, d * s);
        let hit = m
            .intersect(&r, 0.0, f32::INFINITY, &mut Cost::default())
            .unwrap();
        assert!(
            (hit.t * s / base.t - 1.0).abs() < 1e-5,
            "scale {s}: t {}",
            hit.t
        );
        assert!(close(r.at(hit.t), Ray::new(o, d).at(base.t), 1e-5));
        assert!(close(hit.normal, base.normal, 1e-6));
        // The limits are in the same parameter.
        assert!(
            m.intersect(&r, 0.0, base.t / s * 0.999, &mut Cost::default())
                .is_none()
        );
        assert!(!m.occluded(&r, 0.0, base.t / s * 0.999, &mut Cost::default()));
        assert!(m.occluded(&r, 0.0, base.t / s * 1.001, &mut Cost::default()));
    }
}

#[test]
fn t_min_and_t_max_are_strict_limits() {
    let m = cube(false);
    let r = ray([3.0, 0.3, 0.2], [-1.0, 0.0, 0.0]);
    let c = &mut Cost::default();
    assert_eq!(m.intersect(&r, 0.0, 3.0, c).unwrap().t, 2.0);
    assert!(m.intersect(&r, 0.0, 2.0, c).is_none(), "t_max is exclusive");
    assert!(!m.occluded(&r, 0.0, 2.0, c));
    assert_eq!(
        m.intersect(&r, 2.0, 10.0, c).unwrap().t,
        4.0,
        "t_min is exclusive"
    );
    assert!(m.intersect(&r, 4.0, 10.0, c).is_none());
    assert!(m.intersect(&r, 5.0, 1.0, c).is_none(), "empty interval");
    assert!(m.intersect(&r, f32::NAN, 1.0, c).is_none());
    assert!(m.occluded(&r, 2.5, 4.5, c));
    assert!(!m.occluded(&r, 4.5, f32::INFINITY, c));
}

#[test]
fn degenerate_rays_do_not_panic() {
    let m = cube(false);
    let c = &mut Cost::default();
    for d in [
        [0.0, 0.0, 0.0],
        [f32::NAN, 1.0, 0.0],
        [f32::INFINITY, 0.0, 0.0],
        [1e-42, 0.0, 0.0],
    ] {
        let _ = m.intersect(&ray([3.0, 0.1, 0.2], d), 0.0, f32::INFINITY, c);
        let _ = m.occluded(&ray([3.0, 0.1, 0.2], d), 0.0, f32::INFINITY, c);
    }
    // Axis-parallel rays with zero components (reciprocal clamping) still hit.
    assert!(
        m.intersect(
            &ray([0.2, 0.3, 5.0], [0.0, 0.0, -1.0]),
            0.0,
            f32::INFINITY,
            c
        )
        .is_some()
    );
    assert!(
        m.intersect(
            &ray([0.2, 0.3, 5.0], [-0.0, -0.0, -1.0]),
            0.0,
            f32::INFINITY,
            c
        )
        .is_some()
    );
}

#[test]
fn uv_is_barycentric_without_texcoords_and_interpolated_with_them() {
    let (p, t) = cube_parts();
    let m = Mesh::from_triangles(p.clone(), t.clone(), None, None, false).unwrap();
    let mut rng = Rng(7);
    for _ in 0..200 {
        let o = [rng.sym() * 0.9, rng.sym() * 0.9, 3.0];
        let hit = m
            .intersect(
                &ray(o, [0.0, 0.0, -1.0]),
                0.0,
                f32::INFINITY,
                &mut Cost::default(),
            )
            .unwrap();
        assert!(
            hit.uv.min_element() >= 0.0 && hit.uv.x + hit.uv.y <= 1.0 + 1e-6,
            "{:?}",
            hit.uv
        );
    }
    // uv = (x, y) of the vertex: interpolation must give back the hit's (x, y).
    let uvs: Vec<Vec2> = p.iter().map(|v| Vec2::new(v.x, v.y)).collect();
    let m = Mesh::from_triangles(p, t, None, Some(uvs), false).unwrap();
    assert!(m.has_uvs());
    for _ in 0..200 {
        let o = [rng.sym() * 0.9, rng.sym() * 0.9, 3.0];
        let hit = m
            .intersect(
                &ray(o, [0.0, 0.0, -1.0]),
                0.0,
                f32::INFINITY,
                &mut Cost::default(),
            )
            .unwrap();
        assert!(
            (hit.uv - Vec2::new(o[0], o[1])).abs().max_element() < 1e-5,
            "{:?} at {o:?}",
            hit.uv
        );
    }
}

#[test]
fn single_triangle_mesh() {
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    let m = Mesh::from_triangles(p, vec![[0, 1, 2]], None, None, true).unwrap();
    let c = &mut Cost::default();
    let hit = m
        .intersect(&ray([0.25, 0.25, 1.0], [0.0, 0.0, -2.0]), 0.0, 10.0, c)
        .unwrap();
    assert!((hit.t - 0.5).abs() < 1e-6);
    assert!(close(hit.normal, Vec3A::Z, 1e-6));
    assert!(close(
        Vec3A::new(hit.uv.x, hit.uv.y, 0.0),
        Vec3A::new(0.25, 0.25, 0.0),
        1e-6
    ));
    // From behind the normal is the same (not flipped towards the ray).
    let back = m
        .intersect(&ray([0.25, 0.25, -1.0], [0.0, 0.0, 1.0]), 0.0, 10.0, c)
        .unwrap();
    assert!(close(back.normal, Vec3A::Z, 1e-6));
    assert!(
        m.intersect(&ray([0.75, 0.75, 1.0], [0.0, 0.0, -1.0]), 0.0, 10.0, c)
            .is_none()
    );
}

#[test]
fn tiny_triangles_keep_a_unit_normal() {
    let s = 1e-18;
    let p = vec![Vec3::ZERO, Vec3::new(s, 0.0, 0.0), Vec3::new(0.0, s, 0.0)];
    let m = Mesh::from_triangles(p, vec![[0, 1, 2]], None, None, false).unwrap();
    let hit = m.intersect(
        &ray([0.25 * s, 0.25 * s, 1.0], [0.0, 0.0, -1.0]),
        0.0,
        2.0,
        &mut Cost::default(),
    );
    let hit = hit.unwrap();
    assert!(
        (hit.t - 1.0).abs() < 1e-6 && close(hit.normal, Vec3A::Z, 1e-6),
        "{hit:?}"
    );
}

// ---------------------------------------------------------------- watertightness

/// Parallel rays through a dense grid on the plane perpendicular to `dir`; every line whose
/// distance from the centre is below `radius` must hit the mesh (and the exit too).
fn leaks_of_grid(
    m: &Mesh,
    dir: Vec3A,
    radius: f32,
    n: usize,
    should_hit: impl Fn(Vec3A) -> bool + Sync,
) -> (usize, usize) {
    let u = dir.any_orthonormal_vector();
    let v = dir.cross(u).normalize();
    (0..n)
        .into_par_iter()
        .map(|i| {
            let (mut tested, mut leaks) = (0, 0);
            for j in 0..n {
                let a = (i as f32 + 0.5) / n as f32 * 2.0 - 1.0;
                let b = (j as f32 + 0.5) / n as f32 * 2.0 - 1.0;
                let o = (u * a + v * b) * radius - dir * 4.0;
                if !should_hit(o) {
                    continue;
                }
                tested += 1;
                let c = &mut Cost::default();
                let r = Ray::new(o, dir);
                match m.intersect(&r, 0.0, f32::INFINITY, c) {
                    None => leaks += 1,
                    Some(h) => {
                        // The exit face behind the entry must be found as well.
                        if m.intersect(&r, h.t * (1.0 + 1e-5) + 1e-5, f32::INFINITY, c)
                            .is_none()
                        {
                            leaks += 1;
                        }
                    }
                }
                if !m.occluded(&r, 0.0, f32::INFINITY, c) {
                    leaks += 1;
                }
            }
            (tested, leaks)
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
}

#[test]
fn icosphere_is_watertight_under_a_dense_grid() {
    let (p, t) = icosphere_parts(3);
    // The inradius: every line closer than it to the centre crosses the convex polyhedron.
    let inradius = t
        .iter()
        .map(|tri| {
            let v = tri.map(|i| p[i as usize]);
            (v[1] - v[0]).cross(v[2] - v[0]).normalize().dot(v[0])
        })
        .fold(f32::INFINITY, f32::min);
    let m = Mesh::from_triangles(p, t, None, None, false).unwrap();
    for dir in [
        Vec3A::new(0.3, -0.2, -1.0).normalize(),
        Vec3A::new(1.0, 1.0, 1.0).normalize(),
        Vec3A::NEG_Y,
    ] {
        let (tested, leaks) = leaks_of_grid(&m, dir, inradius, 700, |o| {
            o.reject_from(dir).length() < inradius * 0.9999
        });
        assert!(tested > 300_000, "{tested}");
        assert_eq!(leaks, 0, "{leaks} leaks of {tested} rays along {dir:?}");
    }
}

#[test]
fn cube_is_watertight_along_its_edges_and_diagonals() {
    let m = cube(false);
    // Along an axis, the grid crosses the face diagonals exactly (a = ±b lattice points).
    let (tested, leaks) = leaks_of_grid(&m, Vec3A::NEG_Z, 1.0, 800, |o| {
        o.x.abs() < 1.0 && o.y.abs() < 1.0
    });
    assert_eq!((tested, leaks), (640_000, 0));
    // Obliquely, three cube edges and a corner are inside the silhouette.
    for dir in [
        Vec3A::new(-1.0, -1.1, -0.9).normalize(),
        Vec3A::new(0.7, -1.0, 0.2).normalize(),
    ] {
        let hits_box = |o: Vec3A| {
            // Slab test in f64 with a margin: only rays that clearly cross the box count.
            let (o, d) = (o.as_dvec3(), dir.as_dvec3());
            let t1 = (DVec3::splat(-1.0) - o) / d;
            let t2 = (DVec3::splat(1.0) - o) / d;
            t1.min(t2).max_element() + 1e-4 < t1.max(t2).min_element()
        };
        let (tested, leaks) = leaks_of_grid(&m, dir, 1.8, 800, hits_box);
        assert!(tested > 200_000, "{tested}");
        assert_eq!(leaks, 0, "{leaks} leaks of {tested} rays along {dir:?}");
    }
}

#[test]
fn occluded_agrees_with_intersect() {
    let (p, t) = icosphere_parts(2);
    let m = Mesh::from_triangles(p, t, None, None, true).unwrap();
    let mut rng = Rng(5);
    let mut hits = 0;
    for _ in 0..5000 {
        let o = rng.unit() * (0.5 + 2.0 * rng.next_f32());
        let r = Ray::new(o, rng.unit() * (0.1 + 3.0 * rng.next_f32()));
        let t_max = 0.2 + 3.0 * rng.next_f32();
        let c = &mut Cost::default();
        let hit = m.intersect(&r, 1e-3, t_max, c);
        assert_eq!(hit.is_some(), m.occluded(&r, 1e-3, t_max, c));
        hits += hit.is_some() as usize;
    }
    assert!(hits > 1000 && hits < 4500, "{hits}");
}

// ---------------------------------------------------------------- 1M triangles (ignored)

/// CPU time of all the process's threads in ns (Linux `schedstat`; 0 elsewhere), so that the
/// figures can be told apart from the machine's other load.
fn process_cpu_ns() -> u64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return 0;
    };
    tasks
        .flatten()
        .filter_map(|t| std::fs::read_to_string(t.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
        .sum()
}

/// Primary rays of a 1280×720 pinhole camera looking at the torus, best of 5 frames: (hits,
/// wall-clock rays/s, rays/s per CPU-time of `threads` threads, work).
fn trace_frame(m: &Mesh, threads: usize) -> (usize, f64, f64, Cost) {
    let (w, h) = (1280usize, 720usize);
    let eye = Vec3A::new(0.0, 1.6, 2.6);
    let forward = (Vec3A::ZERO - eye).normalize();
    let right = forward.cross(Vec3A::Y).normalize();
    let up = right.cross(forward);
    let tan = (40f32.to_radians() / 2.0).tan();
    let aspect = w as f32 / h as f32;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let (mut wall, mut cpu) = (f64::INFINITY, f64::INFINITY);
    let mut result = (0, Cost::default());
    for _ in 0..5 {
        let (start, cpu_start) = (Instant::now(), process_cpu_ns());
        let (hits, cost) = pool.install(|| {
            (0..h)
                .into_par_iter()
                .map(|y| {
                    let mut cost = Cost::default();
                    let mut hits = 0usize;
                    for x in 0..w {
                        let sx = ((x as f32 + 0.5) / w as f32 * 2.0 - 1.0) * tan * aspect;
                        let sy = (1.0 - (y as f32 + 0.5) / h as f32 * 2.0) * tan;
                        // Not normalized: the mesh takes any direction length.
                        let r = Ray::new(eye, forward + right * sx + up * sy);
                        hits += m.intersect(&r, 0.0, f32::INFINITY, &mut cost).is_some() as usize;
                    }
                    (hits, cost)
                })
                .reduce(
                    || (0, Cost::default()),
                    |a, b| {
                        let c = Cost {
                            nodes: a.1.nodes + b.1.nodes,
                            primitives: a.1.primitives + b.1.primitives,
                            steps: 0,
                        };
                        (a.0 + b.0, c)
                    },
                )
        });
        wall = wall.min(start.elapsed().as_secs_f64());
        cpu = cpu.min((process_cpu_ns() - cpu_start) as f64 * 1e-9 / threads as f64);
        result = (hits, cost);
    }
    let rays = (w * h) as f64;
    (result.0, rays / wall, rays / cpu, result.1)
}

#[test]
#[ignore = "a measurement: cargo test --release --lib geometry::mesh -- --ignored --nocapture"]
fn million_triangle_build_and_primary_ray_throughput() {
    let (p, t) = torus_parts(1000, 500, 1.0, 0.35);
    assert_eq!(t.len(), 1_000_000);
    let presets: [(&str, BvhBuildParams); 5] = [
        ("fastest_build", BvhBuildParams::fastest_build()),
        ("very_fast_build", BvhBuildParams::very_fast_build()),
        ("fast_build", BvhBuildParams::fast_build()),
        ("medium_build", BvhBuildParams::medium_build()),
        ("slow_build", BvhBuildParams::slow_build()),
    ];
    println!(
        "1,000,000-triangle torus, 1280x720 primary rays, {} threads available",
        rayon::current_num_threads()
    );
    println!("Mrays/s: wall clock (and per CPU time, which discounts the machine's other load)");
    println!(
        "{:<16} {:>8} {:>8} {:>20} {:>20} {:>9} {:>8}",
        "preset", "build s", "nodes", "1 thread", "2 threads", "nodes/ray", "tris/ray"
    );
    for (name, params) in presets {
        let start = Instant::now();
        let m = Mesh::build(p.clone(), t.clone(), None, None, false, params).unwrap();
        let build = start.elapsed().as_secs_f64();
        let (hits, one, one_cpu, cost) = trace_frame(&m, 1);
        let (hits2, two, two_cpu, _) = trace_frame(&m, 2);
        assert_eq!(hits, hits2);
        let rays = (1280 * 720) as f64;
        println!(
            "{name:<16} {build:>8.3} {:>8} {:>10.2} ({:>6.2}) {:>11.2} ({:>6.2}) {:>9.1} {:>8.1}",
            m.bvh_node_count(),
            one / 1e6,
            one_cpu / 1e6,
            two / 1e6,
            two_cpu / 1e6,
            cost.nodes as f64 / rays,
            cost.primitives as f64 / rays
        );
        if name == "fastest_build" {
            println!("{:<16} ({hits} of {rays} rays hit)", "");
        }
    }
    // The constructor as the renderer calls it, flat and smooth (smooth adds vertex normals).
    for smooth in [false, true] {
        let start = Instant::now();
        let m = Mesh::from_triangles(p.clone(), t.clone(), None, None, smooth).unwrap();
        println!(
            "from_triangles(smooth = {smooth}): {:.3} s, {:?}",
            start.elapsed().as_secs_f64(),
            m
        );
    }
}
