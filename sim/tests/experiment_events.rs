//! Experiment runs record their events: on the dynamic door, an E2Map run that keeps well
//! away from the straight line after its first collision (far from where the old
//! proximity trigger sat) still opens the door, and the result records when, where, and
//! the robot's clearance to the door then (checked against the closed door's rectangle)
//! and afterwards.

use lac_reason::{OracleSettings, SceneOracle};
use lac_sim::Scenario;
use lac_sim::experiment::{Method, RunConfig, run_experiment};

fn oracle() -> SceneOracle {
    SceneOracle::from_settings(OracleSettings::default(), std::path::Path::new(".")).unwrap()
}

/// Distance from `(x, y)` to the closed door leaf: x in [4.6, 5.4], y in [-0.025, 0.025].
fn distance_to_closed_door(x: f64, y: f64) -> f64 {
    let dx = (4.6 - x).max(0.0).max(x - 5.4);
    let dy = (y.abs() - 0.025).max(0.0);
    dx.hypot(dy)
}

#[test]
fn the_door_opens_for_a_run_that_keeps_away_from_the_straight_line() {
    let door = [Scenario::builtin("dynamic_door").unwrap()];
    let radius = door[0].robot.radius;
    // E2Map is hit on its first run and gives the door a wide berth on the next.
    let result =
        run_experiment(&door, &[Method::E2Map], 2, 7, &RunConfig::default(), &oracle()).unwrap();
    assert_eq!(result.runs.len(), 2, "one run each way");
    let mut kept_away = 0;
    for r in &result.runs {
        let e = r
            .fired_events
            .iter()
            .find(|e| e.name == "door swings open")
            .unwrap_or_else(|| panic!("{}: the door did not open: {:?}", r.route, r.events));
        assert_eq!(r.events.iter().filter(|(n, _)| n == "door swings open").count(), 1);
        // Fired on crossing x = 5.2, within one physics step (at most 1 m/s x 0.02 s).
        assert!((e.x - 5.2).abs() <= 0.021, "{}: fired at x = {}", r.route, e.x);
        assert_eq!(e.objects, ["door"]);
        // At the firing the leaf has not turned yet: clearance to the closed leaf.
        let expected = distance_to_closed_door(e.x, e.y) - radius;
        let c = e.clearance_m.expect("the door is visible");
        assert!((c - expected).abs() < 1e-9, "{}: clearance {c}, expected {expected}", r.route);
        let after = e.min_clearance_after_m.unwrap();
        assert!(after <= c);
        let whole = e.min_clearance_m.unwrap();
        assert!(whole <= after, "{}: the run minimum includes the time after", r.route);
        assert!((r.min_clearance_m["door"] - whole).abs() < 1e-9);
        // The old trigger fired within 0.42 m of (5.0, 0.65).
        let nearest = r
            .trajectory
            .iter()
            .map(|&(x, y)| (x - 5.0).hypot(y - 0.65))
            .fold(f64::INFINITY, f64::min);
        if nearest > 0.42 {
            kept_away += 1;
            assert!(r.success, "{}: {:?}", r.route, r.collision);
            assert!(e.y > 1.07, "{}: fired at y = {} (away from the line)", r.route, e.y);
            assert!(after > 0.0, "{}: passed clear of the swing ({after})", r.route);
        } else {
            assert_eq!(r.collision.as_ref().map(|c| c.object.as_str()), Some("door"));
            assert!(after < 0.0, "{}: hit by the leaf", r.route);
        }
    }
    assert_eq!(kept_away, 1, "the second run keeps away from the line");
}
