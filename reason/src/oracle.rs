//! The `scene-oracle` backend (simulation only): answers from the keyframe's simulator
//! annotations and a hazard knowledge table (label/attribute/sign-text patterns ->
//! anxiety and reasoning) in the report format of the VLM, reporting the VLM latency
//! it is told to model instead of spending it.

use crate::backend::{BoxFuture, ReasonError, Reasoner, SyncReasoner, checked};
use lac_shared::{Annotation, Hazard, HazardReport, KeyframeRequest, normalize_label};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

const DEFAULT_TABLE: &str = include_str!("../data/hazard_knowledge.toml");

/// One rule of the knowledge table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HazardRule {
    /// Globs on the object's label.
    pub labels: Vec<String>,
    /// Required attributes: key -> glob on the value.
    #[serde(default)]
    pub attributes: BTreeMap<String, String>,
    /// Globs of which one must match a sign text in view or the object's `text` attribute.
    #[serde(default)]
    pub texts: Vec<String>,
    /// Reported hazard label; the object's label when absent.
    #[serde(default)]
    pub label: Option<String>,
    pub anxiety: u8,
    pub reasoning: String,
}

/// The hazard knowledge table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KnowledgeTable {
    #[serde(rename = "hazard", default)]
    pub rules: Vec<HazardRule>,
}

/// A knowledge table that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("cannot read hazard knowledge table {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("hazard knowledge table is not valid TOML: {0}")]
    Toml(String),
    #[error("hazard knowledge rule {index}: {reason}")]
    Rule { index: usize, reason: String },
}

impl KnowledgeTable {
    /// The table shipped in `reason/data/hazard_knowledge.toml`.
    pub fn builtin() -> Self {
        // The shipped table is checked by a test; fall back to empty rather than panic.
        Self::parse(DEFAULT_TABLE).unwrap_or(Self { rules: Vec::new() })
    }

    pub fn parse(text: &str) -> Result<Self, TableError> {
        let table: Self = toml::from_str(text).map_err(|e| TableError::Toml(e.to_string()))?;
        for (index, rule) in table.rules.iter().enumerate() {
            let bad = |reason: &str| Err(TableError::Rule { index, reason: reason.into() });
            if !(1..=3).contains(&rule.anxiety) {
                return bad(&format!("anxiety {} is outside 1..3", rule.anxiety));
            }
            if rule.labels.is_empty() {
                return bad("needs at least one label pattern");
            }
            if rule.label.as_ref().is_some_and(|l| l.trim().is_empty()) {
                return bad("label is empty");
            }
        }
        Ok(table)
    }

    pub fn load(path: &Path) -> Result<Self, TableError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| TableError::Read { path: path.into(), source })?;
        Self::parse(&text)
    }

    /// The first rule matching an object, given the sign texts in view.
    pub fn rule_for(&self, object: &Annotation, sign_texts: &[String]) -> Option<&HazardRule> {
        self.rules.iter().find(|rule| {
            rule.labels.iter().any(|p| glob_match(p, &object.label))
                && rule.attributes.iter().all(|(key, pattern)| {
                    object.attributes.get(key).is_some_and(|value| glob_match(pattern, value))
                })
                && (rule.texts.is_empty()
                    || rule.texts.iter().any(|p| {
                        sign_texts
                            .iter()
                            .chain(object.attributes.get("text"))
                            .any(|t| glob_match(p, t))
                    }))
        })
    }
}

