//! The Julia set's parameters (`c_wxyz`, `iterations`, `threshold`, `slice`): the constant ones
//! checked at load, the animated ones (`c`, the slice's `w0`, `left` and `right`) compiled into
//! samplers that [`Scene::shapes_at`](crate::scene::Scene::shapes_at) turns into a shape per
//! frame.

use glam::DVec4;

use super::*;
use crate::geometry::julia::{Julia, JuliaParams, JuliaSlice};
use crate::scene::JuliaSpec;
use crate::scene::file::JuliaFile;
use crate::scene::value::AnimatedRotation;

/// The default iteration limit.
pub const DEFAULT_ITERATIONS: u32 = 10;
/// The default smallest surface distance.
pub const DEFAULT_THRESHOLD: f64 = 1e-3;

impl Loader<'_> {
    /// The placeholder shape (parameters of no frame in particular, replaced once the scene can
    /// be sampled) and the animated parameters of a Julia set at `shapes[index]`.
    pub(super) fn julia(
        &self,
        s: &ShapeFile,
        index: usize,
        vars: &Variables,
        p: &FieldPath,
    ) -> Result<(Shape, JuliaSpec)> {
        let ShapeFile::Julia(j) = s else {
            return Err(self.error(p, "not a Julia set"));
        };
        let JuliaFile {
            c_wxyz,
            iterations,
            threshold,
            slice,
        } = &**j;
        let p = p.key("julia");
        let iterations = iterations.unwrap_or(DEFAULT_ITERATIONS);
        let threshold = threshold.unwrap_or(DEFAULT_THRESHOLD);
        // Constant parameters are checked now, with their place in the file.
        let probe = |iterations: u32, threshold: f32| {
            Julia::new(JuliaParams {
                c: [0.0; 4],
                iterations,
                threshold,
                pixel_angle: 0.0,
                slice: JuliaSlice::default(),
            })
        };
        let placeholder = probe(iterations, DEFAULT_THRESHOLD as f32)
            .map_err(|e| self.error(&p.key("iterations"), e.to_string()))?;
        if !threshold.is_finite() {
            return Err(self.error(
                &p.key("threshold"),
                format!("julia: the threshold must be a finite number, found {threshold}"),
            ));
        }
        probe(iterations, threshold as f32)
            .map_err(|e| self.error(&p.key("threshold"), e.to_string()))?;
        let c = c_wxyz
            .compile::<DVec4>(vars)
            .map_err(|e| self.value_error(&p.key("c_wxyz"), "julia `c_wxyz`", e))?;
        let sp = p.key("slice");
        let rotation = |r: &Option<RotationFile>, field: &str| -> Result<AnimatedRotation> {
            let Some(r) = r else {
                return Ok(AnimatedRotation::identity());
            };
            if let RotationFile::Track(t) = r
                && t.interpolate == "matrix-lerp"
            {
                return Err(self.error(
                        &sp.key(field).key("interpolate"),
                        format!(
                            "julia slice `{field}` must stay a rotation: matrix-lerp is not one between its keys"
                        ),
                    ));
            }
            match r.compile(vars).map_err(|e| {
                self.value_error(&sp.key(field), &format!("julia slice `{field}`"), e)
            })? {
                CompiledRotation::Rotation(r) => Ok(r),
                CompiledRotation::Aim(_) => Err(self.error(
                    &sp.key(field),
                    format!("julia slice `{field}` must be a rotation, not an aim constraint"),
                )),
            }
        };
        let (w0, left, right) = match slice {
            Some(sl) => (
                self.opt_scalar(&sl.w0, 0.0, vars, &sp.key("w0"), "julia slice `w0`")?,
                rotation(&sl.left, "left")?,
                rotation(&sl.right, "right")?,
            ),
            None => (
                AnimatedScalar::constant(0.0),
                AnimatedRotation::identity(),
                AnimatedRotation::identity(),
            ),
        };
        Ok((
            Shape::Julia(placeholder),
            JuliaSpec {
                shape: index,
                c,
                iterations,
                threshold: threshold as f32,
                w0,
                left,
                right,
                path: p,
            },
        ))
    }
}
