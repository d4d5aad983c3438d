//! `[[ik]]`: inverse-kinematics chains, checked against the objects and compiled into
//! [`IkSpec`]s (the solver is `crate::sim::ik`). Every error names its place in the file: a chain
//! that is not a parent chain, an end that is not a descendant of the last joint, a joint used by
//! two chains, a target that is a member (or a descendant) of its own chain, bad settings.

use std::str::FromStr;

use super::*;
use crate::scene::file::IkFile;
use crate::scene::{IkSpec, IkTarget};
use crate::sim::ik::{Hinge, IkSettings, IkSolver, Joint, MAX_ITERATIONS, MAX_JOINTS};

/// Iterations per frame when a chain does not say.
pub const DEFAULT_IK_ITERATIONS: u64 = 100;
/// The distance to the target at which a solve stops, when a chain does not say.
pub const DEFAULT_IK_TOLERANCE: f64 = 1e-9;

impl Loader<'_> {
    /// Every `[[ik]]` table; `objects` are compiled (bodies known). Returns the chains in the
    /// order they are solved: by their root's place in the evaluation `order`.
    pub(super) fn ik_chains(
        &self,
        file: &SceneFile,
        objects: &[ObjectSpec],
        names: &HashMap<&str, usize>,
        vars: &Variables,
        order: &[usize],
    ) -> Result<Vec<IkSpec>> {
        let mut owner: HashMap<usize, usize> = HashMap::new();
        let mut chains = Vec::with_capacity(file.ik.len());
        for (c, ik) in file.ik.iter().enumerate() {
            let p = FieldPath::root().key("ik").index(c);
            chains.push(self.ik_chain(ik, c, &p, objects, names, vars, &mut owner)?);
        }
        let mut rank = vec![0; objects.len()];
        for (k, &i) in order.iter().enumerate() {
            rank[i] = k;
        }
        chains.sort_by_key(|c: &IkSpec| rank[c.chain[0]]);
        Ok(chains)
    }

    #[allow(clippy::too_many_arguments)]
    fn ik_chain(
        &self,
        ik: &IkFile,
        index: usize,
        p: &FieldPath,
        objects: &[ObjectSpec],
        names: &HashMap<&str, usize>,
        vars: &Variables,
        owner: &mut HashMap<usize, usize>,
    ) -> Result<IkSpec> {
        if ik.chain.is_empty() || ik.chain.len() > MAX_JOINTS {
            return Err(self.error(
                &p.key("chain"),
                format!(
                    "a chain names 1 to {MAX_JOINTS} joints (root first), found {}",
                    ik.chain.len()
                ),
            ));
        }
        let mut chain = Vec::with_capacity(ik.chain.len());
        for (k, name) in ik.chain.iter().enumerate() {
            let at = p.key("chain").index(k);
            let i = self.resolve(name, names, &at, "object")?;
            if k > 0 {
                let prev = chain[k - 1];
                if objects[i].parent != Some(prev) {
                    return Err(self.error(
                        &at,
                        format!(
                            "\"{name}\" is not a child of \"{}\": a chain lists joints root first, each the `parent` of the next",
                            objects[prev].name
                        ),
                    ));
                }
            }
            if let Some(other) = owner.insert(i, index) {
                return Err(self.error(
                    &at,
                    format!(
                        "\"{name}\" is a joint of ik[{other}] already: a joint belongs to one chain"
                    ),
                ));
            }
            let o = &objects[i];
            let why = if o.body.is_some() {
                Some("a rigid body (the simulation moves it)")
            } else if o.particles.is_some() {
                Some("a particle system")
            } else if matches!(o.rotate, RotationSpec::Aim { .. }) {
                Some("aimed (its `rotate` is a `look_at`)")
            } else {
                None
            };
            if let Some(why) = why {
                return Err(self.error(
                    &at,
                    format!("\"{name}\" cannot be an IK joint: it is {why}"),
                ));
            }
            chain.push(i);
        }
        let last = *chain.last().expect("non-empty");
        let descends_from = |mut i: usize, ancestor: usize| -> bool {
            // Parents were checked for cycles by the evaluation order.
            let mut steps = 0;
            while let Some(parent) = objects[i].parent {
                if parent == ancestor {
                    return true;
                }
                i = parent;
                steps += 1;
                if steps > objects.len() {
                    return false;
                }
            }
            false
        };
        let end = self.resolve(&ik.end, names, &p.key("end"), "object")?;
        if !descends_from(end, last) {
            return Err(self.error(
                &p.key("end"),
                format!(
                    "the end \"{}\" is not a descendant of the chain's last joint \"{}\"",
                    ik.end, objects[last].name
                ),
            ));
        }
        let target = match (&ik.target, &ik.target_object) {
            (Some(v), None) => {
                IkTarget::Point(self.vec3(v, vars, &p.key("target"), "ik target")?)
            }
            (None, Some(name)) => {
                let at = p.key("target_object");
                let j = self.resolve(name, names, &at, "object")?;
                if let Some(&k) = chain.iter().find(|&&k| k == j || descends_from(j, k)) {
                    let relation = if k == j {
                        "a joint of"
                    } else {
                        "a descendant of a joint of"
                    };
                    return Err(self.error(
                        &at,
                        format!(
                            "the target \"{name}\" is {relation} this chain (\"{}\"): it would move with the solution",
                            objects[k].name
                        ),
                    ));
                }
                IkTarget::Object(j)
            }
            _ => {
                return Err(self.error(
                    p,
                    "an [[ik]] chain needs exactly one of `target` (a point) and `target_object`",
                ));
            }
        };
        let solver = match &ik.solver {
            Some(s) => {
                IkSolver::from_str(s).map_err(|e| self.error(&p.key("solver"), e.to_string()))?
            }
            None => IkSolver::default(),
        };
        let iterations = ik.iterations.unwrap_or(DEFAULT_IK_ITERATIONS);
        if !(1..=MAX_ITERATIONS as u64).contains(&iterations) {
            return Err(self.error(
                &p.key("iterations"),
                format!("`iterations` must be from 1 to {MAX_ITERATIONS}, found {iterations}"),
            ));
        }
        let tolerance = ik.tolerance.unwrap_or(DEFAULT_IK_TOLERANCE);
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(self.error(
                &p.key("tolerance"),
                format!(
                    "`tolerance` is a distance: a finite number not below 0, found {tolerance}"
                ),
            ));
        }
        let mut joints = vec![Joint::default(); chain.len()];
        for (name, j) in &ik.joints {
            let at = p.key("joints").key(name);
            let Some(k) = ik.chain.iter().position(|c| c == name) else {
                return Err(self.error(
                    &at,
                    format!(
                        "\"{name}\" is not a joint of this chain ({})",
                        ik.chain.join(", ")
                    ),
                ));
            };
            let axis = DVec3::from_array(j.axis);
            if !(axis.is_finite() && axis.length() > 0.0) {
                return Err(self.error(
                    &at.key("axis"),
                    format!("a hinge axis must be a finite non-zero vector, found {axis}"),
                ));
            }
            let limits = match j.limits_deg {
                Some([lo, hi]) => {
                    if !(lo.is_finite()
                        && hi.is_finite()
                        && lo <= hi
                        && lo >= -360.0
                        && hi <= 360.0)
                    {
                        return Err(self.error(
                            &at.key("limits_deg"),
                            format!(
                                "`limits_deg` is [min, max] with -360 <= min <= max <= 360, found [{lo}, {hi}]"
                            ),
                        ));
                    }
                    Some((lo.to_radians(), hi.to_radians()))
                }
                None => None,
            };
            joints[k].hinge = Some(Hinge {
                axis: axis.normalize(),
                limits,
            });
        }
        Ok(IkSpec {
            chain,
            end,
            target,
            joints,
            settings: IkSettings {
                solver,
                max_iterations: iterations as usize,
                tolerance,
            },
            path: p.clone(),
            file_index: index,
        })
    }
}
