//! Contacts between bodies (`[simulation] engine = "rapier"`): the same [`World`] (step,
//! gravity, static colliders, bodies with their mass properties and initial states) handed to
//! rapier3d, stepped at the world's fixed step from t = 0, and baked into the same
//! [`BodyTrack`]s as our own engine ([`super::bake`]), so that the scene samples them the same
//! way (ARCHITECTURE.md: Simulation). The descriptions ([`ContactShape`], [`RapierError`]) are
//! always compiled, so a scene can be checked the same way in every build; `bake` (and the
//! rapier3d dependency) only with the cargo feature `rapier`.
//!
//! What maps onto what:
//! - a [`Body`] becomes a dynamic rigid body whose frame is the body frame (origin at the
//!   centre of mass, axes the principal axes), with the body's `mass` and principal `inertia`
//!   as its mass properties (its colliders have zero density, so rapier adds nothing of its
//!   own), its initial pose, velocity and angular velocity (world), and gyroscopic forces on;
//! - its [`ContactShape`] becomes the body's one collider, placed in the body frame, with the
//!   body's restitution and friction. Two bodies in contact use the mean of their
//!   coefficients; a body against a static collider uses its own (the static colliders carry
//!   zero coefficients combined by the larger value, which wins over the mean);
//! - `linear_drag` `c₁` becomes rapier's linear damping `c₁ / m` (the same `−c₁ v` force,
//!   integrated implicitly: `v ← v / (1 + h c₁/m)`); `quadratic_drag`, `force` and `torque` are
//!   user forces held constant over each step (the drag from the velocity at the step's start,
//!   the force and torque sampled at the step's middle). A body with a force or a torque never
//!   sleeps;
//! - the static [`Collider`]s are colliders of one fixed body: a plane is a half-space, a
//!   sphere a ball, a box a cuboid, a mesh a triangle mesh;
//! - the body's `integrator` is not used: rapier integrates every body its own way
//!   ([`SUBSTEPS`] substeps of symplectic Euler per step, the contacts solved by projected
//!   Gauss–Seidel with soft constraints in each); the scene loader refuses the key rather than
//!   ignore it.
//!
//! rapier3d computes in `f32`; everything crosses the boundary as `f32` in and `f64` out (its
//! glam, 0.33, is not ours, 0.34, so values cross as arrays). A sample is stored at every step
//! boundary `k h` (computed, not accumulated): the centre of mass, the orientation (normalized
//! in `f64`), the velocity and the world angular velocity, so the track's cubic Hermite passes
//! through every step's state with its velocities. Contacts in rapier change velocities inside a
//! step without an event time, so between two samples the motion is the Hermite curve, not a
//! parabola with a kink; at a frame rate below the step rate this is invisible.
//!
//! Resting contact: rapier lets a resting body sink into what holds it by up to its allowed
//! linear error ([`ALLOWED_LINEAR_ERROR`], 5 mm with the length unit of 1 m), so a box at rest
//! on a plane sits up to that much below its half height.
//!
//! Determinism: rapier3d is built with `enhanced-determinism` (libm maths in simba and parry)
//! and without its `parallel` feature, and the bake is one sequential loop, so the same world
//! gives bit-identical tracks on every run and whatever the thread count of the renderer. Nothing
//! in the loop allocates on our side beyond the tracks, reserved up front; rapier's own
//! bookkeeping (contact manifolds, islands) is its business.

use glam::DVec3;
use thiserror::Error;

use super::world::SimError;

#[cfg(feature = "rapier")]
pub use engine::bake;

/// How far (m) rapier lets a resting body sink into what holds it (its
/// `normalized_allowed_linear_error` with a length unit of 1 m).
pub const ALLOWED_LINEAR_ERROR: f64 = 0.005;

/// The substeps rapier takes per step (its default `num_solver_iterations`, kept): each a
/// symplectic Euler step of `h / SUBSTEPS` with the contacts solved in it.
pub const SUBSTEPS: usize = 4;

/// What a body collides by under rapier, in its body frame (origin at the centre of mass, axes
/// along the principal axes), m.
#[derive(Debug, Clone, PartialEq)]
pub enum ContactShape {
    /// A ball centred at the centre of mass.
    Ball { radius: f64 },
    /// A box centred at the centre of mass, along the body axes.
    Cuboid { half_extents: DVec3 },
    /// A cylinder about the body's y axis, centred at `centre`.
    Cylinder {
        radius: f64,
        half_height: f64,
        centre: DVec3,
    },
    /// A cone about the body's y axis, its apex towards +y, centred (half way from base to
    /// apex) at `centre`.
    Cone {
        radius: f64,
        half_height: f64,
        centre: DVec3,
    },
    /// The convex hull of these points (at least 4, not all in one plane).
    ConvexHull { points: Vec<DVec3> },
}

