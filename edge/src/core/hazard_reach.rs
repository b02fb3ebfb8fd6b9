//! The reaches hazard reports give (`reach_m` per hazard label), kept so every map the
//! core uses gets them: the one in use when a report arrives, and one created, installed
//! or restored later. A label listed without a reach falls back to its footprint's extent.

use std::collections::BTreeMap;

use lac_shared::HazardReport;

use crate::map::CostMapEngine;

/// The latest reach reported for each hazard label (`None`: the report gave none).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReportedReaches {
    by_label: BTreeMap<String, Option<f64>>,
}

impl ReportedReaches {
    /// Takes the reaches of every hazard `report` lists. Labels it does not list keep what
    /// an earlier report said, as the map keeps remembering their cells.
    pub fn record(&mut self, report: &HazardReport) {
        for hazard in &report.hazards {
            self.by_label.insert(hazard.label.clone(), hazard.reach_m.map(f64::from));
        }
    }

    /// The reach recorded for `label`, `None` when none was given.
    pub fn get(&self, label: &str) -> Option<f64> {
        self.by_label.get(label).copied().flatten()
    }

    /// Sets every recorded reach on `map` (the map ignores them with reach off).
    pub fn apply(&self, map: &mut CostMapEngine) {
        for (label, reach_m) in &self.by_label {
            map.set_label_reach(label, *reach_m);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lac_shared::Hazard;

    fn report(hazards: &[(&str, Option<f32>)]) -> HazardReport {
        HazardReport {
            robot_id: "go1".into(),
            hazards: hazards
                .iter()
                .map(|&(label, reach_m)| Hazard { reach_m, ..Hazard::new(label, 2, "") })
                .collect(),
            ..Default::default()
        }
    }

    #[test]
    fn later_reports_replace_listed_labels_only() {
        let mut reaches = ReportedReaches::default();
        reaches.record(&report(&[("closed door", Some(0.8)), ("chair", Some(1.0))]));
        reaches.record(&report(&[("chair", None), ("wet floor", None)]));
        assert_eq!(reaches.get("closed door"), Some(f64::from(0.8f32)));
        assert_eq!(reaches.get("chair"), None, "listed without a reach: the extent rule");
        assert_eq!(reaches.get("wet floor"), None);
        assert_eq!(reaches.get("never reported"), None);
    }
}
