//! Turntables: a scene file written for one model, framed automatically, lit as in a studio,
//! turning once about the vertical axis (the scene behind `inbetween turntable`).
//!
//! The scene is produced as TOML text ([`turntable_scene`]) and loaded like any scene file, so
//! what the command renders is exactly what `inbetween turntable --save-scene` writes for
//! the user to edit. Its parts:
//!
//! - **Placement.** The model is scaled uniformly so that the cylinder it sweeps as it turns
//!   (radius: the largest distance of a vertex from the vertical axis through the centre of
//!   its bounds; height: its bounds' height) has a bounding sphere of radius 1, centred on the
//!   axis and standing on the ground `y = 0`. An empty `turntable` object turns about `+Y`, the
//!   model rides on it.
//! - **Turning.** `angle_deg = 360 * (frame - first) / frames`: frame `first + frames` would
//!   repeat frame `first`, so the sequence loops without a repeated frame.
//! - **Framing** ([`frame_model`]). The camera looks at the swept cylinder from `elevation_deg`
//!   above the horizontal; its distance is the smallest at which every point of the cylinder is
//!   inside [`FILL`] of the half-width and half-height of the picture, and its aim is moved up
//!   or down until the cylinder's top and bottom are equally far from the picture's edges. So
//!   the model fills the view at every frame and never leaves it, whatever its orientation.
//! - **Lighting.** Three lights fixed with the camera, as in a studio: a warm key (a sphere
//!   light, for soft shadows) up and to the left, a cool fill to the right, a rim light behind
//!   and above that outlines the silhouette. Their intensities are set as irradiance at the
//!   model (key 2.4, fill 0.6, rim 1.5, times the inverse-square distance), so a model of any
//!   size is lit the same. A ground plane catches the key's shadow; the light falls off with
//!   distance, so the ground fades into the background towards the horizon.

use glam::{DVec3, Vec3A};
use thiserror::Error;

use crate::geometry::mesh::Mesh;

/// How much of the picture's half-width and half-height the swept model may fill.
pub const FILL: f64 = 0.85;

/// The choices a user makes about a turntable; everything else follows from the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Turntable {
    /// Frames in one revolution.
    pub frames: u64,
    pub fps: f64,
    pub resolution: (u32, u32),
    pub samples: u32,
    /// Camera height as an angle above the horizontal, degrees, in `[0, 90)`.
    pub elevation_deg: f64,
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
    /// Linear RGB of the background.
    pub background: [f64; 3],
    /// Linear RGB albedo of the model.
    pub color: [f64; 3],
    /// Shade with interpolated vertex normals.
    pub smooth: bool,
}

impl Default for Turntable {
    fn default() -> Self {
        Self {
            frames: 120,
            fps: 30.0,
            resolution: (1280, 720),
            samples: 16,
            elevation_deg: 20.0,
            fov_deg: 30.0,
            background: [0.045, 0.047, 0.055],
            color: [0.78, 0.74, 0.68],
            smooth: true,
        }
    }
}

/// A bad turntable setting.
#[derive(Debug, Error, PartialEq)]
pub enum TurntableError {
    #[error("the elevation must be at least 0 and below 90 degrees, found {0}")]
    Elevation(f64),
    #[error("the field of view must be between 0 and 180 degrees, found {0}")]
    FieldOfView(f64),
    #[error("a turntable needs at least 2 frames, found {0}")]
    Frames(u64),
    #[error("the frame rate must be positive and finite, found {0}")]
    Fps(f64),
    #[error("{what} must be three finite numbers, each at least 0, found {value:?}")]
    Colour { what: &'static str, value: [f64; 3] },
    #[error("the model has no extent (all its vertices are on one vertical line)")]
    Degenerate,
}

/// How many horizontal slices [`ModelBounds::profile`] has.
pub const PROFILE_SLICES: usize = 32;

/// What framing needs to know of a model: its bounds and how far it reaches from the vertical
/// axis through their centre, slice by slice (the profile of the solid it sweeps as it turns).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelBounds {
    pub min: DVec3,
    pub max: DVec3,
    /// The largest distance of a vertex from the vertical line through the bounds' centre.
    pub radius: f64,
    /// [`PROFILE_SLICES`] equal slices of the height, bottom to top: the largest distance from
    /// the axis of any triangle that reaches into the slice (a triangle's distance is its
    /// farthest vertex's, which bounds every point of it).
    pub profile: Vec<f64>,
}

