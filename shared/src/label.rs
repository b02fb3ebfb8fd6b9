//! Hazard labels: the one normalisation every crate applies to a label before comparing,
//! storing or matching it (reasoner answers, reports, the map's label table, segmenters).

use std::fmt;

use serde::{Deserialize, Deserializer, Serialize};

/// Longest label kept, in characters; longer ones are cut.
pub const MAX_LABEL_CHARS: usize = 120;

/// Canonical form of a label: lower case, single spaces, no surrounding quotes, asterisks
/// or dashes, no trailing punctuation, at most [`MAX_LABEL_CHARS`] characters.
/// Normalising a normalised label changes nothing.
pub fn normalize_label(raw: &str) -> String {
    let joined = raw.split_whitespace().collect::<Vec<_>>().join(" ").to_lowercase();
    let bounded: String = joined.chars().take(MAX_LABEL_CHARS).collect();
    let edge = |c: char| c.is_whitespace() || matches!(c, '"' | '\'' | '`' | '*' | '-');
    bounded
        .trim_start_matches(edge)
        .trim_end_matches(|c: char| edge(c) || matches!(c, '.' | ',' | ';' | ':' | '!'))
        .to_owned()
}

/// A normalised, non-empty hazard label.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(transparent)]
pub struct HazardLabel(String);

impl HazardLabel {
    /// The normalised label, or `None` when nothing is left of `raw`.
    pub fn new(raw: &str) -> Option<Self> {
        let normalized = normalize_label(raw);
        (!normalized.is_empty()).then_some(Self(normalized))
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }

    pub fn into_string(self) -> String {
        self.0
    }
}

impl fmt::Display for HazardLabel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl AsRef<str> for HazardLabel {
    fn as_ref(&self) -> &str {
        &self.0
    }
}

impl<'de> Deserialize<'de> for HazardLabel {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let raw = String::deserialize(deserializer)?;
        HazardLabel::new(&raw)
            .ok_or_else(|| serde::de::Error::custom(format!("label `{raw}` is empty")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn answers_in_the_wild_normalise() {
        assert_eq!(normalize_label("  Closed   DOOR. "), "closed door");
        assert_eq!(normalize_label("\"wet floor\","), "wet floor");
        assert_eq!(normalize_label("**chair with a seated person**"), "chair with a seated person");
        assert_eq!(normalize_label("- stack of boxes;"), "stack of boxes");
        assert!(HazardLabel::new(" \"\" ").is_none());
        assert_eq!(normalize_label(&"x".repeat(500)).chars().count(), MAX_LABEL_CHARS);
    }

    #[test]
    fn deserialising_normalises_and_rejects_empty() {
        let l: HazardLabel = serde_json::from_str("\" Wet Floor \"").expect("parses");
        assert_eq!(l.as_str(), "wet floor");
        assert!(serde_json::from_str::<HazardLabel>("\"  \"").is_err());
    }

    proptest! {
        #[test]
        fn normalised_labels_are_fixed_points(label in ".{0,200}") {
            let once = normalize_label(&label);
            prop_assert_eq!(normalize_label(&once), once.clone());
            prop_assert!(once.chars().count() <= MAX_LABEL_CHARS);
            prop_assert!(!once.contains("  "));
        }
    }
}
