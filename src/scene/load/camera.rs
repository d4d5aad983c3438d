//! The camera: where it is and where it looks (a position and an aim, or an orbit), its lens
//! and projection.

use super::*;
use crate::scene::file::OrbitFile;
use crate::scene::{OrbitCenter, OrbitSpec};

impl Loader<'_> {
    pub(super) fn camera(
        &self,
        c: &CameraFile,
        names: &HashMap<&str, usize>,
        vars: &Variables,
        p: &FieldPath,
    ) -> Result<CameraSpec> {
        if let Some(o) = &c.orbit {
            let clash = [
                ("position", c.position.is_some()),
                ("look_at", c.look_at.is_some()),
                ("look_at_object", c.look_at_object.is_some()),
                ("rotate", c.rotate.is_some()),
                ("parent", c.parent.is_some()),
            ];
            if let Some((key, _)) = clash.iter().find(|(_, set)| *set) {
                return Err(self.error(
                    &p.key(key),
                    format!(
                        "the camera has an `orbit`, which sets where it is and where it looks \
                         (in world space); remove `{key}`"
                    ),
                ));
            }
            let mut spec = self.camera_lens(c, vars, p)?;
            spec.orbit = Some(self.orbit(o, names, vars, &p.key("orbit"))?);
            return Ok(spec);
        }
        let aims = [
            c.look_at.is_some(),
            c.look_at_object.is_some(),
            c.rotate.is_some(),
        ];
        if aims.iter().filter(|b| **b).count() > 1 {
            return Err(self.error(
                p,
                "the camera takes one of `look_at`, `look_at_object` and `rotate`, not several",
            ));
        }
        let mut spec = self.camera_lens(c, vars, p)?;
        spec.rotate = if let Some(l) = &c.look_at {
            RotationSpec::Aim {
                target: AimSpec::Point(self.vec3(
                    l,
                    vars,
                    &p.key("look_at"),
                    "camera `look_at`",
                )?),
                up: spec.up.clone(),
                path: p.key("look_at"),
            }
        } else if let Some(name) = &c.look_at_object {
            RotationSpec::Aim {
                target: AimSpec::Object(self.resolve(
                    name,
                    names,
                    &p.key("look_at_object"),
                    "object",
                )?),
                up: spec.up.clone(),
                path: p.key("look_at_object"),
            }
        } else if let Some(r) = &c.rotate {
            self.rotation(r, names, vars, &p.key("rotate"), "camera `rotate`")?
        } else {
            RotationSpec::Rotation(crate::scene::value::AnimatedRotation::identity())
        };
        let Some(position) = &c.position else {
            return Err(self.error(
                p,
                "the camera needs a `position` (or an `orbit` round a point)",
            ));
        };
        spec.position = self.vec3(position, vars, &p.key("position"), "camera `position`")?;
        if let RotationSpec::Aim {
            target: AimSpec::AlongPath,
            ..
        } = &spec.rotate
            && spec.position.is_constant()
        {
            return Err(self.error(
                &p.key("rotate"),
                "the camera is aimed along its path, but its `position` does not move",
            ));
        }
        spec.parent = match &c.parent {
            Some(name) => Some(self.resolve(name, names, &p.key("parent"), "object")?),
            None => None,
        };
        Ok(spec)
    }

    /// The camera's `up`, projection and lens, with the camera at the origin looking down −Z.
    fn camera_lens(&self, c: &CameraFile, vars: &Variables, p: &FieldPath) -> Result<CameraSpec> {
        let up = self.opt_vec3(&c.up, DVec3::Y, vars, &p.key("up"), "camera `up`")?;
        if let Some(u) = up.as_constant()
            && u.length_squared() == 0.0
        {
            return Err(self.error(&p.key("up"), "the camera's up vector is zero"));
        }
        if c.fov_deg.is_some() && c.orthographic_height.is_some() {
            return Err(self.error(
                &p.key("orthographic_height"),
                "the camera takes `fov_deg` (perspective) or `orthographic_height`, not both",
            ));
        }
        let projection = match &c.orthographic_height {
            Some(h) => ProjectionSpec::Orthographic {
                height: self.scalar(
                    h,
                    vars,
                    &p.key("orthographic_height"),
                    "camera `orthographic_height`",
                )?,
            },
            None => {
                let fov = self.opt_scalar(
                    &c.fov_deg,
                    40.0,
                    vars,
                    &p.key("fov_deg"),
                    "camera `fov_deg`",
                )?;
                if let Some(f) = fov.as_constant()
                    && !(f > 0.0 && f < 180.0)
                {
                    return Err(self.error(
                        &p.key("fov_deg"),
                        format!("the field of view must be between 0 and 180 degrees, found {f}"),
                    ));
                }
                ProjectionSpec::Perspective { fov_deg: fov }
            }
        };
        Ok(CameraSpec {
            parent: None,
            position: AnimatedVec3::constant(DVec3::ZERO),
            orbit: None,
            rotate: RotationSpec::Rotation(crate::scene::value::AnimatedRotation::identity()),
            up,
            projection,
            aperture: c
                .aperture
                .as_ref()
                .map(|a| self.scalar(a, vars, &p.key("aperture"), "camera `aperture`"))
                .transpose()?,
            focus_distance: c
                .focus_distance
                .as_ref()
                .map(|a| self.scalar(a, vars, &p.key("focus_distance"), "camera `focus_distance`"))
                .transpose()?,
        })
    }

    /// `[camera] orbit`: a centre (a point or an object), a radius, an elevation, turns.
    fn orbit(
        &self,
        o: &OrbitFile,
        names: &HashMap<&str, usize>,
        vars: &Variables,
        p: &FieldPath,
    ) -> Result<OrbitSpec> {
        let center = match (&o.center, &o.center_object) {
            (Some(_), Some(_)) => {
                return Err(self.error(
                    &p.key("center_object"),
                    "an orbit takes `center` (a point) or `center_object`, not both",
                ));
            }
            (_, Some(name)) => {
                OrbitCenter::Object(self.resolve(name, names, &p.key("center_object"), "object")?)
            }
            (c, None) => OrbitCenter::Point(self.opt_vec3(
                c,
                DVec3::ZERO,
                vars,
                &p.key("center"),
                "orbit `center`",
            )?),
        };
        let radius = self.scalar(&o.radius, vars, &p.key("radius"), "orbit `radius`")?;
        if let Some(r) = radius.as_constant()
            && !(r > 0.0)
        {
            return Err(self.error(
                &p.key("radius"),
                format!("the orbit's radius must be positive, found {r}"),
            ));
        }
        let elevation_deg = self.opt_scalar(
            &o.elevation_deg,
            0.0,
            vars,
            &p.key("elevation_deg"),
            "orbit `elevation_deg`",
        )?;
        if let Some(e) = elevation_deg.as_constant()
            && !(e > -90.0 && e < 90.0)
        {
            return Err(self.error(
                &p.key("elevation_deg"),
                format!(
                    "the orbit's elevation must be strictly between -90 and 90 degrees \
                         (at ±90 the camera looks straight along the axis), found {e}"
                ),
            ));
        }
        let finite = |v: Option<f64>, key: &str, default: f64| -> Result<f64> {
            match v {
                Some(x) if !x.is_finite() => Err(self.error(
                    &p.key(key),
                    format!("the orbit's `{key}` must be a finite number, found {x}"),
                )),
                Some(x) => Ok(x),
                None => Ok(default),
            }
        };
        Ok(OrbitSpec {
            center,
            radius,
            elevation_deg,
            turns: finite(o.turns, "turns", 1.0)?,
            start_deg: finite(o.start_deg, "start_deg", 0.0)?,
        })
    }
}