/// Why a world cannot be handed to rapier (besides [`World::validate`]'s reasons).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RapierError {
    #[error("{shapes} contact shapes for {bodies} bodies: give one (or `None`) per body")]
    ShapeCount { shapes: usize, bodies: usize },
    #[error("body {index}: bad {what}")]
    Shape { index: usize, what: &'static str },
    #[error("collider {index}: rapier cannot make a triangle mesh of it ({reason})")]
    Mesh { index: usize, reason: String },
    #[error(transparent)]
    Sim(#[from] SimError),
}

impl ContactShape {
    /// Checks the sizes (positive and finite) and a hull's points (finite, spanning a volume);
    /// `index` names the body in the error. `bake` checks every shape with it.
    pub fn validate(&self, index: usize) -> Result<(), RapierError> {
        let bad = |what| Err(RapierError::Shape { index, what });
        let positive = |v: f64| v > 0.0 && v.is_finite();
        match self {
            ContactShape::Ball { radius } if !positive(*radius) => bad("ball radius"),
            ContactShape::Cuboid { half_extents: h }
                if !(positive(h.x) && positive(h.y) && positive(h.z)) =>
            {
                bad("cuboid half extents")
            }
            ContactShape::Cylinder {
                radius,
                half_height,
                centre,
            }
            | ContactShape::Cone {
                radius,
                half_height,
                centre,
            } if !(positive(*radius) && positive(*half_height) && centre.is_finite()) => {
                bad("cylinder or cone size")
            }
            ContactShape::ConvexHull { points } if !points.iter().all(|p| p.is_finite()) => {
                bad("convex hull point (not finite)")
            }
            ContactShape::ConvexHull { points } if !spans_a_volume(points) => {
                bad("convex hull (fewer than 4 points, or all in one plane)")
            }
            _ => Ok(()),
        }
    }
}

/// Whether `points` hold 4 that are not in one plane (to a billionth of their extent): the
/// farthest point from the first, the farthest from that line, the farthest from that plane.
fn spans_a_volume(points: &[DVec3]) -> bool {
    let Some(&a) = points.first() else {
        return false;
    };
    let farthest = |f: &dyn Fn(DVec3) -> f64| {
        points
            .iter()
            .copied()
            .max_by(|p, q| f(*p).total_cmp(&f(*q)))
            .unwrap_or(a)
    };
    let b = farthest(&|p| (p - a).length_squared());
    let extent = (b - a).length();
    if !(extent > 0.0) {
        return false;
    }
    let ab = (b - a) / extent;
    let c = farthest(&|p| (p - a).cross(ab).length_squared());
    let n = (c - a).cross(ab);
    if !(n.length() > 1e-9 * extent) {
        return false;
    }
    let n = n.normalize();
    let d = farthest(&|p| (p - a).dot(n).abs());
    (d - a).dot(n).abs() > 1e-9 * extent
}

/// The adapter proper: rapier3d's world built from ours, stepped and recorded.
#[cfg(feature = "rapier")]
mod engine {
    use glam::{DQuat, DVec3};
    use rapier3d::math::{Pose, Rotation, Vector};
    use rapier3d::prelude::{
        CoefficientCombineRule, ColliderBuilder, MassProperties, PhysicsWorld, RigidBodyBuilder,
        RigidBodyHandle, SharedShape,
    };

    use super::super::collide::Collider;
    use super::super::track::{BodyTrack, Sample};
    use super::super::world::{Body, World};
    use super::{ContactShape, RapierError, SUBSTEPS};

    fn v32(v: DVec3) -> Vector {
        Vector::new(v.x as f32, v.y as f32, v.z as f32)
    }

    fn v64(v: Vector) -> DVec3 {
        DVec3::new(v.x as f64, v.y as f64, v.z as f64)
    }

    fn q32(q: DQuat) -> Rotation {
        let q = q.normalize();
        Rotation::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32).normalize()
    }

    fn q64(q: Rotation) -> DQuat {
        DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64).normalize()
    }

    impl ContactShape {
        /// rapier's collider for the shape, placed in the body frame.
        fn builder(&self, index: usize) -> Result<ColliderBuilder, RapierError> {
            Ok(match self {
                ContactShape::Ball { radius } => ColliderBuilder::ball(*radius as f32),
                ContactShape::Cuboid { half_extents: h } => {
                    ColliderBuilder::cuboid(h.x as f32, h.y as f32, h.z as f32)
                }
                ContactShape::Cylinder {
                    radius,
                    half_height,
                    centre,
                } => ColliderBuilder::cylinder(*half_height as f32, *radius as f32)
                    .translation(v32(*centre)),
                ContactShape::Cone {
                    radius,
                    half_height,
                    centre,
                } => ColliderBuilder::cone(*half_height as f32, *radius as f32)
                    .translation(v32(*centre)),
                ContactShape::ConvexHull { points } => {
                    let points: Vec<Vector> = points.iter().map(|&p| v32(p)).collect();
                    ColliderBuilder::convex_hull(&points).ok_or(RapierError::Shape {
                        index,
                        what: "convex hull (fewer than 4 points, or all in one plane)",
                    })?
                }
            })
        }
    }

    /// A static collider as rapier's, in world space.
    fn static_collider(c: &Collider, index: usize) -> Result<ColliderBuilder, RapierError> {
        Ok(match c {
            Collider::Plane { point, normal } => {
                ColliderBuilder::new(SharedShape::halfspace(v32(*normal))).translation(v32(*point))
            }
            Collider::Sphere { centre, radius } => {
                ColliderBuilder::ball(*radius as f32).translation(v32(*centre))
            }
            Collider::Box {
                centre,
                rotation,
                half_extents: h,
            } => ColliderBuilder::cuboid(h.x as f32, h.y as f32, h.z as f32)
                .position(Pose::from_parts(v32(*centre), q32(*rotation))),
            Collider::Mesh(mesh) => {
                let triangles = mesh.triangles();
                let mut vertices = Vec::with_capacity(3 * triangles.len());
                let mut indices = Vec::with_capacity(triangles.len());
                for t in triangles {
                    let k = vertices.len() as u32;
                    vertices.extend(t.iter().map(|&v| v32(v)));
                    indices.push([k, k + 1, k + 2]);
                }
                ColliderBuilder::trimesh(vertices, indices).map_err(|e| RapierError::Mesh {
                    index,
                    reason: e.to_string(),
                })?
            }
        }
        .friction(0.0)
        .restitution(0.0)
        .friction_combine_rule(CoefficientCombineRule::Max)
        .restitution_combine_rule(CoefficientCombineRule::Max))
    }

    /// The dynamic rigid body of `body`.
    fn rigid_body(body: &Body) -> RigidBodyBuilder {
        let mass = body.mass as f32;
        RigidBodyBuilder::dynamic()
            .pose(Pose::from_parts(v32(body.position), q32(body.orientation)))
            .linvel(v32(body.velocity))
            .angvel(v32(body.angular_velocity))
            .additional_mass_properties(MassProperties::new(Vector::ZERO, mass, v32(body.inertia)))
            .linear_damping((body.linear_drag / body.mass) as f32)
            .gyroscopic_forces_enabled(true)
            .can_sleep(body.force.is_none() && body.torque.is_none())
    }

    /// Bakes `world` with rapier from t = 0 to `t_end` (the last sample at the first step boundary
    /// at or after `t_end`), `shapes[i]` being what `world.bodies[i]` collides by (`None`: nothing,
    /// it flies through everything). The bodies' own `shape` ([`super::collide::CollisionShape`])
    /// and `integrator` are not used. Errors: [`World::validate`]'s, a shape count that is not the
    /// body count, a bad shape (a size not positive, a degenerate hull) or a mesh collider rapier
    /// cannot take.
    pub fn bake(
        world: &World,
        shapes: &[Option<ContactShape>],
        t_end: f64,
    ) -> Result<Vec<BodyTrack>, RapierError> {
        let steps = world.validate(t_end)?;
        if shapes.len() != world.bodies.len() {
            return Err(RapierError::ShapeCount {
                shapes: shapes.len(),
                bodies: world.bodies.len(),
            });
        }
        let h = world.step;
        let mut physics = PhysicsWorld::new();
        physics.gravity = v32(world.gravity);
        physics.integration_parameters.dt = h as f32;
        physics.integration_parameters.num_solver_iterations = SUBSTEPS;
        let ground = physics.insert_body(RigidBodyBuilder::fixed());
        for (k, c) in world.colliders.iter().enumerate() {
            physics.insert_collider(static_collider(c, k)?, Some(ground));
        }
        let mut handles: Vec<RigidBodyHandle> = Vec::with_capacity(world.bodies.len());
        for (k, (body, shape)) in world.bodies.iter().zip(shapes).enumerate() {
            let handle = physics.insert_body(rigid_body(body));
            if let Some(shape) = shape {
                shape.validate(k)?;
                let collider = shape
                    .builder(k)?
                    .density(0.0)
                    .friction(body.friction as f32)
                    .restitution(body.restitution as f32);
                physics.insert_collider(collider, Some(handle));
            }
            handles.push(handle);
        }
        let mut tracks: Vec<BodyTrack> = world
            .bodies
            .iter()
            .map(|b| BodyTrack {
                samples: Vec::with_capacity(steps as usize + 1),
                mass: b.mass,
                inertia: b.inertia,
                gravity: world.gravity,
            })
            .collect();
        let record = |physics: &PhysicsWorld, tracks: &mut [BodyTrack], t: f64| {
            for (track, &handle) in tracks.iter_mut().zip(&handles) {
                let rb = &physics.bodies[handle];
                track.samples.push(Sample {
                    t,
                    position: v64(rb.translation()),
                    orientation: q64(*rb.rotation()),
                    velocity: v64(rb.linvel()),
                    angular_velocity: v64(rb.angvel()),
                });
            }
        };
        record(&physics, &mut tracks, 0.0);
        for k in 0..steps {
            let t = k as f64 * h;
            for (body, &handle) in world.bodies.iter().zip(&handles) {
                if body.quadratic_drag == 0.0 && body.force.is_none() && body.torque.is_none() {
                    continue;
                }
                let rb = &mut physics.bodies[handle];
                let v = v64(rb.linvel());
                let mut force = -body.quadratic_drag * v.length() * v;
                if let Some(f) = &body.force {
                    force += f(t + 0.5 * h);
                }
                let torque = body.torque.as_ref().map_or(DVec3::ZERO, |f| f(t + 0.5 * h));
                rb.reset_forces(false);
                rb.reset_torques(false);
                let wake = body.force.is_some() || body.torque.is_some();
                rb.add_force(v32(force), wake);
                rb.add_torque(v32(torque), wake);
            }
            physics.step();
            record(&physics, &mut tracks, (k + 1) as f64 * h);
        }
        Ok(tracks)
    }
}

