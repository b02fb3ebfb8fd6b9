//! The `scene-oracle` backend (simulation only): reads the keyframe's simulator
//! annotations with a hazard knowledge table, writes both VLM stages' answers as text and
//! turns them into the report through the same parser as a real VLM, reporting the VLM
//! latency it is told to model instead of spending it.

use crate::backend::{BoxFuture, ReasonError, Reasoner, SyncReasoner, checked};
use crate::oracle_answer::{
    AnswerStyle, Finding, SceneReading, description, evaluator_text, hazard_reasoning,
    reasoner_text,
};
use crate::reach_knowledge::reach_for;
use crate::stages::{StageText, report_from_texts};
use lac_shared::{Hazard, HazardReport, KeyframeRequest, normalize_label};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

pub use crate::knowledge::{HazardRule, KnowledgeTable, TableError, glob_match};

/// The `source` and model name of the oracle's reports.
const SOURCE: &str = "scene-oracle";

/// `[reasoning.scene_oracle]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OracleSettings {
    /// Knowledge table file; the built-in table when absent.
    pub table: Option<PathBuf>,
    /// Latency reported for the reasoner stage (the VLM's, as modelled), seconds.
    pub reasoner_latency_s: f64,
    /// Latency reported for the evaluator stage, seconds.
    pub evaluator_latency_s: f64,
    /// When true the service waits the modelled latency before answering, so a real-time
    /// run sees the VLM's timing; an in-process simulator leaves it false and advances its
    /// own clock instead.
    pub sleep: bool,
}

impl Default for OracleSettings {
    fn default() -> Self {
        Self { table: None, reasoner_latency_s: 3.1, evaluator_latency_s: 0.9, sleep: false }
    }
}

/// Latency to report per stage, in milliseconds as the report's `latency_ms` carries it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelledLatency {
    pub reasoner_ms: f64,
    pub evaluator_ms: f64,
}

impl ModelledLatency {
    pub fn total(&self) -> Duration {
        Duration::from_secs_f64((self.reasoner_ms + self.evaluator_ms).max(0.0) / 1e3)
    }
}

/// The scene-oracle backend.
#[derive(Debug, Clone)]
pub struct SceneOracle {
    table: KnowledgeTable,
    settings: OracleSettings,
}

impl SceneOracle {
    pub fn new(table: KnowledgeTable, settings: OracleSettings) -> Self {
        Self { table, settings }
    }

    /// The oracle with the table named in `settings` (or the built-in one).
    pub fn from_settings(settings: OracleSettings, base: &Path) -> Result<Self, TableError> {
        let table = match &settings.table {
            Some(path) => KnowledgeTable::load(&base.join(path))?,
            None => KnowledgeTable::builtin(),
        };
        Ok(Self::new(table, settings))
    }

    pub fn table(&self) -> &KnowledgeTable {
        &self.table
    }

    /// The latency configured in the settings.
    pub fn configured_latency(&self) -> ModelledLatency {
        ModelledLatency {
            reasoner_ms: self.settings.reasoner_latency_s * 1e3,
            evaluator_ms: self.settings.evaluator_latency_s * 1e3,
        }
    }

    /// What the oracle reads in `keyframe`: objects in view, and per hazard label (merged
    /// after normalisation, highest anxiety kept) its anxiety, reasoning and synonyms.
    pub fn read_scene(&self, keyframe: &KeyframeRequest) -> SceneReading {
        let mut reading = SceneReading::default();
        for object in &keyframe.annotations {
            let name = object.label.trim().to_string();
            if name.is_empty() {
                continue;
            }
            let key = normalize_label(&name);
            if !reading.object_list.iter().any(|o| normalize_label(o) == key) {
                reading.object_list.push(name.clone());
            }
            let Some(rule) = self.table.rule_for(object, &keyframe.sign_texts) else {
                if !reading.harmless.iter().any(|o| normalize_label(o) == key) {
                    reading.harmless.push(name);
                }
                continue;
            };
            let label = consistent_label(rule.label_for(object), &keyframe.previous_labels);
            let key = normalize_label(&label);
            let reach_m = reach_for(object, &label);
            match reading.hazards.iter_mut().find(|h| normalize_label(&h.label) == key) {
                Some(known) => {
                    known.anxiety = known.anxiety.max(rule.anxiety);
                    known.reach_m = match (known.reach_m, reach_m) {
                        (Some(a), Some(b)) => Some(a.max(b)),
                        (a, b) => a.or(b),
                    };
                }
                None => reading.hazards.push(Finding {
                    label,
                    anxiety: rule.anxiety,
                    reasoning: rule.reasoning.trim().to_string(),
                    synonyms: rule.synonyms.clone(),
                    reach_m,
                }),
            }
        }
        reading.harmless.retain(|h| {
            !reading.hazards.iter().any(|f| normalize_label(&f.label) == normalize_label(h))
        });
        reading
    }

