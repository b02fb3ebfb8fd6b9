//! What the scene oracle "saw" in a keyframe and how it says it: the reading (objects in
//! view, hazards with anxiety, reasoning and other names) and the two stages' answers
//! written as model text — JSON, plain, fenced or inside prose, in any evaluator shape
//! the answer parser accepts, with each hazard's reach when it has one — so the report
//! comes out of the real parser.

use serde_json::{Map, Value, json};

/// A hazard as the oracle reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// The name the answer uses.
    pub label: String,
    pub anxiety: u8,
    pub reasoning: String,
    /// Other names for it (the knowledge table's synonyms).
    pub synonyms: Vec<String>,
    /// How far it can move, in metres ([`crate::reach_knowledge`]); `None` if it stays put.
    pub reach_m: Option<f32>,
}

/// Everything the oracle read from one keyframe.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneReading {
    /// Labels of the annotated objects in view, in order, each once.
    pub object_list: Vec<String>,
    pub hazards: Vec<Finding>,
    /// Objects in view that no rule makes a hazard.
    pub harmless: Vec<String>,
}

/// How the JSON object sits in the answer text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Wrapping {
    /// The bare JSON object.
    #[default]
    Plain,
    /// Inside a ```` ```json ```` fence.
    Fenced,
    /// With a sentence before and after.
    Prose,
}

/// Which of the evaluator shapes the answer parser accepts the answer uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EvaluatorShape {
    /// `{"evaluations": [{"label", "anxiety_reasoning", "anxiety_score", "reach_m"}]}`.
    #[default]
    List,
    /// `{label: {"anxiety_reasoning", "anxiety_score", "reach_m"}}`.
    LabelMap,
    /// The reference implementation's `{"anxiety_reasoning": {label: text},
    /// "anxiety_score": {label: n}}`, with `"reach_m": {label: metres}` for the hazards
    /// that have a reach.
    ParallelMaps,
}

impl EvaluatorShape {
    /// Every shape, in the order answers cycle through them.
    pub const ALL: [EvaluatorShape; 3] =
        [EvaluatorShape::List, EvaluatorShape::LabelMap, EvaluatorShape::ParallelMaps];
}

/// The form of one pair of answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AnswerStyle {
    pub wrapping: Wrapping,
    pub evaluator: EvaluatorShape,
}

fn wrap(object: &Value, wrapping: Wrapping) -> String {
    let text = serde_json::to_string_pretty(object).unwrap_or_else(|_| object.to_string());
    match wrapping {
        Wrapping::Plain => text,
        Wrapping::Fenced => format!("```json\n{text}\n```"),
        Wrapping::Prose => {
            format!("Here is my analysis of the image.\n{text}\nI hope this helps the robot.")
        }
    }
}

/// The scene description the reasoner gives.
pub fn description(reading: &SceneReading) -> String {
    if reading.object_list.is_empty() {
        "No annotated objects are in view.".to_string()
    } else {
        format!("In view: {}.", reading.object_list.join(", "))
    }
}

/// The reasoner's hazard reasoning.
pub fn hazard_reasoning(reading: &SceneReading) -> String {
    if reading.hazards.is_empty() {
        return "Nothing in view is known to move, open or make the floor slippery.".to_string();
    }
    let parts: Vec<String> =
        reading.hazards.iter().map(|h| format!("{}: {}", h.label, h.reasoning)).collect();
    parts.join(" ")
}

/// The hazard reasoner's answer.
pub fn reasoner_text(reading: &SceneReading, style: AnswerStyle) -> String {
    let hazardous: Value = if reading.hazards.is_empty() {
        Value::String("None".into())
    } else {
        reading.hazards.iter().map(|h| Value::String(h.label.clone())).collect()
    };
    let object = json!({
        "description": description(reading),
        "object_list": reading.object_list,
        "hazard_reasoning": hazard_reasoning(reading),
        "hazardous_objects": hazardous,
    });
    wrap(&object, style.wrapping)
}

