//! Physics on its own (layer 1, beside `interp/`): rigid bodies with their mass properties,
//! three rotation integrators, static colliders with impacts solved inside the step, and the
//! bake into tracks that the scene samples with cubic Hermite interpolation. It knows nothing of
//! scenes, files or rendering, and depends on glam and `crate::interp` only (ARCHITECTURE.md:
//! Simulation).
//!
//! - [`inertia`]: volumes, centres of mass and principal moments of the analytic solids and of
//!   closed triangle meshes.
//! - [`rigid`]: the body state and one step of its motion (`explicit-euler`,
//!   `symplectic-euler`, `implicit-midpoint`).
//! - [`collide`]: static colliders (plane, sphere, box, mesh) and the first impact in a step.
//! - [`contact`]: restitution, Coulomb friction, resting contact.
//! - [`world`]: the world and body descriptions, limits and errors.
//! - [`bake`]: the fixed-step loop with impact events.
//! - [`rapier`]: contacts between bodies, the same world baked by rapier3d into the same
//!   tracks (the bake with the cargo feature `rapier`).
//! - [`particles`]: particle systems (emitters, exact flight, bounces) and their bake.
//! - [`cloth`]: cloth and ropes (mass-spring, implicit or symplectic Euler) and their bake.
//! - [`track`]: the baked samples and their C1 interpolation; energies and momenta.
//!
//! A ball dropped from 1 m onto a floor:
//!
//! ```
//! use glam::DVec3;
//! use inbetween::sim::collide::{Collider, CollisionShape};
//! use inbetween::sim::inertia::Solid;
//! use inbetween::sim::world::{Body, World};
//!
//! let mut world = World::new();
//! world.colliders.push(Collider::plane(DVec3::ZERO, DVec3::Y).unwrap());
//! let r = 0.1;
//! let mut ball = Body::new(1.0, Solid::Sphere { radius: r }.principal_moments(1.0).unwrap());
//! ball.shape = Some(CollisionShape::Sphere { radius: r });
//! ball.position = DVec3::new(0.0, 1.0 + r, 0.0);
//! ball.restitution = 0.8;
//! world.bodies.push(ball);
//! let tracks = world.bake(10.0).unwrap();
//! let (p, _q) = tracks[0].sample(9.5);
//! assert_eq!(p.y, r); // at rest on the floor, exactly
//! ```

pub mod bake;
pub mod cloth;
pub mod collide;
pub mod contact;
pub mod ik;
pub mod inertia;
pub mod particles;
pub mod rapier;
pub mod rigid;
pub mod track;
pub mod world;
