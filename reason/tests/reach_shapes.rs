//! The optional `reach_m` of the evaluator's answer in every accepted shape: per entry in
//! the `evaluations` list, a list under another key and a map of entries, and as a third
//! parallel map (`"reach_m": {label: metres}`) in the reference shape; numbers or strings
//! with a unit; absent means none; out of range is an error naming where it was written.

use lac_reason::parse::{Evaluation, ParseError, pair_scores, parse_evaluator};
use proptest::prelude::*;
use serde_json::{Map, Value, json};

fn reaches(evaluations: &[Evaluation]) -> Vec<(&str, Option<f32>)> {
    let mut got: Vec<_> = evaluations.iter().map(|e| (e.label.as_str(), e.reach_m)).collect();
    got.sort_by(|a, b| a.0.cmp(b.0));
    got
}

#[test]
fn every_shape_reads_the_reach() {
    let expected = [("chair", Some(1.0)), ("closed door", Some(0.9)), ("wet floor", None)];
    let answers = [
        r#"{"evaluations": [
            {"label": "closed door", "anxiety_score": 2, "reach_m": 0.9},
            {"label": "chair", "anxiety_score": 3, "reach_m": "1 m"},
            {"label": "wet floor", "anxiety_score": 3, "reach_m": null}]}"#,
        r#"{"scores": [
            {"label": "closed door", "anxiety_score": 2, "reach_m": "90 cm"},
            {"label": "chair", "anxiety_score": 3, "reach_m": 1},
            {"label": "wet floor", "anxiety_score": 3}]}"#,
        r#"{"closed door": {"anxiety_score": 2, "reach_m": "0.9m"},
            "chair": {"anxiety_score": 3, "reach_m": "1.0 metres"},
            "wet floor": {"anxiety_score": 3, "reach_m": "none"}}"#,
        r#"{"anxiety_reasoning": {"closed door": "may open"},
            "anxiety_score": {"closed door": 2, "chair": 3, "wet floor": 3},
            "reach_m": {"Closed Door": 0.9, "chair": "1 m", "wet floor": null}}"#,
    ];
    for answer in answers {
        assert_eq!(reaches(&parse_evaluator(answer).unwrap()), expected, "{answer}");
    }
}

#[test]
fn answers_without_reach_read_as_before() {
    let reference = r#"{"anxiety_reasoning": {"closed door": "Someone could push it open."},
                        "anxiety_score": {"closed door": 1}}"#;
    assert_eq!(reaches(&parse_evaluator(reference).unwrap()), [("closed door", None)]);
    let list = r#"{"evaluations": [{"label": "door", "anxiety_score": 2}]}"#;
    assert_eq!(reaches(&parse_evaluator(list).unwrap()), [("door", None)]);
}

