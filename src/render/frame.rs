//! A frame: the world at one instant, as plain data (ARCHITECTURE.md: One way through). Instances (a shape id, a
//! material id and a `world_from_object` transform), materials, lights, a camera and the sky.
//! Nothing here knows about keyframes: the scene layer samples its tracks into a `Frame`.
//! Shapes are not part of the frame: they are built once per sequence (a mesh's BVH is reused
//! in every frame) and passed alongside.
//!
//! With the shutter open (motion blur) a frame covers an interval, `[t, t + shutter / fps]`:
//! the instances and the camera are those at `t`, and what moves in the interval carries its
//! [`Motion`] over it (fractions `u ∈ [0, 1]` of the interval), still plain data.

use glam::Vec3;
use thiserror::Error;

use super::camera::Camera;
use super::light::Light;
use super::material::Material;
use crate::geometry::instance::Instance;
use crate::geometry::motion::Motion;
use crate::interp::named::named_enum;

/// Largest accepted samples per pixel.
pub const MAX_SAMPLES: u32 = 65_536;
/// Largest accepted recursion depth (reflection and refraction bounces).
pub const MAX_DEPTH: u32 = 64;
/// Largest accepted image side, in pixels.
pub const MAX_RESOLUTION: u32 = 16_384;
/// Largest accepted ambient-occlusion rays per shading point.
pub const MAX_AO_SAMPLES: u32 = 1024;
/// Ambient-occlusion distances must be below this (world units).
pub const MAX_AO_DISTANCE: f32 = 1e6;

/// The world at one instant.
#[derive(Debug, Clone)]
pub struct Frame {
    pub instances: Vec<Instance>,
    pub materials: Vec<Material>,
    pub lights: Vec<Light>,
    pub camera: Camera,
    /// What rays that miss everything see (linear RGB).
    pub background: Vec3,
    /// Uniform ambient irradiance scaled by each surface's albedo (and by ambient occlusion when
    /// it is on); zero for the pure lecture look.
    pub ambient: Vec3,
    /// The motions of the instances that move while the shutter is open, named by
    /// [`Instance::motion`]; empty with the shutter closed.
    pub motions: Vec<Motion>,
    /// The camera's motion while the shutter is open (its `world_from_camera`; projection and
    /// lens hold at the frame's time), `None` when it holds still.
    pub camera_motion: Option<Motion>,
}

/// The pixel filter: how sample positions spread around a pixel's centre. Samples are placed by
/// importance sampling the filter and weighted equally (no negative lobes, no extra cost).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Filter {
    /// Uniform over the pixel.
    Box,
    /// A tent of this radius in pixels (1.0 reaches the neighbours' centres).
    Tent { radius: f32 },
}

impl Default for Filter {
    fn default() -> Self {
        Filter::Tent { radius: 1.0 }
    }
}

/// Ambient occlusion: `samples` cosine-weighted rays per shading point, up to `distance`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmbientOcclusion {
    pub samples: u32,
    pub distance: f32,
}

named_enum! {
    /// A debug output beside the colour (a film layer of that name).
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Aov("AOV") {
        /// World-space normal of the first hit, averaged over the pixel's samples.
        Normal = "normal",
        /// Distance from the camera to the first hit.
        Depth = "depth",
        /// Albedo at the first hit.
        Albedo = "albedo",
        /// Index of the instance hit by the pixel's first sample.
        Object = "object",
        /// Work per pixel: BVH nodes, primitives and distance-estimate steps.
        Cost = "cost",
    }
}

/// Which debug outputs to produce beside the colour (as film layers, named by [`Aov::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Aovs {
    /// World-space normal of the first hit, averaged over the pixel's samples.
    pub normal: bool,
    /// Distance from the camera to the first hit (`f32::MAX` where nothing is hit: writers refuse
    /// infinities).
    pub depth: bool,
    /// Albedo at the first hit.
    pub albedo: bool,
    /// Index of the instance hit by the pixel's first sample (−1 for none).
    pub object: bool,
    /// Work per pixel: BVH nodes visited, primitives tested and distance-estimate steps, over
    /// every ray of every sample.
    pub cost: bool,
}

impl Aovs {
    pub fn any(&self) -> bool {
        self.normal || self.depth || self.albedo || self.object || self.cost
    }

    /// Whether `aov` is on.
    pub fn contains(&self, aov: Aov) -> bool {
        match aov {
            Aov::Normal => self.normal,
            Aov::Depth => self.depth,
            Aov::Albedo => self.albedo,
            Aov::Object => self.object,
            Aov::Cost => self.cost,
        }
    }

