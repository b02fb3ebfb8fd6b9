//! The world stepper (the deterministic core of `lac-sim serve` and of the experiment)
//! against closed-form expectations: a unicycle
//! with 1 m/s^2 acceleration commanded at 0.5 m/s ramps for 0.5 s (0.125 m), cruises, and
//! ramps down for 0.5 s (0.125 m) once the watchdog drops the command.

use lac_sim::serve::CoreSnapshot;
use lac_sim::stepper::{StepperSettings, WorldStepper};
use lac_sim::{Scenario, VelocityCommand};

/// A room with a wall across it at x = 3 (face at 2.95); the robot starts at (1, 2)
/// facing +x.
const CORRIDOR: &str = r#"
name = "serve_corridor"
[world]
bounds = { min = [0.0, 0.0], max = [10.0, 4.0] }

[[walls]]
name = "blocking wall"
from = [3.0, 0.0]
to = [3.0, 4.0]
thickness = 0.1

[[routes]]
name = "through_wall"
start = { position = [1.0, 2.0], yaw_deg = 0.0 }
goal = [9.0, 2.0]
time_limit_s = 60.0

[[routes]]
name = "short"
start = { position = [1.0, 2.0], yaw_deg = 0.0 }
goal = [2.0, 2.0]
goal_tolerance = 0.2
time_limit_s = 60.0

[[routes]]
name = "hurry"
start = { position = [1.0, 2.0], yaw_deg = 0.0 }
goal = [2.0, 2.0]
goal_tolerance = 0.2
time_limit_s = 1.0
"#;

const FORWARD: VelocityCommand =
    VelocityCommand { stamp: 0.0, linear_x: 0.5, linear_y: 0.0, angular_z: 0.0 };

fn core(route: &str) -> WorldStepper {
    let scenario = Scenario::from_toml(CORRIDOR, "serve_corridor.toml").unwrap();
    let index = scenario.routes.iter().position(|r| r.name == route).unwrap();
    let settings = StepperSettings { physics_dt_s: 0.02, cmd_timeout_s: Some(0.5) };
    WorldStepper::new(&scenario, index, settings).unwrap()
}

/// Sends FORWARD every 0.2 s of simulated time while `t < until`, stepping to `end`.
fn drive(core: &mut WorldStepper, until: f64, end: f64) {
    let mut next_cmd = core.time();
    while core.time() + 1e-9 < end {
        if core.time() + 1e-9 >= next_cmd && core.time() + 1e-9 < until {
            let t = core.time();
            core.apply_command(FORWARD, t);
            next_cmd += 0.2;
        }
        core.step();
    }
}

#[test]
fn watchdog_stops_a_robot_whose_commands_stop() {
    let mut c = core("through_wall");
    c.apply_command(FORWARD, 0.0);
    c.advance_to(2.0, usize::MAX);
    let s = CoreSnapshot::of(&c);
    // 0.5 s ramp up under the command, 0.5 s ramp down after the watchdog.
    assert!((s.pose.x - 1.25).abs() < 0.01, "x = {}", s.pose.x);
    assert!(s.pose.y.abs() - 2.0 < 1e-9);
    assert_eq!(s.velocity.linear_x, 0.0);
    assert!(s.watchdog_stopped);
    assert!((s.last_cmd_age_s.unwrap() - 2.0).abs() < 1e-6);
    assert!(s.collisions.is_empty() && !s.finished);
}

#[test]
fn fresh_commands_keep_the_robot_moving() {
    let mut c = core("through_wall");
    // Last command at 1.8 s: driven until 2.3 s, then 0.5 s of ramp down.
    drive(&mut c, 1.9, 4.0);
    let x = c.robot().pose().x;
    assert!((x - (1.0 + 0.125 + 0.5 * 1.8 + 0.125)).abs() < 0.01, "x = {x}");
    assert_eq!(c.robot().velocity().linear_x, 0.0);
}

