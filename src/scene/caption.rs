//! Captions: text labels of a scene (`[[captions]]`), placed per frame on the picture as
//! [`Caption`](crate::output::caption::Caption)s (the drawing's plain data, which [`crate::output::caption`] owns and burns into
//! the frames).
//!
//! A caption's text is a [`Template`]: literal text and the frame's numbers in braces
//! (`{frame}`, `{t}`, `{t:.1}`, `{seconds:.0}` for a `[variables]` entry), checked when the
//! scene loads. Its place is either under an object (its origin plus a world offset, projected
//! by the frame's camera) or a fixed point of the picture; both are given as fractions of the
//! picture's width and height, so a caption sits in the same place at any resolution, and its
//! size is a fraction of the picture's height for the same reason.

use std::fmt::Write;

use crate::output::text::Anchor;
use crate::scene::value::AnimatedVec3;

/// The largest caption size, as a fraction of the picture's height.
pub const MAX_CAPTION_SIZE: f64 = 0.5;

/// The longest caption text, in characters.
pub const MAX_CAPTION_CHARS: usize = 1000;

/// One piece of a caption's text.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Piece {
    Literal(String),
    Frame,
    /// The time in seconds with this many decimals.
    Time(usize),
    /// A `[variables]` entry (its index) with this many decimals.
    Variable(usize, usize),
    /// A body's (index into `Scene::bodies`) mechanical energy, J, with this many decimals.
    Energy(usize, usize),
    /// A body's energy change since t = 0, per cent of its energy at t = 0.
    EnergyDrift(usize, usize),
    /// An IK chain's (its `[[ik]]` index) distance from its end to its target, scene units.
    IkResidual(usize, usize),
    /// The iterations an IK chain's solve took.
    IkIterations(usize),
}

/// What a caption may show of an `[[ik]]` chain at a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct IkReadout {
    pub residual: f64,
    pub iterations: usize,
}

/// What a caption may show of a body at a time: its mechanical energy (kinetic plus potential,
/// J) and that energy's change since t = 0, per cent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BodyReadout {
    pub energy: f64,
    pub drift_percent: f64,
}

/// A caption's text, parsed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Template {
    pieces: Vec<Piece>,
}

/// The most decimals a number in a caption shows.
const MAX_DECIMALS: usize = 9;

impl Template {
    /// Parses `text`, naming variables by `variables` (the scene's `[variables]`, in order) and
    /// bodies by `bodies` (the names of the objects with a body, in `Scene::bodies` order:
    /// `{NAME.energy}`, `{NAME.energy_drift}`). The error says what is wrong with which
    /// placeholder.
    #[cfg(test)]
    pub(crate) fn parse(
        text: &str,
        variables: &[String],
        bodies: &[String],
    ) -> Result<Self, String> {
        Self::parse_with_chains(text, variables, bodies, &[])
    }

