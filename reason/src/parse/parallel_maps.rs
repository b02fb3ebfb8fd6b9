//! The evaluator's answer in the reference implementation's shape: two parallel maps
//! keyed by hazard label, `{"anxiety_reasoning": {label: text}, "anxiety_score": {label:
//! score}}`, with an optional third, `"reach_m": {label: metres}`, paired by the
//! normalised label.
//!
//! Pairing follows the entry shapes' rule for partial entries: a reasoning or a reach
//! without a score is an error naming `anxiety_score.<label>`, a score without a reasoning
//! or reach is kept with an empty reasoning and no reach (both are optional everywhere).
//! Keys that normalise to the same label are one hazard: the highest score and the
//! largest reach win (the cautious reading) and the reasoning is the first non-empty one
//! in key order, so the result never depends on map order.

use std::collections::BTreeMap;

use lac_shared::normalize_label;
use serde_json::{Map, Value};

use super::{Evaluation, ParseError, REACH, reach_value, score};

/// Field holding the scores by label.
pub const SCORES: &str = "anxiety_score";
/// Field holding the reasoning by label.
pub const REASONING: &str = "anxiety_reasoning";

/// Whether `map` is written in the parallel-maps shape: either field holds an object.
pub fn is_parallel_maps(map: &Map<String, Value>) -> bool {
    [SCORES, REASONING].iter().any(|k| map.get(*k).is_some_and(Value::is_object))
}

/// One of the two maps, in key order; absent or `null` is empty when `required` is false.
fn by_label<'a>(
    map: &'a Map<String, Value>,
    field: &str,
    required: bool,
) -> Result<BTreeMap<&'a str, &'a Value>, ParseError> {
    match map.get(field) {
        Some(Value::Object(entries)) => Ok(entries.iter().map(|(k, v)| (k.as_str(), v)).collect()),
        None | Some(Value::Null) if !required => Ok(BTreeMap::new()),
        None | Some(Value::Null) => Err(ParseError::Missing(field.into())),
        Some(_) => Err(ParseError::WrongType {
            field: field.into(),
            expected: "a map from hazardous object to value",
        }),
    }
}

fn reasoning_text(value: &Value, field: &str) -> Result<String, ParseError> {
    match value {
        Value::String(s) => Ok(s.trim().to_owned()),
        Value::Array(parts) if parts.iter().all(Value::is_string) => {
            Ok(parts.iter().filter_map(Value::as_str).collect::<Vec<_>>().join(" "))
        }
        Value::Null => Ok(String::new()),
        _ => Err(ParseError::WrongType { field: field.into(), expected: "a string" }),
    }
}

/// Reads the parallel maps into one evaluation per normalised label, in label order.
pub fn parse_parallel_maps(map: &Map<String, Value>) -> Result<Vec<Evaluation>, ParseError> {
    let scores = by_label(map, SCORES, true)?;
    let reasonings = by_label(map, REASONING, false)?;

    let mut anxiety: BTreeMap<String, u8> = BTreeMap::new();
    for (key, value) in &scores {
        let label = normalize_label(key);
        let level = score(value, &format!("{SCORES}.{key}"))?;
        if label.is_empty() {
            continue;
        }
        let kept = anxiety.entry(label).or_insert(level);
        *kept = (*kept).max(level);
    }
    let mut reasoning: BTreeMap<String, String> = BTreeMap::new();
    for (key, value) in &reasonings {
        let label = normalize_label(key);
        let text = reasoning_text(value, &format!("{REASONING}.{key}"))?;
        if label.is_empty() {
            continue;
        }
        if !anxiety.contains_key(&label) {
            return Err(ParseError::Missing(format!("{SCORES}.{key}")));
        }
        let kept = reasoning.entry(label).or_default();
        if kept.is_empty() {
            *kept = text;
        }
    }
    let mut reach: BTreeMap<String, f32> = BTreeMap::new();
    for (key, value) in by_label(map, REACH, false)? {
        let label = normalize_label(key);
        let metres = reach_value(Some(value), &format!("{REACH}.{key}"))?;
        if label.is_empty() {
            continue;
        }
        if !anxiety.contains_key(&label) {
            return Err(ParseError::Missing(format!("{SCORES}.{key}")));
        }
        if let Some(metres) = metres {
            let kept = reach.entry(label).or_insert(metres);
            *kept = kept.max(metres);
        }
    }
    Ok(anxiety
        .into_iter()
        .map(|(label, anxiety)| {
            let reasoning = reasoning.remove(&label).unwrap_or_default();
            let reach_m = reach.get(&label).copied();
            Evaluation { label, anxiety, reasoning, reach_m }
        })
        .collect())
}
