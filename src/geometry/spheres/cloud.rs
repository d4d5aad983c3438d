//! Point-cloud files read into a [`SphereSet`]: CSV lines `x,y,z,radius` and PLY vertices
//! (ASCII or binary little-endian) with a `radius` (or `scale`) property.
//!
//! CSV: one sphere a line, `x,y,z,radius` (or `x,y,z` when a default radius is given); blank
//! lines and lines starting with `#` are skipped, and the first other line may be a header (it
//! is skipped when its first field is not a number). PLY: the `vertex` element must be the
//! first; its scalar properties `x`, `y`, `z` and `radius` (else `scale`) are read, any other
//! scalar property is skipped; without a radius property the default radius is used. Errors
//! name the file and the line (CSV, ASCII PLY) or the vertex (binary PLY).
//!
//! Files are read through a buffer, line by line or record by record: the only large allocation
//! is the spheres themselves.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use glam::Vec4;

use super::{MAX_SPHERES, SphereSet, SpheresError};
use crate::geometry::shapes::{MAX_SIZE, MIN_SIZE};

/// The largest cloud file read, bytes (4 GiB).
pub const MAX_CLOUD_BYTES: u64 = 4 << 30;

/// Why a cloud file could not be read into a sphere set.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SpheresFileError {
    #[error("cannot read sphere file {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("sphere file {} has {size} bytes, more than the limit of {MAX_CLOUD_BYTES}", path.display())]
    TooLarge { path: PathBuf, size: u64 },
    #[error("sphere file {}: unknown extension (expected .csv or .ply)", path.display())]
    Extension { path: PathBuf },
    /// A line (CSV, ASCII PLY, PLY header) or a binary vertex that cannot be read.
    #[error("{}:{line}: {message}", path.display())]
    Line {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("sphere file {}: {message}", path.display())]
    Format { path: PathBuf, message: String },
    #[error("sphere file {}: {source}", path.display())]
    Spheres {
        path: PathBuf,
        #[source]
        source: SpheresError,
    },
}

impl SphereSet {
    /// Reads the cloud file at `path` (`.csv` or `.ply`, by extension, any case).
    /// `default_radius` is the radius of spheres whose file gives none (CSV lines of three
    /// fields, PLY vertices without `radius` or `scale`).
    ///
    /// # Errors
    ///
    /// [`SpheresFileError`]: the file cannot be read, is too large, has a bad line (with its
    /// number), more than [`MAX_SPHERES`] spheres, or a sphere the set refuses.
    pub fn from_file(
        path: &Path,
        default_radius: Option<f32>,
    ) -> Result<SphereSet, SpheresFileError> {
        let read = |source| SpheresFileError::Read {
            path: path.to_path_buf(),
            source,
        };
        let size = std::fs::metadata(path).map_err(read)?.len();
        if size > MAX_CLOUD_BYTES {
            return Err(SpheresFileError::TooLarge {
                path: path.to_path_buf(),
                size,
            });
        }
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let reader = BufReader::with_capacity(1 << 16, File::open(path).map_err(read)?);
        let spheres = match ext.as_deref() {
            Some("csv") => read_csv(reader, path, default_radius)?,
            Some("ply") => read_ply(reader, path, default_radius)?,
            _ => {
                return Err(SpheresFileError::Extension {
                    path: path.to_path_buf(),
                });
            }
        };
        SphereSet::new(spheres).map_err(|source| SpheresFileError::Spheres {
            path: path.to_path_buf(),
            source,
        })
    }
}

