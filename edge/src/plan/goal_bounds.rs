//! Lower bounds on every cell's distance to the goal, read from a finished D* Lite search
//! and sharpened by the forward searches after it; they hold while edge costs only rise,
//! and serve as the heuristic of the bounded replans (see `DStarLite::compute`).
//!
//! After a D* Lite search from start `S` ends with cost `C`, a cell with
//! `g + octile(cell, S) < C` has its exact distance in `g` (an inconsistent cell below the
//! start's key would have kept the search going), and every other cell lies at least
//! `C - octile(cell, S)` from the goal. Taking `g` on the first set and
//! `max(octile to goal, C - octile(cell, S))` elsewhere gives a consistent bound; cost rises
//! keep it one. A forward A* with it that finds cost `C*` may raise each expanded cell to
//! `C* - d(start, cell)` (Adaptive A*, Koenig & Likhachev 2005), which stays consistent.

use super::CostGraph;
use super::values::Values;

/// Relative margin on the certified cost, so rounding never certifies a cell it should not.
const THRESHOLD_MARGIN: f64 = 1e-9;

#[derive(Debug, Clone, Default)]
pub(super) struct GoalBounds {
    /// Whether the bounds hold for the current edge costs (no cost fell since the sync).
    valid: bool,
    /// Whether costs rose since the sync, so D* Lite's own state has repairs pending.
    pending: bool,
    start_xy: (usize, usize),
    goal: usize,
    goal_xy: (usize, usize),
    cost: f64,
    threshold: f64,
    raised: Vec<f64>,
    raised_stamp: Vec<u32>,
    epoch: u32,
}

impl GoalBounds {
    /// Reads the bounds from a D* Lite search that just finished with `cost` from `start`.
    pub fn sync(&mut self, graph: &CostGraph, start: usize, goal: usize, cost: f64) {
        self.valid = cost.is_finite();
        self.pending = false;
        self.start_xy = graph.cell_of(start);
        self.goal = goal;
        self.goal_xy = graph.cell_of(goal);
        self.cost = cost;
        self.threshold = cost * (1.0 - THRESHOLD_MARGIN);
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.raised_stamp.fill(0);
            self.epoch = 1;
        }
    }

    /// A cost fell, the window moved or the search restarted: the bounds no longer hold.
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// A cost rose: the bounds still hold and D* Lite has repairs pending.
    pub fn note_rise(&mut self) {
        self.pending = true;
    }

    /// The start `(x, y)` and cost of the synced search while the bounds hold and `values`
    /// are still that search's (no search ran since the sync).
    pub fn certified_search(&self) -> Option<((usize, usize), f64)> {
        self.valid.then_some((self.start_xy, self.cost))
    }

    /// Whether a bounded replan can answer the next `compute`: the bounds hold and D* Lite
    /// would otherwise have to repair rises.
    pub fn usable(&self) -> bool {
        self.valid && self.pending
    }

    /// The lower bound on the distance from cell `s` to the goal; `values` are D* Lite's,
    /// unchanged since the sync.
    #[inline]
    pub fn bound(&self, values: &[Values], graph: &CostGraph, s: usize) -> f64 {
        if s == self.goal {
            return 0.0;
        }
        let (x, y) = graph.cell_of(s);
        let to_start = graph.octile(x.abs_diff(self.start_xy.0), y.abs_diff(self.start_xy.1));
        let gs = values[s].g;
        let base = if gs + to_start < self.threshold {
            gs
        } else {
            let to_goal = graph.octile(x.abs_diff(self.goal_xy.0), y.abs_diff(self.goal_xy.1));
            to_goal.max(self.threshold - to_start)
        };
        if self.raised_stamp.get(s) == Some(&self.epoch) { base.max(self.raised[s]) } else { base }
    }

    /// Adaptive A* step after a forward search found `cost`: each settled cell `(s, d)`
    /// (exact distance `d` from the search's start) is at least `cost - d` from the goal.
    pub fn raise(
        &mut self,
        values: &[Values],
        graph: &CostGraph,
        cost: f64,
        settled: impl Iterator<Item = (usize, f64)>,
    ) {
        if self.raised.len() != graph.len() {
            self.raised = vec![0.0; graph.len()];
            self.raised_stamp = vec![0; graph.len()];
        }
        for (s, d) in settled {
            let value = cost - d;
            if s != self.goal && value > self.bound(values, graph, s) {
                self.raised[s] = value;
                self.raised_stamp[s] = self.epoch;
            }
        }
    }
}
