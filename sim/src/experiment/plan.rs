//! The experiment plan: which scenarios, methods and runs, how runs split over a
//! scenario's routes (both directions, as the paper), and running them, in parallel
//! across (scenario, method) pairs and in order within each pair, since learning
//! methods carry their experience from one run to the next.

use std::time::Instant;

use lac_reason::SceneOracle;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::method::Method;
use super::runner::{RunConfig, RunResult, RunSpec, run_once};
use super::success::SuccessRule;
use crate::scenario::Scenario;

/// Every run of an experiment and its summary.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExperimentResult {
    pub seed: u64,
    pub runs_per_pair: usize,
    pub scenarios: Vec<String>,
    pub methods: Vec<Method>,
    /// successes per (scenario, method), in `scenarios` x `methods` order.
    pub table: Vec<TableRow>,
    pub wall_time_s: f64,
    pub runs: Vec<RunResult>,
}

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct TableRow {
    pub method: Method,
    pub scenario: String,
    pub successes: usize,
    pub runs: usize,
    pub collisions: usize,
    pub timeouts: usize,
    /// Successes whose true pose also ended within the goal tolerance (all of them under
    /// the true-pose rule; fewer when arrival is judged on the drifting believed pose).
    #[serde(default)]
    pub true_pose_successes: usize,
}

/// Seed of run `run` of `method` on scenario number `scenario`; a method beyond the paper
/// shares its base method's seeds (a paired comparison).
pub fn run_seed(seed: u64, scenario: usize, method: Method, run: usize) -> u64 {
    let m = Method::ALL.iter().position(|&x| x == method.base()).unwrap_or(0) as u64;
    seed.wrapping_mul(0x100_0000_01b3)
        .wrapping_add((scenario as u64) << 40)
        .wrapping_add(m << 32)
        .wrapping_add(run as u64)
}

/// Runs `runs` runs of every method on every scenario.
pub fn run_experiment(
    scenarios: &[Scenario],
    methods: &[Method],
    runs: usize,
    seed: u64,
    config: &RunConfig,
    oracle: &SceneOracle,
) -> anyhow::Result<ExperimentResult> {
    let start = Instant::now();
    let pairs: Vec<(usize, Method)> =
        (0..scenarios.len()).flat_map(|s| methods.iter().map(move |&m| (s, m))).collect();
    let results: Vec<anyhow::Result<Vec<RunResult>>> = pairs
        .par_iter()
        .map(|&(s, method)| {
            let scenario = &scenarios[s];
            let mut experience = Vec::new();
            let routes = scenario.routes.len().max(1);
            (0..runs)
                .map(|run| {
                    // Alternate directions: runs split over both routes.
                    let spec = RunSpec { scenario, route: run % routes, method, run, seed: run_seed(seed, s, method, run) };
                    let result = run_once(&spec, config, oracle, &mut experience);
                    if let Ok(r) = &result {
                        tracing::info!(
                            scenario = %r.scenario, method = method.name(), run, route = %r.route,
                            success = r.success, time_s = format!("{:.1}", r.time_s),
                            collision = r.collision.as_ref().map(|c| c.object.as_str()).unwrap_or("-"),
                            "run finished"
                        );
                    }
                    result
                })
                .collect()
        })
        .collect();
    let mut all = Vec::new();
    for r in results {
        all.extend(r?);
    }
    let mut table = Vec::new();
    for &method in methods {
        for scenario in scenarios {
            let of: Vec<&RunResult> =
                all.iter().filter(|r| r.method == method && r.scenario == scenario.name).collect();
            table.push(TableRow {
                method,
                scenario: scenario.name.clone(),
                successes: of.iter().filter(|r| r.success).count(),
                runs: of.len(),
                collisions: of.iter().filter(|r| r.collision.is_some()).count(),
                timeouts: of.iter().filter(|r| r.timed_out).count(),
                true_pose_successes: of
                    .iter()
                    .filter(|r| r.success && r.goal_distance.true_m <= goal_tolerance(scenario, r))
                    .count(),
            });
        }
    }
    Ok(ExperimentResult {
        seed,
        runs_per_pair: runs,
        scenarios: scenarios.iter().map(|s| s.name.clone()).collect(),
        methods: methods.to_vec(),
        table,
        wall_time_s: start.elapsed().as_secs_f64(),
        runs: all,
    })
}

/// The goal tolerance of the route `run` drove.
fn goal_tolerance(scenario: &Scenario, run: &RunResult) -> f64 {
    scenario.routes.iter().find(|r| r.name == run.route).map_or(0.0, |r| r.goal_tolerance)
}

/// The success table in the paper's layout: methods as rows, scenarios as columns. When
/// arrival was judged on the believed pose (drifting odometry), a second table gives the
/// successes whose true pose also ended within the goal tolerance.
pub fn format_table(result: &ExperimentResult) -> String {
    let mut out = cell_table(result, |r| r.successes);
    if result.runs.iter().any(|r| r.success_rule == SuccessRule::BelievedPose) {
        out.push_str(
            "\nsuccess judged at the goal the robot believed it reached (drifting odometry);\n\
             of those, true pose within the goal tolerance:\n",
        );
        out.push_str(&cell_table(result, |r| r.true_pose_successes));
    }
    out
}

/// A methods x scenarios table of `count(row)/runs`.
fn cell_table(result: &ExperimentResult, count: impl Fn(&TableRow) -> usize) -> String {
    let mut out = String::new();
    let width = 12usize.max(result.scenarios.iter().map(String::len).max().unwrap_or(0) + 2);
    let name_width =
        12usize.max(result.methods.iter().map(|m| m.name().len()).max().unwrap_or(0) + 2);
    out.push_str(&format!("{:<name_width$}", "method"));
    for s in &result.scenarios {
        out.push_str(&format!("{s:>width$}"));
    }
    out.push('\n');
    for &m in &result.methods {
        out.push_str(&format!("{:<name_width$}", m.name()));
        for s in &result.scenarios {
            let cell = result
                .table
                .iter()
                .find(|r| r.method == m && &r.scenario == s)
                .map(|r| format!("{}/{}", count(r), r.runs))
                .unwrap_or_default();
            out.push_str(&format!("{cell:>width$}"));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reaching_methods_run_on_their_base_methods_seeds_and_the_paper_methods_differ() {
        for run in 0..3 {
            let seed = |m| run_seed(7, 1, m, run);
            assert_eq!(seed(Method::LacReach), seed(Method::Lac));
            assert_eq!(seed(Method::LacReachE2Map), seed(Method::LacE2Map));
            let paper: std::collections::BTreeSet<u64> = Method::ALL.map(seed).into();
            assert_eq!(paper.len(), Method::ALL.len());
        }
    }
}
