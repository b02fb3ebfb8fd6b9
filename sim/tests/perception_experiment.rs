//! The perception error model in whole runs: `perfect` reports exactly the hazards in
//! view (precision and recall 1), `realistic` runs and records its precision and recall
//! and profile, and every synonym in the knowledge table is one the edge's label matcher
//! maps onto the shipped scenarios' objects.

use lac_edge::perceive::matching::text_match;
use lac_reason::{KnowledgeTable, OracleSettings, SceneOracle};
use lac_shared::Annotation;
use lac_sim::Scenario;
use lac_sim::experiment::output::experiment_json;
use lac_sim::experiment::{Method, RunConfig, run_experiment};
use lac_sim::perception::PerceptionProfile;

fn oracle() -> SceneOracle {
    SceneOracle::from_settings(OracleSettings::default(), std::path::Path::new(".")).unwrap()
}

#[test]
fn perfect_reports_every_hazard_in_view_and_nothing_else() {
    let scenario = [Scenario::builtin("seated_chair").unwrap()];
    let config = RunConfig::default();
    let result = run_experiment(&scenario, &[Method::Lac], 1, 5, &config, &oracle()).unwrap();
    let score = &result.runs[0].perception;
    assert_eq!(score.profile, "perfect");
    assert!(score.keyframes_scored > 0 && score.true_positives > 0);
    assert_eq!((score.false_positives, score.false_negatives), (0, 0));
    assert_eq!((score.precision, score.recall), (Some(1.0), Some(1.0)));
}

#[test]
fn realistic_runs_and_records_precision_and_recall() {
    let scenario = [Scenario::builtin("dynamic_door").unwrap()];
    let config = RunConfig { perception: PerceptionProfile::realistic(), ..Default::default() };
    let result = run_experiment(&scenario, &[Method::Lac], 2, 3, &config, &oracle()).unwrap();
    let (mut tp, mut fp, mut fn_) = (0, 0, 0);
    for run in &result.runs {
        let s = &run.perception;
        assert_eq!(s.profile, "realistic");
        assert!(s.keyframes_scored > 0, "keyframes were reasoned about");
        let precision = s.true_positives as f64 / (s.true_positives + s.false_positives) as f64;
        let recall = s.true_positives as f64 / (s.true_positives + s.false_negatives) as f64;
        assert_eq!(s.precision, Some(precision));
        assert_eq!(s.recall, Some(recall));
        (tp, fp, fn_) = (tp + s.true_positives, fp + s.false_positives, fn_ + s.false_negatives);
    }
    assert!(tp > 0, "most hazards still get through");
    let json = experiment_json(&result, &config.perception).unwrap();
    assert_eq!(json["perception"]["name"], "realistic");
    assert_eq!(json["perception"]["vlm"]["miss_rate"], 0.15);
    assert!(json["runs"][0]["perception"]["recall"].is_number());
    eprintln!("realistic dynamic_door: tp {tp} fp {fp} fn {fn_}");
}

#[test]
fn every_synonym_maps_onto_the_objects_its_rule_names() {
    let table = KnowledgeTable::builtin();
    let mut checked = 0;
    for name in ["danger_sign", "dynamic_door", "seated_chair"] {
        let scenario = Scenario::builtin(name).unwrap();
        let signs: Vec<String> = scenario
            .world
            .objects()
            .iter()
            .filter_map(|o| {
                o.sign.as_ref().map(|s| s.text.split_whitespace().collect::<Vec<_>>().join(" "))
            })
            .collect();
        // A part of another object ("danger sign header") is seen as that object.
        for object in scenario.world.objects().iter().filter(|o| o.part_of.is_none()) {
            let annotation = Annotation {
                instance_id: 1,
                label: object.label.clone(),
                attributes: object.attributes.clone(),
            };
            let Some(rule) = table.rule_for(&annotation, &signs) else { continue };
            for synonym in &rule.synonyms {
                assert!(
                    text_match(synonym, &object.label).is_some(),
                    "{name}: synonym {synonym:?} does not match object label {:?}",
                    object.label
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 10, "{checked} synonyms checked");
}
