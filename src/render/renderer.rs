//! The render loop: builds the frame's acceleration structure, traces every pixel's samples in
//! parallel (rayon over rows) and fills a [`Film`]. Deterministic: a pixel's value depends only
//! on the scene, the frame number and the settings, never on the thread count or the order in
//! which rows are done (ARCHITECTURE.md: Contracts, determinism); no reduction crosses pixels.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use glam::{Vec2, Vec3, Vec4};
use rayon::prelude::*;

use super::differential::RayDifferential;
use super::dims;
use super::film::Film;
use super::frame::{Aov, Filter, Frame, RenderError, RenderSettings};
use super::integrator::{FirstHit, Integrator, PathState, RayCounts};
use super::material::Material;
use super::sampler::SampleKey;
use crate::geometry::accel::{Accel, PACKET};
use crate::geometry::intersect::Cost;
use crate::geometry::ray::Ray;
use crate::geometry::shape::Shape;

/// What a render did, for `--stats` and the benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RenderStats {
    pub rays: RayCounts,
    /// Distance-estimate evaluations of ray marching (the Julia set's sphere tracing, every ray
    /// kind; [`Cost::steps`] summed over the film), counted per pixel and summed per row.
    pub estimates: u64,
    /// Pixels traced (width × height).
    pub pixels: u64,
    /// Worker threads of the pool the frame was traced on.
    pub threads: usize,
    /// Building the top-level BVH.
    pub accel_build: Duration,
    /// Tracing all pixels.
    pub trace: Duration,
}

impl RenderStats {
    /// Rays (all kinds) per second of tracing.
    pub fn rays_per_second(&self) -> f64 {
        self.rays.total() as f64 / self.trace.as_secs_f64().max(1e-9)
    }

    /// The mean number of distance-estimate evaluations per pixel (all its samples and rays).
    pub fn estimates_per_pixel(&self) -> f64 {
        self.estimates as f64 / self.pixels.max(1) as f64
    }

    /// The thread time of tracing per distance-estimate evaluation (trace time × threads /
    /// evaluations), `None` without evaluations. An upper bound of one evaluation's cost: it
    /// also holds everything else a ray does (camera, TLAS, normals, shading), which in a
    /// frame of the Julia set alone is about a tenth of the time.
    pub fn time_per_estimate(&self) -> Option<Duration> {
        (self.estimates > 0).then(|| {
            self.trace
                .mul_f64(self.threads.max(1) as f64 / self.estimates as f64)
        })
    }
}

/// A sample's footprint is the pixel's times this over `√spp` (pbrt-v4 takes 1): measured on the
/// horizon band of `tests/texture_filter.rs` (4 spp), 0.65, 0.8, 1, 1.5 and 2 give an RMS error
/// against 256 spp of 0.0094, 0.0095, 0.0105, 0.0149 and 0.0194 (wider boxes blur more than the
/// reference) while the flicker between frames falls 4.1× at 0.65 and 5.0× at 0.8 (narrower
/// boxes leave more noise): 0.8 is the balance (ARCHITECTURE.md, "Filtered patterns").
const DIFFERENTIAL_SCALE: f32 = 0.8;

/// What a row adds to the frame's statistics: rays by kind and distance-estimate evaluations.
#[derive(Debug, Clone, Copy, Default)]
struct RowCounts {
    rays: RayCounts,
    estimates: u64,
}

/// Per-pixel debug values, when asked for.
#[derive(Debug, Clone, Copy, Default)]
struct Aux {
    normal: Vec3,
    depth: f32,
    albedo: Vec3,
    object: f32,
    cost: f32,
}

/// One pixel's samples, summed.
#[derive(Debug, Clone, Copy)]
struct PixelSum {
    sum: Vec3,
    /// Samples that hit something, and samples that count towards alpha.
    covered: u32,
    opaque: u32,
    normal: Vec3,
    depth: f32,
    albedo: Vec3,
    /// The instance the first sample hit, -1 for none.
    object: f32,
}

impl Default for PixelSum {
    fn default() -> Self {
        Self {
            sum: Vec3::ZERO,
            covered: 0,
            opaque: 0,
            normal: Vec3::ZERO,
            depth: 0.0,
            albedo: Vec3::ZERO,
            object: -1.0,
        }
    }
}

