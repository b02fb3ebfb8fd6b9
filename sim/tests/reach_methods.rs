//! The methods beyond the paper: `lac-reach` and `lac-reach+e2map` parse by name, turn
//! hazard reach and the unknown planning cost on in the edge's map and nothing else, and
//! run a scenario to the end.

use std::path::Path;

use lac_edge::map::{MapConfig, ReachMode};
use lac_reason::{OracleSettings, SceneOracle};
use lac_sim::Scenario;
use lac_sim::experiment::{Method, RunConfig, run_experiment};

fn oracle() -> SceneOracle {
    SceneOracle::from_settings(OracleSettings::default(), Path::new(".")).unwrap()
}

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name);
    Scenario::load(&path).unwrap()
}

#[test]
fn reaching_methods_parse_and_differ_from_lac_only_in_reach_and_unknown_cost() {
    let reach = Method::parse("lac-reach").unwrap();
    let reach_e2map = Method::parse("lac-reach+e2map").unwrap();
    assert_eq!((reach, reach_e2map), (Method::LacReach, Method::LacReachE2Map));
    assert!(!Method::ALL.contains(&reach), "the paper's list stays the paper's four");
    for (paper, extended) in [(Method::Lac, reach), (Method::LacE2Map, reach_e2map)] {
        assert_eq!(paper.uses_reasoner(), extended.uses_reasoner());
        assert_eq!(paper.learns_from_events(), extended.learns_from_events());
        assert_eq!(paper.senses_obstacles(), extended.senses_obstacles());
        let (mut a, mut b) = (MapConfig::default(), MapConfig::default());
        paper.configure_map(&mut a);
        extended.configure_map(&mut b);
        assert_eq!(a.gaussian.reach, ReachMode::Off);
        assert_eq!(b.gaussian.reach, ReachMode::On);
        assert_eq!(a.unknown_planning_cost, None, "the paper plans unseen cells as free");
        assert_eq!(b.unknown_planning_cost, Some(0.3));
        b.gaussian.reach = ReachMode::Off;
        b.unknown_planning_cost = None;
        assert_eq!(a, b);
    }
    assert!(Method::parse("lac+reach").is_err());
}

#[test]
fn lac_reach_passes_the_door_that_swings_90_degrees() {
    let door = [scenario("door_swing_90.toml")];
    let config = RunConfig::default();
    let result = run_experiment(&door, &[Method::LacReach], 1, 3, &config, &oracle()).unwrap();
    let run = &result.runs[0];
    assert_eq!(run.method, Method::LacReach);
    assert!(run.reports > 0, "the reasoner answered");
    assert!(!run.events.is_empty(), "the door opened");
    assert!(run.success, "{:?}", run.collision);
}
