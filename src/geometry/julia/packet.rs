//! Packets: the distance estimate and the sphere tracer run on [`LANES`] rays at once;
//! [`Julia::hit_point`] is one busy lane of the same.
//!
//! One estimate is ten or so quaternion squarings, each waiting on the one before: a single ray
//! is bound by the latency of that chain (about 15 cycles a squaring), not by the arithmetic
//! units. Eight independent rays (neighbouring pixels, or their shadow rays) fill the units
//! instead: the iteration runs lane-wise on [`wide::f32x8`] (two SSE registers on baseline
//! x86-64, one AVX register where the build enables AVX; the same IEEE operations either way),
//! and so does the march (`march.rs`, lane masks in place of branches). A lane whose orbit has
//! escaped keeps its values (a blend under the lane mask) while the others iterate; the loop
//! stops when every lane has escaped or the iteration limit is reached. A lane whose march ends
//! takes the next ray.
//!
//! # The same bits in every lane, on every CPU
//!
//! Every lane performs the scalar estimate's operations in its order, without fused
//! multiply-adds: `z² + c` as `((r r − i i) − j j) − k k + c_r` and `(2 r) i + c_i`, `|z|²` as
//! `((r r + i i) + j j) + k k` (the squares computed once and shared by both, the same products),
//! `|z'|² ← |z'|² (4 |z|²)`. The end of the estimate ([`Julia::finish_estimate`]) runs lane-wise
//! in its order: the quotient and the square root (IEEE operations, the same in either form), the
//! level of the iteration limit as a power of two built from its bits, and the logarithm of
//! `ln.rs`, whose lanes equal its scalar form bit for bit. So a lane's estimate is the scalar
//! [`Julia::estimate`] to the bit, and a ray's hit, `t` and point, and its step count are the
//! same in whichever lane and packet it is traced, alone or not (tested: `tests/packet.rs`),
//! whatever the CPU.
//!
//! Nothing here allocates, locks or dispatches dynamically.

use glam::Vec3A;
use wide::{f32x8, i32x8};

use super::ln::ln8;

use super::Julia;
use super::march::{Chord, Marches};
use super::quat::{Q4, Q8};
use crate::geometry::intersect::Cost;
use crate::geometry::ray::Ray;

/// Rays per packet.
pub const LANES: usize = 8;

/// Where an idle lane evaluates: far outside every escape radius, so its orbit has escaped
/// before the first squaring.
pub(super) const IDLE: Q4 = Q4::new(1e15, 0.0, 0.0, 0.0);

/// One ray of a packet: `(ray, t_min, t_max)`, or `None` for an idle lane.
pub type Query = Option<(Ray, f32, f32)>;

impl Julia {
    /// The estimate at eight quaternions, lane for lane the scalar [`Julia::estimate`], for the
    /// lanes whose bit is set in `busy` (0 for the others).
    #[inline]
    pub(super) fn estimate_packet(&self, q: &[Q4; LANES], busy: u8) -> [f32; LANES] {
        let de = self.estimate8(Q8::gather(q));
        // Idle lanes (bit l of `busy` clear) read 0.
        let busy = f32x8::from(std::array::from_fn::<f32, LANES, _>(|l| {
            if busy >> l & 1 == 1 {
                f32::from_bits(u32::MAX)
            } else {
                0.0
            }
        }));
        (busy & de).to_array()
    }