/// A reach as the answer writes it: metres in the shortest decimal that reads back as
/// the same value (0.8, not 0.800000011920929), or `null` when there is none.
fn reach_json(reach_m: Option<f32>) -> Value {
    reach_m
        .and_then(|r| r.to_string().parse::<f64>().ok())
        .and_then(serde_json::Number::from_f64)
        .map_or(Value::Null, Value::Number)
}

/// The emotion evaluator's answer scoring every finding.
pub fn evaluator_text(reading: &SceneReading, style: AnswerStyle) -> String {
    let object = match style.evaluator {
        EvaluatorShape::List => {
            let entries: Vec<Value> = reading
                .hazards
                .iter()
                .map(|h| {
                    json!({
                        "label": h.label,
                        "anxiety_reasoning": h.reasoning,
                        "anxiety_score": h.anxiety,
                        "reach_m": reach_json(h.reach_m),
                    })
                })
                .collect();
            json!({ "evaluations": entries })
        }
        EvaluatorShape::LabelMap => {
            let mut map = Map::new();
            for h in &reading.hazards {
                map.insert(
                    h.label.clone(),
                    json!({
                        "anxiety_reasoning": h.reasoning,
                        "anxiety_score": h.anxiety,
                        "reach_m": reach_json(h.reach_m),
                    }),
                );
            }
            Value::Object(map)
        }
        EvaluatorShape::ParallelMaps => {
            let (mut reasons, mut scores, mut reaches) = (Map::new(), Map::new(), Map::new());
            for h in &reading.hazards {
                reasons.insert(h.label.clone(), Value::String(h.reasoning.clone()));
                scores.insert(h.label.clone(), Value::from(h.anxiety));
                if h.reach_m.is_some() {
                    reaches.insert(h.label.clone(), reach_json(h.reach_m));
                }
            }
            let mut object = json!({ "anxiety_reasoning": reasons, "anxiety_score": scores });
            if !reaches.is_empty() {
                object["reach_m"] = Value::Object(reaches);
            }
            object
        }
    };
    wrap(&object, style.wrapping)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse::{parse_evaluator, parse_reasoner};

    fn reading() -> SceneReading {
        SceneReading {
            object_list: vec!["closed door".into(), "desk".into()],
            hazards: vec![
                Finding {
                    label: "closed door".into(),
                    anxiety: 2,
                    reasoning: "It may open.".into(),
                    synonyms: Vec::new(),
                    reach_m: Some(0.8),
                },
                Finding {
                    label: "wet floor".into(),
                    anxiety: 3,
                    reasoning: "Slippery.".into(),
                    synonyms: Vec::new(),
                    reach_m: None,
                },
            ],
            harmless: vec!["desk".into()],
        }
    }

    #[test]
    fn every_wrapping_parses() {
        for wrapping in [Wrapping::Plain, Wrapping::Fenced, Wrapping::Prose] {
            let style = AnswerStyle { wrapping, evaluator: EvaluatorShape::List };
            let answer = parse_reasoner(&reasoner_text(&reading(), style)).unwrap();
            assert_eq!(answer.hazardous_objects, ["closed door", "wet floor"], "{wrapping:?}");
            assert_eq!(answer.object_list, ["closed door", "desk"]);
        }
    }

    #[test]
    fn every_evaluator_shape_parses() {
        for evaluator in EvaluatorShape::ALL {
            let style = AnswerStyle { wrapping: Wrapping::Fenced, evaluator };
            let mut scores = parse_evaluator(&evaluator_text(&reading(), style)).unwrap();
            scores.sort_by(|a, b| a.label.cmp(&b.label));
            let got: Vec<_> = scores
                .iter()
                .map(|e| (e.label.as_str(), e.anxiety, e.reasoning.as_str(), e.reach_m))
                .collect();
            assert_eq!(
                got,
                [
                    ("closed door", 2, "It may open.", Some(0.8)),
                    ("wet floor", 3, "Slippery.", None)
                ],
                "{evaluator:?}"
            );
        }
    }

    #[test]
    fn no_hazards_say_none() {
        let empty = SceneReading::default();
        let answer = parse_reasoner(&reasoner_text(&empty, AnswerStyle::default())).unwrap();
        assert!(answer.hazardous_objects.is_empty());
        assert!(answer.hazard_reasoning.starts_with("Nothing"));
    }
}