    /// The AOVs of `list` on, the others off.
    pub fn of(list: &[Aov]) -> Aovs {
        Aovs {
            normal: list.contains(&Aov::Normal),
            depth: list.contains(&Aov::Depth),
            albedo: list.contains(&Aov::Albedo),
            object: list.contains(&Aov::Object),
            cost: list.contains(&Aov::Cost),
        }
    }

    /// Those on in either.
    pub fn union(self, other: Aovs) -> Aovs {
        Aovs {
            normal: self.normal || other.normal,
            depth: self.depth || other.depth,
            albedo: self.albedo || other.albedo,
            object: self.object || other.object,
            cost: self.cost || other.cost,
        }
    }

    /// The AOVs on, in [`Aov::ALL`]'s order.
    pub fn iter(&self) -> impl Iterator<Item = Aov> + '_ {
        Aov::ALL.into_iter().filter(|&a| self.contains(a))
    }
}

/// How to render a frame: the one record of render settings, whatever sets them (a scene's
/// `[render]` table, a command-line flag, a golden test), with one set of defaults
/// ([`RenderSettings::default`], which the scene file documents as its own) and one
/// validation ([`RenderSettings::validate`]) whose errors say which [`SettingsField`] is wrong,
/// so that each caller can name the place: the file's key or the flag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub max_depth: u32,
    pub seed: u64,
    /// The frame number: part of every random number's key.
    pub frame: i64,
    pub filter: Filter,
    pub ambient_occlusion: Option<AmbientOcclusion>,
    pub aovs: Aovs,
    /// Whether primary rays that miss everything leave the pixel transparent (colour 0, alpha 0:
    /// the film's alpha is then the geometry's coverage, for compositing) instead of showing the
    /// background (alpha 1). Either way the film is premultiplied by alpha, as EXR expects.
    pub transparent_background: bool,
    /// Whether patterns are averaged over each sample's footprint (ray differentials, see
    /// `differential.rs` and `pattern_filter.rs`); `false` point-samples them, as every render
    /// did before filtering. Library-only: scenes always filter.
    pub filter_patterns: bool,
    /// Trace only the rows `[first, end)`, leaving the others zero: a band measured alone.
    /// Library-only; `None` traces every row.
    pub rows: Option<[u32; 2]>,
    /// The fraction of the frame interval the shutter is open, from the frame's time `t`
    /// (motion blur over `[t, t + shutter / fps]`); 0, the default, is an instant: no blur.
    pub shutter: f32,
}

impl Default for RenderSettings {
    /// 640x360, 4 samples per pixel, 5 bounces, seed 0, frame 0, the tent filter, no ambient
    /// occlusion, no AOVs, an opaque background, the shutter closed (no motion blur): the
    /// defaults of a scene's `[render]` table.
    fn default() -> Self {
        Self {
            width: 640,
            height: 360,
            samples: 4,
            max_depth: 5,
            seed: 0,
            frame: 0,
            filter: Filter::default(),
            ambient_occlusion: None,
            aovs: Aovs::default(),
            transparent_background: false,
            filter_patterns: true,
            rows: None,
            shutter: 0.0,
        }
    }
}

/// The settings a [`RenderError`] is about, so that a caller can name where the value came
/// from (`[render] samples` in a file, `--samples` on the command line).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SettingsField {
    Resolution,
    Samples,
    MaxDepth,
    Filter,
    AmbientOcclusion,
    Shutter,
}

/// Why a frame cannot be rendered.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RenderError {
    #[error(
        "the resolution {width}x{height} is outside the limits: each side must be 1 to {max} pixels",
        max = MAX_RESOLUTION
    )]
    BadResolution { width: u32, height: u32 },
    #[error("samples per pixel must be 1 to {max}, found {0}", max = MAX_SAMPLES)]
    BadSamples(u32),
    #[error("max_depth must be at most {max}, found {0}", max = MAX_DEPTH)]
    BadDepth(u32),
    #[error("the rows [{first}, {end}) are not a band of the {height} rows")]
    BadRows { first: u32, end: u32, height: u32 },
    #[error("instance {instance} names shape {shape}, but there are {count} shapes")]
    UnknownShape {
        instance: usize,
        shape: u32,
        count: usize,
    },
    #[error("instance {instance} names material {material}, but there are {count} materials")]
    UnknownMaterial {
        instance: usize,
        material: u32,
        count: usize,
    },
    #[error("the pixel filter radius must be positive and finite")]
    BadFilter,
    #[error(
        "ambient occlusion needs 1 to {max} samples and a positive distance below {dmax}, found {samples} samples and distance {distance}",
        max = MAX_AO_SAMPLES,
        dmax = MAX_AO_DISTANCE
    )]
    BadAmbientOcclusion { samples: u32, distance: f32 },
    #[error("the shutter must be a fraction of the frame interval from 0 to 1, found {0}")]
    BadShutter(f32),
    #[error("instance {instance} names motion {motion}, but there are {count} motions")]
    UnknownMotion {
        instance: usize,
        motion: u32,
        count: usize,
    },
    /// The cancel flag of [`render_cancellable`] was set before the last row started: no film.
    ///
    /// [`render_cancellable`]: super::renderer::render_cancellable
    #[error("the render was interrupted")]
    Cancelled,
}

