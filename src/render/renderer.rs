//! The render loop: builds the frame's acceleration structure, traces every pixel's samples in
//! parallel (rayon over rows) and fills a [`Film`]. Deterministic: a pixel's value depends only
//! on the scene, the frame number and the settings, never on the thread count or the order in
//! which rows are done (ARCHITECTURE.md: Contracts, determinism); no reduction crosses pixels.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use glam::{Vec2, Vec3, Vec4};
use rayon::prelude::*;

use super::dims;
use super::film::Film;
use super::frame::{Aov, Filter, Frame, RenderError, RenderSettings};
use super::integrator::{FirstHit, Integrator, PathState, RayCounts};
use super::sampler::SampleKey;
use crate::geometry::accel::Accel;
use crate::geometry::intersect::Cost;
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
    settings.validate()?;
    frame.validate(shapes.len())?;
    let cancelled = || cancel.load(Ordering::Relaxed);
    if cancelled() {
        return Err(RenderError::Cancelled);
    }
    let build_start = Instant::now();
    let accel = Accel::build(shapes, &frame.instances);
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

    let trace_start = Instant::now();
    // `None` when the row was skipped because the render was cancelled.
    let row = |y: usize, out: &mut [Vec4], mut aux_row: Option<&mut [Aux]>| -> Option<RowCounts> {
        if cancelled() {
            return None;
        }
        let mut counts = RayCounts::default();
        let mut estimates = 0u64;
        let n = settings.samples;
        let inv_n = 1.0 / n as f32;
        for (x, px) in out.iter_mut().enumerate() {
            let key = SampleKey::new(settings.seed, settings.frame, (y * w + x) as u32);
            let mut sum = Vec3::ZERO;
            let mut covered = 0u32;
            let mut opaque = 0u32;
            let mut cost = Cost::default();
            let mut normal = Vec3::ZERO;
            let mut depth = 0.0f32;
            let mut albedo = Vec3::ZERO;
            let mut object = -1.0f32;
            for s in 0..n {
                let offset = filter_offset(settings.filter, key.stratified2(s, n, dims::PIXEL));
                let film = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) + offset;
                let ndc = Vec2::new(2.0 * film.x / w as f32 - 1.0, 1.0 - 2.0 * film.y / h as f32);
                let lens = key.stratified2(s, n, dims::LENS);
                let ray = frame.camera.ray(ndc, lens);
                let mut first: Option<FirstHit> = None;
                let mut path = PathState {
                    key: &key,
                    sample: s,
                    cost: &mut cost,
                    counts: &mut counts,
                };
                let l = integrator.primary(&ray, &mut path, &mut first);
                if first.is_some() || !settings.transparent_background {
                    sum += l;
                    opaque += 1;
                }
                if let Some(f) = first {
                    covered += 1;
                    normal += Vec3::from(f.normal);
                    depth += f.depth;
                    albedo += f.albedo;
                    if s == 0 {
                        object = f.instance as f32;
                    }
                }
            }
            estimates += u64::from(cost.steps);
            // Premultiplied: a background sample is (background, 1), or (0, 0) when transparent.
            *px = (sum * inv_n).extend(opaque as f32 * inv_n);
            if let Some(aux_row) = aux_row.as_deref_mut() {
                let c = covered.max(1) as f32;
                aux_row[x] = Aux {
                    normal: normal.normalize_or_zero(),
                    depth: if covered > 0 { depth / c } else { f32::MAX },
                    albedo: albedo / c,
                    object,
                    cost: cost.total() as f32,
                };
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
