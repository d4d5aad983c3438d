//! `inbetween import FILE --save-scene scene.toml`: writes the scene that an `[[imports]]` table
//! of FILE (BVH or glTF) would make, expanded into ordinary scene tables for editing (DESIGN
//! §10.3).
//!
//! The file is a whole scene: `[render]` over the motion's duration, a camera that frames every
//! joint over every frame (a BVH) or the model's rest pose (a glTF file without a camera; with
//! one, the file's camera), two lights (a glTF file's own lights instead, when it has any) and a
//! floor under the lowest point, then, after the line
//! [`IMPORTED_MARKER`], the imported materials and objects exactly as `[[imports]]` makes them
//! (`scene::import::objects_toml`). Replacing everything after the marker by the equivalent
//! `[[imports]]` table gives the same scene, and the same pixels (tested).

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use glam::{DQuat, DVec3};

use super::CliError;
use crate::geometry::gltf::GltfFile;
use crate::geometry::mesh::{primitive, world_transforms};
use crate::import::bvh::{self, Bvh};
use crate::import::bvh_pose::{local_rotation, local_translation};
use crate::import::gltf as gltf_data;
use crate::output::image::write_bytes_atomically;
use crate::scene::file::{ImportFile, NameOrIndex};
use crate::scene::import::gltf::objects as gltf_objects;
use crate::scene::import::{camera_toml, objects, objects_toml};

/// The line after which the saved scene holds the imported tables.
pub const IMPORTED_MARKER: &str = "# ---- imported ----";

/// The frame rate of the saved scene.
const FPS: f64 = 30.0;

/// What `inbetween import` does (its flags are its plan).
#[derive(Debug, Clone, Args)]
pub struct ImportPlan {
    /// The file to import: a BVH motion capture (.bvh) or a glTF scene (.gltf, .glb).
    pub file: PathBuf,
    /// Write the scene here (TOML); an existing file is replaced.
    #[arg(long, value_name = "SCENE")]
    pub save_scene: PathBuf,
    /// The prefix of the objects' names (default: the file's name without its extension).
    #[arg(long)]
    pub name: Option<String>,
    /// BVH: the rotation mode between mocap frames: slerp (default) or euler (the raw channels).
    #[arg(long)]
    pub interpolate: Option<String>,
    /// Lengths times this factor (0.01 for files in centimetres).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Playback speed (0.5 plays at half speed).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// BVH: draw a cone from each joint to each child, in the stick-figure material.
    #[arg(long)]
    pub skeleton: bool,
    /// glTF: the animation to play, by name or index (default the first).
    #[arg(long)]
    pub animation: Option<String>,
}

/// Reads the file, writes the scene (atomically) and reports what it wrote to `out`.
///
/// # Errors
///
/// [`CliError::Usage`] for a file that is not a BVH, cannot be read or parsed, or options out of
/// range; [`CliError::Io`] when the scene cannot be written.
pub fn import(plan: &ImportPlan, out: &mut dyn Write) -> Result<(), CliError> {
    let ext = plan
        .file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if matches!(ext.as_deref(), Some("gltf" | "glb")) {
        return import_gltf(plan, out);
    }
    if ext.as_deref() != Some("bvh") {
        return Err(CliError::Usage(format!(
            "{}: `inbetween import` reads BVH (.bvh) and glTF (.gltf, .glb) files",
            plan.file.display()
        )));
    }
    let bvh = bvh::read(&plan.file).map_err(|e| CliError::Usage(e.to_string()))?;
    let name = plan.name.clone().unwrap_or_else(|| {
        plan.file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "import".into())
    });
    let imp = ImportFile {
        path: plan.file.display().to_string(),
        name,
        interpolate: plan.interpolate.clone(),
        scale: Some(plan.scale),
        start: None,
        speed: Some(plan.speed),
        skeleton: Some(plan.skeleton),
        material: None,
        parent: None,
        animation: None,
        lights: None,
        camera: None,
    };
    let imported = objects(&bvh, &imp)
        .map_err(|e| CliError::Usage(format!("{}: {e}", plan.file.display())))?;
    let (lo, hi) = bounds(&bvh, plan.scale);
    let duration = bvh.frame_count().saturating_sub(1) as f64 * bvh.frame_time / plan.speed;
    let text = scene_text(&imp, lo, hi, duration, None, true, &objects_toml(&imported));
    write_bytes_atomically(&plan.save_scene, text.as_bytes())
        .map_err(|e| CliError::Failed(format!("{}: {e}", plan.save_scene.display())))?;
    writeln!(
        out,
        "{}: {} objects from {} ({} joints, {} frames)",
        plan.save_scene.display(),
        imported.objects.len(),
        plan.file.display(),
        bvh.joints.len(),
        bvh.frame_count()
    )?;
    Ok(())
}

