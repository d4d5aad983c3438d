use super::*;
use crate::interp::rotation::angle_between;

/// A three-joint arm along +Y: a shoulder at the origin, bones of 1.0, 0.8 and 0.5.
fn arm() -> (Vec<Joint>, Vec<DAffine3>, DVec3) {
    let joints = vec![Joint::default(); 3];
    let links = vec![
        DAffine3::from_translation(DVec3::new(0.0, 1.0, 0.0)),
        DAffine3::from_translation(DVec3::new(0.0, 0.8, 0.0)),
    ];
    (joints, links, DVec3::new(0.0, 0.5, 0.0))
}

fn settings(solver: IkSolver, max_iterations: usize, tolerance: f64) -> IkSettings {
    IkSettings {
        solver,
        max_iterations,
        tolerance,
    }
}

fn pose(links: &[DAffine3], end: DVec3) -> ChainPose<'_> {
    ChainPose {
        base: DAffine3::IDENTITY,
        links,
        end,
    }
}

/// The joints' origins and the end, in world, for a solution.
fn points(links: &[DAffine3], end: DVec3, rot: &[DQuat]) -> (Vec<DVec3>, DVec3) {
    let mut f = DAffine3::IDENTITY;
    let mut origins = Vec::new();
    for (j, q) in rot.iter().enumerate() {
        if j > 0 {
            f *= links[j - 1];
        }
        f *= DAffine3::from_quat(*q);
        origins.push(f.translation);
    }
    (origins, f.transform_point3(end))
}

#[test]
fn a_reachable_target_is_reached_by_every_solver() {
    let (joints, links, end) = arm();
    let target = DVec3::new(0.9, 1.1, 0.4);
    for (solver, tol, budget) in [
        (IkSolver::DampedLeastSquares, 1e-6, 100),
        (IkSolver::JacobianTranspose, 1e-3, 2000),
        (IkSolver::Ccd, 1e-3, 200),
    ] {
        let sol = solve(
            &joints,
            &pose(&links, end),
            target,
            &settings(solver, budget, tol),
        );
        let (_, reached) = points(&links, end, &sol.rotations);
        println!(
            "{solver}: {} iterations, residual {:.2e}",
            sol.iterations, sol.residual
        );
        assert!(
            (reached - target).length() <= tol,
            "{solver}: {}",
            sol.residual
        );
        assert!((sol.residual - (reached - target).length()).abs() < 1e-12);
        assert!(sol.iterations < budget, "{solver} used its whole budget");
    }
}

#[test]
fn a_target_moving_on_a_circle_is_followed_without_jumps() {
    let (joints, links, end) = arm();
    for solver in IkSolver::ALL {
        let tol = if solver == IkSolver::DampedLeastSquares {
            1e-6
        } else {
            1e-3
        };
        let budget = if solver == IkSolver::JacobianTranspose {
            5000
        } else {
            500
        };
        let mut previous: Option<Vec<DQuat>> = None;
        let mut worst_jump: f64 = 0.0;
        let mut worst_residual: f64 = 0.0;
        for f in 0..48 {
            let a = std::f64::consts::TAU * f as f64 / 48.0;
            let target = DVec3::new(0.2 + 0.8 * a.cos(), 1.4, 0.8 * a.sin());
            let sol = solve(
                &joints,
                &pose(&links, end),
                target,
                &settings(solver, budget, tol),
            );
            assert!(sol.residual <= tol, "{solver} frame {f}: {}", sol.residual);
            worst_residual = worst_residual.max(sol.residual);
            if let Some(prev) = &previous {
                for (p, q) in prev.iter().zip(&sol.rotations) {
                    worst_jump = worst_jump.max(angle_between(*p, *q));
                }
            }
            previous = Some(sol.rotations);
        }
        println!(
            "{solver}: circle at 24 fps, worst residual {worst_residual:.2e}, largest joint step {:.2}°",
            worst_jump.to_degrees()
        );
        assert!(
            worst_jump < 30f64.to_radians(),
            "{solver}: {}°",
            worst_jump.to_degrees()
        );
    }
}

