//! The imported objects, materials, lights and camera written back as scene text
//! ([`objects_toml`], [`camera_toml`], for `inbetween import --save-scene`), every number in
//! its exact round-trip form so the loader reads back the same file types.

use std::fmt::Write as _;

use super::Imported;
use crate::scene::file::{CameraFile, LightFile, MaterialFile, ScaleFile, ShapeFile};
use crate::scene::value::{
    KeyFile, OrientationFile, RotationFile, RotationKeyFile, ScalarFile, TrackFile, VectorFile,
};

/// A float as TOML writes it, exactly (Rust's shortest round-trip form, always with a `.` or
/// an exponent).
fn num(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        format!("{s}.0")
    }
}

fn nums(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| num(*x)).collect();
    format!("[{}]", parts.join(", "))
}

/// A TOML string.
fn string(s: &str) -> String {
    toml::Value::String(s.to_owned()).to_string()
}

fn orientation(o: &OrientationFile) -> String {
    match o {
        OrientationFile::Quat { quat_wxyz } => format!("quat_wxyz = {}", nums(quat_wxyz)),
        OrientationFile::Euler { euler_deg, .. } => format!("euler_deg = {}", nums(euler_deg)),
        // The imports write only the two forms above.
        OrientationFile::AxisAngle { .. } | OrientationFile::Matrix { .. } => String::new(),
    }
}

fn vector_key(k: &KeyFile<Vec<f64>>) -> String {
    let mut s = format!("{{ t = {}, value = {}", num(k.t), nums(&k.value));
    if let Some(v) = &k.in_tangent {
        let _ = write!(s, ", in_tangent = {}", nums(v));
    }
    if let Some(v) = &k.out_tangent {
        let _ = write!(s, ", out_tangent = {}", nums(v));
    }
    s.push_str(" }");
    s
}

fn rotation_key(k: &RotationKeyFile) -> String {
    let mut s = format!("{{ t = {}, {}", num(k.t), orientation(&k.orientation));
    if let Some(v) = &k.in_tangent {
        let _ = write!(s, ", in_tangent = {}", nums(v));
    }
    if let Some(v) = &k.out_tangent {
        let _ = write!(s, ", out_tangent = {}", nums(v));
    }
    s.push_str(" }");
    s
}

/// `key = value` for a constant vector, or the track's own table under `table`.
fn vector(out: &mut String, table: &str, key: &str, v: &VectorFile) {
    match v {
        VectorFile::Constant(v) => {
            let _ = writeln!(out, "{key} = {}", nums(v));
        }
        VectorFile::Track(t) => track(out, table, t),
        // The imports write constants and tracks only.
        _ => {}
    }
}

fn track(out: &mut String, table: &str, t: &TrackFile<Vec<f64>>) {
    let _ = writeln!(
        out,
        "[{table}]\ninterpolate = {}\nkeys = [",
        string(&t.interpolate)
    );
    for k in &t.keys {
        let _ = writeln!(out, "  {},", vector_key(k));
    }
    out.push_str("]\n");
}

fn material(out: &mut String, name: &str, m: &MaterialFile) {
    let _ = writeln!(out, "[materials.{}]", string(name));
    let vectors = [
        ("albedo", &m.albedo),
        ("mirror_tint", &m.mirror_tint),
        ("emission", &m.emission),
    ];
    for (key, v) in vectors {
        if let Some(VectorFile::Constant(a)) = v {
            let _ = writeln!(out, "{key} = {}", nums(a));
        }
    }
    let scalars = [
        ("specular", &m.specular),
        ("shininess", &m.shininess),
        ("mirror", &m.mirror),
    ];
    for (key, v) in scalars {
        if let Some(ScalarFile::Constant(s)) = v {
            let _ = writeln!(out, "{key} = {}", num(*s));
        }
    }
    out.push('\n');
}

/// A `[[lights]]` table.
fn light(out: &mut String, l: &LightFile) {
    let _ = writeln!(out, "[[lights]]\nkind = {}", string(&l.kind));
    for (key, v) in [
        ("position", &l.position),
        ("direction", &l.direction),
        ("intensity", &l.intensity),
        ("irradiance", &l.irradiance),
    ] {
        if let Some(VectorFile::Constant(v)) = v {
            let _ = writeln!(out, "{key} = {}", nums(v));
        }
    }
    if let Some(p) = &l.parent {
        let _ = writeln!(out, "parent = {}", string(p));
    }
    out.push('\n');
}