/// The joints' world positions over every frame (the roots at the world's origin frame), and
/// their End Sites', scaled: for framing.
fn bounds(bvh: &Bvh, scale: f64) -> (DVec3, DVec3) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    let mut world = vec![(DVec3::ZERO, DQuat::IDENTITY); bvh.joints.len()];
    for frame in 0..bvh.frame_count().max(1) {
        for (j, joint) in bvh.joints.iter().enumerate() {
            let values = if bvh.frame_count() > 0 {
                bvh.joint_values(j, frame)
            } else {
                &[]
            };
            let (t, r) = (
                local_translation(joint, values, scale),
                local_rotation(joint, values),
            );
            let (pt, pr) = joint
                .parent
                .map_or((DVec3::ZERO, DQuat::IDENTITY), |p| world[p]);
            let here = (pt + pr * t, pr * r);
            world[j] = here;
            lo = lo.min(here.0);
            hi = hi.max(here.0);
            if let Some(end) = joint.end_site {
                let p = here.0 + here.1 * (end * scale);
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (DVec3::ZERO, DVec3::ZERO);
    }
    (lo, hi)
}

fn name_of(plan: &ImportPlan) -> String {
    plan.name.clone().unwrap_or_else(|| {
        plan.file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "import".into())
    })
}

/// The glTF file as the saved scene's mesh shapes name it (relative to the scene's folder):
/// its file name when both are in one folder, else its absolute path.
fn relative_to_scene(plan: &ImportPlan) -> String {
    let canonical = |p: &std::path::Path| std::fs::canonicalize(p).ok();
    let scene_dir = plan
        .save_scene
        .parent()
        .map(|d| {
            if d.as_os_str().is_empty() {
                std::path::Path::new(".")
            } else {
                d
            }
        })
        .and_then(canonical);
    let file = canonical(&plan.file);
    match (file, scene_dir) {
        (Some(f), Some(d)) if f.parent() == Some(d.as_path()) => f
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        (Some(f), _) => f.display().to_string(),
        _ => plan.file.display().to_string(),
    }
}

/// `inbetween import FILE.gltf|.glb`.
fn import_gltf(plan: &ImportPlan, out: &mut dyn Write) -> Result<(), CliError> {
    if plan.interpolate.is_some() || plan.skeleton {
        return Err(CliError::Usage(
            "--interpolate and --skeleton apply to BVH files (glTF files name their own)".into(),
        ));
    }
    let data = gltf_data::read(&plan.file).map_err(|e| CliError::Usage(e.to_string()))?;
    let (lo, hi) = gltf_bounds(&data.file, plan.scale);
    let animation = plan.animation.as_ref().map(|a| match a.parse::<u64>() {
        Ok(i) => NameOrIndex::Index(i),
        Err(_) => NameOrIndex::Name(a.clone()),
    });
    let imp = ImportFile {
        path: relative_to_scene(plan),
        name: name_of(plan),
        interpolate: None,
        scale: Some(plan.scale),
        start: None,
        speed: Some(plan.speed),
        skeleton: None,
        material: None,
        parent: None,
        animation,
        lights: None,
        camera: None,
    };
    let chosen = match &imp.animation {
        None => data.animations.first(),
        Some(NameOrIndex::Index(i)) => data.animations.get(*i as usize),
        Some(NameOrIndex::Name(n)) => data
            .animations
            .iter()
            .find(|a| a.name.as_deref() == Some(n)),
    };
    let duration = chosen
        .map(|a| {
            a.channels
                .iter()
                .filter_map(|c| c.times.last())
                .fold(0.0f64, |m, &t| m.max(t))
        })
        .unwrap_or(0.0)
        / plan.speed;
    let node_count = data.order.len();
    let animations = data.animations.len();
    let imported = gltf_objects(data, &imp)
        .map_err(|e| CliError::Usage(format!("{}: {e}", plan.file.display())))?;
    let camera = imported.camera.as_ref().map(camera_toml);
    let text = scene_text(
        &imp,
        lo,
        hi,
        duration,
        camera.as_deref(),
        imported.lights.is_empty(),
        &objects_toml(&imported),
    );
    write_bytes_atomically(&plan.save_scene, text.as_bytes())
        .map_err(|e| CliError::Failed(format!("{}: {e}", plan.save_scene.display())))?;
    writeln!(
        out,
        "{}: {} objects from {} ({} nodes, {} animations)",
        plan.save_scene.display(),
        imported.objects.len(),
        plan.file.display(),
        node_count,
        animations
    )?;
    Ok(())
}

