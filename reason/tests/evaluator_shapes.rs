//! The emotion evaluator's answer in every accepted shape — the `evaluations` list, the
//! reference implementation's parallel `anxiety_reasoning` / `anxiety_score` maps, a list
//! under another key, a map of entries — with the same strictness on scores and labels,
//! and what a mix of shapes in one answer or across the two stages reads as.

use lac_reason::parse::{Evaluation, ParseError, pair_scores, parse_evaluator, parse_reasoner};
use proptest::prelude::*;
use serde_json::json;

fn scored(evaluations: &[Evaluation]) -> Vec<(&str, u8, &str)> {
    evaluations.iter().map(|e| (e.label.as_str(), e.anxiety, e.reasoning.as_str())).collect()
}

fn sorted(mut evaluations: Vec<Evaluation>) -> Vec<Evaluation> {
    evaluations.sort_by(|a, b| a.label.cmp(&b.label));
    evaluations
}

const REFERENCE: &str = r#"{"anxiety_reasoning": {"closed door": "Someone could push it open."}, "anxiety_score": {"closed door": 1}}"#;

#[test]
fn the_reference_shape_is_read() {
    let got = parse_evaluator(REFERENCE).unwrap();
    assert_eq!(scored(&got), [("closed door", 1, "Someone could push it open.")]);
}

#[test]
fn the_reference_shape_fenced_or_in_prose() {
    let expected = [("closed door", 1, "Someone could push it open.")];
    let fenced = format!("```json\n{REFERENCE}\n```");
    assert_eq!(scored(&parse_evaluator(&fenced).unwrap()), expected);
    let prose = format!("Here are my scores {{as asked}}:\n{REFERENCE}\nStay safe {{ok}}.");
    assert_eq!(scored(&parse_evaluator(&prose).unwrap()), expected);
}

#[test]
fn reference_labels_are_normalised_and_paired_by_key() {
    let text = r#"{"anxiety_reasoning": {"Closed  Door": "may open", "wet floor sign.": "I may slip"},
                   "anxiety_score": {"closed door": "2", "Wet Floor Sign": 3.0}}"#;
    let got = sorted(parse_evaluator(text).unwrap());
    assert_eq!(scored(&got), [("closed door", 2, "may open"), ("wet floor sign", 3, "I may slip")]);
}

#[test]
fn reference_scores_have_the_same_strictness() {
    for (written, expected) in [("1", 1), (r#""2""#, 2), (r#""3/3""#, 3), ("2.0", 2)] {
        let text = format!(r#"{{"anxiety_score": {{"door": {written}}}}}"#);
        assert_eq!(parse_evaluator(&text).unwrap()[0].anxiety, expected, "{written}");
    }
    for bad in ["0", "4", "2.5", r#""5""#, "-1"] {
        let text = format!(
            r#"{{"anxiety_reasoning": {{"door": "r"}}, "anxiety_score": {{"Door": {bad}}}}}"#
        );
        assert_eq!(
            parse_evaluator(&text).map_err(|e| match e {
                ParseError::ScoreOutOfRange { field, .. } => field,
                other => other.to_string(),
            }),
            Err("anxiety_score.Door".to_string()),
            "{bad}"
        );
    }
    for bad in [r#""high""#, "true", r#"{"score": 2}"#, "[2]"] {
        let text = format!(r#"{{"anxiety_score": {{"door": {bad}}}}}"#);
        assert_eq!(
            parse_evaluator(&text),
            Err(ParseError::WrongType {
                field: "anxiety_score.door".into(),
                expected: "an integer score 1..3"
            }),
            "{bad}"
        );
    }
}

#[test]
fn a_reasoning_without_a_score_is_an_error_naming_it() {
    let text = r#"{"anxiety_reasoning": {"closed door": "may open", "chair": "may move"},
                   "anxiety_score": {"closed door": 2}}"#;
    assert_eq!(parse_evaluator(text), Err(ParseError::Missing("anxiety_score.chair".into())));
    // Only reasoning, no score map at all.
    let text = r#"{"anxiety_reasoning": {"closed door": "may open"}}"#;
    assert_eq!(parse_evaluator(text), Err(ParseError::Missing("anxiety_score".into())));
}

#[test]
fn a_score_without_a_reasoning_is_kept_with_an_empty_reasoning() {
    let text = r#"{"anxiety_reasoning": {"closed door": "may open"},
                   "anxiety_score": {"closed door": 2, "chair": 3}}"#;
    let got = sorted(parse_evaluator(text).unwrap());
    assert_eq!(scored(&got), [("chair", 3, ""), ("closed door", 2, "may open")]);
    let no_reasoning = r#"{"anxiety_score": {"chair": 1}, "anxiety_reasoning": null}"#;
    assert_eq!(scored(&parse_evaluator(no_reasoning).unwrap()), [("chair", 1, "")]);
}

#[test]
fn reference_maps_of_the_wrong_type_are_named() {
    let text = r#"{"anxiety_reasoning": {"door": "r"}, "anxiety_score": [1]}"#;
    assert_eq!(
        parse_evaluator(text),
        Err(ParseError::WrongType {
            field: "anxiety_score".into(),
            expected: "a map from hazardous object to value"
        })
    );
    let text = r#"{"anxiety_reasoning": "everything may move", "anxiety_score": {"door": 2}}"#;
    assert!(
        matches!(parse_evaluator(text), Err(ParseError::WrongType { ref field, .. }) if field == "anxiety_reasoning"),
        "{:?}",
        parse_evaluator(text)
    );
    let text = r#"{"anxiety_reasoning": {"door": 7}, "anxiety_score": {"door": 2}}"#;
    assert_eq!(
        parse_evaluator(text),
        Err(ParseError::WrongType { field: "anxiety_reasoning.door".into(), expected: "a string" })
    );
}

#[test]
fn keys_naming_one_label_keep_the_highest_score() {
    let text = r#"{"anxiety_reasoning": {"Door": "", "door": "may open"},
                   "anxiety_score": {"Door": 1, "door": 3, " DOOR ": 2}}"#;
    assert_eq!(scored(&parse_evaluator(text).unwrap()), [("door", 3, "may open")]);
}

