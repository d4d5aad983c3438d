//! Objects and the camera: parents, transforms, rotations and aim constraints, resolved by name.

use super::*;

impl Loader<'_> {
    /// A rotation value: a rotation, or an aim whose target object is resolved by name.
    pub(super) fn rotation(
        &self,
        r: &RotationFile,
        names: &HashMap<&str, usize>,
        vars: &Variables,
        p: &FieldPath,
        what: &str,
    ) -> Result<RotationSpec> {
        match r.compile(vars).map_err(|e| self.value_error(p, what, e))? {
            CompiledRotation::Rotation(r) => Ok(RotationSpec::Rotation(r)),
            CompiledRotation::Aim(aim) => {
                let target = match aim.target {
                    AimTarget::Point(v) => AimSpec::Point(v),
                    AimTarget::Object(name) => AimSpec::Object(self.resolve(
                        &name,
                        names,
                        &p.key("look_at_object"),
                        "object",
                    )?),
                    AimTarget::AlongPath => AimSpec::AlongPath,
                };
                Ok(RotationSpec::Aim {
                    target,
                    up: aim.up,
                    path: p.clone(),
                })
            }
        }
    }

    pub(super) fn object(
        &self,
        o: &ObjectFile,
        shape: Option<u32>,
        material: u32,
        names: &HashMap<&str, usize>,
        vars: &Variables,
        p: &FieldPath,
    ) -> Result<ObjectSpec> {
        let what = |field: &str| format!("object \"{}\", `{field}`", o.name);
        let parent = match &o.parent {
            Some(name) => {
                let i = self.resolve(name, names, &p.key("parent"), "object")?;
                if name == &o.name {
                    return Err(self.error(
                        &p.key("parent"),
                        format!("object \"{name}\" is its own parent"),
                    ));
                }
                Some(i)
            }
            None => None,
        };
        let translate = match &o.translate {
            Some(t) => Some(self.vec3(t, vars, &p.key("translate"), &what("translate"))?),
            None => None,
        };
        let rotate = match &o.rotate {
            Some(r) => self.rotation(r, names, vars, &p.key("rotate"), &what("rotate"))?,
            None => RotationSpec::Rotation(crate::scene::value::AnimatedRotation::identity()),
        };
        if let RotationSpec::Aim { target, .. } = &rotate {
            match target {
                AimSpec::AlongPath if translate.as_ref().is_none_or(|t| t.is_constant()) => {
                    return Err(self.error(
                        &p.key("rotate"),
                        format!(
                            "object \"{}\" is aimed along its path, but its `translate` does not move",
                            o.name
                        ),
                    ));
                }
                AimSpec::Object(i) if file_name_eq(*i, names, &o.name) => {
                    return Err(self.error(
                        &p.key("rotate").key("look_at_object"),
                        format!("object \"{}\" cannot look at itself", o.name),
                    ));
                }
                _ => {}
            }
        }
        let scale = match &o.scale {
            None => None,
            Some(ScaleFile::Uniform(s)) => {
                if !(s.is_finite() && *s != 0.0) {
                    return Err(self.error(
                        &p.key("scale"),
                        format!(
                            "object \"{}\": a uniform scale must be finite and non-zero, found {s}",
                            o.name
                        ),
                    ));
                }
                Some(AnimatedVec3::constant(DVec3::splat(*s)))
            }
            Some(ScaleFile::Vector(v)) => {
                Some(self.vec3(v, vars, &p.key("scale"), &what("scale"))?)
            }
        };
        if let Some(c) = scale.as_ref().and_then(|s| s.as_constant()) {
            if c.x * c.y * c.z == 0.0 {
                return Err(self.error(
                    &p.key("scale"),
                    format!(
                        "object \"{}\": the scale {c} squashes the object flat (a zero component)",
                        o.name
                    ),
                ));
            }
        }
        Ok(ObjectSpec {
            name: o.name.clone(),
            shape,
            material,
            parent,
            translate,
            rotate,
            scale,
            visible: o.visible.unwrap_or(true),
            path: p.clone(),
        })
    }

    pub(super) fn camera(
        &self,
        c: &CameraFile,
        names: &HashMap<&str, usize>,
        vars: &Variables,
        p: &FieldPath,
    ) -> Result<CameraSpec> {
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
        let up = self.opt_vec3(&c.up, DVec3::Y, vars, &p.key("up"), "camera `up`")?;
        if let Some(u) = up.as_constant() {
            if u.length_squared() == 0.0 {
                return Err(self.error(&p.key("up"), "the camera's up vector is zero"));
            }
        }
        let rotate = if let Some(l) = &c.look_at {
            RotationSpec::Aim {
                target: AimSpec::Point(self.vec3(
                    l,
                    vars,
                    &p.key("look_at"),
                    "camera `look_at`",
                )?),
                up: up.clone(),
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
                up: up.clone(),
                path: p.key("look_at_object"),
            }
        } else if let Some(r) = &c.rotate {
            self.rotation(r, names, vars, &p.key("rotate"), "camera `rotate`")?
        } else {
            RotationSpec::Rotation(crate::scene::value::AnimatedRotation::identity())
        };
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
                if let Some(f) = fov.as_constant() {
                    if !(f > 0.0 && f < 180.0) {
                        return Err(self.error(
                            &p.key("fov_deg"),
                            format!(
                                "the field of view must be between 0 and 180 degrees, found {f}"
                            ),
                        ));
                    }
                }
                ProjectionSpec::Perspective { fov_deg: fov }
            }
        };
        let position = self.vec3(&c.position, vars, &p.key("position"), "camera `position`")?;
        if let RotationSpec::Aim {
            target: AimSpec::AlongPath,
            ..
        } = &rotate
        {
            if position.is_constant() {
                return Err(self.error(
                    &p.key("rotate"),
                    "the camera is aimed along its path, but its `position` does not move",
                ));
            }
        }
        let parent = match &c.parent {
            Some(name) => Some(self.resolve(name, names, &p.key("parent"), "object")?),
            None => None,
        };
        Ok(CameraSpec {
            parent,
            position,
            rotate,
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
}