#[test]
fn an_unreachable_target_stretches_the_chain_towards_it() {
    let (joints, links, end) = arm();
    let target = DVec3::new(3.0, -1.0, 2.0);
    for solver in IkSolver::ALL {
        let sol = solve(
            &joints,
            &pose(&links, end),
            target,
            &settings(solver, 5000, 1e-9),
        );
        let (origins, reached) = points(&links, end, &sol.rotations);
        let mut worst: f64 = 0.0;
        for o in &origins {
            let (a, b) = ((reached - *o).normalize(), (target - *o).normalize());
            worst = worst.max(a.angle_between(b));
        }
        println!("{solver}: unreachable, worst joint-to-end angle off the target {worst:.2e} rad");
        assert!(worst < 1e-4, "{solver}: {worst}");
        assert!(
            ((reached - origins[0]).length() - 2.3).abs() < 1e-6,
            "not straight"
        );
    }
}

#[test]
fn a_target_at_full_stretch_makes_no_nan() {
    let (joints, links, end) = arm();
    // Straight up at exactly the full reach: the rest pose is singular there.
    for target in [
        DVec3::new(0.0, 2.3, 0.0),
        DVec3::new(0.0, 2.3 + 1e-12, 0.0),
        DVec3::ZERO,
    ] {
        for solver in IkSolver::ALL {
            let sol = solve(
                &joints,
                &pose(&links, end),
                target,
                &settings(solver, 200, 1e-9),
            );
            assert!(sol.rotations.iter().all(|q| q.is_finite()), "{solver}");
            assert!(sol.residual.is_finite());
        }
    }
    // Full stretch sideways: reached through the singularity, to the damping's accuracy.
    let target = DVec3::new(2.3, 0.0, 0.0);
    let sol = solve(
        &joints,
        &pose(&links, end),
        target,
        &settings(IkSolver::DampedLeastSquares, 1000, 1e-9),
    );
    assert!(sol.rotations.iter().all(|q| q.is_finite()));
    // Gauss–Newton's linear model cannot see the stretch, so the last bend goes slowly there.
    println!(
        "full stretch sideways: residual {:.2e} after {} iterations",
        sol.residual, sol.iterations
    );
    assert!(sol.residual < 1e-2, "{}", sol.residual);
}

#[test]
fn hinge_limits_hold() {
    let (_, links, end) = arm();
    let lim = (-0.3, 0.7);
    let joints: Vec<Joint> = (0..3)
        .map(|_| Joint {
            hinge: Some(Hinge {
                axis: DVec3::Z,
                limits: Some(lim),
            }),
        })
        .collect();
    // Far to the right: every hinge wants more than its limit allows (negative about Z).
    let target = DVec3::new(2.0, 0.3, 0.0);
    for solver in IkSolver::ALL {
        let sol = solve(
            &joints,
            &pose(&links, end),
            target,
            &settings(solver, 300, 1e-9),
        );
        for (j, (&a, q)) in sol.angles.iter().zip(&sol.rotations).enumerate() {
            assert!(
                a >= lim.0 - 1e-9 && a <= lim.1 + 1e-9,
                "{solver} joint {j}: {a}"
            );
            // The rotation is the angle about the axis.
            let (axis, angle) = q.to_axis_angle();
            let signed = if axis.dot(DVec3::Z) < 0.0 {
                -angle
            } else {
                angle
            };
            let signed = if q.w < 0.0 {
                signed - std::f64::consts::TAU
            } else {
                signed
            };
            assert!(
                (signed.rem_euclid(std::f64::consts::TAU) - a.rem_euclid(std::f64::consts::TAU))
                    .abs()
                    < 1e-9
                    || angle < 1e-12
            );
        }
        assert!(
            sol.angles.iter().any(|&a| (a - lim.0).abs() < 1e-12),
            "{solver}: no limit reached {:?}",
            sol.angles
        );
    }
}

#[test]
fn hinges_reach_a_target_in_their_plane() {
    let (_, links, end) = arm();
    let joints: Vec<Joint> = (0..3)
        .map(|_| Joint {
            hinge: Some(Hinge {
                axis: DVec3::Z,
                limits: None,
            }),
        })
        .collect();
    let target = DVec3::new(-1.2, 1.3, 0.0);
    for solver in IkSolver::ALL {
        let tol = if solver == IkSolver::DampedLeastSquares {
            1e-6
        } else {
            1e-3
        };
        let sol = solve(
            &joints,
            &pose(&links, end),
            target,
            &settings(solver, 5000, tol),
        );
        assert!(sol.residual <= tol, "{solver}: {}", sol.residual);
    }
}

#[test]
fn solver_names_are_the_scene_files() {
    assert_eq!(
        IkSolver::NAMES,
        ["jacobian-transpose", "damped-least-squares", "ccd"]
    );
    assert_eq!(IkSolver::default(), IkSolver::DampedLeastSquares);
}
