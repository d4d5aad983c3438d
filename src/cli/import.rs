//! `inbetween import FILE --save-scene scene.toml`: writes the scene that an `[[imports]]` table
//! of FILE would make, expanded into ordinary scene tables for editing (DESIGN §10.3).
//!
//! The file is a whole scene: `[render]` over the motion's duration, a camera that frames every
//! joint over every frame, two lights and a floor under the lowest joint, then, after the line
//! [`IMPORTED_MARKER`], the imported materials and objects exactly as `[[imports]]` makes them
//! (`scene::import::objects_toml`). Replacing everything after the marker by the equivalent
//! `[[imports]]` table gives the same scene, and the same pixels (tested).

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use glam::{DQuat, DVec3};

use super::CliError;
use crate::import::bvh::{self, Bvh};
use crate::import::bvh_pose::{local_rotation, local_translation};
use crate::output::image::write_bytes_atomically;
use crate::scene::file::ImportFile;
use crate::scene::import::{objects, objects_toml};

/// The line after which the saved scene holds the imported tables.
pub const IMPORTED_MARKER: &str = "# ---- imported ----";

/// The frame rate of the saved scene.
const FPS: f64 = 30.0;

/// What `inbetween import` does (its flags are its plan).
#[derive(Debug, Clone, Args)]
pub struct ImportPlan {
    /// The file to import: a BVH motion capture (.bvh).
    pub file: PathBuf,
    /// Write the scene here (TOML); an existing file is replaced.
    #[arg(long, value_name = "SCENE")]
    pub save_scene: PathBuf,
    /// The prefix of the objects' names (default: the file's name without its extension).
    #[arg(long)]
    pub name: Option<String>,
    /// The rotation mode between mocap frames: slerp (default) or euler (the raw channels).
    #[arg(long)]
    pub interpolate: Option<String>,
    /// Lengths times this factor (0.01 for files in centimetres).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Playback speed (0.5 plays at half speed).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Draw a cone from each joint to each child, in the stick-figure material.
    #[arg(long)]
    pub skeleton: bool,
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
    if ext.as_deref() != Some("bvh") {
        return Err(CliError::Usage(format!(
            "{}: `inbetween import` reads BVH files (.bvh)",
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
    };
    let imported = objects(&bvh, &imp)
        .map_err(|e| CliError::Usage(format!("{}: {e}", plan.file.display())))?;
    let text = scene_text(&bvh, &imp, &objects_toml(&imported));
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

/// The whole scene: its settings, camera, lights and floor, then the imported tables.
fn scene_text(bvh: &Bvh, imp: &ImportFile, imported: &str) -> String {
    let scale = imp.scale.unwrap_or(1.0);
    let speed = imp.speed.unwrap_or(1.0);
    let (lo, hi) = bounds(bvh, scale);
    let centre = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(1e-3);
    // A sphere of `radius` just fills a 36° field of view from `radius / sin(18°)`; a tenth
    // more leaves a margin.
    let distance = 1.1 * radius / 18f64.to_radians().sin();
    let eye = centre + DVec3::new(0.35, 0.3, 1.0).normalize() * distance;
    let duration = bvh.frame_count().saturating_sub(1) as f64 * bvh.frame_time / speed;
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
    let _ = writeln!(
        s,
        "[camera]\nposition = {}\nlook_at = {}\nfov_deg = 36.0\n",
        v(eye),
        v(centre)
    );
    let light = centre + DVec3::new(0.5, 1.0, 0.7) * (4.0 * radius);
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
