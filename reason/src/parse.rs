//! Reads what real models answer: finds the JSON object inside code fences or prose,
//! accepts `"None"` for empty lists, scores written as strings, label case and spacing
//! differences and duplicates, and an optional reach per hazard; rejects missing fields,
//! scores outside 1..3, reaches outside 0..5 m and non-JSON with an error precise enough
//! to re-ask the model with.

mod parallel_maps;
mod reach;

use lac_shared::normalize_label;
use serde_json::{Map, Value};

pub use parallel_maps::{is_parallel_maps, parse_parallel_maps};
pub use reach::{REACH, reach_value};

/// Largest model answer considered.
pub const MAX_ANSWER_BYTES: usize = 256 * 1024;
/// Most labels kept from one answer.
pub const MAX_LABELS: usize = 64;
/// Longest label kept, in characters (the shared label rule's bound).
pub use lac_shared::MAX_LABEL_CHARS;

/// Why a model answer cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParseError {
    #[error("the answer is {0} bytes, more than {MAX_ANSWER_BYTES}")]
    TooLong(usize),
    #[error("the answer contains no JSON object")]
    NoJson,
    #[error("the answer's JSON is invalid: {0}")]
    InvalidJson(String),
    #[error("field `{0}` is missing")]
    Missing(String),
    #[error("field `{field}` must be {expected}")]
    WrongType { field: String, expected: &'static str },
    #[error("`{field}` is {value}, but anxiety scores must be 1, 2 or 3")]
    ScoreOutOfRange { field: String, value: String },
    #[error("no anxiety score was given for hazardous object `{0}`")]
    Unscored(String),
    #[error("`{field}` is {value} m, but a reach must be 0 to 5 m")]
    ReachOutOfRange { field: String, value: f64 },
}

/// The hazard reasoner's answer.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReasonerAnswer {
    pub description: String,
    pub object_list: Vec<String>,
    pub hazard_reasoning: String,
    /// Normalised, deduplicated labels; empty when the model said "None".
    pub hazardous_objects: Vec<String>,
}

/// One emotion-evaluator score.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    pub label: String,
    pub anxiety: u8,
    pub reasoning: String,
    /// How far the object can move, in metres, when the answer says (`reach_m`).
    pub reach_m: Option<f32>,
}

fn is_none_word(label: &str) -> bool {
    matches!(
        label,
        "" | "none" | "n/a" | "na" | "null" | "nothing" | "no hazards" | "no hazardous objects"
    )
}

/// Finds the JSON object in a model answer: the content of a ```` ``` ```` fence, the whole
/// text, or the first balanced `{...}` in surrounding prose that parses.
pub fn extract_json(text: &str) -> Result<Map<String, Value>, ParseError> {
    if text.len() > MAX_ANSWER_BYTES {
        return Err(ParseError::TooLong(text.len()));
    }
    let mut first_error = None;
    let mut try_parse = |candidate: &str| -> Option<Map<String, Value>> {
        match serde_json::from_str::<Value>(candidate.trim()) {
            Ok(Value::Object(map)) => Some(map),
            Ok(_) => None,
            Err(e) => {
                first_error.get_or_insert_with(|| e.to_string());
                None
            }
        }
    };
    for fenced in fenced_blocks(text) {
        if let Some(map) = try_parse(fenced) {
            return Ok(map);
        }
    }
    if let Some(map) = try_parse(text) {
        return Ok(map);
    }
    for (tried, start) in text.match_indices('{').map(|(i, _)| i).enumerate() {
        if tried >= 64 {
            break;
        }
        if let Some(end) = balanced_end(&text[start..])
            && let Some(map) = try_parse(&text[start..start + end])
        {
            return Ok(map);
        }
    }
    match first_error {
        Some(e) if text.contains('{') => Err(ParseError::InvalidJson(e)),
        _ => Err(ParseError::NoJson),
    }
}

/// Bodies of Markdown code fences (```` ```json ... ``` ````).
fn fenced_blocks(text: &str) -> Vec<&str> {
    let mut blocks = Vec::new();
    let mut rest = text;
    while let Some(open) = rest.find("```") {
        let after = &rest[open + 3..];
        // Skip an info string such as `json` up to the end of the line.
        let body_start = after.find('\n').map(|i| i + 1).unwrap_or(0);
        let body = &after[body_start..];
        let Some(close) = body.find("```") else { break };
        blocks.push(&body[..close]);
        rest = &body[close + 3..];
    }
    blocks
}