impl ModelBounds {
    /// The bounds of triangles; `None` when there are none or a vertex is not finite.
    pub fn of_triangles(triangles: &[[DVec3; 3]]) -> Option<Self> {
        let mut min = DVec3::splat(f64::INFINITY);
        let mut max = DVec3::splat(f64::NEG_INFINITY);
        for p in triangles.iter().flatten() {
            if !p.is_finite() {
                return None;
            }
            min = min.min(*p);
            max = max.max(*p);
        }
        if !(min.x <= max.x) {
            return None;
        }
        let c = (min + max) / 2.0;
        let reach = |p: &DVec3| ((p.x - c.x).powi(2) + (p.z - c.z).powi(2)).sqrt();
        let height = max.y - min.y;
        let slice = |y: f64| {
            if height > 0.0 {
                (((y - min.y) / height * PROFILE_SLICES as f64) as usize).min(PROFILE_SLICES - 1)
            } else {
                0
            }
        };
        let mut profile = vec![0.0f64; PROFILE_SLICES];
        let mut radius = 0.0f64;
        for t in triangles {
            let r = t.iter().map(reach).fold(0.0, f64::max);
            radius = radius.max(r);
            let low = slice(t.iter().map(|p| p.y).fold(f64::INFINITY, f64::min));
            let high = slice(t.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max));
            for s in &mut profile[low..=high] {
                *s = s.max(r);
            }
        }
        Some(Self {
            min,
            max,
            radius,
            profile,
        })
    }

    /// The bounds of a mesh's triangles.
    pub fn of_mesh(mesh: &Mesh) -> Option<Self> {
        let to = |v: &Vec3A| DVec3::new(v.x as f64, v.y as f64, v.z as f64);
        let tris: Vec<[DVec3; 3]> = mesh
            .triangles()
            .iter()
            .map(|t| [to(&t[0]), to(&t[1]), to(&t[2])])
            .collect();
        Self::of_triangles(&tris)
    }

    /// The height of the bounds.
    pub fn height(&self) -> f64 {
        self.max.y - self.min.y
    }

    /// The radius of the sphere round the swept cylinder (radius [`Self::radius`], height
    /// [`Self::height`]), centred on its axis half-way up.
    pub fn swept_radius(&self) -> f64 {
        (self.radius.powi(2) + (self.height() / 2.0).powi(2)).sqrt()
    }
}

/// Where the camera of a turntable stands and what it looks at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Framing {
    pub position: DVec3,
    pub look_at: DVec3,
}

/// Frames the cylinder of `radius` and `height` standing on `y = 0` round the `y` axis, seen
/// from `elevation_deg` above the horizontal on the `+z` side through a vertical field of view
/// `fov_deg` and a picture of `aspect` (width / height): every point of the cylinder ends inside
/// [`FILL`] of the half-sizes of the picture, touching it in the limiting direction, with equal
/// margins above and below. Preconditions: positive sizes, `0 <= elevation_deg < 90`.
pub fn frame_cylinder(
    radius: f64,
    height: f64,
    elevation_deg: f64,
    fov_deg: f64,
    aspect: f64,
) -> Framing {
    frame_profile(&[radius], height, elevation_deg, fov_deg, aspect)
}

