//! Closed-loop behaviour of the MPPI controller on simulated worlds: reaching a goal
//! through a gap in a wall without the footprint touching a lethal cell, staying within
//! limits on every command, and steering around a hazard-cost blob only because of the
//! hazard critic.

mod control_support;

use control_support::{World, drive, test_config};
use lac_edge::control::{Mppi, RobotState};

#[test]
fn reaches_goal_through_gap_in_wall_without_touching_lethal_cells() {
    // 8 m x 6 m; a wall at x = 4 with a 1.2 m gap centred on y = 4.4; start and goal on
    // the line y = 2, so the straight line hits the wall.
    let mut world = World::open(8.0, 6.0, 0.05);
    world.wall(3.9, 0.0, 4.1, 3.8);
    world.wall(3.9, 5.0, 4.1, 6.0);
    let start = RobotState::new(1.0, 2.0, 0.0);
    let goal = (7.0, 2.0);
    let cfg = test_config(400);
    // The reference path keeps 0.1 m of clearance beyond the footprint, as a planner on a
    // footprint-inflated map gives.
    let path = world.plan((start.x, start.y), goal, cfg.footprint_radius + 0.1, 0.0);
    for seed in 1..=3 {
        let mut mppi = Mppi::new(cfg.clone(), seed).unwrap();
        let run = drive(&mut mppi, &world, start, &path, goal, 0.15, 500);
        let last = run.states.last().unwrap();
        assert!(
            run.reached,
            "seed {seed}: did not reach the goal; ended at ({:.2}, {:.2})",
            last.x, last.y
        );
        assert!(
            run.min_clearance > 0.0,
            "seed {seed}: footprint touched a lethal cell: {:.3} m",
            run.min_clearance
        );
        assert!(run.limit_violations.is_empty(), "seed {seed}: {:?}", &run.limit_violations[..1]);
        // It really went through the gap.
        let crossing = run.states.iter().find(|s| s.x >= 4.0).expect("crossed the wall line");
        assert!(
            (3.8..5.0).contains(&crossing.y),
            "seed {seed}: crossed x = 4 at y = {:.2}",
            crossing.y
        );
    }
}

#[test]
fn follows_a_path_that_hugs_the_wall_like_an_uninflated_planner_gives() {
    // The reference path only avoids lethal cells themselves (cells next to the wall are
    // allowed), as D* Lite on the raw fused map plans: the controller must keep the
    // footprint off the wall and the corners on its own.
    let mut world = World::open(8.0, 6.0, 0.05);
    world.wall(3.9, 0.0, 4.1, 3.8);
    world.wall(3.9, 5.0, 4.1, 6.0);
    let start = RobotState::new(1.0, 2.0, 0.0);
    let goal = (7.0, 2.0);
    let cfg = test_config(400);
    let path = world.plan((start.x, start.y), goal, 0.05, 0.0);
    let mut mppi = Mppi::new(cfg, 4).unwrap();
    let run = drive(&mut mppi, &world, start, &path, goal, 0.15, 900);
    let last = run.states.last().unwrap();
    assert!(run.reached, "did not reach the goal; ended at ({:.2}, {:.2})", last.x, last.y);
    assert!(run.min_clearance > 0.0, "footprint touched a lethal cell: {:.3} m", run.min_clearance);
    assert!(run.limit_violations.is_empty(), "{:?}", &run.limit_violations[..1]);
}

#[test]
fn holonomic_model_reaches_goal_and_respects_limits() {
    let mut world = World::open(6.0, 4.0, 0.05);
    world.wall(2.9, 0.0, 3.1, 1.6);
    let start = RobotState::new(1.0, 1.0, 0.0);
    let goal = (5.0, 1.0);
    let mut cfg = test_config(400);
    cfg.model = lac_edge::control::MotionModel::Holonomic;
    let path = world.plan((start.x, start.y), goal, cfg.footprint_radius + 0.1, 0.0);
    let mut mppi = Mppi::new(cfg, 2).unwrap();
    let run = drive(&mut mppi, &world, start, &path, goal, 0.15, 500);
    assert!(run.reached);
    assert!(run.min_clearance > 0.0, "clearance {:.3}", run.min_clearance);
    assert!(run.limit_violations.is_empty(), "{:?}", &run.limit_violations[..1]);
}

/// Centre of the hazard blob: on the straight reference line, so the line crosses its peak
/// head-on (the symmetric case, where left and right detours cost the same).
const BLOB: (f64, f64) = (4.0, 2.0);
const BLOB_PEAK: f64 = 0.9;
const BLOB_SIGMA: f64 = 0.3;

