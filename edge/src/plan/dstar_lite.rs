//! Optimised D* Lite (Koenig & Likhachev 2002, Fig. 4): a backward incremental search from
//! the goal that keeps `g`/`rhs` values between calls, so edge-cost changes and start moves
//! (through the key modifier `k_m`) are repaired locally instead of replanned from scratch.
//!
//! Cost rises are repaired in bulk first (`raise`): the cells that relied on a risen cost
//! are raised by a walk down the search tree, then lowered again by the main loop. The
//! search is rooted at the goal, so a rise on the route at a cell whose distance to the
//! goal is a small fraction of the start's invalidates most of the tree: every cell behind
//! it is raised and lowered again. When a raised cell on the last route, within the
//! repair's reach (its key below the start's), lies below [`DEFAULT_FRESH_FRACTION`] of the
//! start's distance, `compute` searches afresh in place (same allocations) instead;
//! `lac-bench plan` measures both sides of that rule. While costs have only risen since
//! the last search that certified its goal distances, that fresh search is guided by those
//! distances, frozen (`potential`): behind a rise at a bottleneck near the goal it follows
//! one route to the start instead of the whole region the rise lengthened by the same
//! amount. Rises off the route are repaired:
//! in `lac-bench frame` (hazards growing beside the route near the goal) the repairs took
//! 1.5–7k expansions where fresh searches took 18–33k.
//!
//! Optionally, while costs only rise after a finished search, `compute` answers with a
//! forward A* guided by that search's distances instead (`forward`, `goal_bounds`), and
//! D* Lite's repair stays queued until a cost falls, the window moves or the goal changes.

use serde::Serialize;

use super::forward::ForwardSearch;
use super::goal_bounds::GoalBounds;
use super::graph::NO_CELL;
use super::potential::GoalPotential;
use super::queue::{Key, KeyQueue};
use super::values::Values;
use super::{CostGraph, PlanError, PlannerConfig};
use crate::map::{CellRect, GridGeometry};

const INF: f64 = f64::INFINITY;

/// Searches afresh when a cost rise lies closer to the goal than this fraction of the
/// start's distance to it. Measured on `lac-bench plan` (800x800, blobs on the route,
/// repair against fresh search in place): a rise at half the route from the goal 14 against
/// 25 ms, at 0.3 of it 16–17 against 27–28 ms, at 0.2 19 against 23 ms, at 0.1 27 against
/// 22 ms; this lies between the last two.
pub const DEFAULT_FRESH_FRACTION: f64 = 0.15;

/// Result of one [`DStarLite::compute`] call. `expanded` counts vertex expansions in that call.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum PlanOutcome {
    /// A path exists; `cost` is its total edge cost (metres weighted by `1 + w x cost`).
    Found { cost: f64, expanded: usize },
    /// The start cannot reach the goal (including a blocked start or goal cell).
    NoPath { expanded: usize },
    /// The configured expansion budget ran out; call `compute` again to continue.
    Incomplete { expanded: usize },
}

impl PlanOutcome {
    pub fn cost(&self) -> Option<f64> {
        match *self {
            PlanOutcome::Found { cost, .. } => Some(cost),
            _ => None,
        }
    }

    pub fn expanded(&self) -> usize {
        match *self {
            PlanOutcome::Found { expanded, .. }
            | PlanOutcome::NoPath { expanded }
            | PlanOutcome::Incomplete { expanded } => expanded,
        }
    }
}

