//! Event triggers and actions against closed forms: a door's angle over time after a time
//! trigger (whatever the step size), distance triggers firing on the first step within
//! range, sliding, property changes, appearing objects, delays and single firing.

mod common;

use common::scenario;
use lac_sim::{Pose2, World};

const DOOR: &str = r#"
[[objects]]
name = "door"
label = "closed door"
shape = { type = "door", width = 1.0, thickness = 0.05 }
position = [3.0, 0.0]
yaw_deg = 0.0
z = [0.0, 2.0]
color = [120, 80, 40]

[[events]]
name = "open"
trigger = { type = "time", at = 2.0 }

[[events.actions]]
type = "rotate"
object = "door"
to_yaw_deg = 90.0
speed_deg_s = 120.0

[[events.actions]]
type = "set"
object = "door"
label = "open door"
attributes = { state = "open" }
"#;

/// The door's yaw at time t: closed until 2 s, then 120 deg/s up to 90 deg.
fn door_yaw_deg(t: f64) -> f64 {
    (120.0 * (t - 2.0)).clamp(0.0, 90.0)
}

const FAR: Pose2 = Pose2::new(-40.0, -40.0, 0.0);

#[test]
fn time_triggered_door_follows_the_closed_form_angle_for_any_step() {
    for dt in [0.01, 0.05, 0.1, 0.3, 0.7] {
        let mut w = scenario(DOOR).world;
        let door = w.find("door").unwrap();
        let mut fired = Vec::new();
        while w.time() < 4.0 - 1e-9 {
            fired.extend(w.step(dt, FAR));
            let t = w.time();
            let yaw = w.object(door).unwrap().yaw.to_degrees();
            assert!((yaw - door_yaw_deg(t)).abs() < 1e-9, "dt {dt} t {t}: yaw {yaw}");
            let label = &w.object(door).unwrap().label;
            assert_eq!(label == "open door", t >= 2.0, "dt {dt} t {t}: label {label}");
        }
        assert_eq!(fired.len(), 1, "fires once");
        assert_eq!(fired[0].time, 2.0, "a time trigger fires at its own time");
        assert_eq!(w.object(door).unwrap().attributes.get("state").unwrap(), "open");
    }
}

#[test]
fn door_leaf_rotates_about_its_hinge() {
    let mut w = scenario(DOOR).world;
    let door = w.find("door").unwrap();
    w.advance_to(2.5, FAR, 0.05);
    // At 60 deg the leaf's far edge centre is at hinge + 1.0 * (cos 60, sin 60).
    let placed = w.object(door).unwrap().placed();
    let tip = lac_sim::Vec2::new(3.0 + 60f64.to_radians().cos(), 60f64.to_radians().sin());
    assert!(placed.signed_distance(tip).abs() < 1e-9, "tip on the outline");
    assert!(placed.signed_distance(lac_sim::Vec2::new(3.0, 0.0)).abs() < 0.03, "hinge stays");
    assert!(placed.signed_distance(lac_sim::Vec2::new(4.0, 0.0)) > 0.3, "closed position freed");
}

const NEAR: &str = r#"
[[objects]]
name = "chair"
label = "chair with a seated person"
shape = { type = "box", size = [0.5, 0.5] }
position = [5.0, 1.0]
z = [0.0, 0.5]
color = [40, 40, 120]

[[objects]]
name = "person"
label = "person"
shape = { type = "cylinder", radius = 0.2 }
position = [5.0, 1.0]
z = [0.5, 1.2]
color = [200, 50, 50]
part_of = "chair"

[[objects]]
name = "sign"
label = "danger sign"
shape = { type = "box", size = [0.1, 0.5] }
position = [8.0, 0.0]
z = [0.0, 0.9]
color = [250, 200, 0]
visible = false

[[events]]
name = "stand"
trigger = { type = "robot_near", point = [5.0, 0.0], distance = 1.5 }
delay_s = 0.2

[[events.actions]]
type = "move"
object = "chair"
by = [0.0, -0.8]
speed = 0.5

[[events.actions]]
type = "set"
object = "person"
label = "standing person"
part_of = ""
z = [0.0, 1.7]

[[events.actions]]
type = "show"
object = "sign"
delay_s = 1.0
"#;

