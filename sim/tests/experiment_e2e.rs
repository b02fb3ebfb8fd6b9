//! End-to-end runs of the simulated experiment: LaC gets through each of the paper's
//! scenarios, the reactive geometric map is hit by the opening door, the posterior
//! baseline learns after its first encounter (a collision or a near miss), and a seed
//! reproduces a result exactly.

use lac_reason::{OracleSettings, SceneOracle};
use lac_sim::Scenario;
use lac_sim::experiment::{Method, RunConfig, run_experiment};

fn oracle() -> SceneOracle {
    SceneOracle::from_settings(OracleSettings::default(), std::path::Path::new(".")).unwrap()
}

#[test]
fn lac_avoids_every_scenario_hazard_and_geometric_meets_the_door() {
    let scenarios: Vec<Scenario> = ["danger_sign", "dynamic_door", "seated_chair"]
        .iter()
        .map(|s| Scenario::builtin(s).unwrap())
        .collect();
    let config = RunConfig::default();
    let result = run_experiment(&scenarios, &[Method::Lac], 1, 7, &config, &oracle()).unwrap();
    for r in &result.runs {
        assert!(r.success, "lac on {} {}: {:?}", r.scenario, r.route, r.collision);
        assert!(r.reports > 0, "the reasoner answered on {}", r.scenario);
        assert!(r.events.iter().all(|(_, t)| *t > 0.0) || r.scenario == "danger_sign");
    }
    let door = [Scenario::builtin("dynamic_door").unwrap()];
    let result = run_experiment(&door, &[Method::Geometric], 2, 7, &config, &oracle()).unwrap();
    for r in &result.runs {
        let c = r.collision.as_ref().expect("the geometric map reacts too late to the door");
        assert_eq!(c.object, "door", "{} route", r.route);
        assert!(!r.events.is_empty(), "the door swung open");
    }
}

#[test]
fn e2map_learns_from_its_first_encounter() {
    let door = [Scenario::builtin("dynamic_door").unwrap()];
    let config = RunConfig::default();
    let result = run_experiment(&door, &[Method::E2Map], 3, 3, &config, &oracle()).unwrap();
    // No cost before the event: the first run drives along the door and the swinging
    // leaf hits it or misses it by less than the near-miss clearance; either is an
    // experience.
    let first = &result.runs[0];
    let door_clearance = first.min_clearance_m["door"];
    assert!(
        first.collision.is_some() || door_clearance < config.e2map.near_miss_clearance_m,
        "the first run meets the door: {door_clearance}"
    );
    assert!(first.experience_added > 0);
    assert!(result.runs[1..].iter().all(|r| r.success), "later runs use the experience");
    for r in &result.runs[1..] {
        assert!(r.min_clearance_m["door"] > 0.3, "{}: keeps its distance", r.route);
    }
}

#[test]
fn the_same_seed_gives_the_same_result_file() {
    let door = [Scenario::builtin("dynamic_door").unwrap()];
    let config = RunConfig::default();
    let a = run_experiment(&door, &[Method::Lac], 2, 11, &config, &oracle()).unwrap();
    let b = run_experiment(&door, &[Method::Lac], 2, 11, &config, &oracle()).unwrap();
    let strip = |r: &lac_sim::experiment::ExperimentResult| {
        let mut v = serde_json::to_value(r).unwrap();
        v.as_object_mut().unwrap().remove("wall_time_s");
        v
    };
    assert_eq!(strip(&a), strip(&b));
    assert_eq!(a.runs[0].trajectory, b.runs[0].trajectory);
}
