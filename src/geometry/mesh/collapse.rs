//! The binary BVH collapsed into the eight-wide compressed CWBVH ([`bvh2_to_cwbvh`]): the
//! cost-optimal collapse of Ylitie, Karras & Laine, "Efficient Incoherent Ray Traversal on GPUs
//! Through Compressed Wide BVHs" (HPG 2017, §4.1, the dynamic program over "a node becomes `i`
//! subtrees"), with greedy child ordering by ray octant and the 8-bit quantized child boxes.
//!
//! This is obvhs 0.4's `bvh2_to_cwbvh` (itself after Jan van Bergen's GPU-Raytracer), ported
//! operation for operation so that the tree is bit-identical (the tests compare them node for
//! node), with two changes that matter for big meshes:
//!
//! - **Compact decisions.** obvhs keeps a 7-entry table of (cost, kind, split) per binary node,
//!   56 bytes a node: 112 MB for a million triangles, more than the BVH it converts. A node's
//!   costs are needed only by its parent, so here they travel up an explicit post-order stack,
//!   and what the second pass reads (kind and split) is one byte per entry: 7 bytes a node.
//! - **No recursion.** Both passes walk with explicit stacks, so a deep binary tree cannot
//!   overflow the thread's stack.

use glam::{UVec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::node::CwBvhNode;

/// obvhs' primitive cost relative to a node's (the leaf term of the SAH).
const PRIM_COST: f32 = 0.3;
/// Quantization: 8 bits per child box plane.
const DENOM: f32 = 1.0 / 255.0;
const INVALID32: u32 = u32::MAX;

/// A decision as the second pass reads it: bits 0–1 the kind, 2–4 the left split, 5–7 the right.
type Packed = u8;
const LEAF: u8 = 0;
const INTERNAL: u8 = 1;
const DISTRIBUTE: u8 = 2;

fn pack(kind: u8, left: u8, right: u8) -> Packed {
    debug_assert!(left < 7 && right < 7);
    kind | (left << 2) | (right << 5)
}

fn kind(d: Packed) -> u8 {
    d & 3
}

fn left(d: Packed) -> usize {
    usize::from((d >> 2) & 7)
}

fn right(d: Packed) -> usize {
    usize::from(d >> 5)
}

/// A decision while its costs are known (obvhs' `Decision`).
#[derive(Clone, Copy)]
struct Decision {
    cost: f32,
    kind: u8,
    left: u8,
    right: u8,
}

/// The CWBVH of `bvh2` (whose leaves hold one primitive each), leaves of at most
/// `max_prims_per_leaf` primitives (1–3), children ordered by octant: obvhs'
/// `bvh2_to_cwbvh(bvh2, max_prims_per_leaf, true, false)`.
pub(super) fn bvh2_to_cwbvh(bvh2: &Bvh2, max_prims_per_leaf: u32) -> CwBvh {
    if bvh2.nodes.is_empty() {
        return CwBvh::default();
    }
    let decisions = decide(bvh2, max_prims_per_leaf);
    let (nodes, primitive_indices) = encode(bvh2, &decisions);
    CwBvh {
        nodes,
        primitive_indices,
        total_aabb: *bvh2.nodes[0].aabb(),
        exact_node_aabbs: None,
        uses_spatial_splits: bvh2.uses_spatial_splits,
    }
}

/// The dynamic program: for each binary node and `i` in 0..7, the cheapest way to make it
/// `i + 1` subtrees (obvhs' `calculate_cost_impl`, in post-order with an explicit stack).
fn decide(bvh2: &Bvh2, max_prims_per_leaf: u32) -> Vec<[Packed; 7]> {
    let mut packed = vec![[pack(LEAF, 0, 0); 7]; bvh2.nodes.len()];
    // (node, children done); and the finished nodes' costs with their primitive counts.
    let mut pending: Vec<(u32, bool)> = vec![(0, false)];
    let mut done: Vec<([f32; 7], u32)> = Vec::new();
    while let Some((index, children_done)) = pending.pop() {
        let node = &bvh2.nodes[index as usize];
        let half_area = node.aabb().half_area();
        if node.prim_count != 0 {
            assert!(
                node.prim_count == 1,
                "the collapse expects binary leaves of one primitive"
            );
            let cost_leaf = half_area * (node.prim_count as f32) * PRIM_COST;
            done.push(([cost_leaf; 7], node.prim_count));
            continue;
        }
        if !children_done {
            pending.push((index, true));
            pending.push((node.first_index + 1, false));
            pending.push((node.first_index, false));
            continue;
        }
        let (right_costs, right_count) = done.pop().expect("the right child is done");
        let (left_costs, left_count) = done.pop().expect("the left child is done");
        let num_primitives = left_count + right_count;
        let mut d = [Decision {
            cost: 0.0,
            kind: DISTRIBUTE,
            left: 0,
            right: 0,
        }; 7];

        // i = 0 (i = 1 in the paper): a leaf, or an internal node over a distribution.
        let cost_leaf = if num_primitives <= max_prims_per_leaf {
            (num_primitives as f32) * half_area * PRIM_COST
        } else {
            f32::INFINITY
        };
        let mut cost_distribute = f32::INFINITY;
        let (mut distribute_left, mut distribute_right) = (u8::MAX, u8::MAX);
        for k in 0..7 {
            let c = left_costs[k] + right_costs[6 - k];
            if c < cost_distribute {
                cost_distribute = c;
                distribute_left = k as u8;
                distribute_right = 6 - k as u8;
            }
        }
        let cost_internal = cost_distribute + half_area;
        d[0] = if cost_leaf < cost_internal {
            Decision {
                cost: cost_leaf,
                kind: LEAF,
                left: distribute_left,
                right: distribute_right,
            }
        } else {
            Decision {
                cost: cost_internal,
                kind: INTERNAL,
                left: distribute_left,
                right: distribute_right,
            }
        };

        // i = 1..7 (2..7 in the paper): distribute over the children, or as for i - 1.
        for i in 1..7 {
            let mut cost_distribute = d[i - 1].cost;
            let (mut distribute_left, mut distribute_right) = (u8::MAX, u8::MAX);
            for k in 0..i {
                let c = left_costs[k] + right_costs[i - k - 1];
                if c < cost_distribute {
                    cost_distribute = c;
                    distribute_left = k as u8;
                    distribute_right = (i - k - 1) as u8;
                }
            }
            d[i] = if distribute_left != u8::MAX {
                Decision {
                    cost: cost_distribute,
                    kind: DISTRIBUTE,
                    left: distribute_left,
                    right: distribute_right,
                }
            } else {
                d[i - 1]
            };
        }
        // Costs are finite (leaf costs are, and every later cost is a minimum that includes a
        // finite one), so every split was set.
        packed[index as usize] = d.map(|d| pack(d.kind, d.left, d.right));
        done.push((d.map(|d| d.cost), num_primitives));
    }
    packed
}

/// The second pass: the eight-wide nodes from the root down (obvhs' `convert_to_cwbvh_impl`,
/// the same depth-first order of allocation), and the primitives in leaf order.
fn encode(bvh2: &Bvh2, decisions: &[[Packed; 7]]) -> (Vec<CwBvhNode>, Vec<u32>) {
    let mut nodes: Vec<CwBvhNode> = Vec::with_capacity(bvh2.primitive_indices.len() / 4 + 1);
    nodes.push(CwBvhNode::default());
    let mut primitive_indices = Vec::with_capacity(bvh2.primitive_indices.len());
    let directions: [Vec3A; 8] = std::array::from_fn(|s| {
        Vec3A::new(
            if s & 0b100 != 0 { -1.0 } else { 1.0 },
            if s & 0b010 != 0 { -1.0 } else { 1.0 },
            if s & 0b001 != 0 { -1.0 } else { 1.0 },
        )
    });
    // (eight-wide node, binary node), children pushed in reverse so the first is done first.
    let mut pending: Vec<(usize, usize)> = vec![(0, 0)];
    while let Some((index8, index2)) = pending.pop() {
        let mut node = nodes[index8];
        let aabb = bvh2.nodes[index2].aabb();
        let node_p = aabb.min;
        node.p = node_p.into();
        let e = ((aabb.max - aabb.min).max(Vec3A::splat(1e-20)) * DENOM)
            .log2()
            .ceil()
            .exp2();
        let rcp_e = 1.0 / e;
        let bits: UVec3 = UVec3::new(e.x.to_bits(), e.y.to_bits(), e.z.to_bits()) >> 23u32;
        node.e = [bits.x as u8, bits.y as u8, bits.z as u8];

        let mut children = [INVALID32; 8];
        let mut child_count = 0;
        get_children(bvh2, decisions, index2, &mut children, &mut child_count, 0);
        order_children(bvh2, &directions, index2, &mut children, child_count);

        node.imask = 0;
        node.primitive_base_idx = primitive_indices.len() as u32;
        node.child_base_idx = nodes.len() as u32;
        let mut num_internal_nodes = 0;
        let mut num_primitives = 0u32;
        for (i, &child) in children.iter().enumerate() {
            if child == INVALID32 {
                continue;
            }
            let child_aabb = bvh2.nodes[child as usize].aabb();
            let child_min = ((child_aabb.min - node_p) * rcp_e)
                .floor()
                .clamp(Vec3A::ZERO, Vec3A::splat(255.0));
            let child_max = ((child_aabb.max - node_p) * rcp_e)
                .ceil()
                .clamp(Vec3A::ZERO, Vec3A::splat(255.0));
            node.child_min_x[i] = child_min.x as u8;
            node.child_min_y[i] = child_min.y as u8;
            node.child_min_z[i] = child_min.z as u8;
            node.child_max_x[i] = child_max.x as u8;
            node.child_max_y[i] = child_max.y as u8;
            node.child_max_z[i] = child_max.z as u8;
            match kind(decisions[child as usize][0]) {
                LEAF => {
                    let count = count_primitives(bvh2, child as usize, &mut primitive_indices);
                    // The three highest bits are the count in unary.
                    node.child_meta[i] = num_primitives as u8
                        | match count {
                            1 => 0b0010_0000,
                            2 => 0b0110_0000,
                            3 => 0b1110_0000,
                            _ => panic!("a leaf of {count} primitives"),
                        };
                    num_primitives += count;
                }
                INTERNAL => {
                    node.imask |= 1u8 << i;
                    node.child_meta[i] = (24 + i as u8) | 0b0010_0000;
                    num_internal_nodes += 1;
                }
                _ => unreachable!("a child is a leaf or an internal node"),
            }
        }
        nodes.resize(nodes.len() + num_internal_nodes, CwBvhNode::default());
        nodes[index8] = node;
        let internal: Vec<(usize, usize)> = children
            .iter()
            .enumerate()
            .filter(|&(i, &c)| c != INVALID32 && node.imask & (1 << i) != 0)
            .enumerate()
            .map(|(offset, (_, &c))| (node.child_base_idx as usize + offset, c as usize))
            .collect();
        pending.extend(internal.into_iter().rev());
    }
    (nodes, primitive_indices)
}

/// The binary subtrees that become node `index`'s children when it is split into `i + 1`
/// (obvhs' `get_children`; the recursion is at most seven deep).
fn get_children(
    bvh2: &Bvh2,
    decisions: &[[Packed; 7]],
    index: usize,
    children: &mut [u32; 8],
    count: &mut usize,
    i: usize,
) {
    let node = &bvh2.nodes[index];
    if node.is_leaf() {
        children[*count] = index as u32;
        *count += 1;
        return;
    }
    let d = decisions[index][i];
    for (child, split) in [
        (node.first_index as usize, left(d)),
        (node.first_index as usize + 1, right(d)),
    ] {
        if kind(decisions[child][split]) == DISTRIBUTE {
            get_children(bvh2, decisions, child, children, count, split);
        } else {
            children[*count] = child as u32;
            *count += 1;
        }
    }
}

/// The primitives of a binary subtree, left to right, appended to `out`; their count.
fn count_primitives(bvh2: &Bvh2, index: usize, out: &mut Vec<u32>) -> u32 {
    let node = &bvh2.nodes[index];
    if node.is_leaf() {
        out.push(bvh2.primitive_indices[node.first_index as usize]);
        return node.prim_count;
    }
    count_primitives(bvh2, node.first_index as usize, out)
        + count_primitives(bvh2, node.first_index as usize + 1, out)
}

/// Children placed in the eight slots by their centroids' direction from the node's centre,
/// greedily (obvhs' `order_children`), so a ray's octant gives a near-to-far order.
fn order_children(
    bvh2: &Bvh2,
    directions: &[Vec3A; 8],
    index: usize,
    children: &mut [u32; 8],
    count: usize,
) {
    let p = bvh2.nodes[index].aabb().center();
    let mut cost = [[f32::MAX; 8]; 8];
    for (s, d) in directions.iter().enumerate() {
        for c in 0..count {
            let v = centre(bvh2.nodes[children[c] as usize].aabb()) - p;
            cost[c][s] = d.dot(v);
        }
    }
    let mut assignment = [usize::MAX; 8];
    let mut slot_filled = [false; 8];
    loop {
        let (mut min_cost, mut min_slot, mut min_index) = (f32::MAX, usize::MAX, usize::MAX);
        for c in 0..count {
            if assignment[c] == usize::MAX {
                for (s, &filled) in slot_filled.iter().enumerate() {
                    if !filled && cost[c][s] < min_cost {
                        min_cost = cost[c][s];
                        min_slot = s;
                        min_index = c;
                    }
                }
            }
        }
        if min_slot == usize::MAX {
            break;
        }
        slot_filled[min_slot] = true;
        assignment[min_index] = min_slot;
    }
    let original = std::mem::replace(children, [INVALID32; 8]);
    for c in 0..count {
        children[assignment[c]] = original[c];
    }
}

fn centre(aabb: &Aabb) -> Vec3A {
    aabb.center()
}

#[cfg(test)]
mod tests {
    use obvhs::BvhBuildParams;
    use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
    use obvhs::ploc::PlocBuilder;
    use obvhs::triangle::Triangle;

    use super::*;

    /// Triangles scattered in a box, with some long ones (several shapes of tree).
    fn triangles(n: usize, seed: u64) -> Vec<Triangle> {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        (0..n)
            .map(|k| {
                let c = Vec3A::new(next(), next(), next()) * 10.0;
                let size = if k % 17 == 0 { 3.0 } else { 0.05 };
                let mut corner = || c + Vec3A::new(next(), next(), next()) * size;
                Triangle {
                    v0: corner(),
                    v1: corner(),
                    v2: corner(),
                }
            })
            .collect()
    }

    #[test]
    fn the_collapse_is_obvhs_node_for_node() {
        for (n, seed) in [(1, 1), (2, 2), (5, 3), (100, 4), (3000, 5), (60_000, 6)] {
            let tris = triangles(n, seed);
            for params in [
                BvhBuildParams::very_fast_build(),
                BvhBuildParams::fastest_build(),
                BvhBuildParams::medium_build(),
            ] {
                let mut bvh = PlocBuilder::with_capacity(n).build(
                    params.ploc_search_distance,
                    &tris,
                    (0..n as u32).collect(),
                    params.sort_precision,
                    params.search_depth_threshold,
                );
                ReinsertionOptimizer::default().run(&mut bvh, params.reinsertion_batch_ratio, None);
                for max_prims in 1..=3 {
                    let ours = bvh2_to_cwbvh(&bvh, max_prims);
                    let theirs =
                        obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh(&bvh, max_prims, true, false);
                    assert_eq!(ours.primitive_indices, theirs.primitive_indices, "n = {n}");
                    assert_eq!(ours.nodes.len(), theirs.nodes.len(), "n = {n}");
                    assert!(ours.nodes == theirs.nodes, "n = {n}, {max_prims} a leaf");
                }
            }
        }
    }
}