impl PixelSum {
    /// Sample `s`'s radiance and first hit.
    #[inline]
    fn add(&mut self, l: Vec3, first: Option<FirstHit>, s: u32, transparent_background: bool) {
        if first.is_some() || !transparent_background {
            self.sum += l;
            self.opaque += 1;
        }
        if let Some(f) = first {
            self.covered += 1;
            self.normal += Vec3::from(f.normal);
            self.depth += f.depth;
            self.albedo += f.albedo;
            if s == 0 {
                self.object = f.instance as f32;
            }
        }
    }
}

/// Maps a uniform sample to a filter offset in pixels from the pixel centre.
#[inline]
fn filter_offset(filter: Filter, u: Vec2) -> Vec2 {
    match filter {
        Filter::Box => u - Vec2::splat(0.5),
        Filter::Tent { radius } => {
            // Inverse CDF of the tent on [-1, 1], per axis.
            let tent = |x: f32| {
                if x < 0.5 {
                    (2.0 * x).sqrt() - 1.0
                } else {
                    1.0 - (2.0 - 2.0 * x).sqrt()
                }
            };
            Vec2::new(tent(u.x), tent(u.y)) * radius
        }
    }
}

/// Renders `frame` (whose instances name `shapes`) into a film, on the current rayon pool (run
/// it inside `ThreadPool::install` to choose the thread count).
///
/// The same as [`render_cancellable`] with a flag that is never set.
///
/// # Errors
///
/// The [`RenderError`]s of [`RenderSettings::validate`] and [`Frame::validate`].
pub fn render(
    shapes: &[Shape],
    frame: &Frame,
    settings: &RenderSettings,
) -> Result<(Film, RenderStats), RenderError> {
    render_cancellable(shapes, frame, settings, &AtomicBool::new(false))
}

/// Renders as [`render`] does, stopping early when `cancel` is set (by a signal handler or
/// another thread).
///
/// The flag is read (a `Relaxed` load) before the acceleration structure is built and at the
/// start of every row, never per pixel or per ray. A row that has started when the flag is set
/// runs to its end; rows not yet started are skipped, and the result is then
/// [`RenderError::Cancelled`]: a film is returned only when every row was traced, so it is the
/// film [`render`] gives, bit for bit. Setting the flag after the last row has started does not
/// cancel. How long cancellation takes is about one row per thread.
///
/// The flag is only read: resetting it for the next frame is the caller's choice.
///
/// # Errors
///
/// The [`RenderError`]s of [`RenderSettings::validate`] and [`Frame::validate`] (checked
/// first, whatever the flag), then [`RenderError::Cancelled`].
pub fn render_cancellable(
    shapes: &[Shape],
    frame: &Frame,
    settings: &RenderSettings,
    cancel: &AtomicBool,
) -> Result<(Film, RenderStats), RenderError> {
    render_with(shapes, frame, settings, cancel, true)
}

/// [`render`] tracing one primary ray at a time, never in packets: the reference the packet
/// path is tested against (the same film, bit for bit).
#[cfg(test)]
pub(crate) fn render_one_ray_at_a_time(
    shapes: &[Shape],
    frame: &Frame,
    settings: &RenderSettings,
) -> Result<(Film, RenderStats), RenderError> {
    render_with(shapes, frame, settings, &AtomicBool::new(false), false)
}

