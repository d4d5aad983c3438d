//! Captions: their text templates, places, sizes and colours, checked and resolved by name.

use super::*;
use crate::output::text::Anchor;
use crate::scene::caption::{
    CaptionPlace, CaptionSpec, MAX_CAPTION_CHARS, MAX_CAPTION_SIZE, Template,
};
use crate::scene::file::CaptionFile;

impl Loader<'_> {
    pub(super) fn caption(
        &self,
        c: &CaptionFile,
        names: &HashMap<&str, usize>,
        vars: &Variables,
        bodies: &[String],
        chains: &[String],
        p: &FieldPath,
    ) -> Result<CaptionSpec> {
        if c.text.chars().count() > MAX_CAPTION_CHARS {
            return Err(self.error(
                &p.key("text"),
                format!("a caption has at most {MAX_CAPTION_CHARS} characters"),
            ));
        }
        let template = Template::parse_with_chains(&c.text, vars.extra(), bodies, chains)
            .map_err(|e| self.error(&p.key("text"), e))?;
        let place = match (&c.object, c.at) {
            (Some(_), Some(_)) => {
                return Err(self.error(
                    &p.key("at"),
                    "a caption goes under an `object` or at a point `at`, not both",
                ));
            }
            (None, None) => {
                return Err(self.error(
                    p,
                    "a caption needs a place: `object = \"name\"` (under it) or `at = [x, y]` \
                     (fractions of the picture from its top-left corner)",
                ));
            }
            (Some(name), None) => CaptionPlace::Object {
                object: self.resolve(name, names, &p.key("object"), "object")?,
                offset: self.opt_vec3(
                    &c.offset,
                    DVec3::ZERO,
                    vars,
                    &p.key("offset"),
                    "caption `offset`",
                )?,
            },
            (None, Some(at)) => {
                if c.offset.is_some() {
                    return Err(self.error(
                        &p.key("offset"),
                        "`offset` moves a caption from its object; this one has none",
                    ));
                }
                if !at.iter().all(|v| v.is_finite()) {
                    return Err(self.error(&p.key("at"), "`at` must be two finite numbers"));
                }
                CaptionPlace::At((at[0] as f32, at[1] as f32))
            }
        };
        let anchor = match &c.anchor {
            Some(name) => name.parse::<Anchor>().map_err(|_| {
                self.error(
                    &p.key("anchor"),
                    format!(
                        "unknown anchor \"{name}\"{}; anchors are {}",
                        did_you_mean(name, Anchor::NAMES.iter().copied())
                            .map(|m| format!(" (did you mean \"{m}\"?)"))
                            .unwrap_or_default(),
                        Anchor::NAMES.join(", ")
                    ),
                )
            })?,
            None => match place {
                CaptionPlace::Object { .. } => Anchor::Top,
                CaptionPlace::At(_) => Anchor::Center,
            },
        };
        let size = c.size.unwrap_or(0.05);
        if !(size > 0.0 && size <= MAX_CAPTION_SIZE) {
            return Err(self.error(
                &p.key("size"),
                format!(
                    "a caption's size is a fraction of the picture's height, above 0 and at \
                     most {MAX_CAPTION_SIZE}; found {size}"
                ),
            ));
        }
        let color = c.color.unwrap_or([1.0; 3]);
        if !color.iter().all(|v| (0.0..=1.0).contains(v)) {
            return Err(self.error(
                &p.key("color"),
                format!("a caption's colour is sRGB, each component 0 to 1; found {color:?}"),
            ));
        }
        if let Some([first, last]) = c.frames
            && first > last
        {
            return Err(self.error(
                &p.key("frames"),
                format!("the caption's frames [{first}, {last}] end before they begin"),
            ));
        }
        Ok(CaptionSpec {
            template,
            place,
            anchor,
            size: size as f32,
            color: color.map(|v| v as f32),
            outline: c.outline.unwrap_or(true),
            frames: c.frames,
        })
    }
}