/// Length of the balanced `{...}` at the start of `text`, respecting JSON strings.
fn balanced_end(text: &str) -> Option<usize> {
    let mut depth = 0usize;
    let mut in_string = false;
    let mut escaped = false;
    for (i, c) in text.char_indices() {
        if in_string {
            match c {
                _ if escaped => escaped = false,
                '\\' => escaped = true,
                '"' => in_string = false,
                _ => {}
            }
            continue;
        }
        match c {
            '"' => in_string = true,
            '{' => depth += 1,
            '}' => {
                depth = depth.checked_sub(1)?;
                if depth == 0 {
                    return Some(i + 1);
                }
            }
            _ => {}
        }
    }
    None
}

fn text_field(map: &Map<String, Value>, field: &str, required: bool) -> Result<String, ParseError> {
    match map.get(field) {
        Some(Value::String(s)) => Ok(s.trim().to_owned()),
        Some(Value::Array(parts)) if parts.iter().all(Value::is_string) => {
            Ok(parts.iter().filter_map(Value::as_str).collect::<Vec<_>>().join(" "))
        }
        None | Some(Value::Null) if !required => Ok(String::new()),
        None | Some(Value::Null) => Err(ParseError::Missing(field.into())),
        Some(_) => Err(ParseError::WrongType { field: field.into(), expected: "a string" }),
    }
}

/// A list of labels: an array of strings, `"None"`, or a comma-separated string.
fn label_list(
    map: &Map<String, Value>,
    field: &str,
    required: bool,
) -> Result<Vec<String>, ParseError> {
    let raw: Vec<String> = match map.get(field) {
        None | Some(Value::Null) if !required => Vec::new(),
        None => return Err(ParseError::Missing(field.into())),
        Some(Value::Null) => Vec::new(),
        Some(Value::String(s)) => s.split([',', ';', '\n']).map(str::to_owned).collect(),
        Some(Value::Array(items)) => {
            let mut labels = Vec::with_capacity(items.len());
            for item in items {
                match item {
                    Value::String(s) => labels.push(s.clone()),
                    // {"label": "..."} / {"name": "..."} entries.
                    Value::Object(o) => {
                        match ["label", "name", "object"].iter().find_map(|k| o.get(*k)) {
                            Some(Value::String(s)) => labels.push(s.clone()),
                            _ => {
                                return Err(ParseError::WrongType {
                                    field: field.into(),
                                    expected: "a list of strings",
                                });
                            }
                        }
                    }
                    _ => {
                        return Err(ParseError::WrongType {
                            field: field.into(),
                            expected: "a list of strings",
                        });
                    }
                }
            }
            labels
        }
        Some(_) => {
            return Err(ParseError::WrongType {
                field: field.into(),
                expected: "a list of strings or \"None\"",
            });
        }
    };
    let mut labels: Vec<String> = Vec::new();
    for label in raw.iter().map(|l| normalize_label(l)) {
        if !is_none_word(&label) && !labels.contains(&label) && labels.len() < MAX_LABELS {
            labels.push(label);
        }
    }
    Ok(labels)
}

/// Parses the hazard reasoner's answer.
pub fn parse_reasoner(text: &str) -> Result<ReasonerAnswer, ParseError> {
    let map = extract_json(text)?;
    Ok(ReasonerAnswer {
        description: text_field(&map, "description", false)?,
        object_list: label_list(&map, "object_list", false)?,
        hazard_reasoning: text_field(&map, "hazard_reasoning", true)?,
        hazardous_objects: label_list(&map, "hazardous_objects", true)?,
    })
}

/// An anxiety score: 1, 2 or 3 as an integer, integral float, or string (`"2"`, `"2/3"`).
fn score(value: &Value, field: &str) -> Result<u8, ParseError> {
    let out_of_range =
        |shown: String| ParseError::ScoreOutOfRange { field: field.into(), value: shown };
    let number = match value {
        Value::Number(n) => n.as_f64(),
        Value::String(s) => {
            let s = s.trim();
            let s = s.strip_suffix("/3").unwrap_or(s).trim();
            s.parse::<f64>().ok()
        }
        _ => None,
    };
    match number {
        Some(n) if n.fract() == 0.0 && (1.0..=3.0).contains(&n) => Ok(n as u8),
        Some(_) => Err(out_of_range(value.to_string())),
        None => {
            Err(ParseError::WrongType { field: field.into(), expected: "an integer score 1..3" })
        }
    }
}