/// [`frame_cylinder`] for a solid of revolution of `height` made of equal slices, bottom to
/// top, each a cylinder of its `profile` radius: the slices' rims are what must fit.
pub fn frame_profile(
    profile: &[f64],
    height: f64,
    elevation_deg: f64,
    fov_deg: f64,
    aspect: f64,
) -> Framing {
    let dir = {
        let e = elevation_deg.to_radians();
        DVec3::new(0.0, e.sin(), e.cos())
    };
    let tan_y = (fov_deg.to_radians() / 2.0).tan();
    let tan_x = tan_y * aspect;
    let n = profile.len().max(1) as f64;
    let points: Vec<DVec3> = profile
        .iter()
        .enumerate()
        .flat_map(|(k, &r)| {
            (0..144).map(move |i| {
                let a = std::f64::consts::TAU * (i % 72) as f64 / 72.0;
                let y = height * (k as f64 + if i < 72 { 0.0 } else { 1.0 }) / n;
                DVec3::new(r * a.cos(), y, r * a.sin())
            })
        })
        .collect();
    let radius = profile.iter().copied().fold(0.0, f64::max);
    let bound = (radius * radius + height * height / 4.0).sqrt();
    // The extent on the picture, as fractions of the half-sizes: the largest, and the
    // vertical range.
    let extent = |target: DVec3, distance: f64| {
        let position = target + dir * distance;
        let forward = -dir;
        let right = forward.cross(DVec3::Y).normalize();
        let up = right.cross(forward);
        let mut largest = 0.0f64;
        let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in &points {
            let v = *p - position;
            let z = v.dot(forward);
            if z <= 0.0 {
                return (f64::INFINITY, 0.0, 0.0);
            }
            let x = v.dot(right) / (z * tan_x);
            let y = v.dot(up) / (z * tan_y);
            largest = largest.max(x.abs()).max(y.abs());
            low = low.min(y);
            high = high.max(y);
        }
        (largest, low, high)
    };
    let mut target = DVec3::new(0.0, height / 2.0, 0.0);
    let mut distance = bound;
    for _ in 0..8 {
        // The extent shrinks as the camera backs away: bisect for the distance that fills.
        let (mut near, mut far) = (0.0, 1e6 * bound.max(1e-300));
        for _ in 0..100 {
            let mid = 0.5 * (near + far);
            if extent(target, mid).0 > FILL {
                near = mid;
            } else {
                far = mid;
            }
        }
        distance = far;
        // Centre the cylinder vertically: move the aim by the world height of the offset.
        let (_, low, high) = extent(target, distance);
        let offset = 0.5 * (low + high) * tan_y * distance;
        if offset.abs() < 1e-9 * bound {
            break;
        }
        target.y += offset / dir.z.max(1e-6);
    }
    Framing {
        position: target + dir * distance,
        look_at: target,
    }
}

fn check_colour(what: &'static str, value: [f64; 3]) -> Result<(), TurntableError> {
    if value.iter().all(|c| c.is_finite() && *c >= 0.0) {
        Ok(())
    } else {
        Err(TurntableError::Colour { what, value })
    }
}

