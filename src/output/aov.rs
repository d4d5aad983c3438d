//! Debug outputs as pictures: a film's AOV layers turned into images a person can look at, to
//! write as PNGs beside the frame (`frame.normal.png`, `frame.cost.png`, ...). Normals map
//! `[−1, 1]` to `[0, 1]`; depth is bright near and dark far; albedo is shown as is; object ids
//! get distinct hashed colours; cost (BVH nodes and primitives tested per pixel) is a heat map
//! from black through red and yellow to white, scaled to the frame's maximum, which shows what
//! the acceleration structure does.

use glam::{Vec3, Vec4};

use crate::output::image::srgb_decode;
use crate::render::film::Film;

/// Inverse of the sRGB transfer: the linear value that the PNG writer encodes as `v`, so the
/// pictures below are designed in display values.
fn display(v: Vec3) -> Vec3 {
    let d = |c: f32| srgb_decode(c.clamp(0.0, 1.0));
    Vec3::new(d(v.x), d(v.y), d(v.z))
}

/// Black → red → yellow → white for `x ∈ [0, 1]`.
fn heat(x: f32) -> Vec3 {
    let x = x.clamp(0.0, 1.0) * 3.0;
    Vec3::new(
        x.min(1.0),
        (x - 1.0).clamp(0.0, 1.0),
        (x - 2.0).clamp(0.0, 1.0),
    )
}

/// A distinct colour for an object id (`< 0`: none, black).
fn id_colour(id: f32) -> Vec3 {
    if id < 0.0 {
        return Vec3::ZERO;
    }
    let mut h = (id as u32).wrapping_mul(0x9e37_79b9) ^ 0x5bd1_e995;
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    let c = |s: u32| 0.25 + 0.75 * ((h >> s) & 0xff) as f32 / 255.0;
    Vec3::new(c(0), c(8), c(16))
}

/// The named AOV layer of `film` as a displayable film (linear, to be written as PNG), or `None`
/// if the film has no such layer or it is not one of normal, depth, albedo, object, cost.
pub fn aov_picture(film: &Film, name: &str) -> Option<Film> {
    let layer = film.layer(name)?;
    let n = layer.channel_count();
    let values = |i: usize| layer.pixel(i);
    let count = (film.width() * film.height()) as usize;
    let max_of = |c: usize| {
        (0..count)
            .map(|i| values(i)[c])
            .filter(|v| v.is_finite() && *v < f32::MAX)
            .fold(0.0f32, f32::max)
    };
    let pixels: Vec<Vec4> = match (name, n) {
        ("normal", 3) => (0..count)
            .map(|i| {
                let v = values(i);
                display(Vec3::new(v[0], v[1], v[2]) * 0.5 + Vec3::splat(0.5)).extend(1.0)
            })
            .collect(),
        ("albedo", 3) => (0..count)
            .map(|i| Vec3::from_slice(values(i)).extend(1.0))
            .collect(),
        ("depth", 1) => {
            let far = max_of(0).max(f32::MIN_POSITIVE);
            (0..count)
                .map(|i| {
                    let d = values(i)[0];
                    let v = if d < f32::MAX { 1.0 - d / far } else { 0.0 };
                    display(Vec3::splat(v)).extend(1.0)
                })
                .collect()
        }
        ("object", 1) => (0..count)
            .map(|i| display(id_colour(values(i)[0])).extend(1.0))
            .collect(),
        ("cost", 1) => {
            let most = max_of(0).max(1.0);
            (0..count)
                .map(|i| display(heat(values(i)[0] / most)).extend(1.0))
                .collect()
        }
        _ => return None,
    };
    Film::from_pixels(film.width(), film.height(), pixels).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cost_heat_map_scales_to_the_maximum() {
        let mut film = Film::new(2, 1).unwrap();
        let layer = film.add_layer("cost", &["Y"]);
        layer.data.copy_from_slice(&[10.0, 40.0]);
        let pic = aov_picture(&film, "cost").unwrap();
        // The busiest pixel is white; a quarter of it is dark red.
        assert_eq!(pic.pixel(1, 0), Vec4::ONE);
        let p = pic.pixel(0, 0);
        assert!(p.x > 0.0 && p.y == 0.0 && p.z == 0.0);
        assert!(aov_picture(&film, "normal").is_none());
    }

    #[test]
    fn normals_and_ids_map_to_visible_colours() {
        let mut film = Film::new(1, 1).unwrap();
        film.add_layer("normal", &["X", "Y", "Z"])
            .data
            .copy_from_slice(&[0.0, 1.0, 0.0]);
        film.add_layer("object", &["id"])
            .data
            .copy_from_slice(&[-1.0]);
        let n = aov_picture(&film, "normal").unwrap().pixel(0, 0);
        assert!((n.y - 1.0).abs() < 1e-6 && n.x > 0.0 && n.x < 1.0);
        assert_eq!(
            aov_picture(&film, "object").unwrap().pixel(0, 0),
            Vec4::new(0.0, 0.0, 0.0, 1.0)
        );
        assert_ne!(id_colour(1.0), id_colour(2.0));
    }
}