#[test]
fn bad_reaches_name_where_they_were_written() {
    let cases = [
        (
            r#"{"evaluations": [{"label": "door", "anxiety_score": 2, "reach_m": 7}]}"#,
            "evaluations[0].reach_m",
        ),
        (r#"{"door": {"anxiety_score": 2, "reach_m": "-1 m"}}"#, "door.reach_m"),
        (r#"{"anxiety_score": {"door": 2}, "reach_m": {"Door": 12}}"#, "reach_m.Door"),
    ];
    for (answer, field) in cases {
        match parse_evaluator(answer) {
            Err(ParseError::ReachOutOfRange { field: got, .. }) => assert_eq!(got, field),
            other => panic!("{answer}: {other:?}"),
        }
    }
    let unreadable =
        r#"{"evaluations": [{"label": "door", "anxiety_score": 2, "reach_m": "far"}]}"#;
    assert!(matches!(
        parse_evaluator(unreadable),
        Err(ParseError::WrongType { ref field, .. }) if field == "evaluations[0].reach_m"
    ));
    let not_a_map = r#"{"anxiety_score": {"door": 2}, "reach_m": 0.9}"#;
    assert!(matches!(
        parse_evaluator(not_a_map),
        Err(ParseError::WrongType { ref field, .. }) if field == "reach_m"
    ));
    // A reach for an object the answer does not score, as for a reasoning without a score.
    let unscored = r#"{"anxiety_score": {"door": 2}, "reach_m": {"chair": 1.0}}"#;
    assert_eq!(parse_evaluator(unscored), Err(ParseError::Missing("anxiety_score.chair".into())));
}

#[test]
fn keys_naming_one_label_keep_the_largest_reach() {
    let text = r#"{"anxiety_score": {"Door": 1, "door": 2},
                   "reach_m": {"Door": 0.5, "door": 0.9, " DOOR ": null}}"#;
    assert_eq!(reaches(&parse_evaluator(text).unwrap()), [("door", Some(0.9))]);
}

#[test]
fn pairing_keeps_the_reach_with_its_score() {
    let text = r#"{"evaluations": [{"label": "door", "anxiety_score": 2, "reach_m": 0.8}]}"#;
    let paired = pair_scores(&["closed door".into()], &parse_evaluator(text).unwrap()).unwrap();
    assert_eq!(reaches(&paired), [("closed door", Some(0.8))]);
}

fn label() -> impl Strategy<Value = String> {
    "[a-z]{1,8}( [a-z]{1,8}){0,2}"
}

/// A reach written as a model might: a number, a numeric string, with `m` or in `cm`.
fn written_reach(metres: f32, style: u8) -> Value {
    match style % 4 {
        0 => json!(metres),
        1 => json!(metres.to_string()),
        2 => json!(format!("{metres} m")),
        _ => json!(format!("{}cm", f64::from(metres) * 100.0)),
    }
}

proptest! {
    /// Answers in every shape, each hazard with or without a reach in any written form,
    /// read back the reaches as written (to f32 precision for centimetres).
    #[test]
    fn reaches_round_trip_in_every_shape(
        entries in proptest::collection::btree_map(
            label(),
            (1u8..=3, proptest::option::of(0.0f32..=5.0), any::<u8>()),
            1..6,
        ),
        shape in 0u8..4,
    ) {
        let entry = |anxiety: u8, reach: Option<f32>, style: u8| {
            let mut e = json!({"anxiety_reasoning": "r", "anxiety_score": anxiety});
            if let Some(r) = reach {
                e["reach_m"] = written_reach(r, style);
            }
            e
        };
        let answer = match shape {
            0 | 1 => {
                let key = if shape == 0 { "evaluations" } else { "hazards" };
                let list: Vec<Value> = entries
                    .iter()
                    .map(|(label, &(a, r, s))| {
                        let mut e = entry(a, r, s);
                        e["label"] = json!(label);
                        e
                    })
                    .collect();
                json!({ key: list })
            }
            2 => Value::Object(
                entries.iter().map(|(label, &(a, r, s))| (label.clone(), entry(a, r, s))).collect(),
            ),
            _ => {
                let scores: Map<String, Value> =
                    entries.iter().map(|(l, &(a, _, _))| (l.clone(), json!(a))).collect();
                let reach: Map<String, Value> = entries
                    .iter()
                    .filter_map(|(l, &(_, r, s))| Some((l.clone(), written_reach(r?, s))))
                    .collect();
                json!({"anxiety_score": scores, "reach_m": reach})
            }
        };
        let got = parse_evaluator(&answer.to_string()).unwrap();
        prop_assert_eq!(got.len(), entries.len());
        for e in &got {
            let (anxiety, reach, _) = entries[&e.label];
            prop_assert_eq!(e.anxiety, anxiety);
            match (e.reach_m, reach) {
                (None, None) => {}
                (Some(read), Some(wrote)) => prop_assert!((read - wrote).abs() <= 1e-5, "{read} vs {wrote}"),
                (read, wrote) => prop_assert!(false, "{:?} read as {:?}", wrote, read),
            }
        }
    }

    #[test]
    fn reach_text_never_panics(reach in "(?s).{0,30}") {
        let text = json!({"anxiety_score": {"door": 2}, "reach_m": {"door": reach}}).to_string();
        let _ = parse_evaluator(&text);
        let text = json!({"evaluations": [{"label": "door", "anxiety_score": 2, "reach_m": reach}]});
        let _ = parse_evaluator(&text.to_string());
    }
}
