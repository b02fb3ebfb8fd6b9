//! What a sweep records: per swept value and method, success, collisions, minimum
//! clearance to the hazard objects and the reported hazards' precision and recall,
//! aggregated from the runs' outcomes; and the sweep as a text table.

use serde::{Deserialize, Serialize};

use super::method::Method;
use super::runner::RunResult;

/// The part of one run a sweep aggregates.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    pub method: Method,
    pub success: bool,
    pub collision: bool,
    /// Smallest footprint clearance to any hazard object over the run (`None` when the
    /// scenario has no hazard object).
    pub min_clearance_m: Option<f64>,
    pub true_positives: u64,
    pub false_positives: u64,
    pub false_negatives: u64,
}

impl From<&RunResult> for RunOutcome {
    fn from(r: &RunResult) -> Self {
        Self {
            method: r.method,
            success: r.success,
            collision: r.collision.is_some(),
            min_clearance_m: r.min_clearance_m.values().copied().reduce(f64::min),
            true_positives: r.perception.true_positives,
            false_positives: r.perception.false_positives,
            false_negatives: r.perception.false_negatives,
        }
    }
}

/// One method's outcome at one swept value, over every scenario's runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodOutcome {
    pub method: Method,
    pub successes: usize,
    pub runs: usize,
    pub collisions: usize,
    /// Mean over the runs of each run's smallest clearance to a hazard object (m).
    pub min_clearance_mean_m: Option<f64>,
    /// Smallest clearance to a hazard object over all the runs (m).
    pub min_clearance_worst_m: Option<f64>,
    /// Reported hazards against ground truth, pooled over the runs: true / reported
    /// (`None` when nothing was reported, as for methods without a reasoner).
    pub precision: Option<f64>,
    /// True / in view (`None` when no hazard was scored).
    pub recall: Option<f64>,
}

impl MethodOutcome {
    /// Share of successful runs (0 when there were none).
    pub fn rate(&self) -> f64 {
        if self.runs == 0 { 0.0 } else { self.successes as f64 / self.runs as f64 }
    }
}

/// One swept setting and every method's outcome at it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    pub parameter: String,
    pub value: f64,
    pub methods: Vec<MethodOutcome>,
}

/// A whole sweep, as written to `sweep.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepResult {
    pub seed: u64,
    /// Runs per scenario, method and point.
    pub runs: usize,
    pub scenarios: Vec<String>,
    pub methods: Vec<Method>,
    /// Name of the base perception profile every point changes one parameter of.
    pub base_perception: String,
    pub wall_time_s: f64,
    pub points: Vec<SweepPoint>,
}

impl SweepResult {
    /// The swept parameters, in sweep order.
    pub fn parameters(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for p in &self.points {
            if !out.contains(&p.parameter.as_str()) {
                out.push(&p.parameter);
            }
        }
        out
    }

    /// The points of `parameter`, in sweep order.
    pub fn points_of<'a>(&'a self, parameter: &'a str) -> impl Iterator<Item = &'a SweepPoint> {
        self.points.iter().filter(move |p| p.parameter == parameter)
    }
}

/// Aggregates `runs` into one point: an outcome per method of `methods`, in that order.
pub fn summarise(
    parameter: &str,
    value: f64,
    methods: &[Method],
    runs: &[RunOutcome],
) -> SweepPoint {
    let methods = methods
        .iter()
        .map(|&method| {
            let of: Vec<&RunOutcome> = runs.iter().filter(|r| r.method == method).collect();
            let clearances: Vec<f64> = of.iter().filter_map(|r| r.min_clearance_m).collect();
            let total = |f: fn(&RunOutcome) -> u64| of.iter().map(|r| f(r)).sum::<u64>();
            let tp = total(|r| r.true_positives);
            let (fp, fn_) = (total(|r| r.false_positives), total(|r| r.false_negatives));
            MethodOutcome {
                method,
                successes: of.iter().filter(|r| r.success).count(),
                runs: of.len(),
                collisions: of.iter().filter(|r| r.collision).count(),
                min_clearance_mean_m: (!clearances.is_empty())
                    .then(|| clearances.iter().sum::<f64>() / clearances.len() as f64),
                min_clearance_worst_m: clearances.iter().copied().reduce(f64::min),
                precision: (tp + fp > 0).then(|| tp as f64 / (tp + fp) as f64),
                recall: (tp + fn_ > 0).then(|| tp as f64 / (tp + fn_) as f64),
            }
        })
        .collect();
    SweepPoint { parameter: parameter.to_string(), value, methods }
}

/// Short text of a swept value: at most four decimals, no trailing zeros.
pub fn short_number(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" || s == "-0" { "0".into() } else { s.to_string() }
}

/// The sweep as a text table, one block per parameter, one row per value and method.
pub fn format_sweep(result: &SweepResult) -> String {
    let shown = |x: Option<f64>| x.map(|v| format!("{v:.2}")).unwrap_or_else(|| "-".into());
    let mut out = String::new();
    for parameter in result.parameters() {
        out.push_str(&format!(
            "\n{:<38}{:<18}{:>9}{:>7}{:>11}{:>11}{:>11}{:>8}\n",
            parameter,
            "method",
            "success",
            "rate",
            "collisions",
            "clearance",
            "precision",
            "recall"
        ));
        for p in result.points_of(parameter) {
            for m in &p.methods {
                out.push_str(&format!(
                    "{:<38}{:<18}{:>9}{:>7.2}{:>11}{:>11}{:>11}{:>8}\n",
                    short_number(p.value),
                    m.method.name(),
                    format!("{}/{}", m.successes, m.runs),
                    m.rate(),
                    m.collisions,
                    shown(m.min_clearance_mean_m),
                    shown(m.precision),
                    shown(m.recall)
                ));
            }
        }
    }
    out
}