fn evaluation_of(
    label: &str,
    entry: &Map<String, Value>,
    path: &str,
) -> Result<Evaluation, ParseError> {
    let score_field = format!("{path}.anxiety_score");
    let value = entry
        .get("anxiety_score")
        .or_else(|| entry.get("score"))
        .or_else(|| entry.get("anxiety"))
        .ok_or_else(|| ParseError::Missing(score_field.clone()))?;
    let anxiety = score(value, &score_field)?;
    let reasoning = text_field(entry, "anxiety_reasoning", false)?;
    let reasoning =
        if reasoning.is_empty() { text_field(entry, "reasoning", false)? } else { reasoning };
    let reach_m = reach_value(entry.get(REACH), &format!("{path}.{REACH}"))?;
    Ok(Evaluation { label: normalize_label(label), anxiety, reasoning, reach_m })
}

/// Parses the emotion evaluator's answer. One answer is read in one shape, the first of
/// these that it has (fields outside that shape are ignored):
/// 1. `{"evaluations": [{"label", "anxiety_reasoning", "anxiety_score", "reach_m"}]}`;
/// 2. the reference implementation's parallel maps, `{"anxiety_reasoning": {label: text},
///    "anxiety_score": {label: score}}` with an optional `"reach_m": {label: metres}`,
///    paired by normalised label ([`parse_parallel_maps`]);
/// 3. a list of such entries under any other key;
/// 4. a map from label to `{"anxiety_reasoning", "anxiety_score", "reach_m"}`.
///
/// In every shape a score is required, its reasoning and reach optional ([`reach_value`]
/// reads the reach).
pub fn parse_evaluator(text: &str) -> Result<Vec<Evaluation>, ParseError> {
    let map = extract_json(text)?;
    if !map.contains_key("evaluations") && is_parallel_maps(&map) {
        return parse_parallel_maps(&map);
    }
    let list = map.get("evaluations").or_else(|| {
        map.values().find(|v| v.as_array().is_some_and(|a| a.iter().all(Value::is_object)))
    });
    let mut evaluations: Vec<Evaluation> = Vec::new();
    let mut push = |e: Evaluation| {
        if !e.label.is_empty() && !evaluations.iter().any(|known| known.label == e.label) {
            evaluations.push(e);
        }
    };
    match list {
        Some(Value::Array(items)) => {
            for (i, item) in items.iter().enumerate() {
                let path = format!("evaluations[{i}]");
                let entry = item
                    .as_object()
                    .ok_or(ParseError::WrongType { field: path.clone(), expected: "an object" })?;
                let label = ["label", "object", "name", "hazardous_object"]
                    .iter()
                    .find_map(|k| entry.get(*k).and_then(Value::as_str))
                    .ok_or_else(|| ParseError::Missing(format!("{path}.label")))?;
                push(evaluation_of(label, entry, &path)?);
            }
        }
        Some(_) => {
            return Err(ParseError::WrongType { field: "evaluations".into(), expected: "a list" });
        }
        None => {
            for (label, entry) in &map {
                let Value::Object(entry) = entry else {
                    return Err(ParseError::Missing("evaluations".into()));
                };
                push(evaluation_of(label, entry, label)?);
            }
        }
    }
    Ok(evaluations)
}