/// An incremental planner from a (moving) start cell to a goal cell on a [`CostGraph`].
///
/// Typical loop: [`compute`](Self::compute), [`path`](Self::path); then, as the robot moves
/// and the map changes, [`move_start`](Self::move_start), [`update_costs`](Self::update_costs)
/// and `compute` again, which only repairs what the changes invalidated.
#[derive(Debug, Clone)]
pub struct DStarLite {
    pub(super) graph: CostGraph,
    /// `g` and `rhs` of every cell.
    pub(super) values: Vec<Values>,
    /// A second buffer of `values`' size that a window shift copies into (then swaps).
    pub(super) spare: Vec<Values>,
    pub(super) queue: KeyQueue,
    pub(super) start: usize,
    /// `(x, y)` of `start`, for heuristics without index division.
    pub(super) start_xy: (usize, usize),
    /// Start at the last edge-cost change (`s_last` of the paper).
    pub(super) last_start: usize,
    pub(super) goal: usize,
    /// Key modifier: sum of heuristic distances the start moved between cost changes.
    pub(super) km: f64,
    max_expansions: Option<usize>,
    /// Outcome of the last `compute` (`Incomplete` when it ran out of its budget); `None`
    /// once anything changed since.
    pub(super) outcome: Option<PlanOutcome>,
    /// The last `compute` ran out of its budget: the queue holds a search half done, which
    /// the next one resumes (and never restarts, see [`DStarLite::compute`]).
    resuming: bool,
    marks: Vec<u32>,
    epoch: u32,
    /// Cells whose cost rose since the last `compute` started, with their `min(g, rhs)`.
    pub(super) rises: Vec<(u32, f64)>,
    /// Cells the cost changes since the last `compute` left underconsistent: where the
    /// bulk raise (`raise`) starts. At most as many entries as the grid has cells.
    pub(super) raised: Vec<u32>,
    /// The cells of the last route found, sorted; empty before the first one.
    pub(super) route: Vec<u32>,
    fresh_fraction: f64,
    /// Answer replans after cost rises with a forward search bounded by the last finished
    /// search's distances (see [`DStarLite::compute`]).
    bounded_replans: bool,
    pub(super) bounds: GoalBounds,
    forward: ForwardSearch,
    /// The path of the last `compute` when a bounded replan answered it.
    forward_path: Option<Vec<usize>>,
    /// Frozen goal distances for the differential fresh searches (see `potential`).
    pub(super) potential: GoalPotential,
    /// During a differential fresh search, the constant of its heuristic (keys are then
    /// rounded and take ties deepest first); `None` otherwise, and between calls.
    pub(super) differential: Option<f64>,
}

impl DStarLite {
    /// Planner on `costs` (row-major per [`GridGeometry::index`], values in [0, 1], NaN for
    /// unknown) from cell `start` to cell `goal`, both `(x, y)`. Errors name a bad grid,
    /// value, configuration or an endpoint outside the grid. Blocked endpoints are allowed
    /// and give [`PlanOutcome::NoPath`]; see [`super::nearest_free_cell`] to move them.
    pub fn new(
        geometry: GridGeometry,
        costs: &[f32],
        start: (usize, usize),
        goal: (usize, usize),
        config: PlannerConfig,
    ) -> Result<Self, PlanError> {
        let graph = CostGraph::new(geometry, costs, &config)?;
        let geometry = *graph.geometry();
        let start = graph.index_of("start", start)?;
        let goal = graph.index_of("goal", goal)?;
        let n = graph.len();
        let mut planner = Self {
            graph,
            values: vec![Values::UNREACHED; n],
            spare: vec![Values::UNREACHED; n],
            queue: KeyQueue::new(n),
            start,
            start_xy: graph_cell(start, geometry.width),
            last_start: start,
            goal,
            km: 0.0,
            max_expansions: config.max_expansions,
            outcome: None,
            resuming: false,
            marks: vec![0; n],
            epoch: 0,
            rises: Vec::new(),
            raised: Vec::new(),
            route: Vec::new(),
            fresh_fraction: DEFAULT_FRESH_FRACTION,
            bounded_replans: false,
            bounds: GoalBounds::default(),
            forward: ForwardSearch::default(),
            forward_path: None,
            potential: GoalPotential::default(),
            differential: None,
        };
        planner.reset_search();
        Ok(planner)
    }

    pub fn graph(&self) -> &CostGraph {
        &self.graph
    }

    pub fn geometry(&self) -> &GridGeometry {
        self.graph.geometry()
    }

    pub fn start(&self) -> (usize, usize) {
        self.graph.cell_of(self.start)
    }

    pub fn goal(&self) -> (usize, usize) {
        self.graph.cell_of(self.goal)
    }

