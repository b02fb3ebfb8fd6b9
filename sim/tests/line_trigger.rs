//! The line-crossing trigger in a world against hand-computed step counts (crossing either
//! way fires at the end of the crossing step, a step that jumps the line fires, parallel
//! motion and passing beyond the segment's ends do not, it fires once), and scenario
//! files in the format before it (proximity triggers) loading and firing as they did.

mod common;

use common::scenario;
use lac_sim::{Pose2, Scenario, Trigger, Vec2, World};

/// A segment across x = 3.01 from y = 0 to y = 4, opening a box.
const LINE: &str = r#"
[[objects]]
name = "box"
label = "box"
shape = { type = "box", size = [0.5, 0.5] }
position = [20.0, 20.0]
z = [0.0, 1.0]
color = [1, 2, 3]

[[events]]
name = "crossed"
trigger = { type = "robot_crosses", from = [3.01, 0.0], to = [3.01, 4.0] }

[[events.actions]]
type = "hide"
object = "box"
"#;

const DT: f64 = 0.05;

fn line_world() -> World {
    scenario(LINE).world
}

/// Steps the world with the robot at `p(k)` at the end of step k = 1..=steps, starting
/// from `p(0)`; returns the times of fired events.
fn drive(w: &mut World, steps: usize, p: impl Fn(usize) -> Vec2) -> Vec<f64> {
    w.place_robot(p(0));
    let mut fired = Vec::new();
    for k in 1..=steps {
        let at = p(k);
        fired.extend(w.step(DT, Pose2::new(at.x, at.y, 0.0)).into_iter().map(|e| e.time));
    }
    fired
}

#[test]
fn crossing_eastward_fires_at_the_end_of_the_crossing_step() {
    // x = 1 + 0.025 k (0.5 m/s): first at or past 3.01 at k = ceil(2.01 / 0.025) = 81.
    let mut w = line_world();
    let fired = drive(&mut w, 200, |k| Vec2::new(1.0 + 0.025 * k as f64, 2.0));
    assert_eq!(fired.len(), 1, "fires once although the robot drives on: {fired:?}");
    assert!((fired[0] - 81.0 * DT).abs() < 1e-9, "fired at {}", fired[0]);
    assert!(!w.object(w.find("box").unwrap()).unwrap().visible, "its action ran");
}

#[test]
fn crossing_westward_fires_too() {
    // x = 5 - 0.025 k: first at or past 3.01 going west at k = ceil(1.99 / 0.025) = 80.
    let mut w = line_world();
    let fired = drive(&mut w, 200, |k| Vec2::new(5.0 - 0.025 * k as f64, 0.7));
    assert_eq!(fired.len(), 1);
    assert!((fired[0] - 80.0 * DT).abs() < 1e-9, "fired at {}", fired[0]);
}

#[test]
fn crossing_far_from_any_point_of_interest_fires() {
    // Near the segment's north end, 2 m from its middle.
    let mut w = line_world();
    let fired = drive(&mut w, 200, |k| Vec2::new(1.0 + 0.025 * k as f64, 3.99));
    assert_eq!(fired.len(), 1);
}

#[test]
fn a_step_that_jumps_over_the_line_fires() {
    // One step from x = 1 to x = 6: neither end is within 1.9 m of the line.
    let mut w = line_world();
    let fired = drive(&mut w, 1, |k| Vec2::new(if k == 0 { 1.0 } else { 6.0 }, 1.5));
    assert_eq!(fired, vec![DT]);
    // A diagonal jump across as well.
    let mut w = line_world();
    let fired =
        drive(&mut w, 1, |k| if k == 0 { Vec2::new(0.5, 3.5) } else { Vec2::new(5.5, 0.5) });
    assert_eq!(fired, vec![DT]);
}

#[test]
fn parallel_motion_and_passing_beyond_the_ends_do_not_fire() {
    // Alongside the line, 1 cm off, the whole length and beyond.
    let mut w = line_world();
    assert!(drive(&mut w, 240, |k| Vec2::new(3.0, -1.0 + 0.025 * k as f64)).is_empty());
    // Across the line's extension north and south of the segment.
    let mut w = line_world();
    assert!(drive(&mut w, 200, |k| Vec2::new(1.0 + 0.025 * k as f64, 4.05)).is_empty());
    let mut w = line_world();
    assert!(drive(&mut w, 200, |k| Vec2::new(1.0 + 0.025 * k as f64, -0.05)).is_empty());
    // Standing still next to it.
    let mut w = line_world();
    w.advance_to(10.0, Pose2::new(3.0, 2.0, 0.0), DT);
    assert!(w.fired_events().is_empty());
}

#[test]
fn touching_the_line_fires() {
    // Driving up to the segment's south end and stopping on it.
    let mut w = line_world();
    let fired = drive(&mut w, 100, |k| Vec2::new((2.01 + 0.025 * k as f64).min(3.01), 0.0));
    assert_eq!(fired.len(), 1);
    assert!((fired[0] - 40.0 * DT).abs() < 1e-9, "fired at {}", fired[0]);
}

#[test]
fn without_a_placement_the_first_step_starts_where_it_ends() {
    // The first step of a world never placed has no path: a robot appearing on the far
    // side does not fire; walking back across does.
    let mut w = line_world();
    assert!(w.step(DT, Pose2::new(6.0, 2.0, 0.0)).is_empty());
    assert_eq!(w.step(DT, Pose2::new(2.0, 2.0, 0.0)).len(), 1);
}

#[test]
fn endpoints_must_differ() {
    let text = format!(
        "name = \"t\"\n[world]\nbounds = {{ min = [-5.0, -5.0], max = [30.0, 30.0] }}\n[[routes]]\nname = \"r\"\nstart = {{ position = [0.0, 0.0] }}\ngoal = [1.0, 0.0]\ntime_limit_s = 5.0\n{}",
        LINE.replace("to = [3.01, 4.0]", "to = [3.01, 0.0]")
    );
    let e = Scenario::from_toml(&text, "t").unwrap_err();
    assert_eq!(e.field(), Some("events[0].trigger.to"), "{e}");
    let text = text.replace("to = [3.01, 0.0] }", "to = [3.01, 4.0], distance = 1.0 }");
    let e = Scenario::from_toml(&text, "t").unwrap_err();
    assert_eq!(e.field(), Some("events[0].trigger.distance"), "{e}");
}

#[test]
fn a_file_in_the_proximity_format_loads_and_fires_as_before() {
    // fixtures/door.toml is written for the format before line triggers: the door opens
    // when the robot's centre comes within 0.95 m of (3.35, 1.5).
    let s = Scenario::from_toml(include_str!("fixtures/door.toml"), "door.toml").unwrap();
    let event = &s.world.events().events()[0];
    assert_eq!(
        event.trigger,
        Trigger::RobotNearPoint { point: Vec2::new(3.35, 1.5), distance: 0.95 }
    );
    // On the straight line y = 0.8 from x = 0.8 at 0.5 m/s: within range once
    // |x - 3.35| <= sqrt(0.95^2 - 0.7^2) = 0.6423, at x >= 2.7077, first step k = 77.
    let mut w = s.world.clone();
    let fired = drive(&mut w, 200, |k| Vec2::new(0.8 + 0.025 * k as f64, 0.8));
    assert_eq!(fired.len(), 1);
    assert!((fired[0] - 77.0 * DT).abs() < 1e-9, "fired at {}", fired[0]);
    // A robot passing 1.1 m north of the point never opens the door.
    let mut w = s.world.clone();
    assert!(drive(&mut w, 300, |k| Vec2::new(0.8 + 0.025 * k as f64, 2.6)).is_empty());
}