#[cfg(all(test, feature = "rapier"))]
mod tests {
    use super::super::world::{Body, World};
    use super::*;

    fn cube(half: f64, y: f64) -> (Body, Option<ContactShape>) {
        let mass = 1.0;
        let i = mass * (2.0 * half) * (2.0 * half) / 6.0;
        let mut b = Body::new(mass, DVec3::splat(i));
        b.position = DVec3::new(0.0, y, 0.0);
        (
            b,
            Some(ContactShape::Cuboid {
                half_extents: DVec3::splat(half),
            }),
        )
    }

    #[test]
    fn the_documented_allowance_and_substeps_are_rapiers_defaults() {
        let p = rapier3d::prelude::IntegrationParameters::default();
        assert_eq!(p.allowed_linear_error(), ALLOWED_LINEAR_ERROR as f32);
        assert_eq!(p.num_solver_iterations, SUBSTEPS);
    }

    #[test]
    fn a_free_body_moves_on_its_parabola() {
        let mut world = World::new();
        let (mut b, _) = cube(0.5, 10.0);
        b.velocity = DVec3::new(1.0, 2.0, 0.0);
        world.bodies.push(b);
        let tracks = bake(&world, &[None], 1.0).unwrap();
        let last = tracks[0].samples.last().unwrap();
        assert!((last.t - 1.0).abs() < 1e-9);
        // rapier takes SUBSTEPS substeps of symplectic Euler per step: after n of length
        // h' = h / SUBSTEPS, y = y0 + v0 t − g t (t + h') / 2.
        let t = last.t;
        let sub = world.step / SUBSTEPS as f64;
        let y = 10.0 + 2.0 * t - 9.81 * t * (t + sub) / 2.0;
        assert!(
            (last.position.y - y).abs() < 1e-4,
            "{} {y}",
            last.position.y
        );
        assert!((last.position.x - t).abs() < 1e-5);
    }

