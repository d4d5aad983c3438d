//! Tubes round polylines: a rope drawn as a mesh. Each point of the line carries a ring of
//! [`SIDES`] vertices in the plane normal to the line's tangent there (the central difference,
//! one-sided at the ends); the rings' frames are parallel-transported along the line (each
//! ring's first direction is the previous one's, projected onto the new normal plane), so the
//! tube does not twist where the line bends. The ends are open.

use glam::{DVec3, Vec3};

/// Vertices per ring.
pub const SIDES: usize = 8;

/// The tube's triangles for a line of `points` points (counter-clockwise seen from outside).
pub fn indices(points: usize) -> Vec<[u32; 3]> {
    let mut out = Vec::with_capacity(2 * SIDES * points.saturating_sub(1));
    for i in 0..points.saturating_sub(1) {
        for k in 0..SIDES {
            let a = (i * SIDES + k) as u32;
            let b = (i * SIDES + (k + 1) % SIDES) as u32;
            let c = a + SIDES as u32;
            let d = b + SIDES as u32;
            out.push([a, b, d]);
            out.push([a, d, c]);
        }
    }
    out
}

/// The tube's vertices of radius `radius` round `points` (ring `i` is `SIDES` vertices from
/// `i * SIDES`).
pub fn vertices(points: &[DVec3], radius: f32) -> Vec<Vec3> {
    let n = points.len();
    let mut out = Vec::with_capacity(n * SIDES);
    let mut first: Option<DVec3> = None;
    for i in 0..n {
        let ahead = points[(i + 1).min(n - 1)];
        let behind = points[i.saturating_sub(1)];
        let tangent = (ahead - behind).normalize_or(DVec3::X);
        let u = match first {
            Some(u) => {
                (u - u.dot(tangent) * tangent).normalize_or(tangent.any_orthonormal_vector())
            }
            None => tangent.any_orthonormal_vector(),
        };
        first = Some(u);
        let w = tangent.cross(u);
        for k in 0..SIDES {
            let a = std::f64::consts::TAU * k as f64 / SIDES as f64;
            let offset = (a.cos() * u + a.sin() * w) * radius as f64;
            out.push((points[i] + offset).as_vec3());
        }
    }
    out
}
