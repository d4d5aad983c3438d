//! Static colliders and the impact time inside a step.
//!
//! A [`Collider`] (infinite plane, sphere, oriented box, triangle mesh; all in world space)
//! answers the signed distance of a point and the outward unit normal at the nearest surface
//! point ([`Collider::distance`]). A dynamic body collides through its [`CollisionShape`]:
//! a sphere is its centre with its radius; **a box is its 8 vertices** (so a box edge can pass
//! through a sphere collider's top or a mesh's spike between two vertices: vertex contacts are
//! enough for boxes on planes, on boxes and on broad meshes, not for sharp features).
//!
//! [`first_impact`] finds, within a step of length `T` from a start pose to an end pose, the
//! first instant at which a feature reaches a collider. Within the step the centre moves on the
//! step's parabola `x₀ + v₀τ + ½āτ²` (exact: the translation of [`super::rigid`]) and the
//! orientation turns at the constant body rate from the start to the end orientation (slerp).
//! A sphere against a plane has a quadratic signed distance: its root is solved in closed form
//! (the numerically stable quadratic formula), so the impact time is exact to rounding.
//! Otherwise the signed distance is sampled at [`IMPACT_SAMPLES`] instants and the first sign
//! change is bisected to rounding; a graze that enters and leaves between two samples is missed.
//!
//! The mesh's closest-point query is a binary BVH over the triangles (median split) with
//! box-distance pruning; the closest point on a triangle is Ericson's ("Real-Time Collision
//! Detection", 2005, §5.1.5). A mesh's signed distance takes its sign from the nearest
//! triangle's face normal (counter-clockwise seen from outside), so it is right for closed and
//! for open, consistently oriented meshes (a terrain) away from sharp concave edges.

use glam::{DQuat, DVec3};
use thiserror::Error;

use crate::interp::quat::pow_short;

/// The number of instants at which [`first_impact`] samples a signed distance that is not a
/// quadratic (box vertices; spheres against spheres, boxes and meshes).
pub const IMPACT_SAMPLES: usize = 8;

/// Why a collider is invalid.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ColliderError {
    #[error("collider {index}: {what} must be finite")]
    NonFinite { index: usize, what: &'static str },
    #[error("collider {index}: the plane's normal has zero length")]
    ZeroNormal { index: usize },
    #[error("collider {index}: {what} must be positive, got {value}")]
    NonPositive {
        index: usize,
        what: &'static str,
        value: f64,
    },
    #[error("collider {index}: the mesh has no non-degenerate triangle")]
    EmptyMesh { index: usize },
}

/// A static collider, world space.
#[derive(Debug, Clone, PartialEq)]
pub enum Collider {
    /// The half-space below the plane through `point` with outward `normal` (unit) is solid.
    Plane { point: DVec3, normal: DVec3 },
    /// A solid ball.
    Sphere { centre: DVec3, radius: f64 },
    /// A solid box: `world = centre + rotation · local`, `|local| ≤ half_extents`.
    Box {
        centre: DVec3,
        rotation: DQuat,
        half_extents: DVec3,
    },
    /// A triangle mesh (see [`MeshCollider`]).
    Mesh(MeshCollider),
}

/// What a dynamic body collides with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CollisionShape {
    /// Centred at the centre of mass.
    Sphere { radius: f64 },
    /// Centred at the centre of mass, along the body's axes; collides by its 8 vertices.
    Box { half_extents: DVec3 },
}

impl CollisionShape {
    /// The radius of the smallest sphere about the centre of mass that holds the shape.
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            CollisionShape::Sphere { radius } => radius,
            CollisionShape::Box { half_extents } => half_extents.length(),
        }
    }

    /// The features in body space: `(point, radius)`; one for a sphere, 8 vertices for a box.
    pub(crate) fn features(&self) -> ([DVec3; 8], f64, usize) {
        match *self {
            CollisionShape::Sphere { radius } => ([DVec3::ZERO; 8], radius, 1),
            CollisionShape::Box { half_extents: h } => {
                let mut v = [DVec3::ZERO; 8];
                for (i, p) in v.iter_mut().enumerate() {
                    let s = |b: usize| if i & (1 << b) != 0 { 1.0 } else { -1.0 };
                    *p = DVec3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z);
                }
                (v, 0.0, 8)
            }
        }
    }
}

