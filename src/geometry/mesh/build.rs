//! The mesh's CWBVH built from indexed triangles ([`cwbvh`]): obvhs' PLOC (Meister & Bittner,
//! TVCG 2018) started from leaves computed straight from the indices, so no expanded copy of
//! the triangles (48 bytes each, obvhs' `Triangle`) or of their boxes exists; then obvhs'
//! reinsertion, and the collapse to the eight-wide tree ([`super::collapse`], obvhs' with
//! compact decisions), each working set freed as soon as the next step has what it needs.
//!
//! The tree is the one obvhs' `build_cwbvh_from_tris` makes from the same triangles in the
//! same order (the same leaf boxes, the same calls), so hits and pixels are those of that
//! path; `tests` compares the two node for node.

use glam::{Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb as BvhAabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::ploc::{PlocBuilder, PlocSearchDistance};
use obvhs::triangle::Triangle;
use rayon::prelude::*;

use super::collapse;

/// The CWBVH over the triangles `tris` of `positions` (primitive `i` is `tris[i]`), with the
/// preset `params`. Preconditions: at least one triangle, every index in range, every
/// position finite. Presets with spatial splits (`pre_split`) go through obvhs' own builder,
/// which needs the expanded triangles.
pub(super) fn cwbvh(positions: &[Vec3], tris: &[[u32; 3]], params: BvhBuildParams) -> CwBvh {
    if params.pre_split {
        return build_cwbvh_from_tris(
            &expanded(positions, tris),
            params,
            &mut std::time::Duration::default(),
        );
    }
    let n = tris.len();
    let mut ploc = PlocBuilder::with_capacity(n);
    // The leaves as obvhs' `build_ploc` makes them: the triangle's box, one primitive, its
    // index; and their union.
    ploc.current_nodes
        .par_iter_mut()
        .zip(tris.par_iter())
        .enumerate()
        .for_each(|(i, (node, tri))| {
            let [a, b, c] = tri.map(|v| Vec3A::from(positions[v as usize]));
            *node = Bvh2Node::new(BvhAabb::from_points(&[a, b, c]), 1, i as u32);
        });
    let total = ploc
        .current_nodes
        .par_iter()
        .fold(BvhAabb::empty, |mut total, node| {
            total.extend(node.aabb().min);
            total.extend(node.aabb().max);
            total
        })
        .reduce(BvhAabb::empty, |a, b| a.union(&b));
    let mut bvh = Bvh2::zeroed(n);
    bvh.reset_for_reuse(n, Some((0..n as u32).collect()));
    let (precision, threshold) = (params.sort_precision, params.search_depth_threshold);
    match params.ploc_search_distance {
        PlocSearchDistance::Minimum => {
            ploc.build_ploc_from_leaves::<1, false>(&mut bvh, total, precision, threshold)
        }
        PlocSearchDistance::VeryLow => {
            ploc.build_ploc_from_leaves::<2, false>(&mut bvh, total, precision, threshold)
        }
        PlocSearchDistance::Low => {
            ploc.build_ploc_from_leaves::<6, false>(&mut bvh, total, precision, threshold)
        }
        PlocSearchDistance::Medium => {
            ploc.build_ploc_from_leaves::<14, false>(&mut bvh, total, precision, threshold)
        }
        PlocSearchDistance::High => {
            ploc.build_ploc_from_leaves::<24, false>(&mut bvh, total, precision, threshold)
        }
        PlocSearchDistance::VeryHigh => {
            ploc.build_ploc_from_leaves::<32, false>(&mut bvh, total, precision, threshold)
        }
    }
    // PLOC's buffers (three arrays of `n` nodes or codes) before reinsertion allocates its own.
    drop(ploc);
    ReinsertionOptimizer::default().run(&mut bvh, params.reinsertion_batch_ratio, None);
    collapse::bvh2_to_cwbvh(&bvh, params.max_prims_per_leaf.clamp(1, 3))
}

/// The triangles as obvhs' `Triangle`s (the spatial-split presets, and the tests).
pub(super) fn expanded(positions: &[Vec3], tris: &[[u32; 3]]) -> Vec<Triangle> {
    tris.iter()
        .map(|t| {
            let [v0, v1, v2] = t.map(|i| Vec3A::from(positions[i as usize]));
            Triangle { v0, v1, v2 }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::mesh::BUILD_PARAMS;

    /// A wavy sheet of `n × n` quads, in a scrambled triangle order.
    fn sheet(n: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut p = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
                p.push(Vec3::new(x, y, 0.1 * (7.0 * x).sin() * (5.0 * y).cos()));
            }
        }
        let mut t = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let a = i + (n + 1) * j;
                t.push([a, a + 1, a + n + 2]);
                t.push([a, a + n + 2, a + n + 1]);
            }
        }
        // A fixed shuffle, so the build does not start from a spatially sorted list.
        let len = t.len();
        for k in 0..len {
            t.swap(k, (k * 7919 + 13) % len);
        }
        (p, t)
    }

    #[test]
    fn the_indexed_build_makes_obvhs_tree_node_for_node() {
        // Above obvhs' thresholds for its parallel paths (100k and 500k primitives) and below.
        for n in [40, 520] {
            let (p, t) = sheet(n);
            let ours = cwbvh(&p, &t, BUILD_PARAMS);
            let theirs = build_cwbvh_from_tris(
                &expanded(&p, &t),
                BUILD_PARAMS,
                &mut std::time::Duration::default(),
            );
            assert_eq!(ours.primitive_indices, theirs.primitive_indices, "n = {n}");
            assert_eq!(ours.nodes.len(), theirs.nodes.len());
            assert!(ours.nodes == theirs.nodes, "n = {n}: the nodes differ");
            assert_eq!(ours.total_aabb.min, theirs.total_aabb.min);
            assert_eq!(ours.total_aabb.max, theirs.total_aabb.max);
        }
    }
}