/// The render loop, with the primary rays (and their shadow rays) of runs of [`PACKET`] pixels
/// traced as packets when `packets` is set.
fn render_with(
    shapes: &[Shape],
    frame: &Frame,
    settings: &RenderSettings,
    cancel: &AtomicBool,
    packets: bool,
) -> Result<(Film, RenderStats), RenderError> {
    settings.validate()?;
    frame.validate(shapes.len())?;
    let cancelled = || cancel.load(Ordering::Relaxed);
    if cancelled() {
        return Err(RenderError::Cancelled);
    }
    let build_start = Instant::now();
    let accel = Accel::build_moving(shapes, &frame.instances, &frame.motions);
    // Moving instances are placed per ray at the sample's time: one ray at a time.
    let packets = packets && frame.motions.is_empty();
    let timed = frame.moves();
    let accel_build = build_start.elapsed();

    let (w, h) = (settings.width as usize, settings.height as usize);
    let mut rgba = vec![Vec4::ZERO; w * h];
    let want_aux = settings.aovs.any();
    let mut aux = if want_aux {
        vec![Aux::default(); w * h]
    } else {
        Vec::new()
    };
    let integrator = Integrator {
        accel: &accel,
        frame,
        settings,
    };

    // Ray differentials only where a pattern is filtered over them (`differential.rs`); each
    // sample's footprint is the pixel's scaled by `DIFFERENTIAL_SCALE / √spp` (at most 8 times
    // smaller), as pbrt-v4 scales them: the samples of a pixel together cover it.
    let differentials =
        settings.filter_patterns && frame.materials.iter().any(Material::has_pattern);
    let diff_scale = (DIFFERENTIAL_SCALE / (settings.samples as f32).sqrt()).max(1.0 / 8.0);
    let ndc_step = Vec2::new(2.0 / w as f32, 2.0 / h as f32) * diff_scale;

    let trace_start = Instant::now();
    // `None` when the row was skipped because the render was cancelled.
    let row = |y: usize, out: &mut [Vec4], mut aux_row: Option<&mut [Aux]>| -> Option<RowCounts> {
        if cancelled() {
            return None;
        }
        if let Some([first, end]) = settings.rows
            && !(first as usize..end as usize).contains(&y)
        {
            return Some(RowCounts::default());
        }
        let mut counts = RayCounts::default();
        let mut estimates = 0u64;
        let n = settings.samples;
        let inv_n = 1.0 / n as f32;
        // The sample's instant in the shutter interval, stratified over the pixel's samples;
        // not drawn while nothing moves, so such frames keep their pixels.
        let time = |key: &SampleKey, s: u32| {
            if timed {
                key.stratified1(s, n, dims::TIME)
            } else {
                0.0
            }
        };
        // A sample's ray and, when a pattern can use it, its differential: the rays through the
        // image positions `step` pixels right and down, with the same lens sample and instant.
        let camera_ray = |x: usize, key: &SampleKey, s: u32, time: f32| {
            let offset = filter_offset(settings.filter, key.stratified2(s, n, dims::PIXEL));
            let film = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) + offset;
            let ndc = Vec2::new(2.0 * film.x / w as f32 - 1.0, 1.0 - 2.0 * film.y / h as f32);
            let lens = key.stratified2(s, n, dims::LENS);
            let camera = match &frame.camera_motion {
                None => frame.camera,
                Some(m) => frame.camera.placed_at(m.at(time)),
            };
            let ray = camera.ray(ndc, lens);
            let diff = differentials.then(|| RayDifferential {
                x: camera.ray(ndc + Vec2::new(ndc_step.x, 0.0), lens),
                y: camera.ray(ndc - Vec2::new(0.0, ndc_step.y), lens),
            });
            (ray, diff)
        };
        // Runs of PACKET pixels, their primary rays (and those rays' shadow rays) traced as packets.
        for (c, chunk) in out.chunks_mut(PACKET).enumerate() {
            let x0 = c * PACKET;
            let m = chunk.len();
            let keys: [SampleKey; PACKET] = std::array::from_fn(|l| {
                SampleKey::new(settings.seed, settings.frame, (y * w + x0 + l) as u32)
            });
            let mut pixels = [PixelSum::default(); PACKET];
            let mut costs = [Cost::default(); PACKET];
            for s in 0..n {
                let mut first: [Option<FirstHit>; PACKET] = [None; PACKET];
                let radiance: [Vec3; PACKET] = if packets {
                    let times: [f32; PACKET] = if timed {
                        std::array::from_fn(|l| time(&keys[l], s))
                    } else {
                        [0.0; PACKET]
                    };
                    let mut diffs: [Option<RayDifferential>; PACKET] = [None; PACKET];
                    let rays: [Option<Ray>; PACKET] = std::array::from_fn(|l| {
                        (l < m).then(|| {
                            let (ray, diff) = camera_ray(x0 + l, &keys[l], s, times[l]);
                            diffs[l] = diff;
                            ray
                        })
                    });
                    let mut lane_counts = [RayCounts::default(); PACKET];
                    let mut lanes = costs.each_mut().into_iter().zip(lane_counts.each_mut());
                    let mut paths: [PathState<'_>; PACKET] = std::array::from_fn(|l| {
                        let (cost, counts) = lanes.next().expect("PACKET of each");
                        PathState {
                            key: &keys[l],
                            sample: s,
                            time: times[l],
                            cost,
                            counts,
                        }
                    });
                    let radiance = integrator.primary_packet(&rays, &diffs, &mut paths, &mut first);
                    drop((paths, lanes));
                    for c in &lane_counts {
                        counts.add(c);
                    }
                    radiance
                } else {
                    std::array::from_fn(|l| {
                        if l >= m {
                            return Vec3::ZERO;
                        }
                        let time = time(&keys[l], s);
                        let (ray, diff) = camera_ray(x0 + l, &keys[l], s, time);
                        let mut path = PathState {
                            key: &keys[l],
                            sample: s,
                            time,
                            cost: &mut costs[l],
                            counts: &mut counts,
                        };
                        integrator.primary(&ray, diff.as_ref(), &mut path, &mut first[l])
                    })
                };
                for l in 0..m {
                    pixels[l].add(radiance[l], first[l], s, settings.transparent_background);
                }
            }
            for l in 0..m {
                let p = &pixels[l];
                let cost = costs[l];
                estimates += u64::from(cost.steps);
                // Premultiplied: a background sample is (background, 1), or (0, 0) when
                // transparent.
                chunk[l] = (p.sum * inv_n).extend(p.opaque as f32 * inv_n);
                if let Some(aux_row) = aux_row.as_deref_mut() {
                    let covered = p.covered.max(1) as f32;
                    aux_row[x0 + l] = Aux {
                        normal: p.normal.normalize_or_zero(),
                        depth: if p.covered > 0 {
                            p.depth / covered
                        } else {
                            f32::MAX
                        },
                        albedo: p.albedo / covered,
                        object: p.object,
                        cost: cost.total() as f32,
                    };
                }
            }
        }
        Some(RowCounts {
            rays: counts,
            estimates,
        })
    };

    // A skipped row is a `None`, on which try_reduce stops early; rows in progress finish.
    let sum = |mut a: RowCounts, b: RowCounts| {
        a.rays.add(&b.rays);
        a.estimates += b.estimates;
        Some(a)
    };
    let rays = if want_aux {
        rgba.par_chunks_mut(w)
            .zip(aux.par_chunks_mut(w))
            .enumerate()
            .map(|(y, (out, a))| row(y, out, Some(a)))
            .try_reduce(RowCounts::default, sum)
    } else {
        rgba.par_chunks_mut(w)
            .enumerate()
            .map(|(y, out)| row(y, out, None))
            .try_reduce(RowCounts::default, sum)
    };
    let Some(RowCounts { rays, estimates }) = rays else {
        return Err(RenderError::Cancelled);
    };
    let trace = trace_start.elapsed();

    let mut film = Film::from_pixels(settings.width, settings.height, rgba).map_err(|_| {
        RenderError::BadResolution {
            width: settings.width,
            height: settings.height,
        }
    })?;
    if want_aux {
        let aovs = settings.aovs;
        let mut add = |name: &str, channels: &[&str], get: fn(&Aux) -> [f32; 3]| {
            let n = channels.len();
            let layer = film.add_layer(name, channels);
            for (dst, a) in layer.data.chunks_exact_mut(n).zip(&aux) {
                dst.copy_from_slice(&get(a)[..n]);
            }
        };
        if aovs.normal {
            add(Aov::Normal.name(), &["X", "Y", "Z"], |a| {
                a.normal.to_array()
            });
        }
        if aovs.depth {
            add(Aov::Depth.name(), &["Z"], |a| [a.depth, 0.0, 0.0]);
        }
        if aovs.albedo {
            add(Aov::Albedo.name(), &["R", "G", "B"], |a| {
                a.albedo.to_array()
            });
        }
        if aovs.object {
            add(Aov::Object.name(), &["id"], |a| [a.object, 0.0, 0.0]);
        }
        if aovs.cost {
            add(Aov::Cost.name(), &["Y"], |a| [a.cost, 0.0, 0.0]);
        }
    }
    Ok((
        film,
        RenderStats {
            rays,
            estimates,
            pixels: (w * h) as u64,
            threads: rayon::current_num_threads(),
            accel_build,
            trace,
        },
    ))
}