fn line_error(path: &Path, line: usize, message: impl Into<String>) -> SpheresFileError {
    SpheresFileError::Line {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

/// Checks one sphere's numbers; the message names the problem.
fn sphere(x: f32, y: f32, z: f32, r: f32) -> Result<Vec4, String> {
    let s = Vec4::new(x, y, z, r);
    if !s.is_finite() {
        return Err(format!(
            "the sphere ({x}, {y}, {z}), radius {r} is not finite"
        ));
    }
    if !(MIN_SIZE..=MAX_SIZE).contains(&r) {
        return Err(format!(
            "the radius must be from {MIN_SIZE} to {MAX_SIZE}, found {r}"
        ));
    }
    Ok(s)
}

fn read_csv(
    mut reader: impl BufRead,
    path: &Path,
    default_radius: Option<f32>,
) -> Result<Vec<Vec4>, SpheresFileError> {
    let mut spheres = Vec::new();
    let mut text = String::new();
    let mut line = 0usize;
    let mut seen_data = false;
    loop {
        text.clear();
        let n = reader
            .read_line(&mut text)
            .map_err(|e| line_error(path, line + 1, e.to_string()))?;
        if n == 0 {
            break;
        }
        line += 1;
        let l = text.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let mut fields = [0.0f32; 4];
        let mut count = 0;
        let mut bad = None;
        for (k, f) in l.split(',').enumerate() {
            if k >= 4 {
                count = 5;
                break;
            }
            match f.trim().parse::<f32>() {
                Ok(v) => fields[k] = v,
                Err(_) => {
                    bad.get_or_insert((k, f.trim().to_owned()));
                }
            }
            count = k + 1;
        }
        if let Some((k, f)) = bad {
            if !seen_data && k == 0 {
                seen_data = true; // a header
                continue;
            }
            return Err(line_error(
                path,
                line,
                format!("field {} (\"{f}\") is not a number", k + 1),
            ));
        }
        seen_data = true;
        let r = match (count, default_radius) {
            (4, _) => fields[3],
            (3, Some(r)) => r,
            _ => {
                let want = if default_radius.is_some() {
                    "3 or 4"
                } else {
                    "4 (x,y,z,radius; or give a default `radius`)"
                };
                let found = if count > 4 {
                    "more".to_owned()
                } else {
                    count.to_string()
                };
                return Err(line_error(
                    path,
                    line,
                    format!("expected {want} fields, found {found}"),
                ));
            }
        };
        if spheres.len() == MAX_SPHERES {
            return Err(line_error(
                path,
                line,
                format!("more than the limit of {MAX_SPHERES} spheres"),
            ));
        }
        spheres.push(
            sphere(fields[0], fields[1], fields[2], r).map_err(|m| line_error(path, line, m))?,
        );
    }
    Ok(spheres)
}

/// A PLY scalar type: its size in bytes.
fn ply_type_size(name: &str) -> Option<usize> {
    Some(match name {
        "char" | "uchar" | "int8" | "uint8" => 1,
        "short" | "ushort" | "int16" | "uint16" => 2,
        "int" | "uint" | "int32" | "uint32" | "float" | "float32" => 4,
        "double" | "float64" => 8,
        _ => return None,
    })
}

/// A scalar of PLY type `ty` from its little-endian bytes.
fn ply_value(ty: &str, b: &[u8]) -> f64 {
    match ty {
        "char" | "int8" => b[0] as i8 as f64,
        "uchar" | "uint8" => b[0] as f64,
        "short" | "int16" => i16::from_le_bytes([b[0], b[1]]) as f64,
        "ushort" | "uint16" => u16::from_le_bytes([b[0], b[1]]) as f64,
        "int" | "int32" => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        "uint" | "uint32" => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        "float" | "float32" => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        _ => f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
    }
}

struct PlyLayout {
    binary: bool,
    count: usize,
    /// (type, byte offset) per vertex property, in order.
    properties: Vec<(String, usize)>,
    stride: usize,
    /// Indices into `properties` of x, y, z and the radius.
    xyz: [usize; 3],
    radius: Option<usize>,
    /// Lines read (the header's).
    lines: usize,
}

fn read_ply_header(reader: &mut impl BufRead, path: &Path) -> Result<PlyLayout, SpheresFileError> {
    let mut text = String::new();
    let mut line = 0usize;
    let mut next = |text: &mut String, line: &mut usize| -> Result<bool, SpheresFileError> {
        text.clear();
        let n = reader
            .read_line(text)
            .map_err(|e| line_error(path, *line + 1, e.to_string()))?;
        *line += 1;
        if text.len() > 4096 {
            return Err(line_error(path, *line, "a header line over 4096 bytes"));
        }
        Ok(n > 0)
    };
    if !next(&mut text, &mut line)? || text.trim() != "ply" {
        return Err(line_error(path, 1, "not a PLY file (no `ply` line)"));
    }
    let mut binary = None;
    let mut element: Option<(String, usize)> = None;
    let mut first_element = true;
    let mut vertex: Option<usize> = None;
    let mut names: Vec<String> = Vec::new();
    let mut properties: Vec<(String, usize)> = Vec::new();
    let mut stride = 0usize;
    loop {
        if !next(&mut text, &mut line)? {
            return Err(line_error(path, line, "the header has no `end_header`"));
        }
        let words: Vec<&str> = text.split_whitespace().collect();
        match words.as_slice() {
            ["end_header"] => break,
            ["comment", ..] | ["obj_info", ..] | [] => {}
            ["format", f, _version] => {
                binary = Some(match *f {
                    "ascii" => false,
                    "binary_little_endian" => true,
                    other => {
                        return Err(line_error(
                            path,
                            line,
                            format!(
                                "PLY format \"{other}\" is not read (ascii or binary_little_endian)"
                            ),
                        ));
                    }
                });
            }
            ["element", name, count] => {
                let count: usize = count.parse().map_err(|_| {
                    line_error(path, line, format!("bad element count \"{count}\""))
                })?;
                if *name == "vertex" {
                    if !first_element {
                        return Err(line_error(
                            path,
                            line,
                            "the vertex element must be the file's first element",
                        ));
                    }
                    if count > MAX_SPHERES {
                        return Err(line_error(
                            path,
                            line,
                            format!(
                                "{count} vertices, more than the limit of {MAX_SPHERES} spheres"
                            ),
                        ));
                    }
                    vertex = Some(count);
                }
                first_element = false;
                element = Some((name.to_string(), count));
            }
            ["property", "list", ..] => {
                if element.as_ref().is_some_and(|(n, _)| n == "vertex") {
                    return Err(line_error(
                        path,
                        line,
                        "a list property in the vertex element is not read",
                    ));
                }
            }
            ["property", ty, name] => {
                if element.as_ref().is_some_and(|(n, _)| n == "vertex") {
                    let size = ply_type_size(ty).ok_or_else(|| {
                        line_error(path, line, format!("unknown PLY type \"{ty}\""))
                    })?;
                    properties.push((ty.to_string(), stride));
                    names.push(name.to_string());
                    stride += size;
                }
            }
            _ => {
                return Err(line_error(
                    path,
                    line,
                    format!("unexpected header line \"{}\"", text.trim()),
                ));
            }
        }
    }
    let binary = binary.ok_or_else(|| line_error(path, line, "the header has no `format` line"))?;
    let count = vertex.ok_or_else(|| line_error(path, line, "the file has no vertex element"))?;
    let find = |n: &str| names.iter().position(|m| m == n);
    let axis = |n: &str| {
        find(n).ok_or_else(|| SpheresFileError::Format {
            path: path.to_path_buf(),
            message: format!("the vertex element has no `{n}` property"),
        })
    };
    let xyz = [axis("x")?, axis("y")?, axis("z")?];
    let radius = find("radius").or_else(|| find("scale"));
    Ok(PlyLayout {
        binary,
        count,
        properties,
        stride,
        xyz,
        radius,
        lines: line,
    })
}

fn read_ply(
    mut reader: impl BufRead,
    path: &Path,
    default_radius: Option<f32>,
) -> Result<Vec<Vec4>, SpheresFileError> {
    let layout = read_ply_header(&mut reader, path)?;
    if layout.radius.is_none() && default_radius.is_none() {
        return Err(SpheresFileError::Format {
            path: path.to_path_buf(),
            message: "the vertices have no `radius` or `scale` property: give a default `radius`"
                .into(),
        });
    }
    let mut spheres = Vec::with_capacity(layout.count);
    let radius_of = |values: &[f64]| match layout.radius {
        Some(k) => values[k] as f32,
        None => default_radius.unwrap_or(0.0),
    };
    let mut values = vec![0.0f64; layout.properties.len()];
    if layout.binary {
        let mut record = vec![0u8; layout.stride];
        for v in 0..layout.count {
            reader
                .read_exact(&mut record)
                .map_err(|e| SpheresFileError::Format {
                    path: path.to_path_buf(),
                    message: format!("vertex {v} of {}: {e}", layout.count),
                })?;
            for (slot, (ty, offset)) in values.iter_mut().zip(&layout.properties) {
                *slot = ply_value(ty, &record[*offset..]);
            }
            let [x, y, z] = layout.xyz.map(|k| values[k] as f32);
            spheres.push(sphere(x, y, z, radius_of(&values)).map_err(|m| {
                SpheresFileError::Format {
                    path: path.to_path_buf(),
                    message: format!("vertex {v}: {m}"),
                }
            })?);
        }
    } else {
        let mut text = String::new();
        let mut line = layout.lines;
        for _ in 0..layout.count {
            text.clear();
            let n = reader
                .read_line(&mut text)
                .map_err(|e| line_error(path, line + 1, e.to_string()))?;
            line += 1;
            if n == 0 {
                return Err(line_error(
                    path,
                    line,
                    format!("the file ends before its {} vertices", layout.count),
                ));
            }
            let mut words = text.split_whitespace();
            for (k, slot) in values.iter_mut().enumerate() {
                let w = words.next().ok_or_else(|| {
                    line_error(
                        path,
                        line,
                        format!("expected {} numbers, found {k}", layout.properties.len()),
                    )
                })?;
                *slot = w
                    .parse()
                    .map_err(|_| line_error(path, line, format!("\"{w}\" is not a number")))?;
            }
            let [x, y, z] = layout.xyz.map(|k| values[k] as f32);
            spheres
                .push(sphere(x, y, z, radius_of(&values)).map_err(|m| line_error(path, line, m))?);
        }
    }
    Ok(spheres)
}