/// The same three scores written in each shape read as the same evaluations.
#[test]
fn every_shape_reads_the_same_scores() {
    let expected = vec![
        Evaluation {
            label: "chair".into(),
            anxiety: 3,
            reasoning: "a person sits".into(),
            reach_m: None,
        },
        Evaluation {
            label: "closed door".into(),
            anxiety: 2,
            reasoning: "may open".into(),
            reach_m: None,
        },
        Evaluation {
            label: "wet floor sign".into(),
            anxiety: 1,
            reasoning: "far away".into(),
            reach_m: None,
        },
    ];
    let entry = |e: &Evaluation| json!({"label": e.label, "anxiety_reasoning": e.reasoning, "anxiety_score": e.anxiety});
    let list = json!({"evaluations": expected.iter().map(entry).collect::<Vec<_>>()});
    let other_key = json!({"scores": expected.iter().map(entry).collect::<Vec<_>>()});
    let by_label: serde_json::Map<String, serde_json::Value> = expected
        .iter()
        .map(|e| {
            (e.label.clone(), json!({"anxiety_reasoning": e.reasoning, "anxiety_score": e.anxiety}))
        })
        .collect();
    let reference = json!({
        "anxiety_reasoning": expected.iter().map(|e| (e.label.clone(), json!(e.reasoning))).collect::<serde_json::Map<_, _>>(),
        "anxiety_score": expected.iter().map(|e| (e.label.clone(), json!(e.anxiety))).collect::<serde_json::Map<_, _>>(),
    });
    for (shape, answer) in [
        ("list", list),
        ("list under another key", other_key),
        ("map of entries", serde_json::Value::Object(by_label)),
        ("reference", reference),
    ] {
        let got = sorted(parse_evaluator(&answer.to_string()).unwrap());
        assert_eq!(got, expected, "{shape}");
    }
}

/// A mix inside one answer is read in one shape: the `evaluations` list before the
/// parallel maps, the parallel maps before label entries; the rest is ignored, so a
/// hazard scored only outside the chosen shape is unscored when paired.
#[test]
fn a_mix_inside_one_answer_reads_one_shape() {
    let list_and_maps = r#"{"evaluations": [{"label": "door", "anxiety_score": 2}],
                            "anxiety_score": {"door": 3, "chair": 3}}"#;
    assert_eq!(scored(&parse_evaluator(list_and_maps).unwrap()), [("door", 2, "")]);

    let maps_and_entry = r#"{"anxiety_score": {"door": 1}, "anxiety_reasoning": {"door": "r"},
                             "chair": {"anxiety_score": 3, "anxiety_reasoning": "person"}}"#;
    let got = parse_evaluator(maps_and_entry).unwrap();
    assert_eq!(scored(&got), [("door", 1, "r")]);
    assert_eq!(
        pair_scores(&["door".into(), "chair".into()], &got),
        Err(ParseError::Unscored("chair".into()))
    );

    // An empty list elsewhere in the answer does not hide the parallel maps.
    let maps_and_empty_list = r#"{"object_list": [], "anxiety_score": {"door": 2}}"#;
    assert_eq!(scored(&parse_evaluator(maps_and_empty_list).unwrap()), [("door", 2, "")]);
}

