//! Lights: the fields each kind takes (and refuses), intensities that are not negative.

use super::*;

impl Loader<'_> {
    pub(super) fn light(
        &self,
        l: &LightFile,
        names: &HashMap<&str, usize>,
        vars: &Variables,
        p: &FieldPath,
    ) -> Result<LightSpec> {
        let Some(kind) = LIGHT_KINDS.iter().find(|k| k.name == l.kind) else {
            let other = l.kind.as_str();
            let names = LIGHT_KINDS.map(|k| k.name);
            let mut msg = format!("unknown light kind \"{other}\"");
            if let Some(m) = did_you_mean(other, names) {
                msg.push_str(&format!("; did you mean \"{m}\"?"));
            }
            let quoted = names.map(|n| format!("\"{n}\""));
            msg.push_str(&format!(
                " (expected {} or {})",
                quoted[..quoted.len() - 1].join(", "),
                quoted[quoted.len() - 1]
            ));
            return Err(self.error(&p.key("kind"), msg));
        };
        let (needs, forbids) = (kind.needs, kind.refuses);
        let present = |f: &str| match f {
            "position" => l.position.is_some(),
            "intensity" => l.intensity.is_some(),
            "direction" => l.direction.is_some(),
            "irradiance" => l.irradiance.is_some(),
            "radius" => l.radius.is_some(),
            "parent" => l.parent.is_some(),
            _ => false,
        };
        for f in needs {
            if !present(f) {
                return Err(self.error(p, format!("a {} light needs `{f}`", l.kind)));
            }
        }
        for f in forbids {
            if present(f) {
                return Err(self.error(&p.key(f), format!("a {} light has no `{f}`", l.kind)));
            }
        }
        let what = |f: &str| {
            format!(
                "light {}, `{f}`",
                p.0.last().map_or(String::new(), |s| match s {
                    crate::scene::diagnostic::Segment::Index(i) => i.to_string(),
                    crate::scene::diagnostic::Segment::Key(k) => k.clone(),
                })
            )
        };
        let v = |f: &Option<VectorFile>, field: &str| -> Result<AnimatedVec3> {
            self.vec3(
                f.as_ref().expect("checked above"),
                vars,
                &p.key(field),
                &what(field),
            )
        };
        let non_negative = |a: &AnimatedVec3, field: &str| -> Result<()> {
            if let Some(c) = a.as_constant()
                && c.min_element() < 0.0
            {
                return Err(self.error(
                    &p.key(field),
                    format!("light `{field}` must not be negative, found {c}"),
                ));
            }
            Ok(())
        };
        let kind = match l.kind.as_str() {
            "point" => {
                let intensity = v(&l.intensity, "intensity")?;
                non_negative(&intensity, "intensity")?;
                LightKindSpec::Point {
                    position: v(&l.position, "position")?,
                    intensity,
                }
            }
            "directional" => {
                let direction = v(&l.direction, "direction")?;
                if direction
                    .as_constant()
                    .is_some_and(|d| d.length_squared() == 0.0)
                {
                    return Err(self.error(
                        &p.key("direction"),
                        "a directional light's direction is zero",
                    ));
                }
                let irradiance = v(&l.irradiance, "irradiance")?;
                non_negative(&irradiance, "irradiance")?;
                LightKindSpec::Directional {
                    direction,
                    irradiance,
                }
            }
            _ => {
                let intensity = v(&l.intensity, "intensity")?;
                non_negative(&intensity, "intensity")?;
                let radius = self.scalar(
                    l.radius.as_ref().expect("checked above"),
                    vars,
                    &p.key("radius"),
                    &what("radius"),
                )?;
                if radius.as_constant().is_some_and(|r| !(r > 0.0)) {
                    return Err(
                        self.error(&p.key("radius"), "a sphere light's radius must be positive")
                    );
                }
                LightKindSpec::Sphere {
                    position: v(&l.position, "position")?,
                    radius,
                    intensity,
                }
            }
        };
        let parent = match &l.parent {
            Some(name) => Some(self.resolve(name, names, &p.key("parent"), "object")?),
            None => None,
        };
        Ok(LightSpec {
            kind,
            parent,
            path: p.clone(),
        })
    }
}