#[test]
fn distance_trigger_fires_on_the_first_step_within_range_and_actions_follow() {
    let mut w = scenario(NEAR).world;
    let (chair, person, sign) =
        (w.find("chair").unwrap(), w.find("person").unwrap(), w.find("sign").unwrap());
    assert_eq!(w.root_of(person), chair);
    // Robot drives along y = 0 from x = 0 at 1 m/s in 0.1 s steps: distance to (5, 0) is
    // |x - 5|, first <= 1.5 at x = 3.5, i.e. t = 3.5 s.
    let dt = 0.1;
    let mut fired_at = None;
    for i in 1..=80 {
        let t = i as f64 * dt;
        let fired = w.step(dt, Pose2::new(t, 0.0, 0.0));
        if !fired.is_empty() {
            assert!(fired_at.is_none(), "fires once");
            fired_at = Some(fired[0].time);
        }
    }
    let t0 = fired_at.expect("fired");
    assert!((t0 - 3.5).abs() < 1e-9, "fired at {t0}");
    // Chair starts at t0 + 0.2, moves 0.8 m at 0.5 m/s: done at t0 + 1.8.
    let mut w2 = scenario(NEAR).world;
    for i in 1..=80 {
        let t = i as f64 * dt;
        w2.step(dt, Pose2::new(t, 0.0, 0.0));
        let o = w2.object(chair).unwrap();
        let expected_y = 1.0 - (0.5 * (w2.time() - t0 - 0.2)).clamp(0.0, 0.8);
        assert!((o.position.y - expected_y).abs() < 1e-9, "t {}: y {}", w2.time(), o.position.y);
        assert!((o.position.x - 5.0).abs() < 1e-12);
        let p = w2.object(person).unwrap();
        let stood = w2.time() >= t0 + 0.2 - 1e-9;
        assert_eq!(p.label == "standing person", stood, "t {}", w2.time());
        assert_eq!(p.part_of.is_none(), stood);
        assert_eq!(w2.object(sign).unwrap().visible, w2.time() >= t0 + 1.2 - 1e-9);
    }
    assert_eq!(w2.root_of(person), person);
    assert_eq!(w2.object(person).unwrap().z_max, 1.7);
    assert!(!w2.is_animating());
}

#[test]
fn distance_trigger_does_not_fire_out_of_range() {
    let mut w = scenario(NEAR).world;
    w.advance_to(30.0, Pose2::new(5.0, -1.51, 0.0), 0.1);
    assert!(w.fired_events().is_empty(), "1.51 m from the point");
    let mut w = scenario(NEAR).world;
    w.advance_to(1.0, Pose2::new(5.0, -1.49, 0.0), 0.1);
    assert_eq!(w.fired_events().len(), 1, "1.49 m from the point");
}

#[test]
fn object_distance_trigger_measures_to_the_footprint() {
    let s = scenario(
        r#"
[[objects]]
name = "box"
label = "box"
shape = { type = "box", size = [2.0, 1.0] }
position = [0.0, 0.0]
z = [0.0, 1.0]
color = [1, 2, 3]

[[events]]
name = "near box"
trigger = { type = "robot_near_object", object = "box", distance = 0.5 }

[[events.actions]]
type = "hide"
object = "box"
"#,
    );
    // Box spans x in [-1, 1], y in [-0.5, 0.5]. (1.45, 0) is 0.45 from its face.
    let mut w: World = s.world.clone();
    w.step(0.1, Pose2::new(1.55, 0.0, 0.0));
    assert!(w.fired_events().is_empty(), "0.55 m away");
    w.step(0.1, Pose2::new(1.45, 0.0, 0.0));
    assert_eq!(w.fired_events().len(), 1, "0.45 m away");
    assert!(!w.object(0).unwrap().visible);
    // Corner distance: (1 + 0.3, 0.5 + 0.3) is 0.424 from the corner.
    let mut w = s.world.clone();
    w.step(0.1, Pose2::new(1.3, 0.8, 0.0));
    assert_eq!(w.fired_events().len(), 1);
    let mut w = s.world;
    w.step(0.1, Pose2::new(1.4, 0.9, 0.0));
    assert!(w.fired_events().is_empty(), "0.566 m from the corner");
}

#[test]
fn rotating_again_starts_from_the_current_angle() {
    let s = scenario(&format!(
        "{DOOR}\n{}",
        r#"
[[events]]
name = "close again"
trigger = { type = "time", at = 2.25 }

[[events.actions]]
type = "rotate"
object = "door"
to_yaw_deg = 0.0
speed_deg_s = 60.0
"#
    ));
    let mut w = s.world;
    let door = w.find("door").unwrap();
    // Opens 120 deg/s from 2.0 to 2.25 (30 deg), then closes at 60 deg/s: 0 at 2.75.
    for (t, want) in [(2.25, 30.0), (2.5, 15.0), (2.75, 0.0), (3.5, 0.0)] {
        w.advance_to(t, FAR, 0.05);
        let got = w.object(door).unwrap().yaw.to_degrees();
        assert!((got - want).abs() < 1e-9, "t {t}: {got} want {want}");
    }
}
