//! The shipped scenarios do what the paper needs (a straight-line driver collides with the
//! door and the chair after their events, in both directions; some detour is free; the
//! events fire on detours at any distance from the line; the hazards are in view from the
//! start), and bad scenario files give errors that name the
//! field (checked on a fixture copy, so that tuning the shipped files does not matter).

use lac_sim::collision::first_contact;
use lac_sim::scenario::BUILTIN;
use lac_sim::{PlanarPose, Pose2, Renderer, Route, Scenario, Vec2, World};
use proptest::prelude::*;

const DT: f64 = 0.05;
const SPEED: f64 = 0.5;

/// Drives `path` (polyline) at constant speed; returns (time, object name) of the first
/// collision, or `None` on reaching the end.
fn drive_path(
    world: &mut World,
    path: &[Vec2],
    speed: f64,
    radius: f64,
    height: f64,
) -> Option<(f64, String)> {
    let mut leg = 0;
    let mut p = path[0];
    while leg + 1 < path.len() {
        let mut budget = speed * DT;
        while budget > 0.0 && leg + 1 < path.len() {
            let to = path[leg + 1];
            let d = p.distance(to);
            if d <= budget {
                p = to;
                budget -= d;
                leg += 1;
            } else {
                p = p + (to - p) * (budget / d);
                budget = 0.0;
            }
        }
        let heading = path[(leg + 1).min(path.len() - 1)] - p;
        world.step(DT, Pose2::new(p.x, p.y, heading.y.atan2(heading.x)));
        if let Some(c) = first_contact(world, p, radius, height) {
            return Some((world.time(), c.name));
        }
    }
    None
}

fn straight(route: &Route) -> Vec<Vec2> {
    vec![route.start.position(), route.goal]
}

/// A path that leaves the straight line sideways to `y` for the middle of the room.
fn detour(route: &Route, y: f64) -> Vec<Vec2> {
    let (a, b) = (route.start.position(), route.goal);
    let dir = (b.x - a.x).signum();
    vec![a, Vec2::new(a.x + dir * 1.0, y), Vec2::new(b.x - dir * 1.0, y), b]
}

fn check_routes(s: &Scenario) {
    let names: Vec<&str> = s.routes.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["forward", "reverse"], "{}", s.name);
    let (f, r) = (&s.routes[0], &s.routes[1]);
    assert_eq!(f.start.position(), r.goal);
    assert_eq!(f.goal, r.start.position());
    for route in &s.routes {
        assert!(route.time_limit_s >= 2.0 * route.length() / SPEED, "time to cross slowly");
        // The robot fits at both ends.
        for p in [route.start.position(), route.goal] {
            assert!(first_contact(&s.world, p, s.robot.radius, s.robot.height).is_none());
        }
    }
}

#[test]
fn builtin_scenarios_load_with_two_routes_each() {
    for (name, _) in BUILTIN {
        let s = Scenario::builtin(name).unwrap();
        assert_eq!(s.name, name);
        check_routes(&s);
        let from_file = Scenario::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenarios")
                .join(format!("{name}.toml")),
        )
        .unwrap();
        assert_eq!(from_file.world, s.world);
    }
    assert!(Scenario::builtin("nope").is_err());
}

/// The first side offset `y` (scanning the room) whose detour is collision-free.
fn free_detour(s: &Scenario, route: &Route) -> Option<f64> {
    let (lo, hi) = s.world.bounds();
    let (radius, height) = (s.robot.radius, s.robot.height);
    let steps = ((hi.y - lo.y) / 0.05) as usize;
    (0..=steps).map(|i| lo.y + i as f64 * 0.05).find(|&y| {
        let mut w = s.world.clone();
        drive_path(&mut w, &detour(route, y), SPEED, radius, height).is_none()
    })
}