impl Collider {
    /// A plane through `point` with `normal` (any non-zero length; normalized).
    pub fn plane(point: DVec3, normal: DVec3) -> Result<Collider, ColliderError> {
        let c = Collider::Plane {
            point,
            normal: normal.normalize_or_zero(),
        };
        if !normal.is_finite() || !point.is_finite() {
            return Err(ColliderError::NonFinite {
                index: 0,
                what: "the plane",
            });
        }
        if normal.length_squared() == 0.0 {
            return Err(ColliderError::ZeroNormal { index: 0 });
        }
        Ok(c)
    }

    /// A mesh collider from world-space triangles (degenerate ones are dropped).
    pub fn mesh(triangles: &[[DVec3; 3]]) -> Result<Collider, ColliderError> {
        MeshCollider::new(triangles).map(Collider::Mesh)
    }

    /// Checks the sizes and finiteness; `index` names the collider in the error.
    pub fn validate(&self, index: usize) -> Result<(), ColliderError> {
        let finite = |what, ok: bool| {
            if ok {
                Ok(())
            } else {
                Err(ColliderError::NonFinite { index, what })
            }
        };
        let positive = |what, value: f64| {
            if value > 0.0 && value.is_finite() {
                Ok(())
            } else {
                Err(ColliderError::NonPositive { index, what, value })
            }
        };
        match self {
            Collider::Plane { point, normal } => {
                finite("the plane's point", point.is_finite())?;
                finite("the plane's normal", normal.is_finite())?;
                if (normal.length() - 1.0).abs() > 1e-9 {
                    return Err(ColliderError::ZeroNormal { index });
                }
                Ok(())
            }
            Collider::Sphere { centre, radius } => {
                finite("the sphere's centre", centre.is_finite())?;
                positive("the sphere's radius", *radius)
            }
            Collider::Box {
                centre,
                rotation,
                half_extents,
            } => {
                finite("the box's centre", centre.is_finite())?;
                finite("the box's rotation", rotation.is_finite())?;
                if (rotation.length() - 1.0).abs() > 1e-9 {
                    return Err(ColliderError::NonFinite {
                        index,
                        what: "the box's rotation (not unit)",
                    });
                }
                positive("the box's half extent x", half_extents.x)?;
                positive("the box's half extent y", half_extents.y)?;
                positive("the box's half extent z", half_extents.z)
            }
            Collider::Mesh(m) => {
                if m.triangles.is_empty() {
                    Err(ColliderError::EmptyMesh { index })
                } else {
                    Ok(())
                }
            }
        }
    }

    /// The signed distance of `p` to the surface (negative inside) and the outward unit normal
    /// at the nearest surface point (the direction that increases the distance).
    pub fn distance(&self, p: DVec3) -> (f64, DVec3) {
        match self {
            Collider::Plane { point, normal } => ((p - *point).dot(*normal), *normal),
            Collider::Sphere { centre, radius } => {
                let d = p - *centre;
                let len = d.length();
                let n = if len > 0.0 { d / len } else { DVec3::Y };
                (len - radius, n)
            }
            Collider::Box {
                centre,
                rotation,
                half_extents,
            } => {
                let local = rotation.inverse() * (p - *centre);
                let q = local.abs() - *half_extents;
                let sign = local.signum();
                if q.max_element() > 0.0 {
                    let outside = q.max(DVec3::ZERO);
                    let len = outside.length();
                    (len, *rotation * (outside * sign / len))
                } else {
                    // Inside: the nearest face.
                    let axis = if q.x >= q.y && q.x >= q.z {
                        0
                    } else if q.y >= q.z {
                        1
                    } else {
                        2
                    };
                    let mut n = DVec3::ZERO;
                    n[axis] = sign[axis];
                    (q[axis], *rotation * n)
                }
            }
            Collider::Mesh(m) => m.distance(p),
        }
    }
}

