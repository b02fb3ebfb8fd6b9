//! The scene oracle's hazard knowledge table: label, attribute and sign-text patterns
//! that make an object a hazard, with its anxiety, reasoning and the other names a model
//! may give it. Shipped in `reason/data/hazard_knowledge.toml`.

use lac_shared::Annotation;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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
    /// Other names a model may give the hazard ("door", "wooden door" for "closed door");
    /// none means it is always called by its label.
    #[serde(default)]
    pub synonyms: Vec<String>,
}

impl HazardRule {
    /// The hazard's label for `object`: the rule's own or the object's.
    pub fn label_for<'a>(&'a self, object: &'a Annotation) -> &'a str {
        self.label.as_deref().unwrap_or(object.label.trim())
    }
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
            if rule.synonyms.iter().any(|s| lac_shared::normalize_label(s).is_empty()) {
                return bad("a synonym is empty");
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn the_builtin_table_parses() {
        let table = KnowledgeTable::parse(DEFAULT_TABLE).unwrap();
        assert!(table.rules.len() >= 10);
        assert!(table.rules.iter().any(|r| !r.synonyms.is_empty()));
    }

    #[test]
    fn bad_tables_are_rejected() {
        let bad = "[[hazard]]\nlabels=[\"x\"]\nanxiety=4\nreasoning=\"r\"\n";
        assert!(matches!(KnowledgeTable::parse(bad), Err(TableError::Rule { index: 0, .. })));
        assert!(matches!(KnowledgeTable::parse("[[hazard]]\nlabels=1"), Err(TableError::Toml(_))));
        let unknown = "[[hazard]]\nlabels=[\"x\"]\nanxiety=1\nreasoning=\"r\"\nlabl=\"y\"\n";
        assert!(KnowledgeTable::parse(unknown).is_err());
        let empty = "[[hazard]]\nlabels=[\"x\"]\nanxiety=1\nreasoning=\"r\"\nsynonyms=[\" \"]\n";
        assert!(matches!(KnowledgeTable::parse(empty), Err(TableError::Rule { index: 0, .. })));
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