fn assert_dynamic_hazard(name: &str, hazard: &str) {
    let s = Scenario::builtin(name).unwrap();
    let (radius, height) = (s.robot.radius, s.robot.height);
    for route in &s.routes {
        let mut w = s.world.clone();
        let hit = drive_path(&mut w, &straight(route), SPEED, radius, height);
        let (t, object) = hit.unwrap_or_else(|| panic!("{name} {}: no collision", route.name));
        let fired = w.fired_events().first().expect("the event fired").time;
        assert!(t >= fired, "{name} {}: collided at {t} before the event at {fired}", route.name);
        assert!(object.starts_with(hazard), "{name} {}: hit {object}", route.name);
        // Had the event not happened, the straight line would have been clear.
        let (a, b) = (route.start.position(), route.goal);
        let clear = (0..=400).all(|i| {
            let p = a + (b - a) * (i as f64 / 400.0);
            first_contact(&s.world, p, radius, height).is_none()
        });
        assert!(clear, "{name} {}: the straight line is clear before the event", route.name);
        // A robot that keeps its distance can pass.
        let y = free_detour(&s, route);
        assert!(y.is_some(), "{name} {}: no detour avoids the hazard", route.name);
        // Whichever way across the room a run gets through, the event fired on it.
        let (lo, hi) = s.world.bounds();
        let mut reached = 0;
        for i in 1..40 {
            let y = lo.y + (hi.y - lo.y) * i as f64 / 40.0;
            let mut w = s.world.clone();
            let hit = drive_path(&mut w, &detour(route, y), SPEED, radius, height);
            if hit.is_none() {
                reached += 1;
                assert!(!w.fired_events().is_empty(), "{name} {}: no event at y = {y}", route.name);
            }
        }
        assert!(reached >= 2, "{name} {}: only {reached} detours get through", route.name);
    }
}

#[test]
fn dynamic_door_opens_into_the_straight_path_and_a_wide_berth_passes() {
    assert_dynamic_hazard("dynamic_door", "door");
}

#[test]
fn seated_chair_slides_into_the_straight_path_and_a_wide_berth_passes() {
    assert_dynamic_hazard("seated_chair", "chair");
}

#[test]
fn danger_sign_appears_in_the_path_early_enough_to_avoid() {
    let s = Scenario::builtin("danger_sign").unwrap();
    let (radius, height) = (s.robot.radius, s.robot.height);
    for route in &s.routes {
        let mut w = s.world.clone();
        let (t, object) = drive_path(&mut w, &straight(route), SPEED, radius, height).unwrap();
        assert!(object.starts_with("sign"), "hit {object}");
        assert!(t > 4.0, "collides only after {t} s: time to react");
        assert!(free_detour(&s, route).is_some(), "a detour avoids the sign");
        // The sign is in view from where the robot is when it appears.
        let mut w = s.world.clone();
        let at = route.straight_line_pose(1.0, SPEED);
        w.advance_to(1.0, at, DT);
        let robot = lac_sim::Robot::new(s.robot, at);
        let frame =
            Renderer::new(lac_sim::CameraConfig::default()).unwrap().render_robot(&w, &robot, 0);
        let sign = frame.annotation_by_label("danger sign").expect("sign in view");
        assert!(sign.pixel_count > 300, "sign covers {} px", sign.pixel_count);
        assert!(sign.min_depth_m.unwrap() > 2.0);
    }
}

#[test]
fn potential_hazards_are_in_view_from_the_start() {
    for (name, label) in
        [("dynamic_door", "closed door"), ("seated_chair", "chair with a seated person")]
    {
        let s = Scenario::builtin(name).unwrap();
        let r = Renderer::new(lac_sim::CameraConfig::default()).unwrap();
        for route in &s.routes {
            let robot = lac_sim::Robot::new(s.robot, route.start);
            let frame = r.render_robot(&s.world, &robot, 0);
            let a =
                frame.annotation_by_label(label).unwrap_or_else(|| panic!("{name} {}", route.name));
            assert!(a.pixel_count > 300, "{name} {}: {} px", route.name, a.pixel_count);
        }
    }
}

/// A fixed copy of an early dynamic_door scenario for the error tests.
fn door_text() -> String {
    include_str!("fixtures/door.toml").to_string()
}

/// Applies `from -> to` (which must occur) to the door scenario and returns the error.
fn broken(from: &str, to: &str) -> lac_sim::ScenarioError {
    let text = door_text();
    assert!(text.contains(from), "{from:?} not in the file");
    match Scenario::from_toml(&text.replacen(from, to, 1), "broken.toml") {
        Ok(_) => panic!("{from:?} -> {to:?} was accepted"),
        Err(e) => e,
    }
}

