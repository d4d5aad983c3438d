//! Motion blur's part of `Scene::at`: what moves while the shutter is open, as
//! [`Motion`]s fitted to sub-frame samples of the scene (ARCHITECTURE.md: the ray tracer,
//! motion blur).
//!
//! The shutter interval `[t, t + shutter / fps]` is sampled at dyadic fractions `u = j / 2^L`:
//! each sample places the whole hierarchy (`place_all`, so parents, aims, bodies' baked states
//! and IK chains come through exactly as at a frame) and the camera. An instance or camera whose
//! placement is the same at `u = 0, ¼, ½, ¾, 1` holds still and gets no motion (it costs the
//! renderer nothing). A moving one gets keys at level `L` (from [`MIN_LEVEL`], two segments, to
//! [`MAX_LEVEL`]), fitted against the samples halfway between them ([`Motion::fit`]), and the
//! first level whose error at those middles is at most [`TOLERANCE`] times the instance's size
//! is kept; the samples of one level are the next level's keys, so nothing is evaluated twice.
//!
//! Held at the frame's time (not blurred): lights, materials, the background and ambient
//! light, the camera's projection and lens, Julia sets' parameters, particles and cloth (their
//! shapes are per-frame data), and instances that are singular somewhere in the interval.

use std::collections::BTreeMap;

use glam::{DAffine3, Vec3A};

use crate::geometry::intersect::{Aabb, Intersect};
use crate::geometry::motion::Motion;
use crate::render::frame::Frame;
use crate::scene::{Scene, SceneError};

/// The coarsest keys tried: two segments, checked at the quarters.
pub const MIN_LEVEL: u32 = 1;
/// The finest keys: 2^5 = 32 segments, checked at 64ths of the shutter interval. A motion still
/// off by more than the tolerance there keeps its finest fit.
pub const MAX_LEVEL: u32 = 5;
/// The largest error accepted at the middles between keys, as a fraction of the instance's size
/// (the diagonal of its world bounds at the frame's time): 1e-4 of an object's size is far
/// below a pixel unless the object fills 10,000 pixels.
pub const TOLERANCE: f64 = 1e-4;
/// The camera's tolerance, in world units at the corners of a unit cube about it (so about an
/// angle in radians): 1e-5, a fiftieth of a pixel of a 1280-pixel-wide, 40° view.
pub const CAMERA_TOLERANCE: f64 = 1e-5;

/// The finest denominator of the samples: `u = j / 2^(MAX_LEVEL + 1)`.
const DEPTH: u32 = MAX_LEVEL + 1;

/// One thing that may move: an instance (by its index in the frame) or the camera (`None`),
/// with the object box its error is measured on and its tolerance (world units).
struct Candidate {
    instance: Option<usize>,
    object: Aabb,
    tolerance: f64,
}