/// The reasoner's answer and a reference-shape evaluator answer, paired as the backend
/// pairs them, and a list-shape evaluator answer for the same reasoner answer.
#[test]
fn stages_in_different_shapes_pair_the_same() {
    let reasoner = "```json\n{\"description\": \"A corridor.\", \"hazard_reasoning\": \"The door may open.\", \
                    \"hazardous_objects\": [\"Closed door\", \"wet floor sign\"]}\n```";
    let hazardous = parse_reasoner(reasoner).unwrap().hazardous_objects;
    let reference = r#"{"anxiety_reasoning": {"closed door": "may open", "Wet floor sign": "slip"},
                        "anxiety_score": {"Closed Door": 2, "wet floor sign": 3}}"#;
    let list = r#"{"evaluations": [{"label": "wet floor sign", "anxiety_reasoning": "slip", "anxiety_score": 3},
                   {"label": "closed door", "anxiety_reasoning": "may open", "anxiety_score": 2}]}"#;
    let expected = [("closed door", 2, "may open"), ("wet floor sign", 3, "slip")];
    for answer in [reference, list] {
        let paired = pair_scores(&hazardous, &parse_evaluator(answer).unwrap()).unwrap();
        assert_eq!(scored(&paired), expected, "{answer}");
    }
}

fn label() -> impl Strategy<Value = String> {
    "[a-z]{1,8}( [a-z]{1,8}){0,2}"
}

/// Writes a normalised label as a model might: other case, doubled or padded spaces.
fn written(label: &str, style: u8) -> String {
    match style % 4 {
        0 => label.to_string(),
        1 => label.to_uppercase(),
        2 => format!("  {}", label.replace(' ', "  ")),
        _ => label.split(' ').map(capitalised).collect::<Vec<_>>().join(" "),
    }
}

fn capitalised(word: &str) -> String {
    let mut chars = word.chars();
    chars.next().map(|c| c.to_uppercase().chain(chars).collect()).unwrap_or_default()
}

fn score_json(anxiety: u8, style: u8) -> serde_json::Value {
    match style % 4 {
        0 => json!(anxiety),
        1 => json!(anxiety.to_string()),
        2 => json!(format!("{anxiety}/3")),
        _ => json!(f64::from(anxiety)),
    }
}

proptest! {
    #[test]
    fn the_evaluator_parser_never_panics(text in "(?s).{0,400}") {
        let _ = parse_evaluator(&text);
    }

    #[test]
    fn near_reference_answers_never_panic(
        reasoning in "[\\[\\]{}\",:a-z0-9 .\\\\]{0,80}",
        scores in "[\\[\\]{}\",:a-z0-9 .\\-/]{0,80}",
    ) {
        let text = format!(r#"{{"anxiety_reasoning": {{{reasoning}}}, "anxiety_score": {{{scores}}}}}"#);
        let _ = parse_evaluator(&text);
    }

    #[test]
    fn reference_answers_round_trip(
        entries in proptest::collection::btree_map(label(), (1u8..=3, "[A-Za-z ,.']{0,40}", any::<u8>(), any::<u8>(), any::<bool>()), 0..8),
        wrapping in 0u8..3,
    ) {
        let mut reasoning = serde_json::Map::new();
        let mut scores = serde_json::Map::new();
        let mut expected = Vec::new();
        for (label, (anxiety, why, label_style, score_style, with_reasoning)) in &entries {
            let key = written(label, *label_style);
            scores.insert(key.clone(), score_json(*anxiety, *score_style));
            if *with_reasoning {
                reasoning.insert(key, json!(why));
            }
            let why = if *with_reasoning { why.trim().to_string() } else { String::new() };
            expected.push(Evaluation {
                label: label.clone(),
                anxiety: *anxiety,
                reasoning: why,
                reach_m: None,
            });
        }
        let answer = json!({"anxiety_reasoning": reasoning, "anxiety_score": scores}).to_string();
        let text = match wrapping {
            0 => answer,
            1 => format!("```json\n{answer}\n```"),
            _ => format!("Scores:\n{answer}\nDone."),
        };
        prop_assert_eq!(sorted(parse_evaluator(&text).unwrap()), expected);
    }
}
