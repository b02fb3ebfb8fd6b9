//! The paper's two stages as one assembly, shared by every backend that gets model text:
//! the reasoner's answer is parsed, the evaluator's answer is parsed and paired with the
//! hazardous objects, and both become one validated [`HazardReport`].

use crate::backend::{ReasonError, checked};
use crate::parse::{
    Evaluation, ParseError, ReasonerAnswer, pair_scores, parse_evaluator, parse_reasoner,
};
use lac_shared::{Hazard, HazardReport, KeyframeRequest};
use std::collections::BTreeMap;

/// Stage names as reports, metrics and errors spell them.
pub const REASONER: &str = "reasoner";
pub const EVALUATOR: &str = "evaluator";

/// What one stage produced: its parsed value, the model that answered and its latency.
#[derive(Debug, Clone, PartialEq)]
pub struct StageOutcome<T> {
    pub value: T,
    pub model: String,
    pub latency_ms: f64,
}

/// Reads the evaluator's answer: every hazardous object must get a score.
pub fn read_evaluator(hazardous: &[String], text: &str) -> Result<Vec<Evaluation>, ParseError> {
    pair_scores(hazardous, &parse_evaluator(text)?)
}

/// Whether the evaluator is asked at all: only when the reasoner named hazards.
pub fn needs_evaluator(answer: &ReasonerAnswer) -> bool {
    !answer.hazardous_objects.is_empty()
}

/// The report from the two stages' outcomes (no evaluator when there were no hazards).
pub fn report_from_stages(
    keyframe: &KeyframeRequest,
    source: &str,
    reasoner: StageOutcome<ReasonerAnswer>,
    evaluator: Option<StageOutcome<Vec<Evaluation>>>,
) -> Result<HazardReport, ReasonError> {
    let mut models = BTreeMap::from([(REASONER.to_string(), reasoner.model)]);
    let mut latency = BTreeMap::from([(REASONER.to_string(), reasoner.latency_ms.max(0.0))]);
    let mut hazards = Vec::new();
    if let Some(evaluator) = evaluator {
        models.insert(EVALUATOR.into(), evaluator.model);
        latency.insert(EVALUATOR.into(), evaluator.latency_ms.max(0.0));
        hazards = evaluator
            .value
            .into_iter()
            .map(|e| Hazard {
                label: e.label,
                anxiety: e.anxiety,
                reasoning: e.reasoning,
                reach_m: e.reach_m,
            })
            .collect();
    }
    let answer = reasoner.value;
    checked(HazardReport {
        robot_id: keyframe.robot_id.clone(),
        keyframe_seq: keyframe.seq,
        stamp: keyframe.stamp,
        description: answer.description,
        object_list: answer.object_list,
        hazard_reasoning: answer.hazard_reasoning,
        hazards,
        source: source.into(),
        models,
        latency_ms: latency,
    })
}

/// One stage's answer as model text.
#[derive(Debug, Clone, PartialEq)]
pub struct StageText {
    pub text: String,
    pub model: String,
    pub latency_ms: f64,
}

