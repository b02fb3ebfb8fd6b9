//! Scoring the hazards reported for keyframes against ground truth: the hazards the
//! knowledge table names for the objects in view (what `perfect` reports). A reported
//! hazard is right when it names a true one by its label or one of its synonyms.

use lac_reason::oracle_answer::SceneReading;
use lac_shared::{HazardReport, normalize_label};
use serde::{Deserialize, Serialize};

/// Hazard counts of one run's keyframes, with precision and recall.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct HazardScore {
    /// The perception profile the run used.
    pub profile: String,
    pub keyframes_scored: u64,
    pub true_positives: u64,
    pub false_positives: u64,
    pub false_negatives: u64,
    /// true / reported; `None` when nothing was reported.
    pub precision: Option<f64>,
    /// true / in view; `None` when no hazard was in view.
    pub recall: Option<f64>,
}

impl HazardScore {
    pub fn new(profile: &str) -> Self {
        Self { profile: profile.to_string(), ..Self::default() }
    }

    /// Adds one keyframe: `truth` is the exact reading, `report` what arrived (`None`
    /// when the answer was unusable: every true hazard is missed).
    pub fn add(&mut self, truth: &SceneReading, report: Option<&HazardReport>) {
        self.keyframes_scored += 1;
        let mut unmatched: Vec<Vec<String>> = truth
            .hazards
            .iter()
            .map(|h| {
                std::iter::once(&h.label).chain(&h.synonyms).map(|l| normalize_label(l)).collect()
            })
            .collect();
        let mut reported: Vec<String> = Vec::new();
        for hazard in report.map(|r| r.hazards.as_slice()).unwrap_or_default() {
            let label = normalize_label(&hazard.label);
            if reported.contains(&label) {
                continue;
            }
            reported.push(label.clone());
            match unmatched.iter().position(|names| names.contains(&label)) {
                Some(k) => {
                    unmatched.remove(k);
                    self.true_positives += 1;
                }
                None => self.false_positives += 1,
            }
        }
        self.false_negatives += unmatched.len() as u64;
        let (tp, fp, fn_) = (self.true_positives, self.false_positives, self.false_negatives);
        self.precision = (tp + fp > 0).then(|| tp as f64 / (tp + fp) as f64);
        self.recall = (tp + fn_ > 0).then(|| tp as f64 / (tp + fn_) as f64);
    }
}