    #[test]
    fn a_shape_per_body_is_required_and_sizes_are_checked() {
        let mut world = World::new();
        world.bodies.push(cube(0.5, 1.0).0);
        assert!(matches!(
            bake(&world, &[], 1.0),
            Err(RapierError::ShapeCount { .. })
        ));
        let bad = ContactShape::Ball { radius: -1.0 };
        assert!(matches!(
            bake(&world, &[Some(bad)], 1.0),
            Err(RapierError::Shape { index: 0, .. })
        ));
        let flat = ContactShape::ConvexHull {
            points: vec![DVec3::ZERO, DVec3::X, DVec3::Z, DVec3::new(1.0, 0.0, 1.0)],
        };
        assert!(matches!(
            bake(&world, &[Some(flat)], 1.0),
            Err(RapierError::Shape { index: 0, .. })
        ));
        let tetrahedron = ContactShape::ConvexHull {
            points: vec![DVec3::ZERO, DVec3::X, DVec3::Z, DVec3::new(0.2, 1e-3, 0.2)],
        };
        assert!(bake(&world, &[Some(tetrahedron)], 0.1).is_ok());
        let flat = ContactShape::ConvexHull {
            points: vec![DVec3::ZERO, DVec3::X, DVec3::Z],
        };
        assert!(matches!(
            bake(&world, &[Some(flat)], 1.0),
            Err(RapierError::Shape { index: 0, .. })
        ));
    }
}