/// The turntable scene of the model at `model_path` (as the scene file will name it: relative
/// to the scene's folder, or absolute), with the model's `bounds` in its own units.
pub fn turntable_scene(
    model_path: &str,
    bounds: &ModelBounds,
    t: &Turntable,
) -> Result<String, TurntableError> {
    if !(t.elevation_deg >= 0.0 && t.elevation_deg < 90.0) {
        return Err(TurntableError::Elevation(t.elevation_deg));
    }
    if !(t.fov_deg > 0.0 && t.fov_deg < 180.0) {
        return Err(TurntableError::FieldOfView(t.fov_deg));
    }
    if t.frames < 2 {
        return Err(TurntableError::Frames(t.frames));
    }
    if !(t.fps > 0.0 && t.fps.is_finite()) {
        return Err(TurntableError::Fps(t.fps));
    }
    check_colour("the background", t.background)?;
    check_colour("the model's colour", t.color)?;
    let swept = bounds.swept_radius();
    if !(bounds.radius > 0.0 && swept > 0.0 && swept.is_finite()) {
        return Err(TurntableError::Degenerate);
    }
    let scale = 1.0 / swept;
    let height = bounds.height() * scale;
    let center = (bounds.min + bounds.max) / 2.0;
    let translate = DVec3::new(-center.x, -bounds.min.y, -center.z) * scale;
    let (w, h) = t.resolution;
    let profile: Vec<f64> = bounds.profile.iter().map(|r| r * scale).collect();
    let framing = frame_profile(
        &profile,
        height,
        t.elevation_deg,
        t.fov_deg,
        w as f64 / h as f64,
    );
    let target = framing.look_at;

    // Lights about the model, in the camera's frame: right is +x, the camera is on +z.
    let light = |dir: DVec3, distance: f64, irradiance: f64| {
        let p = target + dir.normalize() * distance;
        (p, irradiance * distance * distance)
    };
    // The fill stands near the camera, so its shadow hides behind the model; the rim is high
    // behind, so its shadow is short.
    let (key, key_i) = light(DVec3::new(-1.0, 1.25, 1.0), 4.0, 2.4);
    let (fill, fill_i) = light(DVec3::new(0.6, 0.25, 1.0), 6.0, 0.6);
    let (rim, rim_i) = light(DVec3::new(0.25, 2.2, -1.0), 5.0, 1.5);

    let v = |p: DVec3| format!("[{}, {}, {}]", num(p.x), num(p.y), num(p.z));
    let rgb =
        |c: [f64; 3], k: f64| format!("[{}, {}, {}]", num(c[0] * k), num(c[1] * k), num(c[2] * k));
    let last = t.frames - 1;
    let exact = format!(
        "[{}, {}, {}]",
        full(translate.x),
        full(translate.y),
        full(translate.z)
    );
    let path = toml::Value::String(model_path.to_owned()).to_string();
    Ok(format!(
        r#"# A turntable of {path}, written by `inbetween turntable`.
# The model is scaled by {scale_text} so the cylinder it sweeps has a bounding sphere of radius 1,
# and stands on the ground at y = 0; it turns once about +Y over frames 0-{last}.

[render]
resolution = [{w}, {h}]
fps = {fps}
frames = [0, {last}]
samples = {samples}
max_depth = 4
seed = 0
background = {background}
ambient = {ambient}

[camera]
position = {camera}
look_at = {target}
fov_deg = {fov}

# Key: warm, up and to the left; a sphere light, for soft shadows.
[[lights]]
kind = "sphere"
position = {key}
radius = 0.3
intensity = {key_i}

# Fill: cool, low on the right, near the camera.
[[lights]]
kind = "point"
position = {fill}
intensity = {fill_i}

# Rim: high behind, outlining the silhouette; a sphere light, for a soft short shadow.
[[lights]]
kind = "sphere"
position = {rim}
radius = 0.5
intensity = {rim_i}

[materials.model]
albedo = {color}
specular = 0.25
shininess = 40.0

[materials.ground]
albedo = [0.5, 0.5, 0.52]

[[objects]]
name = "ground"
shape = {{ plane = {{ normal = [0.0, 1.0, 0.0], offset = 0.0 }} }}
material = "ground"

# Frame 0 + {frames} would be frame 0 again: one revolution, no repeated frame.
[[objects]]
name = "turntable"
rotate = {{ axis_deg = [0.0, 1.0, 0.0], angle_deg = "360 * frame / {frames}" }}

[[objects]]
name = "model"
parent = "turntable"
shape = {{ mesh = {{ path = {path}, smooth = {smooth} }} }}
material = "model"
translate = {translate}
scale = {scale}
"#,
        fps = num(t.fps),
        samples = t.samples,
        frames = t.frames,
        background = rgb(t.background, 1.0),
        ambient = rgb([0.02, 0.02, 0.025], 1.0),
        camera = v(framing.position),
        target = v(target),
        fov = num(t.fov_deg),
        key = v(key),
        key_i = rgb([1.0, 0.95, 0.88], key_i),
        fill = v(fill),
        fill_i = rgb([0.85, 0.92, 1.0], fill_i),
        rim = v(rim),
        rim_i = rgb([1.0, 1.0, 1.0], rim_i),
        color = rgb(t.color, 1.0),
        smooth = t.smooth,
        translate = exact,
        scale = full(scale),
        scale_text = num(scale),
    ))
}

