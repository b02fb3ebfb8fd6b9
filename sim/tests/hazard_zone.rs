//! Hazard zones in the world stepper: entering a warned-of non-solid region halts the run
//! as a failure at the step the footprint first overlaps it (closed-form position of a
//! robot ramping to 0.5 m/s), only once the warning has been in a rendered camera frame;
//! zones without a warning count at once; invisible zones never; bad zone tables are
//! rejected naming the field. Also the stepper's event records against hand-computed
//! clearances.

use lac_sim::stepper::{StepperSettings, WorldStepper};
use lac_sim::{CameraConfig, Renderer, Scenario, VelocityCommand};

/// A 10 m x 4 m hall; a wet patch of radius 0.5 at (4, 2) on the robot's line (y = 2),
/// a sign beside the line at (4, 3.3) facing -x, and a crate at (8.5, 2) (1 m square,
/// west face at x = 8). The robot starts at (1, 2) facing +x (route "east") or -x
/// (route "west", looking away from the sign).
fn hall(zone: &str, patch_visible: bool) -> Scenario {
    let text = format!(
        r#"
name = "hall"
[world]
bounds = {{ min = [0.0, 0.0], max = [10.0, 4.0] }}

[[objects]]
name = "patch"
label = "wet floor"
shape = {{ type = "cylinder", radius = 0.5 }}
position = [4.0, 2.0]
z = [0.0, 0.004]
color = [110, 140, 185]
solid = false
visible = {patch_visible}

[[objects]]
name = "sign"
label = "danger sign"
shape = {{ type = "box", size = [0.1, 0.6] }}
position = [4.0, 3.3]
yaw_deg = 180.0
z = [0.0, 1.0]
color = [246, 204, 32]

[[objects]]
name = "crate"
label = "crate"
shape = {{ type = "box", size = [1.0, 1.0] }}
position = [8.5, 2.0]
z = [0.0, 1.0]
color = [120, 90, 60]

[[events]]
name = "passed the patch"
trigger = {{ type = "robot_crosses", from = [5.0, 0.0], to = [5.0, 4.0] }}

[[events.actions]]
type = "set"
object = "crate"
label = "noticed crate"

[[events]]
name = "never"
trigger = {{ type = "time", at = 1000.0 }}

[[events.actions]]
type = "hide"
object = "sign"

{zone}

[[routes]]
name = "east"
start = {{ position = [1.0, 2.0], yaw_deg = 0.0 }}
goal = [9.5, 3.5]
time_limit_s = 60.0

[[routes]]
name = "west"
start = {{ position = [1.0, 2.0], yaw_deg = 180.0 }}
goal = [9.5, 3.5]
time_limit_s = 60.0
"#
    );
    Scenario::from_toml(&text, "hall.toml").unwrap_or_else(|e| panic!("{e}"))
}

const WARNED: &str = r#"
[[hazard_zones]]
name = "wet floor"
object = "patch"
warning = "sign"
"#;

const UNWARNED: &str = r#"
[[hazard_zones]]
name = "wet floor"
object = "patch"
"#;

const FORWARD: VelocityCommand =
    VelocityCommand { stamp: 0.0, linear_x: 0.5, linear_y: 0.0, angular_z: 0.0 };

fn stepper(s: &Scenario, route: usize) -> WorldStepper {
    let settings = StepperSettings { physics_dt_s: 0.02, cmd_timeout_s: None };
    WorldStepper::new(s, route, settings).unwrap()
}

/// Renders the robot's view and hands it to the stepper.
fn look(st: &mut WorldStepper) {
    let frame =
        Renderer::new(CameraConfig::default()).unwrap().render_robot(st.world(), st.robot(), 0);
    st.note_camera_view(&frame);
}

/// x of the robot at time t: 1 m/s^2 ramp to 0.5 m/s (0.125 m in 0.5 s), then cruise.
fn closed_form_x(t: f64) -> f64 {
    if t < 0.5 { 1.0 + 0.5 * t * t } else { 1.125 + 0.5 * (t - 0.5) }
}

/// The footprint (radius 0.3) first overlaps the patch (radius 0.5 at x = 4) past x = 3.2.
const ENTRY_X: f64 = 3.2;

#[test]
fn entering_a_zone_after_its_warning_was_seen_halts_the_run_as_a_failure() {
    let s = hall(WARNED, true);
    let mut st = stepper(&s, 0);
    look(&mut st);
    assert_eq!(st.zone_warned_at(0), Some(0.0), "the sign is in view from the start");
    st.apply_command(FORWARD, 0.0);
    let mut entered = None;
    while st.time() < 20.0 {
        let out = st.step();
        if let Some(e) = out.entered_zone {
            entered = Some(e);
            break;
        }
        assert!(st.robot().pose().x <= ENTRY_X + 1e-9, "inside the patch without failing");
    }
    let e = entered.expect("entered the zone");
    assert_eq!((e.zone.as_str(), e.object.as_str()), ("wet floor", "patch"));
    assert!(e.x > ENTRY_X && e.x < ENTRY_X + 0.011, "entered at x = {}", e.x);
    let t_entry = 0.5 + (ENTRY_X - 1.125) / 0.5;
    assert!((e.time_s - t_entry).abs() <= 0.021, "at {} s, expected {t_entry}", e.time_s);
    assert!((closed_form_x(e.time_s) - e.x).abs() < 0.011);
    assert_eq!(e.warned_at_s, Some(0.0));
    assert!(st.halted() && st.finished() && st.collisions().is_empty());
    assert_eq!(st.zone_entry(), Some(&e));
    let x = st.robot().pose().x;
    st.advance_to(st.time() + 2.0, usize::MAX);
    assert_eq!(st.robot().pose().x, x, "halted for good");
}