/// A triangle mesh collider with its BVH.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshCollider {
    triangles: Vec<[DVec3; 3]>,
    normals: Vec<DVec3>,
    nodes: Vec<Node>,
}

/// A BVH node: leaves hold `count` triangles from `first`; inner nodes have `count == 0` and
/// children `first` and `first + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    first: u32,
    count: u32,
}

const LEAF_SIZE: usize = 4;

impl MeshCollider {
    /// Builds the BVH; drops degenerate (zero-area) triangles.
    pub fn new(triangles: &[[DVec3; 3]]) -> Result<MeshCollider, ColliderError> {
        if triangles.iter().flatten().any(|v| !v.is_finite()) {
            return Err(ColliderError::NonFinite {
                index: 0,
                what: "a mesh vertex",
            });
        }
        let mut tris: Vec<[DVec3; 3]> = triangles
            .iter()
            .copied()
            .filter(|t| (t[1] - t[0]).cross(t[2] - t[0]).length_squared() > 0.0)
            .collect();
        if tris.is_empty() {
            return Err(ColliderError::EmptyMesh { index: 0 });
        }
        let mut nodes = Vec::with_capacity(2 * tris.len() / LEAF_SIZE + 2);
        nodes.push(Node {
            lo: DVec3::ZERO,
            hi: DVec3::ZERO,
            first: 0,
            count: 0,
        });
        build(&mut tris, 0, 0, &mut nodes);
        let normals = tris
            .iter()
            .map(|t| (t[1] - t[0]).cross(t[2] - t[0]).normalize())
            .collect();
        Ok(MeshCollider {
            triangles: tris,
            normals,
            nodes,
        })
    }

    /// The triangles (reordered by the BVH).
    pub fn triangles(&self) -> &[[DVec3; 3]] {
        &self.triangles
    }

    fn distance(&self, p: DVec3) -> (f64, DVec3) {
        let mut best = f64::INFINITY;
        let mut best_point = DVec3::ZERO;
        let mut best_tri = 0usize;
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = self.nodes[stack[top] as usize];
            let gap = (node.lo - p).max(p - node.hi).max(DVec3::ZERO);
            if gap.length_squared() >= best {
                continue;
            }
            if node.count > 0 {
                for k in node.first as usize..(node.first + node.count) as usize {
                    let c = closest_on_triangle(p, &self.triangles[k]);
                    let d = (p - c).length_squared();
                    if d < best {
                        best = d;
                        best_point = c;
                        best_tri = k;
                    }
                }
            } else if top + 2 <= stack.len() {
                stack[top] = node.first;
                stack[top + 1] = node.first + 1;
                top += 2;
            }
        }
        let face = self.normals[best_tri];
        let off = p - best_point;
        let len = off.length();
        let sign = if off.dot(face) < 0.0 { -1.0 } else { 1.0 };
        let n = if len > 0.0 { sign * off / len } else { face };
        (sign * len, n)
    }
}