impl Scene {
    /// Adds to `world` (frame `frame` at its time, for an image of `aspect`) the motions of
    /// what moves while a shutter open for `shutter` of the frame interval (`0 < shutter ≤ 1`)
    /// is open: `world.motions`, each moving instance's [`Instance::motion`] and
    /// `world.camera_motion`. `objects[i]` is the object of instance `i`.
    ///
    /// # Errors
    ///
    /// [`SceneError::Evaluate`] when a value cannot be evaluated inside the interval.
    ///
    /// [`Instance::motion`]: crate::geometry::instance::Instance::motion
    pub(super) fn add_motion(
        &self,
        frame: u64,
        aspect: f32,
        shutter: f64,
        objects: &[usize],
        world: &mut Frame,
    ) -> Result<(), SceneError> {
        let t0 = self.time_of(frame);
        let span = shutter / self.settings.fps;
        let mut candidates: Vec<Candidate> = world
            .instances
            .iter()
            .enumerate()
            // Particles and cloth live in world space (their instance is the identity).
            .filter(|&(i, _)| {
                let object = &self.objects[objects[i]];
                object.particles.is_none() && object.cloth.is_none()
            })
            .map(|(i, inst)| {
                let object = self.shapes[inst.shape as usize]
                    .bounds()
                    .unwrap_or(Aabb::new(Vec3A::splat(-1.0), Vec3A::splat(1.0)));
                let size = f64::from(inst.world_bounds(&object).diagonal().length());
                Candidate {
                    instance: Some(i),
                    object,
                    tolerance: TOLERANCE * size,
                }
            })
            .collect();
        candidates.push(Candidate {
            instance: None,
            object: Aabb::new(Vec3A::splat(-1.0), Vec3A::splat(1.0)),
            tolerance: CAMERA_TOLERANCE,
        });

        // Candidate c's placement at u = j / 2^DEPTH, for every candidate.
        let sample_at = |j: u32, candidates: &[Candidate]| -> Result<Vec<DAffine3>, SceneError> {
            let u = f64::from(j) / f64::from(1u32 << DEPTH);
            let now = self.instant(t0 + span * u, frame as f64 + shutter * u, frame)?;
            let placed = self.place_all(&now, frame)?;
            let camera = self.camera_at(&placed, &now, frame, aspect)?;
            Ok(candidates
                .iter()
                .map(|c| match c.instance {
                    Some(i) => placed[objects[i]].world,
                    None => camera.world_from_camera().as_daffine3(),
                })
                .collect())
        };

        // Which candidates move: any change at the quarters.
        let quarter = 1u32 << (DEPTH - 2);
        let first: Vec<Vec<DAffine3>> = (0..=4)
            .map(|k| sample_at(k * quarter, &candidates))
            .collect::<Result<_, _>>()?;
        let moves: Vec<bool> = (0..candidates.len())
            .map(|c| first[1..].iter().any(|s| s[c] != first[0][c]))
            .collect();
        let keep = |s: Vec<DAffine3>| -> Vec<DAffine3> {
            s.into_iter()
                .zip(&moves)
                .filter_map(|(w, &m)| m.then_some(w))
                .collect()
        };
        let mut flags = moves.iter();
        candidates.retain(|_| *flags.next().expect("one flag per candidate"));
        if candidates.is_empty() {
            return Ok(());
        }
        let mut samples: BTreeMap<u32, Vec<DAffine3>> = first
            .into_iter()
            .enumerate()
            .map(|(k, s)| (k as u32 * quarter, keep(s)))
            .collect();

        // Refine level by level while some candidate's fit is off; the finest fit stays when
        // none is within the tolerance, and a singular key holds the candidate still.
        let mut fits: Vec<Fit> = (0..candidates.len()).map(|_| Fit::Open(None)).collect();
        for level in MIN_LEVEL..=MAX_LEVEL {
            if !fits.iter().any(|f| matches!(f, Fit::Open(_))) {
                break;
            }
            let step = 1u32 << (DEPTH - level);
            for j in (step / 2..1 << DEPTH).step_by(step as usize) {
                if let std::collections::btree_map::Entry::Vacant(e) = samples.entry(j) {
                    e.insert(sample_at(j, &candidates)?);
                }
            }
            for (c, cand) in candidates.iter().enumerate() {
                if !matches!(fits[c], Fit::Open(_)) {
                    continue;
                }
                let at = |j: u32| samples[&j][c];
                let keys: Vec<DAffine3> = (0..=1u32 << level).map(|k| at(k * step)).collect();
                let middles: Vec<DAffine3> = (0..1u32 << level)
                    .map(|k| at(k * step + step / 2))
                    .collect();
                fits[c] = match Motion::fit(&keys, &middles, &cand.object) {
                    Err(_) => Fit::Hold,
                    Ok((motion, error)) if error <= cand.tolerance => Fit::Done(motion),
                    Ok((motion, _)) => Fit::Open(Some(motion)),
                };
            }
        }
        for (cand, fit) in candidates.iter().zip(fits) {
            let motion = match fit {
                Fit::Done(m) | Fit::Open(Some(m)) => m,
                Fit::Hold | Fit::Open(None) => continue,
            };
            match cand.instance {
                Some(i) => {
                    let index = world.motions.len() as u32;
                    world.instances[i] = world.instances[i].with_motion(index);
                    world.motions.push(motion);
                }
                None => world.camera_motion = Some(motion),
            }
        }
        Ok(())
    }
}

/// Where a candidate's fit stands.
enum Fit {
    /// Not yet within the tolerance (the finest fit so far, if any).
    Open(Option<Motion>),
    /// Within the tolerance.
    Done(Motion),
    /// Singular somewhere in the interval: held at the frame's time.
    Hold,
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::geometry::motion::placement_error;