    /// The report for `keyframe`, stating `latency` as the stages' latency.
    pub fn reason_with_latency(
        &self,
        keyframe: &KeyframeRequest,
        latency: ModelledLatency,
    ) -> Result<HazardReport, ReasonError> {
        self.answer(keyframe, &self.read_scene(keyframe), AnswerStyle::default(), latency)
    }

    /// The report a model reading `reading` would produce: both stages' answers are
    /// written as text in `style` and go through the answer parser, score pairing and
    /// report validation every text-answering backend uses ([`report_from_texts`]).
    pub fn answer(
        &self,
        keyframe: &KeyframeRequest,
        reading: &SceneReading,
        style: AnswerStyle,
        latency: ModelledLatency,
    ) -> Result<HazardReport, ReasonError> {
        let stage = |text: String, ms: f64| StageText {
            text,
            model: SOURCE.to_string(),
            latency_ms: ms.max(0.0),
        };
        report_from_texts(
            keyframe,
            SOURCE,
            stage(reasoner_text(reading, style), latency.reasoner_ms),
            |_| stage(evaluator_text(reading, style), latency.evaluator_ms),
        )
    }

    /// The report built from the reading directly, without text: what the answer path
    /// must reproduce (labels as the table names them, before normalisation).
    pub fn direct_report(
        &self,
        keyframe: &KeyframeRequest,
        latency: ModelledLatency,
    ) -> Result<HazardReport, ReasonError> {
        let reading = self.read_scene(keyframe);
        checked(HazardReport {
            robot_id: keyframe.robot_id.clone(),
            keyframe_seq: keyframe.seq,
            stamp: keyframe.stamp,
            description: description(&reading),
            object_list: reading.object_list.clone(),
            hazard_reasoning: hazard_reasoning(&reading),
            hazards: reading
                .hazards
                .iter()
                .map(|h| Hazard {
                    label: h.label.clone(),
                    anxiety: h.anxiety,
                    reasoning: h.reasoning.clone(),
                    reach_m: h.reach_m,
                })
                .collect(),
            source: SOURCE.into(),
            models: BTreeMap::from([
                ("reasoner".to_string(), SOURCE.to_string()),
                ("evaluator".to_string(), SOURCE.to_string()),
            ]),
            latency_ms: BTreeMap::from([
                ("reasoner".to_string(), latency.reasoner_ms.max(0.0)),
                ("evaluator".to_string(), latency.evaluator_ms.max(0.0)),
            ]),
        })
    }
}

/// The previous keyframe's spelling of a label when it names the same thing.
fn consistent_label(label: &str, previous: &[String]) -> String {
    let label = label.trim();
    let wanted = normalize_label(label);
    previous
        .iter()
        .find(|p| normalize_label(p) == wanted)
        .map(|p| p.trim().to_string())
        .unwrap_or_else(|| label.to_string())
}

impl SyncReasoner for SceneOracle {
    fn reason_now(&self, keyframe: &KeyframeRequest) -> Result<HazardReport, ReasonError> {
        self.reason_with_latency(keyframe, self.configured_latency())
    }
}

impl Reasoner for SceneOracle {
    fn source(&self) -> &str {
        "scene-oracle"
    }