    /// Outcome of the last `compute` (`Incomplete` when it ran out of its budget), or
    /// `None` when something changed since.
    pub fn outcome(&self) -> Option<PlanOutcome> {
        self.outcome
    }

    /// Vertices currently waiting in the priority queue.
    pub fn queue_len(&self) -> usize {
        self.queue.len()
    }

    /// Moves the start (the robot's cell). Cheap: the next `compute` reuses the search.
    pub fn move_start(&mut self, start: (usize, usize)) -> Result<(), PlanError> {
        let index = self.graph.index_of("start", start)?;
        if index != self.start {
            self.start = index;
            self.start_xy = start;
            self.outcome = None;
        }
        Ok(())
    }

    /// Sets the fraction of the start's distance to the goal below which a cost rise on the
    /// route makes the next `compute` search afresh (see the module docs); `0` always
    /// repairs, `f64::INFINITY` searches afresh after every rise on the route.
    pub fn set_fresh_fraction(&mut self, fraction: f64) {
        self.fresh_fraction = fraction;
    }

    /// Turns bounded replans on or off (the default); off, every `compute` after a change
    /// runs D* Lite's own repair (or its fresh search, per the fresh fraction). Measured on
    /// `lac-bench plan` they lose to the repair for rises near the robot and win little
    /// elsewhere: on an 8-connected grid many routes tie within a rise's detour cost, and
    /// the bounds are only sharpened along the forward searches, so they stay off for now.
    pub fn set_bounded_replans(&mut self, on: bool) {
        self.bounded_replans = on;
    }

    /// Sets a new goal. The search tree is rooted at the goal, so this starts it afresh.
    pub fn set_goal(&mut self, goal: (usize, usize)) -> Result<(), PlanError> {
        self.goal = self.graph.index_of("goal", goal)?;
        self.route.clear();
        self.potential.invalidate();
        self.reset_search();
        Ok(())
    }

    /// Applies new raw costs `(cell index, value)` (value in [0, 1], NaN unknown; a repeated
    /// index takes its last value). The whole batch is validated before anything changes.
    /// Returns how many cells changed their effective cost.
    pub fn update_costs(&mut self, changed: &[(usize, f32)]) -> Result<usize, PlanError> {
        let mut effective = Vec::with_capacity(changed.len());
        for &(index, raw) in changed {
            self.graph.check_index(index)?;
            effective.push((index, self.graph.effective_cost(index, raw)?));
        }
        // Last value wins for repeated indices; keep only real changes.
        let epoch = self.next_epoch();
        let mut changes = Vec::with_capacity(effective.len());
        for &(index, value) in effective.iter().rev() {
            if self.marks[index] != epoch {
                self.marks[index] = epoch;
                if value != self.graph.effective(index) {
                    changes.push((index, value));
                }
            }
        }
        self.apply_effective(&changes);
        Ok(changes.len())
    }

    /// Applies effective-cost changes that are known to be real and distinct. Changes whose
    /// 5x5 block holds no cell with a finite `g` cannot alter any `rhs` (every edge they
    /// change leads to an unreached cell) and only update the graph.
    pub(super) fn apply_effective(&mut self, changes: &[(usize, f32)]) {
        if changes.is_empty() {
            return;
        }
        let geometry = *self.graph.geometry();
        let reached = |planner: &Self, index: usize| {
            let (x, y) = planner.graph.cell_of(index);
            (y.saturating_sub(2)..(y + 3).min(geometry.height)).any(|ny| {
                let row = ny * geometry.width;
                (x.saturating_sub(2)..(x + 3).min(geometry.width))
                    .any(|nx| planner.values[row + nx].g.is_finite())
            })
        };
        let mut relevant = Vec::with_capacity(changes.len());
        for &(index, value) in changes {
            if value < self.graph.effective(index) {
                self.bounds.invalidate();
                self.potential.invalidate();
            } else {
                self.bounds.note_rise();
            }
            if index == self.goal || reached(self, index) {
                relevant.push((index, value));
            } else {
                self.graph.set_effective(index, value);
            }
        }
        if !relevant.is_empty() {
            self.apply_changes(&relevant);
        }
        self.outcome = None;
    }