/// Builds the subtree of `tris` (starting at triangle `first` overall) into `nodes[at]`.
fn build(tris: &mut [[DVec3; 3]], first: usize, at: usize, nodes: &mut Vec<Node>) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for t in tris.iter() {
        for v in t {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    if tris.len() <= LEAF_SIZE {
        nodes[at] = Node {
            lo,
            hi,
            first: first as u32,
            count: tris.len() as u32,
        };
        return;
    }
    let axis = (hi - lo).max_position();
    let mid = tris.len() / 2;
    let centroid = |t: &[DVec3; 3]| (t[0] + t[1] + t[2])[axis];
    tris.select_nth_unstable_by(mid, |a, b| centroid(a).total_cmp(&centroid(b)));
    let child = nodes.len();
    nodes[at] = Node {
        lo,
        hi,
        first: child as u32,
        count: 0,
    };
    let blank = nodes[at];
    nodes.push(blank);
    nodes.push(blank);
    let (left, right) = tris.split_at_mut(mid);
    build(left, first, child, nodes);
    build(right, first + mid, child + 1, nodes);
}

/// The point of triangle `t` nearest to `p` (Ericson, §5.1.5).
fn closest_on_triangle(p: DVec3, t: &[DVec3; 3]) -> DVec3 {
    let (a, b, c) = (t[0], t[1], t[2]);
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// The motion of a body over one (sub-)step, as [`first_impact`] sees it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sweep {
    pub x0: DVec3,
    pub v0: DVec3,
    pub a: DVec3,
    pub q0: DQuat,
    pub q1: DQuat,
    pub length: f64,
}

impl Sweep {
    pub fn pose(&self, tau: f64) -> (DVec3, DQuat) {
        let x = self.x0 + self.v0 * tau + self.a * (0.5 * tau * tau);
        let q = if tau == 0.0 {
            self.q0
        } else {
            self.q0 * pow_short(self.q0.inverse() * self.q1, tau / self.length)
        };
        (x, q)
    }
}

/// The smallest root in `[0, t]` of `d0 + b τ + ½ a τ²` crossing downwards, for `d0 > 0`.
fn quadratic_entry(d0: f64, b: f64, a: f64, t: f64) -> Option<f64> {
    // c2 τ² + b τ + d0 = 0 with c2 = a/2.
    let c2 = 0.5 * a;
    let root = if c2 == 0.0 {
        if b < 0.0 { Some(-d0 / b) } else { None }
    } else {
        let disc = b * b - 4.0 * c2 * d0;
        if disc < 0.0 {
            None
        } else {
            let s = disc.sqrt();
            // Stable: q = −(b + sign(b) s)/2, roots q/c2 and d0/q.
            let q = -0.5 * (b + if b >= 0.0 { s } else { -s });
            let (r1, r2) = (q / c2, if q != 0.0 { d0 / q } else { f64::INFINITY });
            let (lo, hi) = if r1 <= r2 { (r1, r2) } else { (r2, r1) };
            if lo >= 0.0 {
                Some(lo)
            } else if hi >= 0.0 {
                Some(hi)
            } else {
                None
            }
        }
    };
    root.filter(|&r| r <= t)
}

/// The first impact within the sweep: the earliest `τ ∈ [0, T]` at which a feature not already
/// resting on a collider reaches it. A feature within `slop` of a collider at the start counts
/// as resting (handled at the step's end) unless it approaches faster than `rest_speed`, in
/// which case the impact is at `τ = 0`.
pub(crate) fn first_impact(
    shape: &CollisionShape,
    colliders: &[Collider],
    sweep: &Sweep,
    omega0: DVec3,
    slop: f64,
    rest_speed: f64,
    search: &mut Vec<u8>,
) -> Option<f64> {
    let (features, radius, count) = shape.features();
    let mut best = f64::INFINITY;
    // Start: resting or fast-approaching features; and which pairs to search (one bit per
    // feature and collider, in the caller's buffer, so that a step allocates nothing).
    search.clear();
    search.resize(colliders.len(), 0);
    let mut any = false;
    for (c, col) in colliders.iter().enumerate() {
        for f in 0..count {
            let r = sweep.q0 * features[f];
            let (d, n) = col.distance(sweep.x0 + r);
            let d = d - radius;
            if d <= slop {
                let vn = (sweep.v0 + omega0.cross(r)).dot(n);
                if vn < -rest_speed {
                    return Some(0.0);
                }
            } else {
                search[c] |= 1 << f;
                any = true;
            }
        }
    }
    if !any {
        return None;
    }
    // Spheres against planes: in closed form.
    let mut sampled = false;
    for (c, col) in colliders.iter().enumerate() {
        for f in 0..count {
            if search[c] & (1 << f) == 0 {
                continue;
            }
            match (shape, col) {
                (CollisionShape::Sphere { .. }, Collider::Plane { normal, .. }) => {
                    let (d0, _) = col.distance(sweep.x0);
                    if let Some(r) = quadratic_entry(
                        d0 - radius,
                        sweep.v0.dot(*normal),
                        sweep.a.dot(*normal),
                        sweep.length,
                    ) {
                        best = best.min(r);
                    }
                    search[c] &= !(1 << f);
                }
                _ => sampled = true,
            }
        }
    }
    if sampled {
        let min_d = |tau: f64| -> f64 {
            let (x, q) = sweep.pose(tau);
            let mut m = f64::INFINITY;
            for (c, col) in colliders.iter().enumerate() {
                for f in 0..count {
                    if search[c] & (1 << f) != 0 {
                        m = m.min(col.distance(x + q * features[f]).0 - radius);
                    }
                }
            }
            m
        };
        let mut prev = 0.0;
        for k in 1..=IMPACT_SAMPLES {
            let tau = sweep.length * k as f64 / IMPACT_SAMPLES as f64;
            if tau >= best {
                break;
            }
            if min_d(tau) < 0.0 {
                // Bisect [prev, tau]: min_d(prev) ≥ 0 > min_d(tau).
                let (mut lo, mut hi) = (prev, tau);
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    if min_d(mid) < 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                best = best.min(lo);
                break;
            }
            prev = tau;
        }
    }
    (best <= sweep.length).then_some(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        let p = Collider::plane(DVec3::Y, DVec3::new(0.0, 2.0, 0.0)).unwrap();
        assert_eq!(p.distance(DVec3::new(3.0, 4.0, 1.0)), (3.0, DVec3::Y));
        let s = Collider::Sphere {
            centre: DVec3::ZERO,
            radius: 1.0,
        };
        assert_eq!(s.distance(DVec3::new(0.0, 0.0, 3.0)), (2.0, DVec3::Z));
        let b = Collider::Box {
            centre: DVec3::ZERO,
            rotation: DQuat::from_rotation_y(0.5),
            half_extents: DVec3::new(1.0, 2.0, 3.0),
        };
        let (d, n) = b.distance(DVec3::new(0.0, 5.0, 0.0));
        assert!((d - 3.0).abs() < 1e-15 && (n - DVec3::Y).length() < 1e-15);
        let (d, n) = b.distance(DVec3::new(0.0, 1.5, 0.0));
        assert!((d + 0.5).abs() < 1e-15 && (n - DVec3::Y).length() < 1e-15);
    }

    #[test]
    fn mesh_distance_matches_the_plane_and_the_box() {
        // A floor of 2 x 20 x 20 triangles at y = 0, facing up.
        let mut tris = Vec::new();
        for i in -10..10 {
            for j in -10..10 {
                let (x, z) = (i as f64, j as f64);
                let a = DVec3::new(x, 0.0, z);
                let b = DVec3::new(x + 1.0, 0.0, z);
                let c = DVec3::new(x + 1.0, 0.0, z + 1.0);
                let d = DVec3::new(x, 0.0, z + 1.0);
                tris.push([a, c, b]);
                tris.push([a, d, c]);
            }
        }
        let m = Collider::mesh(&tris).unwrap();
        for p in [
            DVec3::new(0.3, 2.0, -4.7),
            DVec3::new(5.5, -0.25, 3.1),
            DVec3::new(-9.9, 0.01, 9.9),
        ] {
            let (d, n) = m.distance(p);
            assert!((d - p.y).abs() < 1e-14, "{p} {d}");
            assert!((n - DVec3::Y).length() < 1e-14);
        }
        assert!(matches!(
            Collider::mesh(&[[DVec3::ZERO; 3]]),
            Err(ColliderError::EmptyMesh { .. })
        ));
    }

    #[test]
    fn quadratic_entry_is_the_first_downward_crossing() {
        // d = 1 − ½ 9.81 τ²: reaches 0 at √(2/9.81).
        let r = quadratic_entry(1.0, 0.0, -9.81, 1.0).unwrap();
        assert!((r - (2.0f64 / 9.81).sqrt()).abs() < 1e-15);
        assert_eq!(quadratic_entry(1.0, 0.0, -9.81, 0.1), None);
        // Rising and falling back: d = 0.1 + 2τ − 4.905τ².
        let r = quadratic_entry(0.1, 2.0, -9.81, 1.0).unwrap();
        assert!((0.1 + 2.0 * r - 4.905 * r * r).abs() < 1e-15);
        assert!(r > 0.0);
        assert_eq!(quadratic_entry(0.1, 1.0, 0.0, 10.0), None);
    }
}