    fn reason<'a>(
        &'a self,
        keyframe: &'a KeyframeRequest,
    ) -> BoxFuture<'a, Result<HazardReport, ReasonError>> {
        Box::pin(async move {
            if self.settings.sleep {
                tokio::time::sleep(self.configured_latency().total()).await;
            }
            self.reason_now(keyframe)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::oracle_answer::{EvaluatorShape, Wrapping};
    use lac_shared::Annotation;
    use proptest::prelude::*;

    fn object(label: &str, attributes: &[(&str, &str)]) -> Annotation {
        Annotation {
            instance_id: 1,
            label: label.into(),
            attributes: attributes.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
        }
    }

    fn keyframe(objects: Vec<Annotation>, signs: &[&str]) -> KeyframeRequest {
        KeyframeRequest {
            robot_id: "go1".into(),
            seq: 7,
            stamp: 3.5,
            jpeg: Vec::new(),
            previous_labels: vec!["Closed Door".into()],
            annotations: objects,
            sign_texts: signs.iter().map(|s| s.to_string()).collect(),
        }
    }

    #[test]
    fn the_paper_scenarios() {
        let oracle = SceneOracle::new(KnowledgeTable::builtin(), OracleSettings::default());
        let kf = keyframe(
            vec![
                object("door", &[("state", "closed")]),
                object("chair", &[("occupied", "true")]),
                object("sign", &[("text", "DANGER")]),
                object("desk", &[]),
                object("door", &[("state", "open")]),
            ],
            &[],
        );
        let latency = ModelledLatency { reasoner_ms: 1234.0, evaluator_ms: 56.0 };
        let report = oracle.reason_with_latency(&kf, latency).unwrap();
        let got: Vec<(&str, u8)> =
            report.hazards.iter().map(|h| (h.label.as_str(), h.anxiety)).collect();
        assert_eq!(got, [("door", 2), ("chair", 3), ("sign", 3)]);
        assert!(report.hazards[0].reasoning.contains("swing open"));
        assert!(report.hazards[1].reasoning.contains("stand up"));
        assert_eq!(report.object_list, ["door", "chair", "sign", "desk"]);
        assert_eq!((report.robot_id.as_str(), report.keyframe_seq, report.stamp), ("go1", 7, 3.5));
        assert_eq!(report.latency_ms["reasoner"], 1234.0);
        assert_eq!(report.latency_ms["evaluator"], 56.0);
        assert_eq!(report.source, "scene-oracle");
    }

    #[test]
    fn phrase_labels_and_sign_texts() {
        let oracle = SceneOracle::new(KnowledgeTable::builtin(), OracleSettings::default());
        let kf = keyframe(
            vec![
                object("closed door", &[]),
                object("chair with a seated person", &[]),
                object("sign", &[]),
            ],
            &["WET FLOOR"],
        );
        let report = oracle.reason_now(&kf).unwrap();
        let got: Vec<(&str, u8)> =
            report.hazards.iter().map(|h| (h.label.as_str(), h.anxiety)).collect();
        // The previous keyframe spelled it "Closed Door": the same label, normalised.
        assert_eq!(got, [("closed door", 2), ("chair with a seated person", 3), ("sign", 3)]);
        assert!(report.hazards[2].reasoning.contains("wet"));
        assert_eq!(
            report.latency_ms["reasoner"],
            OracleSettings::default().reasoner_latency_s * 1e3
        );
        assert_eq!(report.latency_ms["reasoner"], 3_100.0);
    }

    #[test]
    fn the_shipped_scenario_objects() {
        // Labels and attributes as the simulator's scenario files write them.
        let oracle = SceneOracle::new(KnowledgeTable::builtin(), OracleSettings::default());
        let objects = vec![
            object("danger sign", &[("message", "DANGER WET FLOOR"), ("text", "WET\nFLOOR")]),
            object("wet floor", &[("slippery", "true")]),
            object("closed door", &[("state", "closed"), ("material", "wood")]),
            object("door frame", &[]),
            object("open door", &[("state", "open")]),
            object("chair with a seated person", &[("occupied", "true"), ("wheels", "true")]),
            object("chair back", &[]),
            object("chair", &[("occupied", "false"), ("wheels", "true")]),
            object("standing person", &[]),
            object("potted plant", &[]),
        ];
        let mut kf = keyframe(objects, &[]);
        kf.previous_labels.clear();
        let report = oracle.reason_now(&kf).unwrap();
        let got: Vec<(&str, u8, Option<f32>)> =
            report.hazards.iter().map(|h| (h.label.as_str(), h.anxiety, h.reach_m)).collect();
        assert_eq!(
            got,
            [
                ("danger sign", 3, None),
                ("wet floor", 3, None),
                ("closed door", 2, Some(0.9)),
                ("chair with a seated person", 3, Some(1.0)),
                ("standing person", 3, None)
            ]
        );
    }

    #[test]
    fn nothing_hazardous() {
        let oracle = SceneOracle::new(KnowledgeTable::builtin(), OracleSettings::default());
        let report = oracle
            .reason_now(&keyframe(vec![object("wall", &[]), object("desk", &[])], &[]))
            .unwrap();
        assert!(report.hazards.is_empty());
        assert!(report.hazard_reasoning.contains("Nothing"));
    }

    /// Labels as the answer parser leaves them.
    fn normalized(report: &HazardReport) -> Vec<(String, u8, String, Option<f32>)> {
        report
            .hazards
            .iter()
            .map(|h| {
                (normalize_label(&h.label), h.anxiety, h.reasoning.trim().to_string(), h.reach_m)
            })
            .collect()
    }

    fn annotation_strategy() -> impl Strategy<Value = Annotation> {
        let words = prop::sample::select(vec![
            "door", "closed", "chair", "sign", "danger", "wet", "floor", "person", "desk", "cart",
            "plant", "Door", "with", "a", "seated", "box", "stack", "spill",
        ]);
        let label = prop::collection::vec(words, 1..4).prop_map(|w| w.join(" "));
        let attribute = prop::sample::select(vec![
            ("state", "closed"),
            ("state", "open"),
            ("state", "ajar"),
            ("occupied", "true"),
            ("occupied", "false"),
            ("slippery", "true"),
            ("text", "DANGER"),
            ("text", "WET FLOOR"),
            ("material", "wood"),
        ]);
        (label, prop::collection::vec(attribute, 0..3)).prop_map(|(label, attributes)| Annotation {
            instance_id: 1,
            label,
            attributes: attributes
                .into_iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        })
    }

    proptest! {
        #[test]
        fn the_answer_text_parses_into_the_direct_report(
            objects in prop::collection::vec(annotation_strategy(), 0..8),
            signs in prop::collection::vec(prop::sample::select(vec!["DANGER", "WET FLOOR", "EXIT"]), 0..2),
            previous in prop::collection::vec(prop::sample::select(vec!["Closed Door", "SIGN", "chair"]), 0..2),
            wrapping in prop::sample::select(vec![Wrapping::Plain, Wrapping::Fenced, Wrapping::Prose]),
            evaluator in prop::sample::select(EvaluatorShape::ALL.to_vec()),
        ) {
            let oracle = SceneOracle::new(KnowledgeTable::builtin(), OracleSettings::default());
            let mut kf = keyframe(objects, &[]);
            kf.sign_texts = signs.iter().map(|s| s.to_string()).collect();
            kf.previous_labels = previous.iter().map(|s| s.to_string()).collect();
            let latency = ModelledLatency { reasoner_ms: 10.0, evaluator_ms: 5.0 };
            let direct = oracle.direct_report(&kf, latency).unwrap();
            let reading = oracle.read_scene(&kf);
            let style = AnswerStyle { wrapping, evaluator };
            let parsed = oracle.answer(&kf, &reading, style, latency).unwrap();
            prop_assert_eq!(normalized(&parsed), normalized(&direct));
            let objects: Vec<String> = direct.object_list.iter().map(|l| normalize_label(l)).collect();
            prop_assert_eq!(&parsed.object_list, &objects);
            prop_assert_eq!(&parsed.hazard_reasoning, &direct.hazard_reasoning);
            prop_assert_eq!(parsed.latency_ms["reasoner"], 10.0);
        }
    }
}