    /// Diffs `costs` (a full grid, same layout as at construction) against the planner's
    /// copy inside `rect` and applies the differences, e.g. with the bounds a map layer
    /// reports as changed.
    pub fn update_rect(&mut self, rect: CellRect, costs: &[f32]) -> Result<usize, PlanError> {
        let geometry = *self.graph.geometry();
        if costs.len() != self.graph.len() {
            return Err(PlanError::CostsLength {
                expected: self.graph.len(),
                got: costs.len(),
                width: geometry.width,
                height: geometry.height,
            });
        }
        let (x1, y1) = (rect.x1.min(geometry.width), rect.y1.min(geometry.height));
        let mut changed = Vec::new();
        for y in rect.y0.min(y1)..y1 {
            for x in rect.x0.min(x1)..x1 {
                let index = geometry.index(x, y);
                let value = self.graph.effective_cost(index, costs[index])?;
                if value != self.graph.effective(index) {
                    changed.push((index, costs[index]));
                }
            }
        }
        self.update_costs(&changed)
    }

    /// Runs (or resumes) the search until the start's cost is known or proven infinite.
    /// Terminates: without a budget each vertex is expanded at most twice per call.
    ///
    /// With a budget, a call that runs out returns `Incomplete` and the next call resumes
    /// the same search, whatever costs, start or window changed in between (D* Lite's
    /// invariants hold after every expansion). A resumed search is never restarted by the
    /// fresh-search rule: cost rises every call would otherwise restart it every call.
    ///
    /// With bounded replans on, when costs have only risen since the last finished search
    /// (and no budget is set), the answer comes from a forward A* from the start whose heuristic is that search's
    /// distances to the goal (exact lower bounds after rises, see `goal_bounds`): it
    /// expands the cells whose best route is within the rise of the optimum instead of
    /// everything the rise cuts off from the goal. D* Lite's own repair waits, queued,
    /// until a cost falls, the window moves or the goal changes.
    pub fn compute(&mut self) -> PlanOutcome {
        let (start, goal) = (self.start, self.goal);
        self.forward_path = None;
        if start != goal && !(self.graph.is_passable(start) && self.graph.is_passable(goal)) {
            return self.finish(PlanOutcome::NoPath { expanded: 0 });
        }
        if self.bounded_replans && self.max_expansions.is_none() && self.bounds.usable() {
            return self.compute_bounded();
        }
        let certified = self.bounds.certified_search();
        // The search below changes g, which the goal bounds read: they hold again once it
        // finishes.
        self.bounds.invalidate();
        if !self.resuming && self.rise_near_goal() {
            tracing::debug!("cost rise near the goal: searching afresh");
            if let Some((source, cost)) = certified {
                let goal_xy = self.graph.cell_of(goal);
                self.potential.capture(&self.values, &self.graph, source, goal_xy, cost);
            }
            self.reset_search();
            self.begin_differential_search();
        }
        self.rises.clear();
        self.sync_key_modifier();
        let budget = self.max_expansions.unwrap_or(usize::MAX);
        let raised = self.raise_in_bulk(budget);
        let (expanded, finished) = self.search(budget - raised);
        let expanded = expanded + raised;
        let differential = self.end_differential_search();
        self.resuming = !finished;
        if !finished {
            return self.finish(PlanOutcome::Incomplete { expanded });
        }
        let cost = self.values[start].rhs;
        let outcome = if cost.is_finite() {
            // A differential search certifies less than the octile one the bounds assume.
            if !differential {
                let cost_key = self.values[start].min();
                self.bounds.sync(&self.graph, start, goal, cost_key);
            }
            PlanOutcome::Found { cost, expanded }
        } else {
            PlanOutcome::NoPath { expanded }
        };
        tracing::debug!(?outcome, queued = self.queue.len(), "d* lite compute");
        self.finish(outcome);
        self.record_route();
        outcome
    }