/// Pairs every hazardous object with its score. Each object needs one (matched after
/// normalisation, or when one label contains the other); extra scores are ignored.
pub fn pair_scores(
    hazardous: &[String],
    evaluations: &[Evaluation],
) -> Result<Vec<Evaluation>, ParseError> {
    hazardous
        .iter()
        .map(|label| {
            let found = evaluations.iter().find(|e| &e.label == label).or_else(|| {
                evaluations
                    .iter()
                    .find(|e| e.label.contains(label.as_str()) || label.contains(e.label.as_str()))
            });
            found
                .map(|e| Evaluation { label: label.clone(), ..e.clone() })
                .ok_or_else(|| ParseError::Unscored(label.clone()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const PLAIN: &str = r#"{"description":"An office.","object_list":["Desk","closed door"],
        "hazard_reasoning":"The door may open.","hazardous_objects":["Closed  Door"]}"#;

    #[test]
    fn plain_fenced_and_prose_wrapped_answers() {
        let expected = ReasonerAnswer {
            description: "An office.".into(),
            object_list: vec!["desk".into(), "closed door".into()],
            hazard_reasoning: "The door may open.".into(),
            hazardous_objects: vec!["closed door".into()],
        };
        assert_eq!(parse_reasoner(PLAIN).unwrap(), expected);
        assert_eq!(parse_reasoner(&format!("```json\n{PLAIN}\n```")).unwrap(), expected);
        let prose = format!(
            "Sure! Here is my analysis {{of the scene}}:\n{PLAIN}\nLet me know {{if}} more."
        );
        assert_eq!(parse_reasoner(&prose).unwrap(), expected);
    }

    #[test]
    fn none_forms_mean_no_hazards() {
        for none in [r#""None""#, r#"["None"]"#, "[]", "null", r#""none.""#] {
            let text =
                format!(r#"{{"hazard_reasoning":"nothing moves","hazardous_objects":{none}}}"#);
            assert_eq!(
                parse_reasoner(&text).unwrap().hazardous_objects,
                Vec::<String>::new(),
                "{none}"
            );
        }
    }

    #[test]
    fn duplicates_and_comma_strings() {
        let text = r#"{"hazard_reasoning":"x","hazardous_objects":"wet floor sign, Wet floor sign ,chair"}"#;
        assert_eq!(
            parse_reasoner(text).unwrap().hazardous_objects,
            vec!["wet floor sign", "chair"]
        );
    }

    #[test]
    fn precise_errors() {
        assert_eq!(parse_reasoner("I cannot see anything."), Err(ParseError::NoJson));
        assert!(matches!(
            parse_reasoner(r#"{"hazard_reasoning": "x", "hazardous_objects": [}"#),
            Err(ParseError::InvalidJson(_))
        ));
        assert_eq!(
            parse_reasoner(r#"{"hazardous_objects":[]}"#),
            Err(ParseError::Missing("hazard_reasoning".into()))
        );
        assert_eq!(
            parse_reasoner(r#"{"hazard_reasoning":"x","hazardous_objects":7}"#),
            Err(ParseError::WrongType {
                field: "hazardous_objects".into(),
                expected: "a list of strings or \"None\""
            })
        );
    }

    #[test]
    fn evaluator_shapes_and_scores() {
        let list = r#"{"evaluations":[{"label":"Closed door","anxiety_reasoning":"may open","anxiety_score":"2"},
            {"label":"chair","anxiety_reasoning":"person","anxiety_score":3.0}]}"#;
        let got = parse_evaluator(list).unwrap();
        assert_eq!(
            got.iter().map(|e| (e.label.as_str(), e.anxiety)).collect::<Vec<_>>(),
            [("closed door", 2), ("chair", 3)]
        );
        let map = r#"{"closed door": {"anxiety_reasoning":"may open","anxiety_score":"1/3"}}"#;
        assert_eq!(parse_evaluator(map).unwrap()[0].anxiety, 1);
        for bad in ["0", "4", "2.5", r#""5""#] {
            let text = format!(r#"{{"evaluations":[{{"label":"door","anxiety_score":{bad}}}]}}"#);
            assert!(
                matches!(parse_evaluator(&text), Err(ParseError::ScoreOutOfRange { .. })),
                "{bad}"
            );
        }
        let missing = r#"{"evaluations":[{"label":"door","anxiety_reasoning":"r"}]}"#;
        assert_eq!(
            parse_evaluator(missing),
            Err(ParseError::Missing("evaluations[0].anxiety_score".into()))
        );
    }

    #[test]
    fn pairing_requires_a_score_per_hazard() {
        let evals = vec![
            Evaluation {
                label: "door".into(),
                anxiety: 2,
                reasoning: "r".into(),
                reach_m: Some(0.9),
            },
            Evaluation {
                label: "extra".into(),
                anxiety: 1,
                reasoning: String::new(),
                reach_m: None,
            },
        ];
        let paired = pair_scores(&["closed door".into()], &evals).unwrap();
        assert_eq!((paired[0].label.as_str(), paired[0].anxiety), ("closed door", 2));
        assert_eq!(paired[0].reach_m, Some(0.9), "the reach goes with the score");
        assert_eq!(
            pair_scores(&["chair".into()], &evals),
            Err(ParseError::Unscored("chair".into()))
        );
    }

    proptest! {
        #[test]
        fn parsers_never_panic(text in "(?s).{0,300}") {
            let _ = parse_reasoner(&text);
            let _ = parse_evaluator(&text);
        }

        #[test]
        fn json_is_found_in_any_prose(prefix in "[^{}`]{0,40}", suffix in "[^{}`]{0,40}") {
            let text = format!("{prefix}{PLAIN}{suffix}");
            prop_assert_eq!(parse_reasoner(&text).unwrap().hazardous_objects, vec!["closed door".to_string()]);
        }

        #[test]
        fn normalized_labels_are_fixed_points(label in ".{0,60}") {
            let once = normalize_label(&label);
            prop_assert_eq!(normalize_label(&once), once.clone());
        }
    }
}
