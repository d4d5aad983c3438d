//! Materials: every colour and number an animated value; constant ones are checked at load.

use super::*;

impl Loader<'_> {
    pub(super) fn material(
        &self,
        name: &str,
        m: &MaterialFile,
        vars: &Variables,
        p: &FieldPath,
    ) -> Result<MaterialSpec> {
        let d = Material::default();
        let v3 = |v: Vec3| DVec3::new(v.x as f64, v.y as f64, v.z as f64);
        let what = |field: &str| format!("material \"{name}\", `{field}`");
        let pattern = match &m.pattern {
            None => None,
            Some(pf) => {
                let pp = p.key("pattern");
                let (params, kind_name) = match pf {
                    PatternFile::Checker(x) => (x, "checker"),
                    PatternFile::Stripes(x) => (x, "stripes"),
                    PatternFile::Grid(x) => (x, "grid"),
                };
                let pp = pp.key(kind_name);
                let space = match params.space.as_deref() {
                    None => PatternSpace::Object,
                    Some(name) => match PATTERN_SPACES.iter().position(|&n| n == name) {
                        Some(0) => PatternSpace::Object,
                        Some(_) => PatternSpace::World,
                        None => {
                            return Err(self.error(
                                &pp.key("space"),
                                format!(
                                    "unknown pattern space \"{name}\"; expected \"{}\"",
                                    PATTERN_SPACES.join("\" or \"")
                                ),
                            ));
                        }
                    },
                };
                let present = |field: &str| match field {
                    "space" => params.space.is_some(),
                    "axis" => params.axis.is_some(),
                    "width" => params.width.is_some(),
                    _ => false,
                };
                for (field, kinds) in PATTERN_KIND_PARAMS {
                    if present(field) && !kinds.contains(&kind_name) {
                        return Err(self.error(
                            &pp.key(field),
                            format!(
                                "a {kind_name} pattern has no `{field}` (it applies to {})",
                                kinds.join(" and ")
                            ),
                        ));
                    }
                }
                let kind = match pf {
                    PatternFile::Checker(_) => PatternKind::Checker { space },
                    PatternFile::Stripes(_) => {
                        let axis = match params.axis.as_deref() {
                            None => 0,
                            Some(name) => STRIPE_AXES.iter().position(|&n| n == name).ok_or_else(
                                || {
                                    self.error(
                                        &pp.key("axis"),
                                        format!(
                                            "unknown stripe axis \"{name}\"; expected \"{}\" or \"{}\"",
                                            STRIPE_AXES[..STRIPE_AXES.len() - 1].join("\", \""),
                                            STRIPE_AXES[STRIPE_AXES.len() - 1]
                                        ),
                                    )
                                },
                            )?,
                        };
                        PatternKind::Stripes {
                            space,
                            axis: axis as u8,
                        }
                    }
                    PatternFile::Grid(_) => PatternKind::Grid {
                        width: self.opt_scalar(
                            &params.width,
                            0.05,
                            vars,
                            &pp.key("width"),
                            &what("pattern.width"),
                        )?,
                    },
                };
                Some(PatternSpec {
                    kind,
                    scale: self.opt_scalar(
                        &params.scale,
                        1.0,
                        vars,
                        &pp.key("scale"),
                        &what("pattern.scale"),
                    )?,
                    other: self.opt_vec3(
                        &params.other,
                        DVec3::splat(0.1),
                        vars,
                        &pp.key("other"),
                        &what("pattern.other"),
                    )?,
                })
            }
        };
        let spec = MaterialSpec {
            name: name.to_owned(),
            implicit: false,
            albedo: self.opt_vec3(
                &m.albedo,
                v3(d.albedo),
                vars,
                &p.key("albedo"),
                &what("albedo"),
            )?,
            pattern,
            specular: self.opt_scalar(
                &m.specular,
                d.specular as f64,
                vars,
                &p.key("specular"),
                &what("specular"),
            )?,
            shininess: self.opt_scalar(
                &m.shininess,
                d.shininess as f64,
                vars,
                &p.key("shininess"),
                &what("shininess"),
            )?,
            mirror: self.opt_scalar(
                &m.mirror,
                d.mirror as f64,
                vars,
                &p.key("mirror"),
                &what("mirror"),
            )?,
            mirror_tint: self.opt_vec3(
                &m.mirror_tint,
                v3(d.mirror_tint),
                vars,
                &p.key("mirror_tint"),
                &what("mirror_tint"),
            )?,
            transmission: self.opt_scalar(
                &m.transmission,
                d.transmission as f64,
                vars,
                &p.key("transmission"),
                &what("transmission"),
            )?,
            ior: self.opt_scalar(&m.ior, d.ior as f64, vars, &p.key("ior"), &what("ior"))?,
            emission: self.opt_vec3(
                &m.emission,
                v3(d.emission),
                vars,
                &p.key("emission"),
                &what("emission"),
            )?,
            path: p.clone(),
        };
        // Constant materials are checked now, not at the first frame.
        if let Some(m) = spec.constant_material() {
            m.validate()
                .map_err(|e| self.error(p, format!("material \"{name}\": {e}")))?;
        }
        Ok(spec)
    }
}
