//! The packet tracer: the vector estimate against the scalar one on random quaternions, bit for
//! bit; the hit (t, point) and step count of each ray the same whichever packet and lane traces
//! it, with other rays beside it or alone (`hit_point`): pinhole images, random rays from outside
//! and rays leaving the surface (shadow rays), in packets of assorted sizes with idle lanes; and
//! the ambient occlusion against its scalar definition.

use super::*;
use crate::geometry::julia::packet::{LANES, Query};

/// Every query through `hit_points_packet` (in packets of `N`) and through `hit_point`.
fn check_packets<const N: usize>(j: &Julia, queries: &[Query]) -> (usize, u32) {
    let (mut hits, mut steps) = (0, 0);
    for chunk in queries.chunks(N) {
        let mut packet: [Query; N] = [None; N];
        packet[..chunk.len()].copy_from_slice(chunk);
        let mut costs = [Cost::default(); N];
        let got = j.hit_points_packet(&packet, &mut costs);
        for (k, q) in packet.iter().enumerate() {
            let mut cost = Cost::default();
            let want = q.and_then(|(r, t0, t1)| j.hit_point(&r, t0, t1, &mut cost));
            let bits = |h: Option<(f32, Vec3A)>| {
                h.map(|(t, p)| (t.to_bits(), p.to_array().map(f32::to_bits)))
            };
            assert_eq!(bits(got[k]), bits(want), "{q:?}");
            assert_eq!(costs[k].steps, cost.steps, "{q:?}");
            hits += usize::from(want.is_some());
            steps += cost.steps;
        }
    }
    (hits, steps)
}

#[test]
fn the_packet_estimate_is_the_scalar_estimate() {
    let mut rng = Rng(21);
    for (c, n) in [(THIN, 12), (DENDRITE, 20), (SMOOTH, 8), ([0.0; 4], 5)] {
        let j = julia(c, n);
        for _ in 0..2000 {
            let q: [Q4; LANES] = std::array::from_fn(|_| {
                let scale = rng.range(0.05, 2.5);
                rng.quat(scale)
            });
            let busy = (rng.next() & 0xff) as u8;
            let got = j.estimate_packet(&q, busy);
            for l in 0..LANES {
                if busy >> l & 1 == 1 {
                    assert_eq!(got[l].to_bits(), j.estimate(q[l]).to_bits(), "{:?}", q[l]);
                }
            }
        }
    }
}

#[test]
fn packets_trace_the_scalar_hits_bit_for_bit() {
    let (w, h) = (96, 72);
    for (c, n, slice, pixel_angle) in [
        (THIN, 12, turned_slice(), FOV / h as f32),
        (DENDRITE, 20, JuliaSlice::default(), 0.0),
        (
            [-0.291, -0.399, 0.339, 0.437],
            10,
            JuliaSlice::default(),
            FOV / h as f32,
        ),
    ] {
        let j = Julia::new(JuliaParams {
            slice,
            pixel_angle,
            ..params(c, n)
        })
        .unwrap();
        // Primary rays, with the odd idle query between them.
        let mut queries: Vec<Query> = (0..h)
            .flat_map(|y| (0..w).map(move |x| pinhole(w, h, x, y, EYE, FOV)))
            .enumerate()
            .map(|(k, r)| (k % 37 != 5).then_some((r, 0.0, INF)))
            .collect();
        // Random rays from outside, with finite t_max.
        for r in rays_at(&j, 22, 1500) {
            queries.push(Some((r, 0.0, 3.0)));
        }
        let (hits, steps) = check_packets::<32>(&j, &queries);
        assert!(hits > 1500, "{hits}");
        check_packets::<LANES>(&j, &queries);
        check_packets::<5>(&j, &queries);
        // Rays leaving the hits towards a light (shadow rays), and back into the set.
        let light = Vec3A::new(4.0, 6.0, 5.0);
        let mut shadows: Vec<Query> = Vec::new();
        for q in queries.iter().flatten() {
            let Some(hit) = hit(&j, &q.0) else { continue };
            let p = q.0.at(hit.t);
            for dir in [light - p, -q.0.dir] {
                let n = if hit.normal.dot(dir) < 0.0 {
                    -hit.normal
                } else {
                    hit.normal
                };
                let o = p + n * (2e-4 * (1.0 + p.abs().max_element()));
                shadows.push(Some((Ray::new(o, dir), 0.0, 0.9999)));
            }
        }
        let (shadow_hits, _) = check_packets::<32>(&j, &shadows);
        println!(
            "{c:?}: {} queries, {hits} hits, {steps} steps; {} shadow rays, {shadow_hits} blocked",
            queries.len(),
            shadows.len()
        );
        assert!(
            shadow_hits > 100 && shadow_hits < shadows.len(),
            "{shadow_hits}"
        );
    }
}

#[test]
fn the_ambient_occlusion_is_its_scalar_definition() {
    let j = julia(THIN, 12);
    let mut rng = Rng(23);
    for _ in 0..500 {
        let p = rng.direction() * j.radius() * rng.unit();
        let n = rng.direction();
        let spacing = AO_SPACING * j.radius4;
        let (mut occlusion, mut total, mut weight) = (0.0f32, 0.0f32, 1.0f32);
        for i in 1..=AO_PROBES {
            let h = spacing * i as f32;
            let de = j.distance_estimate(p + n * h);
            occlusion += weight * (1.0 - 2.0 * de / h).clamp(0.0, 1.0);
            total += weight;
            weight *= 0.5;
        }
        let ao = 1.0 - occlusion / total;
        let want = if ao.is_nan() { 1.0 } else { ao.clamp(0.0, 1.0) };
        assert_eq!(j.ambient_occlusion(p, n).to_bits(), want.to_bits());
    }
}
