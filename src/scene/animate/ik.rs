//! `[[ik]]` at one instant: a chain's rest geometry read from the scene (its root's parent's
//! world, each joint's translate, rotation and scale, the end effector's position), handed to
//! the layer-1 solver (`crate::sim::ik`), which turns it from the rest pose. Solving from the
//! rest pose at every frame, rather than warm-starting from the previous frame, keeps
//! `Scene::at` a pure function of the frame (ARCHITECTURE.md: the scene layer).

use glam::{DAffine3, DMat3, DQuat, DVec3};

use super::{Instant, Placed};
use crate::scene::caption::IkReadout;
use crate::scene::{IkSpec, IkTarget, RotationSpec, Scene, SceneError};
use crate::sim::ik::{ChainPose, IkSolution, solve as solve_ik};

impl Scene {
    /// Every object placed, each chain solved against the world as the chains before it left
    /// it (the hierarchy placed again after each); and each chain's residual and iterations, in
    /// file order.
    pub(super) fn place_with_ik(
        &self,
        now: &Instant,
        frame: u64,
    ) -> Result<(Vec<Placed>, Vec<IkReadout>), SceneError> {
        // Inverse kinematics: each chain is solved from its rest pose against the world as the
        // chains before it left it, and the hierarchy is placed again with its turns.
        let mut turns: Vec<Option<DQuat>> = vec![None; self.objects.len()];
        let mut placed = self.place_pass(now, frame, &turns)?;
        let mut readouts = vec![
            IkReadout {
                residual: f64::NAN,
                iterations: 0,
            };
            self.ik.len()
        ];
        for chain in &self.ik {
            let solution = self.solve_chain(chain, &placed, now, frame)?;
            readouts[chain.file_index] = IkReadout {
                residual: solution.residual,
                iterations: solution.iterations,
            };
            for (&j, &q) in chain.chain.iter().zip(&solution.rotations) {
                turns[j] = Some(q);
            }
            placed = self.place_pass(now, frame, &turns)?;
        }
        Ok((placed, readouts))
    }

    /// The IK solution of `chain` at this instant, the world placed at rest for its joints
    /// (ARCHITECTURE.md: the scene layer, inverse kinematics).
    pub(super) fn solve_chain(
        &self,
        chain: &IkSpec,
        placed: &[Placed],
        now: &Instant,
        frame: u64,
    ) -> Result<IkSolution, SceneError> {
        // Joint k's frame before its turn is pre_k = parent's world · T_k · R_k; its scale
        // S_k comes after the turn, so link_k = S_k · T_{k+1} · R_{k+1}.
        let mut parts = Vec::with_capacity(chain.chain.len());
        for &j in &chain.chain {
            parts.push(self.local_parts(j, now, frame)?);
        }
        let root_parent = self.objects[chain.chain[0]]
            .parent
            .map_or(DAffine3::IDENTITY, |p| placed[p].world);
        let rigid = |(t, r, _): &(DVec3, DMat3, DMat3)| DAffine3::from_mat3_translation(*r, *t);
        let base = root_parent * rigid(&parts[0]);
        let links: Vec<DAffine3> = parts
            .windows(2)
            .map(|w| DAffine3::from_mat3(w[0].2) * rigid(&w[1]))
            .collect();
        let pre_last = links.iter().fold(base, |f, l| f * *l);
        let end = pre_last
            .inverse()
            .transform_point3(placed[chain.end].world.translation);
        let target = match &chain.target {
            IkTarget::Point(v) => {
                self.sample(v, now, frame, &chain.path.key("target"), "ik target")?
            }
            IkTarget::Object(j) => placed[*j].world.translation,
        };
        let pose = ChainPose {
            base,
            links: &links,
            end,
        };
        if !(end.is_finite() && target.is_finite()) {
            return Err(self.eval_error(
                &chain.path,
                frame,
                now,
                "ik: the chain's end or target is not finite (a joint scaled to zero?)".into(),
            ));
        }
        Ok(solve_ik(&chain.joints, &pose, target, &chain.settings))
    }

    /// Object `i`'s own translate, rotation (as a matrix) and scale at this instant.
    fn local_parts(
        &self,
        i: usize,
        now: &Instant,
        frame: u64,
    ) -> Result<(DVec3, DMat3, DMat3), SceneError> {
        let o = &self.objects[i];
        let what = format!("object \"{}\"", o.name);
        let translate = match &o.translate {
            Some(t) => self.sample(t, now, frame, &o.path.key("translate"), &what)?,
            None => DVec3::ZERO,
        };
        let scale = match &o.scale {
            Some(s) => self.sample(s, now, frame, &o.path.key("scale"), &what)?,
            None => DVec3::ONE,
        };
        let rotation = match &o.rotate {
            RotationSpec::Rotation(r) => r
                .sample(now.t, now.frame, now.vars())
                .map_err(|e| self.value_error(&o.path.key("rotate"), frame, now, &what, e))?
                .matrix(),
            RotationSpec::Aim { .. } => unreachable!("IK joints are not aimed (checked at load)"),
        };
        Ok((translate, rotation, DMat3::from_diagonal(scale)))
    }
}
