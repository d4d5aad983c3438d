//! Point-cloud files read into a [`SphereSet`]: CSV lines `x,y,z,radius` and PLY vertices
//! (ASCII, binary little- or big-endian, through [`crate::geometry::ply`]) with a `radius` (or
//! `scale`) property.
//!
//! CSV: one sphere a line, `x,y,z,radius` (or `x,y,z` when a default radius is given); blank
//! lines and lines starting with `#` are skipped, and the first other line may be a header (it
//! is skipped when its first field is not a number). PLY: the `vertex` element's scalar
//! properties `x`, `y`, `z` and `radius` (else `scale`) are read, any other property and element
//! is skipped; without a radius property the default radius is used. Errors name the file and
//! the line (CSV, ASCII PLY) or the vertex (binary PLY).
//!
//! CSV files are read through a buffer, line by line: the only large allocation is the spheres
//! themselves. PLY files are read whole (the shared reader works on bytes), then decoded
//! record by record into the spheres.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use glam::Vec4;

use super::{MAX_SPHERES, SphereSet, SpheresError};
use crate::geometry::ply::{self, PlyError};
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
        let spheres = match ext.as_deref() {
            Some("csv") => {
                let reader = BufReader::with_capacity(1 << 16, File::open(path).map_err(read)?);
                read_csv(reader, path, default_radius)?
            }
            Some("ply") => read_ply(&std::fs::read(path).map_err(read)?, path, default_radius)?,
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

/// The spheres of a PLY cloud, through the project's PLY reader ([`ply`]): the `vertex`
/// element's `x`, `y`, `z` and `radius` (else `scale`) scalars, every other property and
/// element skipped.
fn read_ply(
    bytes: &[u8],
    path: &Path,
    default_radius: Option<f32>,
) -> Result<Vec<Vec4>, SpheresFileError> {
    let located = |e: PlyError| match e {
        PlyError::Header { line, message } | PlyError::Line { line, message } => {
            line_error(path, line, message)
        }
        other => SpheresFileError::Format {
            path: path.to_path_buf(),
            message: other.to_string(),
        },
    };
    let format = |message: String| SpheresFileError::Format {
        path: path.to_path_buf(),
        message,
    };
    let header = ply::read_header(bytes).map_err(located)?;
    let (element, vertex) = header
        .element("vertex")
        .ok_or_else(|| format("the file has no vertex element".into()))?;
    if vertex.count > MAX_SPHERES {
        return Err(format(format!(
            "{} vertices, more than the limit of {MAX_SPHERES} spheres",
            vertex.count
        )));
    }
    let axis = |n: &str| {
        vertex
            .scalar(n)
            .ok_or_else(|| format(format!("the vertex element has no `{n}` property")))
    };
    let xyz = [axis("x")?, axis("y")?, axis("z")?];
    let radius = vertex.scalar("radius").or_else(|| vertex.scalar("scale"));
    if radius.is_none() && default_radius.is_none() {
        return Err(format(
            "the vertices have no `radius` or `scale` property: give a default `radius`".into(),
        ));
    }
    // Capped by the bytes in the file, whatever the header claims.
    let mut spheres = Vec::with_capacity(vertex.capacity());
    ply::read_body(bytes, &header, |e, _, r| {
        if e == element {
            let [x, y, z] = xyz.map(|k| r.scalar(k) as f32);
            let radius = radius.map_or(default_radius.unwrap_or(0.0), |k| r.scalar(k) as f32);
            spheres.push(sphere(x, y, z, radius)?);
        }
        Ok(())
    })
    .map_err(located)?;
    Ok(spheres)
}