#[test]
fn a_collision_is_recorded_and_stops_the_robot() {
    let mut c = core("through_wall");
    drive(&mut c, 10.0, 10.0);
    let s = CoreSnapshot::of(&c);
    assert_eq!(s.collisions.len(), 1, "{:?}", s.collisions);
    let hit = &s.collisions[0];
    assert_eq!(hit.object, "blocking wall");
    // Footprint (radius 0.3) meets the wall face at x = 2.95: centre at 2.65, reached at
    // 0.5 + (2.65 - 1.125) / 0.5 = 3.55 s.
    assert!((hit.x - 2.65).abs() < 0.02, "x = {}", hit.x);
    assert!((hit.time_s - 3.55).abs() < 0.05, "t = {}", hit.time_s);
    assert!(s.halted && s.finished && !s.goal_reached);
    assert_eq!(s.velocity.linear_x, 0.0);
    // Commands no longer move it.
    let before = c.robot().pose();
    let t = c.time();
    c.apply_command(FORWARD, t);
    c.advance_to(t + 1.0, usize::MAX);
    assert_eq!(c.robot().pose(), before);
    assert_eq!(c.collisions().len(), 1);
}

#[test]
fn reaching_the_goal_is_recorded_with_its_time() {
    let mut c = core("short");
    drive(&mut c, 10.0, 3.0);
    let s = CoreSnapshot::of(&c);
    // Within 0.2 m of x = 2 at x = 1.8: 0.5 + (1.8 - 1.125) / 0.5 = 1.85 s.
    let t = s.goal_time_s.unwrap();
    assert!((t - 1.85).abs() < 0.03, "goal time {t}");
    assert!(s.goal_reached && s.finished && !s.timed_out && !s.halted);
}

#[test]
fn the_route_time_limit_sets_timed_out() {
    let mut c = core("hurry");
    c.advance_to(0.98, usize::MAX);
    assert!(!c.timed_out());
    c.advance_to(1.1, usize::MAX);
    let s = CoreSnapshot::of(&c);
    assert!(s.timed_out && s.finished && !s.goal_reached);
}

#[test]
fn advance_to_takes_whole_steps_and_bad_settings_are_rejected() {
    let mut c = core("through_wall");
    assert_eq!(c.advance_to(0.1, usize::MAX), 5);
    assert_eq!(c.advance_to(0.11, usize::MAX), 0);
    assert_eq!(c.advance_to(10.0, 3), 3);
    let scenario = Scenario::from_toml(CORRIDOR, "x").unwrap();
    assert!(WorldStepper::new(&scenario, 9, StepperSettings::default()).is_err());
    let bad = StepperSettings { physics_dt_s: 0.0, cmd_timeout_s: Some(0.5) };
    assert!(WorldStepper::new(&scenario, 0, bad).is_err());
    let bad = StepperSettings { physics_dt_s: 0.02, cmd_timeout_s: Some(f64::NAN) };
    assert!(WorldStepper::new(&scenario, 0, bad).is_err());
}

#[test]
fn without_a_timeout_the_latest_command_holds() {
    let scenario = Scenario::from_toml(CORRIDOR, "serve_corridor.toml").unwrap();
    let settings = StepperSettings { physics_dt_s: 0.02, cmd_timeout_s: None };
    let mut c = WorldStepper::new(&scenario, 0, settings).unwrap();
    c.apply_command(FORWARD, 0.0);
    c.advance_to(2.0, usize::MAX);
    assert!(!c.watchdog_stopped());
    assert_eq!(c.effective_command().linear_x, 0.5);
    // 0.5 s ramp (0.125 m), then 1.5 s at 0.5 m/s.
    let x = c.robot().pose().x;
    assert!((x - (1.0 + 0.125 + 0.75)).abs() < 0.01, "x = {x}");
}

#[test]
fn a_step_reports_its_contact_and_goal() {
    let mut c = core("through_wall");
    c.apply_command(FORWARD, 0.0);
    let contact = loop {
        let t = c.time();
        c.apply_command(FORWARD, t);
        if let Some(contact) = c.step().contact {
            break contact;
        }
        assert!(c.time() < 10.0, "no contact");
    };
    assert_eq!(contact.name, "blocking wall");
    assert_eq!(c.collisions()[0].time_s, c.time());
    assert!(c.step().contact.is_none(), "a halted robot reports its contact once");

    let mut c = core("short");
    let mut reached = 0;
    while !c.finished() {
        let t = c.time();
        c.apply_command(FORWARD, t);
        reached += usize::from(c.step().reached_goal);
    }
    assert_eq!(reached, 1);
    assert_eq!(c.goal_time(), Some(c.time()));
}