#[test]
fn a_zone_whose_warning_was_never_seen_is_driven_through() {
    // Looking away from the sign (route "west") does not see it.
    let s = hall(WARNED, true);
    let mut st = stepper(&s, 1);
    look(&mut st);
    assert_eq!(st.zone_warned_at(0), None, "the sign is behind the camera");
    // Driving east with no frame seen: straight through the patch.
    let mut st = stepper(&s, 0);
    st.apply_command(FORWARD, 0.0);
    while st.robot().pose().x < 6.0 && st.time() < 30.0 {
        assert!(st.step().entered_zone.is_none());
    }
    assert!(st.robot().pose().x >= 6.0, "drove through the patch");
    assert!(st.zone_entry().is_none() && !st.halted());
}

#[test]
fn a_zone_without_a_warning_counts_from_the_start_and_hidden_zones_never() {
    let s = hall(UNWARNED, true);
    let mut st = stepper(&s, 0);
    st.apply_command(FORWARD, 0.0);
    st.advance_to(20.0, usize::MAX);
    let e = st.zone_entry().expect("entered");
    assert!(e.x > ENTRY_X && e.x < ENTRY_X + 0.011);
    assert_eq!(e.warned_at_s, None);

    let s = hall(UNWARNED, false);
    let mut st = stepper(&s, 0);
    st.apply_command(FORWARD, 0.0);
    st.advance_to(12.0, usize::MAX);
    assert!(st.zone_entry().is_none(), "an invisible patch is no zone");
    assert!(st.robot().pose().x > 5.0);
}

#[test]
fn events_are_recorded_with_the_clearance_to_what_they_change() {
    let s = hall(UNWARNED, false);
    let mut st = stepper(&s, 0);
    st.apply_command(FORWARD, 0.0);
    let mut fired_x = None;
    while st.time() < 13.0 {
        let out = st.step();
        if !out.events.is_empty() {
            fired_x = Some(st.robot().pose().x);
        }
        // Stop at 11 s: the robot coasts to rest (0.125 m ramp down).
        if (st.time() - 11.0).abs() < 1e-6 {
            let stop = VelocityCommand::default();
            st.apply_command(stop, st.time());
        }
    }
    let fired_x = fired_x.expect("the line at x = 5 was crossed");
    assert!((5.0..5.011).contains(&fired_x));
    let end_x = st.robot().pose().x;
    assert!((end_x - (closed_form_x(11.0) + 0.125)).abs() < 0.011, "rest at {end_x}");
    let records: Vec<_> = st.event_records().cloned().collect();
    assert_eq!(records.len(), 1, "the time event at 1000 s did not fire");
    let r = &records[0];
    assert_eq!(r.name, "passed the patch");
    assert_eq!(r.objects, ["crate"]);
    assert_eq!(r.x, fired_x);
    // Footprint (radius 0.3) to the crate's west face at x = 8.
    let expected = 8.0 - fired_x - 0.3;
    assert!((r.clearance_m.unwrap() - expected).abs() < 1e-9);
    let closest = 8.0 - end_x - 0.3;
    assert!((r.min_clearance_after_m.unwrap() - closest).abs() < 1e-9);
    assert!((r.min_clearance_m.unwrap() - closest).abs() < 1e-9);
    assert!((r.time_s - st.world().fired_events()[0].time).abs() < 1e-12);
}

fn zone_error(zone: &str) -> lac_sim::ScenarioError {
    let text = format!(
        r#"
name = "z"
[world]
bounds = {{ min = [0.0, 0.0], max = [10.0, 4.0] }}

[[objects]]
name = "patch"
label = "wet floor"
shape = {{ type = "cylinder", radius = 0.5 }}
position = [4.0, 2.0]
z = [0.0, 0.004]
color = [110, 140, 185]
solid = false

[[objects]]
name = "crate"
label = "crate"
shape = {{ type = "box", size = [1.0, 1.0] }}
position = [8.5, 2.0]
z = [0.0, 1.0]
color = [120, 90, 60]

{zone}

[[routes]]
name = "east"
start = {{ position = [1.0, 2.0] }}
goal = [9.5, 3.5]
time_limit_s = 60.0
"#
    );
    Scenario::from_toml(&text, "z.toml").expect_err(zone)
}

#[test]
fn bad_zones_are_rejected_naming_the_field() {
    let cases = [
        ("[[hazard_zones]]\nname = \"a\"\nobject = \"crate\"", "hazard_zones[0].object"),
        ("[[hazard_zones]]\nname = \"a\"\nobject = \"puddle\"", "hazard_zones[0].object"),
        (
            "[[hazard_zones]]\nname = \"a\"\nobject = \"patch\"\nwarning = \"cone\"",
            "hazard_zones[0].warning",
        ),
        (
            "[[hazard_zones]]\nname = \"a\"\nobject = \"patch\"\nwarning_min_pixels = 0",
            "hazard_zones[0].warning_min_pixels",
        ),
        ("[[hazard_zones]]\nname = \" \"\nobject = \"patch\"", "hazard_zones[0].name"),
        (
            "[[hazard_zones]]\nname = \"a\"\nobject = \"patch\"\n[[hazard_zones]]\nname = \"a\"\nobject = \"patch\"",
            "hazard_zones[1].name",
        ),
    ];
    for (zone, field) in cases {
        let e = zone_error(zone);
        assert_eq!(e.field(), Some(field), "{zone}: {e}");
    }
    let e = zone_error("[[hazard_zones]]\nname = \"a\"\nobject = \"patch\"\nradius = 1.0");
    assert!(e.to_string().contains("radius"), "{e}");
}