/// Case-insensitive glob with `*` (any run of characters) and `?` (one character).
pub fn glob_match(pattern: &str, text: &str) -> bool {
    let p: Vec<char> = pattern.trim().to_lowercase().chars().collect();
    let t: Vec<char> = text.trim().to_lowercase().chars().collect();
    let (mut pi, mut ti) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while ti < t.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == t[ti]) {
            pi += 1;
            ti += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some((pi, ti));
            pi += 1;
        } else if let Some((sp, st)) = star {
            pi = sp + 1;
            ti = st + 1;
            star = Some((sp, st + 1));
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|&c| c == '*')
}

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

    /// The report for `keyframe`, stating `latency` as the stages' latency.
    pub fn reason_with_latency(
        &self,
        keyframe: &KeyframeRequest,
        latency: ModelledLatency,
    ) -> Result<HazardReport, ReasonError> {
        let mut object_list: Vec<String> = Vec::new();
        let mut hazards: Vec<Hazard> = Vec::new();
        let mut reasoning: Vec<String> = Vec::new();
        for object in &keyframe.annotations {
            let name = object.label.trim().to_string();
            if name.is_empty() {
                continue;
            }
            if !object_list.contains(&name) {
                object_list.push(name.clone());
            }
            let Some(rule) = self.table.rule_for(object, &keyframe.sign_texts) else { continue };
            let label =
                consistent_label(rule.label.as_deref().unwrap_or(&name), &keyframe.previous_labels);
            match hazards.iter_mut().find(|h| h.label == label) {
                Some(known) => known.anxiety = known.anxiety.max(rule.anxiety),
                None => {
                    reasoning.push(format!("{label}: {}", rule.reasoning));
                    hazards.push(Hazard {
                        label,
                        anxiety: rule.anxiety,
                        reasoning: rule.reasoning.clone(),
                    });
                }
            }
        }
        let description = if object_list.is_empty() {
            "No annotated objects are in view.".to_string()
        } else {
            format!("In view: {}.", object_list.join(", "))
        };
        let hazard_reasoning = if reasoning.is_empty() {
            "Nothing in view is known to move, open or make the floor slippery.".to_string()
        } else {
            reasoning.join(" ")
        };
        checked(HazardReport {
            robot_id: keyframe.robot_id.clone(),
            keyframe_seq: keyframe.seq,
            stamp: keyframe.stamp,
            description,
            object_list,
            hazard_reasoning,
            hazards,
            source: "scene-oracle".into(),
            models: BTreeMap::from([
                ("reasoner".to_string(), "scene-oracle".to_string()),
                ("evaluator".to_string(), "scene-oracle".to_string()),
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
    fn the_builtin_table_parses() {
        let table = KnowledgeTable::parse(DEFAULT_TABLE).unwrap();
        assert!(table.rules.len() >= 10);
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
        // The previous keyframe spelled it "Closed Door": the label stays consistent.
        assert_eq!(got, [("Closed Door", 2), ("chair with a seated person", 3), ("sign", 3)]);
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
        let got: Vec<(&str, u8)> =
            report.hazards.iter().map(|h| (h.label.as_str(), h.anxiety)).collect();
        assert_eq!(
            got,
            [
                ("danger sign", 3),
                ("wet floor", 3),
                ("closed door", 2),
                ("chair with a seated person", 3),
                ("standing person", 3)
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

    #[test]
    fn bad_tables_are_rejected() {
        let bad = "[[hazard]]\nlabels=[\"x\"]\nanxiety=4\nreasoning=\"r\"\n";
        assert!(matches!(KnowledgeTable::parse(bad), Err(TableError::Rule { index: 0, .. })));
        assert!(matches!(KnowledgeTable::parse("[[hazard]]\nlabels=1"), Err(TableError::Toml(_))));
        let unknown = "[[hazard]]\nlabels=[\"x\"]\nanxiety=1\nreasoning=\"r\"\nlabl=\"y\"\n";
        assert!(KnowledgeTable::parse(unknown).is_err());
    }

    /// Reference glob: recursive definition.
    fn glob_reference(p: &[char], t: &[char]) -> bool {
        match (p.first(), t.first()) {
            (None, None) => true,
            (Some('*'), _) => {
                glob_reference(&p[1..], t) || (!t.is_empty() && glob_reference(p, &t[1..]))
            }
            (Some('?'), Some(_)) => glob_reference(&p[1..], &t[1..]),
            (Some(a), Some(b)) => a == b && glob_reference(&p[1..], &t[1..]),
            _ => false,
        }
    }

    proptest! {
        #[test]
        fn glob_agrees_with_the_recursive_definition(p in "[ab*?]{0,7}", t in "[ab]{0,8}") {
            let pc: Vec<char> = p.chars().collect();
            let tc: Vec<char> = t.chars().collect();
            prop_assert_eq!(glob_match(&p, &t), glob_reference(&pc, &tc));
        }

        #[test]
        fn table_parser_never_panics(text in "(?s).{0,200}") {
            let _ = KnowledgeTable::parse(&text);
        }
    }
}