    /// Motions of every kind the scene makes (a hand on a turning pivot, a ball on an
    /// accelerating formula path turning by squad keys, a child sliding on a turning parent, an
    /// aim at a moving target, a rigid body's baked tumble): at 400 instants of the interval
    /// each fitted motion is within 1.5 × the tolerance of the true placement
    /// ([`Scene::world_at_time`]), the checks at the middles between keys bounding it; and
    /// what moves on one axis at constant speed needs the fewest keys.
    #[test]
    fn fitted_motions_follow_the_true_placements() {
        let text = r#"
[render]
fps = 24
frames = [0, 48]
[simulation]
gravity = [0, -9.81, 0]
[camera]
position = [0, 2, 9]
look_at_object = "ball"
[[objects]]
name = "pivot"
rotate = { axis_deg = [0, 0, -1], angle_deg = "720 * t" }
[[objects]]
name = "hand"
parent = "pivot"
shape = { box = { half_size = [0.02, 0.6, 0.02] } }
translate = [0, 0.45, 0]
[[objects]]
name = "ball"
shape = { sphere = { radius = 0.3 } }
translate = "[3 * sin(8 * t), 5 * t^2, cos(5 * t)]"
rotate = { interpolate = "squad", keys = [
    { t = 0, quat_wxyz = [1, 0, 0, 0] },
    { t = 0.2, quat_wxyz = [0, 1, 0, 0] },
    { t = 0.5, quat_wxyz = [0, 0, 1, 0] },
    { t = 1, quat_wxyz = [0.5, 0.5, 0.5, 0.5] } ] }
[[objects]]
name = "wheel"
rotate = { axis_deg = [0, 1, 0], angle_deg = "2000 * t" }
[[objects]]
name = "rider"
parent = "wheel"
shape = { cone = { radius = 0.2, height = 0.5 } }
translate = "[1 + 10 * t, 0, 0]"
[[objects]]
name = "pointer"
shape = { cone = { radius = 0.1, height = 0.6 } }
translate = [0, 3, 0]
rotate = { look_at_object = "ball", up = [0, 0, 1] }
[[objects]]
name = "tumbler"
shape = { box = { half_size = [0.1, 0.5, 0.2] } }
translate = [0, 5, 0]
[objects.body]
mass = 1.0
velocity = [1, 4, 0]
angular_velocity_deg = [0, 1000, 30]
"#;
        let scene = Scene::from_text(text, Path::new("fit.toml")).unwrap();
        let objects: Vec<usize> = (0..scene.objects.len())
            .filter(|&o| scene.objects[o].shape.is_some())
            .collect();
        let shutter = 1.0;
        let mut worst = 0.0f64;
        for frame in [0u64, 7, 30] {
            let world = scene.at_shutter(frame, 1.0, shutter).unwrap();
            assert_eq!(world.instances.len(), objects.len());
            assert_eq!(world.motions.len(), objects.len(), "everything moves");
            assert!(world.camera_motion.is_some(), "the camera aims at the ball");
            let t0 = scene.time_of(frame);
            let span = f64::from(shutter) / scene.settings.fps;
            for (i, inst) in world.instances.iter().enumerate() {
                let motion = &world.motions[inst.motion().unwrap() as usize];
                let object = scene.shapes[inst.shape as usize].bounds().unwrap();
                let size = f64::from(inst.world_bounds(&object).diagonal().length());
                let name = &scene.objects[objects[i]].name;
                let mut mine = 0.0f64;
                for k in 0..=400 {
                    let u = f64::from(k) / 400.0;
                    let truth = scene.world_at_time(objects[i], t0 + span * u).unwrap();
                    let fitted = motion.at(u as f32).as_daffine3();
                    let ratio = placement_error(&fitted, &truth, &object) / (TOLERANCE * size);
                    worst = worst.max(ratio);
                    mine = mine.max(ratio);
                    assert!(ratio <= 1.5, "{name} at frame {frame}, u = {u}: {ratio}");
                }
                eprintln!(
                    "{name} at frame {frame}: {} segments, {mine:.3} x the tolerance",
                    motion.segment_count()
                );
                if name == "hand" {
                    // A turn about a fixed pivot: the screw is exact at the coarsest level.
                    assert_eq!(motion.segment_count(), 1 << MIN_LEVEL);
                }
            }
        }
        eprintln!("largest error between keys: {worst:.3} x the tolerance");
    }

    /// What exact evaluation per sample would cost: placing the whole hierarchy of
    /// `scenes/motion_blur.toml` at one instant (`cargo test --release --lib
    /// time_of_an_instant -- --ignored --nocapture`), against fitting a frame's motions.
    #[test]
    #[ignore]
    fn time_of_an_instant() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/motion_blur.toml");
        let scene = Scene::load(&path).unwrap();
        let n = 20_000;
        let start = std::time::Instant::now();
        for k in 0..n {
            std::hint::black_box(scene.world_at_time(0, f64::from(k) * 1e-5).unwrap());
        }
        let instant = start.elapsed() / n;
        let start = std::time::Instant::now();
        for frame in 0..48 {
            std::hint::black_box(scene.at_shutter(frame, 16.0 / 9.0, 0.5).unwrap());
        }
        let with = start.elapsed() / 48;
        let start = std::time::Instant::now();
        for frame in 0..48 {
            std::hint::black_box(scene.at_shutter(frame, 16.0 / 9.0, 0.0).unwrap());
        }
        let without = start.elapsed() / 48;
        eprintln!(
            "one instant: {instant:?}; a frame with its motions: {with:?}, without: {without:?}"
        );
    }
}
