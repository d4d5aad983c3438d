//! Objects: parents, transforms, rotations and aim constraints, resolved by name.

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
        if let Some(c) = scale.as_ref().and_then(|s| s.as_constant())
            && c.x * c.y * c.z == 0.0
        {
            return Err(self.error(
                &p.key("scale"),
                format!(
                    "object \"{}\": the scale {c} squashes the object flat (a zero component)",
                    o.name
                ),
            ));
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
            body: None,
            particles: None,
            cloth: None,
        })
    }
}