/// An open run whose reference path is the straight line through a Gaussian hazard blob
/// (no lethal cell).
fn hazard_run(hazard_weight: f64, seed: u64) -> control_support::Run {
    let mut world = World::open(8.0, 4.0, 0.05);
    world.blob(BLOB.0, BLOB.1, BLOB_SIGMA, BLOB_PEAK);
    let start = RobotState::new(0.8, 2.0, 0.0);
    let goal = (7.2, 2.0);
    let path: Vec<(f64, f64)> = (0..=64).map(|i| (0.8 + i as f64 * 0.1, 2.0)).collect();
    let mut cfg = test_config(400);
    cfg.critics.hazard_weight = hazard_weight;
    let mut mppi = Mppi::new(cfg, seed).unwrap();
    drive(&mut mppi, &world, start, &path, goal, 0.15, 400)
}

#[test]
fn hazard_critic_steers_around_a_cost_blob_on_the_path() {
    let offset = BLOB.1 - 2.0;
    let straight_line_peak = BLOB_PEAK * (-offset * offset / (2.0 * BLOB_SIGMA * BLOB_SIGMA)).exp();
    let weight = lac_edge::control::MppiConfig::default().critics.hazard_weight;
    for seed in 1..=3 {
        let avoiding = hazard_run(weight, seed);
        assert!(
            avoiding.reached,
            "seed {seed}: with the hazard critic the robot did not reach the goal"
        );
        assert!(
            avoiding.max_cost < 0.3 * straight_line_peak,
            "seed {seed}: max cost under the robot {:.3} with the hazard critic",
            avoiding.max_cost
        );
        let ignoring = hazard_run(0.0, seed);
        assert!(
            ignoring.reached,
            "seed {seed}: without the hazard critic the robot did not reach the goal"
        );
        assert!(
            ignoring.max_cost > 0.8 * straight_line_peak,
            "seed {seed}: without the hazard critic the robot should drive through, max cost {:.3}",
            ignoring.max_cost
        );
    }
}

/// Final (distance to goal, |heading error|) after 300 periods towards a goal 1.2 m ahead
/// that asks for a quarter turn.
fn final_pose_error(
    model: lac_edge::control::MotionModel,
    heading_weight: f64,
    seed: u64,
) -> (f64, f64) {
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    let world = World::open(4.0, 3.0, 0.05);
    let mut cfg = test_config(400);
    cfg.model = model;
    cfg.critics.goal_heading_weight = heading_weight;
    let mut mppi = Mppi::new(cfg.clone(), seed).unwrap();
    let grid = world.grid();
    let goal = (2.2, 1.5, Some(FRAC_PI_2));
    let mut s = RobotState::new(1.0, 1.5, 0.0);
    for _ in 0..300 {
        let out = mppi.compute(s, &grid, &[], goal).unwrap();
        s = control_support::integrate(s, out.cmd, cfg.dt);
    }
    let yaw_error = ((s.yaw - FRAC_PI_2 + PI).rem_euclid(TAU) - PI).abs();
    ((s.x - goal.0).hypot(s.y - goal.1), yaw_error)
}

#[test]
fn goal_heading_critic_turns_the_robot_to_the_goal_yaw() {
    use lac_edge::control::MotionModel;
    let weight = lac_edge::control::MppiConfig::default().critics.goal_heading_weight;
    for model in [MotionModel::Unicycle, MotionModel::Holonomic] {
        for seed in 1..=2 {
            let (d, yaw) = final_pose_error(model, weight, seed);
            assert!(
                d < 0.2 && yaw < 0.15,
                "{model:?} seed {seed}: {d:.3} m, {yaw:.3} rad from the goal pose"
            );
        }
    }
    let (_, yaw) = final_pose_error(MotionModel::Unicycle, 0.0, 1);
    assert!(yaw > 0.5, "without the heading critic the yaw error should stay large, got {yaw:.3}");
}

#[test]
fn backs_out_when_starting_inside_the_inflated_zone_of_a_wall() {
    // Facing a wall 0.02 m short of the conservative collision margin: every rollout point
    // starts flagged, the goal is behind. Rollouts leaving the zone soonest cost least.
    let mut world = World::open(4.0, 3.0, 0.05);
    world.wall(1.9, 0.0, 2.1, 3.0);
    let cfg = test_config(400);
    let start = RobotState::new(1.58, 1.5, 0.0);
    let goal = (0.6, 1.5);
    let mut mppi = Mppi::new(cfg, 6).unwrap();
    let run = drive(&mut mppi, &world, start, &[(start.x, start.y), goal], goal, 0.15, 200);
    assert!(run.reached, "did not get away from the wall to the goal");
    assert!(run.min_clearance > 0.0, "footprint touched the wall: {:.3} m", run.min_clearance);
    assert!(run.limit_violations.is_empty(), "{:?}", &run.limit_violations[..1]);
}