/// The rest pose's bounds of every mesh the file's scene places, times `scale`.
fn gltf_bounds(file: &GltfFile, scale: f64) -> (DVec3, DVec3) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for (n, world) in world_transforms(file) {
        let Some(mesh) = file.document.nodes().nth(n).and_then(|n| n.mesh()) else {
            continue;
        };
        for p in 0..mesh.primitives().len() {
            if let Ok(Some(prim)) = primitive(file, mesh.index(), p) {
                for v in prim.positions {
                    let w = world.transform_point3(v.as_dvec3()) * scale;
                    lo = lo.min(w);
                    hi = hi.max(w);
                }
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (DVec3::ZERO, DVec3::ZERO);
    }
    (lo, hi)
}

/// The whole scene: its settings, camera (`camera`, else one framing `lo..hi`), lights (two
/// defaults with `default_lights`; a glTF file's own lights are in `imported`) and floor, then
/// the imported tables.
fn scene_text(
    imp: &ImportFile,
    lo: DVec3,
    hi: DVec3,
    duration: f64,
    camera: Option<&str>,
    default_lights: bool,
    imported: &str,
) -> String {
    let centre = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(1e-3);
    // A sphere of `radius` just fills a 36° field of view from `radius / sin(18°)`; a tenth
    // more leaves a margin.
    let distance = 1.1 * radius / 18f64.to_radians().sin();
    let eye = centre + DVec3::new(0.35, 0.3, 1.0).normalize() * distance;
    let last = (duration * FPS).ceil().max(0.0) as u64;
    let v = |p: DVec3| format!("[{:?}, {:?}, {:?}]", p.x, p.y, p.z);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Written by `inbetween import {}`: the scene an [[imports]] table of the file makes,\n\
         # expanded for editing. The camera frames every joint over every frame.\n",
        imp.path
    );
    let _ = writeln!(
        s,
        "[render]\nresolution = [1280, 720]\nfps = {FPS:?}\nframes = [0, {last}]\nsamples = 4\n\
         max_depth = 3\nbackground = [0.55, 0.65, 0.85]\nambient = [0.08, 0.08, 0.1]\n\
         output = \"out/{}/frame_####.png\"\n",
        imp.name.replace(['"', '\\', '/'], "_")
    );
    match camera {
        Some(c) => s.push_str(c),
        None => {
            let _ = writeln!(
                s,
                "[camera]\nposition = {}\nlook_at = {}\nfov_deg = 36.0\n",
                v(eye),
                v(centre)
            );
        }
    }
    let light = centre + DVec3::new(0.5, 1.0, 0.7) * (4.0 * radius);
    if default_lights {
        let _ = writeln!(
            s,
            "[[lights]]\nkind = \"point\"\nposition = {}\nintensity = {}\n",
            v(light),
            v(DVec3::splat(12.0 * radius * radius))
        );
        let _ = writeln!(
            s,
            "[[lights]]\nkind = \"directional\"\ndirection = [-0.3, -1.0, 0.4]\n\
         irradiance = [0.6, 0.65, 0.75]\n"
        );
    }
    let _ = writeln!(
        s,
        "[materials.\"import floor\"]\nalbedo = [0.85, 0.85, 0.85]\n\
         pattern = {{ checker = {{ scale = {:?}, other = [0.3, 0.3, 0.33], space = \"world\" }} }}\n",
        (0.25 * radius).max(1e-3)
    );
    let _ = writeln!(
        s,
        "[[objects]]\nname = \"import floor\"\n\
         shape = {{ plane = {{ normal = [0.0, 1.0, 0.0], offset = {:?} }} }}\n\
         material = \"import floor\"\n",
        lo.y
    );
    let _ = writeln!(s, "{IMPORTED_MARKER}");
    s.push_str(imported);
    s
}