/// A number for the scene file: at most 6 decimals, trailing zeros dropped, always with a
/// decimal point (TOML reads `1` as an integer).
fn num(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0');
    let s = if s.ends_with('.') {
        format!("{s}0")
    } else {
        s.to_owned()
    };
    if s == "-0.0" { "0.0".to_owned() } else { s }
}

/// A number exactly (the shortest text that reads back as the same f64), always with a
/// decimal point or exponent: for the model's own units, which may be of any size.
fn full(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        format!("{s}.0")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    fn project(f: &Framing, fov_deg: f64, aspect: f64, p: DVec3) -> (f64, f64) {
        let forward = (f.look_at - f.position).normalize();
        let right = forward.cross(DVec3::Y).normalize();
        let up = right.cross(forward);
        let v = p - f.position;
        let z = v.dot(forward);
        let tan_y = (fov_deg.to_radians() / 2.0).tan();
        (v.dot(right) / (z * tan_y * aspect), v.dot(up) / (z * tan_y))
    }

    #[test]
    fn the_swept_cylinder_fills_the_picture_with_equal_margins_above_and_below() {
        for (radius, height, elevation, aspect) in [
            (0.5, 1.6, 20.0, 16.0 / 9.0), // tall: the height limits
            (1.0, 0.1, 20.0, 16.0 / 9.0), // flat: the width limits
            (0.8, 1.0, 0.0, 1.0),
            (0.3, 0.9, 60.0, 4.0 / 3.0),
        ] {
            let f = frame_cylinder(radius, height, elevation, 30.0, aspect);
            let (mut largest, mut low, mut high) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
            for i in 0..720 {
                let a = std::f64::consts::TAU * (i % 360) as f64 / 360.0;
                let y = if i < 360 { 0.0 } else { height };
                let (x, yy) = project(
                    &f,
                    30.0,
                    aspect,
                    DVec3::new(radius * a.cos(), y, radius * a.sin()),
                );
                largest = largest.max(x.abs()).max(yy.abs());
                low = low.min(yy);
                high = high.max(yy);
            }
            let what = format!("r {radius} h {height} e {elevation}");
            assert!((largest - FILL).abs() < 2e-3, "{what}: fills {largest}");
            assert!(
                (low + high).abs() < 2e-3,
                "{what}: {low}..{high} not centred"
            );
            let e = (f.position - f.look_at).normalize();
            assert!((e.y.asin().to_degrees() - elevation).abs() < 1e-9, "{what}");
        }
    }

    #[test]
    fn a_narrow_top_is_framed_by_the_profile_not_by_the_widest_slice() {
        // A cone-like solid: wide at the bottom, a spike at the top.
        let cone: Vec<f64> = (0..8).map(|k| 1.0 - k as f64 / 8.0).collect();
        let by_profile = frame_profile(&cone, 2.0, 20.0, 30.0, 16.0 / 9.0);
        let by_cylinder = frame_cylinder(1.0, 2.0, 20.0, 30.0, 16.0 / 9.0);
        let d = |f: &Framing| (f.position - f.look_at).length();
        assert!(
            d(&by_profile) < 0.97 * d(&by_cylinder),
            "{} vs {}",
            d(&by_profile),
            d(&by_cylinder)
        );
    }

    #[test]
    fn bounds_measure_the_reach_from_the_vertical_axis() {
        let pts = [
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(3.0, 2.0, 1.0),
            DVec3::new(2.0, 5.0, 3.0),
        ];
        // Two triangles: a low one whose far vertex (3, 2, 1) reaches sqrt(2), and a high thin
        // one near the axis.
        let b = ModelBounds::of_triangles(&[
            [pts[0], pts[1], DVec3::new(2.0, 0.0, 2.0)],
            [DVec3::new(2.0, 4.9, 2.0), pts[2], DVec3::new(2.0, 5.0, 2.0)],
        ])
        .unwrap();
        assert_eq!(b.min, DVec3::new(1.0, 0.0, 1.0));
        assert_eq!(b.max, DVec3::new(3.0, 5.0, 3.0));
        // Centre (2, ., 2): (1, 0, 1) and (3, 2, 1) are sqrt(2) away, (2, 5, 3) is 1.
        assert!((b.radius - 2f64.sqrt()).abs() < 1e-12);
        // The profile: the low triangle spans y 0..2 (slices 0..=12 of 32 over 5 units), the
        // high one 4.9..5 (the last slice); in between nothing.
        assert_eq!(b.profile.len(), PROFILE_SLICES);
        assert!((b.profile[0] - 2f64.sqrt()).abs() < 1e-12);
        assert!((b.profile[12] - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(b.profile[13], 0.0);
        assert_eq!(b.profile[31], 1.0);
        assert!(ModelBounds::of_triangles(&[]).is_none());
        assert!(ModelBounds::of_triangles(&[[DVec3::NAN; 3]]).is_none());
    }

    #[test]
    fn the_scene_loads_turns_once_and_never_repeats_a_frame() {
        let dir = std::env::temp_dir().join(format!("inbetween-turntable-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("m.obj"),
            "v 10 0 10\nv 12 0 10\nv 10 4 10\nv 10 0 11\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n",
        )
        .unwrap();
        let mesh = Mesh::from_obj(&dir.join("m.obj"), false).unwrap();
        let bounds = ModelBounds::of_mesh(&mesh).unwrap();
        let t = Turntable {
            frames: 8,
            ..Turntable::default()
        };
        let text = turntable_scene("m.obj", &bounds, &t).unwrap();
        let scene = Scene::from_text(&text, &dir.join("t.toml")).unwrap();
        assert_eq!(scene.settings().frames.all(), (0..8).collect::<Vec<u64>>());
        let poses: Vec<_> = (0..9).map(|f| scene.poses(f).unwrap()).collect();
        let model = |f: usize| {
            let p = poses[f].iter().find(|p| p.name == "model").unwrap();
            p.world_from_object.translation
        };
        // The model's origin circles the axis; 8 frames are 45 degrees apart and frame 8
        // (one past the range) is frame 0 again.
        for f in 0..8 {
            assert!(model(f).distance(model(f + 1)) > 1e-3, "frame {f} repeats");
        }
        assert!(model(8).distance(model(0)) < 1e-9);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_settings_are_errors() {
        let b = ModelBounds::of_triangles(&[[DVec3::ZERO, DVec3::X, DVec3::ONE]]).unwrap();
        let bad = [
            Turntable {
                elevation_deg: 90.0,
                ..Default::default()
            },
            Turntable {
                elevation_deg: -1.0,
                ..Default::default()
            },
            Turntable {
                frames: 1,
                ..Default::default()
            },
            Turntable {
                fps: f64::NAN,
                ..Default::default()
            },
            Turntable {
                background: [0.0, -1.0, 0.0],
                ..Default::default()
            },
        ];
        for t in bad {
            assert!(turntable_scene("m.obj", &b, &t).is_err(), "{t:?}");
        }
        let line = ModelBounds::of_triangles(&[[DVec3::ZERO, DVec3::Y, DVec3::Y * 2.0]]).unwrap();
        assert_eq!(
            turntable_scene("m.obj", &line, &Turntable::default()),
            Err(TurntableError::Degenerate)
        );
    }
}