    /// Keeps the cells of the route just found, for the fresh-search rule.
    fn record_route(&mut self) {
        if let Some(cells) = self.path() {
            let w = self.graph.geometry().width;
            self.route = cells.iter().map(|&(x, y)| (y * w + x) as u32).collect();
            self.route.sort_unstable();
        }
    }

    /// The planned cells `(x, y)` from start to goal (both included), or `None` when the
    /// last `compute` found no path or anything changed since it ran.
    pub fn path(&self) -> Option<Vec<(usize, usize)>> {
        let Some(PlanOutcome::Found { .. }) = self.outcome else { return None };
        if let Some(cells) = &self.forward_path {
            return Some(cells.iter().map(|&c| self.graph.cell_of(c)).collect());
        }
        let mut cells = vec![self.graph.cell_of(self.start)];
        let mut current = self.start;
        while current != self.goal {
            if cells.len() > self.graph.len() {
                tracing::error!(
                    "path extraction exceeded the grid size; search state is inconsistent"
                );
                return None;
            }
            let mut best = (INF, NO_CELL);
            for (v, c) in self.graph.edges(current) {
                if c.is_finite() {
                    let through = c + self.values[v as usize].g;
                    if through < best.0 {
                        best = (through, v);
                    }
                }
            }
            if !best.0.is_finite() {
                tracing::error!(cell = current, "path extraction reached a dead end");
                return None;
            }
            current = best.1 as usize;
            cells.push(self.graph.cell_of(current));
        }
        Some(cells)
    }

    /// [`path`](Self::path) as world coordinates of the cell centres.
    pub fn path_world(&self) -> Option<Vec<(f64, f64)>> {
        self.path().map(|p| super::path_to_world(self.graph.geometry(), &p))
    }

    fn finish(&mut self, outcome: PlanOutcome) -> PlanOutcome {
        self.outcome = Some(outcome);
        outcome
    }

    /// The bounded replan of [`compute`](Self::compute): forward A* from the start with the
    /// goal bounds as heuristic, then the Adaptive A* raise of the bounds.
    fn compute_bounded(&mut self) -> PlanOutcome {
        let (graph, values, bounds) = (&self.graph, &self.values, &self.bounds);
        let (found, expanded) =
            self.forward.run(graph, self.start, self.goal, |s| bounds.bound(values, graph, s));
        let outcome = match found {
            Some(path) => {
                self.bounds.raise(&self.values, &self.graph, path.cost, self.forward.settled());
                self.forward_path = Some(path.cells);
                PlanOutcome::Found { cost: path.cost, expanded }
            }
            None => PlanOutcome::NoPath { expanded },
        };
        tracing::debug!(?outcome, "bounded replan");
        self.finish(outcome)
    }

    /// After a reset: when the frozen potential still bounds and certifies the start, the
    /// fresh search runs with the differential heuristic (the goal's key is redone).
    fn begin_differential_search(&mut self) {
        self.differential = self.potential.base_for(&self.graph, self.start, self.start_xy);
        if self.differential.is_some() {
            tracing::debug!("fresh search with the frozen goal distances");
            self.update_vertex(self.goal);
        }
    }

    /// Ends a differential search (if one ran): the queue goes back to octile keys, so the
    /// state is an ordinary D* Lite one for every later call. Returns whether one ran.
    fn end_differential_search(&mut self) -> bool {
        if self.differential.take().is_none() {
            return false;
        }
        let mut queue = std::mem::replace(&mut self.queue, KeyQueue::new(0));
        queue.rekey(|v| {
            let (x, y) = self.graph.cell_of(v);
            self.key_at(v, x, y)
        });
        self.queue = queue;
        true
    }

    fn reset_search(&mut self) {
        self.bounds.invalidate();
        self.values.fill(Values::UNREACHED);
        self.queue.clear();
        self.rises.clear();
        self.raised.clear();
        self.km = 0.0;
        self.resuming = false;
        self.last_start = self.start;
        self.values[self.goal].rhs = 0.0;
        let key = Key(self.graph.heuristic(self.start, self.goal), 0.0);
        self.queue.push_or_update(self.goal, key);
        self.outcome = None;
    }

