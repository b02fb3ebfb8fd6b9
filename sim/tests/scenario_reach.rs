//! The shipped reach scenarios give the scene oracle what it needs to state a reach: a
//! door's annotations carry its leaf width from the scenario's `door` shape, and the
//! oracle's report, read back through the answer parser, carries the leaf width for the
//! door and the roll for the chair.

use lac_reason::oracle::{KnowledgeTable, OracleSettings, SceneOracle};
use lac_shared::{Annotation, KeyframeRequest};
use lac_sim::scenario::Scenario;

fn scenario(name: &str) -> Scenario {
    let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::load_or_builtin(&path).unwrap()
}

/// The oracle's report for a keyframe showing every object of `scenario`.
fn reaches(scenario: &Scenario) -> Vec<(String, Option<f32>)> {
    let annotations = scenario
        .world
        .objects()
        .iter()
        .map(|o| Annotation {
            instance_id: 1,
            label: o.label.clone(),
            attributes: o.attributes.clone(),
        })
        .collect();
    let keyframe = KeyframeRequest {
        robot_id: "go1".into(),
        seq: 1,
        stamp: 0.0,
        jpeg: Vec::new(),
        previous_labels: Vec::new(),
        annotations,
        sign_texts: Vec::new(),
    };
    let oracle = SceneOracle::new(KnowledgeTable::builtin(), OracleSettings::default());
    let report = lac_reason::SyncReasoner::reason_now(&oracle, &keyframe).unwrap();
    report.hazards.into_iter().map(|h| (h.label, h.reach_m)).collect()
}

#[test]
fn doors_are_annotated_with_their_leaf_width() {
    for (name, width) in [("door_swing_90", "0.8"), ("corridor_door", "0.8")] {
        let s = scenario(name);
        let door = s.world.objects().iter().find(|o| o.name == "door").unwrap();
        assert_eq!(door.attributes.get("leaf_width_m").map(String::as_str), Some(width), "{name}");
    }
}

#[test]
fn the_oracle_reports_the_door_leaf_and_the_chair_roll() {
    assert_eq!(reaches(&scenario("door_swing_90")), [("closed door".to_string(), Some(0.8))]);
    let chair = reaches(&scenario("chair_roll_1m"));
    assert!(chair.contains(&("chair with a seated person".to_string(), Some(1.0))), "{chair:?}");
}
