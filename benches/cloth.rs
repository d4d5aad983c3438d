//! The cloth's costs (issue 16): the bake time per simulated second of a 40×24 and a 100×100
//! sheet (the drape's set-up: falling 1.4 m onto a ball and a floor, implicit Euler at one step
//! per 24 fps frame), and a deformed frame's BLAS by refit of the rest pose's tree against a
//! fresh build, for the drape's 41×41 sheet and a 100×100 one. Medians of alternating runs
//! (the machines are shared and noisy).
//!
//! Run with `cargo bench --bench cloth`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use glam::{DAffine3, DQuat, DVec3, Vec3};
use inbetween::geometry::mesh::deform::Deformable;
use inbetween::sim::cloth::bake::{Schedule, bake};
use inbetween::sim::cloth::step::Surroundings;
use inbetween::sim::cloth::{Cloth, ClothIntegrator, Stiffness};
use inbetween::sim::collide::Collider;

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort_unstable();
    v[v.len() / 2]
}

fn sheet(nx: u32, ny: u32) -> Cloth {
    let world_from_object = DAffine3::from_rotation_translation(
        DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2),
        DVec3::new(0.0, 1.4, 0.0),
    );
    let mut c = Cloth::grid(
        [2.0, 2.0 * (ny - 1) as f64 / (nx - 1) as f64],
        [nx, ny],
        0.2,
        Stiffness {
            stretch: 1000.0,
            shear: 500.0,
            bend: 10.0,
        },
        world_from_object,
    )
    .unwrap();
    c.damping = 0.001;
    c.air_damping = 0.1;
    c.thickness = 0.01;
    c.friction = 0.5;
    c.integrator = ClothIntegrator::ImplicitEuler;
    c
}

fn main() {
    let colliders = [
        Collider::Sphere {
            centre: DVec3::new(0.0, 0.45, 0.0),
            radius: 0.45,
        },
        Collider::plane(DVec3::ZERO, DVec3::Y).unwrap(),
    ];
    let around = Surroundings {
        gravity: DVec3::new(0.0, -9.81, 0.0),
        colliders: &colliders,
        obstacles: &[],
    };
    let seconds = 2;
    let schedule = Schedule {
        step: 1.0 / 24.0,
        interval: 1.0 / 24.0,
        first: 0,
        count: 24 * seconds + 1,
    };
    for (nx, ny, runs) in [(40, 24, 5), (41, 41, 3), (100, 100, 3)] {
        let cloth = sheet(nx, ny);
        let mut times = Vec::new();
        let mut baked = None;
        for _ in 0..runs {
            let start = Instant::now();
            baked = Some(black_box(bake(&cloth, around, schedule).unwrap()));
            times.push(start.elapsed());
        }
        let baked = baked.unwrap();
        println!(
            "bake {nx}x{ny} ({} particles, {} springs): {:.3} s per simulated second (median of {runs}, {seconds} s baked; largest CG iteration count {}, largest final relative residual {:.1e})",
            cloth.positions.len(),
            cloth.springs.len(),
            median(times).as_secs_f64() / seconds as f64,
            baked.max_cg_iterations,
            baked.max_cg_residual
        );
        // A deformed frame (1 s: draped over the ball) against the rest pose's tree.
        let rest: Vec<Vec3> = cloth.positions.iter().map(|p| p.as_vec3()).collect();
        let deformable = Deformable::new(&rest, cloth.triangles.clone()).unwrap();
        let frame: Vec<Vec3> = baked.sample(24).iter().map(|p| p.as_vec3()).collect();
        let (mut refit, mut rebuild) = (Vec::new(), Vec::new());
        for _ in 0..21 {
            let start = Instant::now();
            black_box(deformable.refit(black_box(&frame)).unwrap());
            refit.push(start.elapsed());
            let start = Instant::now();
            black_box(deformable.rebuild(black_box(&frame)).unwrap());
            rebuild.push(start.elapsed());
        }
        let (a, b) = (median(refit), median(rebuild));
        println!(
            "BLAS of a deformed {nx}x{ny} frame ({} triangles): refit {:.3} ms, rebuild {:.3} ms, refit/rebuild {:.2} (medians of 21 alternating)",
            cloth.triangles.len(),
            a.as_secs_f64() * 1e3,
            b.as_secs_f64() * 1e3,
            a.as_secs_f64() / b.as_secs_f64()
        );
    }
}