    /// The fresh-search rule: some cell whose cost rose lies on the last route (any cell,
    /// before the first route), within the repair's reach (`g + h < g(start)`, so its key
    /// is below the start's) and closer to the goal than the fresh fraction of the start's
    /// distance.
    fn rise_near_goal(&self) -> bool {
        let start_distance = self.values[self.start].min();
        let limit = self.fresh_fraction * start_distance;
        let on_route =
            |index: u32| self.route.is_empty() || self.route.binary_search(&index).is_ok();
        self.rises.iter().any(|&(index, reach)| {
            let (x, y) = self.graph.cell_of(index as usize);
            let h = self.graph.octile(x.abs_diff(self.start_xy.0), y.abs_diff(self.start_xy.1));
            reach < limit && reach + h < start_distance && on_route(index)
        })
    }

    /// `k_m += h(s_last, s_start)`, `s_last = s_start`: keeps every queued key a lower bound
    /// of its key for the current start (heuristics are measured from the start). The paper
    /// does this when edge costs change; doing it also before a search that follows a start
    /// move without cost changes keeps that search's termination test sound.
    pub(super) fn sync_key_modifier(&mut self) {
        if self.last_start != self.start {
            self.km += self.graph.heuristic(self.last_start, self.start);
            self.last_start = self.start;
        }
    }

    fn next_epoch(&mut self) -> u32 {
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.marks.fill(0);
            self.epoch = 1;
        }
        self.epoch
    }

    /// The edge-change part of the main loop of Fig. 4: every vertex whose outgoing edges
    /// may change (the 3x3 block around each changed cell, since a cell's passability also
    /// gates the diagonals beside it) compares old and new edge costs and repairs its rhs.
    fn apply_changes(&mut self, changes: &[(usize, f32)]) {
        let geometry = *self.graph.geometry();
        let epoch = self.next_epoch();
        let mut affected = Vec::with_capacity(changes.len() * 3);
        for &(index, _) in changes {
            let (x, y) = self.graph.cell_of(index);
            for ny in y.saturating_sub(1)..(y + 2).min(geometry.height) {
                for nx in x.saturating_sub(1)..(x + 2).min(geometry.width) {
                    let n = geometry.index(nx, ny);
                    if self.marks[n] != epoch {
                        self.marks[n] = epoch;
                        affected.push(n);
                    }
                }
            }
        }
        let old_edges: Vec<[(u32, f64); 8]> =
            affected.iter().map(|&u| self.graph.edges(u)).collect();
        for &(index, value) in changes {
            let reach = self.values[index].min();
            if value > self.graph.effective(index) && reach.is_finite() {
                self.rises.push((index as u32, reach));
            }
            self.graph.set_effective(index, value);
        }
        self.sync_key_modifier();
        for (&u, old) in affected.iter().zip(&old_edges) {
            let new = self.graph.edges(u);
            let mut touched = false;
            for ((v, c_new), &(_, c_old)) in new.into_iter().zip(old) {
                if v == NO_CELL || c_old == c_new {
                    continue;
                }
                touched = true;
                if u == self.goal {
                    continue;
                }
                let gv = self.values[v as usize].g;
                let rhs = self.values[u].rhs;
                if c_old > c_new {
                    self.values[u].rhs = rhs.min(c_new + gv);
                } else if rhs.is_finite() && rhs == c_old + gv {
                    self.values[u].rhs = self.best_rhs(u);
                }
            }
            if touched {
                self.update_vertex(u);
                // Hints only (the cells are queued either way), so their number is capped
                // when bounded replans answer many batches without a D* Lite search.
                if self.values[u].g < self.values[u].rhs && self.raised.len() < self.values.len() {
                    self.raised.push(u as u32);
                }
            }
        }
        self.outcome = None;
    }
}

/// `(x, y)` of cell `index` on a grid `width` cells wide.
pub(super) fn graph_cell(index: usize, width: usize) -> (usize, usize) {
    (index % width, index / width)
}