    /// The estimate at eight quaternions, lane for lane the scalar [`Julia::estimate`].
    #[inline(always)]
    pub(super) fn estimate8(&self, mut z: Q8) -> f32x8 {
        let n_max = self.params.iterations;
        let c = self.c;
        let (cr, ci, cj, ck) = (
            f32x8::splat(c.r),
            f32x8::splat(c.i),
            f32x8::splat(c.j),
            f32x8::splat(c.k),
        );
        let escape2 = f32x8::splat(self.escape2);
        let (two, four, one) = (f32x8::splat(2.0), f32x8::splat(4.0), f32x8::splat(1.0));
        // The squares of the components, shared by |z|² and the next squaring (the same
        // products the scalar code computes twice).
        let (mut rr, mut ii, mut jj, mut kk) = (z.r * z.r, z.i * z.i, z.j * z.j, z.k * z.k);
        let mut m2 = rr + ii + jj + kk;
        let mut dz2 = one;
        let mut n = f32x8::splat(0.0);
        // Lanes still iterating: all ones where |z|² ≤ E² (false for NaN, as in the scalar test).
        let mut active = m2.simd_le(escape2);
        for _ in 0..n_max {
            if !active.any() {
                break;
            }
            dz2 = active.select(dz2 * (four * m2), dz2);
            // Escaped lanes go on squaring (their z is not read again): only |z|², |z'|² and n
            // are kept from the step at which each escaped.
            let r2 = two * z.r;
            z = Q8 {
                r: rr - ii - jj - kk + cr,
                i: r2 * z.i + ci,
                j: r2 * z.j + cj,
                k: r2 * z.k + ck,
            };
            (rr, ii, jj, kk) = (z.r * z.r, z.i * z.i, z.j * z.j, z.k * z.k);
            m2 = active.select(rr + ii + jj + kk, m2);
            n += active & one;
            active &= m2.simd_le(escape2);
        }
        // [`Julia::finish_estimate`] lane-wise, in its order: the quotient and the square root,
        // the level 2^(n − N) ln E² (a power of two built from its bits, 0 below f32's normal
        // range), the logarithm ([`ln8`], lane for lane the scalar [`ln`](super::ln::ln)).
        let root = (m2 / dz2).sqrt();
        let biased = (n - f32x8::splat(n_max as f32) + f32x8::splat(127.0)).round_int();
        let normal: f32x8 = wide::bytemuck::cast(biased.simd_gt(i32x8::splat(0)));
        let pow2: f32x8 = wide::bytemuck::cast(biased << 23);
        let level = normal.select(pow2, f32x8::splat(0.0)) * f32x8::splat(self.ln_escape2);
        let de = f32x8::splat(0.25) * root * (ln8(m2) - level);
        de.is_nan().select(f32x8::splat(0.0), de)
    }

    /// The nearest hit of each of `N` queries as `(t, object point)`, lane for lane what
    /// [`Julia::hit_point`] returns (module docs), adding each query's steps to its `cost`.
    ///
    /// The queries are marched [`LANES`] at a time; a lane whose march ends takes the next query
    /// not yet started, so that the lanes stay busy until the last few marches.
    pub fn hit_points_packet<const N: usize>(
        &self,
        queries: &[Query; N],
        costs: &mut [Cost; N],
    ) -> [Option<(f32, Vec3A)>; N] {
        self.march_packet::<N, false>(queries, costs)
    }

    /// Whether each of `N` queries is blocked: whether [`Julia::hit_points_packet`] would find a
    /// hit, without refining it (the march ends at its first bracket of the crossing, whose
    /// refined hit lies in the bracket; module docs of `march.rs`), adding each query's steps to
    /// its `cost`.
    pub fn occluded_packet<const N: usize>(
        &self,
        queries: &[Query; N],
        costs: &mut [Cost; N],
    ) -> [bool; N] {
        self.march_packet::<N, true>(queries, costs)
            .map(|h| h.is_some())
    }

    /// The marches of `N` queries, eight at a time; with `ANY_HIT` a march ends at the first
    /// bracket of a crossing, its hit the bracket's far end.
    #[inline(always)]
    fn march_packet<const N: usize, const ANY_HIT: bool>(
        &self,
        queries: &[Query; N],
        costs: &mut [Cost; N],
    ) -> [Option<(f32, Vec3A)>; N] {
        let mut out = [None; N];
        let mut pending = queries.iter().enumerate().filter_map(|(k, q)| {
            q.and_then(|(ray, t0, t1)| Some((k, Chord::new(self, &ray, t0, t1)?)))
        });
        let mut marches = Marches::idle(ANY_HIT);
        let mut query = [0usize; LANES];
        for (l, k) in query.iter_mut().enumerate() {
            let Some((next, chord)) = pending.next() else {
                break;
            };
            marches.start(self, l, chord);
            *k = next;
        }
        while marches.busy() {
            let de = self.estimate8(marches.points());
            let mut done = marches.advance(self, de);
            while done != 0 {
                let l = done.trailing_zeros() as usize;
                done &= done - 1;
                let (hit, steps) = marches.finish(l);
                out[query[l]] = hit;
                costs[query[l]].steps += steps;
                if let Some((next, chord)) = pending.next() {
                    marches.start(self, l, chord);
                    query[l] = next;
                }
            }
        }
        out
    }
}