impl RenderError {
    /// The setting this error is about, when it is about one.
    pub fn field(&self) -> Option<SettingsField> {
        match self {
            RenderError::BadResolution { .. } => Some(SettingsField::Resolution),
            RenderError::BadSamples(_) => Some(SettingsField::Samples),
            RenderError::BadDepth(_) => Some(SettingsField::MaxDepth),
            RenderError::BadFilter => Some(SettingsField::Filter),
            RenderError::BadAmbientOcclusion { .. } => Some(SettingsField::AmbientOcclusion),
            RenderError::BadRows { .. } => Some(SettingsField::Resolution),
            RenderError::BadShutter(_) => Some(SettingsField::Shutter),
            RenderError::UnknownMotion { .. }
            | RenderError::UnknownShape { .. }
            | RenderError::UnknownMaterial { .. }
            | RenderError::Cancelled => None,
        }
    }
}

impl RenderSettings {
    /// Checks every limit: sides 1 to [`MAX_RESOLUTION`], samples 1 to [`MAX_SAMPLES`], depth
    /// at most [`MAX_DEPTH`], a positive finite filter radius, ambient occlusion with 1 to
    /// [`MAX_AO_SAMPLES`] rays and a distance in (0, [`MAX_AO_DISTANCE`]), a shutter in
    /// `[0, 1]`. The first field out of its limits is the error.
    pub fn validate(&self) -> Result<(), RenderError> {
        let ok = |v: u32| (1..=MAX_RESOLUTION).contains(&v);
        if !ok(self.width) || !ok(self.height) {
            return Err(RenderError::BadResolution {
                width: self.width,
                height: self.height,
            });
        }
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return Err(RenderError::BadSamples(self.samples));
        }
        if self.max_depth > MAX_DEPTH {
            return Err(RenderError::BadDepth(self.max_depth));
        }
        if let Some([first, end]) = self.rows
            && !(first < end && end <= self.height)
        {
            return Err(RenderError::BadRows {
                first,
                end,
                height: self.height,
            });
        }
        if let Filter::Tent { radius } = self.filter
            && !(radius > 0.0 && radius.is_finite())
        {
            return Err(RenderError::BadFilter);
        }
        if let Some(ao) = self.ambient_occlusion {
            let samples_ok = (1..=MAX_AO_SAMPLES).contains(&ao.samples);
            let distance_ok = ao.distance > 0.0 && ao.distance < MAX_AO_DISTANCE;
            if !(samples_ok && distance_ok) {
                return Err(RenderError::BadAmbientOcclusion {
                    samples: ao.samples,
                    distance: ao.distance,
                });
            }
        }
        if !(0.0..=1.0).contains(&self.shutter) {
            return Err(RenderError::BadShutter(self.shutter));
        }
        Ok(())
    }
}

impl Frame {
    /// Whether anything moves while the shutter is open (an instance or the camera).
    pub fn moves(&self) -> bool {
        !self.motions.is_empty() || self.camera_motion.is_some()
    }

    /// Checks that every instance names an existing shape, material and motion.
    pub fn validate(&self, shape_count: usize) -> Result<(), RenderError> {
        for (i, inst) in self.instances.iter().enumerate() {
            if let Some(m) = inst.motion()
                && m as usize >= self.motions.len()
            {
                return Err(RenderError::UnknownMotion {
                    instance: i,
                    motion: m,
                    count: self.motions.len(),
                });
            }
            if inst.shape as usize >= shape_count {
                return Err(RenderError::UnknownShape {
                    instance: i,
                    shape: inst.shape,
                    count: shape_count,
                });
            }
            if inst.material as usize >= self.materials.len() {
                return Err(RenderError::UnknownMaterial {
                    instance: i,
                    material: inst.material,
                    count: self.materials.len(),
                });
            }
        }
        Ok(())
    }
}
