//! The reasoner's and evaluator's prompts (project-written, following the paper's
//! structure), their placeholders, the JSON schemas sent as `response_format`, and
//! loading replacements from files named in the config.

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

const REASONER_SYSTEM: &str = include_str!("../prompts/reasoner_system.md");
const REASONER_USER: &str = include_str!("../prompts/reasoner_user.md");
const EVALUATOR_SYSTEM: &str = include_str!("../prompts/evaluator_system.md");
const EVALUATOR_USER: &str = include_str!("../prompts/evaluator_user.md");

/// Files replacing the built-in prompts (`[reasoning.prompts]`); unset ones keep the default.
/// User prompts may use `{{previous_hazards}}` (reasoner) and `{{hazard_reasoning}}`,
/// `{{hazardous_objects}}`, `{{image_layout}}` (evaluator).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PromptFiles {
    pub reasoner_system: Option<PathBuf>,
    pub reasoner_user: Option<PathBuf>,
    pub evaluator_system: Option<PathBuf>,
    pub evaluator_user: Option<PathBuf>,
}

/// The four prompt texts in use.
#[derive(Debug, Clone, PartialEq)]
pub struct Prompts {
    pub reasoner_system: String,
    pub reasoner_user: String,
    pub evaluator_system: String,
    pub evaluator_user: String,
}

impl Default for Prompts {
    fn default() -> Self {
        Self {
            reasoner_system: REASONER_SYSTEM.into(),
            reasoner_user: REASONER_USER.into(),
            evaluator_system: EVALUATOR_SYSTEM.into(),
            evaluator_user: EVALUATOR_USER.into(),
        }
    }
}

/// A prompt file that cannot be read.
#[derive(Debug, thiserror::Error)]
#[error("cannot read prompt file {path}: {source}")]
pub struct PromptError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

fn read(path: &Option<PathBuf>, default: &str) -> Result<String, PromptError> {
    match path {
        None => Ok(default.into()),
        Some(path) => std::fs::read_to_string(path)
            .map_err(|source| PromptError { path: path.clone(), source }),
    }
}

impl Prompts {
    /// The defaults, with every file named in `files` read in their place. Relative paths
    /// are resolved against `base` (the config file's folder).
    pub fn load(files: &PromptFiles, base: &Path) -> Result<Self, PromptError> {
        let resolve = |p: &Option<PathBuf>| p.as_ref().map(|p| base.join(p));
        Ok(Self {
            reasoner_system: read(&resolve(&files.reasoner_system), REASONER_SYSTEM)?,
            reasoner_user: read(&resolve(&files.reasoner_user), REASONER_USER)?,
            evaluator_system: read(&resolve(&files.evaluator_system), EVALUATOR_SYSTEM)?,
            evaluator_user: read(&resolve(&files.evaluator_user), EVALUATOR_USER)?,
        })
    }

    /// The reasoner's user message, carrying the previous keyframe's hazardous objects.
    pub fn reasoner_user(&self, previous: &[String]) -> String {
        self.reasoner_user.replace("{{previous_hazards}}", &list_text(previous))
    }

    /// The evaluator's user message.
    pub fn evaluator_user(
        &self,
        reasoning: &str,
        hazardous: &[String],
        side_by_side: bool,
    ) -> String {
        let layout = if side_by_side {
            "The image shows two camera views side by side: on the left the keyframe the hazard reasoner looked at, on the right the robot's current view."
        } else {
            "The image is the keyframe the hazard reasoner looked at."
        };
        self.evaluator_user
            .replace("{{image_layout}}", layout)
            .replace("{{hazard_reasoning}}", reasoning)
            .replace("{{hazardous_objects}}", &list_json(hazardous))
    }
}

/// `"a", "b"` or `None` for an empty list.
fn list_text(labels: &[String]) -> String {
    if labels.is_empty() { "None".into() } else { list_json(labels) }
}

fn list_json(labels: &[String]) -> String {
    serde_json::to_string(labels).unwrap_or_else(|_| "[]".into())
}

/// Strict JSON schema of the reasoner's answer.
pub fn reasoner_schema() -> Value {
    json!({
        "type": "object",
        "properties": {
            "description": { "type": "string" },
            "object_list": { "type": "array", "items": { "type": "string" } },
            "hazard_reasoning": { "type": "string" },
            "hazardous_objects": { "type": "array", "items": { "type": "string" } }
        },
        "required": ["description", "object_list", "hazard_reasoning", "hazardous_objects"],
        "additionalProperties": false
    })
}

/// Strict JSON schema of the evaluator's answer. Strict schemas must list every property
/// as required, so the optional reach is `reach_m: null` when the model does not give one.
pub fn evaluator_schema() -> Value {
    json!({
        "type": "object",
        "properties": {
            "evaluations": {
                "type": "array",
                "items": {
                    "type": "object",
                    "properties": {
                        "label": { "type": "string" },
                        "anxiety_reasoning": { "type": "string" },
                        "anxiety_score": { "type": "integer", "enum": [1, 2, 3] },
                        "reach_m": { "type": ["number", "null"] }
                    },
                    "required": ["label", "anxiety_reasoning", "anxiety_score", "reach_m"],
                    "additionalProperties": false
                }
            }
        },
        "required": ["evaluations"],
        "additionalProperties": false
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse::{parse_evaluator, parse_reasoner};

    #[test]
    fn defaults_have_their_placeholders() {
        let p = Prompts::default();
        let user = p.reasoner_user(&["closed door".into(), "wet floor sign".into()]);
        assert!(user.contains(r#"["closed door","wet floor sign"]"#), "{user}");
        assert!(p.reasoner_user(&[]).contains("previous keyframe: None"));
        let eval = p.evaluator_user("The door may open.", &["closed door".into()], true);
        assert!(
            eval.contains("The door may open.")
                && eval.contains(r#"["closed door"]"#)
                && eval.contains("side by side")
        );
        assert!(!eval.contains("{{"));
    }

    #[test]
    fn the_prompt_examples_parse() {
        // Every example the prompts show the model must itself be accepted by the parser.
        for example in Prompts::default().reasoner_system.split("Example ").skip(1) {
            let answer = parse_reasoner(example).unwrap();
            assert!(!answer.hazard_reasoning.is_empty());
        }
        let mut reaches = Vec::new();
        for example in Prompts::default().evaluator_system.split("Example ").skip(1) {
            let json_part = &example[example.find("):").unwrap() + 2..];
            let evaluations = parse_evaluator(json_part).unwrap();
            assert!(!evaluations.is_empty());
            reaches.extend(evaluations.iter().map(|e| (e.label.clone(), e.reach_m)));
        }
        // The examples show a reach for what moves and none for what does not.
        assert_eq!(
            reaches,
            [
                ("closed door".to_string(), Some(0.9)),
                ("chair with a seated person".to_string(), Some(1.0)),
                ("wet floor sign".to_string(), None),
                ("potted plant".to_string(), None),
            ]
        );
    }

    #[test]
    fn files_replace_defaults() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("r.md"), "custom {{previous_hazards}}").unwrap();
        let files = PromptFiles { reasoner_user: Some("r.md".into()), ..Default::default() };
        let p = Prompts::load(&files, dir.path()).unwrap();
        assert_eq!(p.reasoner_user(&["a".into()]), r#"custom ["a"]"#);
        assert_eq!(p.evaluator_system, Prompts::default().evaluator_system);
        let missing = PromptFiles { evaluator_user: Some("nope.md".into()), ..Default::default() };
        assert!(Prompts::load(&missing, dir.path()).unwrap_err().to_string().contains("nope.md"));
    }
}