    /// [`Template::parse`] with the end effectors of the `[[ik]]` chains, in file order
    /// (`{END.ik_residual}`, `{END.ik_iterations}`).
    pub(crate) fn parse_with_chains(
        text: &str,
        variables: &[String],
        bodies: &[String],
        chains: &[String],
    ) -> Result<Self, String> {
        let mut pieces = Vec::new();
        let mut literal = String::new();
        let mut chars = text.chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                '{' if chars.peek() == Some(&'{') => {
                    chars.next();
                    literal.push('{');
                }
                '}' if chars.peek() == Some(&'}') => {
                    chars.next();
                    literal.push('}');
                }
                '}' => return Err("a lone `}` (write `}}` for a brace)".to_owned()),
                '{' => {
                    let mut inner = String::new();
                    loop {
                        match chars.next() {
                            Some('}') => break,
                            Some(c) => inner.push(c),
                            None => {
                                return Err(format!(
                                    "`{{{inner}` is not closed (write `{{{{` for a brace)"
                                ));
                            }
                        }
                    }
                    if !literal.is_empty() {
                        pieces.push(Piece::Literal(std::mem::take(&mut literal)));
                    }
                    pieces.push(Self::placeholder(&inner, variables, bodies, chains)?);
                }
                c => literal.push(c),
            }
        }
        if !literal.is_empty() {
            pieces.push(Piece::Literal(literal));
        }
        Ok(Self { pieces })
    }

    fn placeholder(
        inner: &str,
        variables: &[String],
        bodies: &[String],
        chains: &[String],
    ) -> Result<Piece, String> {
        let (name, format) = match inner.split_once(':') {
            Some((n, f)) => (n.trim(), Some(f.trim())),
            None => (inner.trim(), None),
        };
        let decimals = match format {
            None => None,
            Some(f) => {
                let n = f
                    .strip_prefix('.')
                    .and_then(|d| d.parse::<usize>().ok())
                    .filter(|d| *d <= MAX_DECIMALS);
                match n {
                    Some(n) => Some(n),
                    None => {
                        return Err(format!(
                            "`{{{inner}}}`: the format is `:.N`, N decimals from 0 to \
                             {MAX_DECIMALS}"
                        ));
                    }
                }
            }
        };
        match name {
            "frame" if decimals.is_none() => Ok(Piece::Frame),
            "frame" => Err("`{frame}` is a whole number and takes no format".to_owned()),
            "t" => Ok(Piece::Time(decimals.unwrap_or(2))),
            _ if name.ends_with(".ik_residual") || name.ends_with(".ik_iterations") => {
                let (object, what) = name.rsplit_once('.').expect("ends with a dotted name");
                let Some(k) = chains.iter().position(|b| b == object) else {
                    return Err(format!(
                        "`{{{inner}}}`: \"{object}\" is the end of no [[ik]] chain (ends: {})",
                        if chains.is_empty() {
                            "none".to_owned()
                        } else {
                            chains.join(", ")
                        }
                    ));
                };
                if what == "ik_residual" {
                    Ok(Piece::IkResidual(k, decimals.unwrap_or(6)))
                } else if decimals.is_none() {
                    Ok(Piece::IkIterations(k))
                } else {
                    Err(format!(
                        "`{{{inner}}}` is a whole number and takes no format"
                    ))
                }
            }
            _ if name.ends_with(".energy") || name.ends_with(".energy_drift") => {
                let (object, what) = name.rsplit_once('.').expect("ends with a dotted name");
                let Some(k) = bodies.iter().position(|b| b == object) else {
                    return Err(format!(
                        "`{{{inner}}}`: \"{object}\" is no body (bodies: {})",
                        if bodies.is_empty() {
                            "none".to_owned()
                        } else {
                            bodies.join(", ")
                        }
                    ));
                };
                let d = decimals.unwrap_or(2);
                Ok(if what == "energy" {
                    Piece::Energy(k, d)
                } else {
                    Piece::EnergyDrift(k, d)
                })
            }
            _ => match variables.iter().position(|v| v == name) {
                Some(i) => Ok(Piece::Variable(i, decimals.unwrap_or(2))),
                None => {
                    let mut known = vec!["frame".to_owned(), "t".to_owned()];
                    known.extend(variables.iter().cloned());
                    for b in bodies {
                        known.push(format!("{b}.energy"));
                        known.push(format!("{b}.energy_drift"));
                    }
                    for c in chains {
                        known.push(format!("{c}.ik_residual"));
                        known.push(format!("{c}.ik_iterations"));
                    }
                    Err(format!(
                        "`{{{inner}}}` names nothing: a caption may show {}",
                        known
                            .iter()
                            .map(|k| format!("{{{k}}}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                }
            },
        }
    }

    /// The text at a frame.
    #[cfg(test)]
    pub(crate) fn fill(
        &self,
        frame: u64,
        t: f64,
        variables: &[f64],
        bodies: &[BodyReadout],
    ) -> String {
        self.fill_with_chains(frame, t, variables, bodies, &[])
    }

    /// [`Template::fill`] with the `[[ik]]` chains' readouts, in file order.
    pub(crate) fn fill_with_chains(
        &self,
        frame: u64,
        t: f64,
        variables: &[f64],
        bodies: &[BodyReadout],
        chains: &[IkReadout],
    ) -> String {
        let mut out = String::new();
        for p in &self.pieces {
            match p {
                Piece::Literal(s) => out.push_str(s),
                Piece::Frame => {
                    let _ = write!(out, "{frame}");
                }
                Piece::Time(d) => {
                    let _ = write!(out, "{:.*}", d, clean(t, *d));
                }
                Piece::Variable(i, d) => {
                    let v = variables.get(*i).copied().unwrap_or(f64::NAN);
                    let _ = write!(out, "{:.*}", d, clean(v, *d));
                }
                Piece::Energy(k, d) => {
                    let v = bodies.get(*k).map_or(f64::NAN, |b| b.energy);
                    let _ = write!(out, "{:.*}", d, clean(v, *d));
                }
                Piece::EnergyDrift(k, d) => {
                    let v = bodies.get(*k).map_or(f64::NAN, |b| b.drift_percent);
                    let _ = write!(out, "{:+.*}", d, clean(v, *d));
                }
                Piece::IkResidual(k, d) => {
                    let v = chains.get(*k).map_or(f64::NAN, |c| c.residual);
                    let _ = write!(out, "{:.*}", d, clean(v, *d));
                }
                Piece::IkIterations(k) => match chains.get(*k) {
                    Some(c) => {
                        let _ = write!(out, "{}", c.iterations);
                    }
                    None => out.push('?'),
                },
            }
        }
        out
    }
}

/// No "-0.00": a value that rounds to zero at `decimals` prints as zero.
fn clean(v: f64, decimals: usize) -> f64 {
    let scale = 10f64.powi(decimals as i32);
    if (v * scale).round() == 0.0 { 0.0 } else { v }
}

/// Where a caption sits.
#[derive(Debug, Clone)]
pub(crate) enum CaptionPlace {
    /// Under an object (index into `objects`): its origin plus a world offset.
    Object { object: usize, offset: AnimatedVec3 },
    /// A fixed point of the picture.
    At((f32, f32)),
}

/// A loaded `[[captions]]` entry.
#[derive(Debug, Clone)]
pub(crate) struct CaptionSpec {
    pub template: Template,
    pub place: CaptionPlace,
    pub anchor: Anchor,
    pub size: f32,
    pub color: [f32; 3],
    pub outline: bool,
    pub frames: Option<[u64; 2]>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars() -> Vec<String> {
        vec!["seconds".to_owned(), "w".to_owned()]
    }

    #[test]
    fn templates_fill_in_the_frame_time_and_variables() {
        let t = Template::parse(
            "frame {frame}, t = {t} s, {seconds:.0} s, w {w:.3}",
            &vars(),
            &[],
        )
        .unwrap();
        assert_eq!(
            t.fill(12, 0.5, &[59.6, 1.0 / 3.0], &[]),
            "frame 12, t = 0.50 s, 60 s, w 0.333"
        );
        let t = Template::parse("{{braces}} {t:.1}", &vars(), &[]).unwrap();
        assert_eq!(t.fill(0, -0.0001, &[0.0, 0.0], &[]), "{braces} 0.0");
        assert_eq!(t.fill(0, 2.25, &[], &[]), "{braces} 2.2");
        assert_eq!(
            Template::parse("slerp", &[], &[])
                .unwrap()
                .fill(3, 0.0, &[], &[]),
            "slerp"
        );
        assert_eq!(
            Template::parse("", &[], &[])
                .unwrap()
                .fill(3, 0.0, &[], &[]),
            ""
        );
    }

    #[test]
    fn bad_templates_say_what_is_wrong() {
        for (text, expect) in [
            (
                "{time}",
                "names nothing: a caption may show {frame}, {t}, {seconds}, {w}",
            ),
            ("{t:2}", "the format is `:.N`"),
            ("{t:.99}", "the format is `:.N`"),
            ("{frame:.1}", "takes no format"),
            ("{t", "is not closed"),
            ("a } b", "lone `}`"),
        ] {
            let e = Template::parse(text, &vars(), &[]).unwrap_err();
            assert!(e.contains(expect), "{text}: {e}");
        }
    }

    #[test]
    fn ik_chains_show_their_residual_and_iterations() {
        let chains = vec!["hand".to_owned()];
        let t = Template::parse_with_chains(
            "{hand.ik_residual:.4} m in {hand.ik_iterations}",
            &[],
            &[],
            &chains,
        )
        .unwrap();
        let r = IkReadout {
            residual: 0.012_34,
            iterations: 5,
        };
        assert_eq!(t.fill_with_chains(0, 0.0, &[], &[], &[r]), "0.0123 m in 5");
        let e = Template::parse_with_chains("{arm.ik_residual}", &[], &[], &chains).unwrap_err();
        assert!(e.contains("ends: hand"), "{e}");
        assert!(Template::parse_with_chains("{hand.ik_iterations:.1}", &[], &[], &chains).is_err());
    }

    #[test]
    fn bodies_show_their_energy_and_its_drift() {
        let bodies = ["top".to_owned()];
        let t =
            Template::parse("E {top.energy:.3} J, {top.energy_drift:.1} %", &[], &bodies).unwrap();
        let readout = BodyReadout {
            energy: 19.7392,
            drift_percent: 9.84,
        };
        assert_eq!(t.fill(0, 0.0, &[], &[readout]), "E 19.739 J, +9.8 %");
        let e = Template::parse("{ball.energy}", &[], &bodies).unwrap_err();
        assert!(e.contains("\"ball\" is no body (bodies: top)"), "{e}");
        let e = Template::parse("{energy}", &[], &bodies).unwrap_err();
        assert!(e.contains("{top.energy}, {top.energy_drift}"), "{e}");
    }

    #[test]
    fn every_anchor_name_parses() {
        for name in Anchor::NAMES {
            assert_eq!(name.parse::<Anchor>().map(Anchor::name), Ok(name));
        }
        assert!("middle".parse::<Anchor>().is_err());
    }
}