/// The `[camera]` table of an imported camera.
pub fn camera_toml(c: &CameraFile) -> String {
    let mut out = String::from("[camera]\n");
    if let Some(p) = &c.parent {
        let _ = writeln!(out, "parent = {}", string(p));
    }
    if let Some(VectorFile::Constant(v)) = &c.position {
        let _ = writeln!(out, "position = {}", nums(v));
    }
    if let Some(ScalarFile::Constant(f)) = &c.fov_deg {
        let _ = writeln!(out, "fov_deg = {}", num(*f));
    }
    if let Some(ScalarFile::Constant(h)) = &c.orthographic_height {
        let _ = writeln!(out, "orthographic_height = {}", num(*h));
    }
    out.push('\n');
    out
}

/// The imported materials, lights and objects as scene text (`[materials.NAME]` tables, the
/// `[[lights]]`, then one `[[objects]]` table each), which the loader reads back into the same
/// file types: the numbers are written in their exact round-trip form.
pub fn objects_toml(imported: &Imported) -> String {
    let mut out = String::new();
    for (name, m) in &imported.materials {
        material(&mut out, name, m);
    }
    for l in &imported.lights {
        light(&mut out, l);
    }
    for o in &imported.objects {
        let _ = writeln!(out, "[[objects]]\nname = {}", string(&o.name));
        if let Some(p) = &o.parent {
            let _ = writeln!(out, "parent = {}", string(p));
        }
        match &o.shape {
            Some(ShapeFile::Cone { radius, height }) => {
                let _ = writeln!(
                    out,
                    "shape = {{ cone = {{ radius = {}, height = {} }} }}",
                    num(*radius),
                    num(*height)
                );
            }
            Some(ShapeFile::Mesh {
                path,
                smooth,
                gltf_mesh,
                gltf_primitive,
            }) => {
                let mut s = format!("path = {}", string(path));
                if let Some(b) = smooth {
                    let _ = write!(s, ", smooth = {b}");
                }
                if let Some(m) = gltf_mesh {
                    let _ = write!(s, ", gltf_mesh = {m}");
                }
                if let Some(p) = gltf_primitive {
                    let _ = write!(s, ", gltf_primitive = {p}");
                }
                let _ = writeln!(out, "shape = {{ mesh = {{ {s} }} }}");
            }
            // The imports make cones and meshes only.
            _ => {}
        }
        if let Some(m) = &o.material {
            let _ = writeln!(out, "material = {}", string(m));
        }
        if o.visible == Some(false) {
            out.push_str("visible = false\n");
        }
        // Constants first: after a track's table, keys belong to that table.
        let constant_scale = match &o.scale {
            Some(ScaleFile::Uniform(s)) => Some(vec![*s; 3]),
            Some(ScaleFile::Vector(VectorFile::Constant(v))) => Some(v.clone()),
            _ => None,
        };
        if let Some(v) = &constant_scale {
            let _ = writeln!(out, "scale = {}", nums(v));
        }
        if let Some(RotationFile::Constant(c)) = &o.rotate {
            let _ = writeln!(out, "rotate = {{ {} }}", orientation(c));
        }
        if let Some(t @ VectorFile::Constant(_)) = &o.translate {
            vector(&mut out, "objects.translate", "translate", t);
        }
        if let Some(t @ VectorFile::Track(_)) = &o.translate {
            vector(&mut out, "objects.translate", "translate", t);
        }
        if let Some(ScaleFile::Vector(t @ VectorFile::Track(_))) = &o.scale {
            vector(&mut out, "objects.scale", "scale", t);
        }
        if let Some(RotationFile::Track(t)) = &o.rotate {
            let _ = writeln!(
                out,
                "[objects.rotate]\ninterpolate = {}",
                string(&t.interpolate)
            );
            if let Some(order) = &t.order {
                let _ = writeln!(out, "order = {}", string(order));
            }
            out.push_str("keys = [\n");
            for k in &t.keys {
                let _ = writeln!(out, "  {},", rotation_key(k));
            }
            out.push_str("]\n");
        }
        out.push('\n');
    }
    out
}