/// The two-stage assembly for a backend that already has both answers' text (one
/// attempt per stage): `evaluator` writes the evaluator's answer for the parsed reasoner
/// answer and is called only when the reasoner named hazards.
pub fn report_from_texts(
    keyframe: &KeyframeRequest,
    source: &str,
    reasoner: StageText,
    evaluator: impl FnOnce(&ReasonerAnswer) -> StageText,
) -> Result<HazardReport, ReasonError> {
    let parse_failed = |stage: &'static str| {
        move |error: ParseError| ReasonError::Parse { stage, attempts: 1, error }
    };
    let answer = parse_reasoner(&reasoner.text).map_err(parse_failed(REASONER))?;
    let evaluation = if needs_evaluator(&answer) {
        let stage = evaluator(&answer);
        let scores = read_evaluator(&answer.hazardous_objects, &stage.text)
            .map_err(parse_failed(EVALUATOR))?;
        Some(StageOutcome { value: scores, model: stage.model, latency_ms: stage.latency_ms })
    } else {
        None
    };
    let reasoner =
        StageOutcome { value: answer, model: reasoner.model, latency_ms: reasoner.latency_ms };
    report_from_stages(keyframe, source, reasoner, evaluation)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keyframe() -> KeyframeRequest {
        KeyframeRequest {
            robot_id: "go1".into(),
            seq: 4,
            stamp: 2.0,
            jpeg: Vec::new(),
            previous_labels: Vec::new(),
            annotations: Vec::new(),
            sign_texts: Vec::new(),
        }
    }

    fn stage(text: &str) -> StageText {
        StageText { text: text.into(), model: "m".into(), latency_ms: 10.0 }
    }

    #[test]
    fn both_stages_make_one_report() {
        let reasoner = r#"{"description":"d","object_list":["Door"],"hazard_reasoning":"r",
            "hazardous_objects":["Closed Door"]}"#;
        let evaluator = r#"{"evaluations":[{"label":"door","anxiety_reasoning":"may open","anxiety_score":2}]}"#;
        let report = report_from_texts(&keyframe(), "x", stage(reasoner), |a| {
            assert_eq!(a.hazardous_objects, ["closed door"]);
            stage(evaluator)
        })
        .unwrap();
        assert_eq!(report.hazards.len(), 1);
        assert_eq!(
            (report.hazards[0].label.as_str(), report.hazards[0].anxiety),
            ("closed door", 2)
        );
        assert_eq!(report.hazards[0].reasoning, "may open");
        assert_eq!(report.hazards[0].reach_m, None, "no reach given, none reported");
        assert_eq!(report.latency_ms.len(), 2);
        assert_eq!((report.keyframe_seq, report.source.as_str()), (4, "x"));
    }

    #[test]
    fn a_given_reach_reaches_the_report() {
        let reasoner = r#"{"hazard_reasoning":"r","hazardous_objects":["closed door","chair"]}"#;
        let evaluator = r#"{"anxiety_reasoning": {"closed door": "may open"},
            "anxiety_score": {"closed door": 2, "chair": 3}, "reach_m": {"Closed Door": "0.9 m"}}"#;
        let report =
            report_from_texts(&keyframe(), "x", stage(reasoner), |_| stage(evaluator)).unwrap();
        let got: Vec<_> = report.hazards.iter().map(|h| (h.label.as_str(), h.reach_m)).collect();
        assert_eq!(got, [("closed door", Some(0.9)), ("chair", None)]);
        let too_far = r#"{"evaluations":[{"label":"closed door","anxiety_score":2,"reach_m":9},
            {"label":"chair","anxiety_score":3}]}"#;
        let err =
            report_from_texts(&keyframe(), "x", stage(reasoner), |_| stage(too_far)).unwrap_err();
        assert!(matches!(
            err,
            ReasonError::Parse { stage: EVALUATOR, error: ParseError::ReachOutOfRange { .. }, .. }
        ));
    }

    #[test]
    fn no_hazards_skip_the_evaluator() {
        let reasoner = r#"{"hazard_reasoning":"nothing","hazardous_objects":"None"}"#;
        let report = report_from_texts(&keyframe(), "x", stage(reasoner), |_| {
            panic!("the evaluator is not asked without hazards")
        })
        .unwrap();
        assert!(report.hazards.is_empty());
        assert!(!report.models.contains_key(EVALUATOR));
    }

    #[test]
    fn unusable_answers_name_their_stage() {
        let err = report_from_texts(&keyframe(), "x", stage("no json"), |_| stage("")).unwrap_err();
        assert!(matches!(err, ReasonError::Parse { stage: REASONER, attempts: 1, .. }));
        let reasoner = r#"{"hazard_reasoning":"r","hazardous_objects":["chair"]}"#;
        let evaluator = r#"{"evaluations":[{"label":"door","anxiety_score":2}]}"#;
        let err =
            report_from_texts(&keyframe(), "x", stage(reasoner), |_| stage(evaluator)).unwrap_err();
        assert!(matches!(
            err,
            ReasonError::Parse { stage: EVALUATOR, error: ParseError::Unscored(_), .. }
        ));
    }
}