#[test]
fn invalid_values_are_rejected_naming_the_field() {
    let door_shape = r#"shape = { type = "door", width = 1.0, thickness = 0.05 }"#;
    let cases: &[(&str, &str, &str)] = &[
        (
            door_shape,
            r#"shape = { type = "door", width = -1.0, thickness = 0.05 }"#,
            "objects[0].shape.width",
        ),
        ("z = [0.0, 2.1]", "z = [2.1, 0.0]", "objects[0].z"),
        (
            r#"object = "door"
to_yaw_deg"#,
            r#"object = "dor"
to_yaw_deg"#,
            "events[0].actions[0].object",
        ),
        ("speed_deg_s = 240.0", "speed_deg_s = 0.0", "events[0].actions[0].speed_deg_s"),
        ("distance = 0.95", "distance = -0.95", "events[0].trigger.distance"),
        (r#"name = "cabinet""#, r#"name = "desk""#, "objects[4] (desk).name"),
        (
            r#"name = "door frame west"
label = "door frame""#,
            r#"name = "door frame west"
label = " ""#,
            "objects[1].label",
        ),
        (r#"part_of = "door""#, r#"part_of = "window""#, "objects[1].part_of"),
        (
            "start = { position = [0.8, 0.8]",
            "start = { position = [5.8, 3.55]",
            "routes[0].start.position",
        ),
        ("goal = [7.2, 0.8]", "goal = [9.2, 0.8]", "routes[0].goal"),
        ("time_limit_s = 40.0", "time_limit_s = 0.0", "routes[0].time_limit_s"),
        (
            "from = [0.0, 0.0]\nto = [2.95, 0.0]",
            "from = [0.0, 0.0]\nto = [0.0, 0.0]",
            "walls[0].to",
        ),
        (
            "bounds = { min = [0.0, 0.0], max = [8.0, 4.0] }",
            "bounds = { min = [8.0, 0.0], max = [0.0, 4.0] }",
            "world.bounds",
        ),
        (
            r#"shape = { type = "cylinder", radius = 0.22 }"#,
            r#"shape = { type = "polygon", vertices = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]] }"#,
            "objects[5].shape.vertices",
        ),
        (
            r#"shape = { type = "cylinder", radius = 0.22 }"#,
            r#"shape = { type = "polygon", vertices = [[0.0, 0.0], [1.0, 1.0]] }"#,
            "objects[5].shape.vertices",
        ),
        (
            r#"color = [60, 130, 60]"#,
            "color = [60, 130, 60]\nsign = { text = \"HI\" }",
            "objects[5].sign",
        ),
        (
            r#"color = [170, 130, 90]"#,
            "color = [170, 130, 90]\nsign = { text = \"caf\u{e9}\" }",
            "objects[3].sign.text",
        ),
        (
            r#"color = [170, 130, 90]"#,
            "color = [170, 130, 90]\nsign = { text = \"OK\", faces = \"top\" }",
            "objects[3].sign.faces",
        ),
        (
            r#"color = [170, 130, 90]"#,
            "color = [170, 130, 90]\nsign = { text = \"OK\", band = [0.5, 0.9] }",
            "objects[3].sign.band",
        ),
        ("[world]", "[robot]\nradius = -0.3\n\n[world]", "robot.radius"),
        ("[world]", "[robot]\ncamera = { pitch_deg = 95.0 }\n\n[world]", "robot.camera.pitch_deg"),
        (
            "speed_deg_s = 240.0",
            "speed_deg_s = 240.0\ndelay_s = -1.0",
            "events[0].actions[0].delay_s",
        ),
        (r#"type = "rotate""#, r#"type = "spin""#, "events[0].actions[0].type"),
        ("speed_deg_s = 240.0", "", "events[0].actions[0].speed_deg_s"),
        ("to_yaw_deg = 90.0", "to_yaw_deg = 90.0\nspeed = 1.0", "events[0].actions[0].speed"),
        (
            r#"shape = { type = "box", size = [1.4, 0.7] }"#,
            r#"shape = { type = "box", size = [1.4, 0.7], radius = 1.0 }"#,
            "objects[3].shape.radius",
        ),
        (
            r#"shape = { type = "box", size = [1.4, 0.7] }"#,
            r#"shape = { type = "sphere", radius = 1.0 }"#,
            "objects[3].shape.type",
        ),
        (
            r#"trigger = { type = "robot_near", point = [3.35, 1.5], distance = 0.95 }"#,
            r#"trigger = { type = "robot_near", distance = 0.95 }"#,
            "events[0].trigger.point",
        ),
        (
            r#"trigger = { type = "robot_near", point = [3.35, 1.5], distance = 0.95 }"#,
            r#"trigger = { type = "time", at = 1.0, distance = 0.95 }"#,
            "events[0].trigger.distance",
        ),
    ];
    for (from, to, field) in cases {
        let e = broken(from, to);
        assert_eq!(e.field(), Some(*field), "{from:?} -> {to:?}: {e}");
        assert!(e.to_string().contains(field), "message names the field: {e}");
    }
}

#[test]
fn structural_errors_name_the_key() {
    let cases: &[(&str, &str, &str)] = &[
        ("yaw_deg = 0.0\nz = [0.0, 2.1]", "yaw_dge = 0.0\nz = [0.0, 2.1]", "yaw_dge"),
        ("z = [0.0, 2.1]\ncolor = [139, 94, 58]", "color = [139, 94, 58]", "missing field `z`"),
        ("speed_deg_s = 240.0", "speed_deg_s = \"fast\"", "speed_deg_s"),
        ("color = [139, 94, 58]", "color = [139, 94, 580]", "580"),
    ];
    for (from, to, needle) in cases {
        let e = broken(from, to);
        assert!(matches!(e, lac_sim::ScenarioError::Parse { .. }), "{e}");
        assert!(e.to_string().contains(needle), "{needle:?} not in: {e}");
    }
    let text = door_text();
    let routes_at = text.find("[[routes]]").unwrap();
    let e = Scenario::from_toml(&text[..routes_at], "x").unwrap_err();
    assert_eq!(e.field(), Some("routes"));
    let e = Scenario::load(std::path::Path::new("/nonexistent/scenario.toml")).unwrap_err();
    assert!(matches!(e, lac_sim::ScenarioError::Io { .. }));
}

#[test]
fn part_of_cycles_and_move_targets_are_checked() {
    let text = door_text().replacen(
        "attributes = { state = \"closed\", material = \"wood\", opens_into = \"room\" }",
        "attributes = { state = \"closed\" }\npart_of = \"door frame west\"",
        1,
    );
    let e = Scenario::from_toml(&text, "x").unwrap_err();
    assert!(e.field().unwrap().ends_with("part_of"), "{e}");
    assert!(e.to_string().contains("cycle"), "{e}");
    let text = door_text().replacen(
        "[[events.actions]]\ntype = \"set\"",
        "[[events.actions]]\ntype = \"move\"\nobject = \"desk\"\nto = [1.0, 1.0]\nby = [1.0, 1.0]\nspeed = 1.0\n\n[[events.actions]]\ntype = \"set\"",
        1,
    );
    let e = Scenario::from_toml(&text, "x").unwrap_err();
    assert_eq!(e.field(), Some("events[0].actions[1]"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,400}") {
        let _ = Scenario::from_toml(&text, "fuzz");
    }

    #[test]
    fn corrupted_scenarios_never_panic(
        which in 0usize..4,
        at in 0usize..4000,
        len in 0usize..40,
        junk in "[\\[\\]{}=\"., a-z0-9\\-\\n]{0,20}",
    ) {
        let texts = [BUILTIN[0].1, BUILTIN[1].1, BUILTIN[2].1, include_str!("fixtures/door.toml")];
        let text = texts[which];
        let at = at.min(text.len());
        let end = (at + len).min(text.len());
        if text.is_char_boundary(at) && text.is_char_boundary(end) {
            let mutated = format!("{}{}{}", &text[..at], junk, &text[end..]);
            let _ = Scenario::from_toml(&mutated, "fuzz");
        }
    }

    #[test]
    fn numeric_fields_take_any_value_without_panicking(v in prop_oneof![
        Just(f64::NAN), Just(f64::INFINITY), Just(-1e300), Just(0.0), -1e6f64..1e6
    ]) {
        let text = door_text();
        for from in ["width = 1.0", "distance = 0.95", "speed_deg_s = 240.0", "z = [0.0, 2.1]", "yaw_deg = 0.0"] {
            let lit = if v.is_nan() { "nan".to_string() } else if v.is_infinite() { "inf".to_string() } else { format!("{v:e}") };
            let to = if from.starts_with("z =") { format!("z = [0.0, {lit}]") } else { format!("{} = {lit}", from.split(" =").next().unwrap()) };
            let _ = Scenario::from_toml(&text.replacen(from, &to, 1), "fuzz");
        }
    }
}
