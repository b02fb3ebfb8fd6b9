//! Same scenario, same commands, same seed: identical worlds, robot paths and frames
//! (with depth noise), however often it is run.

use lac_sim::collision::first_contact;
use lac_sim::{
    CameraConfig, PlanarPose, RenderedFrame, Renderer, Robot, Scenario, VelocityCommand,
};

/// Frames, robot poses (x, y, yaw) and fired events of one run.
struct Run {
    frames: Vec<RenderedFrame>,
    poses: Vec<(f64, f64, f64)>,
    events: Vec<String>,
}

/// Drives a fixed command sequence through a scenario, rendering at 10 Hz.
fn run(name: &str, seed: u64) -> Run {
    let s = Scenario::builtin(name).unwrap();
    let mut world = s.world.clone();
    let route = &s.routes[0];
    let mut robot = Robot::new(s.robot, route.start);
    let camera =
        CameraConfig { noise_std_m: 0.01, noise_quadratic: 0.002, seed, ..CameraConfig::default() };
    let renderer = Renderer::new(camera).unwrap();
    let mut frames = Vec::new();
    let mut poses = Vec::new();
    let dt = 0.02;
    for step in 0..600 {
        let t = step as f64 * dt;
        let turn = 0.3 * (0.7 * t).sin();
        robot.step(VelocityCommand::new(0.6, 0.0, turn), dt);
        world.step(dt, robot.pose());
        if step % 5 == 0 {
            frames.push(renderer.render_robot(&world, &robot, step as u64 / 5));
        }
        let p = robot.pose();
        poses.push((p.x, p.y, p.yaw));
        if first_contact(&world, p.position(), s.robot.radius, s.robot.height).is_some() {
            break;
        }
    }
    let events = world.fired_events().iter().map(|e| format!("{}@{}", e.name, e.time)).collect();
    Run { frames, poses, events }
}

#[test]
fn identical_runs_give_identical_frames_and_paths() {
    for name in ["danger_sign", "dynamic_door", "seated_chair"] {
        let a = run(name, 42);
        let b = run(name, 42);
        assert!(!a.frames.is_empty());
        assert_eq!(a.poses, b.poses, "{name}: robot path");
        assert_eq!(a.events, b.events, "{name}: events");
        assert_eq!(a.frames.len(), b.frames.len());
        for (fa, fb) in a.frames.iter().zip(&b.frames) {
            assert!(fa == fb, "{name}: frame {} differs", fa.seq);
        }
    }
}

#[test]
fn another_seed_changes_only_the_noise() {
    let a = run("dynamic_door", 1);
    let b = run("dynamic_door", 2);
    assert_eq!(a.poses, b.poses);
    assert_eq!(a.frames[3].rgb, b.frames[3].rgb);
    assert_eq!(a.frames[3].labels, b.frames[3].labels);
    assert_ne!(a.frames[3].depth_mm, b.frames[3].depth_mm);
}
